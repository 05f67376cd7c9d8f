"""What the issue must show, with simulated users whose perception bias we set (statistics over seeds).

ASE is never told the bias: it starts from a model of a user who perceives what is shown
and learns theta from the unassisted and training episodes' thruster presses.
"""

import json
import math

import numpy as np
import pytest
from scipy import stats

from domains.lander.experiment import run_experiment
from domains.lander.users import OFFSET
from study_app.cli import main

SEEDS = range(5)


@pytest.fixture(scope="module")
def runs():
    return {user: [run_experiment(10, seed, user, progress=False) for seed in SEEDS] for user in ("half", "unbiased", "offset")}


def _tilts(results, cond, measure="tilt_mean"):
    return np.array([r.to_json()["conditions"][cond][measure] for r in results])


def test_half_angle_user_ase_exaggerates_and_lowers_tilt(runs):
    res = runs["half"]
    ratios = np.array([r.exaggeration for r in res])
    assert np.all(ratios > 1.3), ratios  # the user perceives half: ASE learns to show about double
    assert np.all(np.abs(ratios - 2.0) < 0.3), ratios
    una, ase = _tilts(res, "unassisted"), _tilts(res, "ase")
    test = stats.ttest_rel(ase, una, alternative="less")
    print(f"\nhalf user: mean tilt unassisted {una.mean():.4f} ± {stats.sem(una):.4f}, ASE {ase.mean():.4f} ± {stats.sem(ase):.4f}, "
          f"paired t over {len(res)} seeds p = {test.pvalue:.2g}; exaggeration {ratios.mean():.3f} ± {stats.sem(ratios):.3f}")
    assert test.pvalue < 0.01
    assert ase.mean() < 0.85 * una.mean()
    at80 = stats.ttest_rel(_tilts(res, "ase", "tilt_at_80"), _tilts(res, "unassisted", "tilt_at_80"), alternative="less")
    print(f"half user: tilt at step 80 unassisted {_tilts(res, 'unassisted', 'tilt_at_80').mean():.4f}, "
          f"ASE {_tilts(res, 'ase', 'tilt_at_80').mean():.4f}, p = {at80.pvalue:.2g}")
    assert at80.pvalue < 0.05


def test_unbiased_user_ase_changes_nothing(runs):
    res = runs["unbiased"]
    ratios = np.array([r.exaggeration for r in res])
    print(f"\nunbiased user: exaggeration {ratios.mean():.3f} ± {stats.sem(ratios):.3f}, theta1 "
          f"{np.mean([r.theta_hat[1] for r in res]):.4f} (identity {2 / math.pi:.4f})")
    assert np.all(np.abs(ratios - 1.0) < 0.1), ratios
    assert all(abs(r.shown_at_level) < 0.01 for r in res)
    una, ase = _tilts(res, "unassisted"), _tilts(res, "ase")
    print(f"unbiased user: mean tilt unassisted {una.mean():.4f}, ASE {ase.mean():.4f}, "
          f"paired t p = {stats.ttest_rel(ase, una).pvalue:.2g}")
    assert abs(ase.mean() - una.mean()) < 0.15 * una.mean()


def test_offset_user_ase_learns_the_offset_and_lowers_tilt(runs):
    res = runs["offset"]
    level = np.array([r.shown_at_level for r in res])
    assert np.all(np.abs(level + OFFSET) < 0.03), level  # shows the angle the user perceives as level
    perceived_at_zero = np.array([-math.pi + 2 * math.pi / (1 + math.exp(-r.theta_hat[0])) for r in res])
    assert np.all(np.abs(perceived_at_zero - OFFSET) < 0.03), perceived_at_zero
    una, ase = _tilts(res, "unassisted"), _tilts(res, "ase")
    test = stats.ttest_rel(ase, una, alternative="less")
    print(f"\noffset user: shown when level {level.mean():+.4f}; mean tilt unassisted {una.mean():.4f}, ASE {ase.mean():.4f}, p = {test.pvalue:.2g}")
    assert test.pvalue < 0.01


def test_ase_starts_from_a_user_who_perceives_what_is_shown(runs):
    for results in runs.values():
        for r in results:
            assert len(r.theta_history) == 6  # fitted once on the unassisted episodes, then after each of 5 training episodes
    first = runs["half"][0].theta_history[0]
    assert first[1] < 0.45  # already learned from the unassisted episodes alone (identity: 0.64)


def test_cli_json(capsys):
    assert main(["simulate", "lander", "--episodes", "2", "--seed", "3", "--user", "unbiased", "--train-episodes", "1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out["conditions"]) == {"unassisted", "ase"}
    for cond in out["conditions"].values():
        assert {"tilt_mean", "tilt_at_80", "landed", "tilt_mean_se", "tilt_at_80_se", "landed_se"} <= set(cond)
    assert len(out["theta_hat"]) == 2 and isinstance(out["exaggeration"], float)
    assert main(["simulate", "lander", "--episodes", "1", "--seed", "0", "--train-episodes", "0", "--json"]) == 0
    one = json.loads(capsys.readouterr().out, parse_constant=lambda c: pytest.fail(f"{c} is not JSON"))
    assert one["conditions"]["ase"]["tilt_mean_se"] is None and one["tilt_mean_paired_p"] is None
    assert main(["simulate", "lander", "--episodes", "1", "--seed", "0", "--train-episodes", "0"]) == 0
    text = capsys.readouterr().out
    assert "theta_hat" in text and "exaggeration" in text and "unassisted" in text
    assert main(["simulate", "lander", "--episodes", "0"]) == 2
