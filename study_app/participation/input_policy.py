"""How a step's action comes from the keyboard: turn-based or real-time.

Both are called by `BrowserParticipant.act` with the tab's condition variable held, after
the step's frame was sent; both fill in the step's `StepTiming` (lag, key events, paused
time) and return the action.

- `TurnBased`: block until a task key is pressed *on this frame* (a press made on an older
  frame is stale: a double press is one action on what was seen); an experimenter pause
  holds it, and a key pressed during the pause is dropped with a cue to press again.
- `RealTime`: the action of the keys held right now, never waiting, except while the tab
  is hidden, gone (within the grace) or paused, and, with ``start_on_key``, until a fresh
  key press after the start of an episode or any interruption ("Press the space bar to
  start": the space bar or any task key).
"""

from __future__ import annotations

from typing import Any

from study_app.participation.frames import StepTiming
from study_app.participation.step_timer import StepTimer
from study_app.participation.tab import TabController
from study_app.web.keys import KeyEvent

START_KEY = "space"
"""Starts (and continues) a real-time episode, besides any task key."""


class TurnBased:
    realtime = False

    def __init__(self, keymap: dict[str, Any], *, accept_stale_presses: bool = False):
        self.keymap = keymap
        self.accept_stale_presses = accept_stale_presses
        self.dropped_in_pause = 0

    def capture(self, keys: list[str]) -> list[str]:
        return list(keys)

    def reset(self, tab: TabController) -> None:
        tab.interrupted_at = None

    def action(self, tab: TabController, timer: StepTimer, fid: int, timing: StepTiming) -> Any:
        press, stale, paused = self._wait_for_press(tab, fid)
        timing.stale_presses, timing.paused_s = stale, paused
        timing.key_events = 1
        timing.lag_steps = timer.lag_of(press, timing.t)
        tab.key_log = []
        return self.keymap[press.key]

    def _wait_for_press(self, tab: TabController, fid: int) -> tuple[KeyEvent, int, float]:
        """The first task-key press made on frame ``fid`` (press, stale presses, paused s)."""
        stale, paused = 0, 0.0
        while True:
            paused += tab.require_view("act")
            if tab.paused:
                paused += self._hold(tab)
                continue
            while tab.presses:
                p = tab.presses.popleft()
                if p.key not in self.keymap:
                    continue
                if p.frame == fid or self.accept_stale_presses:
                    if tab.banner is not None:
                        tab.set_banner(None)
                    return p, stale, paused
                stale += 1
            tab.wait()

    def _hold(self, tab: TabController) -> float:
        """While the experimenter pauses: seconds held. Presses made meanwhile are dropped,
        and the participant is told so at once and again when the game continues."""
        t0 = tab.clock.monotonic()
        tab.set_banner("Paused by the experimenter")
        while tab.paused and not tab.aborted and tab.view is not None:
            if any(p.key in self.keymap for p in tab.presses):
                tab.set_banner("Paused by the experimenter. That key press was not used: press it again when the game continues.")
            tab.wait()
        dropped = sum(p.key in self.keymap for p in tab.presses)
        self.dropped_in_pause += dropped
        tab.set_banner("Resumed. Your key press during the pause was not used: please press again." if dropped else None)
        tab.presses.clear()
        return tab.clock.monotonic() - t0


class RealTime:
    realtime = True

    def __init__(self, keymap: dict[str, Any], idle_action: Any, *, start_on_key: bool = True):
        self.keymap = keymap
        self.idle_action = idle_action
        self.start_on_key = start_on_key

    def capture(self, keys: list[str]) -> list[str]:
        return list(keys) + ([START_KEY] if self.start_on_key and START_KEY not in keys else [])

    def reset(self, tab: TabController) -> None:
        tab.interrupted_at = tab.clock.monotonic() if self.start_on_key else None

    def action(self, tab: TabController, timer: StepTimer, fid: int, timing: StepTiming) -> Any:
        timing.paused_s = self._wait_until_playing(tab, first=not timer.timings)
        action = tab.held.action(self.keymap, self.idle_action)
        events, tab.key_log = tab.key_log, []
        tab.presses.clear()
        timing.key_events = len(events)
        if events:
            timing.lag_steps = timer.lag_of(events[-1], timing.t)
        return action

    def _starts(self, p: KeyEvent) -> bool:
        return p.key in self.keymap or p.key == START_KEY

    def _wait_until_playing(self, tab: TabController, first: bool) -> float:
        """Hold while the tab is hidden, gone (within the grace) or paused by the
        experimenter; then, if armed, wait for a fresh key press. Seconds spent waiting
        (0 before the first step: waiting to start is not a pause)."""
        t0 = tab.clock.monotonic()
        while True:
            tab.require_view("act")
            if tab.paused:
                tab.set_banner("Paused by the experimenter")
                if self.start_on_key and tab.interrupted_at is None:
                    tab.interrupted_at = tab.clock.monotonic()
            elif not tab.visible:
                tab.set_banner("Paused")
            elif self.start_on_key and tab.interrupted_at is not None:
                tab.set_banner("Press the space bar to start" if first else "Press the space bar to continue")
                since = tab.interrupted_at
                if any(p.received >= since and self._starts(p) for p in tab.presses):
                    tab.interrupted_at = None
                    tab.set_banner(None)
                    return 0.0 if first else tab.clock.monotonic() - t0
            else:
                tab.set_banner(None)
                return tab.clock.monotonic() - t0
            tab.wait()
