"""ASE with simulated users whose bias we set: does it learn theta and help them?

Five seeds of the study's design (5 unassisted and 5 naive-ASE episodes, theta fitted
on those 10 pooled episodes, then 5 ASE episodes), with a user who knows nothing of set (a).
"""

import numpy as np
import pytest
from scipy import stats

from assistant.loop import run_episode
from domains.gridnav.env import GridNavEnv
from domains.gridnav.experiment import run_experiment
from domains.gridnav.models import GridNavModels
from domains.gridnav.world import KNOWN, UNKNOWN

SEEDS = range(5)


@pytest.fixture(scope="module")
def models():
    return GridNavModels()


@pytest.fixture(scope="module")
def blind_user_runs(models):
    return [run_experiment(5, seed, user_theta=0.0, progress=False, models=models) for seed in SEEDS]


def times(runs, condition):
    return np.concatenate([[e["time_to_goal"] for e in r.episodes[condition]] for r in runs])


def test_theta_hat_recovers_unknown_objects(blind_user_runs):
    thetas = [r.theta_hat for r in blind_user_runs]
    assert all(t < 0.1 for t in thetas), thetas


@pytest.mark.parametrize("baseline", ["unassisted", "naive_ase"])
def test_ase_reaches_the_goal_faster(blind_user_runs, baseline):
    ase, base = times(blind_user_runs, "ase"), times(blind_user_runs, baseline)
    assert ase.mean() < base.mean()
    p = stats.mannwhitneyu(ase, base, alternative="less").pvalue
    assert p < 0.05, (ase.mean(), base.mean(), p)


def test_ase_reports_unique_known_objects(blind_user_runs):
    ase_sets = np.concatenate([r.shown_sets["ase"] for r in blind_user_runs])
    naive_sets = np.concatenate([r.shown_sets["naive_ase"] for r in blind_user_runs])
    assert np.mean(ase_sets == KNOWN) > 0.85
    assert np.mean(ase_sets == UNKNOWN) < 0.02
    # the naive assistant, believing the user knows set (a), shows it often
    assert np.mean(naive_sets == UNKNOWN) > 0.25


def test_user_belief_in_true_state_is_higher_with_ase(blind_user_runs):
    belief = {c: np.concatenate([[e["belief_true"] for e in r.episodes[c]] for r in blind_user_runs]) for c in ("ase", "unassisted")}
    assert stats.mannwhitneyu(belief["ase"], belief["unassisted"], alternative="greater").pvalue < 0.05


def fitted_theta(models, true_theta, seed, episodes=10):
    env = GridNavEnv(world=models.world)
    rng = np.random.default_rng(seed)
    user = models.simulated_user(true_theta, np.random.default_rng(seed + 1000))
    ase = models.make_assistant("ase", rng)
    for cond in ("unassisted", "naive_ase"):
        helper = models.make_assistant(cond, rng)
        for i in range(episodes):
            ep = run_episode(env, helper, user, seed=seed * 100 + i)
            ase.record(ep.shown, ep.actions, user.answer_task())
    return ase.refit().params["theta"]


def test_fitted_theta_tracks_partial_knowledge(models):
    """A user who knows some of set (a): the estimate follows the true value."""
    est = {t: [fitted_theta(models, t, s) for s in range(4)] for t in (0.3, 0.8)}
    means = {t: float(np.mean(v)) for t, v in est.items()}
    assert means[0.3] < means[0.8], est
    for t, m in means.items():
        assert abs(m - t) < 0.2, est
