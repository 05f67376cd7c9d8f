"""A person in a browser tab as a `Participant` of the one step loop.

``BrowserParticipant`` implements ``assistant.base.Participant`` (``reset``, ``act``,
``answer_task``) plus the session hooks the runner calls between episodes
(``show_instructions``, ``answer_questionnaire``, ``show_progress``, ``show_message``,
``show_closing``). Its methods are called from the runner's thread and block there; the
browser's events arrive on viser's callback threads and are handed over under one
condition variable per participant (viser runs callbacks concurrently, see the notes).

A participant outlives its tab: the server attaches whichever tab says hello with its pid.
When the tab goes away, blocked calls wait ``reconnect_grace_s`` for the same pid to come
back (real-time play pauses meanwhile) and then raise `ParticipantDisconnected`, so the
runner keeps the partial episode instead of hanging. With a grace of 0 they raise at once.
A tab that comes back within the grace continues the very call that was waiting: the page
or frame is drawn again and no step is lost.
"""

from __future__ import annotations

import threading
import time
from collections import deque
from typing import Any, Callable, Sequence

import numpy as np

from study_app import pages
from study_app.frames import StepTiming, encode_frame
from study_app.keys import GIF_1PX, BrowserEvent, HeldKeys, KeyEvent, capture_keys, keymap_of
from study_app.status import LagWindow, StatusRegistry

_UNSET: Any = object()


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


def _question_parts(question: Any) -> tuple[str, str, list[tuple[Any, str]]]:
    """(title, prompt, [(value, label)]) of a task question.

    Accepted: an object or dict with ``prompt`` (or ``text``), ``options`` and optional
    ``title``; options a sequence of values, of (value, label) pairs, or a dict value -> label.
    """
    get = (lambda k, d=None: question.get(k, d)) if isinstance(question, dict) else (
        lambda k, d=None: getattr(question, k, d))
    prompt = get("prompt") or get("text") or "What was your task?"
    title = get("title") or "Question"
    raw = get("options")
    if raw is None:
        raise ValueError("a task question needs options")
    if isinstance(raw, dict):
        opts = [(v, str(lbl)) for v, lbl in raw.items()]
    else:
        opts = []
        for o in raw:
            if isinstance(o, (tuple, list)) and len(o) == 2:
                opts.append((o[0], str(o[1])))
            else:
                opts.append((o, str(o)))
    if len(opts) < 2:
        raise ValueError("a task question needs at least two options")
    return str(title), str(prompt), opts


