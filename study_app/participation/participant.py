"""A person in a browser tab as a `Participant` of the one step loop.

``BrowserParticipant`` is the thin adapter between the session runner and the tab. It
implements ``assistant.base.Participant`` (``reset``, ``act``, ``answer_task``) plus the
session hooks the runner calls between episodes (``begin_episode``, ``show_instructions``,
``answer_questionnaire``, ``show_progress``, ``show_message``, ``show_closing``), and
composes:

- `study_app.participation.tab.TabController`: whichever tab is attached, what it shows, its events,
  the experimenter's pause and abort (one control path);
- an input policy (`study_app.participation.input_policy`): `TurnBased` or `RealTime`, per the domain's
  controls;
- `study_app.participation.step_timer.StepTimer` on an injected clock: every step's `StepTiming`;
- `study_app.participation.screen_feed.ScreenFeed`: the episode's screen, its frames and step text;
- `study_app.participation.interludes.Interludes`: the protocol's pages between episodes and at the end
  (feedback, breaks, block intros, debrief, completion code);
- `study_app.participation.forms`: pages that wait for an answer (continue, consent, forms);
- `study_app.participation.screening`: the device and connection checks.

What the tab shows and does (its view, visibility, held keys, the page's request, the
experimenter's pause and abort) is read and commanded on ``participant.tab`` directly.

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

from study_app.participation import forms, screening
from study_app.participation.frames import StepTiming
from study_app.participation.input_policy import RealTime, TurnBased
from study_app.participation.interludes import Interludes
from study_app.participation.screen_feed import ScreenFeed
from study_app.participation.status import StatusRegistry
from study_app.participation.step_timer import Clock, StepTimer
from study_app.participation.tab import ParticipantAborted, ParticipantDisconnected, TabController
from study_app.web import pages
from study_app.web.keys import capture_keys, keymap_of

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
    - ``clock``: where every duration is read (`study_app.participation.step_timer`; tests pass a FakeClock).
    - ``on_event(pid, kind, data)``: the session's life events (reload, takeover, hidden, ...; see `TabController`).

    `SessionsHost` sets the protocol's pages around the episodes on ``interludes`` and
    where the experimenter's pause and abort go on to on ``tab.on_control``.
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
        on_event: Callable[[str, str, dict], None] | None = None,
    ):
        self.pid = pid
        self.tab = TabController(
            pid,
            registry=registry,
            title=title,
            reconnect_grace_s=reconnect_grace_s,
            min_dwell_s=min_dwell_s,
            clock=clock,
            on_event=on_event,
        )
        self.timer = StepTimer(self.tab.clock)
        self.feed = ScreenFeed(screen, screen_for_task, max_steps=max_steps, label=label, image_format=image_format)
        self.interludes = Interludes(self.tab)
        self.secret: str | None = None  # what a second tab needs to take over a live session (see StudyServer)
        self.ids: dict = {}  # crowdsourcing ids from the link (platform, PROLIFIC_PID, ...)
        self.confirm_task = confirm_task
        self.confirm_questionnaire = confirm_questionnaire
        self.start_on_key = start_on_key
        self.accept_stale_presses = accept_stale_presses
        self.task: Any = None
        self.controls = None
        self.policy: TurnBased | RealTime | None = None
        if controls is not None:
            self.configure(controls=controls)

    def configure(
        self, *, controls=_UNSET, screen=_UNSET, screen_for_task=_UNSET, max_steps=_UNSET, label=_UNSET, image_format=_UNSET
    ) -> None:
        """Set what the next episodes use (any subset); the runner calls this per episode."""
        feed = self.feed
        with self.tab.cv:
            if controls is not _UNSET:
                self.controls = feed.controls = controls
                keymap = keymap_of(controls)
                self.policy = (
                    RealTime(keymap, controls.idle_action, start_on_key=self.start_on_key)
                    if controls.realtime
                    else TurnBased(keymap, accept_stale_presses=self.accept_stale_presses)
                )
                self.tab.capture = self.policy.capture(capture_keys(keymap))
            if screen is not _UNSET:
                feed.screen = screen
            if screen_for_task is not _UNSET:
                feed.screen_for_task = screen_for_task
            if max_steps is not _UNSET:
                feed.max_steps = max_steps
            if label is not _UNSET:
                feed.label = label
            if image_format is not _UNSET:
                feed.image_format = image_format

    # -- what the tab says (the rest: on ``tab``) -----------------------------------------------
    @property
    def connected(self) -> bool:
        with self.tab.cv:
            return self.tab.view is not None

    @property
    def aborted(self) -> bool:
        with self.tab.cv:
            return self.tab.aborted

    @property
    def page_id(self) -> str | None:
        """What the participant's tab shows: task, instructions, answer_task, ..., or None."""
        with self.tab.cv:
            return self.tab.page_id

    @property
    def timings(self) -> list[StepTiming]:
        return self.timer.timings

    def timing_measure(self, info: dict, next_info: dict, participant: Any = None) -> dict:
        """A ``measure`` for ``run_episode``: this step's frame-sent time and lag in steps."""
        t = self.timer.last
        return t.measures() if t else {}

    # -- the Participant protocol ---------------------------------------------------------
    def reset(self, task: Any) -> None:
        """A new episode: ``task`` is what the participant was told (gridnav: the goal pose)."""
        if self.controls is None:
            raise RuntimeError("BrowserParticipant.configure(controls=...) before the first episode")
        tab = self.tab
        with tab.cv:
            self.task = task
            self.feed.reset(task)
            self.timer.reset()
            tab.held.release_all()
            tab.presses.clear()
            tab.key_log = []
            tab.banner = None
            self.policy.reset(tab)
            tab.status(page="task", step="")

    def act(self, shown: Any) -> Any:
        """Show ``shown``; turn-based: block until a task key is pressed on this frame and
        return its action; real-time: return the action of the keys held right now."""
        feed, tab = self.feed, self.tab
        t = feed.t
        url, nbytes, enc_ms = feed.encode(shown)
        with tab.cv:
            tab.require_view("act")
            fid = feed.show(tab, url, t, feed.speech(shown))
            timing = self.timer.frame_sent(t, fid, enc_ms, nbytes)
            action = self.policy.action(tab, self.timer, fid, timing)
            self.timer.acted(timing, action)
            feed.t = t + 1
            tab.status(step=feed.step_text(t), lag_steps=feed.lag(timing.lag_steps))
        feed.observe(action)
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
        self.interludes.before_episode(getattr(item, "block", None))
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
        code and sends the browser on after ``redirect_after_s`` (all on ``interludes``)."""
        self.interludes.closing(text, title)

    def show_done(self, text: str, *, title: str = "Thank you") -> None:
        """The closing page (with the completion code and redirect, if any); does not block."""
        self.interludes.done(text, title)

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

    def show_full(self, title: str, text: str, *, url: str | None = None, link: str = "") -> None:
        """The study is full: come back later (a page that ends nothing: a reload tries again);
        ``url``: where a crowdsourced participant may go instead of waiting."""
        with self.tab.cv:
            self.tab.show("full", lambda: pages.full_body(title, text, url, link))

    def check_device(self, *, keyboard: bool = True, min_width: int = 0, min_height: int = 0) -> dict:
        """`study_app.participation.screening.check_device` on this participant's tab."""
        return screening.check_device(self.tab, keyboard=keyboard, min_width=min_width, min_height=min_height)

    def check_connection(self, *, seconds: float = 3.0, rate_hz: float = 30.0, size: tuple[int, int] = (360, 480)) -> dict:
        """`study_app.participation.screening.check_connection` on this participant's tab."""
        return screening.check_connection(self.tab, seconds=seconds, rate_hz=rate_hz, size=size)

    def wait_for_start(self, timeout: float | None = None) -> bool:
        """Block until the experimenter presses Start for this participant (True) or timeout."""
        return self.tab.started.wait(timeout)

    # -- the tab (called by StudyServer) ------------------------------------------------------
    def attach(self, view) -> None:
        self.tab.attach(view)

    def detach(self, view, reason: str = "disconnected") -> None:
        self.tab.detach(view, reason)

    def handle_events(self, view, events: list) -> None:
        self.tab.handle_events(view, events)
