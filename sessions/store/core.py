"""The durable store: SQLite in WAL mode, every step committed as it happens.

A step is committed before the next frame is shown, so a killed process or a closed tab
loses nothing that was shown and answered. WAL with ``synchronous=NORMAL`` survives any
crash of this process (committed transactions are in the WAL file); only a power cut can
drop the last few commits, which ``synchronous=FULL`` (``durable=True``) also covers, at
a measured cost (see benchmarks/bench_store.py).

One connection, guarded by a lock, serves every thread (viser callbacks, trainers).

Guards against losing or mixing data:

- **Schema versions.** ``PRAGMA user_version`` says which schema a file has; opening an
  older one as a writer migrates it in one transaction (`MIGRATIONS`). Readers
  (``read_only=True``: replay, export, analysis) never write, not even to migrate: they
  read older schemas as they are, and refuse a file that is not an ase-study database.
- **A vanished database.** `check_file` compares the path's device and inode with those
  of the file opened; a removed directory or a replaced file raises `StoreVanished`
  instead of writing on into a deleted file.
- **One writer per participant.** `acquire_lease` holds a participant for one runner
  (owner, heartbeat, expiry); a second runner is refused while the lease is live. A lease
  whose process died on this machine is taken over at once, so a killed run restarts.
- **Simulated participants are flagged** and counted apart from real ones: they take no
  counterbalancing slot of the real study and are never pooled into a real fit.
"""

from __future__ import annotations

import contextlib
import json
import os
import socket
import sqlite3
import sys
import threading
import time
import uuid
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np

from domains.base import ModelVersion
from sessions.extras import MissingExtra, require
from sessions.store.postgres import PgConnection, is_postgres_url, redact

SCHEMA_VERSION = 5
"""1: the first release; 2: user-model artifacts (artifact, artifact_sha256, fit_seconds;
written with user_version 0 by the release before versions); 3: schema versions, every
step timing field, simulated participants, leases; 4: participant events (consent, its
refusal, screening figures, crowdsourcing ids) and the per-study key of signed links;
5: the provenance of every run of a study (``study_runs``)."""

STEP_TIMING_FIELDS = (
    "frame",
    "frame_sent",
    "action_at",
    "lag_steps",
    "encode_ms",
    "frame_bytes",
    "key_events",
    "stale_presses",
    "wait_ms",
    "paused_s",
)
"""What a participant's ``step_timing()`` reports, each kept in its own column of ``steps``
(see `study_app.frames.StepTiming` for what they mean)."""

SCHEMA = """
CREATE TABLE IF NOT EXISTS studies (
    id INTEGER PRIMARY KEY,
    name TEXT NOT NULL UNIQUE,
    domain TEXT NOT NULL,
    seed INTEGER NOT NULL,
    protocol_yaml TEXT NOT NULL,
    created REAL NOT NULL
);
CREATE TABLE IF NOT EXISTS participants (
    id INTEGER PRIMARY KEY,
    study_id INTEGER NOT NULL REFERENCES studies(id),
    pid TEXT NOT NULL,
    idx INTEGER NOT NULL,
    status TEXT NOT NULL DEFAULT 'active',
    created REAL NOT NULL,
    finished REAL,
    simulated INTEGER NOT NULL DEFAULT 0,
    UNIQUE (study_id, pid),
    UNIQUE (study_id, simulated, idx)
);
CREATE TABLE IF NOT EXISTS model_versions (
    id INTEGER PRIMARY KEY,
    study_id INTEGER NOT NULL REFERENCES studies(id),
    for_participant INTEGER REFERENCES participants(id),
    params TEXT NOT NULL,
    trained_on TEXT NOT NULL,
    losses TEXT NOT NULL,
    artifact BLOB,
    artifact_sha256 TEXT,
    fit_seconds REAL,
    started REAL NOT NULL,
    finished REAL NOT NULL
);
CREATE TABLE IF NOT EXISTS episodes (
    id INTEGER PRIMARY KEY,
    participant_id INTEGER NOT NULL REFERENCES participants(id),
    schedule_index INTEGER NOT NULL,
    attempt INTEGER NOT NULL,
    block TEXT NOT NULL,
    condition TEXT NOT NULL,
    practice INTEGER NOT NULL,
    options TEXT NOT NULL,
    env_seed INTEGER NOT NULL,
    assistant_seed INTEGER NOT NULL,
    user_seed INTEGER NOT NULL,
    model_version_id INTEGER REFERENCES model_versions(id),
    task TEXT,
    question TEXT,
    answer TEXT,
    answer_task TEXT,
    status TEXT NOT NULL DEFAULT 'running',
    started REAL NOT NULL,
    ended REAL,
    UNIQUE (participant_id, schedule_index, attempt)
);
CREATE TABLE IF NOT EXISTS steps (
    episode_id INTEGER NOT NULL REFERENCES episodes(id),
    t INTEGER NOT NULL,
    ambient TEXT NOT NULL,
    shown TEXT NOT NULL,
    action TEXT NOT NULL,
    reward REAL NOT NULL,
    measures TEXT NOT NULL,
    frame_sent REAL,
    action_at REAL,
    lag_steps INTEGER,
    logged REAL NOT NULL,
    frame INTEGER,
    encode_ms REAL,
    frame_bytes INTEGER,
    key_events INTEGER,
    stale_presses INTEGER,
    wait_ms REAL,
    paused_s REAL,
    PRIMARY KEY (episode_id, t)
);
CREATE TABLE IF NOT EXISTS questionnaire_answers (
    id INTEGER PRIMARY KEY,
    participant_id INTEGER NOT NULL REFERENCES participants(id),
    schedule_index INTEGER NOT NULL,
    block TEXT NOT NULL,
    condition TEXT,
    item_index INTEGER NOT NULL,
    item TEXT NOT NULL,
    answer INTEGER NOT NULL,
    answered REAL NOT NULL,
    UNIQUE (participant_id, schedule_index, item_index)
);
CREATE TABLE IF NOT EXISTS leases (
    study_id INTEGER NOT NULL REFERENCES studies(id),
    pid TEXT NOT NULL,
    owner TEXT NOT NULL,
    host TEXT NOT NULL,
    process INTEGER NOT NULL,
    acquired REAL NOT NULL,
    heartbeat REAL NOT NULL,
    expires REAL NOT NULL,
    PRIMARY KEY (study_id, pid)
);
"""

