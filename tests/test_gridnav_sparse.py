"""Effects that need the learned model (issue 15): on the paper's layout every cell has a
unique known landmark, so ASE with any theta < 1 shows the same thing and the fit changes
nothing; on ``layout: sparse`` some cells have none, and only an assistant that learned
theta ~ 0 knows to report set (b) there rather than set (a).

The ablation is ``ase_fixed`` (theta held at 0.5, never fitted) on the same tasks as ASE
(``simulate gridnav --fixed-theta 0.5``). Also here: episodes end at the goal (the
default), so post-goal steps never reach the store, the fit or replay.
"""

import json

import numpy as np
import pytest
from scipy import stats

from domains.gridnav.world import AMBIGUOUS, KNOWN, SPARSE_COPIES, SPARSE_KNOWN, UNKNOWN, GridWorld
from sessions.run.simulate import run_simulation

SEEDS = range(6)


def simulate(seed, *extra, episodes=10):
    return run_simulation("gridnav", ["--episodes", str(episodes), "--seed", str(seed), "--fixed-theta", "0.5", *extra])


def per_seed(runs, condition, measure="time_to_goal"):
    return np.array([r["conditions"][condition][measure] for r in runs])


def test_sparse_layout_leaves_cells_without_a_known_landmark():
    paper, sparse = GridWorld(), GridWorld(layout="sparse")
    assert len(paper.known_landmarks) == 25 and len(sparse.known_landmarks) == SPARSE_KNOWN
    assert GridWorld(layout="sparse", layout_seed=1).known_landmarks != sparse.known_landmarks
    for j in range(25):
        assert len(set(sparse.known_cells(sparse.obs_index(AMBIGUOUS, j)))) == SPARSE_COPIES
        assert sparse.known_cells(sparse.obs_index(KNOWN, j)) == ([j] if j in sparse.known_landmarks else [])
    # facing a cell without a landmark, the choice is set (a)'s object or set (b)'s
    s = next(s for s in range(sparse.n_states) if sparse.front_cell(s) is not None and sparse.front_cell(s) not in sparse.known_landmarks)
    sets = {sparse.obs_set(o) for o in sparse.visible(s)}
    assert sets == {UNKNOWN, AMBIGUOUS}
    assert paper.extra_cells == GridWorld(layout="paper").extra_cells  # the paper layout is as it was
    with pytest.raises(ValueError):
        GridWorld(layout="maze")


@pytest.fixture(scope="module")
def sparse_runs():
    return [simulate(seed, "--layout", "sparse") for seed in SEEDS]


def test_fitted_ase_beats_ase_with_theta_fixed_on_the_sparse_layout(sparse_runs):
    """Time to goal over 6 seeds (10 paired tasks each): the learned theta is what helps."""
    ase, fixed = per_seed(sparse_runs, "ase"), per_seed(sparse_runs, "ase_fixed")
    p = stats.ttest_rel(ase, fixed, alternative="less").pvalue
    print(f"\nsparse layout: time to goal ASE {ase.mean():.2f}, theta fixed at 0.5 {fixed.mean():.2f}, paired p = {p:.2g}")
    assert ase.mean() < fixed.mean() and p < 0.05, (ase, fixed, p)
    assert all(r["theta_hat"] < 0.1 for r in sparse_runs)
    shown = lambda c: np.array([r["conditions"][c]["shown_set_fraction"] for r in sparse_runs]).mean(0)  # noqa: E731
    assert shown("ase")[UNKNOWN] < 0.02 and shown("ase_fixed")[UNKNOWN] > 0.2  # theta = 0.5 still reports set (a)
    assert all("ase_vs_fixed" in r["comparisons"] for r in sparse_runs)


def test_on_the_paper_layout_theta_fixed_shows_the_same_kind_of_report():
    """The issue's finding, kept as a fact: on the paper's layout a fixed theta of 0.5 also
    reports set (c) (there is one in every cell), so there the fit cannot matter."""
    runs = [simulate(seed, episodes=5) for seed in range(3)]
    for c in ("ase", "ase_fixed"):
        frac = np.array([r["conditions"][c]["shown_set_fraction"] for r in runs]).mean(0)
        assert frac[UNKNOWN] < 0.02 and frac[KNOWN] > 0.85, (c, frac)


def test_episodes_end_at_the_goal_and_post_goal_steps_stay_out_of_store_fit_and_replay(tmp_path):
    from domains.gridnav.plugin import PLUGIN
    from sessions.analysis.study import StudyAnalysis
    from sessions.run.replay import replay
    from sessions.store import Store

    db = tmp_path / "g.sqlite"
    out = run_simulation("gridnav", ["--episodes", "4", "--seed", "3", "--layout", "sparse", "--fixed-theta", "0.5", "--db", str(db)])
    json.dumps(out, allow_nan=False)
    store = Store(db)
    try:
        analysis = StudyAnalysis(store.read)
        eps = analysis.episodes()
        assert len(eps) == 4 * 4
        for ep in eps:
            hits = [m["at_goal"] for m in ep.steps()]
            assert (not any(hits[:-1])) and (hits[-1] or len(hits) == 25)  # stops on arrival, never after
            assert ep.measures["time_to_goal"] == len(hits)
        assert any(len(ep.steps()) < 25 for ep in eps)
        (version,) = [v for v in analysis.model_versions() if v["trained_on"]]
        baseline = [ep.id for ep in analysis.episodes(block="baseline")]
        assert sorted(version["trained_on"]) == sorted(baseline)
        assert all(r.ok for r in replay(store.read))
    finally:
        store.close()
    # the option is the domain's: off, every episode runs its 25 steps
    env = PLUGIN.make_env(PLUGIN.options({"end_at_goal": False}))
    assert not env.end_at_goal and PLUGIN.make_env(PLUGIN.options({})).end_at_goal
    long = run_simulation("gridnav", ["--episodes", "2", "--seed", "3", "--no-end-at-goal"])
    assert long["conditions"]["ase"]["success"] >= 0
