"""Gridnav's effects with simulated users outside ASE's model family (issue 15).

The in-family user (``bayes``) is b_theta itself. These are not: ``dynamics`` (its own
dynamics noise, 0.05, where the model assumes 0.2), ``forgetful`` (loses its belief with
probability 0.1 per step) and ``temperature`` (policy logits / 2). Each must still reach
the goal faster with ASE than unassisted (the paper's effect; 5 seeds of the study's
design, paired over seeds), and on the sparse layout the fitted theta must still beat
theta fixed at 0.5 for one of them. (ASE against naive ASE: significant over 12 seeds for
all three, README; with 5 seeds the dynamics user's p is 0.09, so it is not asserted.)
"""

import numpy as np
import pytest
from scipy import stats

from sessions.run.simulate import run_simulation


def per_seed(runs, condition):
    return np.array([r["conditions"][condition]["time_to_goal"] for r in runs])


@pytest.mark.parametrize("user", ["dynamics", "forgetful", "temperature"])
def test_ase_helps_a_user_outside_the_family(user):
    runs = [run_simulation("gridnav", ["--episodes", "5", "--seed", str(s), "--user", user]) for s in range(5)]
    assert all(r["user"] == user for r in runs)
    ase = per_seed(runs, "ase")
    una, naive = per_seed(runs, "unassisted"), per_seed(runs, "naive_ase")
    p = stats.ttest_rel(ase, una, alternative="less").pvalue
    print(f"\n{user}: time to goal ASE {ase.mean():.2f}, unassisted {una.mean():.2f} (paired p = {p:.2g}), naive {naive.mean():.2f}")
    assert p < 0.05, (user, ase, una)
    assert ase.mean() < naive.mean()
    assert np.median([r["theta_hat"] for r in runs]) < 0.2


def test_sparse_layout_fitted_beats_fixed_for_a_forgetful_user():
    runs = [
        run_simulation(
            "gridnav", ["--episodes", "10", "--seed", str(s), "--layout", "sparse", "--user", "forgetful", "--fixed-theta", "0.5"]
        )
        for s in range(5)
    ]
    ase, fixed = per_seed(runs, "ase"), per_seed(runs, "ase_fixed")
    p = stats.ttest_rel(ase, fixed, alternative="less").pvalue
    print(f"\nsparse, forgetful user: ASE {ase.mean():.2f}, theta fixed at 0.5 {fixed.mean():.2f}, paired p = {p:.2g}")
    assert p < 0.05, (ase, fixed, p)