SCHEMA_V4 = """
CREATE TABLE IF NOT EXISTS participant_events (
    id INTEGER PRIMARY KEY,
    study_id INTEGER NOT NULL REFERENCES studies(id),
    pid TEXT NOT NULL,
    kind TEXT NOT NULL,
    data TEXT NOT NULL,
    at REAL NOT NULL
);
CREATE TABLE IF NOT EXISTS link_keys (
    study_id INTEGER NOT NULL REFERENCES studies(id),
    link_key TEXT NOT NULL,
    created REAL NOT NULL,
    UNIQUE (study_id)
);
"""
"""Version 4's tables. ``participant_events`` is keyed by (study, pid), not by a participants
row: consent, screening and a refusal happen before the first episode writes that row (and
a refusal must never write it). ``link_keys``: the HMAC key of a study's signed links."""
SCHEMA += SCHEMA_V4

SCHEMA_V5 = """
CREATE TABLE IF NOT EXISTS study_runs (
    id INTEGER PRIMARY KEY,
    study_id INTEGER NOT NULL REFERENCES studies(id),
    started REAL NOT NULL,
    provenance TEXT NOT NULL
);
"""
"""Version 5: one row per run of a study (a serve, a dry run, a resume after an upgrade),
never overwritten: ``provenance`` is `sessions.store.provenance.collect`'s JSON (versions of
ase-study, its git commit, Python, the libraries, the platform and the domain)."""
SCHEMA += SCHEMA_V5

TABLES = ("studies", "participants", "model_versions", "episodes", "steps", "questionnaire_answers", "participant_events")
"""The study data (what export writes); ``leases`` and ``link_keys`` are bookkeeping (and a
secret), not data."""


def _migrate_1_to_2(db: sqlite3.Connection) -> None:
    for column, kind in (("artifact", "BLOB"), ("artifact_sha256", "TEXT"), ("fit_seconds", "REAL")):
        db.execute(f"ALTER TABLE model_versions ADD COLUMN {column} {kind}")


def _migrate_2_to_3(db: sqlite3.Connection) -> None:
    for column, kind in (
        ("frame", "INTEGER"),
        ("encode_ms", "REAL"),
        ("frame_bytes", "INTEGER"),
        ("key_events", "INTEGER"),
        ("stale_presses", "INTEGER"),
        ("wait_ms", "REAL"),
        ("paused_s", "REAL"),
    ):
        db.execute(f"ALTER TABLE steps ADD COLUMN {column} {kind}")
    # participants gain the simulated flag, and indices count real and simulated people apart
    # (a table rebuild: SQLite cannot change a UNIQUE constraint in place). The release
    # before named every dry-run participant sim-NNN, so those are flagged.
    db.execute("""CREATE TABLE participants_v3 (
        id INTEGER PRIMARY KEY, study_id INTEGER NOT NULL REFERENCES studies(id), pid TEXT NOT NULL,
        idx INTEGER NOT NULL, status TEXT NOT NULL DEFAULT 'active', created REAL NOT NULL, finished REAL,
        simulated INTEGER NOT NULL DEFAULT 0, UNIQUE (study_id, pid), UNIQUE (study_id, simulated, idx))""")
    db.execute("""INSERT INTO participants_v3 (id, study_id, pid, idx, status, created, finished, simulated)
                  SELECT id, study_id, pid, idx, status, created, finished, pid GLOB 'sim-[0-9][0-9][0-9]*'
                  FROM participants""")
    db.execute("DROP TABLE participants")
    db.execute("ALTER TABLE participants_v3 RENAME TO participants")


