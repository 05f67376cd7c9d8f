"""`ase-study serve`: a protocol, its store and the browser server, wired together.

Every tab that says hello with a participant id gets a `SessionRunner` in a thread of its
own (one per pid). Closing the tab pauses the participant; coming back within
``reconnect_grace_s`` continues the very step that was waiting. After that the episode in
progress is kept, marked aborted, and the participant resumes on return at the first
unfinished episode of their schedule, as the protocol says (same seed or a fresh one).
"""

from __future__ import annotations

import base64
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

from sessions.export import MANIFEST, write_tables
from sessions.protocol import parse_protocol, read_protocol_text
from sessions.runner import SessionAborted, SessionControl, SessionRunner, Study
from sessions.store import LeaseHeld, ParticipantIdInUse, Store, StoreVanished
from study_app.participant import ParticipantDisconnected
from study_app.server import StudyServer


class StudyApp:
    """``watch_s``: how often the store's file is checked (`Store.check_file`); a vanished
    or replaced database stops the study: every session ends, the experimenter's page says
    why, and `serve_forever` raises the error (``ase-study serve`` exits non-zero)."""

    def __init__(self, protocol_path: str | Path, db: str | Path, *, host: str = "127.0.0.1", port: int = 0,
                 token: str | None = None, require_start: bool = False, reconnect_grace_s: float = 60.0,
                 participant_options: dict | None = None, watch_s: float = 2.0):
        path = Path(protocol_path)
        text = read_protocol_text(path)
        self.protocol = parse_protocol(text, path)
        check_can_listen(host, port)  # before the store: a failed start leaves no database behind
        self.store = Store(db)
        try:
            self.study = Study(self.protocol, self.store, text)
            self.require_start = require_start
            options = {"reconnect_grace_s": reconnect_grace_s, **(participant_options or {})}
            self.server = StudyServer(host, port, title=self.protocol.description or self.protocol.name,
                                      token=token, participant_options=options, pid_allowed=self.protocol.allows)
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
        for v in self.store.model_versions(self.study.study_id):
            self.registry.add_params(v["id"], json.loads(v["params"]), note=f"{len(json.loads(v['trained_on']))} episodes")
        for p in self.store.participants(self.study.study_id, simulated=False):
            self.registry.update(p["pid"], state=p["status"], connection="offline")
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
        try:
            self.study.plugin.prepare(self.study.options(self.protocol.options),
                                      lambda fraction, stage: self.registry.set_training(fraction, f"preparing {name}: {stage}"))
            self.registry.set_training(None)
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
                return  # the tab came back: the waiting call carries on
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
        try:
            runner = SessionRunner(self.study, pid, participant, realtime=True, control=control,
                                   on_status=self.registry.on_status)
        except ParticipantIdInUse as exc:
            participant.show_closing(f"{exc}. If you think this is a mistake, please tell the experimenter.",
                                     title="Already finished")
            return
        except LeaseHeld as exc:
            self.registry.update(pid, state="refused", note=str(exc))
            participant.show_message("This participant ID is in use in another session right now. "
                                     "Please close this tab, or tell the experimenter.", title="Already open")
            return
        if runner.recovered:
            self.registry.update(pid, note=f"{runner.recovered} interrupted episode(s) kept as aborted")
        runner.watch = lambda assistant, t, info, options: self._on_show(runner, assistant, t, info, options)
        try:
            if not self._ready.is_set():
                participant.show_message("The study is being prepared and will start in a moment.", title="Please wait")
                self._ready.wait()
            if self.require_start:
                participant.show_message("Please wait: the experimenter will start the session.", title="Welcome")
                participant.wait_for_start()
            runner.run()
        except ParticipantDisconnected as exc:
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
            self.registry.update(pid, state="aborted")
            participant.show_closing("The experimenter has ended this session. Thank you.", title="Session ended")
        except Exception as exc:  # keep serving everyone else; the data up to here are stored
            self.errors.append(exc)
            traceback.print_exc()
            self.registry.update(pid, state="error", note=f"{type(exc).__name__}: {exc}")
            participant.show_message("Something went wrong. Please tell the experimenter.", title="Sorry")

    def _command(self, pid: str, command: str) -> None:
        control = self._controls.get(pid)
        if control is None:
            return
        {"pause": control.pause, "resume": control.resume, "abort": control.abort, "start": lambda: None}[command]()

    # -- experimenter -------------------------------------------------------------
    def _on_training(self, event: dict) -> None:
        if event["state"] == "started":
            self.registry.set_training(0.0, f"fitting the user model for {event['pid']} on {event['episodes']} episodes")
        elif event["state"] == "progress":
            self.registry.set_training(event["fraction"], f"fitting the user model for {event['pid']}: {event['stage']}")
        elif event["state"] == "finished":
            self.registry.set_training(None)
            self.registry.add_params(event["version"], event["params"], note=f"{event['pid']}, {event['seconds']:.1f} s")
        else:
            self.registry.set_training(None, f"fit for {event['pid']} failed (tried again on the next request): {event.get('error')}")

    def _download(self) -> tuple[str, bytes]:
        """Every table as CSV from one snapshot, zipped in memory, its manifest last."""
        buf = io.BytesIO()
        with tempfile.TemporaryDirectory() as d, zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
            write_tables(self.store, Path(d))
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
            why = ("this condition keeps no beliefs" if beliefs is None else "this domain has no belief picture")
            self.registry.set_belief({"pid": runner.pid, "t": t, "condition": condition, "png_b64": None, "kl": [],
                                      "note": f"{condition}: {why}."})
            return
        own, user = (np.asarray(b, dtype=float) for b in beliefs)
        p = np.exp(own)
        with np.errstate(invalid="ignore", divide="ignore"):
            value = float(np.sum(np.where(p > 0, p * (own - user), 0.0)))
        buf = io.BytesIO()
        Image.fromarray(np.asarray(image, dtype=np.uint8)).save(buf, format="PNG")
        self.registry.set_belief({"pid": runner.pid, "t": t, "condition": condition,
                                  "png_b64": base64.b64encode(buf.getvalue()).decode("ascii"),
                                  "kl": kl + [value if np.isfinite(value) else None]})

    def _report(self) -> tuple[str, bytes]:
        """The analysis report of the real participants so far (``ase-study analyze``), zipped."""
        from sessions.analysis import StudyAnalysis
        from sessions.report import build_report
        from sessions.report_html import write_report

        analysis = StudyAnalysis(self.store, self.protocol.name, simulated=False)
        if not analysis.episodes():
            raise ValueError("no finished episode of a real participant yet")
        buf = io.BytesIO()
        with tempfile.TemporaryDirectory() as d, zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
            write_report(build_report(analysis), Path(d), analysis.study["protocol_yaml"])
            for f in sorted(Path(d).iterdir()):
                zf.write(f, arcname=f"report/{f.name}")
        return f"{self.protocol.name}-report-{time.strftime('%Y%m%d-%H%M%S')}.zip", buf.getvalue()

    def _summarise_loop(self, every_s: float = 3.0) -> None:
        while not self._closed.wait(every_s):
            try:
                self.registry.set_summary(self.summary())
            except Exception as exc:  # the summary is a convenience: never stop the study for it
                self.registry.set_summary(None)
                print(f"ase-study serve: live summary failed: {type(exc).__name__}: {exc}", file=sys.stderr)

    def summary(self) -> dict | None:
        """Means per condition so far of the domain's first measures (each real participant's
        mean, averaged), and how many participants are done; None before any episode."""
        study_id, plugin = self.study.study_id, self.study.plugin
        people = {p["id"]: p for p in self.store.participants(study_id, simulated=False)}
        if not people:
            return None
        eps = [e for e in self.store.episodes(status="finished") if e["participant_id"] in people and not e["practice"]]
        for e in eps:
            if e["id"] not in self._measured:
                steps = [json.loads(s["measures"]) for s in self.store.steps(e["id"])]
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
                    c: round(sum(sum(v) / len(v) for v in by.values()) / len(by), 4) for c, by in per.items()}
        return {"done": sum(p["status"] == "finished" for p in people.values()), "participants": len(people),
                "episodes": len(eps), "conditions": conditions, "measures": measures}

    # -- lifetime -----------------------------------------------------------------
    def print_urls(self, file=None) -> None:
        file = file or sys.stdout
        print(f"study {self.protocol.name!r} ({self.protocol.domain}), data in {self.store.path}", file=file)
        self.server.print_urls(file=file)

    def close(self) -> None:
        self._closed.set()
        self.server.stop()
        for control in self._controls.values():
            control.abort()
        self.study.retrainer.shutdown()
        self.store.close()

    def __enter__(self) -> "StudyApp":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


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
            raise OSError(f"--host {host}: cannot listen on {host}:{port} ({exc.strerror}); "
                          f"use an address of this machine, e.g. 127.0.0.1 or 0.0.0.0") from None


def serve_forever(app: StudyApp) -> None:
    """Serve until Ctrl-C or SIGTERM; every step is already stored, so stopping loses nothing."""

    def _terminate(signum, frame):
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, _terminate)
    app.print_urls()
    try:
        while app.fatal is None:
            time.sleep(0.5)
    except KeyboardInterrupt:
        print("stopping; every step so far is stored", file=sys.stderr)
    finally:
        app.close()
    if app.fatal is not None:
        raise app.fatal
