"""The store on PostgreSQL (a real server started by the tests, `tests/postgres_server.py`):
the same guarantees as SQLite, and several servers on one database."""

from __future__ import annotations

import json
import subprocess
import sys
import threading
from collections import Counter
from pathlib import Path

import pytest

from sessions.analysis.report import build_report
from sessions.analysis.study import StudyAnalysis
from sessions.protocol import load_protocol
from sessions.protocol.schedule import build_schedule
from sessions.run.replay import replay
from sessions.run.runner import SessionRunner, Study
from sessions.run.simulate import SimulatedParticipant, simulate_study
from sessions.store import SCHEMA_VERSION, LeaseHeld, NotAStudyDatabase, Reader, Store
from sessions.store.export import MANIFEST, export_store

ROOT = Path(__file__).resolve().parents[1]
SMALL = ROOT / "tests" / "data" / "gridnav_small.yaml"


def test_a_dry_run_on_postgres_replays_exports_and_analyses(postgres_url, tmp_path):
    summary = simulate_study(SMALL, 2, postgres_url, progress=False)
    assert summary["ran"] == 2 and summary["episodes"] == {"finished": 14}
    store = Reader.open(postgres_url)
    try:
        assert store.postgres and store.schema_version >= 4
        assert [r.ok for r in replay(store)] == [True] * 14
        export_store(store, tmp_path / "out")
        rows = json.loads((tmp_path / "out" / MANIFEST).read_text())["rows"]
        assert rows["episodes"] == 14 and rows["steps"] == 14 * 25
        report = build_report(StudyAnalysis(store))
        assert report["participants"] == 2 and report["measures"]["time_to_goal"]["anova"]["df"] == [2, 2]
        with pytest.raises(Exception, match="read-only"):
            store.query("DELETE FROM steps")  # a reader's session cannot write
    finally:
        store.close()
    assert "***" not in Reader.open(postgres_url).path  # no password here to hide


def test_a_second_server_is_refused_a_live_participant(postgres_url):
    protocol = load_protocol(SMALL)
    a, b = Store(postgres_url), Store(postgres_url)
    try:
        study_a, study_b = Study(protocol, a), Study(protocol, b)
        SessionRunner(study_a, "P01", SimulatedParticipant(study_a, 0))
        with pytest.raises(LeaseHeld, match="participant 'P01' is already being run by"):
            SessionRunner(study_b, "P01", SimulatedParticipant(study_b, 0))
        study_a.retrainer.shutdown()
        study_b.retrainer.shutdown()
    finally:
        a.close()
        b.close()


