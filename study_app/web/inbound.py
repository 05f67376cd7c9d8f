"""Per-connection limits on what a client sends: no connection can slow, starve or exhaust the server.

Why: viser reads every message of every connection as fast as it comes, deserializes it, puts two
tasks on the one event loop and hands GUI callbacks to one thread pool that all tabs share; its
own size limit is 50 MiB. One client flooding its hidden input box raised an honest
participant's step latency fifteen-fold, and one 49 MB message added 780 MB that was never given
back (issue 23). `Inbound` is the `study_app.web.door.Door` policy that stops that, per
connection, before anything of viser runs:

- ``max_message`` (`Limits.max_message`, 64 KiB): a longer frame closes the connection (1009)
  before its payload is read (``websockets``' ``max_size``). The longest message a participant
  sends is the channel's value with a full outbox (256 unacknowledged events, `study.js`) and a
  hello with the longest link the server reads: about 23 KB (``tests/test_inbound.py`` builds
  it), so 64 KiB leaves room and is 800 times below viser's limit.
- a token bucket per connection (`Limits.rate` messages/s, `Limits.burst`): a message over
  budget is dropped at ``recv``: never deserialized, no task, no thread-pool work, and the
  connection is not read again until its budget allows one more (the rest of a flood waits in
  the client's own socket: beyond one socket read that websockets has parsed, the server does
  not even parse its frames). viser's client throttles GUI updates to one per 50 ms and camera
  moves to one per 20 ms, so a browser sends at most about 70 a second (Chromium playing with
  keys held and tapped: 22 in its busiest second, ``benchmarks/bench_flood.py``); a connection
  over budget for more than `Limits.flood_s` is closed (1008) and logged in one line.
- only what our page sends is let through (`Limits.kinds`: the channel's ``GuiUpdateMessage``,
  which may set only a text ``value``, and viser's ``ViewerCameraMessage`` that registers a
  tab): anything else, or anything that does not deserialize (msgpack garbage, wrong types,
  deep nesting), is dropped and counted, and logged once per connection, not a traceback per
  message.

websockets stops reading a socket once ``max_queue`` (16) frames wait (after the read that
brought them), and the channel (`study_app.web.keys.Channel`) runs at most one callback
per tab at a time, so neither the event loop's tasks nor the pool grow with one client's speed.
"""

from __future__ import annotations

import asyncio
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any
from urllib.parse import parse_qs, urlsplit

CLOSE_S = 1.0
"""How long a flooding connection's close waits for its peer before dropping it."""


@dataclass(frozen=True)
class Limits:
    """What one connection may send."""

    max_message: int = 64 * 1024
    rate: float = 100.0  # messages per second, sustained (viser's client: at most about 70)
    burst: float = 200.0  # messages at once
    flood_s: float = 1.0  # over budget this long: closed
    kinds: frozenset[str] = frozenset({"GuiUpdateMessage", "ViewerCameraMessage"})


@dataclass
class Meter:
    """One connection's budget and counts."""

    address: str
    pid: str
    tokens: float
    last: float
    accepted: int = 0
    dropped: int = 0  # over budget
    malformed: int = 0  # not what our page sends
    flood_since: float | None = None
    closing: bool = False


def _log(line: str) -> None:
    print(f"{time.strftime('%H:%M:%S')} {line}", file=sys.stderr, flush=True)


