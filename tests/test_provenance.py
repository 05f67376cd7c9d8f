"""Every run of a study records what produced it (`sessions.store.provenance`); stores from before
(schema 4) still open, replay, export and analyse; replay notes the versions that differ."""

from __future__ import annotations

import csv
import json
import shutil
import sqlite3
import subprocess
from importlib import metadata
from pathlib import Path

import numpy as np
import pytest

from sessions.run.replay import replay, version_notes
from sessions.run.simulate import simulate_study
from sessions.store import SCHEMA_VERSION, Reader, Store, provenance
from sessions.store.export import MANIFEST, export_store

ROOT = Path(__file__).resolve().parents[1]
SMALL = ROOT / "tests" / "data" / "gridnav_small.yaml"
FIELDS = {
    "ase_study",
    "git_commit",
    "git_dirty",
    "python",
    "numpy",
    "torch",
    "gymnasium",
    "viser",
    "platform",
    "domain",
    "domain_distribution",
    "domain_version",
    "command",
}


@pytest.fixture(scope="module")
def study_db(tmp_path_factory):
    """A small dry run, run twice (a second participant joins later): two runs recorded."""
    db = tmp_path_factory.mktemp("prov") / "s.sqlite"
    simulate_study(SMALL, 1, db, progress=False)
    simulate_study(SMALL, 2, db, progress=False)
    return db


def _copy(db: Path, tmp_path: Path) -> Path:
    out = tmp_path / "copy.sqlite"
    shutil.copy(db, out)
    return out


