"""Reading a store: every query that analysis, export, replay and the experimenter page run.

`Reader.open` opens a database so that it cannot be written (SQLite ``mode=ro``, a
read-only PostgreSQL session): a reader never migrates, and reads an older schema as it
is, its newer tables read as empty. A writer (`sessions.store.writer.Store`) has its own
reader, ``store.read``, on its connection: it sees the writer's own transactions.
"""

from __future__ import annotations

import contextlib
import json
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from domains.base import ModelVersion
from sessions.store.connection import Connection


class Reader:
    """The queries of an ase-study database, on a `Connection` (its own or a writer's)."""

    def __init__(self, conn: Connection, *, owns: bool = False):
        self.conn = conn
        self._owns = owns

    @classmethod
    def open(cls, path: str | Path) -> Reader:
        """A read-only reader of the database at ``path`` (a file or a PostgreSQL URL)."""
        return cls(Connection(path, read_only=True), owns=True)

    def close(self) -> None:
        """Close the connection if this reader opened it (a writer's reader closes with it)."""
        if self._owns:
            self.conn.close()

    def __enter__(self) -> Reader:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- the database ---------------------------------------------------------------
    @property
    def path(self) -> Path | str:
        """What messages name: the file, or the URL without its password."""
        return self.conn.path

    @property
    def postgres(self) -> bool:
        return self.conn.postgres

    @property
    def schema_version(self) -> int | None:
        return self.conn.schema_version

    def query(self, sql: str, args: Iterable = ()) -> list[dict]:
        return self.conn.query(sql, args)

    def tables(self) -> set[str]:
        return self.conn.tables()

    def columns(self, table: str) -> list[str]:
        """The table's columns, in order."""
        return self.conn.columns(table)

    def has_column(self, table: str, column: str) -> bool:
        return column in self.conn.columns(table)

    @contextlib.contextmanager
    def snapshot(self):
        """Reads inside see one consistent state of the database (a read transaction)."""
        with self.conn.snapshot():
            yield self

    # -- studies and participants ---------------------------------------------------
    def study(self, name: str) -> dict | None:
        return self.conn.one("SELECT * FROM studies WHERE name = ?", (name,))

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
        return self.conn.one("SELECT * FROM participants WHERE study_id = ? AND pid = ?", (study_id, pid))

    def participants(self, study_id: int, simulated: bool | None = None) -> list[dict]:
        """Real participants first, then simulated ones, each by index (``simulated``: only
        that kind). Databases from before the flag read as real participants."""
        rows = self.query("SELECT * FROM participants WHERE study_id = ?", (study_id,))
        for r in rows:
            r.setdefault("simulated", 0)
        rows.sort(key=lambda r: (r["simulated"], r["idx"]))
        return rows if simulated is None else [r for r in rows if bool(r["simulated"]) == simulated]

    def next_index(self, study_id: int, simulated: bool = False) -> int:
        """The counterbalancing index the next new participant of this kind would get."""
        row = self.conn.one(
            "SELECT COALESCE(MAX(idx) + 1, 0) AS n FROM participants WHERE study_id = ? AND simulated = ?", (study_id, int(simulated))
        )
        assert row is not None  # an aggregate has one row
        return int(row["n"])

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

    def leases(self, study_id: int) -> list[dict]:
        """Who runs which participant now (`sessions.store.leases`)."""
        return self.query("SELECT * FROM leases WHERE study_id = ? ORDER BY pid", (study_id,))

    # -- episodes and steps ---------------------------------------------------------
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
        row = self.conn.one(
            "SELECT COUNT(*) AS n FROM episodes WHERE participant_id = ? AND schedule_index = ?", (participant_id, schedule_index)
        )
        assert row is not None  # an aggregate has one row
        return int(row["n"])

    def done_items(self, participant_id: int) -> set[int]:
        """Schedule indices finished: episodes finished and questionnaires answered in full."""
        eps = self.query("SELECT schedule_index FROM episodes WHERE participant_id = ? AND status = 'finished'", (participant_id,))
        qs = self.query("SELECT DISTINCT schedule_index FROM questionnaire_answers WHERE participant_id = ?", (participant_id,))
        return {r["schedule_index"] for r in eps} | {r["schedule_index"] for r in qs}

    # -- user-model versions --------------------------------------------------------
    def model_version(self, version_id: int) -> dict | None:
        return self.conn.one("SELECT * FROM model_versions WHERE id = ?", (version_id,))

    def load_model_version(self, version_id: int) -> ModelVersion:
        """A stored version as the domain's family loads it; its artifact must match its hash."""
        row = self.model_version(version_id)
        if row is None:
            raise LookupError(f"{self.path}: no user-model version {version_id}")
        version = ModelVersion(json.loads(row["params"]), row.get("artifact"), tuple(json.loads(row["losses"])))
        if version.sha256 != row.get("artifact_sha256"):
            raise ValueError(f"{self.path}: the artifact of user-model version {version_id} does not match its sha256")
        return version

    def latest_model(self, study_id: int, for_participant: int) -> dict | None:
        return self.conn.one(
            "SELECT * FROM model_versions WHERE study_id = ? AND for_participant = ? ORDER BY id DESC LIMIT 1",
            (study_id, for_participant),
        )

    def model_versions(self, study_id: int) -> list[dict]:
        return self.query("SELECT * FROM model_versions WHERE study_id = ? ORDER BY id", (study_id,))