class BrowserParticipant:
    """One participant (one pid) seen through whichever browser tab is attached.

    - ``controls``: the domain's ``Controls`` (keys, legend, realtime, rate_hz, idle_action).
    - ``screen(shown) -> RGB uint8``: draws a shown observation; or ``screen_for_task(task)``
      returning such a function at each ``reset`` (gridnav's screen depends on the goal).
    - ``max_steps``: for "step 5 of 25" / "12 s left" (None: the count alone).
    - ``label``: shown above the frame (e.g. "Episode 2 of 6").
    - ``start_on_key``: real-time episodes wait for a first key press ("press a key to
      start") and again after any pause.
    - ``accept_stale_presses``: turn-based presses made on an older frame count too
      (default: ignored, so a double press is one action on what was seen).
    - ``min_dwell_s``: a page's buttons are enabled only this long after it is drawn (a
      double click on "Continue" does not skip the next page); the server also ignores
      clicks that arrive much earlier.
    """

    def __init__(self, pid: str, *, registry: StatusRegistry | None = None, title: str = "Study",
                 controls=None, screen: Callable[[Any], np.ndarray] | None = None,
                 screen_for_task: Callable[[Any], Callable[[Any], np.ndarray]] | None = None,
                 max_steps: int | None = None, label: str = "", image_format: str | None = None,
                 reconnect_grace_s: float = 0.0, min_dwell_s: float = 0.4, start_on_key: bool = True,
                 accept_stale_presses: bool = False):
        self.pid = pid
        self.registry = registry
        self.title = title
        self.secret: str | None = None  # what a second tab needs to take over a live session (see StudyServer)
        self.ids: dict = {}  # crowdsourcing ids from the link (platform, PROLIFIC_PID, ...)
        self.client: dict = {}  # what the tab reported: w, h (window), touch (touch-only), fine (a fine pointer)
        self.debrief: str | None = None
        self.completion_code: str | None = None
        self.redirect_url: str | None = None
        self.redirect_after_s = 5.0
        self._probe_sent: dict[int, float] = {}
        self._probe_got: dict[int, float] = {}
        self._probe_keys: deque[KeyEvent] = deque(maxlen=16)
        self._dropped_in_pause = 0
        self.reconnect_grace_s = float(reconnect_grace_s)
        self.min_dwell_s = float(min_dwell_s)
        self.start_on_key = start_on_key
        self.accept_stale_presses = accept_stale_presses
        self._cv = threading.Condition(threading.RLock())
        self._view = None
        self._lost_at: float | None = None
        self._visible = True
        self._aborted = False
        self._exp_paused = False
        self._started = threading.Event()
        self._held = HeldKeys()
        self._presses: deque[KeyEvent] = deque(maxlen=256)
        self._key_log: list[KeyEvent] = []
        self._ui: deque[BrowserEvent] = deque(maxlen=64)
        self._rid = 0
        self._page: tuple | None = None  # (page id, render, keys, redirect)
        self._progress: tuple[int | None, int | None, str] = (None, None, "")
        self._fid = 0  # frame ids grow over the whole session
        self._fid_step: dict[int, int] = {}
        self._frame_url = GIF_1PX
        self._frame_speech: str | None = None
        self._status_text = ""
        self._banner: str | None = None
        self._gate_since: float | None = None
        self._lag = LagWindow()
        self._t = 0
        self.task: Any = None
        self.timings: list[StepTiming] = []
        self.controls = None
        self._keymap: dict[str, Any] = {}
        self._capture: list[str] = []
        self._screen = screen
        self._screen_for_task = screen_for_task
        self.max_steps = max_steps
        self.label = label
        self.image_format = image_format
        if controls is not None:
            self.configure(controls=controls)

    # -- configuration --------------------------------------------------------------------
    def configure(self, *, controls=_UNSET, screen=_UNSET, screen_for_task=_UNSET, max_steps=_UNSET,
                  label=_UNSET, image_format=_UNSET) -> None:
        """Set what the next episodes use (any subset); the runner calls this per episode."""
        with self._cv:
            if controls is not _UNSET:
                self.controls = controls
                self._keymap = keymap_of(controls)
                self._capture = capture_keys(self._keymap)
            if screen is not _UNSET:
                self._screen = screen
            if screen_for_task is not _UNSET:
                self._screen_for_task = screen_for_task
            if max_steps is not _UNSET:
                self.max_steps = max_steps
            if label is not _UNSET:
                self.label = label
            if image_format is not _UNSET:
                self.image_format = image_format

    @property
    def realtime(self) -> bool:
        return bool(self.controls is not None and self.controls.realtime)

    @property
    def connected(self) -> bool:
        with self._cv:
            return self._view is not None

    @property
    def view(self):
        """The attached tab's view (None: no tab)."""
        with self._cv:
            return self._view

    @property
    def aborted(self) -> bool:
        with self._cv:
            return self._aborted

    @property
    def visible(self) -> bool:
        with self._cv:
            return self._view is not None and self._visible

    @property
    def frame_id(self) -> int:
        """Id of the last frame sent (0: none yet); the next frame gets this + 1."""
        with self._cv:
            return self._fid

    @property
    def page_id(self) -> str | None:
        """What the participant's tab shows: task, instructions, answer_task, ..., or None."""
        with self._cv:
            return self._page[0] if self._page else None

    @property
    def held_keys(self) -> tuple[str, ...]:
        with self._cv:
            return self._held.keys

    @property
    def last_timing(self) -> StepTiming | None:
        return self.timings[-1] if self.timings else None

    def timing_measure(self, info: dict, next_info: dict, participant: Any = None) -> dict:
        """A ``measure`` for ``run_episode``: this step's frame-sent time and lag in steps."""
        return self.timings[-1].measures() if self.timings else {}

    # -- the Participant protocol ---------------------------------------------------------
    def reset(self, task: Any) -> None:
        """A new episode: ``task`` is what the participant was told (gridnav: the goal pose)."""
        if self.controls is None:
            raise RuntimeError("BrowserParticipant.configure(controls=...) before the first episode")
        with self._cv:
            self.task = task
            if self._screen_for_task is not None:
                self._screen = self._screen_for_task(task)
            if self._screen is None:
                raise RuntimeError("BrowserParticipant needs a screen (or screen_for_task) to draw frames")
            if callable(getattr(self._screen, "reset", None)):  # a domains.base.Screen
                self._screen.reset(task)
            self._t = 0
            self.timings = []
            self._fid_step = {}
            self._held.release_all()
            self._presses.clear()
            self._key_log = []
            self._banner = None
            self._gate_since = time.monotonic() if (self.realtime and self.start_on_key) else None
            self._status(page="task", step="")

    def act(self, shown: Any) -> Any:
        """Show ``shown``; turn-based: block until a task key is pressed on this frame and
        return its action; real-time: return the action of the keys held right now."""
        t = self._t
        url, nbytes, enc_ms = encode_frame(self._draw(shown), self._format())
        with self._cv:
            self._require_view("act")
            fid = self._show_frame(url, t, self._speech(shown))
            timing = StepTiming(t=t, frame=fid, frame_sent=time.time(), encode_ms=enc_ms, frame_bytes=nbytes)
            t0 = time.monotonic()
            if self.realtime:
                timing.paused_s = self._wait_until_playing("act")
                action = self._held.action(self._keymap, self.controls.idle_action)
                events, self._key_log = self._key_log, []
                self._presses.clear()
                timing.key_events = len(events)
                if events:
                    timing.lag_steps = self._lag_of(events[-1], t)
            else:
                press, stale, paused = self._wait_for_press(fid)
                action = self._keymap[press.key]
                timing.stale_presses, timing.paused_s = stale, paused
                timing.key_events = 1
                timing.lag_steps = self._lag_of(press, t)
                self._key_log = []
            timing.wait_ms = (time.monotonic() - t0) * 1000.0
            timing.action = action
            timing.action_at = time.time()
            self.timings.append(timing)
            self._t = t + 1
            med = self._lag.add(timing.lag_steps) if timing.lag_steps is not None else self._lag.median()
            self._status(step=self._step_text(t), lag_steps=med)
        observe = getattr(self._screen, "observe_action", None)
        if callable(observe):  # screens with history (gridnav practice shading)
            observe(action)
        return action

    def answer_task(self, question: Any = None) -> Any:
        """Ask the end-of-episode task question (multiple choice) and block for the answer.

        A ``domains.base.TaskQuestion`` (it has ``task_for``) gets the chosen option's index,
        as ``sessions`` expects (``question.task_for(answer)``); a dict or other object with
        ``prompt`` and ``options`` gets the chosen option's value. ``None``: nothing to ask,
        the task given at ``reset`` is returned."""
        if question is None:
            return self.task
        title, prompt, opts = _question_parts(question)
        labels = [lbl for _, lbl in opts]
        idx = self._form("answer_task", title, "", [prompt], labels, kind="choice")[0]
        return idx if callable(getattr(question, "task_for", None)) else opts[idx][0]

    # -- session hooks ------------------------------------------------------------------------
    def begin_episode(self, context: Any) -> None:
        """``sessions`` hook before each episode: ``context`` has ``screen`` (a
        ``domains.base.Screen`` or a callable), ``controls``, ``max_steps``, ``number``,
        ``total`` and ``item`` (``practice``, ``block``, ``condition``)."""
        item = getattr(context, "item", None)
        number, total = getattr(context, "number", None), getattr(context, "total", None)
        if item is not None and getattr(item, "practice", False):
            label = "Practice"
        elif number is not None and total:
            label = f"Episode {number} of {total}"
        else:
            label = ""
        self.configure(controls=context.controls, screen=context.screen, screen_for_task=None,
                       max_steps=getattr(context, "max_steps", None), label=label)

    def step_timing(self) -> dict | None:
        """``sessions`` hook after each step: frame_sent, action_at, lag_steps (and the rest
        of this step's `StepTiming`)."""
        t = self.last_timing
        if t is None:
            return None
        d = t.measures()
        return {k.removeprefix("browser_"): v for k, v in d.items()}

    def show_instructions(self, text: str, *, title: str = "Instructions", button: str = "Continue",
                          page_id: str = "instructions") -> None:
        """Show the instructions; block until the participant clicks ``button``."""
        with self._cv:
            rid = self._new_rid("i")
            shown_at = self._show(page_id, lambda: pages.instructions_body(rid, title, text, button))
            self._await_ui({rid}, "show_instructions", shown_at)

    def answer_questionnaire(self, title: str, items: Sequence[str], scale: int = 7, *,
                             anchors: tuple[str, str] = ("Strongly disagree", "Strongly agree"),
                             intro: str = "") -> list[int]:
        """A Likert questionnaire: every item needs an answer, then a confirm step. Returns
        one int in 1..scale per item."""
        if scale < 2:
            raise ValueError("a Likert scale needs at least 2 points")
        if not items:
            return []
        intro = intro or f"For each statement, choose from 1 ({anchors[0]}) to {scale} ({anchors[1]})."
        idx = self._form("answer_questionnaire", title, intro, list(items), [str(i + 1) for i in range(scale)],
                         kind="likert", anchors=anchors)
        return [i + 1 for i in idx]

    def show_progress(self, done: int, total: int, label: str = "") -> None:
        """The session progress bar in the header (does not block)."""
        with self._cv:
            self._progress = (int(done), int(total), label)
            if self._view is not None:
                self._view.set_header(done, total, label, title=self.title)

    def show_message(self, text: str, *, title: str = "Please wait") -> None:
        """An interstitial page (e.g. while the assistant retrains); does not block."""
        with self._cv:
            self._show("message", lambda: pages.message_body(title, text))

    def show_closing(self, text: str, *, title: str = "Thank you") -> None:
        """The closing page; with a ``debrief`` it is shown first (blocking until Continue),
        and with a completion code or redirect URL (crowdsourcing) the closing page shows the
        code and sends the browser on after ``redirect_after_s``."""
        if self.debrief:
            self.show_instructions(self.debrief, title="About this study", button="Continue", page_id="debrief")
        self.show_done(text, title=title)

    def show_done(self, text: str, *, title: str = "Thank you") -> None:
        """The closing page (with the completion code and redirect, if any); does not block."""
        code, url, after = self.completion_code, self.redirect_url, self.redirect_after_s
        with self._cv:
            self._show("closing", lambda: pages.closing_body(title, text, code, url, after), redirect=(url, after))

    # -- before the instructions: consent and screening -------------------------------------------
    def ask_consent(self, text: str, *, title: str = "Consent to take part", agree: str = "I agree to take part",
                    decline: str = "I do not agree") -> bool:
        """The consent page: True when the participant agrees; False after they decline and
        confirm it (a "go back" returns to the consent page)."""
        with self._cv:
            while True:
                rid = self._new_rid("consent")
                shown_at = self._show("consent", lambda: pages.consent_body(rid, title, text, agree, decline))
                ev = self._await_ui({rid}, "ask_consent", shown_at)
                if ev.data.get("a") == "agree":
                    return True
                if ev.data.get("a") != "decline":
                    continue
                rid2 = self._new_rid("decline")
                shown_at = self._show("consent_confirm", lambda: pages.decline_body(rid2))
                ev = self._await_ui({rid2}, "ask_consent", shown_at)
                if ev.data.get("a") == "confirm":
                    return False

    def show_refusal(self, title: str, text: str, *, page_id: str = "refused", url: str | None = None,
                     after_s: float = 5.0) -> None:
        """A page that ends the session (declined, screened out); optionally sends the browser on."""
        with self._cv:
            self._show(page_id, lambda: pages.closing_body(title, text, None, url, after_s),
                       redirect=(url, after_s) if url else None)

    def check_device(self, *, keyboard: bool = True, min_width: int = 0, min_height: int = 0) -> dict:
        """Device checks before the study: refuses a touch-only device when a keyboard is
        needed (``{"ok": False, "problem": ...}``), waits for a large enough window, and asks
        for one key press (a physical keyboard). The figures are returned for the store."""
        with self._cv:
            self._require_view("check_device")
            info = {"touch": bool(self.client.get("touch")), "keyboard": None}
            if keyboard and self.client.get("touch"):
                return {**info, **self._size(), "ok": False,
                        "problem": "This study needs a computer with a physical keyboard; it cannot be done on a "
                                   "phone or tablet. Please open your link on a computer."}
            if self._too_small(min_width, min_height):
                self._show("screening_window", lambda: pages.message_body(
                    "Please make the window larger",
                    f"This study needs a browser window of at least {min_width} x {min_height} pixels; yours is "
                    f"{self.client.get('w')} x {self.client.get('h')}. Please enlarge the window (or leave full-screen "
                    "zoom); the study continues by itself."))
                while self._too_small(min_width, min_height):
                    self._require_view("check_device")
                    self._cv.wait(0.25)
            if keyboard:
                self._probe_keys.clear()
                self._show("screening_key", lambda: pages.message_body(
                    "Keyboard check", "This study is played with the keyboard. Please press the space bar now."),
                    keys=("space",))
                while not any(k.key == "space" for k in self._probe_keys):
                    self._require_view("check_device")
                    self._cv.wait(0.25)
                info["keyboard"] = True
            return {**info, **self._size(), "ok": True, "problem": ""}

    def check_connection(self, *, seconds: float = 3.0, rate_hz: float = 30.0, size: tuple[int, int] = (360, 480)) -> dict:
        """Measure the link for ``seconds``: frames of ``size`` (H, W) sent at ``rate_hz``;
        each frame the browser shows is answered through the channel. Returns the median and
        90th-percentile round trip (frame sent -> its answer received, including the
        channel's 50 ms send window: what a key press meets) and the frames shown per second."""
        from study_app.frames import probe_frame

        with self._cv:
            self._require_view("check_connection")
            self._probe_sent, self._probe_got = {}, {}
            self._show("screening_connection", lambda: pages.probe_body())
        n = max(1, int(round(seconds * rate_hz)))
        t0 = time.monotonic()
        for i in range(n):
            url = probe_frame(i, size)
            with self._cv:
                self._require_view("check_connection")
                self._probe_sent[i] = time.monotonic()
                if self._view is not None:
                    self._view.push_probe(url, i)
            wait = t0 + (i + 1) / rate_hz - time.monotonic()
            if wait > 0:
                time.sleep(wait)
        with self._cv:  # answers still on their way: one more second
            end = time.monotonic() + 1.0
            while len(self._probe_got) < n and time.monotonic() < end:
                self._cv.wait(0.05)
            rtts = sorted((self._probe_got[i] - self._probe_sent[i]) * 1000.0 for i in self._probe_got)
        shown = len(rtts)
        return {"frames_sent": n, "frames_shown": shown, "seconds": round(seconds, 3), "rate_hz": rate_hz,
                "fps": round(shown / seconds, 2),
                "rtt_ms": round(rtts[len(rtts) // 2], 1) if rtts else None,
                "rtt_p90_ms": round(rtts[min(len(rtts) - 1, int(0.9 * len(rtts)))], 1) if rtts else None}

    def _size(self) -> dict:
        return {"width": self.client.get("w"), "height": self.client.get("h")}

    def _too_small(self, min_w: int, min_h: int) -> bool:
        w, h = self.client.get("w"), self.client.get("h")
        return isinstance(w, int) and isinstance(h, int) and (w < min_w or h < min_h)

    def wait_for_start(self, timeout: float | None = None) -> bool:
        """Block until the experimenter presses Start for this participant (True) or timeout."""
        return self._started.wait(timeout)

    # -- experimenter commands ----------------------------------------------------------------
    def pause(self) -> None:
        """Hold real-time play (and turn-based presses) until ``resume``."""
        with self._cv:
            self._exp_paused = True
            self._status(paused=True)
            self._cv.notify_all()

    def resume(self) -> None:
        with self._cv:
            self._exp_paused = False
            self._status(paused=False)
            self._cv.notify_all()

    def abort(self) -> None:
        """End this participant's session: blocked and later calls raise `ParticipantAborted`."""
        with self._cv:
            self._aborted = True
            self._show("aborted", lambda: pages.message_body("Session ended", "The session has ended. Thank you for taking part."))
            self._status(note="aborted")
            self._cv.notify_all()

    def unabort(self) -> None:
        """Undo `abort` (the experimenter's Resume session): the next session for this pid may run."""
        with self._cv:
            self._aborted = False
            self._status(note="")
            self._cv.notify_all()

    def start(self) -> None:
        self._started.set()

    # -- the tab (called by StudyServer) ------------------------------------------------------
    def attach(self, view) -> None:
        """A tab said hello with this pid: draw the current state there."""
        with self._cv:
            self._view = view
            self._lost_at = None
            self._visible = True
            self.client.update({k: v for k, v in (getattr(view, "info", None) or {}).items() if v is not None})
            self._held.release_all()
            done, total, label = self._progress
            view.set_header(done, total, label, title=self.title)
            self._render_page()
            if self._page and self._page[0] == "task":
                if self._frame_speech:  # a tab that comes back hears the current report once
                    view.push_frame(self._frame_url, self._fid, self._status_text, speech=self._frame_speech)
                else:
                    view.push_frame(self._frame_url, self._fid, self._status_text)
            self._status(connection="connected")
            self._cv.notify_all()

    def detach(self, view, reason: str = "disconnected") -> None:
        """The tab closed (or another tab took over): release everything, wake blocked calls."""
        with self._cv:
            if view is not self._view:
                return
            self._view = None
            self._lost_at = time.monotonic()
            self._held.release_all()
            if self.realtime and self.start_on_key and self._page and self._page[0] == "task":
                self._gate_since = time.monotonic()
            self._status(connection=reason)
            self._cv.notify_all()

    def handle_events(self, view, events: list) -> None:
        """Events from the attached tab's channel (viser callback thread)."""
        with self._cv:
            if view is not self._view:
                return
            for ev in events:
                if isinstance(ev, KeyEvent) and ev.down and self._page and self._page[0] == "screening_key":
                    self._probe_keys.append(ev)
                    continue
                if isinstance(ev, KeyEvent):
                    if ev.key not in self._capture:
                        continue
                    if ev.down:
                        if self._held.press(ev.key, ev.frame):
                            self._presses.append(ev)
                            self._key_log.append(ev)
                    elif self._held.release(ev.key):
                        self._key_log.append(ev)
                elif ev.kind == "blur":
                    self._held.release_all()
                elif ev.kind == "hidden":
                    self._held.release_all()
                    self._visible = False
                    if self.realtime and self.start_on_key and self._page and self._page[0] == "task":
                        self._gate_since = time.monotonic()
                    self._status(connection="hidden")
                elif ev.kind == "visible":
                    self._visible = True
                    self._status(connection="connected")
                elif ev.kind == "hb":
                    f = ev.data.get("f")
                    behind = self._fid - int(f) if isinstance(f, int) and f >= 0 and self._page and self._page[0] == "task" else None
                    fps = ev.data.get("fps")
                    self._status(frames_behind=behind, browser_fps=int(fps) if isinstance(fps, int) else None)
                elif ev.kind == "ui":
                    self._ui.append(ev)
                elif ev.kind == "pong":
                    i = ev.data.get("i")
                    if isinstance(i, int) and i in self._probe_sent and i not in self._probe_got:
                        self._probe_got[i] = ev.received
                elif ev.kind == "size":
                    for k in ("w", "h"):
                        if isinstance(ev.data.get(k), int):
                            self.client[k] = ev.data[k]
            self._cv.notify_all()

    # -- internals (called with self._cv held) ------------------------------------------------
    def _draw(self, shown: Any) -> np.ndarray:
        frame = getattr(self._screen, "frame", None)
        return frame(shown) if callable(frame) else self._screen(shown)

    def _format(self) -> str:
        return self.image_format or ("jpeg" if self.realtime else "png")

    def _status(self, **fields) -> None:
        if self.registry is not None:
            self.registry.update(self.pid, **fields)

    def _new_rid(self, kind: str) -> str:
        self._rid += 1
        return f"{kind}{self._rid}"

    def _show(self, page_id: str, render: Callable[[], str], keys: Sequence[str] = (),
              redirect: tuple[str | None, float] | None = None) -> float:
        self._page = (page_id, render, tuple(keys), redirect)
        self._ui.clear()
        self._render_page()
        self._status(page=page_id)
        return time.monotonic()

    def _render_page(self) -> None:
        if self._view is not None and self._page is not None:
            page_id, render, keys, redirect = self._page
            extra = {"go": redirect} if redirect and redirect[0] else {}  # views without redirects need not know it
            self._view.set_page(render(), keys=keys, page_id=page_id, dwell_ms=int(self.min_dwell_s * 1000), **extra)

    def _step_text(self, t: int) -> str:
        if self.realtime and self.max_steps and self.controls.rate_hz:
            return f"{max(0.0, (self.max_steps - t) / self.controls.rate_hz):.0f} s left"
        if self.max_steps:
            return f"step {t + 1} of {self.max_steps}"
        return f"step {t + 1}"

    def _speech(self, shown: Any) -> str | None:
        """The screen's words to say aloud with this frame (`domains.base.Screen.speech`), if any."""
        speech = getattr(self._screen, "speech", None)
        return speech(shown) if callable(speech) else None

    def _show_frame(self, url: str, t: int, speech: str | None = None) -> int:
        self._fid += 1
        fid = self._fid
        self._fid_step[fid] = t
        self._frame_url = url
        self._frame_speech = speech
        step = self._step_text(t)
        self._status_text = f"{self.label}  ·  {step[0].upper()}{step[1:]}" if self.label else step[0].upper() + step[1:]
        if self._page is None or self._page[0] != "task":
            self._show_task_page()
        if self._view is not None:
            if speech:  # said once per frame (the browser skips a frame id it has said)
                self._view.push_frame(url, fid, self._status_text, speech=speech)
            else:
                self._view.push_frame(url, fid, self._status_text)
        return fid

    def _show_task_page(self) -> None:
        legend = dict(self.controls.legend) if self.controls is not None else {}

        def render() -> str:
            return pages.task_body(self._status_text, legend, self._frame_url, self._banner)

        self._show("task", render, keys=self._capture)

    def _set_banner(self, text: str | None) -> None:
        if text != self._banner:
            self._banner = text
            self._render_page()
            if self._view is not None:
                self._view.push_frame(self._frame_url, self._fid, self._status_text)

    def _lag_of(self, ev: KeyEvent, t: int) -> int | None:
        step = self._fid_step.get(ev.frame)
        return None if step is None else t - step

    def _require_view(self, during: str) -> float:
        """Raise if aborted; if no tab is attached, wait up to the grace for one. Seconds waited."""
        if self._aborted:
            raise ParticipantAborted(self.pid, during)
        if self._view is not None:
            return 0.0
        t0 = time.monotonic()
        deadline = (self._lost_at if self._lost_at is not None else t0) + self.reconnect_grace_s
        while self._view is None:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                raise ParticipantDisconnected(self.pid, during)
            self._cv.wait(min(remaining, 0.5))
            if self._aborted:
                raise ParticipantAborted(self.pid, during)
        return time.monotonic() - t0

    def _wait_until_playing(self, during: str) -> float:
        """Real-time: hold while the tab is hidden, gone (within the grace) or paused by the
        experimenter; then, if armed, wait for a fresh key press. Seconds spent waiting."""
        t0 = time.monotonic()
        while True:
            self._require_view(during)
            if self._exp_paused:
                self._set_banner("Paused by the experimenter")
                if self.start_on_key and self._gate_since is None:
                    self._gate_since = time.monotonic()
            elif not self._visible:
                self._set_banner("Paused")
            elif self._gate_since is not None:
                first = self._gate_since is not None and not self.timings
                self._set_banner("Press a key to start" if first else "Press a key to continue")
                if any(p.received >= self._gate_since and p.key in self._keymap for p in self._presses):
                    self._gate_since = None
                    self._set_banner(None)
                    return time.monotonic() - t0 if self.timings else 0.0
            else:
                self._set_banner(None)
                return time.monotonic() - t0
            self._cv.wait(0.25)

    def _wait_for_press(self, fid: int) -> tuple[KeyEvent, int, float]:
        """Turn-based: the first task-key press made on frame ``fid`` (press, stale, paused s)."""
        stale = 0
        paused = 0.0
        while True:
            paused += self._require_view("act")
            if self._exp_paused:
                p0 = time.monotonic()
                self._set_banner("Paused by the experimenter")
                while self._exp_paused and not self._aborted and self._view is not None:
                    if any(p.key in self._keymap for p in self._presses):  # said at once, not only after
                        self._set_banner("Paused by the experimenter. That key press was not used: "
                                         "press it again when the game continues.")
                    self._cv.wait(0.25)
                dropped = sum(p.key in self._keymap for p in self._presses)
                self._dropped_in_pause += dropped
                self._set_banner("Resumed. Your key press during the pause was not used: please press again."
                                 if dropped else None)
                self._presses.clear()
                paused += time.monotonic() - p0
                continue
            while self._presses:
                p = self._presses.popleft()
                if p.key not in self._keymap:
                    continue
                if p.frame == fid or self.accept_stale_presses:
                    if self._banner is not None:
                        self._set_banner(None)
                    return p, stale, paused
                stale += 1
            self._cv.wait(0.5)

    def _await_ui(self, rids: set[str], during: str, shown_at: float) -> BrowserEvent:
        while True:
            self._require_view(during)
            while self._ui:
                ev = self._ui.popleft()
                # the buttons are enabled after min_dwell_s in the browser; this is a backstop
                if ev.data.get("r") in rids and ev.received - shown_at >= 0.5 * self.min_dwell_s:
                    return ev
            self._cv.wait(0.5)

    def _form(self, during: str, title: str, intro: str, items: list[str], options: list[str], *,
              kind: str, anchors: tuple[str, str] | None = None) -> list[int]:
        """Run a form until every item has an answer and the participant confirms. Option indices."""
        n, k = len(items), len(options)
        values: list[int | None] = [None] * n
        missing: list[int] = []
        with self._cv:
            while True:
                rid = self._new_rid("f")
                vals, miss = list(values), list(missing)
                shown_at = self._show(during, lambda: pages.form_body(
                    rid, title, intro, items, options, vals, miss, kind=kind, anchors=anchors))
                ev = self._await_ui({rid}, during, shown_at)
                if ev.data.get("a") != "submit":
                    continue
                raw = ev.data.get("v")
                raw = raw if isinstance(raw, list) else []
                values = [int(v) if isinstance(v, int) and 0 <= v < k else None
                          for v in (raw + [None] * n)[:n]]
                missing = [i for i, v in enumerate(values) if v is None]
                if missing:
                    continue
                rid2 = self._new_rid("c")
                rows = [(items[i], options[v] + (f" ({anchors[0]})" if anchors and v == 0 else "")
                         + (f" ({anchors[1]})" if anchors and v == k - 1 else ""))
                        for i, v in enumerate(values)]
                shown_at = self._show(during + "_confirm", lambda: pages.confirm_body(rid2, title, rows))
                ev = self._await_ui({rid2}, during, shown_at)
                if ev.data.get("a") == "confirm":
                    self._show("message", lambda: pages.message_body("Thank you", "Your answers were saved."))
                    return [int(v) for v in values]
