"""`SessionsHost`: the participants' sessions of one served study, one thread per pid.

Every tab that says hello with a participant id gets a `SessionRunner` in a thread of its
own. Closing the tab pauses the participant; coming back within ``reconnect_grace_s``
continues the very step that was waiting (the tab attaches to the same
`BrowserParticipant`, see `StudyServer`). After that the episode in progress is kept,
marked aborted, and the participant resumes on return at the first unfinished episode of
their schedule, as the protocol says (same seed or a fresh one).

While the store's database is away (`sessions.store.outage`: a PostgreSQL server
restarting, a full disk), nobody new is admitted: a new participant waits on a "paused"
page and starts when it is back. A session whose store call has waited more than
`HELD_S` is shown the pause (a banner over the task, or the paused page in place of the
page it was on, put back afterwards): its step is retried by the store, never lost.

A tab can come back while its old session is still ending (its episode already marked
aborted, its lease not yet released). Such a tab is not left on the old session's last
page: the session that ends by a disconnect checks, under the same lock that admits new
sessions, whether a tab is attached again, and starts the next session for it then.
"""

from __future__ import annotations

import contextlib
import json
import threading
import time
import traceback

from sessions.run.runner import SessionAborted, SessionControl, SessionRunner
from sessions.store import LeaseHeld, ParticipantIdInUse, StoreError
from study_app.participation.feedback import episode_feedback
from study_app.participation.participant import ParticipantAborted, ParticipantDisconnected
from study_app.participation.status import StatusRegistry
from study_app.serving.admission import Admission
from study_app.serving.capacity import Capacity
from study_app.serving.experimenter import ExperimenterDesk
from study_app.serving.lifetime import Lifetime, log
from study_app.serving.preparation import Preparation
from study_app.web.links import completion_url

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
STOPPED = "The study has stopped. Please tell the experimenter."
PAUSED_TITLE = "Paused for a moment"
PAUSED_TEXT = (
    "The study is paused for a moment while the server saves your answers. Please wait and keep this window "
    "open: it goes on by itself, and nothing you did is lost."
)
ARRIVAL_TEXT = "The study is paused for a moment. Please wait and keep this window open: it starts by itself."
PAUSED_BANNER = "Paused for a moment: please wait, the study goes on by itself"
HELD_S = 1.0
"""A session whose store call has waited this long is shown the pause."""
FULL_TITLE = "The study is full"
FULL_TEXT = (
    "Sorry, the study is full right now, so it cannot start for you yet. Nothing has been recorded. "
    "Please try again in a few minutes: reload this page, or open your link again."
)
FULL_PLATFORM = {
    "prolific": (
        "You can keep this study open on Prolific and come back with the same link in a few minutes. "
        "If you cannot wait, you can return the study on Prolific instead.",
        "Return the study to Prolific",
    ),
    "mturk": (
        "You can keep this HIT and come back with the same link in a few minutes. If you cannot wait, "
        "you can return the HIT on Mechanical Turk instead.",
        "Return the HIT",
    ),
}