def _migrate_3_to_4(db: sqlite3.Connection) -> None:
    for stmt in SCHEMA_V4.split(";"):
        if stmt.strip():
            db.execute(stmt)


def _migrate_4_to_5(db: sqlite3.Connection) -> None:
    db.execute(SCHEMA_V5)


MIGRATIONS = {1: _migrate_1_to_2, 2: _migrate_2_to_3, 3: _migrate_3_to_4, 4: _migrate_4_to_5}
"""version -> the step to version + 1, run in one transaction with the new user_version."""

_INSERT_STEP = (
    f"INSERT INTO steps (episode_id, t, ambient, shown, action, reward, measures, logged, "
    f"{', '.join(STEP_TIMING_FIELDS)}) VALUES ({', '.join('?' * (8 + len(STEP_TIMING_FIELDS)))})"
)

LEASE_TTL_S = 30.0
"""A lease not renewed for this long is free; the holder renews it every third of this."""

SQLITE_MAGIC = b"SQLite format 3\x00"


def _default(o: Any):
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, np.generic):
        return o.item()
    raise TypeError(f"cannot store {type(o).__name__}")


def dumps(value: Any) -> str:
    """Canonical JSON for stored values (numpy arrays become lists; floats round-trip exactly)."""
    if type(value) is int:  # most observations and actions: json.dumps gives the same, 10x slower
        return str(value)
    return json.dumps(value, default=_default, separators=(",", ":"), sort_keys=True)


class StoreError(ValueError):
    """A database that cannot be used as asked (one line, naming the file)."""


class NotAStudyDatabase(StoreError):
    pass


class StoreVanished(StoreError):
    """The database file was removed or replaced while it was open."""


class ParticipantIdInUse(ValueError):
    pass


class LeaseHeld(ValueError):
    """Another runner holds this participant."""


def _uri_path(path: Path) -> str:
    from urllib.parse import quote

    return quote(str(path.resolve()))


def _program() -> str:
    """What this process is, for a lease's owner: ``ase-study simulate-study``, ``pytest``..."""
    name = Path(sys.argv[0]).name if sys.argv and sys.argv[0] else "python"
    if name in ("cli.py", "ase-study"):
        return "ase-study" + (f" {sys.argv[1]}" if len(sys.argv) > 1 else "")
    return name


def _process_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


