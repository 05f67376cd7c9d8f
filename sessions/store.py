"""The durable store: SQLite in WAL mode, every step committed as it happens.

A step is committed before the next frame is shown, so a killed process or a closed tab
loses nothing that was shown and answered. WAL with ``synchronous=NORMAL`` survives any
crash of this process (committed transactions are in the WAL file); only a power cut can
drop the last few commits, which ``synchronous=FULL`` (``durable=True``) also covers, at
a measured cost (see benchmarks/bench_store.py).

One connection, guarded by a lock, serves every thread (viser callbacks, trainers).
"""

from __future__ import annotations

import contextlib
import json
import sqlite3
import threading
import time
from pathlib import Path
from typing import Any, Iterable

import numpy as np

from domains.base import ModelVersion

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
    UNIQUE (study_id, pid),
    UNIQUE (study_id, idx)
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
"""

# columns added since the first release: (table, column, type); added to older databases on open
ADDED_COLUMNS = (
    ("model_versions", "artifact", "BLOB"),
    ("model_versions", "artifact_sha256", "TEXT"),
    ("model_versions", "fit_seconds", "REAL"),
)

TABLES = ("studies", "participants", "model_versions", "episodes", "steps", "questionnaire_answers")


_INSERT_STEP = """INSERT INTO steps (episode_id, t, ambient, shown, action, reward, measures, frame_sent, action_at, lag_steps, logged)
                  VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)"""


def _default(o: Any):
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, np.generic):
        return o.item()
    raise TypeError(f"cannot store {type(o).__name__}")


def dumps(value: Any) -> str:
    """Canonical JSON for stored values (numpy arrays become lists; floats round-trip exactly)."""
    return json.dumps(value, default=_default, separators=(",", ":"), sort_keys=True)


class ParticipantIdInUse(ValueError):
    pass


class Store:
    """``batch_steps``: simulations only. Steps are kept in memory and written with their
    episode in one transaction (at finish or abort), which makes thousands of simulated
    episodes cheap; a killed simulation loses its episode in progress, which a rerun
    replays. ``path=":memory:"`` keeps the whole store in memory."""

    def __init__(self, path: str | Path, durable: bool = False, batch_steps: bool = False):
        self.path = Path(path)
        memory = str(path) == ":memory:"
        if not memory:
            self.path.parent.mkdir(parents=True, exist_ok=True)
        self._lock = threading.RLock()
        self._db = sqlite3.connect(str(path), check_same_thread=False, isolation_level=None, timeout=30)
        self._db.row_factory = sqlite3.Row
        if not memory:
            self._db.execute("PRAGMA journal_mode=WAL")
        self._db.execute(f"PRAGMA synchronous={'FULL' if durable else ('OFF' if batch_steps else 'NORMAL')}")
        self._db.execute("PRAGMA foreign_keys=ON")
        self._db.executescript(SCHEMA)
        for table, column, kind in ADDED_COLUMNS:
            have = {r["name"] for r in self._db.execute(f"PRAGMA table_info({table})")}
            if column not in have:
                self._db.execute(f"ALTER TABLE {table} ADD COLUMN {column} {kind}")
        self.batch_steps = batch_steps
        self._pending_steps: dict[int, list[tuple]] = {}

    def close(self) -> None:
        with self._lock:
            for episode_id in list(self._pending_steps):
                self._flush_steps(episode_id)
            self._db.close()

    # -- plumbing ---------------------------------------------------------------
    def _exec(self, sql: str, args: Iterable = ()) -> sqlite3.Cursor:
        with self._lock:
            return self._db.execute(sql, tuple(args))

    def query(self, sql: str, args: Iterable = ()) -> list[dict]:
        with self._lock:
            return [dict(r) for r in self._db.execute(sql, tuple(args)).fetchall()]

    def _one(self, sql: str, args: Iterable = ()) -> dict | None:
        rows = self.query(sql, args)
        return rows[0] if rows else None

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
        cur = self._exec(
            "INSERT INTO studies (name, domain, seed, protocol_yaml, created) VALUES (?, ?, ?, ?, ?)",
            (name, domain, seed, protocol_yaml, time.time()),
        )
        return int(cur.lastrowid)

    def participant(self, study_id: int, pid: str) -> dict | None:
        return self._one("SELECT * FROM participants WHERE study_id = ? AND pid = ?", (study_id, pid))

    def add_or_resume_participant(self, study_id: int, pid: str) -> dict:
        """A new participant gets the next index (which drives counterbalancing); a known id resumes.

        Raises `ParticipantIdInUse` for an id whose session already finished.
        """
        with self._lock:
            row = self.participant(study_id, pid)
            if row is None:
                nxt = self._one("SELECT COALESCE(MAX(idx) + 1, 0) AS n FROM participants WHERE study_id = ?", (study_id,))["n"]
                self._exec(
                    "INSERT INTO participants (study_id, pid, idx, created) VALUES (?, ?, ?, ?)",
                    (study_id, pid, nxt, time.time()),
                )
                row = self.participant(study_id, pid)
            elif row["status"] == "finished":
                raise ParticipantIdInUse(f"participant id {pid!r} has already finished this study; use a new id")
            return row

    def participants(self, study_id: int) -> list[dict]:
        return self.query("SELECT * FROM participants WHERE study_id = ? ORDER BY idx", (study_id,))

    def set_participant_status(self, participant_id: int, status: str) -> None:
        finished = time.time() if status == "finished" else None
        self._exec("UPDATE participants SET status = ?, finished = ? WHERE id = ?", (status, finished, participant_id))

    # -- episodes and steps -----------------------------------------------------
    def begin_episode(self, participant_id: int, item, attempt: int, seeds: dict, model_version_id: int | None, task: Any) -> int:
        cur = self._exec(
            """INSERT INTO episodes (participant_id, schedule_index, attempt, block, condition, practice, options,
                   env_seed, assistant_seed, user_seed, model_version_id, task, started)
               VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)""",
            (participant_id, item.index, attempt, item.block, item.condition, int(item.practice), dumps(item.options),
             seeds["env"], seeds["assistant"], seeds["user"], model_version_id, dumps(task), time.time()),
        )
        return int(cur.lastrowid)

    def append_step(self, episode_id: int, step, timing: dict | None = None) -> None:
        """Commit one step (its own transaction): durable before the next frame is shown."""
        timing = timing or {}
        row = (episode_id, step.t, dumps(step.ambient), dumps(step.shown), dumps(step.action), step.reward,
               dumps(step.measures), timing.get("frame_sent"), timing.get("action_at"), timing.get("lag_steps"), time.time())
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
            self._db.execute("UPDATE episodes SET status = 'aborted', ended = ? WHERE id = ? AND status = 'running'", (time.time(), episode_id))

    @contextlib.contextmanager
    def _transaction(self):
        self._db.execute("BEGIN")
        try:
            yield
            self._db.execute("COMMIT")
        except BaseException:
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
        sql, args = "SELECT * FROM episodes WHERE 1 = 1", []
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
        row = self._one("SELECT COUNT(*) AS n FROM episodes WHERE participant_id = ? AND schedule_index = ?", (participant_id, schedule_index))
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
                    """INSERT OR REPLACE INTO questionnaire_answers
                       (participant_id, schedule_index, block, condition, item_index, item, answer, answered)
                       VALUES (?, ?, ?, ?, ?, ?, ?, ?)""",
                    (participant_id, item.index, item.block, item.condition, k, text, int(a), now),
                )

    # -- user-model versions ------------------------------------------------------
    def add_model_version(self, study_id: int, for_participant: int | None, version: ModelVersion, trained_on: list[int],
                          started: float) -> int:
        """Store a fitted user model: its params, artifact (with its hash), losses, the
        episodes it was trained on and how long the fit took."""
        finished = time.time()
        cur = self._exec(
            """INSERT INTO model_versions (study_id, for_participant, params, trained_on, losses, artifact,
                   artifact_sha256, fit_seconds, started, finished)
               VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)""",
            (study_id, for_participant, dumps(version.params), dumps(trained_on), dumps(list(version.losses)),
             version.artifact, version.sha256, finished - started, started, finished),
        )
        return int(cur.lastrowid)

    def load_model_version(self, version_id: int) -> ModelVersion:
        """A stored version as the domain's family loads it; its artifact must match its hash."""
        row = self.model_version(version_id)
        if row is None:
            raise LookupError(f"{self.path}: no user-model version {version_id}")
        version = ModelVersion(json.loads(row["params"]), row["artifact"], tuple(json.loads(row["losses"])))
        if version.sha256 != row["artifact_sha256"]:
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
