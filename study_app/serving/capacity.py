"""`Capacity`: how many participants one server lets play at once, and whether it keeps up.

Two rules decide whether a new participant may start (`SessionsHost.on_participant`):

- at most ``max_participants`` sessions at once (``serve --max-participants``; the default
  comes from the measured server CPU of one session's step, `default_max_participants`);
- the live health check: while any real-time session steps at less than ``threshold`` (0.9)
  of its target rate over its last ``window_s`` (what its `StepTimer` measured), the server
  is overloaded, and nobody new starts until every session has kept up for ``hold_s``.

The default assumes the sessions can use every core; one Python process runs its threads
under one interpreter lock, and the measured steps spend much of their time in C (Box2D,
numpy, torch, PIL, SQLite) that releases it, but on many cores the health check is what
holds the line.

A participant turned away sees the "study is full" page and nothing about them is stored, so
the same link starts them later. Nobody already playing is touched. The experimenter's page
shows how many play, the limit, the overload and how many were turned away.
"""

from __future__ import annotations

import math
import os
import threading
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass

from study_app.participation.status import StatusRegistry


@dataclass(frozen=True)
class StepCost:
    """The server's CPU milliseconds per step of one session (environment, assistant,
    frame drawing and encoding, store commit, viser's send), and where it was measured."""

    cpu_ms: float
    measured: str


# `benchmarks/bench_session_cost.py` (one session of the shipped protocol's costliest
# condition, a stand-in participant drawing and encoding every frame, SQLite store, virtual
# clock: the process's CPU time per step), 2026-12-18 on the project's shared 2-core machine
# (load average in brackets), plus VIEWER_MS. Rerun it after a change that makes a step dearer.
VIEWER_MS = 7.4
"""viser's part of a step (its event loop, message packing, the websocket): Car Racing's
server process took 21.2 ms of CPU per step with one Chromium tab
(`benchmarks/bench_carracing_browser.py`, ASE, load 12-14) against 13.8 ms for the stand-in
(load 3): measured apart, so on the safe side."""

STEP_COSTS: dict[str, StepCost] = {
    "gridnav": StepCost(23.0 + VIEWER_MS, "ase: 23.0 ms (load 1.5) + viser"),
    "indoor": StepCost(22.6 + VIEWER_MS, "ase: 22.6 ms (load 1.5) + viser"),
    "mnist": StepCost(5.1 + VIEWER_MS, "ase: 5.1 ms (load 1.4) + viser"),
    "lander": StepCost(2.2 + VIEWER_MS, "ase: 1.8 to 2.2 ms over 3 runs (load 1.4 to 2.8) + viser"),
    "carracing": StepCost(13.8 + VIEWER_MS, "ase, tiny world model (every preset's shapes): 13.8 ms (load 3.0) + viser"),
}

TURN_BASED_STEPS_PER_S = 4.0
"""A quick participant's key presses per second in a turn-based task: its sessions' rate."""

HEADROOM = 0.7
"""The share of the cores the default lets the sessions use (the rest: viser's event loop,
the experimenter's page, retraining, other processes, bursts)."""


