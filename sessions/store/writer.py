"""The writer a running study holds: every step committed as it happens.

A step is committed before the next frame is shown, so a killed process or a closed tab
loses nothing that was shown and answered. WAL with ``synchronous=NORMAL`` survives any
crash of this process (committed transactions are in the WAL file); only a power cut can
drop the last few commits, which ``synchronous=FULL`` (``durable=True``) also covers, at
a measured cost (see benchmarks/bench_store.py).

A `Store` owns its `Connection` and composes what else a runner needs: ``store.read``
(a `Reader` on the same connection, so it sees the writer's own transactions) and
``store.leases`` (`Leases`: one runner per participant). Simulated participants are
flagged and counted apart from real ones: they take no counterbalancing slot of the real
study and are never pooled into a real fit.
"""

from __future__ import annotations

import contextlib
import json
import threading
import time
import warnings
from pathlib import Path
from typing import Any

from domains.base import ModelVersion
from sessions.store.connection import Connection
from sessions.store.leases import Leases
from sessions.store.outage import Availability
from sessions.store.postgres import PgConnection
from sessions.store.readers import Reader
from sessions.store.schema import STEP_TIMING_FIELDS, dumps

_INSERT_STEP = (
    f"INSERT INTO steps (episode_id, t, ambient, shown, action, reward, measures, logged, "
    f"{', '.join(STEP_TIMING_FIELDS)}) VALUES ({', '.join('?' * (8 + len(STEP_TIMING_FIELDS)))})"
)

_INSERT_STEP_AGAIN = _INSERT_STEP + " ON CONFLICT (episode_id, t) DO NOTHING"
"""A step retried after a lost connection: the server may have committed the first try."""

_READS = frozenset(n for n in vars(Reader) if not n.startswith("_") and n not in ("open", "close", "conn"))
"""What release 0.1's ``Store`` read itself; forwarded to ``store.read`` with a warning."""


class ParticipantIdInUse(ValueError):
    pass


