"""The store under the faults a study meets: a vanished database, two writers, dry runs
beside a live study, readers, an old schema, a killed export."""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from sessions.analysis.study import StudyAnalysis
from sessions.protocol import load_protocol
from sessions.run.replay import replay
from sessions.run.runner import SessionRunner, Study
from sessions.run.simulate import SimulatedParticipant, run_participants, simulate_study
from sessions.store import SCHEMA_VERSION, LeaseHeld, NotAStudyDatabase, Reader, Store, StoreVanished
from sessions.store.export import MANIFEST, export_store

DATA = Path(__file__).resolve().parent / "data"
SMALL = DATA / "gridnav_small.yaml"
OLD_DUMP = DATA / "store_release1_gridnav.sql"


def cli(*args, timeout=300, **kw):
    return subprocess.run([sys.executable, "-m", "study_app.cli", *map(str, args)], capture_output=True, text=True, timeout=timeout, **kw)


def digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def old_release_db(path: Path) -> Path:
    db = sqlite3.connect(path)
    db.executescript(OLD_DUMP.read_text())
    db.close()
    return path


# -- a vanished database -----------------------------------------------------------------
def test_simulate_study_stops_when_the_database_folder_is_removed(tmp_path):
    folder = tmp_path / "run"
    folder.mkdir()
    db = folder / "study.sqlite"
    proc = subprocess.Popen(
        [sys.executable, "-m", "study_app.cli", "simulate-study", str(SMALL), "--participants", "2", "--db", str(db), "--pace", "0.01"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.time() + 60
    while not db.exists() and time.time() < deadline:
        time.sleep(0.05)
    time.sleep(1.0)  # some episodes in
    shutil.rmtree(folder)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 2, (out, err)
    assert "was removed while the study ran" in err and "Traceback" not in err
    assert "episodes finished" not in out  # no summary that pretends the data are somewhere


def test_serve_stops_and_tells_the_experimenter_when_the_database_is_removed(tmp_path):
    from study_app.serving.app import StudyApp, serve_forever

    folder = tmp_path / "live"
    folder.mkdir()
    app = StudyApp(SMALL, folder / "study.sqlite", port=0, watch_s=0.1)
    shutil.rmtree(folder)
    with pytest.raises(StoreVanished, match="was removed while the study ran"):
        serve_forever(app)  # returns within the watch period, by raising
    assert "was removed" in app.registry.alert  # the experimenter's page shows it first


def test_serve_command_exits_non_zero_when_the_database_is_replaced(tmp_path):
    db = tmp_path / "study.sqlite"
    proc = subprocess.Popen(
        [sys.executable, "-m", "study_app.cli", "serve", str(SMALL), "--db", str(db), "--port", "0"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        deadline = time.time() + 60
        while not db.exists() and time.time() < deadline:
            time.sleep(0.1)
        time.sleep(0.5)
        os.replace(db, tmp_path / "moved.sqlite")  # the path now names nothing
        out, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.send_signal(signal.SIGTERM)
            proc.wait(timeout=10)
    assert proc.returncode == 2, err
    assert "was removed while the study ran" in err and "Traceback" not in err


# -- one writer per participant ------------------------------------------------------------
def test_a_second_runner_for_a_live_participant_is_refused(tmp_path):
    protocol = load_protocol(SMALL)
    a, b = Store(tmp_path / "s.sqlite"), Store(tmp_path / "s.sqlite")
    try:
        study_a, study_b = Study(protocol, a), Study(protocol, b)
        first = SessionRunner(study_a, "P01", SimulatedParticipant(study_a, 0))
        with pytest.raises(LeaseHeld, match=r"participant 'P01' is already being run by .*process"):
            SessionRunner(study_b, "P01", SimulatedParticipant(study_b, 0))
        first.run()  # the holder finishes and lets go
        assert b.read.leases(study_b.study_id) == []
        study_a.retrainer.shutdown()
        study_b.retrainer.shutdown()
    finally:
        a.close()
        b.close()


def test_two_dry_runs_with_different_prefixes_share_a_database(tmp_path):
    db = tmp_path / "shared.sqlite"
    runs = [
        subprocess.Popen(
            [
                sys.executable,
                "-m",
                "study_app.cli",
                "simulate-study",
                str(SMALL),
                "--participants",
                "2",
                "--db",
                str(db),
                "--pid-prefix",
                prefix,
                "--pace",
                "0.002",
            ],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        for prefix in ("A", "B")
    ]
    outs = [p.communicate(timeout=300) for p in runs]
    assert [p.returncode for p in runs] == [0, 0], outs
    store = Reader.open(db)
    try:
        people = store.participants(1)
        assert sorted(p["pid"] for p in people) == ["A-000", "A-001", "B-000", "B-001"]
        assert sorted(p["idx"] for p in people) == [0, 1, 2, 3]  # no index taken twice
        eps = store.episodes()
        keys = [(e["participant_id"], e["schedule_index"], e["attempt"]) for e in eps]
        assert len(keys) == len(set(keys)) == 4 * 7 and all(e["status"] == "finished" for e in eps)
        assert all(p["simulated"] for p in people)
        for v in store.model_versions(1):  # each fit trained on distinct finished episodes
            ids = json.loads(v["trained_on"])
            assert len(ids) == len(set(ids))
    finally:
        store.close()
    assert all(r.ok for r in replay(Reader.open(db)))


def test_two_dry_runs_with_the_same_prefix_the_second_is_refused(tmp_path):
    db = tmp_path / "same.sqlite"
    # paced slowly enough to be still running when the second command has started (seconds on a
    # loaded machine); it is stopped as soon as the second has answered
    first = subprocess.Popen(
        [sys.executable, "-m", "study_app.cli", "simulate-study", str(SMALL), "--participants", "1", "--db", str(db), "--pace", "0.5"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        deadline = time.time() + 60
        while time.time() < deadline:  # until the first run holds sim-000
            time.sleep(0.1)
            if db.exists():
                with sqlite3.connect(f"file:{db}?mode=ro", uri=True) as con:
                    try:
                        if con.execute("SELECT COUNT(*) FROM leases").fetchone()[0]:
                            break
                    except sqlite3.OperationalError:
                        pass
        second = cli("simulate-study", SMALL, "--participants", "1", "--db", db)
    finally:
        first.send_signal(signal.SIGTERM)
        first.wait(timeout=30)
    assert second.returncode == 2
    assert "participant 'sim-000' is already being run by" in second.stderr
    assert len(second.stderr.strip().splitlines()) == 1 and "Traceback" not in second.stderr


# -- dry runs never enter a real study -------------------------------------------------------
def _one_real_participant(db: Path) -> None:
    store = Store(db)
    study = Study(load_protocol(SMALL), store)
    SessionRunner(study, "P01", SimulatedParticipant(study, 0)).run()  # played "for real" (not flagged)
    study.retrainer.shutdown()
    store.close()


def test_a_dry_run_on_a_live_study_database_is_refused_unless_named_apart(tmp_path):
    db = tmp_path / "live.sqlite"
    _one_real_participant(db)
    before = digest(db)
    refused = cli("simulate-study", SMALL, "--participants", "2", "--db", db)
    assert refused.returncode == 2 and "holds 1 real participant(s) of study 'gridnav-small'" in refused.stderr
    assert "--study NAME" in refused.stderr and digest(db) == before
    apart = cli("simulate-study", SMALL, "--participants", "2", "--db", db, "--study", "gridnav-small-dry")
    assert apart.returncode == 0, apart.stderr
    store = Reader.open(db)
    names = {r["name"]: r["id"] for r in store.query("SELECT * FROM studies")}
    assert set(names) == {"gridnav-small", "gridnav-small-dry"}
    assert [p["pid"] for p in store.participants(names["gridnav-small"])] == ["P01"]
    store.close()


def test_simulated_participants_take_no_slot_and_no_part_in_a_real_fit(tmp_path):
    """A dry run first, then a real participant on the same study: the real one is index 0
    of the real study (its counterbalancing slot) and its pooled fit sees only real episodes."""
    db = tmp_path / "mixed.sqlite"
    store = Store(db)
    protocol = load_protocol(SMALL)  # the assisted block pools the study's baseline data
    study = Study(protocol, store)
    run_participants(study, 2, progress=False)
    real = SessionRunner(study, "P01", SimulatedParticipant(study, 0), wait_for_retraining=True)
    assert real.index == 0
    real.run()
    study.retrainer.wait_idle()
    row = store.read.participant(study.study_id, "P01")
    assert row["idx"] == 0 and row["simulated"] == 0
    own = {e["id"] for e in store.read.episodes(row["id"])}
    fits = [v for v in store.read.model_versions(study.study_id) if v["for_participant"] == row["id"]]
    assert fits and all(set(json.loads(v["trained_on"])) <= own for v in fits)
    study.retrainer.shutdown()
    store.close()
    # analysis never pools the two kinds either: by default the real participants
    real_view = StudyAnalysis.open(db, protocol.name)
    assert not real_view.simulated and {e.pid for e in real_view.episodes()} == {"P01"}
    assert {v["id"] for v in real_view.model_versions()} == {v["id"] for v in fits}
    sim_view = StudyAnalysis.open(db, protocol.name, simulated=True)
    assert {e.pid for e in sim_view.episodes()} == {"sim-000", "sim-001"}


def test_a_participant_is_stored_when_the_first_episode_starts(tmp_path):
    store = Store(tmp_path / "s.sqlite")
    study = Study(load_protocol(SMALL), store)
    for k in range(5):  # five links opened, nobody played
        runner = SessionRunner(study, f"T{k}", SimulatedParticipant(study, 0))
        store.leases.release(study.study_id, runner.pid)
    assert store.read.participants(study.study_id) == []
    runner = SessionRunner(study, "P01", SimulatedParticipant(study, 0))
    runner.run()
    assert [(p["pid"], p["idx"]) for p in store.read.participants(study.study_id)] == [("P01", 0)]
    study.retrainer.shutdown()
    store.close()


# -- readers do not write ---------------------------------------------------------------------
def test_readers_leave_an_unrelated_sqlite_file_alone(tmp_path):
    other = tmp_path / "other.sqlite"
    con = sqlite3.connect(other)
    con.execute("CREATE TABLE notes (x)")
    con.commit()
    con.close()
    before = digest(other)
    for args in (("replay", "--db", other), ("export", "--db", other, "--out", tmp_path / "out")):
        r = cli(*args)
        assert r.returncode == 2 and f"{other} is not an ase-study database" in r.stderr, r.stderr
    assert digest(other) == before and sorted(p.name for p in tmp_path.iterdir()) == ["other.sqlite"]
    with pytest.raises(NotAStudyDatabase):
        Store(other)  # a writer refuses it too: no tables added to someone else's database


def test_replay_and_export_work_on_a_read_only_archive(tmp_path):
    db = tmp_path / "archive" / "study.sqlite"
    db.parent.mkdir()
    simulate_study(SMALL, 1, db, progress=False)
    before = digest(db)
    os.chmod(db, 0o444)
    os.chmod(db.parent, 0o555)
    try:
        store = Reader.open(db)
        assert all(r.ok for r in replay(store)) and store.schema_version == SCHEMA_VERSION
        export_store(store, tmp_path / "out")
        store.close()
    finally:
        os.chmod(db.parent, 0o755)
        os.chmod(db, 0o644)
    assert digest(db) == before
    manifest = json.loads((tmp_path / "out" / MANIFEST).read_text())
    assert manifest["rows"]["episodes"] == 7 and manifest["rows"]["steps"] == 7 * 25


# -- an older schema -------------------------------------------------------------------------
def test_a_previous_release_database_opens_replays_exports_and_migrates(tmp_path):
    db = old_release_db(tmp_path / "old.sqlite")
    assert sqlite3.connect(db).execute("PRAGMA user_version").fetchone()[0] == 0
    before = digest(db)
    reader = Reader.open(db)  # read as it is, nothing migrated
    assert reader.schema_version == 2
    assert [r.ok for r in replay(reader)] == [True] * 14
    export_store(reader, tmp_path / "out_old")
    reader.close()
    assert digest(db) == before
    rows = json.loads((tmp_path / "out_old" / MANIFEST).read_text())["rows"]
    assert rows["steps"] == 350 and rows["episodes"] == 14

    writer = Store(db)  # a writer migrates it, in place
    assert writer.read.query("PRAGMA user_version")[0]["user_version"] == SCHEMA_VERSION
    assert writer.read.query("PRAGMA integrity_check")[0]["integrity_check"] == "ok"
    assert writer.read.query("PRAGMA foreign_key_check") == []
    assert writer.read.has_column("steps", "paused_s") and writer.read.has_column("participants", "simulated")
    assert [(p["pid"], p["simulated"]) for p in writer.read.participants(1)] == [("sim-000", 1), ("sim-001", 1)]
    assert len(writer.read.query("SELECT * FROM steps")) == 350
    writer.close()
    assert [r.ok for r in replay(Reader.open(db))] == [True] * 14
    # and the study carries on: a third dry-run participant joins the migrated study
    summary = simulate_study(SMALL, 3, db, progress=False)
    assert summary["ran"] == 1 and summary["skipped"] == 2


def test_a_newer_schema_is_refused(tmp_path):
    db = tmp_path / "new.sqlite"
    Store(db).close()
    con = sqlite3.connect(db)
    con.execute(f"PRAGMA user_version = {SCHEMA_VERSION + 1}")
    con.commit()
    con.close()
    r = cli("replay", "--db", db)
    assert r.returncode == 2 and "written by a newer ase-study" in r.stderr


# -- atomic export ----------------------------------------------------------------------------
def test_a_killed_export_leaves_no_complete_looking_output(tmp_path):
    db = tmp_path / "s.sqlite"
    simulate_study(SMALL, 2, db, progress=False)
    out = tmp_path / "export"
    # kill the export in the middle of writing its tables (a slowed csv writer)
    code = (
        "import csv, sys, time\n"
        "real = csv.DictWriter.writerows\n"
        "def slow(self, rows):\n"
        "    time.sleep(0.5); open(sys.argv[1], 'w').close(); time.sleep(60); real(self, rows)\n"
        "csv.DictWriter.writerows = slow\n"
        "from study_app.cli import main\n"
        f"main(['export', '--db', {str(db)!r}, '--out', {str(out)!r}])\n"
    )
    flag = tmp_path / "writing"
    proc = subprocess.Popen([sys.executable, "-c", code, str(flag)], cwd=Path(__file__).resolve().parents[1])
    deadline = time.time() + 60
    while not flag.exists() and time.time() < deadline:
        time.sleep(0.05)
    proc.kill()
    proc.wait(timeout=10)
    assert not out.exists()  # nothing at the target
    partial = [p for p in tmp_path.iterdir() if p.name.startswith(".export.partial-")]
    assert partial and not any((p / MANIFEST).exists() for p in partial)
    # a later export to the same place works and is complete
    done = cli("export", "--db", db, "--out", out)
    assert done.returncode == 0, done.stderr
    manifest = json.loads((out / MANIFEST).read_text())
    assert manifest["rows"]["episodes"] == 14
    for table, n in manifest["rows"].items():
        assert (out / f"{table}.csv").read_text().count("\n") >= n + 1
