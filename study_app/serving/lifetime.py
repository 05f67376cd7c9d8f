"""`Lifetime`: what every piece of a serving study shares about its end.

The server's threads (sessions, preparation, fit progress, status feed, store watch) wait
on ``closed`` and stop with it; a vanished database (`sessions.store.StoreVanished`), or
one unreachable for longer than the store waits (`sessions.store.StoreUnavailable`), is
``fatal``: the experimenter's page says why and every ``on_fatal`` callback (the running
sessions' abort) runs once. Errors a session met are kept in ``errors`` for the caller.

The store watch also follows a database that is away for a while (`sessions.store.outage`:
a PostgreSQL server restarting, a full disk): the operator's terminal gets one line when
it goes and one when it is back, the experimenter's page says so meanwhile, and every
``on_store`` callback (the sessions host: who is held up, who is paused) runs at each
look, which is every ``OUTAGE_EVERY_S`` while the database is away or a unit still waits
for it, and once more after.
"""

from __future__ import annotations

import sys
import threading
import time
from collections.abc import Callable

from sessions.store import StoreError, StoreUnavailable, StoreVanished
from sessions.store.outage import FULL, Outage
from study_app.participation.status import StatusRegistry

OUTAGE_EVERY_S = 0.5
"""How often the store watch looks while the database is away (and tries to reach it)."""


def log(message: str) -> None:
    """One line for the operator's terminal: who joined, finished or dropped, what is being prepared."""
    print(f"{time.strftime('%H:%M:%S')} {message}", file=sys.stderr, flush=True)


class Lifetime:
    def __init__(self, registry: StatusRegistry):
        self.registry = registry
        self.closed = threading.Event()
        self.fatal: StoreError | None = None
        self.errors: list[BaseException] = []
        self._on_fatal: list[Callable[[], None]] = []
        self._on_store: list[Callable[[], None]] = []
        self._wake = threading.Event()
        self._outage: Outage | None = None  # the outage the watch has reported
        self._alert = ""  # the experimenter's alert it set (cleared when the database is back)
        self._busy = False  # at the last look the database was away, or some unit waited for it

    def close(self) -> None:
        self.closed.set()
        self._wake.set()

    def on_fatal(self, callback: Callable[[], None]) -> None:
        self._on_fatal.append(callback)

    def on_store(self, callback: Callable[[], None]) -> None:
        """``callback()`` at each look of the store watch while the database is away (or a unit
        still waits for it), and once after."""
        self._on_store.append(callback)

    def stop(self, exc: StoreError) -> None:
        """The database is gone: end every session (what they do next could not be kept)."""
        if self.fatal is not None:
            return
        self.fatal = exc
        print(f"ase-study serve: error: {exc}", file=sys.stderr)
        fix = "Restore the database file" if isinstance(exc, StoreVanished) else "Bring the database back"
        self.registry.set_alert(f"The study has stopped: {exc}. {fix}, then start the server again.")
        for callback in list(self._on_fatal):
            callback()

    def watch_store(self, store, every_s: float) -> threading.Thread:
        """Check the store's file every ``every_s`` (`Store.check_file`) in a thread of its own,
        and follow a database away (`Store.probe`), every `OUTAGE_EVERY_S` meanwhile."""
        store.availability.listen(lambda outage: self._wake.set())  # a change is looked at at once

        def loop() -> None:
            while not self.closed.is_set():
                self._wake.wait(min(every_s, OUTAGE_EVERY_S) if self._busy or not store.availability.up else every_s)
                self._wake.clear()
                if self.closed.is_set():
                    return
                try:
                    store.check_file()
                    store.probe()
                except StoreVanished as exc:
                    self.stop(exc)
                    return
                except StoreUnavailable as exc:
                    if store.availability.over_limit():
                        self.stop(exc)
                        return
                except Exception as exc:  # the watch goes on whatever one look met
                    print(f"ase-study serve: store watch: {type(exc).__name__}: {exc}", file=sys.stderr)
                self._follow(store)

        thread = threading.Thread(target=loop, name="ase-store-watch", daemon=True)
        thread.start()
        return thread

    def _follow(self, store) -> None:
        """Tell the terminal and the experimenter when the database goes and comes back; the
        ``on_store`` callbacks while it is away."""
        avail = store.availability
        outage = avail.outage
        if outage is not None and (self._outage is None or self._outage.state != outage.state):
            log(f"waiting: {outage.describe(avail.name)}")
            self._alert = self._outage_alert(outage, avail.limit_s)
            self.registry.set_alert(self._alert)
        elif outage is None and self._outage is not None:
            log(f"the database {avail.name} is back after {time.time() - self._outage.since:.1f} s; the study goes on")
            if self.registry.alert == self._alert and self.fatal is None:
                self.registry.set_alert("")
            self._alert = ""
        self._outage = outage
        busy = outage is not None or avail.waiting
        if busy or self._busy:  # and once more after: whoever was paused gets their page back
            for callback in list(self._on_store):
                callback()
        self._busy = busy

    @staticmethod
    def _outage_alert(outage: Outage, limit_s: float | None) -> str:
        since = time.strftime("%H:%M:%S", time.localtime(outage.since))
        if outage.state == FULL:
            return (
                f"The disk of the database is full (since {since}): new participants are asked to wait and the ones "
                "playing are paused; nothing is lost. Free some space: the study goes on by itself."
            )
        stop = (
            ""
            if limit_s is None
            else f" If it is still away at {time.strftime('%H:%M:%S', time.localtime(outage.since + limit_s))}, the server stops."
        )
        return (
            f"The database is unreachable (since {since}: {outage.detail}): new participants are asked to wait and the "
            f"ones playing are paused; nothing is lost, and the study goes on when it is back.{stop}"
        )
