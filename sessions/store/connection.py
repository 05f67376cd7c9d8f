"""Opening a database, for a writer or a reader, and refusing what is not one.

One place decides what a path or URL names: an SQLite file (checked by its magic bytes
and its tables, opened in WAL mode for a writer, ``mode=ro`` for a reader), an in-memory
database (``:memory:``), or a PostgreSQL database (`sessions.store.postgres`, read-only
sessions for readers). Every refusal is one `StoreError` line naming the file.

A `Connection` is one database connection, guarded by a lock, that serves every thread
(viser callbacks, trainers); the writer (`sessions.store.writer.Store`), its leases and
its readers share it. `check_file` guards against writing on into a deleted file. Every
statement, and every writer method that runs a transaction, is one unit of work
(`Connection.unit`), retried whole while the database is away (`sessions.store.outage`).
"""

from __future__ import annotations

import contextlib
import os
import sqlite3
import threading
import time
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any, TypeVar

from sessions.extras import MissingExtra, require
from sessions.store import schema
from sessions.store.errors import NotAStudyDatabase, StoreError, StoreUnavailable, StoreVanished
from sessions.store.outage import Availability, classify
from sessions.store.postgres import PgConnection, is_postgres_url, redact
from sessions.store.schema import SCHEMA, SCHEMA_VERSION

SQLITE_MAGIC = b"SQLite format 3\x00"
T = TypeVar("T")


def _uri_path(path: Path) -> str:
    from urllib.parse import quote

    return quote(str(path.resolve()))


def describe(exc: sqlite3.Error) -> str:
    """An SQLite error as the one line a user reads."""
    text = str(exc)
    if "file is not a database" in text:
        return "not an ase-study database (not an SQLite file, or encrypted)"
    if "malformed" in text:
        return "the database is damaged (database disk image is malformed)"
    if "disk is full" in text or "database or disk is full" in text:
        return "the disk is full"
    return text


