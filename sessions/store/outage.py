"""A database that is away for a while: a PostgreSQL server restarting, a full disk.

`Availability` is what a `sessions.store.connection.Connection` knows about its database:
up, ``unreachable`` (the PostgreSQL server went away; its connection is reopened on the
next try) or ``full`` (SQLite's "database or disk is full", PostgreSQL's ``disk_full``).

Every statement, and every writer method that needs several (a transaction), is one unit
of work (`Connection.unit`). A unit that meets a database away fails with
`StoreUnavailable`, one line, by default: the command line and simulations stop there. A
serving study makes its connection wait (`Connection.wait_out`): the unit is then retried
whole, with exponential backoff and jitter (tenacity), until the database is back, so a
participant's step is delayed, never lost. An unreachable database is given up after
``limit_s`` (the unit raises, and whoever watches the store stops the study); a full disk
is waited out as long as the store is open (nothing was written, and freeing space is the
operator's fix). Units that retry are listed (`Availability.waiting_since`) so that the
serving layer can tell whom the outage holds up.
"""

from __future__ import annotations

import sqlite3
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import TypeVar

import tenacity

from sessions.store.errors import StoreUnavailable

UNREACHABLE = "unreachable"
FULL = "full"
T = TypeVar("T")

BACKOFF_INITIAL_S = 0.05
BACKOFF_MAX_S = 1.0
"""A unit's retries: from 50 ms, doubling (with jitter) up to 1 s between tries."""


@dataclass(frozen=True)
class Outage:
    state: str  # UNREACHABLE or FULL
    since: float  # time.time() of the first failure
    detail: str  # the error, one line

    def describe(self, name: str, now: float | None = None) -> str:
        what = "is unreachable" if self.state == UNREACHABLE else "cannot be written: the disk is full"
        held = (now or time.time()) - self.since
        return f"the database {name} {what} ({self.detail})" + (f", for {held:.0f} s now" if held >= 1 else "")


def classify(exc: BaseException, broken: bool) -> str | None:
    """UNREACHABLE, FULL or None (an error of the statement itself) for an error a database
    call raised; ``broken``: the connection is lost (psycopg's ``closed`` or ``broken``)."""
    if isinstance(exc, sqlite3.OperationalError):
        full = getattr(exc, "sqlite_errorcode", None) == sqlite3.SQLITE_FULL or "database or disk is full" in str(exc)
        return FULL if full else None
    psycopg = sys.modules.get("psycopg")
    if psycopg is None or not isinstance(exc, psycopg.Error):
        return None
    if isinstance(exc, psycopg.errors.DiskFull):
        return FULL
    if isinstance(exc, psycopg.OperationalError) and broken:
        return UNREACHABLE
    return None


def one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


class Availability:
    """The state of one connection's database, shared by every thread that uses it.

    ``limit_s``: how long units wait for an unreachable database (None: they do not wait).
    ``closing``: set when the store closes: waiting units give up at once.
    Listeners (`listen`) hear every change of ``outage``, on the thread that saw it: they
    must be quick, and never use the store.
    """

    def __init__(self, name: str):
        self.name = name
        self.limit_s: float | None = None
        self.closing = threading.Event()
        self.outage: Outage | None = None
        self._lock = threading.Lock()
        self._waiting: dict[int, float] = {}  # thread ident -> time.time() it began to wait
        self._listeners: list[Callable[[Outage | None], None]] = []

    @property
    def up(self) -> bool:
        return self.outage is None

    def listen(self, callback: Callable[[Outage | None], None]) -> None:
        self._listeners.append(callback)

    def _set(self, outage: Outage | None) -> None:
        for callback in list(self._listeners):
            callback(outage)

    def failed(self, state: str, exc: BaseException) -> StoreUnavailable:
        """A unit met the database away: the outage starts (or goes on); the error to raise."""
        with self._lock:
            old = self.outage
            changed = old is None or old.state != state
            if changed:
                self.outage = Outage(state, time.time(), one_line(exc))
            outage = self.outage
        assert outage is not None
        if changed:
            self._set(outage)
        return StoreUnavailable(outage.describe(self.name))

    def worked(self, wrote: bool) -> None:
        """A unit went through: an unreachable database is back; a full disk only once a
        write went through (``wrote``: reads work on a full disk)."""
        outage = self.outage
        if outage is None or (outage.state == FULL and not wrote):
            return
        with self._lock:
            if self.outage is not outage:
                return
            self.outage = None
        self._set(None)

    def over_limit(self) -> bool:
        """An unreachable database past ``limit_s`` (a full disk never is)."""
        outage, limit = self.outage, self.limit_s
        return outage is not None and outage.state == UNREACHABLE and limit is not None and time.time() - outage.since > limit

    def timed_out(self) -> StoreUnavailable:
        outage = self.outage
        assert outage is not None
        return StoreUnavailable(
            f"the database {self.name} has been unreachable for more than {self.limit_s:g} s ({outage.detail}); stopped waiting for it"
        )

    @property
    def waiting(self) -> bool:
        """Some unit is waiting for the database (it may be back already, the unit not yet)."""
        return bool(self._waiting)

    def waiting_since(self, ident: int | None) -> float | None:
        """When the thread ``ident`` began to wait for the database (None: it does not wait)."""
        return self._waiting.get(ident) if ident is not None else None

    def retry(self, once: Callable[[], T]) -> T:
        """``once()`` until it does not raise `StoreUnavailable`, with backoff; raises once
        the store closes or an unreachable database is past ``limit_s``."""
        ident = threading.get_ident()

        def began(state: tenacity.RetryCallState) -> None:
            self._waiting.setdefault(ident, time.time())

        def stop(state: tenacity.RetryCallState) -> bool:
            return self.closing.is_set() or self.over_limit()

        def sleep(seconds: float) -> None:
            self.closing.wait(seconds)  # a store that closes wakes it

        retrying = tenacity.Retrying(
            retry=tenacity.retry_if_exception_type(StoreUnavailable),
            wait=tenacity.wait_exponential(multiplier=BACKOFF_INITIAL_S, max=BACKOFF_MAX_S) + tenacity.wait_random(0, BACKOFF_INITIAL_S),
            stop=stop,
            sleep=sleep,
            before_sleep=began,
            reraise=True,
        )
        try:
            return retrying(once)
        except StoreUnavailable:
            if self.over_limit():
                raise self.timed_out() from None
            raise
        finally:
            self._waiting.pop(ident, None)