class Inbound:
    """The per-connection limits of one server: `guard` and `closed` for the door.

    ``log(line)``: where the one line per misbehaving connection goes (stderr with the time).
    ``on_close(meter)``: called when a connection ends that dropped anything (e.g. to note it on
    the experimenter's page).
    """

    def __init__(
        self,
        limits: Limits | None = None,
        *,
        log: Callable[[str], None] = _log,
        on_close: Callable[[Meter], None] | None = None,
        clock: Callable[[], float] = time.monotonic,
    ):
        from viser import _messages

        self.limits = limits or Limits()
        self._message = _messages.Message
        self._log = log
        self._on_close = on_close
        self._clock = clock
        self._lock = threading.Lock()
        self._live: dict[int, Meter] = {}
        self._totals = {"connections": 0, "accepted": 0, "dropped": 0, "malformed": 0, "closed_flooding": 0}

    @property
    def max_message(self) -> int:
        return self.limits.max_message

    # -- the door's hooks ---------------------------------------------------------------
    def guard(self, connection) -> None:
        """Meter ``connection``: its ``recv`` returns only messages within budget and well formed."""
        meter = Meter(address=_address(connection), pid=_pid(connection), tokens=self.limits.burst, last=self._clock())
        with self._lock:
            self._live[id(connection)] = meter
            self._totals["connections"] += 1
        original = connection.recv

        async def recv(*args, **kwargs):
            while True:
                raw = await original(*args, **kwargs)  # raises ConnectionClosed once closed: viser's end of it
                if self._admit(meter, raw):
                    return raw
                if meter.closing:
                    await connection.wait_closed()  # not read meanwhile: then recv raises ConnectionClosed
                    continue
                if meter.flood_since is not None and self._clock() - meter.flood_since >= self.limits.flood_s:
                    meter.closing = True
                    with self._lock:
                        self._totals["closed_flooding"] += 1
                    self._log(
                        f"ase-study serve: closed the connection from {meter.address}{_who(meter)}: over its budget of "
                        f"{self.limits.rate:g} messages/s for {self.limits.flood_s:g} s ({meter.accepted:,} accepted, "
                        f"{meter.dropped:,} dropped, {meter.malformed:,} malformed; the rest was not read)"
                    )
                    # a flood is not read on: its close frame waits behind it, so the close gives up
                    # after CLOSE_S and drops the TCP connection
                    connection.close_timeout = CLOSE_S
                    closing = asyncio.ensure_future(connection.close(1008, "too many messages"))
                    await connection.wait_closed()
                    await closing
                    continue
                if meter.flood_since is not None:
                    # over budget: not read again before its budget allows one more message, so the
                    # rest of a flood waits in its own socket (websockets stops reading at 16 queued
                    # frames) and costs this process nothing, not even parsing its frames
                    await asyncio.sleep(max(0.0, (1.0 - meter.tokens) / self.limits.rate))

        connection.recv = recv

    def closed(self, connection) -> None:
        with self._lock:
            meter = self._live.pop(id(connection), None)
            if meter is None:
                return
            for k in ("accepted", "dropped", "malformed"):
                self._totals[k] += getattr(meter, k)
        if self._on_close is not None and (meter.dropped or meter.malformed):
            self._on_close(meter)

    # -- what the experimenter sees -----------------------------------------------------------
    def figures(self) -> dict[str, int]:
        """Counts over every connection so far (open ones included): connections, accepted,
        dropped (over budget), malformed, closed_flooding."""
        with self._lock:
            out = dict(self._totals)
            for m in self._live.values():
                for k in ("accepted", "dropped", "malformed"):
                    out[k] += getattr(m, k)
        return out

    # -- one message ----------------------------------------------------------------------
    def _admit(self, meter: Meter, raw: Any) -> bool:
        """Whether ``raw`` goes on to viser; counts it either way."""
        if meter.closing:
            meter.dropped += 1
            return False
        now = self._clock()
        lim = self.limits
        meter.tokens = min(lim.burst, meter.tokens + (now - meter.last) * lim.rate)
        meter.last = now
        if meter.tokens < 1.0:
            meter.dropped += 1
            if meter.flood_since is None:
                meter.flood_since = now
            return False
        if meter.tokens >= lim.burst / 2:
            meter.flood_since = None  # it slowed down: a burst, not a flood
        meter.tokens -= 1.0
        problem = self._problem(raw)
        if problem:
            meter.malformed += 1
            if meter.malformed == 1:
                self._log(
                    f"ase-study serve: dropping malformed messages from {meter.address}{_who(meter)} "
                    f"(first: {problem}); counted, not logged again for this connection"
                )
            return False
        meter.accepted += 1
        return True

    def _problem(self, raw: Any) -> str:
        """Why ``raw`` is not a message our page sends ("" when it is)."""
        if not isinstance(raw, bytes):
            return "a text frame"
        try:
            message = self._message.deserialize(raw)
        except Exception as exc:  # msgpack garbage, unknown type, missing fields, RecursionError
            return f"does not deserialize ({type(exc).__name__})"
        kind = type(message).__name__
        if kind not in self.limits.kinds:
            return f"a {kind}, which this page never sends"
        if kind == "GuiUpdateMessage":
            updates = getattr(message, "updates", None)
            if not isinstance(updates, dict) or set(updates) != {"value"} or not isinstance(updates["value"], str):
                return "a GUI update other than a text value"
        return ""


def _address(connection) -> str:
    addr = getattr(connection, "remote_address", None)
    if isinstance(addr, tuple) and len(addr) >= 2:
        return f"{addr[0]}:{addr[1]}"
    return str(addr or "?")


def _pid(connection) -> str:
    """The participant id the connection's URL claims ("" when none): for the log line only."""
    request = getattr(connection, "request", None)
    path = getattr(request, "path", "") or ""
    query = parse_qs(urlsplit(path).query)
    for key in ("pid", "PROLIFIC_PID", "workerId"):
        if query.get(key):
            return query[key][0][:64]
    return ""


def _who(meter: Meter) -> str:
    return f" (claiming pid {meter.pid!r})" if meter.pid else ""
