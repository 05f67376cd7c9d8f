"""The single step loop shared by live studies, simulation, replay and tests (Algorithm 1's inner loop)."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol

from assistant.base import Assistant, Participant


@dataclass
class Step:
    t: int
    ambient: Any
    shown: Any
    action: Any
    reward: float
    measures: dict = field(default_factory=dict)


@dataclass
class Episode:
    task: Any
    seed: int | None
    steps: list[Step] = field(default_factory=list)

    @property
    def shown(self) -> list:
        return [s.shown for s in self.steps]

    @property
    def actions(self) -> list:
        return [s.action for s in self.steps]


class Clock(Protocol):
    def tick(self) -> None:
        """Block until the loop may take its next step."""


class VirtualClock:
    """Headless runs: every step happens as soon as the CPU allows."""

    def tick(self) -> None:
        return None


class RealTimeClock:
    """Steps at a fixed rate (real-time domains); late ticks are not made up with bursts."""

    def __init__(self, rate_hz: float):
        self.period = 1.0 / rate_hz
        self._next: float | None = None

    def tick(self) -> None:
        now = time.monotonic()
        if self._next is None:
            self._next = now
        wait = self._next - now
        if wait > 0:
            time.sleep(wait)
        self._next = max(self._next + self.period, time.monotonic() - self.period)


Measure = Callable[[dict, Any, dict], dict]  # (info_t, action, next_info) -> measures


def run_episode(
    env,
    assistant: Assistant,
    participant: Participant,
    *,
    seed: int | None = None,
    options: dict | None = None,
    clock: Clock | None = None,
    measure: Measure | None = None,
    on_start: Callable[[Episode, dict], None] | None = None,
    on_step: Callable[[Step], None] | None = None,
    on_show: Callable[[int, dict, Any], None] | None = None,
) -> Episode:
    """Run one episode: env -> assistant -> participant -> env, until the env ends it.

    ``measure(info_t, action, next_info)`` gives the step's dependent measures; a
    participant with ``internal_measures(info_t)`` (a simulated user) adds its internal
    state scored against the truth. ``on_start(episode, info)`` runs once the task is
    known, before anything is shown; ``on_step`` sees each step as soon as it exists (a
    store appends it there, before the next frame is shown); ``on_show(t, info, shown)``
    as each observation is chosen, before the participant sees it (the experimenter's
    belief view reads the assistant then). The end-of-episode task
    question and learning belong to the caller (`sessions.run.runner`).
    """
    clock = clock or VirtualClock()
    obs, info = env.reset(seed=seed, options=options)
    episode = Episode(task=info.get("task"), seed=seed)
    if on_start:
        on_start(episode, info)
    participant.reset(info.get("task"))
    internal = getattr(participant, "internal_measures", None)
    shown = assistant.reset(obs, info)
    t = 0
    while True:
        if on_show:
            on_show(t, info, shown)
        clock.tick()
        action = participant.act(shown)
        next_obs, reward, terminated, truncated, next_info = env.step(action)
        m = measure(info, action, next_info) if measure else {}
        if internal is not None:
            m.update(internal(info))
        step = Step(t=t, ambient=obs, shown=shown, action=action, reward=float(reward), measures=m)
        episode.steps.append(step)
        if on_step:
            on_step(step)
        if terminated or truncated:
            break
        obs, info = next_obs, next_info
        shown = assistant.step(action, obs, info)
        t += 1
    return episode
