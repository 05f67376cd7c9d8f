"""`ase-study serve`: a protocol, its store and the browser server, wired together.

Every tab that says hello with a participant id gets a `SessionRunner` in a thread of its
own (one per pid). Closing the tab pauses the participant; coming back within
``reconnect_grace_s`` continues the very step that was waiting. After that the episode in
progress is kept, marked aborted, and the participant resumes on return at the first
unfinished episode of their schedule, as the protocol says (same seed or a fresh one).
"""

from __future__ import annotations

import base64
import contextlib
import errno
import io
import json
import signal
import socket
import sys
import tempfile
import threading
import time
import traceback
import zipfile
from pathlib import Path

import numpy as np
from PIL import Image

from assistant.divergence import belief_kl
from sessions.protocol import parse_protocol, read_protocol_text
from sessions.run.runner import SessionAborted, SessionControl, SessionRunner, Study
from sessions.store import LeaseHeld, ParticipantIdInUse, Store, StoreVanished
from sessions.store.export import MANIFEST, write_tables
from study_app.feedback import episode_feedback
from study_app.links import LinkSigner, completion_url
from study_app.participant import ParticipantAborted, ParticipantDisconnected
from study_app.server import StudyServer

FINISHED_TITLE = "You have finished"
FINISHED_TEXT = (
    "You have already taken part in this study, and your answers are saved. Thank you! There is "
    "nothing more to do; you may close this window."
)
USED_TITLE = "This link has been used"
USED_TEXT = (
    "This link cannot be used for this study any more. If you think this is a mistake, please tell the "
    "experimenter (and give them your link)."
)


def log(message: str) -> None:
    """One line for the operator's terminal: who joined, finished or dropped, what is being prepared."""
    print(f"{time.strftime('%H:%M:%S')} {message}", file=sys.stderr, flush=True)


