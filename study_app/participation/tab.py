"""`TabController`: one participant's tab, whichever tab is attached, and what it shows.

It holds everything the browser's events change (under one condition variable: viser runs
callbacks concurrently, see the notes): the attached view, visibility, held keys and
presses, clicks, the page and the frame on screen, and the experimenter's pause and abort.
The participant's calls (`study_app.participation.participant`) block on it from the runner's thread;
the tab's events arrive on viser's callback threads (``attach``, ``detach``,
``handle_events``).

Pause and abort have one control path: the experimenter's command reaches
`TabController.pause` / ``abort`` (through `StudyServer`), which changes what the tab
shows and what blocked calls do, and hands the same command on to ``on_control`` (the
session runner's `SessionControl`, set by `StudyApp`).
"""

from __future__ import annotations

import threading
from collections import deque
from collections.abc import Callable, Sequence

from study_app.participation.status import StatusRegistry
from study_app.participation.step_timer import Clock, SystemClock
from study_app.web import pages
from study_app.web.keys import GIF_1PX, BrowserEvent, HeldKeys, KeyEvent


class ParticipantDisconnected(ConnectionError):
    """The participant's tab closed (or lost its connection) and did not come back in time.

    ``during`` names the call that was waiting (``act``, ``answer_task``, ...). Whatever the
    runner already stored is complete up to the last step that returned.
    """

    def __init__(self, pid: str, during: str, message: str | None = None):
        self.pid = pid
        self.during = during
        super().__init__(message or f"participant {pid!r} disconnected while the study waited in {during}()")


class ParticipantAborted(ParticipantDisconnected):
    """The experimenter aborted this participant (a kind of disconnect: stop, keep the data)."""

    def __init__(self, pid: str, during: str):
        super().__init__(pid, during, f"participant {pid!r} was aborted by the experimenter during {during}()")


POLL_S = 0.25
"""Blocked calls wake at least this often (to notice a deadline on the clock)."""

ENDED_PAGES = frozenset({"closing", "declined", "full", "refused", "aborted", "screening_refused", "invalid", "replaced"})
"""Pages after which the tab's life is not the session's any more (finished, declined, turned
away, aborted): no session event is recorded while one of them is on screen."""