class Store:
    """An ase-study database.

    ``read_only``: a reader (replay, export, analysis): the file must exist and be an
    ase-study database of any known schema version; nothing is written, not even a
    migration. Writers create the file when missing and migrate an older one.

    ``batch_steps``: simulations only. Steps are kept in memory and written with their
    episode in one transaction (at finish or abort), which makes thousands of simulated
    episodes cheap; a killed simulation loses its episode in progress, which a rerun
    replays. ``path=":memory:"`` keeps the whole store in memory.

    ``owner``: who holds the leases taken through this store (default: this process).
    """

    def __init__(
        self, path: str | Path, durable: bool = False, batch_steps: bool = False, *, read_only: bool = False, owner: str | None = None
    ):
        self.postgres = is_postgres_url(path)
        self.url = str(path)
        self.path = redact(self.url) if self.postgres else Path(path)  # what messages name
        self.read_only = read_only
        self.memory = str(path) == ":memory:"
        self.created = False  # this open created the file (a failed start removes it: `discard`)
        self.host = socket.gethostname()
        self.owner = owner or f"{_program()} (process {os.getpid()} on {self.host}, {uuid.uuid4().hex[:8]})"
        self._lock = threading.RLock()
        self._leases: set[tuple[int, str]] = set()
        self._heartbeat: threading.Thread | None = None
        self._closed = threading.Event()
        self._db = self._connect(durable, batch_steps)
        self.batch_steps = batch_steps
        self._pending_steps: dict[int, list[tuple]] = {}

    # -- opening ------------------------------------------------------------------
    def _connect(self, durable: bool, batch_steps: bool):
        if self.postgres:
            return self._connect_postgres()
        if self.memory:
            if self.read_only:
                raise StoreError("an in-memory database cannot be read back")
            db = self._sqlite(":memory:")
            self._create(db)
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
                    self._create(db)
                elif version < SCHEMA_VERSION:
                    self._migrate(db)
            self.schema_version = version if self.read_only else SCHEMA_VERSION
            self._identity = self._stat_identity()
        except sqlite3.DatabaseError as exc:
            db.close()
            self.discard()
            raise StoreError(f"{path}: {self._describe(exc)}") from None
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
            if self.read_only:  # read as it is: its newer tables are missing
                self.schema_version = version
                self._identity = None
                return db
            db.migrate(SCHEMA, SCHEMA_VERSION)  # every step since 3 only adds tables
            version = SCHEMA_VERSION
        self.schema_version = version
        self._identity = None
        return db

    def _sqlite(self, target: str, uri: bool = False) -> sqlite3.Connection:
        try:
            db = sqlite3.connect(target, check_same_thread=False, isolation_level=None, timeout=30, uri=uri)
        except sqlite3.Error as exc:
            raise StoreError(f"cannot open the database {self.path}: {self._describe(exc)}") from None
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

    def _create(self, db: sqlite3.Connection) -> None:
        db.executescript(SCHEMA)
        db.execute(f"PRAGMA user_version = {SCHEMA_VERSION}")

    def _migrate(self, db: sqlite3.Connection) -> None:
        """Bring an older schema to `SCHEMA_VERSION`, all steps in one transaction."""
        db.execute("PRAGMA foreign_keys=OFF")  # a table rebuild must not cascade
        db.execute("BEGIN IMMEDIATE")
        try:
            version = self._version(db)  # again under the write lock: another process may have migrated it
            assert version is not None  # a database being migrated has its tables
            while version < SCHEMA_VERSION:
                MIGRATIONS[version](db)
                version += 1
            for stmt in SCHEMA.split(";"):  # tables new in this version (CREATE TABLE IF NOT EXISTS)
                if stmt.strip():
                    db.execute(stmt)
            db.execute(f"PRAGMA user_version = {SCHEMA_VERSION}")
            db.execute("COMMIT")
        except BaseException:
            if db.in_transaction:
                db.execute("ROLLBACK")
            raise
        finally:
            db.execute("PRAGMA foreign_keys=ON")

    @staticmethod
    def _describe(exc: sqlite3.Error) -> str:
        text = str(exc)
        if "file is not a database" in text:
            return "not an ase-study database (not an SQLite file, or encrypted)"
        if "malformed" in text:
            return "the database is damaged (database disk image is malformed)"
        if "disk is full" in text or "database or disk is full" in text:
            return "the disk is full"
        return text

    def _stat_identity(self) -> tuple[int, int] | None:
        if self.memory or self.postgres:
            return None
        st = os.stat(self.path)
        return st.st_dev, st.st_ino

    def check_file(self) -> None:
        """Raise `StoreVanished` when the path no longer names the file this store opened
        (its folder removed, the file deleted or replaced): everything written from then
        on would be lost. (A PostgreSQL database is not a file: its server reports errors.)"""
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
        """Remove the file this store created (and its WAL files), after a failed start."""
        if self.created and not self.memory and not self.postgres:
            for suffix in ("", "-wal", "-shm", "-journal"):
                with contextlib.suppress(OSError):
                    os.remove(f"{self.path}{suffix}")
            self.created = False

    def close(self) -> None:
        if self._closed.is_set():
            return
        self._closed.set()
        with self._lock:
            for episode_id in list(self._pending_steps):
                self._flush_steps(episode_id)
            if not self.read_only:
                with contextlib.suppress(sqlite3.Error):
                    for study_id, pid in list(self._leases):
                        self._db.execute("DELETE FROM leases WHERE study_id = ? AND pid = ? AND owner = ?", (study_id, pid, self.owner))
            self._leases.clear()
            self._db.close()

    def tables(self) -> set[str]:
        with self._lock:
            if self.postgres:
                return self._db.tables()
            return {r["name"] for r in self._db.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}

    def columns(self, table: str) -> list[str]:
        """The table's columns, in order."""
        with self._lock:
            if self.postgres:
                return self._db.columns(table)
            return [r["name"] for r in self._db.execute(f"PRAGMA table_info({table})")]

    def has_column(self, table: str, column: str) -> bool:
        return column in self.columns(table)

    # -- plumbing ---------------------------------------------------------------
    def _exec(self, sql: str, args: Iterable = ()) -> sqlite3.Cursor:
        with self._lock:
            return self._db.execute(sql, tuple(args))

    def _insert(self, sql: str, args: Iterable = ()) -> int:
        """Run an INSERT; the new row's id."""
        with self._lock:
            return int(self._db.execute(sql + " RETURNING id", tuple(args)).fetchall()[0]["id"])

    def query(self, sql: str, args: Iterable = ()) -> list[dict]:
        with self._lock:
            return [dict(r) for r in self._db.execute(sql, tuple(args)).fetchall()]

    def _one(self, sql: str, args: Iterable = ()) -> dict | None:
        rows = self.query(sql, args)
        return rows[0] if rows else None

    @contextlib.contextmanager
    def snapshot(self):
        """Reads inside see one consistent state of the database (a read transaction)."""
        with self._lock:
            self._db.execute("BEGIN ISOLATION LEVEL REPEATABLE READ" if self.postgres else "BEGIN")
            try:
                yield self
            finally:
                self._db.execute("COMMIT")

    @contextlib.contextmanager
    def exclusive(self, *key: int):
        """Hold a lock named by ``key`` across every process on this database (PostgreSQL:
        an advisory lock on its own connection; SQLite: within this process, the one
        writer of its participants)."""
        if not self.postgres:
            with self._named_lock(key):
                yield
            return
        import zlib

        lock_id = zlib.crc32(repr(key).encode()) & 0x7FFFFFFF
        conn = PgConnection(self.url)  # its own session: the store's connection stays free meanwhile
        try:
            conn.execute("SELECT pg_advisory_lock(?)", (lock_id,))
            yield
        finally:
            conn.close()  # closing the session releases the lock

    def _named_lock(self, key: tuple) -> threading.Lock:
        with self._lock:
            locks = self.__dict__.setdefault("_named_locks", {})
            return locks.setdefault(key, threading.Lock())

    # -- studies and participants -------------------------------------------------
    def ensure_study(self, name: str, domain: str, seed: int, protocol_yaml: str) -> int:
        row = self._one("SELECT id, domain, seed FROM studies WHERE name = ?", (name,))
        if row:
            if row["domain"] != domain or row["seed"] != seed:
                raise ValueError(
                    f"study {name!r} in {self.path} was started with domain {row['domain']!r} and seed {row['seed']}; "
                    f"this protocol says {domain!r} and {seed}. Use another --db or study name."
                )
            return int(row["id"])
        return self._insert(
            "INSERT INTO studies (name, domain, seed, protocol_yaml, created) VALUES (?, ?, ?, ?, ?)",
            (name, domain, seed, protocol_yaml, time.time()),
        )

    def study(self, name: str) -> dict | None:
        return self._one("SELECT * FROM studies WHERE name = ?", (name,))

    def record_run(self, study_id: int, provenance: dict) -> None:
        """Append this run's provenance (`sessions.store.provenance.collect`) to the study's runs."""
        self._exec(
            "INSERT INTO study_runs (study_id, started, provenance) VALUES (?, ?, ?)",
            (study_id, time.time(), json.dumps(provenance, sort_keys=True)),
        )

    def runs(self, study_id: int | None = None) -> list[dict]:
        """The study's runs (all studies' without ``study_id``), oldest first, each with its
        ``provenance`` parsed; none in a store from before schema 5 (read as it is)."""
        if "study_runs" not in self.tables():
            return []
        where, args = ("WHERE study_id = ?", (study_id,)) if study_id is not None else ("", ())
        rows = self.query(f"SELECT * FROM study_runs {where} ORDER BY id", args)
        for r in rows:
            r["provenance"] = json.loads(r["provenance"])
        return rows

    def participant(self, study_id: int, pid: str) -> dict | None:
        return self._one("SELECT * FROM participants WHERE study_id = ? AND pid = ?", (study_id, pid))

    def next_index(self, study_id: int, simulated: bool = False) -> int:
        """The counterbalancing index the next new participant of this kind would get."""
        row = self._one(
            "SELECT COALESCE(MAX(idx) + 1, 0) AS n FROM participants WHERE study_id = ? AND simulated = ?", (study_id, int(simulated))
        )
        assert row is not None  # an aggregate has one row
        return int(row["n"])

    def add_or_resume_participant(self, study_id: int, pid: str, simulated: bool = False) -> dict:
        """A new participant gets the next index among its kind (real or simulated: it
        drives counterbalancing); a known id resumes.

        Raises `ParticipantIdInUse` for an id whose session already finished, or one that
        belongs to the other kind (a real id used by a dry run, or the reverse).
        """
        with self._lock, self._transaction(immediate=True):  # the index is read and taken under one write lock
            row = self.participant(study_id, pid)
            if row is None:
                self._db.execute(
                    "INSERT INTO participants (study_id, pid, idx, created, simulated) VALUES (?, ?, ?, ?, ?)",
                    (study_id, pid, self.next_index(study_id, simulated), time.time(), int(simulated)),
                )
                row = self.participant(study_id, pid)
                assert row is not None  # just written, in this transaction
            elif bool(row["simulated"]) != simulated:
                kind = "a simulated" if row["simulated"] else "a real"
                raise ParticipantIdInUse(f"participant id {pid!r} is already {kind} participant of this study; use another id")
            elif row["status"] == "finished":
                raise ParticipantIdInUse(f"participant id {pid!r} has already finished this study; use a new id")
            return row

    # -- leases: one runner per participant ------------------------------------------
    def acquire_lease(self, study_id: int, pid: str, ttl_s: float = LEASE_TTL_S) -> None:
        """Hold ``pid`` for this store's owner, or raise `LeaseHeld` naming the holder.

        A live lease of another owner refuses; one that expired, or whose process is gone
        from this machine (a killed run), is taken over.
        """
        now = time.time()
        with self._lock, self._transaction(immediate=True):
            row = self._one("SELECT * FROM leases WHERE study_id = ? AND pid = ?", (study_id, pid))
            if row is not None and row["owner"] != self.owner and row["expires"] > now:
                dead = row["host"] == self.host and not _process_alive(int(row["process"]))
                if not dead:
                    raise LeaseHeld(
                        f"participant {pid!r} is already being run by {row['owner']} "
                        f"(last heartbeat {now - row['heartbeat']:.0f} s ago); "
                        f"wait for it to end, stop it, or use another participant id"
                    )
            self._db.execute(
                """INSERT INTO leases (study_id, pid, owner, host, process, acquired, heartbeat, expires)
                   VALUES (?, ?, ?, ?, ?, ?, ?, ?)
                   ON CONFLICT (study_id, pid) DO UPDATE SET owner = excluded.owner, host = excluded.host,
                       process = excluded.process, acquired = excluded.acquired, heartbeat = excluded.heartbeat,
                       expires = excluded.expires""",
                (study_id, pid, self.owner, self.host, os.getpid(), now, now, now + ttl_s),
            )
            self._leases.add((study_id, pid))
        self._start_heartbeat(ttl_s)

    def release_lease(self, study_id: int, pid: str) -> None:
        with self._lock:
            self._leases.discard((study_id, pid))
            self._exec("DELETE FROM leases WHERE study_id = ? AND pid = ? AND owner = ?", (study_id, pid, self.owner))

    def leases(self, study_id: int) -> list[dict]:
        return self.query("SELECT * FROM leases WHERE study_id = ? ORDER BY pid", (study_id,))

    def _start_heartbeat(self, ttl_s: float) -> None:
        with self._lock:
            if self._heartbeat is not None:
                return
            self._heartbeat = threading.Thread(target=self._beat, args=(ttl_s,), name="ase-store-leases", daemon=True)
            self._heartbeat.start()

    def _beat(self, ttl_s: float) -> None:
        while not self._closed.wait(ttl_s / 3):
            with self._lock:
                if self._closed.is_set():
                    return
                now = time.time()
                with contextlib.suppress(sqlite3.Error):
                    for study_id, pid in list(self._leases):
                        self._db.execute(
                            "UPDATE leases SET heartbeat = ?, expires = ? WHERE study_id = ? AND pid = ? AND owner = ?",
                            (now, now + ttl_s, study_id, pid, self.owner),
                        )

    def participants(self, study_id: int, simulated: bool | None = None) -> list[dict]:
        """Real participants first, then simulated ones, each by index (``simulated``: only
        that kind). Databases from before the flag read as real participants."""
        rows = self.query("SELECT * FROM participants WHERE study_id = ?", (study_id,))
        for r in rows:
            r.setdefault("simulated", 0)
        rows.sort(key=lambda r: (r["simulated"], r["idx"]))
        return rows if simulated is None else [r for r in rows if bool(r["simulated"]) == simulated]

    def set_participant_status(self, participant_id: int, status: str) -> None:
        finished = time.time() if status == "finished" else None
        self._exec("UPDATE participants SET status = ?, finished = ? WHERE id = ?", (status, finished, participant_id))

    # -- episodes and steps -----------------------------------------------------
    def begin_episode(
        self, participant_id: int, item, attempt: int, seeds: dict, model_version_id: int | None, task: Any, options: dict | None = None
    ) -> int:
        """``options``: the episode's complete domain options (defaults filled in), so that
        a later release's defaults never change what a replay runs (default: the item's)."""
        return self._insert(
            """INSERT INTO episodes (participant_id, schedule_index, attempt, block, condition, practice, options,
                   env_seed, assistant_seed, user_seed, model_version_id, task, started)
               VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)""",
            (
                participant_id,
                item.index,
                attempt,
                item.block,
                item.condition,
                int(item.practice),
                dumps(item.options if options is None else options),
                seeds["env"],
                seeds["assistant"],
                seeds["user"],
                model_version_id,
                dumps(task),
                time.time(),
            ),
        )

    def append_step(self, episode_id: int, step, timing: dict | None = None) -> None:
        """Commit one step (its own transaction): durable before the next frame is shown.
        ``timing``: the participant's `STEP_TIMING_FIELDS` for this step (None for simulations)."""
        timing = timing or {}
        row = (
            episode_id,
            step.t,
            dumps(step.ambient),
            dumps(step.shown),
            dumps(step.action),
            step.reward,
            dumps(step.measures),
            time.time(),
            *(timing.get(k) for k in STEP_TIMING_FIELDS),
        )
        if self.batch_steps:
            self._pending_steps.setdefault(episode_id, []).append(row)
        else:
            self._exec(_INSERT_STEP, row)

    def _flush_steps(self, episode_id: int) -> None:
        rows = self._pending_steps.pop(episode_id, None)
        if rows:
            with self._lock:
                self._db.executemany(_INSERT_STEP, rows)

    def finish_episode(self, episode_id: int, question: Any, answer: Any, answer_task: Any) -> None:
        with self._lock, self._transaction():
            self._flush_steps(episode_id)
            self._db.execute(
                "UPDATE episodes SET status = 'finished', question = ?, answer = ?, answer_task = ?, ended = ? WHERE id = ?",
                (dumps(question), dumps(answer), dumps(answer_task), time.time(), episode_id),
            )

    def abort_episode(self, episode_id: int) -> None:
        with self._lock, self._transaction():
            self._flush_steps(episode_id)
            self._db.execute(
                "UPDATE episodes SET status = 'aborted', ended = ? WHERE id = ? AND status = 'running'", (time.time(), episode_id)
            )

    @contextlib.contextmanager
    def _transaction(self, immediate: bool = False):
        self._db.execute("BEGIN IMMEDIATE" if immediate else "BEGIN")
        try:
            yield
            self._db.execute("COMMIT")
        except BaseException:
            if self._db.in_transaction:  # SQLite has already rolled back after some errors (a full disk)
                self._db.execute("ROLLBACK")
            raise

    def abort_running(self, participant_id: int) -> int:
        """Mark episodes left 'running' by a crash as aborted (their steps are kept)."""
        cur = self._exec(
            "UPDATE episodes SET status = 'aborted', ended = COALESCE(ended, ?) WHERE participant_id = ? AND status = 'running'",
            (time.time(), participant_id),
        )
        return cur.rowcount

    def episodes(self, participant_id: int | None = None, status: str | None = None) -> list[dict]:
        sql = "SELECT * FROM episodes WHERE 1 = 1"
        args: list[Any] = []
        if participant_id is not None:
            sql += " AND participant_id = ?"
            args.append(participant_id)
        if status is not None:
            sql += " AND status = ?"
            args.append(status)
        return self.query(sql + " ORDER BY participant_id, schedule_index, attempt", args)

    def steps(self, episode_id: int) -> list[dict]:
        return self.query("SELECT * FROM steps WHERE episode_id = ? ORDER BY t", (episode_id,))

    def attempts(self, participant_id: int, schedule_index: int) -> int:
        row = self._one(
            "SELECT COUNT(*) AS n FROM episodes WHERE participant_id = ? AND schedule_index = ?", (participant_id, schedule_index)
        )
        assert row is not None  # an aggregate has one row
        return int(row["n"])

    def done_items(self, participant_id: int) -> set[int]:
        """Schedule indices finished: episodes finished and questionnaires answered in full."""
        eps = self.query("SELECT schedule_index FROM episodes WHERE participant_id = ? AND status = 'finished'", (participant_id,))
        qs = self.query("SELECT DISTINCT schedule_index FROM questionnaire_answers WHERE participant_id = ?", (participant_id,))
        return {r["schedule_index"] for r in eps} | {r["schedule_index"] for r in qs}

    # -- questionnaires -----------------------------------------------------------
    def save_questionnaire(self, participant_id: int, item, answers: list[int]) -> None:
        q = item.questionnaire
        if len(answers) != len(q.items):
            raise ValueError(f"expected {len(q.items)} answers, got {len(answers)}")
        now = time.time()
        with self._lock, self._transaction():
            for k, (text, a) in enumerate(zip(q.items, answers)):
                if not 1 <= int(a) <= q.scale:
                    raise ValueError(f"answer {a!r} to item {k} is outside 1..{q.scale}")
                self._db.execute(
                    """INSERT INTO questionnaire_answers
                       (participant_id, schedule_index, block, condition, item_index, item, answer, answered)
                       VALUES (?, ?, ?, ?, ?, ?, ?, ?)
                       ON CONFLICT (participant_id, schedule_index, item_index) DO UPDATE SET block = excluded.block,
                           condition = excluded.condition, item = excluded.item, answer = excluded.answer,
                           answered = excluded.answered""",
                    (participant_id, item.index, item.block, item.condition, k, text, int(a), now),
                )

    # -- user-model versions ------------------------------------------------------
    def add_model_version(
        self, study_id: int, for_participant: int | None, version: ModelVersion, trained_on: list[int], started: float
    ) -> int:
        """Store a fitted user model: its params, artifact (with its hash), losses, the
        episodes it was trained on and how long the fit took."""
        finished = time.time()
        return self._insert(
            """INSERT INTO model_versions (study_id, for_participant, params, trained_on, losses, artifact,
                   artifact_sha256, fit_seconds, started, finished)
               VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)""",
            (
                study_id,
                for_participant,
                dumps(version.params),
                dumps(trained_on),
                dumps(list(version.losses)),
                version.artifact,
                version.sha256,
                finished - started,
                started,
                finished,
            ),
        )

    def load_model_version(self, version_id: int) -> ModelVersion:
        """A stored version as the domain's family loads it; its artifact must match its hash."""
        row = self.model_version(version_id)
        if row is None:
            raise LookupError(f"{self.path}: no user-model version {version_id}")
        version = ModelVersion(json.loads(row["params"]), row.get("artifact"), tuple(json.loads(row["losses"])))
        if version.sha256 != row.get("artifact_sha256"):
            raise ValueError(f"{self.path}: the artifact of user-model version {version_id} does not match its sha256")
        return version

    def model_version(self, version_id: int) -> dict | None:
        return self._one("SELECT * FROM model_versions WHERE id = ?", (version_id,))

    def latest_model(self, study_id: int, for_participant: int) -> dict | None:
        return self._one(
            "SELECT * FROM model_versions WHERE study_id = ? AND for_participant = ? ORDER BY id DESC LIMIT 1",
            (study_id, for_participant),
        )

    def model_versions(self, study_id: int) -> list[dict]:
        return self.query("SELECT * FROM model_versions WHERE study_id = ? ORDER BY id", (study_id,))

    # -- participant events and link keys (schema 4) -------------------------------
    def add_participant_event(self, study_id: int, pid: str, kind: str, data: dict | None = None) -> int:
        """Record what happened to ``pid`` outside episodes (consent, consent_declined,
        screening, crowdsourcing, ...), with its figures as JSON; one committed row."""
        # RETURNING id (`_insert`): a psycopg cursor has no lastrowid
        return self._insert(
            "INSERT INTO participant_events (study_id, pid, kind, data, at) VALUES (?, ?, ?, ?, ?)",
            (study_id, pid, kind, dumps(data or {}), time.time()),
        )

    def participant_events(self, study_id: int, pid: str | None = None, kind: str | None = None) -> list[dict]:
        """Events of a study, oldest first (``data`` decoded); [] for a store older than schema 4."""
        if not self.has_column("participant_events", "kind"):
            return []
        sql = "SELECT * FROM participant_events WHERE study_id = ?"
        args: list[Any] = [study_id]
        if pid is not None:
            sql += " AND pid = ?"
            args.append(pid)
        if kind is not None:
            sql += " AND kind = ?"
            args.append(kind)
        rows = self.query(sql + " ORDER BY id", args)
        for r in rows:
            r["data"] = json.loads(r["data"])
        return rows

    def link_key(self, study_id: int) -> bytes:
        """The study's secret for signed participant links, made on first use (32 random bytes)."""
        import secrets

        with self._lock:
            row = self._one("SELECT link_key FROM link_keys WHERE study_id = ?", (study_id,))
            if row is None:
                # another process may make it at the same moment: the first one stays, both use it
                self._exec(
                    "INSERT INTO link_keys (study_id, link_key, created) VALUES (?, ?, ?) ON CONFLICT (study_id) DO NOTHING",
                    (study_id, secrets.token_hex(32), time.time()),
                )
                row = self._one("SELECT link_key FROM link_keys WHERE study_id = ?", (study_id,))
                assert row is not None  # ours, or the one another process made first
        return bytes.fromhex(row["link_key"])
