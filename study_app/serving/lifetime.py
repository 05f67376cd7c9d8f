"""`Lifetime`: what every piece of a serving study shares about its end.

The server's threads (sessions, preparation, fit progress, status feed, store watch) wait
on ``closed`` and stop with it; a vanished database (`sessions.store.StoreVanished`) is
``fatal``: the experimenter's page says why and every ``on_fatal`` callback (the running
sessions' abort) runs once. Errors a session met are kept in ``errors`` for the caller.
"""

from __future__ import annotations

import sys
import threading
import time
from collections.abc import Callable

from sessions.store import StoreVanished
from study_app.participation.status import StatusRegistry


def log(message: str) -> None:
    """One line for the operator's terminal: who joined, finished or dropped, what is being prepared."""
    print(f"{time.strftime('%H:%M:%S')} {message}", file=sys.stderr, flush=True)


class Lifetime:
    def __init__(self, registry: StatusRegistry):
        self.registry = registry
        self.closed = threading.Event()
        self.fatal: StoreVanished | None = None
        self.errors: list[BaseException] = []
        self._on_fatal: list[Callable[[], None]] = []

    def on_fatal(self, callback: Callable[[], None]) -> None:
        self._on_fatal.append(callback)

    def stop(self, exc: StoreVanished) -> None:
        """The database is gone: end every session (what they do next could not be kept)."""
        if self.fatal is not None:
            return
        self.fatal = exc
        print(f"ase-study serve: error: {exc}", file=sys.stderr)
        self.registry.set_alert(f"The study has stopped: {exc}. Restore the database file, then start the server again.")
        for callback in list(self._on_fatal):
            callback()

    def watch_store(self, store, every_s: float) -> threading.Thread:
        """Check the store's file every ``every_s`` (`Store.check_file`) in a thread of its own."""

        def loop() -> None:
            while not self.closed.wait(every_s):
                try:
                    store.check_file()
                except StoreVanished as exc:
                    self.stop(exc)
                    return

        thread = threading.Thread(target=loop, name="ase-store-watch", daemon=True)
        thread.start()
        return thread