class Store:
    """The writer of an ase-study database: created when missing, an older schema migrated.

    ``batch_steps``: simulations only. Steps are kept in memory and written with their
    episode in one transaction (at finish or abort), which makes thousands of simulated
    episodes cheap; a killed simulation loses its episode in progress, which a rerun
    replays. ``path=":memory:"`` keeps the whole store in memory.

    ``owner``: who holds the leases taken through this store (default: this process).
    ``read_only=True`` (release 0.1) gives a `Reader`, with a `DeprecationWarning`.
    """

    def __new__(cls, path: str | Path, *args, read_only: bool = False, **kwargs):
        if read_only:
            warnings.warn("Store(path, read_only=True) is Reader.open(path) now", DeprecationWarning, stacklevel=2)
            return Reader.open(path)
        return super().__new__(cls)

    def __init__(
        self, path: str | Path, durable: bool = False, batch_steps: bool = False, *, read_only: bool = False, owner: str | None = None
    ):
        self.conn = Connection(path, durable=durable, batch_steps=batch_steps)
        self.path = self.conn.path
        self.read = Reader(self.conn)
        self.leases = Leases(self.conn, owner)
        self.batch_steps = batch_steps
        self._pending_steps: dict[int, list[tuple]] = {}
        self._named_locks: dict[tuple, threading.Lock] = {}
        self._closed = False

    def __getattr__(self, name: str):
        """Release 0.1's reads on the writer itself (``store.episodes()``): ``store.read.episodes()``."""
        if name in _READS:
            warnings.warn(f"Store.{name} is Store.read.{name} now", DeprecationWarning, stacklevel=2)
            return getattr(self.read, name)
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    @property
    def schema_version(self) -> int | None:
        return self.conn.schema_version

    def check_file(self) -> None:
        """`StoreVanished` when the file was removed or replaced (`Connection.check_file`)."""
        self.conn.check_file()

    def discard(self) -> None:
        """Remove the file this store created, after a failed start."""
        self.conn.discard()

    # -- a database away (sessions.store.outage) ------------------------------------------
    @property
    def availability(self) -> Availability:
        """Whether the database is up, unreachable or full, and who waits for it."""
        return self.conn.availability

    def wait_out(self, limit_s: float) -> None:
        """Wait for a database away instead of failing (`Connection.wait_out`): a serving study."""
        self.conn.wait_out(limit_s)

    def probe(self) -> None:
        """While the database is away, one try to write to it (`Connection.probe`)."""
        self.conn.probe()

    def close(self) -> None:
        """Write the steps still batched, let the leases go, close the connection."""
        if self._closed:
            return
        self._closed = True
        self.conn.availability.closing.set()  # nothing waits for a database away any more
        with self.conn.lock:
            for episode_id in list(self._pending_steps):
                with self.conn.transaction():
                    self._flush_steps(episode_id, False)
                self._flushed(episode_id)
            self.leases.close()
            self.conn.close()

    @contextlib.contextmanager
    def exclusive(self, *key: int):
        """Hold a lock named by ``key`` across every process on this database (PostgreSQL:
        an advisory lock on its own connection; SQLite: within this process, the one
        writer of its participants)."""
        if not self.conn.postgres:
            with self.conn.lock:
                lock = self._named_locks.setdefault(key, threading.Lock())
            with lock:
                yield
            return
        import zlib

        lock_id = zlib.crc32(repr(key).encode()) & 0x7FFFFFFF
        conn = PgConnection(self.conn.url)  # its own session: the store's connection stays free meanwhile
        try:
            conn.execute("SELECT pg_advisory_lock(?)", (lock_id,))
            yield
        finally:
            conn.close()  # closing the session releases the lock

    # -- studies and participants -------------------------------------------------
    def ensure_study(self, name: str, domain: str, seed: int, protocol_yaml: str) -> int:
        return self.conn.unit(lambda again: self._ensure_study(name, domain, seed, protocol_yaml))

    def _ensure_study(self, name: str, domain: str, seed: int, protocol_yaml: str) -> int:
        row = self.conn.one("SELECT id, domain, seed FROM studies WHERE name = ?", (name,))
        if row:
            if row["domain"] != domain or row["seed"] != seed:
                raise ValueError(
                    f"study {name!r} in {self.path} was started with domain {row['domain']!r} and seed {row['seed']}; "
                    f"this protocol says {domain!r} and {seed}. Use another --db or study name."
                )
            return int(row["id"])
        return self.conn.insert(
            "INSERT INTO studies (name, domain, seed, protocol_yaml, created) VALUES (?, ?, ?, ?, ?)",
            (name, domain, seed, protocol_yaml, time.time()),
        )

    def record_run(self, study_id: int, provenance: dict) -> None:
        """Append this run's provenance (`sessions.store.provenance.collect`) to the study's runs."""
        started = time.time()
        self.conn.insert(
            "INSERT INTO study_runs (study_id, started, provenance) VALUES (?, ?, ?)",
            (study_id, started, json.dumps(provenance, sort_keys=True)),
            existing=lambda: self._id("study_runs", study_id=study_id, started=started),
        )

    def add_or_resume_participant(self, study_id: int, pid: str, simulated: bool = False) -> dict:
        """A new participant gets the next index among its kind (real or simulated: it
        drives counterbalancing); a known id resumes.

        Raises `ParticipantIdInUse` for an id whose session already finished, or one that
        belongs to the other kind (a real id used by a dry run, or the reverse).
        """
        return self.conn.unit(lambda again: self._add_or_resume_participant(study_id, pid, simulated))

    def _add_or_resume_participant(self, study_id: int, pid: str, simulated: bool) -> dict:
        with self.conn.transaction(immediate=True):  # the index is read and taken under one write lock
            row = self.read.participant(study_id, pid)  # a retry finds what a lost try wrote
            if row is None:
                self.conn.db.execute(
                    "INSERT INTO participants (study_id, pid, idx, created, simulated) VALUES (?, ?, ?, ?, ?)",
                    (study_id, pid, self.read.next_index(study_id, simulated), time.time(), int(simulated)),
                )
                row = self.read.participant(study_id, pid)
                assert row is not None  # just written, in this transaction
            elif bool(row["simulated"]) != simulated:
                kind = "a simulated" if row["simulated"] else "a real"
                raise ParticipantIdInUse(f"participant id {pid!r} is already {kind} participant of this study; use another id")
            elif row["status"] == "finished":
                raise ParticipantIdInUse(f"participant id {pid!r} has already finished this study; use a new id")
            return row

    def set_participant_status(self, participant_id: int, status: str) -> None:
        finished = time.time() if status == "finished" else None
        self.conn.execute("UPDATE participants SET status = ?, finished = ? WHERE id = ?", (status, finished, participant_id))

    def add_participant_event(self, study_id: int, pid: str, kind: str, data: dict | None = None) -> int:
        """Record what happened to ``pid`` outside episodes (consent, consent_declined,
        screening, crowdsourcing, ...), with its figures as JSON; one committed row."""
        at = time.time()
        return self.conn.insert(
            "INSERT INTO participant_events (study_id, pid, kind, data, at) VALUES (?, ?, ?, ?, ?)",
            (study_id, pid, kind, dumps(data or {}), at),
            existing=lambda: self._id("participant_events", study_id=study_id, pid=pid, kind=kind, at=at),
        )

    def link_key(self, study_id: int) -> bytes:
        """The study's secret for signed participant links, made on first use (32 random bytes)."""
        return self.conn.unit(lambda again: self._link_key(study_id))

    def _link_key(self, study_id: int) -> bytes:
        import secrets

        conn = self.conn
        with conn.lock:
            row = conn.one("SELECT link_key FROM link_keys WHERE study_id = ?", (study_id,))
            if row is None:
                # another process may make it at the same moment: the first one stays, both use it
                conn.execute(
                    "INSERT INTO link_keys (study_id, link_key, created) VALUES (?, ?, ?) ON CONFLICT (study_id) DO NOTHING",
                    (study_id, secrets.token_hex(32), time.time()),
                )
                row = conn.one("SELECT link_key FROM link_keys WHERE study_id = ?", (study_id,))
                assert row is not None  # ours, or the one another process made first
        return bytes.fromhex(row["link_key"])

    # -- episodes and steps -----------------------------------------------------
    def begin_episode(
        self, participant_id: int, item, attempt: int, seeds: dict, model_version_id: int | None, task: Any, options: dict | None = None
    ) -> int:
        """``options``: the episode's complete domain options (defaults filled in), so that
        a later release's defaults never change what a replay runs (default: the item's)."""
        started = time.time()
        key = {"participant_id": participant_id, "schedule_index": item.index, "attempt": attempt, "started": started}
        return self.conn.insert(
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
                started,
            ),
            existing=lambda: self._id("episodes", **key),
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
            self.conn.unit(lambda again: self.conn.db.execute(_INSERT_STEP_AGAIN if again else _INSERT_STEP, row))

    def _flush_steps(self, episode_id: int, again: bool) -> None:
        """Write the episode's batched steps (in the caller's transaction; forgotten once
        that commits: `_flushed`)."""
        rows = self._pending_steps.get(episode_id)
        if rows:
            with self.conn.lock:
                self.conn.db.executemany(_INSERT_STEP_AGAIN if again else _INSERT_STEP, rows)

    def _flushed(self, episode_id: int) -> None:
        self._pending_steps.pop(episode_id, None)

    def finish_episode(self, episode_id: int, question: Any, answer: Any, answer_task: Any) -> None:
        ended = time.time()

        def run(again: bool) -> None:
            with self.conn.transaction():
                self._flush_steps(episode_id, again)
                self.conn.db.execute(
                    "UPDATE episodes SET status = 'finished', question = ?, answer = ?, answer_task = ?, ended = ? WHERE id = ?",
                    (dumps(question), dumps(answer), dumps(answer_task), ended, episode_id),
                )

        self.conn.unit(run)
        self._flushed(episode_id)

    def abort_episode(self, episode_id: int) -> None:
        ended = time.time()

        def run(again: bool) -> None:
            with self.conn.transaction():
                self._flush_steps(episode_id, again)
                self.conn.db.execute(
                    "UPDATE episodes SET status = 'aborted', ended = ? WHERE id = ? AND status = 'running'", (ended, episode_id)
                )

        self.conn.unit(run)
        self._flushed(episode_id)

    def abort_running(self, participant_id: int) -> int:
        """Mark episodes left 'running' by a crash as aborted (their steps are kept)."""
        cur = self.conn.execute(
            "UPDATE episodes SET status = 'aborted', ended = COALESCE(ended, ?) WHERE participant_id = ? AND status = 'running'",
            (time.time(), participant_id),
        )
        return cur.rowcount

    # -- questionnaires and user-model versions -------------------------------------
    def save_questionnaire(self, participant_id: int, item, answers: list[int]) -> None:
        q = item.questionnaire
        if len(answers) != len(q.items):
            raise ValueError(f"expected {len(q.items)} answers, got {len(answers)}")
        for k, a in enumerate(answers):
            if not 1 <= int(a) <= q.scale:
                raise ValueError(f"answer {a!r} to item {k} is outside 1..{q.scale}")
        now = time.time()
        self.conn.unit(lambda again: self._save_answers(participant_id, item, answers, now))

    def _save_answers(self, participant_id: int, item, answers: list[int], now: float) -> None:
        """Every answer, each an upsert: a retry writes the same rows."""
        q = item.questionnaire
        with self.conn.transaction():
            for k, (text, a) in enumerate(zip(q.items, answers)):
                self.conn.db.execute(
                    """INSERT INTO questionnaire_answers
                       (participant_id, schedule_index, block, condition, item_index, item, answer, answered)
                       VALUES (?, ?, ?, ?, ?, ?, ?, ?)
                       ON CONFLICT (participant_id, schedule_index, item_index) DO UPDATE SET block = excluded.block,
                           condition = excluded.condition, item = excluded.item, answer = excluded.answer,
                           answered = excluded.answered""",
                    (participant_id, item.index, item.block, item.condition, k, text, int(a), now),
                )

    def add_model_version(
        self, study_id: int, for_participant: int | None, version: ModelVersion, trained_on: list[int], started: float
    ) -> int:
        """Store a fitted user model: its params, artifact (with its hash), losses, the
        episodes it was trained on and how long the fit took."""
        finished = time.time()
        key = {"study_id": study_id, "started": started, "finished": finished}
        return self.conn.insert(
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
            existing=lambda: self._id("model_versions", **key),
        )

    def _id(self, table: str, **key: Any) -> int | None:
        """The id of the row of ``table`` with these values (a write retried after a lost
        connection: did the first try reach the server?)."""
        where = " AND ".join(f"{k} = ?" for k in key)
        row = self.conn.one(f"SELECT id FROM {table} WHERE {where}", tuple(key.values()))
        return None if row is None else int(row["id"])
