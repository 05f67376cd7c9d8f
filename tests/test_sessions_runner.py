"""The runner and store end to end with simulated participants: what the database holds."""

import json
from pathlib import Path

import pytest

from sessions.protocol import load_protocol
from sessions.run.replay import replay
from sessions.run.runner import SessionRunner, Study
from sessions.run.simulate import SimulatedParticipant, simulate_study
from sessions.store import SCHEMA_VERSION, ParticipantIdInUse, Store
from sessions.store.export import export_store

DATA = Path(__file__).resolve().parent / "data"
SMALL = DATA / "gridnav_small.yaml"


@pytest.fixture(scope="module")
def finished_db(tmp_path_factory):
    db = tmp_path_factory.mktemp("study") / "study.sqlite"
    summary = simulate_study(SMALL, 3, db, progress=False)
    assert summary["ran"] == 3
    return db


def test_store_holds_every_episode_step_and_answer(finished_db):
    store = Store(finished_db)
    (study,) = store.read.query("SELECT * FROM studies")
    people = store.read.participants(study["id"])
    assert [p["pid"] for p in people] == ["sim-000", "sim-001", "sim-002"] and all(p["status"] == "finished" for p in people)
    for p in people:
        eps = store.read.episodes(p["id"])
        assert [e["status"] for e in eps] == ["finished"] * 7
        for e in eps:
            steps = store.read.steps(e["id"])
            assert [s["t"] for s in steps] == list(range(25))
            assert {"distance", "at_goal", "belief_true"} <= set(json.loads(steps[0]["measures"]))
            assert json.loads(e["answer_task"]) == json.loads(e["task"])  # simulated users answer truthfully
            assert e["ended"] >= e["started"]
        answers = store.read.query("SELECT * FROM questionnaire_answers WHERE participant_id = ?", (p["id"],))
        assert len(answers) == 2 + 2 + 1 and all(1 <= a["answer"] <= 7 for a in answers)
    store.close()


def test_counterbalanced_orders_alternate_between_participants(finished_db):
    store = Store(finished_db)
    firsts = []
    for p in store.read.participants(1):
        eps = [e for e in store.read.episodes(p["id"]) if e["block"] == "baseline"]
        firsts.append(eps[0]["condition"])
    assert firsts == ["unassisted", "naive_ase", "unassisted"]
    store.close()


def test_user_model_is_pooled_over_earlier_participants_and_recorded(finished_db):
    store = Store(finished_db)
    versions = store.read.model_versions(1)
    assert len(versions) == 3
    baseline_ids = {
        p["idx"]: [e["id"] for e in store.read.episodes(p["id"]) if e["block"] == "baseline"] for p in store.read.participants(1)
    }
    for k, v in enumerate(versions):
        expected = sorted(i for j in range(k + 1) for i in baseline_ids[j])
        assert sorted(json.loads(v["trained_on"])) == expected  # participants 0..k, baseline blocks only
        assert json.loads(v["params"])["theta"] < 0.3  # a user blind to set (a)
    for p in store.read.participants(1):
        for e in store.read.episodes(p["id"]):
            if e["condition"] == "ase":
                assert e["model_version_id"] == versions[p["idx"]]["id"]
            else:
                assert e["model_version_id"] is None
    store.close()


def test_replay_reproduces_every_shown_observation(finished_db):
    store = Store(finished_db)
    results = replay(store.read)
    assert len(results) == 21 and all(r.ok for r in results), [r for r in results if not r.ok]
    store.close()


def test_replay_detects_a_tampered_observation(finished_db, tmp_path):
    import shutil

    copy = tmp_path / "tampered.sqlite"
    shutil.copy(finished_db, copy)
    store = Store(copy)
    ep = store.read.episodes(status="finished")[4]
    row = store.read.steps(ep["id"])[5]
    store.conn.execute("UPDATE steps SET shown = ? WHERE episode_id = ? AND t = 5", (json.dumps(json.loads(row["shown"]) + 1), ep["id"]))
    bad = [r for r in replay(store.read) if not r.ok]
    assert len(bad) == 1 and bad[0].episode_id == ep["id"] and bad[0].mismatches == [5]
    store.close()


def test_finished_participant_id_cannot_be_reused(finished_db):
    store = Store(finished_db)
    study = Study(load_protocol(SMALL), store)
    with pytest.raises(ParticipantIdInUse, match="already finished"):
        SessionRunner(study, "sim-001", SimulatedParticipant(study, 1))
    store.close()


def test_export_writes_every_table(finished_db, tmp_path):
    store = Store(finished_db)
    files = export_store(store.read, tmp_path / "out")
    names = {f.name for f in files}
    assert {"studies.csv", "participants.csv", "episodes.csv", "steps.csv", "questionnaire_answers.csv", "model_versions.csv"} <= names
    assert sum(1 for _ in open(tmp_path / "out" / "steps.csv")) == 21 * 25 + 1
    store.close()