class Connection:
    """An open ase-study database.

    ``read_only``: the file must exist and be an ase-study database of any known schema
    version; it is opened so that nothing can be written (SQLite ``mode=ro``, a read-only
    PostgreSQL session), not even a migration. Otherwise the file is created when missing
    and an older schema migrated. ``durable``: ``synchronous=FULL``; ``batch_steps``:
    ``synchronous=OFF`` (simulations, see `sessions.store.writer.Store`).
    """

    def __init__(self, path: str | Path, *, read_only: bool = False, durable: bool = False, batch_steps: bool = False):
        self.postgres = is_postgres_url(path)
        self.url = str(path)
        self.path = redact(self.url) if self.postgres else Path(path)  # what messages name
        self.read_only = read_only
        self.memory = str(path) == ":memory:"
        self.created = False  # this open created the file (a failed start removes it: `discard`)
        self.lock = threading.RLock()
        self._local = threading.local()  # how deep this thread is in units (`unit`, `_guard`)
        self._identity: tuple[int, int] | None = None
        self.schema_version: int | None = None
        self.db: Any = self._connect(durable, batch_steps)  # sqlite3.Connection or PgConnection
        self.availability = Availability(str(self.path))

    # -- opening ------------------------------------------------------------------
    def _connect(self, durable: bool, batch_steps: bool):
        if self.postgres:
            return self._connect_postgres()
        if self.memory:
            if self.read_only:
                raise StoreError("an in-memory database cannot be read back")
            db = self._sqlite(":memory:")
            schema.create(db)
            self.schema_version = SCHEMA_VERSION
            return db
        path = Path(self.path)  # a file here (self.path is a redacted URL only for PostgreSQL)
        if path.is_dir():
            raise StoreError(f"{path} is a directory, not a database file")
        if path.exists():
            self._check_header(path)
        elif self.read_only:
            raise StoreError(f"no database at {path}")
        else:
            if not path.parent.is_dir():
                raise StoreError(f"cannot create the database {path}: its folder {path.parent} does not exist")
            self.created = True
        db = self._open_read_only(path) if self.read_only else self._sqlite(str(path))
        try:
            version = self._version(db)
            if not self.read_only:
                db.execute("PRAGMA journal_mode=WAL")
                db.execute(f"PRAGMA synchronous={'FULL' if durable else ('OFF' if batch_steps else 'NORMAL')}")
                db.execute("PRAGMA foreign_keys=ON")
                if version is None:
                    schema.create(db)
                elif version < SCHEMA_VERSION:
                    schema.migrate(db, self._version)
            self.schema_version = version if self.read_only else SCHEMA_VERSION
            self._identity = self._stat_identity()
        except sqlite3.DatabaseError as exc:
            db.close()
            self.discard()
            raise StoreError(f"{path}: {describe(exc)}") from None
        except BaseException:
            db.close()
            self.discard()
            raise
        return db

    def _connect_postgres(self) -> PgConnection:
        """A PostgreSQL database: created tables on first use (writers), its version checked."""
        try:
            require("psycopg", "postgres", "--db postgresql://...")
        except MissingExtra as exc:
            raise StoreError(str(exc)) from None
        try:
            db = PgConnection(self.url, read_only=self.read_only)
        except Exception as exc:  # psycopg.OperationalError: no server, no such database, refused
            raise StoreError(f"cannot connect to {self.path}: {' '.join(str(exc).split())}") from None
        tables = db.tables()
        if not tables:
            if self.read_only:
                db.close()
                raise NotAStudyDatabase(f"{self.path} is not an ase-study database (it is empty)")
            db.create(SCHEMA, SCHEMA_VERSION)
        elif "studies" not in tables or "participants" not in tables:
            db.close()
            raise NotAStudyDatabase(f"{self.path} is not an ase-study database (it has tables {', '.join(sorted(tables))})")
        elif "ase_schema" not in tables and not self.read_only:
            db.create(SCHEMA, SCHEMA_VERSION)
        version = db.version() if "ase_schema" in db.tables() else SCHEMA_VERSION
        if version > SCHEMA_VERSION:
            db.close()
            raise StoreError(
                f"{self.path} was written by a newer ase-study (schema {version}); this one reads schemas up to {SCHEMA_VERSION}"
            )
        if version < SCHEMA_VERSION:
            if version < 3:
                db.close()
                raise StoreError(f"{self.path} has schema {version}; PostgreSQL databases start at schema 3")
            if not self.read_only:  # a reader reads it as it is: its newer tables are missing
                db.migrate(SCHEMA, SCHEMA_VERSION)  # every step since 3 only adds tables
                version = SCHEMA_VERSION
        self.schema_version = version
        return db

    def _sqlite(self, target: str, uri: bool = False) -> sqlite3.Connection:
        try:
            db = sqlite3.connect(target, check_same_thread=False, isolation_level=None, timeout=30, uri=uri)
        except sqlite3.Error as exc:
            raise StoreError(f"cannot open the database {self.path}: {describe(exc)}") from None
        db.row_factory = sqlite3.Row
        return db

    def _open_read_only(self, path: Path) -> sqlite3.Connection:
        """``mode=ro``; on read-only media (a WAL database whose folder cannot be written)
        fall back to ``immutable=1``, which reads the main file as it is."""
        uri = f"file:{_uri_path(path)}?mode=ro"
        db = self._sqlite(uri, uri=True)
        try:
            db.execute("SELECT COUNT(*) FROM sqlite_master").fetchone()
            return db
        except sqlite3.OperationalError:
            db.close()
        return self._sqlite(f"file:{_uri_path(path)}?immutable=1", uri=True)

    def _check_header(self, path: Path) -> None:
        if not path.is_file():
            raise StoreError(f"{path} is not a regular file, so it cannot be a database")
        try:
            with path.open("rb") as fh:
                head = fh.read(len(SQLITE_MAGIC))
        except OSError as exc:
            raise StoreError(f"cannot read {path}: {exc.strerror or exc}") from None
        if head and head != SQLITE_MAGIC:
            raise NotAStudyDatabase(f"{path} is not an ase-study database (not an SQLite file)")

    def _version(self, db: sqlite3.Connection) -> int | None:
        """The file's schema version; None for an empty file (a new database)."""
        tables = {r[0] for r in db.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
        version = int(db.execute("PRAGMA user_version").fetchone()[0])
        if not tables and version == 0:
            if self.read_only:
                raise NotAStudyDatabase(f"{self.path} is not an ase-study database (it is empty)")
            return None
        if "studies" not in tables or "participants" not in tables:
            raise NotAStudyDatabase(f"{self.path} is not an ase-study database (it has tables {', '.join(sorted(tables)) or 'none'})")
        if version == 0:  # before schema versions: 1 or 2, told by the artifact column
            cols = {r[1] for r in db.execute("PRAGMA table_info(model_versions)")}
            version = 2 if "artifact" in cols else 1
        if version > SCHEMA_VERSION:
            raise StoreError(
                f"{self.path} was written by a newer ase-study (schema {version}); this one reads schemas up to {SCHEMA_VERSION}"
            )
        return version

    # -- the file it opened ---------------------------------------------------------
    def _stat_identity(self) -> tuple[int, int] | None:
        if self.memory or self.postgres:
            return None
        st = os.stat(self.path)
        return st.st_dev, st.st_ino

    def check_file(self) -> None:
        """Raise `StoreVanished` when the path no longer names the file this connection
        opened (its folder removed, the file deleted or replaced): everything written from
        then on would be lost. (A PostgreSQL database is not a file: its server reports errors.)"""
        if self.memory or self.postgres:
            return
        try:
            now = self._stat_identity()
        except OSError:
            now = None
        if now != self._identity:
            what = "removed" if now is None else "replaced by another file"
            raise StoreVanished(
                f"the database {self.path} was {what} while the study ran; stopped so that nothing more is written where it cannot be kept"
            )

    def discard(self) -> None:
        """Remove the file this connection created (and its WAL files), after a failed start."""
        if self.created and not self.memory and not self.postgres:
            for suffix in ("", "-wal", "-shm", "-journal"):
                with contextlib.suppress(OSError):
                    os.remove(f"{self.path}{suffix}")
            self.created = False

    def close(self) -> None:
        self.availability.closing.set()  # units waiting for the database give up now
        with self.lock:
            self.db.close()

    # -- a database away (sessions.store.outage) ------------------------------------------
    def wait_out(self, limit_s: float) -> None:
        """Units wait for a database that is away instead of failing at once: an unreachable
        one up to ``limit_s``, a full disk as long as the store is open (a serving study)."""
        self.availability.limit_s = float(limit_s)

    def unit(self, fn: Callable[[bool], T]) -> T:
        """``fn(again)``, one unit of work: retried whole while the database is away and the
        connection waits (`wait_out`), otherwise `StoreUnavailable` at once. ``again``: an
        earlier try failed, perhaps after the server committed it (its reply lost), so
        ``fn`` must not write twice. Inside another unit or a transaction: that one retries."""
        avail = self.availability
        if getattr(self._local, "depth", 0) or avail.limit_s is None:
            with self._guard():
                return fn(False)
        tries = [0]

        def once() -> T:
            tries[0] += 1
            again = tries[0] > 1
            with self._guard(wrote=again):
                return fn(again)

        return avail.retry(once)

    @contextlib.contextmanager
    def _guard(self, wrote: bool = False):
        """The lock, as a part of a unit. The outermost part reopens a lost PostgreSQL
        session first, turns a database away into `StoreUnavailable`, and tells the
        availability a unit went through (``wrote``: a write that had failed did)."""
        with self.lock:
            local = self._local
            outer = not getattr(local, "depth", 0)
            local.depth = getattr(local, "depth", 0) + 1
            try:
                if outer and self.postgres and self.db.broken:
                    self.db.reopen()
                yield
            except Exception as exc:
                if not outer:
                    raise
                state = classify(exc, self.postgres and self.db.broken)
                if state is None:
                    raise
                raise self.availability.failed(state, exc) from exc
            finally:
                local.depth -= 1
        if outer:
            self.availability.worked(wrote)

    def probe(self) -> None:
        """While the database is away, one try to reach it (a writer: to write, which a full
        disk refuses and reads do not: a row of ``leases`` for no participant, expired, written
        and removed); `StoreUnavailable` when it is still away, the timed-out error once an
        unreachable database is past the limit. While it is up, PostgreSQL is asked
        ``SELECT 1``, so a server gone is seen even when nobody writes."""
        avail = self.availability
        if avail.up:
            if self.postgres:  # a lost session shows at its next statement: one now, so an idle study learns of it too
                with contextlib.suppress(StoreUnavailable), self._guard():
                    self.db.execute("SELECT 1")
            return
        try:
            with self._guard(wrote=not self.read_only):
                study = None if self.read_only else self.db.execute("SELECT MIN(id) AS id FROM studies").fetchone()["id"]
                if study is None:
                    self.db.execute("SELECT 1")
                else:  # a lease row that changes, then goes: SQLite writes nothing for a row rewritten as it is
                    self.db.execute(
                        "INSERT INTO leases (study_id, pid, owner, host, process, acquired, heartbeat, expires) "
                        "VALUES (?, '', 'a probe of the database', '', 0, ?, ?, 0) "
                        "ON CONFLICT (study_id, pid) DO UPDATE SET heartbeat = excluded.heartbeat",
                        (study, time.time(), time.time()),
                    )
                    self.db.execute("DELETE FROM leases WHERE study_id = ? AND pid = ''", (study,))
        except StoreUnavailable:
            if avail.over_limit():
                raise avail.timed_out() from None
            raise

    # -- SQL ------------------------------------------------------------------------
    def tables(self) -> set[str]:
        def run(again: bool) -> set[str]:
            if self.postgres:
                return self.db.tables()
            return {r["name"] for r in self.db.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}

        return self.unit(run)

    def columns(self, table: str) -> list[str]:
        """The table's columns, in order."""

        def run(again: bool) -> list[str]:
            if self.postgres:
                return self.db.columns(table)
            return [r["name"] for r in self.db.execute(f"PRAGMA table_info({table})")]

        return self.unit(run)

    def execute(self, sql: str, args: Iterable = ()) -> Any:
        """One statement (its own unit: an UPDATE or DELETE, which may run twice)."""
        args = tuple(args)
        return self.unit(lambda again: self.db.execute(sql, args))

    def insert(self, sql: str, args: Iterable = (), *, existing: Callable[[], int | None] | None = None) -> int:
        """Run an INSERT; the new row's id (``RETURNING id``: a psycopg cursor has no lastrowid).
        ``existing()``: the id of the row if an earlier try wrote it, asked before a retry."""
        args = tuple(args)

        def run(again: bool) -> int:
            if again and existing is not None:
                found = existing()
                if found is not None:
                    return found
            return int(self.db.execute(sql + " RETURNING id", args).fetchall()[0]["id"])

        return self.unit(run)

    def query(self, sql: str, args: Iterable = ()) -> list[dict]:
        args = tuple(args)
        return self.unit(lambda again: [dict(r) for r in self.db.execute(sql, args).fetchall()])

    def one(self, sql: str, args: Iterable = ()) -> dict | None:
        rows = self.query(sql, args)
        return rows[0] if rows else None

    @contextlib.contextmanager
    def transaction(self, immediate: bool = False):
        """One transaction (``immediate``: holding the database's write lock from its start).
        A writer method that runs one is a unit (`unit`) to be retried whole."""
        with self._guard(wrote=True):
            self.db.execute("BEGIN IMMEDIATE" if immediate else "BEGIN")
            try:
                yield
                self.db.execute("COMMIT")
            except BaseException:
                if self.db.in_transaction:  # SQLite has already rolled back after some errors (a full disk)
                    self.db.execute("ROLLBACK")
                raise

    @contextlib.contextmanager
    def snapshot(self):
        """Reads inside see one consistent state of the database (a read transaction)."""
        with self._guard():
            self.db.execute("BEGIN ISOLATION LEVEL REPEATABLE READ" if self.postgres else "BEGIN")
            try:
                yield
            finally:
                if self.db.in_transaction:
                    self.db.execute("COMMIT")
