"""The store's tables, their versions and the migrations of older SQLite files.

``PRAGMA user_version`` (PostgreSQL: the table ``ase_schema``) says which schema a
database has. A writer brings an older one to `SCHEMA_VERSION` in one transaction
(`migrate`); readers read older schemas as they are and never migrate. `dumps` is the
canonical JSON every stored value is written as.

Imports nothing of `sessions`: `sessions.store.connection` uses it to open a database.
"""

from __future__ import annotations

import json
import sqlite3
from collections.abc import Callable
from typing import Any

import numpy as np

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
(see `study_app.participation.frames.StepTiming` for what they mean)."""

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


def create(db: sqlite3.Connection) -> None:
    """Every table of a new SQLite database, at `SCHEMA_VERSION`."""
    db.executescript(SCHEMA)
    db.execute(f"PRAGMA user_version = {SCHEMA_VERSION}")


def migrate(db: sqlite3.Connection, version_of: Callable[[sqlite3.Connection], int | None]) -> None:
    """Bring an older SQLite schema to `SCHEMA_VERSION`, all steps in one transaction.

    ``version_of`` reads the file's version again under the write lock: another process
    may have migrated it meanwhile."""
    db.execute("PRAGMA foreign_keys=OFF")  # a table rebuild must not cascade
    db.execute("BEGIN IMMEDIATE")
    try:
        version = version_of(db)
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


def _default(o: Any):
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, np.generic):
        return o.item()
    raise TypeError(f"cannot store {type(o).__name__}")


_ENCODER = json.JSONEncoder(default=_default, separators=(",", ":"), sort_keys=True)
"""What ``json.dumps(value, default=_default, separators=(",", ":"), sort_keys=True)`` builds on
every call, built once (the encoder keeps no state between calls, so threads may share it)."""


def dumps(value: Any) -> str:
    """Canonical JSON for stored values (numpy arrays become lists; floats round-trip exactly)."""
    if type(value) is int:  # most observations and actions: json.dumps gives the same, 10x slower
        return str(value)
    return _ENCODER.encode(value)
