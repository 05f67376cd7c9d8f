"""`LifeEvents`: the participants' session life (reloads, back/forward, takeovers by a second
tab, hidden-tab time, disconnections and returns) written to ``participant_events``.

A tab's events arrive on viser's callback threads (`study_app.participation.tab`); a store
write there could wait out a database away for minutes and stall that tab's channel. So they
are queued and one thread of this object's own writes them, one row per event (never per
step). Turned-away and finished participants write none: the tab notes nothing while a page
that ends the session is on screen (`study_app.participation.tab.ENDED_PAGES`).
"""

from __future__ import annotations

import queue
import threading
import time

from sessions.store import StoreError
from study_app.serving.lifetime import log


class LifeEvents:
    """``record(pid, kind, data)`` from any thread; written in order by one thread."""

    def __init__(self, store, study_id: int):
        self.store = store
        self.study_id = study_id
        self._queue: queue.Queue[tuple[str, str, dict] | None] = queue.Queue()
        self._idle = threading.Condition()
        self._pending = 0
        self._thread = threading.Thread(target=self._write, name="ase-life-events", daemon=True)
        self._thread.start()

    def record(self, pid: str, kind: str, data: dict) -> None:
        with self._idle:
            self._pending += 1
        self._queue.put((pid, kind, dict(data)))

    def flush(self, timeout: float = 10.0) -> bool:
        """Wait until every recorded event is written (True) or ``timeout`` passes."""
        deadline = time.monotonic() + timeout
        with self._idle:
            while self._pending:
                left = deadline - time.monotonic()
                if left <= 0:
                    return False
                self._idle.wait(left)
        return True

    def stop(self, timeout: float = 5.0) -> None:
        """Write what is queued (up to ``timeout``), then end the thread."""
        self.flush(timeout)
        self._queue.put(None)
        self._thread.join(timeout)

    def _write(self) -> None:
        while (item := self._queue.get()) is not None:
            pid, kind, data = item
            try:
                self.store.add_participant_event(self.study_id, pid, kind, data)
            except (StoreError, OSError) as exc:  # the study stops on its own path; this row is lost, said once
                log(f"participant {pid}: the {kind} event was not stored ({exc})")
            except Exception as exc:  # never let one bad row end the writer
                log(f"participant {pid}: the {kind} event was not stored ({type(exc).__name__}: {exc})")
            finally:
                with self._idle:
                    self._pending -= 1
                    self._idle.notify_all()
