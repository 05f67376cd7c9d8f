"""A person in a browser tab as a `Participant` of the one step loop.

``BrowserParticipant`` is the thin adapter between the session runner and the tab. It
implements ``assistant.base.Participant`` (``reset``, ``act``, ``answer_task``) plus the
session hooks the runner calls between episodes (``begin_episode``, ``show_instructions``,
``answer_questionnaire``, ``show_progress``, ``show_message``, ``show_closing``), and
composes:

- `study_app.tab.TabController`: whichever tab is attached, what it shows, its events,
  the experimenter's pause and abort (one control path);
- an input policy (`study_app.input_policy`): `TurnBased` or `RealTime`, per the domain's
  controls;
- `study_app.step_timer.StepTimer` on an injected clock: every step's `StepTiming`;
- `study_app.forms`: pages that wait for an answer (continue, consent, forms);
- `study_app.screening`: the device and connection checks.

Its methods are called from the runner's thread and block there; the browser's events
arrive on viser's callback threads. A participant outlives its tab: when the tab goes
away, blocked calls wait ``reconnect_grace_s`` for the same pid to come back (real-time
play pauses meanwhile) and then raise `ParticipantDisconnected`, so the runner keeps the
partial episode instead of hanging. A tab that comes back within the grace continues the
very call that was waiting: the page or frame is drawn again and no step is lost.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from study_app import forms, pages, screening
from study_app.frames import StepTiming, encode_frame
from study_app.input_policy import RealTime, TurnBased
from study_app.keys import capture_keys, keymap_of
from study_app.status import LagWindow, StatusRegistry
from study_app.step_timer import Clock, StepTimer
from study_app.tab import ParticipantAborted, ParticipantDisconnected, TabController

__all__ = ["BrowserParticipant", "ParticipantAborted", "ParticipantDisconnected"]

_UNSET: Any = object()


def _question_parts(question: Any) -> tuple[str, str, list[tuple[Any, str]]]:
    """(title, prompt, [(value, label)]) of a task question.

    Accepted: an object or dict with ``prompt`` (or ``text``), ``options`` and optional
    ``title``; options a sequence of values, of (value, label) pairs, or a dict value -> label.
    """
    get = (lambda k, d=None: question.get(k, d)) if isinstance(question, dict) else (lambda k, d=None: getattr(question, k, d))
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
    - ``max_steps``: for "step 5 of 25" / "3 s of at most 10 s" (None: the count alone).
    - ``label``: shown above the frame (e.g. "Episode 2 of 6").
    - ``start_on_key``: real-time episodes wait for the space bar (or a task key) at the
      start and again after any pause.
    - ``accept_stale_presses``: turn-based presses made on an older frame count too
      (default: ignored, so a double press is one action on what was seen).
    - ``min_dwell_s``: a page's buttons are enabled only this long after it is drawn (a
      double click on "Continue" does not skip the next page); the server also ignores
      clicks that arrive much earlier.
    - ``confirm_task`` / ``confirm_questionnaire``: a "check your answers" step after the
      task question / a questionnaire (the protocol's ``confirm``).
    - ``clock``: where every duration is read (`study_app.step_timer`; tests pass a FakeClock).

    Set by `StudyApp` from the protocol: ``block_intros`` (block name -> text shown before
    its first episode), ``break_every`` / ``break_text`` (a pause page every N episodes),
    ``feedback`` (called after each episode; a text to show, or None).
    """

    def __init__(
        self,
        pid: str,
        *,
        registry: StatusRegistry | None = None,
        title: str = "Study",
        controls=None,
        screen: Callable[[Any], np.ndarray] | None = None,
        screen_for_task: Callable[[Any], Callable[[Any], np.ndarray]] | None = None,
        max_steps: int | None = None,
        label: str = "",
        image_format: str | None = None,
        reconnect_grace_s: float = 0.0,
        min_dwell_s: float = 0.4,
        start_on_key: bool = True,
        accept_stale_presses: bool = False,
        confirm_task: bool = False,
        confirm_questionnaire: bool = True,
        clock: Clock | None = None,
    ):
        self.pid = pid
        self.tab = TabController(
            pid, registry=registry, title=title, reconnect_grace_s=reconnect_grace_s, min_dwell_s=min_dwell_s, clock=clock
        )
        self.timer = StepTimer(self.tab.clock)
        self.secret: str | None = None  # what a second tab needs to take over a live session (see StudyServer)
        self.ids: dict = {}  # crowdsourcing ids from the link (platform, PROLIFIC_PID, ...)
        self.debrief: str | None = None
        self.completion_code: str | None = None
        self.redirect_url: str | None = None
        self.redirect_after_s = 5.0
        self.confirm_task = confirm_task
        self.confirm_questionnaire = confirm_questionnaire
        self.block_intros: dict[str, str] = {}
        self.break_every = 0
        self.break_text = "Take a short break if you like. Continue when you are ready."
        self.feedback: Callable[[], str | None] | None = None
        self.start_on_key = start_on_key
        self.accept_stale_presses = accept_stale_presses
        self._lag = LagWindow()
        self._t = 0
        self._block: str | None = None
        self._episodes_since_break = 0
        self._episodes = 0
        self.task: Any = None
        self.controls = None
        self.policy: TurnBased | RealTime | None = None
        self._keymap: dict[str, Any] = {}
        self._screen = screen
        self._screen_for_task = screen_for_task
        self.max_steps = max_steps
        self.label = label
        self.image_format = image_format
        if controls is not None:
            self.configure(controls=controls)

    # -- configuration --------------------------------------------------------------------
    def configure(
        self, *, controls=_UNSET, screen=_UNSET, screen_for_task=_UNSET, max_steps=_UNSET, label=_UNSET, image_format=_UNSET
    ) -> None:
        """Set what the next episodes use (any subset); the runner calls this per episode."""
        with self.tab.cv:
            if controls is not _UNSET:
                self.controls = controls
                self._keymap = keymap_of(controls)
                self.policy = (
                    RealTime(self._keymap, controls.idle_action, start_on_key=self.start_on_key)
                    if controls.realtime
                    else TurnBased(self._keymap, accept_stale_presses=self.accept_stale_presses)
                )
                self.tab.capture = self.policy.capture(capture_keys(self._keymap))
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

    # -- what the tab says (read-only views of the controller) --------------------------------
    registry = property(lambda self: self.tab.registry)
    title = property(lambda self: self.tab.title)
    client = property(lambda self: self.tab.client)

    @property
    def control(self):
        """Where pause and abort go on to (the session runner's `SessionControl`)."""
        return self.tab.on_control

    @control.setter
    def control(self, forward: Callable[[str], None] | None) -> None:
        self.tab.on_control = forward

    @property
    def reconnect_grace_s(self) -> float:
        return self.tab.reconnect_grace_s

    @reconnect_grace_s.setter
    def reconnect_grace_s(self, seconds: float) -> None:
        self.tab.reconnect_grace_s = float(seconds)

    @property
    def min_dwell_s(self) -> float:
        return self.tab.min_dwell_s

    @property
    def realtime(self) -> bool:
        return bool(self.controls is not None and self.controls.realtime)

    @property
    def connected(self) -> bool:
        with self.tab.cv:
            return self.tab.view is not None

    @property
    def view(self):
        """The attached tab's view (None: no tab)."""
        with self.tab.cv:
            return self.tab.view

    @property
    def aborted(self) -> bool:
        with self.tab.cv:
            return self.tab.aborted

    @property
    def visible(self) -> bool:
        with self.tab.cv:
            return self.tab.view is not None and self.tab.visible

    @property
    def frame_id(self) -> int:
        """Id of the last frame sent (0: none yet); the next frame gets this + 1."""
        with self.tab.cv:
            return self.tab.fid

    @property
    def page_id(self) -> str | None:
        """What the participant's tab shows: task, instructions, answer_task, ..., or None."""
        with self.tab.cv:
            return self.tab.page_id

    @property
    def request(self) -> str | None:
        """The id of the answer the current page waits for (what its buttons send as ``r``)."""
        with self.tab.cv:
            return self.tab.request

    @property
    def held_keys(self) -> tuple[str, ...]:
        with self.tab.cv:
            return self.tab.held.keys

    @property
    def timings(self) -> list[StepTiming]:
        return self.timer.timings

    @property
    def last_timing(self) -> StepTiming | None:
        return self.timer.last

    def timing_measure(self, info: dict, next_info: dict, participant: Any = None) -> dict:
        """A ``measure`` for ``run_episode``: this step's frame-sent time and lag in steps."""
        t = self.timer.last
        return t.measures() if t else {}

    # -- the Participant protocol ---------------------------------------------------------
    def reset(self, task: Any) -> None:
        """A new episode: ``task`` is what the participant was told (gridnav: the goal pose)."""
        if self.controls is None:
            raise RuntimeError("BrowserParticipant.configure(controls=...) before the first episode")
        with self.tab.cv:
            self.task = task
            if self._screen_for_task is not None:
                self._screen = self._screen_for_task(task)
            if self._screen is None:
                raise RuntimeError("BrowserParticipant needs a screen (or screen_for_task) to draw frames")
            if callable(getattr(self._screen, "reset", None)):  # a domains.base.Screen
                self._screen.reset(task)
            self._t = 0
            self.timer.reset()
            self.tab.held.release_all()
            self.tab.presses.clear()
            self.tab.key_log = []
            self.tab.banner = None
            self.policy.reset(self.tab)
            self.tab.status(page="task", step="")

    def act(self, shown: Any) -> Any:
        """Show ``shown``; turn-based: block until a task key is pressed on this frame and
        return its action; real-time: return the action of the keys held right now."""
        t = self._t
        url, nbytes, enc_ms = encode_frame(self._draw(shown), self._format())
        tab = self.tab
        with tab.cv:
            tab.require_view("act")
            fid = self._show_frame(url, t, self._speech(shown))
            timing = self.timer.frame_sent(t, fid, enc_ms, nbytes)
            action = self.policy.action(tab, self.timer, fid, timing)
            self.timer.acted(timing, action)
            self._t = t + 1
            med = self._lag.add(timing.lag_steps) if timing.lag_steps is not None else self._lag.median()
            tab.status(step=self._step_text(t), lag_steps=med)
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
        idx = forms.form(self.tab, "answer_task", title, "", [prompt], labels, kind="choice", confirm=self.confirm_task)[0]
        return idx if callable(getattr(question, "task_for", None)) else opts[idx][0]

    # -- session hooks ------------------------------------------------------------------------
    def begin_episode(self, context: Any) -> None:
        """``sessions`` hook before each episode: ``context`` has ``screen`` (a
        ``domains.base.Screen`` or a callable), ``controls``, ``max_steps``, ``number``,
        ``total`` and ``item`` (``practice``, ``block``, ``condition``). Shows what comes
        between episodes first: the last episode's feedback, a break, a new block's intro."""
        item = getattr(context, "item", None)
        number, total = getattr(context, "number", None), getattr(context, "total", None)
        self._between_episodes(getattr(item, "block", None))
        if item is not None and getattr(item, "practice", False):
            label = "Practice"
        elif number is not None and total:
            label = f"Episode {number} of {total}"
        else:
            label = ""
        self.configure(
            controls=context.controls,
            screen=context.screen,
            screen_for_task=None,
            max_steps=getattr(context, "max_steps", None),
            label=label,
        )

    def _between_episodes(self, block: str | None) -> None:
        if self._episodes and self.feedback is not None:
            self.show_feedback()
        new_block = block is not None and block != self._block
        if self.break_every and self._episodes_since_break >= self.break_every and not new_block:
            self.show_instructions(self.break_text, title="Time for a break", button="Continue", page_id="break")
            self._episodes_since_break = 0
        if new_block:
            intro = self.block_intros.get(block)
            if intro:
                self.show_instructions(
                    intro, title="Next part" if self._block is not None else "Before you start", button="Start", page_id="transition"
                )
            self._block = block
            self._episodes_since_break = 0
        self._episodes += 1
        self._episodes_since_break += 1

    def show_feedback(self) -> None:
        """The last episode's outcome (the protocol's per-episode feedback), if there is one."""
        text = self.feedback() if self.feedback is not None else None
        if text:
            self.show_instructions(text, title="How it went", button="Next", page_id="feedback")

    def step_timing(self) -> dict | None:
        """``sessions`` hook after each step: frame_sent, action_at, lag_steps (and the rest
        of this step's `StepTiming`)."""
        t = self.timer.last
        if t is None:
            return None
        return {k.removeprefix("browser_"): v for k, v in t.measures().items()}

    def show_instructions(self, text: str, *, title: str = "Instructions", button: str = "Continue", page_id: str = "instructions") -> None:
        """Show the instructions; block until the participant clicks ``button`` (or presses Enter)."""
        forms.continue_page(self.tab, text, title=title, button=button, page_id=page_id)

    def answer_questionnaire(
        self,
        title: str,
        items: Sequence[str],
        scale: int = 7,
        *,
        anchors: tuple[str, str] = ("Strongly disagree", "Strongly agree"),
        intro: str = "",
    ) -> list[int]:
        """A Likert questionnaire: every item needs an answer (then, by default, a confirm
        step). Returns one int in 1..scale per item."""
        if scale < 2:
            raise ValueError("a Likert scale needs at least 2 points")
        if not items:
            return []
        intro = intro or f"For each statement, choose from 1 ({anchors[0]}) to {scale} ({anchors[1]})."
        idx = forms.form(
            self.tab,
            "answer_questionnaire",
            title,
            intro,
            list(items),
            [str(i + 1) for i in range(scale)],
            kind="likert",
            anchors=anchors,
            confirm=self.confirm_questionnaire,
        )
        return [i + 1 for i in idx]

    def show_progress(self, done: int, total: int, label: str = "") -> None:
        """The session progress bar in the header (does not block)."""
        with self.tab.cv:
            self.tab.set_progress(done, total, label)

    def show_message(
        self,
        text: str,
        *,
        title: str = "Please wait",
        busy: bool | None = None,
        estimate: str = "",
        fraction: float | None = None,
        page_id: str = "message",
    ) -> None:
        """An interstitial page; does not block. ``busy`` (default: when the title is "Please
        wait"): with a spinner, an ``estimate`` and a measured ``fraction`` done."""
        busy = (title == "Please wait") if busy is None else busy
        with self.tab.cv:
            self.tab.show(page_id, lambda: pages.message_body(title, text, busy=busy, estimate=estimate, fraction=fraction))

    def show_busy(self, text: str, *, estimate: str = "", fraction: float | None = None, title: str = "Please wait") -> None:
        """A busy page (spinner): something is being prepared for this participant."""
        self.show_message(text, title=title, busy=True, estimate=estimate, fraction=fraction, page_id="busy")

    def show_closing(self, text: str, *, title: str = "Thank you") -> None:
        """The closing page; with a ``debrief`` it is shown first (blocking until Continue),
        and with a completion code or redirect URL (crowdsourcing) the closing page shows the
        code and sends the browser on after ``redirect_after_s``."""
        if self._episodes and self.feedback is not None:
            self.show_feedback()
        if self.debrief:
            self.show_instructions(self.debrief, title="About this study", button="Continue", page_id="debrief")
        self.show_done(text, title=title)

    def show_done(self, text: str, *, title: str = "Thank you") -> None:
        """The closing page (with the completion code and redirect, if any); does not block."""
        code, url, after = self.completion_code, self.redirect_url, self.redirect_after_s
        with self.tab.cv:
            self.tab.show("closing", lambda: pages.closing_body(title, text, code, url, after), redirect=(url, after))

    # -- before the instructions: consent and screening -------------------------------------------
    def ask_consent(
        self, text: str, *, title: str = "Consent to take part", agree: str = "I agree to take part", decline: str = "I do not agree"
    ) -> bool:
        """The consent page: True when the participant agrees; False after they decline and
        confirm it (a "go back" returns to the consent page)."""
        return forms.consent(self.tab, text, title=title, agree=agree, decline=decline)

    def show_refusal(self, title: str, text: str, *, page_id: str = "refused", url: str | None = None, after_s: float = 5.0) -> None:
        """A page that ends the session (declined, screened out); optionally sends the browser on."""
        with self.tab.cv:
            self.tab.show(page_id, lambda: pages.closing_body(title, text, None, url, after_s), redirect=(url, after_s) if url else None)

    def check_device(self, *, keyboard: bool = True, min_width: int = 0, min_height: int = 0) -> dict:
        """`study_app.screening.check_device` on this participant's tab."""
        return screening.check_device(self.tab, keyboard=keyboard, min_width=min_width, min_height=min_height)

    def check_connection(self, *, seconds: float = 3.0, rate_hz: float = 30.0, size: tuple[int, int] = (360, 480)) -> dict:
        """`study_app.screening.check_connection` on this participant's tab."""
        return screening.check_connection(self.tab, seconds=seconds, rate_hz=rate_hz, size=size)

    def wait_for_start(self, timeout: float | None = None) -> bool:
        """Block until the experimenter presses Start for this participant (True) or timeout."""
        return self.tab.started.wait(timeout)

    # -- experimenter commands (one path: `TabController.control`) ------------------------------
    def pause(self) -> None:
        """Hold real-time play (and turn-based presses) until ``resume``."""
        self.tab.control("pause")

    def resume(self) -> None:
        self.tab.control("resume")

    def abort(self) -> None:
        """End this participant's session: blocked and later calls raise `ParticipantAborted`."""
        self.tab.control("abort")

    def unabort(self) -> None:
        """Undo `abort` (the experimenter's Resume session): the next session for this pid may run."""
        self.tab.control("unabort")

    def start(self) -> None:
        self.tab.control("start")

    # -- the tab (called by StudyServer) ------------------------------------------------------
    def attach(self, view) -> None:
        self.tab.attach(view)

    def detach(self, view, reason: str = "disconnected") -> None:
        self.tab.detach(view, reason)

    def handle_events(self, view, events: list) -> None:
        self.tab.handle_events(view, events)

    # -- internals (called with the tab's lock held) ----------------------------------------------
    def _draw(self, shown: Any) -> np.ndarray:
        frame = getattr(self._screen, "frame", None)
        return frame(shown) if callable(frame) else self._screen(shown)

    def _format(self) -> str:
        return self.image_format or ("jpeg" if self.realtime else "png")

    def _step_text(self, t: int) -> str:
        if self.realtime and self.max_steps and self.controls.rate_hz:
            return f"{t / self.controls.rate_hz:.0f} s of at most {self.max_steps / self.controls.rate_hz:.0f} s"
        if self.max_steps:
            return f"step {t + 1} of {self.max_steps}"
        return f"step {t + 1}"

    def _speech(self, shown: Any) -> str | None:
        """The screen's words to say aloud with this frame (`domains.base.Screen.speech`), if any."""
        speech = getattr(self._screen, "speech", None)
        return speech(shown) if callable(speech) else None

    def _show_frame(self, url: str, t: int, speech: str | None = None) -> int:
        tab = self.tab
        fid = tab.fid + 1
        step = self._step_text(t)
        step = step[0].upper() + step[1:]
        tab.status_text = f"{self.label}  ·  {step}" if self.label else step
        if tab.page_id != "task":
            legend = dict(self.controls.legend) if self.controls is not None else {}
            tab.frame_url = url
            tab.show("task", lambda: pages.task_body(tab.status_text, legend, tab.frame_url, tab.banner), keys=tab.capture)
        tab.push_frame(url, fid, speech)
        return fid