class StudyApp:
    """``watch_s``: how often the store's file is checked (`Store.check_file`); a vanished
    or replaced database stops the study: every session ends, the experimenter's page says
    why, and `serve_forever` raises the error (``ase-study serve`` exits non-zero)."""

    def __init__(
        self,
        protocol_path: str | Path,
        db: str | Path,
        *,
        host: str = "127.0.0.1",
        port: int = 0,
        token: str | None = None,
        require_start: bool = False,
        reconnect_grace_s: float = 60.0,
        participant_options: dict | None = None,
        watch_s: float = 2.0,
        public_url: str | None = None,
    ):
        path = Path(protocol_path)
        text = read_protocol_text(path)
        self.protocol = parse_protocol(text, path)
        check_can_listen(host, port)  # before the store: a failed start leaves no database behind
        self.host = host
        self.store = Store(db)
        try:
            self.study = Study(self.protocol, self.store, text)
            self.require_start = require_start
            options = {"reconnect_grace_s": reconnect_grace_s, **(participant_options or {})}
            signer = LinkSigner(self.store.link_key(self.study.study_id), self.protocol.name)
            exp_title = f"{self.protocol.name}: experimenter" + (f" ({self.protocol.description})" if self.protocol.description else "")
            self.server = StudyServer(
                host,
                port,
                title=self.protocol.title,
                token=token,
                participant_options=options,
                pid_allowed=self.protocol.allows,
                links=self.protocol.links,
                signer=signer,
                experimenter_title=exp_title,
                show_start=require_start,
            )
            self.server.public_url = public_url
        except BaseException:
            self.store.close()
            self.store.discard()
            raise
        if port and self.server.port != port:  # viser moves to the next free port silently
            taken = self.server.port
            self.server.stop()
            self.store.close()
            self.store.discard()
            raise OSError(f"--port {port} is already in use (the next free one would be {taken}); choose another with --port")
        self.registry = self.server.registry
        self._lock = threading.Lock()
        self._sessions: dict[str, threading.Thread] = {}
        self._controls: dict[str, SessionControl] = {}
        self.errors: list[BaseException] = []
        self.fatal: StoreVanished | None = None
        self._closed = threading.Event()
        self.registry.on_command(self._command)
        self.registry.set_download(self._download)
        self.study.retrainer.listeners.append(self._on_training)
        for v in self.store.read.model_versions(self.study.study_id):
            self.registry.add_params(v["id"], json.loads(v["params"]), note=f"{len(json.loads(v['trained_on']))} episodes")
        for p in self.store.read.participants(self.study.study_id, simulated=False):
            self.registry.update(p["pid"], state=p["status"], connection="offline")
        self._fit: dict | None = None  # the fit in progress: started, expected seconds, whether it reports progress
        threading.Thread(target=self._training_ticker, name="ase-training-ticker", daemon=True).start()
        self._ready = threading.Event()
        threading.Thread(target=self._prepare, name="ase-prepare", daemon=True).start()
        threading.Thread(target=self._watch_store, args=(watch_s,), name="ase-store-watch", daemon=True).start()
        self._measured: dict[int, dict] = {}  # episode id -> its measures (the live summary computes each once)
        self.registry.set_report(self._report)
        threading.Thread(target=self._summarise_loop, name="ase-summary", daemon=True).start()
        self.server.on_participant(self._on_participant)

    def _watch_store(self, every_s: float) -> None:
        while not self._closed.wait(every_s):
            try:
                self.store.check_file()
            except StoreVanished as exc:
                self._stop_study(exc)
                return

    def _stop_study(self, exc: StoreVanished) -> None:
        """The database is gone: end every session (what they do next could not be kept)."""
        if self.fatal is not None:
            return
        self.fatal = exc
        print(f"ase-study serve: error: {exc}", file=sys.stderr)
        self.registry.set_alert(f"The study has stopped: {exc}. Restore the database file, then start the server again.")
        for control in list(self._controls.values()):
            control.abort()

    def _prepare(self) -> None:
        """The domain's one-off work (e.g. MNIST trains its networks on first use), with its
        progress in the experimenter view; participants wait on a "please wait" page."""
        name = self.protocol.domain
        self.registry.set_training(0.0, f"preparing {name}")
        t0, said = time.monotonic(), {"stage": None, "tenth": -1}

        def progress(fraction, stage) -> None:
            self.registry.set_training(fraction, f"preparing {name}: {stage}")
            tenth = int((fraction or 0.0) * 10)
            if stage != said["stage"] or tenth > said["tenth"]:
                said.update(stage=stage, tenth=tenth)
                log(f"preparing {name}: {stage} ({(fraction or 0.0) * 100:.0f}%, {time.monotonic() - t0:.0f} s)")
            self._preparing = (fraction, stage)
            for p in self.server.participants():
                if p.page_id == "busy" and p.connected:
                    p.show_busy(
                        "The study is being prepared and will start by itself.",
                        fraction=fraction,
                        estimate=f"{stage}: {(fraction or 0.0) * 100:.0f}% done",
                    )

        try:
            self.study.plugin.prepare(self.study.options(self.protocol.options), progress)
            self.registry.set_training(None)
            if said["stage"] is not None:
                log(f"{name} is prepared ({time.monotonic() - t0:.0f} s)")
        except Exception as exc:  # the sessions will report it too; the server stays up
            self.errors.append(exc)
            traceback.print_exc()
            self.registry.set_training(None, f"preparing {name} failed: {type(exc).__name__}: {exc}")
        finally:
            self._ready.set()

    def wait_ready(self, timeout: float | None = None) -> bool:
        return self._ready.wait(timeout)

    # -- participants -------------------------------------------------------------
    def _on_participant(self, participant, resumed: bool) -> None:
        pid = participant.pid
        with self._lock:
            running = self._sessions.get(pid)
            if running is not None and running.is_alive():
                log(f"participant {pid} is back")
                return  # the tab came back: the waiting call carries on
            log(f"participant {pid} joined" + (" (again)" if resumed else ""))
            control = SessionControl()
            self._controls[pid] = control
            thread = threading.Thread(target=self._run, args=(participant, control), name=f"ase-session-{pid}", daemon=True)
            self._sessions[pid] = thread
        thread.start()

    def _run(self, participant, control: SessionControl) -> None:
        pid = participant.pid
        if self.fatal is not None:
            participant.show_message("The study has stopped. Please tell the experimenter.", title="Sorry")
            return
        self._configure(participant, control)
        position = {"episodes": 0}

        def on_status(status: dict) -> None:
            status = dict(status)
            n = position["episodes"]
            if isinstance(status.get("episode"), int):
                status["position"] = f"episode {status['episode']} of {n}"
                status["episode"] = f"{status['episode']}/{n}"
            if status.get("state") == "questionnaire":
                status["position"] = "questionnaire"
            if status.get("state") == "finished":
                status["position"], status["ended"] = "done", time.time()
            self.registry.on_status(status)

        try:
            runner = SessionRunner(self.study, pid, participant, realtime=True, control=control, on_status=on_status)
        except ParticipantIdInUse as exc:
            row = self.store.read.participant(self.study.study_id, pid)
            log(f"participant {pid} came back after finishing: {exc}")
            if row is not None and row["status"] == "finished":
                participant.show_done(FINISHED_TEXT, title=FINISHED_TITLE)
            else:
                participant.show_done(USED_TEXT, title=USED_TITLE)
            return
        except LeaseHeld as exc:
            self.registry.update(pid, state="refused", note=str(exc))
            participant.show_message(
                "This participant ID is in use in another session right now. Please close this tab, or tell the experimenter.",
                title="Already open",
            )
            return
        position["episodes"] = sum(1 for it in runner.schedule if it.kind == "episode")
        try:
            if participant.aborted or (runner.row is not None and runner.row["status"] == "aborted"):
                self.registry.update(pid, state="aborted")
                participant.show_refusal(
                    "Session ended",
                    "The experimenter has ended this session. If you think this is a mistake, please tell the experimenter.",
                    page_id="aborted",
                )
                return
            if runner.recovered:
                self.registry.update(pid, note=f"{runner.recovered} interrupted episode(s) kept as aborted")
            runner.watch = lambda assistant, t, info, options: self._on_show(runner, assistant, t, info, options)
            if not self._ready.is_set():
                fraction, stage = getattr(self, "_preparing", (None, ""))
                participant.show_busy(
                    "The study is being prepared and will start by itself.",
                    fraction=fraction,
                    estimate=f"{stage}: {(fraction or 0.0) * 100:.0f}% done" if stage else "",
                )
                self._ready.wait()
            if not self._admit(participant):
                return
            if self.require_start:
                participant.show_message("Please wait: the experimenter will start the session.", title="Welcome")
                participant.wait_for_start()
            self.registry.update(pid, started=time.time(), ended=None)
            runner.run()
            log(f"participant {pid} finished")
        except ParticipantAborted:
            log(f"participant {pid} was aborted")
            self._aborted(participant)
        except ParticipantDisconnected as exc:
            log(f"participant {pid} disconnected (during {exc.during}); the data up to there are kept")
            self.registry.update(pid, state="disconnected", note=str(exc))
        except StoreVanished as exc:
            self._stop_study(exc)
            self.registry.update(pid, state="stopped", note=str(exc))
            participant.show_message("The study has stopped. Please tell the experimenter.", title="Sorry")
        except SessionAborted:
            if self.fatal is not None:
                self.registry.update(pid, state="stopped", note=str(self.fatal))
                participant.show_message("The study has stopped. Please tell the experimenter.", title="Sorry")
                return
            self._aborted(participant)
        except Exception as exc:  # keep serving everyone else; the data up to here are stored
            if self._closed.is_set():  # the server is shutting down under this session: nothing to report
                return
            self.errors.append(exc)
            traceback.print_exc()
            self.registry.update(pid, state="error", note=f"{type(exc).__name__}: {exc}")
            participant.show_message("Something went wrong. Please tell the experimenter.", title="Sorry")
        finally:
            with contextlib.suppress(Exception):  # run() releases it too; not every path gets there
                self.store.leases.release(self.study.study_id, pid)

    def _configure(self, participant, control: SessionControl) -> None:
        """The protocol's pages around the episodes (block intros, breaks, per-episode feedback,
        which answers are confirmed), its end of session (debrief, completion code, redirect
        URL), and where the experimenter's pause and abort go on to (the session's control)."""
        proto = self.protocol
        participant.control = lambda command: getattr(control, command)()
        participant.confirm_task = proto.confirm.task
        participant.confirm_questionnaire = proto.confirm.questionnaire
        participant.block_intros = {b.name: b.intro for b in proto.blocks if b.intro}
        if proto.breaks is not None:
            participant.break_every, participant.break_text = proto.breaks.every, proto.breaks.text
        feedback_blocks = {b.name for b in proto.blocks if b.feedback}
        if feedback_blocks:
            participant.feedback = lambda: self._feedback(participant.pid, feedback_blocks)
        participant.debrief = proto.debrief
        if proto.completion is not None:
            participant.completion_code = proto.completion.code
            participant.redirect_url = (
                completion_url(proto.completion.url, participant.pid, participant.ids) if proto.completion.url else None
            )
            participant.redirect_after_s = proto.completion.redirect_after_s

    def _admit(self, participant) -> bool:
        """Consent (declining stores only the refusal), crowdsourcing ids, then screening
        (device and connection, figures stored); False when the session ends here."""
        proto, sid, pid = self.protocol, self.study.study_id, participant.pid
        events = self.store.read.participant_events(sid, pid)
        kinds = {e["kind"] for e in events}
        consent = proto.consent
        if consent is not None:
            declined_url = completion_url(consent.declined_url, pid, participant.ids) if consent.declined_url else None
            if "consent_declined" in kinds:
                participant.show_refusal(
                    "Not taking part", "You chose not to take part in this study. Thank you.", page_id="declined", url=declined_url
                )
                return False
            if "consent" not in kinds:
                self.registry.update(pid, state="consent")
                if not participant.ask_consent(consent.text, title=consent.title, agree=consent.agree, decline=consent.decline):
                    self.store.add_participant_event(sid, pid, "consent_declined")
                    self.registry.update(pid, state="declined consent", ended=time.time())
                    participant.show_refusal(
                        "Thank you",
                        "You chose not to take part. Nothing about you was kept except that you declined. You may close this window.",
                        page_id="declined",
                        url=declined_url,
                    )
                    return False
                self.store.add_participant_event(sid, pid, "consent", {"text": consent.text})
        if participant.ids and not any(e["kind"] == "crowdsourcing" and e["data"] == participant.ids for e in events):
            self.store.add_participant_event(sid, pid, "crowdsourcing", participant.ids)
        sc = proto.screening
        if sc is None or "screening" in kinds:  # passed (or warned and went on) before: not again
            return True
        self.registry.update(pid, state="screening")
        figures = participant.check_device(keyboard=sc.keyboard, min_width=sc.min_width, min_height=sc.min_height)
        problems = [figures["problem"]] if not figures["ok"] else []
        if figures["ok"]:
            figures.update(participant.check_connection(seconds=sc.seconds, rate_hz=sc.rate_hz))
            rtt, fps = figures["rtt_ms"], figures["fps"]
            if sc.max_rtt_ms is not None and (rtt is None or rtt > sc.max_rtt_ms):
                problems.append(
                    "Messages between your browser and the study took "
                    + ("too long to arrive" if rtt is None else f"{rtt:.0f} ms to go and come back")
                    + f"; this study needs at most {sc.max_rtt_ms:g} ms."
                )
            if sc.min_fps is not None and fps < sc.min_fps:
                problems.append(f"Your browser showed {fps:.0f} pictures per second; this study needs at least {sc.min_fps:g}.")
        refused = bool(problems) and (not figures["ok"] or sc.on_fail == "refuse")
        figures.update(passed=not problems, problems=problems, on_fail=sc.on_fail)
        figures.pop("problem", None)
        figures.pop("ok", None)
        self.store.add_participant_event(sid, pid, "screening_refused" if refused else "screening", figures)
        rtt_note = "-" if figures.get("rtt_ms") is None else f"{figures['rtt_ms']:.0f} ms"
        self.registry.update(
            pid,
            note=f"screening: round trip {rtt_note}, {figures.get('fps', '-')} frames/s"
            + ("" if not problems else f" ({'refused' if refused else 'warned'})"),
        )
        if refused:
            self.registry.update(pid, state="screened out", ended=time.time())
            participant.show_refusal(
                "Sorry, this study cannot run here",
                "\n\n".join(problems) + "\n\nPlease try again later on a faster connection or another computer, or tell the experimenter.",
                page_id="screening_refused",
            )
            return False
        if problems:
            participant.show_instructions(
                "\n\n".join(problems) + "\n\nYou may go on, but the study may respond "
                "slowly. If you can, close other programs and downloads first.",
                title="Your connection is slow",
                button="Continue anyway",
                page_id="screening_warning",
            )
        return True

    def _feedback(self, pid: str, blocks: set[str]) -> str | None:
        """How this participant's last episode went, when its block asks for feedback."""
        row = self.store.read.participant(self.study.study_id, pid)
        if row is None:
            return None
        eps = [e for e in self.store.read.episodes(row["id"]) if e["status"] == "finished"]
        if not eps or eps[-1]["block"] not in blocks:
            return None
        last = eps[-1]
        steps = self.store.read.steps(last["id"])
        return episode_feedback(last, json.loads(steps[-1]["measures"]) if steps else {})

    def _busy_participant(self, pid: str, estimate: str, fraction: float | None = None) -> None:
        """A participant waiting for their user model sees what is being waited for."""
        p = self.server.participant(pid)
        if p is not None and p.page_id in ("saved", "busy"):
            p.show_busy("The next part is being prepared for you.", estimate=estimate, fraction=fraction)

    def _aborted(self, participant) -> None:
        """The experimenter aborted: kept as aborted in the store (so a reload is told so)
        until the experimenter resumes the session."""
        pid = participant.pid
        row = self.store.read.participant(self.study.study_id, pid)
        if row is not None and row["status"] != "finished":
            self.store.set_participant_status(row["id"], "aborted")
        self.registry.update(pid, state="aborted", ended=time.time())
        participant.show_refusal("Session ended", "The experimenter has ended this session. Thank you.", page_id="aborted")

    def _command(self, pid: str, command: str) -> None:
        if command == "unabort":
            self._unabort(pid)
            return
        # pause, resume and abort of a running session reach its SessionControl through the
        # participant (`TabController.control`): one path. Here only what needs the store.
        running = self._sessions.get(pid)
        if command == "abort" and (running is None or not running.is_alive()):
            row = self.store.read.participant(self.study.study_id, pid)  # nobody playing: keep them out until resumed
            if row is not None and row["status"] != "finished":
                self.store.set_participant_status(row["id"], "aborted")
                self.registry.update(pid, state="aborted")

    def _unabort(self, pid: str) -> None:
        """The experimenter's "Resume session": an aborted participant may go on (at the first
        unfinished episode, as after any interruption); a tab that is open starts at once."""
        row = self.store.read.participant(self.study.study_id, pid)
        if row is not None and row["status"] == "finished":
            return
        if row is not None:
            self.store.set_participant_status(row["id"], "active")
        self.store.add_participant_event(self.study.study_id, pid, "resumed")
        self.registry.update(pid, state="resumed", ended=None, note="resumed by the experimenter")
        p = self.server.participant(pid)
        if p is not None:
            p.unabort()
            if p.connected:
                self._on_participant(p, True)

    # -- experimenter -------------------------------------------------------------
    def _on_training(self, event: dict) -> None:
        """Retraining in the experimenter view: the fit's own progress where the domain reports
        it; otherwise an estimate from the earlier fits' durations (labelled so), or, for the
        first fit, how long it has run."""
        if event["state"] == "started":
            label = f"fitting the user model for {event['pid']} on {event['episodes']} episodes"
            earlier = [v["fit_seconds"] for v in self.store.read.model_versions(self.study.study_id) if v.get("fit_seconds")]
            expected = float(np.median(earlier)) if earlier else None
            self._fit = {"started": time.time(), "expected": expected, "reported": False, "label": label, "pid": event["pid"]}
            if expected is None:
                self.registry.set_training(None, label, since=time.time())
                self._busy_participant(event["pid"], "This usually takes less than a minute.")
            else:
                self.registry.set_training(0.0, f"{label} (estimated from {len(earlier)} earlier fits, about {expected:.1f} s)")
                self._busy_participant(event["pid"], f"About {max(1.0, expected):.0f} seconds.", 0.0)
        elif event["state"] == "progress":
            if self._fit is not None:
                self._fit["reported"] = True
            self.registry.set_training(event["fraction"], f"fitting the user model for {event['pid']}: {event['stage']}")
            self._busy_participant(event["pid"], f"{event['fraction'] * 100:.0f}% done", event["fraction"])
        elif event["state"] == "finished":
            self._fit = None
            self.registry.set_training(None)
            self.registry.add_params(event["version"], event["params"], note=f"{event['pid']}, {event['seconds']:.1f} s")
        else:
            self._fit = None
            self.registry.set_training(None, f"fit for {event['pid']} failed (tried again on the next request): {event.get('error')}")

    def _training_ticker(self, every_s: float = 0.5) -> None:
        while not self._closed.wait(every_s):
            fit = self._fit
            if fit is None or fit["reported"] or not fit["expected"]:
                continue
            elapsed = time.time() - fit["started"]
            self.registry.set_training(
                min(0.95, elapsed / fit["expected"]),
                f"{fit['label']} (estimated from earlier fits: {elapsed:.1f} of about {fit['expected']:.1f} s)",
            )
            left = max(1.0, fit["expected"] - elapsed)
            self._busy_participant(fit["pid"], f"About {left:.0f} more seconds.", min(0.95, elapsed / fit["expected"]))

    def _download(self) -> tuple[str, bytes]:
        """Every table as CSV from one snapshot, zipped in memory, its manifest last."""
        buf = io.BytesIO()
        with tempfile.TemporaryDirectory() as d, zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
            write_tables(self.store.read, Path(d))
            files = sorted(Path(d).iterdir(), key=lambda f: f.name == MANIFEST)
            for f in files:
                zf.write(f, arcname=f.name)
        return f"{self.protocol.name}-{time.strftime('%Y%m%d-%H%M%S')}.zip", buf.getvalue()

    def _on_show(self, runner: SessionRunner, assistant, t: int, info: dict, options) -> None:
        """The watched participant's step, for the experimenter's belief view (only while
        someone watches this participant)."""
        if self.registry.watched != runner.pid:
            return
        condition = getattr(assistant, "name", "")
        kl = [] if t == 0 else list((self.registry.belief or {}).get("kl", []))
        beliefs = assistant.beliefs()
        image = None if beliefs is None else self.study.plugin.draw_beliefs(options, *beliefs, info)
        if image is None:
            why = "this condition keeps no beliefs" if beliefs is None else "this domain has no belief picture"
            self.registry.set_belief(
                {"pid": runner.pid, "t": t, "condition": condition, "png_b64": None, "kl": [], "note": f"{condition}: {why}."}
            )
            return
        value = belief_kl(*beliefs)
        buf = io.BytesIO()
        Image.fromarray(np.asarray(image, dtype=np.uint8)).save(buf, format="PNG")
        self.registry.set_belief(
            {
                "pid": runner.pid,
                "t": t,
                "condition": condition,
                "png_b64": base64.b64encode(buf.getvalue()).decode("ascii"),
                "kl": kl + [value if np.isfinite(value) else None],
            }
        )

    def _report(self) -> tuple[str, bytes]:
        """The analysis report of the real participants so far (``ase-study analyze``), zipped."""
        from sessions.analysis.report import build_report
        from sessions.analysis.report_html import write_report
        from sessions.analysis.study import StudyAnalysis

        analysis = StudyAnalysis(self.store, self.protocol.name, simulated=False)
        if not analysis.episodes():
            raise ValueError("no finished episode of a real participant yet")
        buf = io.BytesIO()
        with tempfile.TemporaryDirectory() as d, zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
            write_report(build_report(analysis), Path(d), analysis.study["protocol_yaml"])
            for f in sorted(Path(d).iterdir()):
                zf.write(f, arcname=f"report/{f.name}")
        return f"{self.protocol.name}-report-{time.strftime('%Y%m%d-%H%M%S')}.zip", buf.getvalue()

    def _sync_others(self) -> None:
        """Participants that other servers on this database run (or ran) are listed too,
        with the server that holds them."""
        holders = {r["pid"]: r["owner"] for r in self.store.read.leases(self.study.study_id) if r["expires"] > time.time()}
        with self._lock:
            local = set(self._sessions)
        for p in self.store.read.participants(self.study.study_id, simulated=False):
            if p["pid"] in local:
                continue
            holder = holders.get(p["pid"])
            self.registry.update(p["pid"], state=p["status"], connection=f"on {holder}" if holder else "offline")

    def _summarise_loop(self, every_s: float = 3.0) -> None:
        while not self._closed.wait(every_s):
            try:
                self._sync_others()
                self.registry.set_summary(self.summary())
            except Exception as exc:  # the summary is a convenience: never stop the study for it
                self.registry.set_summary(None)
                print(f"ase-study serve: live summary failed: {type(exc).__name__}: {exc}", file=sys.stderr)

    def summary(self) -> dict | None:
        """Means per condition so far of the domain's first measures (each real participant's
        mean, averaged), and how many participants are done; None before any episode."""
        study_id, plugin = self.study.study_id, self.study.plugin
        people = {p["id"]: p for p in self.store.read.participants(study_id, simulated=False)}
        if not people:
            return None
        eps = [e for e in self.store.read.episodes(status="finished") if e["participant_id"] in people and not e["practice"]]
        for e in eps:
            if e["id"] not in self._measured:
                steps = [json.loads(s["measures"]) for s in self.store.read.steps(e["id"])]
                self._measured[e["id"]] = plugin.episode_measures(steps)
        conditions = [c for c in plugin.condition_names() if any(e["condition"] == c for e in eps)]
        names = list(plugin.analysis.measures or (self._measured[eps[0]["id"]] if eps else ()))[:4]
        measures = {}
        for name in names:
            per: dict[str, dict[int, list[float]]] = {}
            for e in eps:
                v = self._measured[e["id"]].get(name)
                if isinstance(v, (int, float)) and v == v:
                    per.setdefault(e["condition"], {}).setdefault(e["participant_id"], []).append(float(v))
            if per:  # a measure nobody has (a person's belief) gets no row
                measures[plugin.analysis.label(name)] = {
                    c: round(sum(sum(v) / len(v) for v in by.values()) / len(by), 4) for c, by in per.items()
                }
        return {
            "done": sum(p["status"] == "finished" for p in people.values()),
            "participants": len(people),
            "episodes": len(eps),
            "conditions": conditions,
            "measures": measures,
        }

    # -- lifetime -----------------------------------------------------------------
    def print_urls(self, file=None) -> None:
        file = file or sys.stdout
        print(f"study {self.protocol.name!r} ({self.protocol.domain}), data in {self.store.path}", file=file)
        self.server.print_urls(file=file)
        if not is_loopback(self.host):
            print(
                f"ase-study serve: warning: --host {self.host} serves plain HTTP to other machines: links, the "
                "experimenter token and every answer cross the network unencrypted. Serve behind TLS (a reverse "
                'proxy such as Caddy or nginx on this machine, --host 127.0.0.1; see the README, "Serving beyond '
                'this machine").',
                file=sys.stderr,
                flush=True,
            )

    def close(self) -> None:
        self._closed.set()
        self.server.stop()
        for control in self._controls.values():
            control.abort()
        self.study.retrainer.shutdown()
        self.store.close()

    def __enter__(self) -> StudyApp:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def is_loopback(host: str) -> bool:
    """Whether ``host`` names only this machine (127.0.0.0/8, ::1, localhost)."""
    import ipaddress

    try:
        addrs = {info[4][0] for info in socket.getaddrinfo(host, None)}
        return bool(addrs) and all(ipaddress.ip_address(a.split("%")[0]).is_loopback for a in addrs)
    except (socket.gaierror, ValueError):
        return False