class TabController:
    def __init__(
        self,
        pid: str,
        *,
        registry: StatusRegistry | None = None,
        title: str = "Study",
        reconnect_grace_s: float = 0.0,
        min_dwell_s: float = 0.4,
        clock: Clock | None = None,
        on_event: Callable[[str, str, dict], None] | None = None,
    ):
        """``on_event(pid, kind, data)``: the session's life (reload, back_forward, takeover,
        hidden, disconnected, reconnected), called once per event, never per step, outside
        the tab's lock (see `study_app.serving.life_events`)."""
        self.pid = pid
        self.on_event = on_event
        self._events: list[tuple[str, dict]] = []  # noted under the lock, handed on after it
        self._left: tuple[str, float] | None = None  # (why, when) the last tab went
        self._hidden_at: float | None = None
        self.registry = registry
        self.title = title
        self.clock = clock or SystemClock()
        self.reconnect_grace_s = float(reconnect_grace_s)
        self.min_dwell_s = float(min_dwell_s)
        self.cv = threading.Condition(threading.RLock())
        self.client: dict = {}  # what the tab reported: w, h (window), touch (touch-only), fine (a fine pointer)
        self.on_control: Callable[[str], None] | None = None
        self.view = None
        self.lost_at: float | None = None
        self.visible = True
        self.aborted = False
        self.stopped = False  # the server is stopping: every waiting call gives up now
        self.paused = False
        self.interrupted_at: float | None = None  # a real-time episode was interrupted (hidden, gone, paused)
        self.started = threading.Event()
        self.held = HeldKeys()
        self.capture: list[str] = []
        self.presses: deque[KeyEvent] = deque(maxlen=256)
        self.key_log: list[KeyEvent] = []
        self.probe_keys: deque[KeyEvent] = deque(maxlen=16)
        self.probe_got: dict[int, float] = {}
        self.probe_sent: dict[int, float] = {}
        self._ui: deque[BrowserEvent] = deque(maxlen=64)
        self._rid = 0
        self.request: str | None = None  # the id of the answer the page waits for
        self.page: tuple | None = None  # (page id, render, keys, redirect)
        self.progress: tuple[int | None, int | None, str] = (None, None, "")
        self.fid = 0  # frame ids grow over the whole session
        self.frame_url = GIF_1PX
        self.frame_speech: str | None = None
        self.status_text = ""
        self.banner: str | None = None

    # -- what the tab shows -------------------------------------------------------------
    @property
    def page_id(self) -> str | None:
        return self.page[0] if self.page else None

    @property
    def held_keys(self) -> tuple[str, ...]:
        """The keys held down right now (read under the lock: the tab's events change them)."""
        with self.cv:
            return self.held.keys

    def status(self, **fields) -> None:
        if self.registry is not None:
            self.registry.update(self.pid, **fields)

    def new_rid(self, kind: str) -> str:
        self._rid += 1
        self.request = f"{kind}{self._rid}"
        return self.request

    def show(
        self, page_id: str, render: Callable[[], str], keys: Sequence[str] = (), redirect: tuple[str | None, float] | None = None
    ) -> float:
        """Draw a page (now, and on every tab that attaches later); the clock's time."""
        self.page = (page_id, render, tuple(keys), redirect)
        self._ui.clear()
        self.render_page()
        self.status(page=page_id)
        return self.clock.monotonic()

    def render_page(self) -> None:
        if self.view is not None and self.page is not None:
            page_id, render, keys, redirect = self.page
            extra = {"go": redirect} if redirect and redirect[0] else {}  # views without redirects need not know it
            self.view.set_page(render(), keys=keys, page_id=page_id, dwell_ms=int(self.min_dwell_s * 1000), **extra)

    def set_progress(self, done: int, total: int, label: str = "") -> None:
        self.progress = (int(done), int(total), label)
        if self.view is not None:
            self.view.set_header(done, total, label, title=self.title)

    def push_frame(self, url: str, fid: int, speech: str | None = None) -> None:
        self.fid, self.frame_url, self.frame_speech = fid, url, speech
        if self.view is not None:
            if speech:  # said once per frame (the browser skips a frame id it has said)
                self.view.push_frame(url, fid, self.status_text, speech=speech)
            else:
                self.view.push_frame(url, fid, self.status_text)

    def set_banner(self, text: str | None) -> None:
        if text != self.banner:
            self.banner = text
            self.render_page()
            if self.view is not None:
                self.view.push_frame(self.frame_url, self.fid, self.status_text)

    # -- waiting ----------------------------------------------------------------------------
    def wait(self, timeout: float = POLL_S) -> None:
        self.cv.wait(timeout)

    def require_view(self, during: str) -> float:
        """Raise if aborted or the server stops; if no tab is attached, wait up to the grace
        for one. Seconds waited."""
        if self.aborted:
            raise ParticipantAborted(self.pid, during)
        if self.stopped:
            raise ParticipantDisconnected(self.pid, during, f"the server stopped while participant {self.pid!r} was in {during}()")
        if self.view is not None:
            return 0.0
        t0 = self.clock.monotonic()
        deadline = (self.lost_at if self.lost_at is not None else t0) + self.reconnect_grace_s
        while self.view is None:
            remaining = deadline - self.clock.monotonic()
            if remaining <= 0:
                raise ParticipantDisconnected(self.pid, during)
            self.cv.wait(min(remaining, POLL_S))
            if self.aborted:
                raise ParticipantAborted(self.pid, during)
            if self.stopped:
                raise ParticipantDisconnected(self.pid, during, f"the server stopped while participant {self.pid!r} was in {during}()")
        return self.clock.monotonic() - t0

    def await_ui(self, rids: set[str], during: str, shown_at: float) -> BrowserEvent:
        """The next click on this page (one of ``rids``)."""
        while True:
            self.require_view(during)
            while self._ui:
                ev = self._ui.popleft()
                # the buttons are enabled after min_dwell_s in the browser; this is a backstop
                if ev.data.get("r") in rids and ev.received - shown_at >= 0.5 * self.min_dwell_s:
                    return ev
            self.cv.wait(POLL_S)

    # -- the experimenter's commands: one path for pause and abort ---------------------------
    def control(self, command: str) -> None:
        """pause, resume, abort, unabort or start: the tab's state now, then ``on_control``."""
        with self.cv:
            if command == "pause":
                self.paused = True
                self.status(paused=True)
            elif command == "resume":
                self.paused = False
                self.status(paused=False)
            elif command == "abort":
                self.aborted = True
                self.show("aborted", lambda: pages.message_body("Session ended", "The session has ended. Thank you for taking part."))
                self.status(note="aborted")
            elif command == "unabort":
                self.aborted = False
                self.status(note="")
            elif command == "start":
                self.started.set()
            else:
                raise ValueError(f"unknown command {command!r}")
            self.cv.notify_all()
        forward = self.on_control
        if forward is not None and command in ("pause", "resume", "abort"):
            forward(command)

    def stop(self) -> None:
        """The server is stopping: the call waiting on this tab (a step, a page) gives up at
        once, as if the tab had gone for good (`ParticipantDisconnected`): what was stored
        stays, the episode in progress is kept as aborted."""
        with self.cv:
            self.stopped = True
            self.cv.notify_all()

    # -- the tab (called by StudyServer) -----------------------------------------------------
    def _note(self, kind: str, **data) -> None:
        """Keep a session event for ``on_event`` (with the lock held; `_hand_on` after it)."""
        if self.on_event is not None and self.page_id not in ENDED_PAGES:
            self._events.append((kind, {"page": self.page_id, **data}))

    def _hand_on(self) -> None:
        with self.cv:
            events, self._events = self._events, []
        for kind, data in events:
            if self.on_event is not None:
                self.on_event(self.pid, kind, data)

    def _arrived(self, view) -> None:
        """What brought this tab: a reload, back/forward, another tab taking the session over,
        or the same page coming back after its connection dropped (how long it was away)."""
        nav = (getattr(view, "info", None) or {}).get("nav")
        if self._left is None:
            if nav == "reload":  # reloaded before this server had seen the tab (e.g. after a restart)
                self._note("reload")
            return
        why, at = self._left
        away = {"away_s": round(self.clock.monotonic() - at, 3)}
        if nav in ("reload", "back_forward"):
            self._note(nav, **away)
        elif why == "replaced":
            self._note("takeover", **away)
        else:
            self._note("reconnected", **away)

    def attach(self, view) -> None:
        """A tab said hello with this pid: draw the current state there."""
        try:
            self._attach(view)
        finally:
            self._hand_on()

    def _attach(self, view) -> None:
        with self.cv:
            self._arrived(view)
            self._left, self._hidden_at = None, None
            self.view = view
            self.lost_at = None
            self.visible = True
            self.client.update({k: v for k, v in (getattr(view, "info", None) or {}).items() if v is not None})
            self.held.release_all()
            done, total, label = self.progress
            view.set_header(done, total, label, title=self.title)
            self.render_page()
            if self.page_id == "task":
                if self.frame_speech:  # a tab that comes back hears the current report once
                    view.push_frame(self.frame_url, self.fid, self.status_text, speech=self.frame_speech)
                else:
                    view.push_frame(self.frame_url, self.fid, self.status_text)
            self.status(connection="connected")
            self.cv.notify_all()

    def detach(self, view, reason: str = "disconnected") -> None:
        """The tab closed (or another tab took over): release everything, wake blocked calls."""
        try:
            self._detach(view, reason)
        finally:
            self._hand_on()

    def _detach(self, view, reason: str) -> None:
        with self.cv:
            if view is not self.view:
                return
            self.view = None
            self.lost_at = self.clock.monotonic()
            self._left = (reason, self.lost_at)
            if reason == "disconnected":  # a reload closes the page's connection too: its own row follows on return
                hidden = {} if self._hidden_at is None else {"hidden_s": round(self.lost_at - self._hidden_at, 3)}
                self._note("disconnected", **hidden)
            self._hidden_at = None
            self.held.release_all()
            self._interrupted()
            self.status(connection=reason)
            self.cv.notify_all()

    def _interrupted(self) -> None:
        if self.page_id == "task":
            self.interrupted_at = self.clock.monotonic()

    def handle_events(self, view, events: list) -> None:
        """Events from the attached tab's channel (viser callback thread)."""
        try:
            self._handle_events(view, events)
        finally:
            if self._events:
                self._hand_on()

    def _handle_events(self, view, events: list) -> None:
        with self.cv:
            if view is not self.view:
                return
            for ev in events:
                if isinstance(ev, KeyEvent):
                    self._key(ev)
                elif ev.kind == "blur":
                    self.held.release_all()
                elif ev.kind == "hidden":
                    self.held.release_all()
                    self.visible = False
                    if self._hidden_at is None:
                        self._hidden_at = self.clock.monotonic()
                    self._interrupted()
                    self.status(connection="hidden")
                elif ev.kind == "visible":
                    self.visible = True
                    if self._hidden_at is not None:
                        self._note("hidden", hidden_s=round(self.clock.monotonic() - self._hidden_at, 3))
                        self._hidden_at = None
                    self.status(connection="connected")
                elif ev.kind == "hb":
                    f = ev.data.get("f")
                    behind = self.fid - int(f) if isinstance(f, int) and f >= 0 and self.page_id == "task" else None
                    fps = ev.data.get("fps")
                    self.status(frames_behind=behind, browser_fps=int(fps) if isinstance(fps, int) else None)
                elif ev.kind == "ui":
                    self._ui.append(ev)
                elif ev.kind == "pong":
                    i = ev.data.get("i")
                    if isinstance(i, int) and i in self.probe_sent and i not in self.probe_got:
                        self.probe_got[i] = ev.received
                elif ev.kind == "size":
                    for k in ("w", "h"):
                        if isinstance(ev.data.get(k), int):
                            self.client[k] = ev.data[k]
            self.cv.notify_all()

    def _key(self, ev: KeyEvent) -> None:
        if ev.down and self.page_id == "screening_key":
            self.probe_keys.append(ev)
            return
        if ev.key not in self.capture:
            return
        if ev.down:
            if self.held.press(ev.key, ev.frame):
                self.presses.append(ev)
                self.key_log.append(ev)
        elif self.held.release(ev.key):
            self.key_log.append(ev)
