"""The experimenter view's data: a small thread-safe registry the runner and the app update.

The runner writes what only it knows (block, condition, episode), the browser path writes
what only it knows (connection, step, lag, browser fps), the retraining code writes its
progress and each new user-model version. The experimenter view only reads snapshots and
sends commands back through ``command``. Nothing in here is global: one registry per
``StudyServer``.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field, fields, replace
from typing import Any

COMMANDS = ("start", "pause", "resume", "abort", "unabort")


@dataclass(frozen=True)
class ParticipantStatus:
    pid: str
    block: str = ""
    condition: str = ""
    episode: str = ""  # e.g. "3/12" or "practice 1"
    step: str = ""  # e.g. "14/25" or "6.2 s left"
    page: str = ""  # what the tab shows: task, instructions, questionnaire, ...
    state: str = ""  # what the runner is doing: playing, task question, waiting for the user model, ...
    connection: str = "waiting"  # connected, hidden, disconnected, replaced, waiting
    paused: bool = False
    lag_steps: float | None = None  # median lag in steps of the recent actions
    frames_behind: int | None = None  # server's newest frame minus the one on screen (heartbeat)
    browser_fps: int | None = None  # frames the browser showed in its last second
    note: str = ""
    started: float | None = None  # time.time() the session started (the experimenter's elapsed time)
    ended: float | None = None  # time.time() it ended (finished, aborted): elapsed stops there
    position: str = ""  # where in the schedule: "episode 3 of 7", "questionnaire after episode 4", ...
    updated: float = 0.0  # time.time() of the last update


@dataclass(frozen=True)
class ParamVersion:
    version: int
    params: dict
    note: str = ""
    at: float = 0.0


@dataclass
class Training:
    fraction: float | None = None  # None: no progress known (not training, unless ``since``)
    label: str = ""
    since: float | None = None  # time.time() a fit without progress reports started


class StatusRegistry:
    """Thread-safe registry of participant statuses, retraining progress and parameter history."""

    def __init__(self):
        self._lock = threading.Condition()
        self._status: dict[str, ParticipantStatus] = {}
        self._training = Training()
        self._alert = ""
        self._params: list[ParamVersion] = []
        self._version = 0
        self._listeners: list[Callable[[str, str], None]] = []
        self._download: Callable[[], tuple[str, bytes]] | None = None

    # -- participants -----------------------------------------------------------------
    def update(self, pid: str, **changes: Any) -> ParticipantStatus:
        """Set some fields of ``pid``'s status (created on first use); unknown names raise."""
        names = {f.name for f in fields(ParticipantStatus)} - {"pid", "updated"}
        bad = set(changes) - names
        if bad:
            raise TypeError(f"unknown status field(s) {sorted(bad)}; known: {sorted(names)}")
        with self._lock:
            old = self._status.get(pid) or ParticipantStatus(pid=pid)
            if all(getattr(old, k) == v for k, v in changes.items()) and pid in self._status:
                return old
            new = replace(old, updated=time.time(), **changes)
            self._status[pid] = new
            self._bump()
            return new

    def on_status(self, status: dict) -> None:
        """Take a runner status dict (``{"pid": ..., "block": ..., ...}``, e.g. from
        ``sessions.run.runner.SessionRunner(on_status=...)``); keys that are not status fields
        are ignored, so this can be passed as the callback directly."""
        names = {f.name for f in fields(ParticipantStatus)} - {"pid", "updated"}
        pid = status.get("pid")
        if pid is None:
            return
        self.update(str(pid), **{k: v for k, v in status.items() if k in names})

    def get(self, pid: str) -> ParticipantStatus | None:
        with self._lock:
            return self._status.get(pid)

    def remove(self, pid: str) -> None:
        with self._lock:
            if self._status.pop(pid, None) is not None:
                self._bump()

    def snapshot(self) -> list[ParticipantStatus]:
        """All statuses, sorted by pid."""
        with self._lock:
            return [self._status[k] for k in sorted(self._status)]

    # -- retraining and user-model versions -------------------------------------------
    def set_training(self, fraction: float | None, label: str = "", since: float | None = None) -> None:
        """Retraining progress in [0, 1]; None when not training, or (with ``since``) while a
        fit that reports no progress runs."""
        with self._lock:
            f = None if fraction is None else min(1.0, max(0.0, float(fraction)))
            self._training = Training(f, label, since)
            self._bump()

    def set_alert(self, text: str) -> None:
        """What the experimenter must know now, on their page: what stopped the study, or a
        database away meanwhile ("" for nothing)."""
        with self._lock:
            self._alert = str(text)
            self._bump()

    def set_capacity(self, text: str, warn: bool = False) -> None:
        """How many play, the limit and any overload (`study_app.serving.capacity`), for the
        experimenter's page; ``warn``: full or overloaded (shown as a warning)."""
        with self._lock:
            if (text, warn) != getattr(self, "_capacity", ("", False)):
                self._capacity = (str(text), bool(warn))
                self._bump()

    @property
    def capacity(self) -> tuple[str, bool]:
        with self._lock:
            return getattr(self, "_capacity", ("", False))

    @property
    def alert(self) -> str:
        with self._lock:
            return self._alert

    @property
    def training(self) -> Training:
        with self._lock:
            return Training(self._training.fraction, self._training.label, self._training.since)

    def add_params(self, version: int, params: dict, note: str = "") -> None:
        with self._lock:
            self._params.append(ParamVersion(int(version), dict(params), note, time.time()))
            self._bump()

    @property
    def param_history(self) -> list[ParamVersion]:
        with self._lock:
            return list(self._params)

    # -- downloads ----------------------------------------------------------------------
    def set_download(self, provider: Callable[[], tuple[str, bytes]] | None) -> None:
        """``provider() -> (filename, bytes)``: what the experimenter's download button sends."""
        with self._lock:
            self._download = provider
            self._bump()

    @property
    def download(self) -> Callable[[], tuple[str, bytes]] | None:
        with self._lock:
            return self._download

    def set_report(self, provider: Callable[[], tuple[str, bytes]] | None) -> None:
        """``provider() -> (filename, bytes)``: the analysis report the experimenter can download."""
        with self._lock:
            self._report = provider
            self._bump()

    @property
    def report(self) -> Callable[[], tuple[str, bytes]] | None:
        with self._lock:
            return getattr(self, "_report", None)

    # -- the live belief view -----------------------------------------------------------
    def set_watched(self, pid: str | None) -> None:
        """The participant whose beliefs the experimenter watches (None: nobody)."""
        with self._lock:
            self._watched = pid
            self._belief = None
            self._bump()

    @property
    def watched(self) -> str | None:
        with self._lock:
            return getattr(self, "_watched", None)

    def set_belief(self, view: dict | None) -> None:
        """``{"pid", "t", "condition", "png_b64", "kl": [...], "note"}`` of the watched participant's step."""
        with self._lock:
            self._belief = view
            self._bump()

    @property
    def belief(self) -> dict | None:
        with self._lock:
            return getattr(self, "_belief", None)

    # -- the study's results so far ---------------------------------------------------
    def set_summary(self, summary: dict | None) -> None:
        """``{"done": n, "participants": n, "conditions": [...], "measures": {label: {cond: mean}}}``."""
        with self._lock:
            if summary != getattr(self, "_summary", None):
                self._summary = summary
                self._bump()

    @property
    def summary(self) -> dict | None:
        with self._lock:
            return getattr(self, "_summary", None)

    # -- commands from the experimenter view ------------------------------------------
    def on_command(self, callback: Callable[[str, str], None]) -> Callable[[str, str], None]:
        """``callback(pid, command)`` for each experimenter command (start/pause/resume/abort)."""
        with self._lock:
            self._listeners.append(callback)
        return callback

    def command(self, pid: str, command: str) -> None:
        if command not in COMMANDS:
            raise ValueError(f"unknown command {command!r}; known: {COMMANDS}")
        with self._lock:
            listeners = list(self._listeners)
        for cb in listeners:
            cb(pid, command)

    # -- change notification ------------------------------------------------------------
    @property
    def version(self) -> int:
        with self._lock:
            return self._version

    def wait_for_change(self, version: int, timeout: float | None = None) -> int:
        """Block until the registry changes past ``version`` (or timeout); the new version."""
        with self._lock:
            self._lock.wait_for(lambda: self._version != version, timeout)
            return self._version

    def _bump(self) -> None:
        self._version += 1
        self._lock.notify_all()


@dataclass
class LagWindow:
    """Median of the last ``n`` lags (the experimenter's lag column)."""

    n: int = 40
    values: list[int] = field(default_factory=list)

    def add(self, lag: int) -> float:
        self.values.append(lag)
        if len(self.values) > self.n:
            del self.values[0]
        return self.median()

    def median(self) -> float | None:
        if not self.values:
            return None
        v = sorted(self.values)
        m = len(v) // 2
        return float(v[m]) if len(v) % 2 else (v[m - 1] + v[m]) / 2.0