def check_can_listen(host: str, port: int) -> None:
    """Refuse, before anything starts, a host that is not an address of this machine or a
    port that is taken (viser would hang, or move to another port silently)."""
    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)
    except socket.gaierror as exc:
        raise OSError(f"--host {host}: not a known host name or address ({exc.strerror})") from None
    family, kind, proto, _, addr = infos[0]
    with socket.socket(family, kind, proto) as sock:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            sock.bind(addr)
        except OSError as exc:
            if exc.errno == errno.EADDRINUSE:
                raise OSError(f"--port {port} is already in use on {host}; choose another with --port") from None
            raise OSError(
                f"--host {host}: cannot listen on {host}:{port} ({exc.strerror}); use an address of this machine, e.g. 127.0.0.1 or 0.0.0.0"
            ) from None


def wait_prepared(app: StudyApp, poll_s: float = 0.5) -> None:
    """Until the domain is prepared (its progress is logged meanwhile) or the study stopped."""
    if app.wait_ready(poll_s):
        return
    log(f"preparing {app.protocol.domain} before admitting participants; the links follow when it is done")
    while not app.wait_ready(poll_s) and app.fatal is None:
        pass


def serve_forever(app: StudyApp, *, prepare_first: bool = True) -> None:
    """Serve until Ctrl-C or SIGTERM; every step is already stored, so stopping loses nothing.
    ``prepare_first``: the participant links are printed only once the domain is prepared
    (e.g. MNIST's networks trained), so nobody is admitted to a long wait; progress goes to
    the terminal meanwhile."""

    def _terminate(signum, frame):
        raise KeyboardInterrupt

    # both set here: a process started in the background by a non-interactive shell (nohup,
    # `cmd &`, many CI runners) inherits SIGINT ignored, and Ctrl-C would not stop it
    signal.signal(signal.SIGTERM, _terminate)
    signal.signal(signal.SIGINT, _terminate)
    try:
        if prepare_first:
            wait_prepared(app)
        app.print_urls()
        while app.fatal is None:
            time.sleep(0.5)
    except KeyboardInterrupt:
        print("stopping; every step so far is stored", file=sys.stderr)
    finally:
        app.close()
    if app.fatal is not None:
        raise app.fatal
