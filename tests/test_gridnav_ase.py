"""ASE with simulated users whose bias we set, through the one pipeline (`ase-study
simulate gridnav`: the simulation protocol run by the session runner into a store).

Five seeds of the study's design (5 unassisted and 5 naive-ASE episodes, theta fitted on
those 10, then 5 ASE episodes on the same tasks), with a user who knows nothing of set (a);
a user who also slips (random keys, outside the model family); an ablation in which the
fit is replaced by the initial model; and partial knowledge tracked by theta_hat.
"""

import numpy as np
import pytest
from scipy import stats

from domains.base import ModelVersion
from domains.gridnav.user_model import GridNavFamily
from sessions.run.simulate import run_simulation

SEEDS = range(5)


def simulate(seed, *extra):
    return run_simulation("gridnav", ["--episodes", "5", "--seed", str(seed), *extra])


@pytest.fixture(scope="module")
def blind_user_runs():
    return [simulate(seed) for seed in SEEDS]


def seed_means(runs, condition, measure="time_to_goal"):
    return np.array([r["conditions"][condition][measure] for r in runs])


def test_theta_hat_recovers_unknown_objects(blind_user_runs):
    thetas = [r["theta_hat"] for r in blind_user_runs]
    assert all(t < 0.1 for t in thetas), thetas


@pytest.mark.parametrize("baseline", ["unassisted", "naive_ase"])
def test_ase_reaches_the_goal_faster(blind_user_runs, baseline):
    ase, base = seed_means(blind_user_runs, "ase"), seed_means(blind_user_runs, baseline)
    assert ase.mean() < base.mean()
    p = stats.ttest_rel(ase, base, alternative="less").pvalue
    assert p < 0.05, (ase, base, p)


def test_ase_reports_unique_known_objects(blind_user_runs):
    ase = np.array([r["conditions"]["ase"]["shown_set_fraction"] for r in blind_user_runs])
    naive = np.array([r["conditions"]["naive_ase"]["shown_set_fraction"] for r in blind_user_runs])
    assert ase[:, 2].mean() > 0.85 and ase[:, 0].mean() < 0.02
    assert naive[:, 0].mean() > 0.25  # believing the user knows set (a), the naive assistant shows it often


def test_user_belief_in_true_state_is_higher_with_ase(blind_user_runs):
    ase, una = seed_means(blind_user_runs, "ase", "belief_true"), seed_means(blind_user_runs, "unassisted", "belief_true")
    assert stats.ttest_rel(ase, una, alternative="greater").pvalue < 0.05, (ase, una)


def test_a_user_who_slips_is_still_helped():
    """Random keys 10% of the time: outside the family ASE fits in; theta still goes low."""
    runs = [simulate(seed, "--user-lapse", "0.1") for seed in SEEDS]
    assert np.median([r["theta_hat"] for r in runs]) < 0.2
    ase, naive = seed_means(runs, "ase"), seed_means(runs, "naive_ase")
    assert stats.ttest_rel(ase, naive, alternative="less").pvalue < 0.05, (ase, naive)


def test_ablation_without_the_fit_ase_is_naive(monkeypatch):
    """Replace the learned part (the fit) with the fixed initial model: ASE's advantage over
    naive ASE must go, which shows the gain above comes from what was learned."""
    monkeypatch.setattr(GridNavFamily, "fit", lambda self, demos, options, seed, progress=None: self.initial(options))
    runs = [simulate(seed) for seed in SEEDS]
    assert all(r["theta_hat"] == 1.0 for r in runs)
    ase, naive = seed_means(runs, "ase"), seed_means(runs, "naive_ase")
    assert stats.ttest_rel(ase, naive, alternative="less").pvalue > 0.05, (ase, naive)
    assert np.array([r["conditions"]["ase"]["shown_set_fraction"][0] for r in runs]).mean() > 0.25


def test_fitted_theta_tracks_partial_knowledge():
    """A user who knows some of set (a): the estimate follows the true value."""
    est = {t: [simulate(s, "--user-theta", str(t), "--episodes", "10")["theta_hat"] for s in range(4)] for t in (0.3, 0.8)}
    means = {t: float(np.mean(v)) for t, v in est.items()}
    assert means[0.3] < means[0.8], est
    for t, m in means.items():
        assert abs(m - t) < 0.2, est


def test_model_version_round_trip():
    family = GridNavFamily()
    from domains.gridnav.plugin import PLUGIN

    options = PLUGIN.options({})
    v = ModelVersion({"theta": 0.25})
    assert float(family.load(v, options).theta.detach()) == pytest.approx(0.25)
    assert family.initial(options).params == {"theta": 1.0}
