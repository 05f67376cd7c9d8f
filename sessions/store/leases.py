"""One runner per participant: leases with an owner, a heartbeat and an expiry.

A second runner is refused while a lease is live (`LeaseHeld`, naming the holder). A
lease whose process died on this machine is taken over at once, so a killed run restarts;
one not renewed for `LEASE_TTL_S` is free. The holder's heartbeat thread renews its leases
every third of that, and `Leases.close` lets them go.
"""

from __future__ import annotations

import contextlib
import os
import socket
import sqlite3
import threading
import time
import uuid

from sessions.store.connection import Connection
from sessions.store.errors import StoreUnavailable
from sessions.store.provenance import command

LEASE_TTL_S = 30.0
"""A lease not renewed for this long is free; the holder renews it every third of this."""


class LeaseHeld(ValueError):
    """Another runner holds this participant."""


def _process_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


class Leases:
    """The leases one owner takes on a writer's connection.

    ``owner``: who holds them (default: this process, named with its program, pid, host
    and a random tag, so two stores in one process are two owners)."""

    def __init__(self, conn: Connection, owner: str | None = None):
        self._conn = conn
        self.host = socket.gethostname()
        self.owner = owner or f"{command()} (process {os.getpid()} on {self.host}, {uuid.uuid4().hex[:8]})"
        self._held: set[tuple[int, str]] = set()
        self._heartbeat: threading.Thread | None = None
        self._closed = threading.Event()

    def acquire(self, study_id: int, pid: str, ttl_s: float = LEASE_TTL_S) -> None:
        """Hold ``pid`` for this owner, or raise `LeaseHeld` naming the holder.

        A live lease of another owner refuses; one that expired, or whose process is gone
        from this machine (a killed run), is taken over.
        """
        self._conn.unit(lambda again: self._acquire(study_id, pid, ttl_s))
        self._start_heartbeat(ttl_s)

    def _acquire(self, study_id: int, pid: str, ttl_s: float) -> None:
        """One try (an upsert of this owner's row: a retry writes it again)."""
        now = time.time()
        conn = self._conn
        with conn.transaction(immediate=True):
            row = conn.one("SELECT * FROM leases WHERE study_id = ? AND pid = ?", (study_id, pid))
            if row is not None and row["owner"] != self.owner and row["expires"] > now:
                dead = row["host"] == self.host and not _process_alive(int(row["process"]))
                if not dead:
                    raise LeaseHeld(
                        f"participant {pid!r} is already being run by {row['owner']} "
                        f"(last heartbeat {now - row['heartbeat']:.0f} s ago); "
                        f"wait for it to end, stop it, or use another participant id"
                    )
            conn.db.execute(
                """INSERT INTO leases (study_id, pid, owner, host, process, acquired, heartbeat, expires)
                   VALUES (?, ?, ?, ?, ?, ?, ?, ?)
                   ON CONFLICT (study_id, pid) DO UPDATE SET owner = excluded.owner, host = excluded.host,
                       process = excluded.process, acquired = excluded.acquired, heartbeat = excluded.heartbeat,
                       expires = excluded.expires""",
                (study_id, pid, self.owner, self.host, os.getpid(), now, now, now + ttl_s),
            )
            self._held.add((study_id, pid))

    def release(self, study_id: int, pid: str) -> None:
        with self._conn.lock:
            self._held.discard((study_id, pid))
        # not under the lock: a database away is waited out here, and the others go on meanwhile
        self._conn.execute("DELETE FROM leases WHERE study_id = ? AND pid = ? AND owner = ?", (study_id, pid, self.owner))

    def _start_heartbeat(self, ttl_s: float) -> None:
        with self._conn.lock:
            if self._heartbeat is not None:
                return
            self._heartbeat = threading.Thread(target=self._beat, args=(ttl_s,), name="ase-store-leases", daemon=True)
            self._heartbeat.start()

    def _beat(self, ttl_s: float) -> None:
        """Renew every held lease; a database away is waited out (`Connection.unit`) or, past
        its limit, skipped: the next beat tries again."""
        while not self._closed.wait(ttl_s / 3):
            with contextlib.suppress(sqlite3.Error, StoreUnavailable):
                self._conn.unit(lambda again: self._renew(ttl_s))

    def _renew(self, ttl_s: float) -> None:
        with self._conn.lock:
            if self._closed.is_set():
                return
            now = time.time()
            for study_id, pid in list(self._held):
                self._conn.db.execute(
                    "UPDATE leases SET heartbeat = ?, expires = ? WHERE study_id = ? AND pid = ? AND owner = ?",
                    (now, now + ttl_s, study_id, pid, self.owner),
                )

    def close(self) -> None:
        """Stop the heartbeat and let every lease go (before the connection closes; a
        database away keeps them until they expire)."""
        self._closed.set()
        with self._conn.lock:
            with contextlib.suppress(sqlite3.Error, StoreUnavailable):
                self._conn.unit(lambda again: self._delete_held())
            self._held.clear()

    def _delete_held(self) -> None:
        for study_id, pid in list(self._held):
            self._conn.db.execute("DELETE FROM leases WHERE study_id = ? AND pid = ? AND owner = ?", (study_id, pid, self.owner))