def test_indices_are_handed_out_atomically_by_many_writers(postgres_url):
    protocol = load_protocol(SMALL)
    stores = [Store(postgres_url) for _ in range(6)]
    study_id = Study(protocol, stores[0]).study_id
    for s in stores[1:]:
        Study(protocol, s)
    rows: list[dict] = []

    def join(k: int) -> None:
        store = stores[k % len(stores)]
        rows.append(store.add_or_resume_participant(study_id, f"P{k:02d}"))

    threads = [threading.Thread(target=join, args=(k,)) for k in range(30)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert sorted(r["idx"] for r in rows) == list(range(30))
    for s in stores:
        s.close()


def test_an_unrelated_postgres_database_is_refused(postgres_url):
    import psycopg

    with psycopg.connect(postgres_url, autocommit=True) as con:
        con.execute("CREATE TABLE notes (x int)")
    with pytest.raises(NotAStudyDatabase, match="is not an ase-study database"):
        Store(postgres_url)
    r = subprocess.run(
        [sys.executable, "-m", "study_app.cli", "replay", "--db", postgres_url.rsplit("/", 1)[0] + "/nosuchdb"],
        capture_output=True,
        text=True,
        timeout=60,
        cwd=ROOT,
    )
    assert r.returncode == 2 and "cannot connect to" in r.stderr and "Traceback" not in r.stderr


def _servers_and_a_dry_run(url: str, n: int) -> list[dict]:
    """Two study servers (processes) and a simulate-study run on one database at once."""
    worker = ROOT / "tests" / "postgres_worker.py"
    procs = [
        subprocess.Popen(
            [sys.executable, str(worker), url, str(SMALL), prefix, str(n)],
            cwd=ROOT,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env={**__import__("os").environ, "PYTHONPATH": str(ROOT)},
        )
        for prefix in ("A", "B")
    ]
    procs.append(
        subprocess.Popen(
            [
                sys.executable,
                "-m",
                "study_app.cli",
                "simulate-study",
                str(SMALL),
                "--participants",
                str(n),
                "--db",
                url,
                "--study",
                "gridnav-small-dry",
            ],
            cwd=ROOT,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
    )
    outs = [p.communicate(timeout=900) for p in procs]
    assert [p.returncode for p in procs] == [0, 0, 0], outs
    results = [json.loads(out.strip().splitlines()[-1]) for out, _ in outs[:2]]
    assert all(not r["errors"] for r in results), results
    return results


def _check_shared_database(url: str, n: int) -> dict:
    store = Reader.open(url)
    protocol = load_protocol(SMALL)
    studies = {r["name"]: r["id"] for r in store.query("SELECT * FROM studies")}
    real = store.participants(studies["gridnav-small"])
    sims = store.participants(studies["gridnav-small-dry"])
    assert len(real) == 2 * n and all(not p["simulated"] and p["status"] == "finished" for p in real)
    assert sorted(p["idx"] for p in real) == list(range(2 * n))  # one index each, across both servers
    assert len(sims) == n and sorted(p["idx"] for p in sims) == list(range(n))
    # counterbalancing exact over all participants: each baseline order as often as the square says
    orders = Counter()
    for p in real:
        eps = store.episodes(p["id"], status="finished")
        assert len(eps) == 7 and len({(e["schedule_index"], e["attempt"]) for e in eps}) == 7
        assert [e["condition"] for e in eps if e["block"] == "baseline"] == [
            it.condition for it in build_schedule(protocol, p["idx"]) if it.kind == "episode" and it.block == "baseline"
        ]
        orders[tuple(e["condition"] for e in eps if e["block"] == "baseline")] += 1
        for e in eps:  # no step missing or doubled
            assert [s["t"] for s in store.steps(e["id"])] == list(range(25))
    assert sorted(orders.values()) == [n, n]
    # each fit ran once: no participant has two versions trained on the same episodes
    fits = Counter((v["for_participant"], v["trained_on"]) for v in store.model_versions(studies["gridnav-small"]))
    assert fits and max(fits.values()) == 1
    results = replay(store)
    assert len(results) == 3 * n * 7 and all(r.ok for r in results)
    store.close()
    return {"real": len(real), "simulated": len(sims), "episodes": len(results), "fits": len(fits)}


def test_two_servers_and_a_dry_run_share_one_postgres_database(postgres_url):
    _servers_and_a_dry_run(postgres_url, 3)
    _check_shared_database(postgres_url, 3)


@pytest.mark.slow
def test_two_servers_and_a_dry_run_with_ten_participants_each(postgres_url):
    _servers_and_a_dry_run(postgres_url, 10)
    print(json.dumps(_check_shared_database(postgres_url, 10)))


def test_a_postgres_database_of_schema_3_gains_the_newer_tables(postgres_url):
    import psycopg

    Store(postgres_url).close()
    with psycopg.connect(postgres_url, autocommit=True) as con:  # as a schema-3 database was
        con.execute("DROP TABLE participant_events")
        con.execute("DROP TABLE link_keys")
        con.execute("DROP TABLE study_runs")
        con.execute("UPDATE ase_schema SET version = 3")
    reader = Reader.open(postgres_url)
    assert reader.schema_version == 3 and "participant_events" not in reader.tables()
    reader.close()
    store = Store(postgres_url)
    assert store.schema_version == SCHEMA_VERSION and {"participant_events", "link_keys", "study_runs"} <= store.read.tables()
    assert len(store.link_key(store.ensure_study("s", "gridnav", 0, ""))) == 32
    store.close()


def test_participant_events_are_written_and_read_back_on_postgres(postgres_url):
    # consent, screening and crowdsourcing ids: a server on PostgreSQL records them too
    store = Store(postgres_url)
    sid = store.ensure_study("events", "gridnav", 0, "")
    first = store.add_participant_event(sid, "P01", "screening", {"rtt_ms": 12.5})
    second = store.add_participant_event(sid, "P01", "consent")
    assert second > first
    events = store.read.participant_events(sid, "P01")
    assert [(e["id"], e["kind"], e["data"]) for e in events] == [(first, "screening", {"rtt_ms": 12.5}), (second, "consent", {})]
    store.close()
