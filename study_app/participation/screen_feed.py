"""`ScreenFeed`: what a participant's tab is shown at each step of an episode.

It holds the episode's screen (a `domains.base.Screen` or a plain callable; gridnav's
depends on the task, ``screen_for_task``), draws and encodes the shown observation, puts
the task page up when another page is showing, pushes the frame with its step text and
the words to say aloud, and keeps the step count and the lag window of the experimenter's
lag column. `BrowserParticipant.act` calls it with the tab's lock held.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from study_app.participation.frames import encode_frame
from study_app.participation.status import LagWindow
from study_app.participation.tab import TabController
from study_app.web import pages


class ScreenFeed:
    def __init__(
        self,
        screen: Callable[[Any], np.ndarray] | None = None,
        screen_for_task: Callable[[Any], Callable[[Any], np.ndarray]] | None = None,
        *,
        max_steps: int | None = None,
        label: str = "",
        image_format: str | None = None,
    ):
        self.screen = screen
        self.screen_for_task = screen_for_task
        self.max_steps = max_steps
        self.label = label
        self.image_format = image_format
        self.controls = None  # the domain's Controls (legend, realtime, rate_hz), set by the participant
        self.t = 0  # the step about to be shown
        self._lag = LagWindow()

    @property
    def realtime(self) -> bool:
        return bool(self.controls is not None and self.controls.realtime)

    def reset(self, task: Any) -> None:
        """A new episode: the screen for ``task``, the step count from 0."""
        if self.screen_for_task is not None:
            self.screen = self.screen_for_task(task)
        if self.screen is None:
            raise RuntimeError("BrowserParticipant needs a screen (or screen_for_task) to draw frames")
        if callable(getattr(self.screen, "reset", None)):  # a domains.base.Screen
            self.screen.reset(task)
        self.t = 0

    def encode(self, shown: Any) -> tuple[str, int, float]:
        """The shown observation drawn and encoded: (data URL, bytes, encoding ms)."""
        frame = getattr(self.screen, "frame", None)
        image = frame(shown) if callable(frame) else self.screen(shown)
        return encode_frame(image, self.image_format or ("jpeg" if self.realtime else "png"))

    def speech(self, shown: Any) -> str | None:
        """The screen's words to say aloud with this frame (`domains.base.Screen.speech`), if any."""
        speech = getattr(self.screen, "speech", None)
        return speech(shown) if callable(speech) else None

    def step_text(self, t: int) -> str:
        controls = self.controls
        if self.realtime and self.max_steps and controls.rate_hz:
            return f"{t / controls.rate_hz:.0f} s of at most {self.max_steps / controls.rate_hz:.0f} s"
        if self.max_steps:
            return f"step {t + 1} of {self.max_steps}"
        return f"step {t + 1}"

    def show(self, tab: TabController, url: str, t: int, speech: str | None = None) -> int:
        """Push step ``t``'s frame (the task page first, when another page shows); its frame id."""
        fid = tab.fid + 1
        step = self.step_text(t)
        step = step[0].upper() + step[1:]
        tab.status_text = f"{self.label}  ·  {step}" if self.label else step
        if tab.page_id != "task":
            legend = dict(self.controls.legend) if self.controls is not None else {}
            tab.frame_url = url
            tab.show("task", lambda: pages.task_body(tab.status_text, legend, tab.frame_url, tab.banner), keys=tab.capture)
        tab.push_frame(url, fid, speech)
        return fid

    def lag(self, lag_steps: int | None) -> float | None:
        """The median lag of the recent steps, with this one's (when it has one)."""
        return self._lag.add(lag_steps) if lag_steps is not None else self._lag.median()

    def observe(self, action: Any) -> None:
        observe = getattr(self.screen, "observe_action", None)
        if callable(observe):  # screens with history (gridnav practice shading)
            observe(action)