class CrashAt(SimulatedParticipant):
    """A simulated participant whose tab 'closes' at a given step of a given episode."""

    def __init__(self, study, index, episode_number, step):
        super().__init__(study, index)
        self.crash_episode, self.crash_step = episode_number, step
        self.episode_number, self.t = -1, 0

    def reset(self, task):
        super().reset(task)
        self.episode_number += 1
        self.t = 0

    def act(self, shown):
        if self.episode_number == self.crash_episode and self.t == self.crash_step:
            raise ConnectionError("tab closed")
        self.t += 1
        return super().act(shown)


@pytest.mark.parametrize("resume", ["replay", "replace"])
def test_interrupted_episode_is_kept_aborted_and_resumed(tmp_path, resume):
    protocol = load_protocol(SMALL).model_copy(update={"resume": resume})
    store = Store(tmp_path / "s.sqlite")
    study = Study(protocol, store)
    with pytest.raises(ConnectionError):
        SessionRunner(study, "p1", CrashAt(study, 0, episode_number=2, step=10)).run()
    (aborted,) = store.read.episodes(status="aborted")
    assert aborted["schedule_index"] == 2 and len(store.read.steps(aborted["id"])) == 10
    runner = SessionRunner(study, "p1", SimulatedParticipant(study, 0))  # the same id comes back
    assert runner.remaining()[0].index == 2
    runner.run()
    eps = store.read.episodes()
    again = [e for e in eps if e["schedule_index"] == 2]
    assert [e["attempt"] for e in again] == [0, 1] and [e["status"] for e in again] == ["aborted", "finished"]
    same_seed = again[0]["env_seed"] == again[1]["env_seed"]
    assert same_seed == (resume == "replay")
    if resume == "replay":  # same seeds, same simulated user: the first ten steps repeat exactly
        first = [(s["shown"], s["action"]) for s in store.read.steps(again[0]["id"])]
        second = [(s["shown"], s["action"]) for s in store.read.steps(again[1]["id"])][:10]
        assert first == second
    assert sum(e["status"] == "finished" for e in eps) == 7  # nothing duplicated
    assert all(r.ok for r in replay(store.read))
    study.retrainer.shutdown()
    store.close()


def test_lander_study_retrains_after_each_training_episode(tmp_path):
    """The shipped lander protocol as a dry run: a real-time domain with a fixed task."""
    db = tmp_path / "lander.sqlite"
    simulate_study(DATA.parent.parent / "protocols" / "lander.yaml", 1, db, progress=False)
    store = Store(db)
    eps = store.read.episodes(status="finished")
    assert [e["block"] for e in eps] == ["practice"] * 5 + ["unassisted"] * 10 + ["training"] * 5 + ["assisted"] * 10
    versions = [e["model_version_id"] for e in eps if e["block"] == "training"]
    assert versions == sorted(set(versions)) and len(versions) == 5  # a new model for every training episode
    trained = [len(json.loads(v["trained_on"])) for v in store.read.model_versions(1)]
    assert trained == [10, 11, 12, 13, 14, 15]
    assert len({e["model_version_id"] for e in eps if e["block"] == "assisted"}) == 1
    assert all(r.ok for r in replay(store.read))
    store.close()


def test_export_of_an_empty_store_writes_headers(tmp_path):
    store = Store(tmp_path / "empty.sqlite")
    export_store(store.read, tmp_path / "out")
    header = (tmp_path / "out" / "steps.csv").read_text().splitlines()
    assert header == [
        "episode_id,pid,t,ambient,ambient_name,shown,shown_name,action,reward,measures,frame_sent,frame_sent_iso,"
        "action_at,action_at_iso,lag_steps,logged,logged_iso,frame,encode_ms,frame_bytes,key_events,"
        "stale_presses,wait_ms,paused_s"
    ]
    manifest = json.loads((tmp_path / "out" / "manifest.json").read_text())
    assert manifest["rows"]["steps"] == 0 and manifest["schema_version"] == SCHEMA_VERSION
    store.close()


def test_a_failed_fit_is_tried_again_not_cached(tmp_path, monkeypatch):
    """The first fit raises; the participant's wait for the model tries again and the run
    goes on with a stored version (a failed fit is never served from the cache)."""
    from domains.gridnav.user_model import GridNavFamily

    real, calls = GridNavFamily.fit, []

    def flaky(self, demos, options, seed, progress=None):
        calls.append(len(demos))
        if len(calls) == 1:
            raise RuntimeError("out of memory (simulated)")
        return real(self, demos, options, seed, progress)

    monkeypatch.setattr(GridNavFamily, "fit", flaky)
    summary = simulate_study(SMALL, 1, tmp_path / "f.sqlite", progress=False)
    assert summary["episodes"].get("aborted", 0) == 0 and len(calls) >= 2
    store = Store(tmp_path / "f.sqlite")
    try:
        versions = store.read.query("SELECT id FROM model_versions")
        ase = [e for e in store.read.episodes(status="finished") if e["condition"] == "ase"]
        assert versions and ase and all(e["model_version_id"] == versions[0]["id"] for e in ase)
    finally:
        store.close()
