"""Export of a simulated study: every row carries the participant's id, and the tidy files
load in pandas with one row per episode (measures numeric) and one per questionnaire item."""

from __future__ import annotations

import math
from pathlib import Path

import pandas as pd
import pytest

from sessions.analysis.study import StudyAnalysis
from sessions.run.simulate import simulate_study
from sessions.store import Reader
from sessions.store.export import export_store

SMALL = Path(__file__).resolve().parent / "data" / "gridnav_small.yaml"


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    folder = tmp_path_factory.mktemp("tidy")
    db = folder / "dry.sqlite"
    simulate_study(SMALL, 2, db, progress=False)
    with Reader.open(db) as store:
        export_store(store, folder / "out")
    return db, folder / "out"


def test_every_exported_row_names_its_participant_by_pid(exported):
    db, out = exported
    with Reader.open(db) as store:
        pids = {p["id"]: p["pid"] for p in store.query("SELECT id, pid FROM participants")}
        episode_pid = {e["id"]: pids[e["participant_id"]] for e in store.query("SELECT id, participant_id FROM episodes")}
    assert sorted(pids.values()) == ["sim-000", "sim-001"]
    episodes = pd.read_csv(out / "episodes.csv")
    assert list(episodes.columns[:3]) == ["id", "participant_id", "pid"]  # added beside, nothing removed
    assert (episodes["pid"] == episodes["participant_id"].map(pids)).all()
    steps = pd.read_csv(out / "steps.csv")
    assert list(steps.columns[:3]) == ["episode_id", "pid", "t"]
    assert (steps["pid"] == steps["episode_id"].map(episode_pid)).all()
    answers = pd.read_csv(out / "questionnaire_answers.csv")
    assert len(answers) and (answers["pid"] == answers["participant_id"].map(pids)).all()
    assert "pid" in pd.read_csv(out / "participant_events.csv").columns


def test_the_tidy_episodes_file_has_one_row_per_episode_with_numeric_measures(exported):
    db, out = exported
    tidy = pd.read_csv(out / "tidy_episodes.csv")
    with Reader.open(db) as store:
        (n,) = store.query("SELECT COUNT(*) AS n FROM episodes")[0].values()
    assert len(tidy) == n == 2 * (1 + 4 + 2) and tidy["episode_id"].is_unique
    assert set(tidy["pid"]) == {"sim-000", "sim-001"}
    assert tidy.groupby("pid")["trial_index"].apply(list).map(lambda t: t == list(range(7))).all()
    assert set(tidy["condition"]) == {"unassisted", "naive_ase", "ase"} and tidy["condition_label"].notna().all()
    assert tidy["practice"].tolist().count(1) == 2 and set(tidy["block"]) == {"practice", "baseline", "assisted"}
    measures = [c for c in tidy.columns if c.startswith("measure_")]
    assert "measure_time_to_goal" in measures
    for m in measures:
        assert pd.api.types.is_numeric_dtype(tidy[m]), m
    assert not any(isinstance(v, str) and v.startswith(("{", "[")) for v in tidy.to_numpy().ravel())  # no JSON in cells
    # the measures are what analyze computes from the same episodes
    analysis = StudyAnalysis.open(db)
    for e in analysis.episodes():
        got = tidy.loc[tidy["episode_id"] == e.id, "measure_time_to_goal"].item()
        want = e.measures["time_to_goal"]
        assert (math.isnan(got) and not math.isfinite(want)) or got == pytest.approx(want)


def test_the_tidy_answers_file_has_one_row_per_item_joinable_to_episodes(exported):
    _, out = exported
    answers = pd.read_csv(out / "tidy_answers.csv")
    # per participant: baseline asks 2 items about each of its 2 conditions, assisted 1 about ase
    assert len(answers) == 2 * (2 * 2 + 1)
    assert pd.api.types.is_integer_dtype(answers["answer"]) and answers["answer"].between(1, 7).all()
    episodes = pd.read_csv(out / "tidy_episodes.csv")
    joined = answers.merge(episodes[["pid", "block", "condition"]].drop_duplicates(), on=["pid", "block", "condition"])
    assert len(joined) == len(answers)
