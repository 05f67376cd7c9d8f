"""Per-step latency of any assistant, for benchmarks and diagnostics."""

from __future__ import annotations

import time

from assistant.base import Assistant


class TimedAssistant(Assistant):
    """Wraps an assistant and records how long each call takes: ``first`` holds the
    episode-start (``reset``) times, ``later`` every other step's, in seconds."""

    def __init__(self, inner: Assistant):
        self.inner = inner
        self.name = inner.name
        self.first: list[float] = []
        self.later: list[float] = []

    @property
    def times(self) -> list[float]:
        return self.first + self.later

    def reset(self, obs, info):
        t = time.perf_counter()
        out = self.inner.reset(obs, info)
        self.first.append(time.perf_counter() - t)
        return out

    def step(self, action, obs, info):
        t = time.perf_counter()
        out = self.inner.step(action, obs, info)
        self.later.append(time.perf_counter() - t)
        return out