def usable_cores() -> int:
    """The cores this process may run on (its CPU affinity, which containers and taskset set)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def step_cost(domain: str) -> StepCost:
    """The measured cost of ``domain``'s step; a domain not measured here gets the dearest
    measured one (a guess on the safe side, said so on the experimenter's page)."""
    if domain in STEP_COSTS:
        return STEP_COSTS[domain]
    dearest = max(STEP_COSTS.values(), key=lambda c: c.cpu_ms)
    return StepCost(dearest.cpu_ms, f"not measured for {domain}: the dearest measured domain's {dearest.cpu_ms:g} ms")


def default_max_participants(domain: str, rate_hz: float | None, cores: int | None = None) -> int:
    """floor(cores * 1000 ms / (CPU ms per step * steps per second) * HEADROOM), at least 1:
    ``rate_hz`` is a real-time domain's rate (None: turn-based, `TURN_BASED_STEPS_PER_S`)."""
    cores = usable_cores() if cores is None else cores
    steps_per_s = rate_hz or TURN_BASED_STEPS_PER_S
    return max(1, math.floor(cores * 1000.0 / (step_cost(domain).cpu_ms * steps_per_s) * HEADROOM))


@dataclass(frozen=True)
class Slow:
    """A real-time session below the threshold: its pid, the steps per second it achieved and its target."""

    pid: str
    achieved_hz: float
    target_hz: float


class Capacity:
    """The admission rules of one server. ``participants()``: the server's participants (each
    with ``timer``, ``controls``, ``pid``); only those stepping a real-time episode right now
    are measured."""

    def __init__(
        self,
        max_participants: int,
        participants: Callable[[], Iterable],
        registry: StatusRegistry,
        *,
        threshold: float = 0.9,
        window_s: float = 3.0,
        hold_s: float = 10.0,
        every_s: float = 0.5,
        clock: Callable[[], float] = time.monotonic,
        basis: str = "",
    ):
        if max_participants < 1:
            raise ValueError(f"--max-participants: at least 1, got {max_participants}")
        self.max_participants = int(max_participants)
        self.participants = participants
        self.registry = registry
        self.threshold, self.window_s, self.hold_s, self.every_s = threshold, window_s, hold_s, every_s
        self.clock = clock
        self.basis = basis  # how the limit was chosen, for the experimenter's page
        self.turned_away = 0
        self.playing = 0
        self._lock = threading.Lock()
        self._slow: list[Slow] = []
        self._overloaded_until = -math.inf

    # -- the health check ----------------------------------------------------------------
    def check(self) -> list[Slow]:
        """Measure every real-time session now; the ones below the threshold (also kept: an
        overload holds the door shut for ``hold_s`` after the last one)."""
        slow = []
        for p in list(self.participants()):
            controls = getattr(p, "controls", None)
            if controls is None or not controls.realtime or not controls.rate_hz:
                continue
            achieved = p.timer.achieved_hz(self.window_s)
            if achieved is not None and achieved < self.threshold * controls.rate_hz:
                slow.append(Slow(p.pid, achieved, float(controls.rate_hz)))
        with self._lock:
            self._slow = slow
            if slow:
                self._overloaded_until = self.clock() + self.hold_s
        self._publish()
        return slow

    @property
    def overloaded(self) -> bool:
        with self._lock:
            return self.clock() < self._overloaded_until

    def watch(self, closed: threading.Event) -> threading.Thread:
        """`check` every ``every_s`` in a thread of its own, until ``closed``."""

        def loop() -> None:
            while not closed.wait(self.every_s):
                self.check()

        thread = threading.Thread(target=loop, name="ase-capacity", daemon=True)
        thread.start()
        return thread

    # -- admission -------------------------------------------------------------------------
    def refusal(self, playing: int) -> str:
        """Why a new participant cannot start now, with ``playing`` sessions live ("" when
        they can); a refusal is counted."""
        self.playing = playing
        if playing >= self.max_participants:
            why = f"{playing} of at most {self.max_participants} playing"
        elif self.overloaded:
            why = "the server is overloaded"
        else:
            self._publish()
            return ""
        with self._lock:
            self.turned_away += 1
        self._publish()
        return why

    def set_playing(self, playing: int) -> None:
        self.playing = playing
        self._publish()

    def summary(self) -> str:
        """One line for the experimenter's page."""
        with self._lock:
            slow, turned = list(self._slow), self.turned_away
        overloaded = self.overloaded
        line = f"Playing now: {self.playing} of at most {self.max_participants}"
        if self.basis:
            line += f" ({self.basis})"
        line += "."
        if slow or overloaded:
            shown = slow or []
            line += (
                " OVERLOADED: "
                + (
                    ", ".join(f"{s.pid} steps at {s.achieved_hz:.1f} of {s.target_hz:g} per second" for s in shown)
                    if shown
                    else "sessions fell below the rate in the last seconds"
                )
                + f" (below {self.threshold:.0%} of the rate); new participants are asked to come back later."
            )
        elif self.playing >= self.max_participants:
            line += " FULL: new participants are asked to come back later."
        if turned:
            line += f" Turned away so far: {turned}."
        return line

    def _publish(self) -> None:
        self.registry.set_capacity(self.summary(), warn=self.overloaded or self.playing >= self.max_participants)
