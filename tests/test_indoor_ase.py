"""The paper's Q3 on the generated floor, through the one pipeline (`ase-study simulate
indoor`): ASE makes the bandwidth-limited user's belief in the true pose more accurate,
and gets them to the goal, against unassisted and random; with controls.

Fast by default: three seeds of 8 episodes per condition. The paper's size (100 episodes
x 3 seeds) is marked slow: ``pytest -m slow tests/test_indoor_ase.py``.
"""

import numpy as np
import pytest

from sessions.run.simulate import run_simulation

SEEDS = (0, 1, 2)


def simulate(seed, episodes, *extra):
    return run_simulation("indoor", ["--episodes", str(episodes), "--seed", str(seed), *extra])


@pytest.fixture(scope="module")
def runs():
    return [simulate(seed, 8) for seed in SEEDS]


def means(runs, condition, measure):
    return np.array([r["conditions"][condition][measure] for r in runs])


def test_report_names_the_floor(runs):
    r = runs[0]
    assert r["states"] == 1640 and r["objects"] == 34 and r["obs_every"] == 1
    assert set(r["conditions"]) == {"unassisted", "random", "naive_ase", "ase"}
    for row in r["conditions"].values():
        assert row["n"] == 8 and all(f"{m}_se" in row for m in ("success", "distance", "time_to_goal", "belief_true"))


def test_belief_in_the_true_pose_ase_above_unassisted_above_random(runs):
    ase, una, rnd = (means(runs, c, "belief_true") for c in ("ase", "unassisted", "random"))
    assert (ase > una).all() and (una > rnd).all(), (ase, una, rnd)
    assert rnd.mean() < -15  # random reports drive the belief in the truth to the floor


def test_success_ase_above_unassisted_above_random(runs):
    ase, una, rnd = (means(runs, c, "success") for c in ("ase", "unassisted", "random"))
    assert ase.mean() >= 0.9 and ase.mean() > una.mean() > rnd.mean(), (ase, una, rnd)
    assert means(runs, "ase", "time_to_goal").mean() < means(runs, "unassisted", "time_to_goal").mean()


def test_ase_names_landmarks_within_the_bandwidth(runs):
    for r in runs:
        ase, una = r["conditions"]["ase"]["shown"], r["conditions"]["unassisted"]["shown"]
        assert ase["several"] == 0 and una["several"] == 0
        assert una["structure"] > 0.7 and ase["object"] > 0.5  # walls and floors vs things in the rooms


def test_negative_control_ase_that_ignores_the_bandwidth_limit_loses_its_advantage(runs):
    """naive ASE assumes the user takes in everything: it shows the whole visible set, which
    the bandwidth-limited user ignores, and does worse than passing on the ambient report."""
    naive, una = means(runs, "naive_ase", "belief_true"), means(runs, "unassisted", "belief_true")
    assert (naive < una).all(), (naive, una)
    assert means(runs, "naive_ase", "success").mean() < means(runs, "unassisted", "success").mean()
    assert all(r["conditions"]["naive_ase"]["shown"]["several"] > 0.5 for r in runs)


def test_control_a_user_without_the_limit_is_served_by_naive_ase():
    """With a user who does take in the whole set (theta = 1), naive ASE is the right model
    and does as well as ASE does for the bandwidth-limited user."""
    r = simulate(3, 4, "--user-theta", "1")
    c = r["conditions"]
    assert c["naive_ase"]["belief_true"] > c["unassisted"]["belief_true"]
    assert c["naive_ase"]["success"] >= 0.75 and c["naive_ase"]["shown"]["several"] > 0.5


def test_algorithm_1_fits_the_bandwidth_limit_from_naive_ase_episodes():
    r = simulate(4, 4, "--user-model", "fit")
    assert r["user_model"] == "fit" and r["theta_hat"] < 0.01, r["theta_hat"]
    assert r["conditions"]["ase"]["shown"]["several"] < 0.05
    assert r["conditions"]["ase"]["belief_true"] > r["conditions"]["unassisted"]["belief_true"]


@pytest.mark.slow
def test_q3_table_at_the_papers_size():
    """100 episodes per condition x 3 seeds: ASE's success >= 0.95 and above unassisted,
    unassisted above random; belief in the true pose in the same order (every seed)."""
    from domains.registry import get_plugin
    from sessions.analysis.simulation_report import format_simulation

    fmt = lambda r: format_simulation(get_plugin("indoor"), r)  # noqa: E731
    big = [simulate(seed, 100) for seed in SEEDS]
    for r in big:
        print(fmt(r))
    for r in big:
        c = r["conditions"]
        assert c["ase"]["success"] >= 0.95 and c["ase"]["success"] > c["unassisted"]["success"] > c["random"]["success"]
        assert c["ase"]["belief_true"] > c["unassisted"]["belief_true"] > c["random"]["belief_true"]
