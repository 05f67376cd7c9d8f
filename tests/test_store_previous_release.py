"""A store written by release 0.1 (before `Store` was split into writer, readers, leases and
schema) opens, replays, exports and analyses as that release did.

The fixture is that release's own store, dumped as SQL (`tests/data/make_store_release0_1.sh`
made it, with what release 0.1's ``analyze --json`` and ``export`` gave for it).

Exports and analyses may gain columns, files and keys since (added, never removed): every
column release 0.1 wrote must still be written byte for byte, so each table is compared
with the columns added since taken out (`ADDED_SINCE`), and the analysis with the keys
added since taken out. ``codebook.csv`` documents the columns (its meanings grow with
them), so it is not compared; `tests/test_report.py` checks it names every column.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import sqlite3
from pathlib import Path

from sessions.run.replay import replay
from sessions.store import SCHEMA_VERSION, Reader, Store
from sessions.store.export import export_store

DATA = Path(__file__).resolve().parent / "data"

ADDED_SINCE = {"episodes.csv": ("pid",), "steps.csv": ("pid",), "questionnaire_answers.csv": ("pid",)}
"""Columns exports gained after release 0.1 (the participant's id on every row, issue 25)."""
ADDED_FILES = {"tidy_episodes.csv", "tidy_answers.csv"}
ADDED_KEYS = {"participant_events"}
"""Top-level keys of ``analyze --json`` added after release 0.1."""


def _as_release_0_1(path: Path) -> bytes:
    """The CSV with the columns added since release 0.1 taken out, written as export writes."""
    added = ADDED_SINCE.get(path.name, ())
    with path.open(newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    for col in added:
        assert col in rows[0], f"{path.name}: the added column {col} is missing"
    keep = [i for i, c in enumerate(rows[0]) if c not in added]
    out = io.StringIO(newline="")
    csv.writer(out).writerows([[r[i] for i in keep] for r in rows])
    return out.getvalue().encode("utf-8")


def _old_store(tmp_path: Path) -> Path:
    db = tmp_path / "release0_1.sqlite"
    con = sqlite3.connect(db)
    con.executescript((DATA / "store_release0_1_gridnav.sql").read_text())
    con.close()
    return db


def test_a_release_0_1_store_opens_replays_and_exports_as_it_did(tmp_path):
    db = _old_store(tmp_path)
    before = hashlib.sha256(db.read_bytes()).hexdigest()
    with Reader.open(db) as reader:
        assert reader.schema_version == SCHEMA_VERSION == 5
        (study,) = reader.query("SELECT * FROM studies")
        assert [p["pid"] for p in reader.participants(study["id"], simulated=True)] == ["sim-000", "sim-001"]
        assert [e["kind"] for e in reader.participant_events(study["id"])] == ["consent", "consent_declined"]
        assert len(reader.runs(study["id"])) == 1 and len(reader.episodes(status="finished")) == 14
        results = replay(reader)
        assert len(results) == 14 and all(r.ok for r in results), [(r.mismatches, r.error) for r in results]
        files = export_store(reader, tmp_path / "out")
    expected = json.loads((DATA / "store_release0_1_export.json").read_text())
    csvs = {p.name: p for p in files if p.suffix == ".csv"}
    assert set(csvs) == set(expected) | ADDED_FILES
    del expected["codebook.csv"]
    digests = {name: hashlib.sha256(_as_release_0_1(csvs[name])).hexdigest() for name in expected}
    assert digests == expected
    pids = {r["id"]: r["pid"] for r in csv.DictReader(csvs["participants.csv"].open())}
    episodes = list(csv.DictReader(csvs["episodes.csv"].open()))
    assert episodes and all(e["pid"] == pids[e["participant_id"]] for e in episodes)
    assert hashlib.sha256(db.read_bytes()).hexdigest() == before  # the reader wrote nothing


def test_a_release_0_1_store_analyses_as_it_did(tmp_path, capsys):
    from study_app.cli import main

    db = _old_store(tmp_path)
    assert main(["analyze", "--db", str(db), "--json"]) == 0
    got = json.loads(capsys.readouterr().out)
    assert set(got) - set(json.loads((DATA / "store_release0_1_analyze.json").read_text())) <= ADDED_KEYS
    assert {k: v for k, v in got.items() if k not in ADDED_KEYS} == json.loads((DATA / "store_release0_1_analyze.json").read_text())


def test_a_release_0_1_store_takes_a_writer_and_keeps_its_link_key(tmp_path):
    db = _old_store(tmp_path)
    key = sqlite3.connect(db).execute("SELECT link_key FROM link_keys").fetchone()[0]
    store = Store(db)
    try:
        assert store.schema_version == SCHEMA_VERSION and store.link_key(1).hex() == key
        row = store.add_or_resume_participant(1, "sim-002", simulated=True)
        assert row["idx"] == 2 and store.read.next_index(1) == 0  # real participants count apart
    finally:
        store.close()