def test_each_run_is_recorded_with_the_versions_that_ran_it(study_db):
    store = Reader.open(study_db)
    (study,) = store.query("SELECT * FROM studies")
    runs = store.runs(study["id"])
    store.close()
    assert len(runs) == 2 and runs[0]["started"] <= runs[1]["started"] and runs[0]["id"] < runs[1]["id"]
    for run in runs:
        p = run["provenance"]
        assert set(p) == FIELDS
        assert p["ase_study"] == metadata.version("ase-study") == p["domain_version"]
        assert p["numpy"] == np.__version__ and p["torch"] == metadata.version("torch")
        assert p["gymnasium"] == metadata.version("gymnasium") and p["viser"] == metadata.version("viser")
        assert p["domain"] == "gridnav" and p["domain_distribution"] == "ase-study" and p["python"].count(".") == 2
    git = shutil.which("git")
    tracked = (
        git
        and subprocess.run(
            [git, "-C", str(ROOT), "ls-files", "--error-unmatch", "sessions/store/provenance.py"], capture_output=True
        ).returncode
        == 0
    )
    if tracked:  # run from this checkout: its commit
        head = subprocess.run([git, "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True, text=True).stdout.strip()
        assert runs[0]["provenance"]["git_commit"] == head and isinstance(runs[0]["provenance"]["git_dirty"], bool)


def test_no_git_means_no_commit_and_no_failure(monkeypatch):
    monkeypatch.setenv("PATH", "")
    assert provenance.git_state.__wrapped__() == (None, None)


def test_a_domain_records_the_version_of_the_distribution_that_declares_it(monkeypatch):
    """(tests/test_domain_discovery.py runs a study of a domain from another installed package
    and reads that package's version from the store)"""
    from domains import registry

    real = registry.domain_entry
    fake = {"elsewhere": registry.DomainEntry("elsewhere", "lab_tasks.plugin:PLUGIN", "lab-tasks", "2.0.1")}
    monkeypatch.setattr(registry, "domain_entry", lambda name: fake[name] if name in fake else real(name))
    assert provenance.domain_version("elsewhere") == ("lab-tasks", "2.0.1")
    assert provenance.domain_version("nowhere") == (None, None)
    assert provenance.domain_version("gridnav") == ("ase-study", metadata.version("ase-study"))


def test_a_store_of_the_previous_release_opens_replays_exports_and_analyses(study_db, tmp_path):
    from sessions.analysis.report import build_report
    from sessions.analysis.report_html import write_report
    from sessions.analysis.study import StudyAnalysis

    db = _copy(study_db, tmp_path)
    con = sqlite3.connect(db)  # as the release before provenance wrote it: schema 4, no study_runs
    con.execute("DROP TABLE study_runs")
    con.execute("PRAGMA user_version = 4")
    con.commit()
    con.close()
    reader = Reader.open(db)
    assert reader.schema_version == 4 and reader.runs() == [] and version_notes(reader) == []
    assert all(r.ok for r in replay(reader))
    export_store(reader, tmp_path / "export")
    with (tmp_path / "export" / "provenance.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert rows == [] and json.loads((tmp_path / "export" / MANIFEST).read_text())["rows"]["provenance"] == 0
    report = build_report(StudyAnalysis(reader, None, None))
    assert report["provenance"] == []
    assert "No provenance recorded" in write_report(report, tmp_path / "rep").read_text()
    reader.close()
    writer = Store(db)  # a writer migrates it; the next run is recorded
    assert writer.schema_version == SCHEMA_VERSION == 5 and "study_runs" in writer.read.tables()
    writer.close()
    simulate_study(SMALL, 3, db, progress=False)
    store = Reader.open(db)
    assert len(store.runs()) == 1
    store.close()


def test_export_and_report_carry_every_run(study_db, tmp_path):
    from sessions.analysis.report import build_report
    from sessions.analysis.report_html import write_report
    from sessions.analysis.study import StudyAnalysis

    store = Reader.open(study_db)
    export_store(store, tmp_path / "export")
    report = build_report(StudyAnalysis(store, None, None))
    store.close()
    with (tmp_path / "export" / "provenance.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert [r["run"] for r in rows] == ["1", "2"] and rows[0]["study"] == "gridnav-small"
    assert rows[0]["ase_study"] == metadata.version("ase-study") and rows[0]["torch"] == metadata.version("torch")
    assert rows[0]["started_iso"].endswith("+00:00")
    assert report["analysed_by"] == metadata.version("ase-study") and len(report["provenance"]) == 2
    html = write_report(report, tmp_path / "rep").read_text()
    assert f"ase-study {metadata.version('ase-study')}" in html and metadata.version("torch") in html


def test_replay_notes_each_version_that_differs_and_still_replays(study_db, tmp_path, capsys):
    from study_app.cli import main

    db = _copy(study_db, tmp_path)
    assert main(["replay", "--db", str(db)]) == 0
    assert "note:" not in capsys.readouterr().err  # the same versions: nothing to note
    con = sqlite3.connect(db)
    record = json.loads(con.execute("SELECT provenance FROM study_runs WHERE id = 1").fetchone()[0])
    con.execute("UPDATE study_runs SET provenance = ? WHERE id = 1", (json.dumps({**record, "torch": "1.0.0", "ase_study": "0.0.1"}),))
    con.commit()
    con.close()
    assert main(["replay", "--db", str(db)]) == 0
    err = capsys.readouterr().err
    notes = [line for line in err.splitlines() if line.startswith("note:")]
    torch_now = metadata.version("torch")
    assert notes == [
        f"note: study 'gridnav-small': ase-study: the study was recorded with 0.0.1, {record['ase_study']}; "
        f"this is {metadata.version('ase-study')} (replayed anyway)",
        f"note: study 'gridnav-small': torch: the study was recorded with 1.0.0, {torch_now}; this is {torch_now} (replayed anyway)",
    ]


def test_the_postgres_store_records_runs_too(postgres_url):
    simulate_study(SMALL, 1, postgres_url, progress=False)
    simulate_study(SMALL, 2, postgres_url, progress=False)
    store = Reader.open(postgres_url)
    runs = store.runs()
    store.close()
    assert len(runs) == 2 and all(r["provenance"]["ase_study"] == metadata.version("ase-study") for r in runs)
