"""Clocks and the per-step timing of a browser participant.

Everything in the browser path that reads the time reads it from a `Clock`, so tests of
timing (wait, pause, lag, the reconnect grace) run on a `FakeClock` they move by hand
instead of asserting on real time. Waits on a condition variable still wake up in real
time; only what they measure and when they give up come from the clock.
"""

from __future__ import annotations

import threading
import time
from typing import Protocol

from study_app.participation.frames import StepTiming
from study_app.web.keys import KeyEvent


class Clock(Protocol):
    def monotonic(self) -> float: ...

    def time(self) -> float: ...


class SystemClock:
    """The real clocks: ``time.monotonic`` for durations, ``time.time`` for the store."""

    monotonic = staticmethod(time.monotonic)
    time = staticmethod(time.time)


class FakeClock:
    """A clock that moves only when told (``advance``); ``time()`` is ``epoch`` plus that."""

    def __init__(self, start: float = 1000.0, epoch: float = 1.7e9):
        self._t = float(start)
        self._epoch = float(epoch) - float(start)
        self._lock = threading.Lock()

    def monotonic(self) -> float:
        with self._lock:
            return self._t

    def time(self) -> float:
        return self._epoch + self.monotonic()

    def advance(self, seconds: float) -> None:
        with self._lock:
            self._t += float(seconds)


class StepTimer:
    """The `StepTiming` of each step of the current episode: the frame is sent
    (``frame_sent``), the participant acts (``acted``); lag in steps from the frame a key
    event was made on."""

    def __init__(self, clock: Clock):
        self.clock = clock
        self.timings: list[StepTiming] = []
        self._frame_step: dict[int, int] = {}
        self._sent_at = 0.0

    def reset(self) -> None:
        self.timings = []
        self._frame_step = {}

    def frame_sent(self, t: int, frame: int, encode_ms: float, frame_bytes: int) -> StepTiming:
        self._frame_step[frame] = t
        self._sent_at = self.clock.monotonic()
        return StepTiming(t=t, frame=frame, frame_sent=self.clock.time(), encode_ms=encode_ms, frame_bytes=frame_bytes)

    def lag_of(self, event: KeyEvent, t: int) -> int | None:
        """Steps between the frame ``event`` was made on and step ``t`` (None: not this episode's)."""
        step = self._frame_step.get(event.frame)
        return None if step is None else t - step

    def acted(self, timing: StepTiming, action) -> StepTiming:
        timing.wait_ms = (self.clock.monotonic() - self._sent_at) * 1000.0
        timing.action = action
        timing.action_at = self.clock.time()
        self.timings.append(timing)
        return timing

    def achieved_hz(self, window_s: float = 3.0) -> float | None:
        """Steps per second of this episode over its last ``window_s``, from when each
        action was handed to the loop, the time paused left out (what the server's health
        check reads). None when not stepping now: fewer than 3 steps in the window, or the
        last one older than the window (between episodes, on another page)."""
        recent = self.timings[-max(3, int(window_s * 240)) :]  # a copy: the runner's thread appends
        now = self.clock.time()
        recent = [t for t in recent if t.action_at is not None and t.action_at >= now - window_s]
        if len(recent) < 3:
            return None
        spent = sum(max(0.0, b.action_at - a.action_at - b.paused_s) for a, b in zip(recent, recent[1:]))
        return (len(recent) - 1) / spent if spent > 0 else None

    @property
    def last(self) -> StepTiming | None:
        return self.timings[-1] if self.timings else None