class SessionsHost:
    def __init__(
        self,
        study,
        registry: StatusRegistry,
        lifetime: Lifetime,
        preparation: Preparation,
        desk: ExperimenterDesk,
        participant,
        *,
        require_start: bool = False,
        capacity: Capacity | None = None,
    ):
        """``participant(pid)``: the server's `BrowserParticipant` for ``pid`` (or None).
        ``capacity``: who may start now (None: everyone)."""
        self.study = study
        self.store = study.store
        self.protocol = study.protocol
        self.registry = registry
        self.lifetime = lifetime
        self.preparation = preparation
        self.admission = Admission(study, registry)
        self.desk = desk
        self.participant = participant
        self.require_start = require_start
        self.capacity = capacity
        self._lock = threading.Lock()
        self._live: dict[str, threading.Thread] = {}  # pid -> its session, until that session has ended
        self._controls: dict[str, SessionControl] = {}
        self._ran: set[str] = set()  # every pid that had a session on this server
        self._held: dict[str, tuple | None] = {}  # pid -> the page the pause replaced (None: a banner over the task)
        lifetime.on_fatal(self.abort_all)
        lifetime.on_store(self.on_store)

    def local_pids(self) -> set[str]:
        with self._lock:
            return set(self._ran)

    def abort_all(self) -> None:
        for control in list(self._controls.values()):
            control.abort()

    def stop(self, timeout_s: float) -> None:
        """The server stops: every session ends now (a waiting step or page gives up at once,
        the episode in progress is kept as aborted, as on any interruption, not as the
        experimenter's abort); up to ``timeout_s`` for their last writes to reach the store."""
        with self._lock:
            live = dict(self._live)
        self.abort_all()
        for pid in live:
            p = self.participant(pid)
            if p is not None:
                p.tab.stop()
        deadline = time.monotonic() + timeout_s
        for thread in live.values():
            thread.join(max(0.0, deadline - time.monotonic()))

    # -- sessions ---------------------------------------------------------------------------
    def on_participant(self, participant, resumed: bool) -> None:
        """`StudyServer.on_participant`: a tab identified itself with a pid."""
        with self._lock:
            if participant.pid in self._live:
                log(f"participant {participant.pid} is back")
                return  # the tab came back: the waiting call carries on (or the ending session starts the next)
            if self.capacity is not None:
                why = self.capacity.refusal(len(self._live))
                if why and not self._finished(participant.pid):
                    self._turn_away(participant, why)
                    return
            status = self.registry.get(participant.pid)
            if status is not None and status.state == "turned away":  # back, and a place is free
                self.registry.update(participant.pid, state="joined", note="")
            self._start(participant, resumed)
            if self.capacity is not None:
                self.capacity.set_playing(len(self._live))

    def _finished(self, pid: str) -> bool:
        """Whether ``pid`` has finished the study (their session only says so: never full)."""
        row = self.store.read.participant(self.study.study_id, pid)
        return row is not None and row["status"] == "finished"

    def _turn_away(self, participant, why: str) -> None:
        """The study is full or overloaded: the "come back later" page; nothing is stored
        (no participant row, no event), so the same link starts them later."""
        pid = participant.pid
        log(f"participant {pid} turned away: {why}")
        self.registry.update(pid, state="turned away", note=f"the study was full ({why}); asked to come back later")
        text, link = FULL_PLATFORM.get(self.protocol.links, ("", ""))
        url = self.protocol.full_url or (self.protocol.consent.declined_url if self.protocol.consent else None)
        url = completion_url(url, pid, participant.ids) if url and link else None
        participant.show_full(FULL_TITLE, FULL_TEXT + ("\n\n" + text if text else ""), url=url, link=link)

    def _start(self, participant, resumed: bool) -> None:
        """A new session for ``participant`` (with the lock held)."""
        pid = participant.pid
        log(f"participant {pid} joined" + (" (again)" if resumed else ""))
        control = SessionControl()
        self._controls[pid] = control
        thread = threading.Thread(target=self._session, args=(participant, control), name=f"ase-session-{pid}", daemon=True)
        self._live[pid] = thread
        self._ran.add(pid)
        thread.start()

    def _session(self, participant, control: SessionControl) -> None:
        disconnected = False
        try:
            disconnected = self._run(participant, control)
        finally:
            with self._lock:
                self._live.pop(participant.pid, None)
                if disconnected and participant.connected and not self.lifetime.closed.is_set():
                    self._start(participant, True)  # a tab came back while this session was ending
                if self.capacity is not None:
                    self.capacity.set_playing(len(self._live))

    def _run(self, participant, control: SessionControl) -> bool:
        """One session, to its end; True when it ended because the tab went away."""
        pid = participant.pid
        if self.lifetime.fatal is not None:
            participant.show_message(STOPPED, title="Sorry")
            return False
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
            if not self._await_store(participant):
                return False
            try:
                runner = SessionRunner(self.study, pid, participant, realtime=True, control=control, on_status=on_status)
            except ParticipantIdInUse as exc:
                row = self.store.read.participant(self.study.study_id, pid)
                log(f"participant {pid} came back after finishing: {exc}")
                if row is not None and row["status"] == "finished":
                    participant.show_done(FINISHED_TEXT, title=FINISHED_TITLE)
                else:
                    participant.show_done(USED_TEXT, title=USED_TITLE)
                return False
            except LeaseHeld as exc:
                self.registry.update(pid, state="refused", note=str(exc))
                participant.show_message(
                    "This participant ID is in use in another session right now. Please close this tab, or tell the experimenter.",
                    title="Already open",
                )
                return False
            position["episodes"] = sum(1 for it in runner.schedule if it.kind == "episode")
            if participant.aborted or (runner.row is not None and runner.row["status"] == "aborted"):
                self.registry.update(pid, state="aborted")
                participant.show_refusal(
                    "Session ended",
                    "The experimenter has ended this session. If you think this is a mistake, please tell the experimenter.",
                    page_id="aborted",
                )
                return False
            if runner.recovered:
                self.registry.update(pid, note=f"{runner.recovered} interrupted episode(s) kept as aborted")
            runner.watch = lambda assistant, t, info, options: self.desk.on_show(pid, assistant, t, info, options)
            self.preparation.hold(participant)
            if not self.admission.admit(participant):
                return False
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
            return True
        except StoreError as exc:  # vanished, or unreachable past the limit (or the server closing under it)
            if self.lifetime.closed.is_set():
                return False
            self.lifetime.stop(exc)
            self.registry.update(pid, state="stopped", note=str(exc))
            participant.show_message(STOPPED, title="Sorry")
        except SessionAborted:
            if self.lifetime.closed.is_set() and self.lifetime.fatal is None:  # the server stops: not the experimenter's abort
                log(f"participant {pid} stopped with the server; the data up to there are kept")
                return False
            if self.lifetime.fatal is not None:
                self.registry.update(pid, state="stopped", note=str(self.lifetime.fatal))
                participant.show_message(STOPPED, title="Sorry")
                return False
            self._aborted(participant)
        except Exception as exc:  # keep serving everyone else; the data up to here are stored
            if self.lifetime.closed.is_set():  # the server is shutting down under this session: nothing to report
                return False
            self.lifetime.errors.append(exc)
            traceback.print_exc()
            self.registry.update(pid, state="error", note=f"{type(exc).__name__}: {exc}")
            participant.show_message("Something went wrong. Please tell the experimenter.", title="Sorry")
        finally:
            with contextlib.suppress(Exception):  # run() releases it too; not every path gets there
                self.store.leases.release(self.study.study_id, pid)
        return False

    # -- a database away ---------------------------------------------------------------------
    def _await_store(self, participant) -> bool:
        """A new session waits on the paused page while the store's database is away (nobody
        is admitted onto a full disk or a database that is gone); False when the study
        stopped meanwhile."""
        avail = self.store.availability
        if avail.up:
            return True
        pid = participant.pid
        log(f"participant {pid} waits: the database is away")
        self.registry.update(pid, state="waiting for the database")
        participant.show_message(ARRIVAL_TEXT, title=PAUSED_TITLE, busy=True, page_id="paused")
        while not avail.up:
            if self.lifetime.fatal is not None:
                participant.show_message(STOPPED, title="Sorry")
                return False
            if self.lifetime.closed.wait(0.1):
                return False
        log(f"participant {pid} starts: the database is back")
        self.registry.update(pid, state="starting")
        return True

    def on_store(self) -> None:
        """`Lifetime.on_store`: a session whose store call has waited `HELD_S` is shown the
        pause; one no longer held gets back what it was shown."""
        avail, now = self.store.availability, time.time()
        with self._lock:
            live = [(pid, thread.ident) for pid, thread in self._live.items()]
        for pid in set(self._held) - {pid for pid, _ in live}:  # its session ended meanwhile
            self._held.pop(pid, None)
        for pid, ident in live:
            p = self.participant(pid)
            if p is None:
                continue
            since = avail.waiting_since(ident)
            if since is not None and now - since >= HELD_S:
                self._pause(p, since)
            elif pid in self._held:
                self._unpause(p)

    def _pause(self, p, since: float) -> None:
        tab = p.tab
        with tab.cv:
            if p.pid not in self._held:
                if tab.page_id == "task":
                    self._held[p.pid] = None
                    tab.held.release_all()  # a real-time game waits for a fresh key press after it (start_on_key)
                    tab.interrupted_at = tab.clock.monotonic()
                else:
                    self._held[p.pid] = tab.page
                    p.show_message(PAUSED_TEXT, title=PAUSED_TITLE, busy=True, page_id="paused")
                self.registry.update(p.pid, note=f"waiting for the database since {time.strftime('%H:%M:%S', time.localtime(since))}")
            if self._held[p.pid] is None and tab.page_id == "task":
                tab.set_banner(PAUSED_BANNER)

    def _unpause(self, p) -> None:
        tab = p.tab
        with tab.cv:
            page = self._held.pop(p.pid)
            if page is None and tab.banner == PAUSED_BANNER:
                tab.set_banner(None)
            elif page is not None and tab.page_id == "paused":  # nothing new was shown meanwhile: back to it
                tab.page = page
                tab.render_page()
                tab.status(page=page[0])
            self.registry.update(p.pid, note="")

    def _configure(self, participant, control: SessionControl) -> None:
        """The protocol's pages around the episodes (block intros, breaks, per-episode feedback,
        which answers are confirmed), its end of session (debrief, completion code, redirect
        URL), and where the experimenter's pause and abort go on to (the session's control)."""
        proto, pages = self.protocol, participant.interludes
        participant.tab.on_control = lambda command: getattr(control, command)()
        participant.confirm_task = proto.confirm.task
        participant.confirm_questionnaire = proto.confirm.questionnaire
        pages.block_intros = {b.name: b.intro for b in proto.blocks if b.intro}
        if proto.breaks is not None:
            pages.break_every, pages.break_text = proto.breaks.every, proto.breaks.text
        feedback_blocks = {b.name for b in proto.blocks if b.feedback}
        if feedback_blocks:
            pages.feedback = lambda: self._feedback(participant.pid, feedback_blocks)
        pages.debrief = proto.debrief
        if proto.completion is not None:
            pages.completion_code = proto.completion.code
            pages.redirect_url = completion_url(proto.completion.url, participant.pid, participant.ids) if proto.completion.url else None
            pages.redirect_after_s = proto.completion.redirect_after_s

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

    def _aborted(self, participant) -> None:
        """The experimenter aborted: kept as aborted in the store (so a reload is told so)
        until the experimenter resumes the session."""
        pid = participant.pid
        row = self.store.read.participant(self.study.study_id, pid)
        if row is not None and row["status"] != "finished":
            self.store.set_participant_status(row["id"], "aborted")
        self.registry.update(pid, state="aborted", ended=time.time())
        participant.show_refusal("Session ended", "The experimenter has ended this session. Thank you.", page_id="aborted")

    # -- the experimenter's commands ------------------------------------------------------------
    def on_command(self, pid: str, command: str) -> None:
        """`StatusRegistry.on_command`. Pause, resume and abort of a running session reach its
        `SessionControl` through the participant (`TabController.control`): one path. Here
        only what needs the store."""
        if command == "unabort":
            self._unabort(pid)
            return
        with self._lock:
            running = pid in self._live
        if command == "abort" and not running:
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
        p = self.participant(pid)
        if p is not None:
            p.tab.control("unabort")
            if p.connected:
                self.on_participant(p, True)
