"""Paper Q1 on MNIST: with the bandwidth-limited user, ASE's accuracy over the first ten steps
beats unassisted (top to bottom) and random rows, over several seeds.

The fast tests use tiny models trained in a few seconds (`domains.mnist.testing`); the slow
test repeats the claim with the full, cached weights.
"""

import numpy as np
import pytest
from scipy import stats

from assistant.loop import run_episode
from domains.mnist.assist import RandomRows, make_assistant
from domains.mnist.data import decode_row
from domains.mnist.env import MNISTBandwidthEnv
from domains.mnist.experiment import run_bandwidth, summarize
from domains.mnist.testing import tiny_models
from domains.mnist.users import bandwidth_user

SEEDS = (0, 1, 2)


@pytest.fixture(scope="module")
def models():
    return tiny_models()


def _check_q1(results):
    """ASE's area over steps 1-10 is above both baselines for every seed, and significantly so
    on the pooled paired differences."""
    diffs = {"random": [], "unassisted": []}
    for r in results:
        c = r["conditions"]
        for base in diffs:
            assert c["ase"]["auc_1_10"] > c[base]["auc_1_10"], (r["seed"], base, c["ase"]["auc_1_10"], c[base]["auc_1_10"])
            assert np.isfinite(c[base]["auc_1_10_se"]) and c[base]["auc_1_10_se"] > 0
            diffs[base].append(r["comparisons"][f"ase_vs_{base}"]["diff"])
    # across seeds: the per-seed mean differences are all positive and their mean is > 0 (one-sided t)
    for base, d in diffs.items():
        t = stats.ttest_1samp(d, 0.0, alternative="greater")
        assert t.pvalue < 0.05, (base, d, t)
    return diffs


def test_ase_beats_unassisted_and_random_over_three_seeds(models):
    results = [run_bandwidth(models, 100, seed, progress=False) for seed in SEEDS]
    _check_q1(results)
    for r in results:
        assert r["comparisons"]["ase_vs_unassisted"]["p"] < 1e-6
    pooled_p = stats.combine_pvalues([r["comparisons"]["ase_vs_random"]["p"] for r in results]).pvalue
    assert pooled_p < 1e-3
    # ASE looks at the middle of the digit first; unassisted starts at the top edge
    for r in results:
        assert 9 < r["conditions"]["ase"]["mean_row_first_5"] < 19
        assert r["conditions"]["unassisted"]["mean_row_first_5"] == 2.0


def test_every_condition_shows_each_row_exactly_once_and_is_seeded(models):
    env = MNISTBandwidthEnv()
    for cond in ("unassisted", "random", "ase"):
        a = make_assistant(cond, models, np.random.default_rng(3))
        ep = run_episode(env, a, bandwidth_user(models), options={"index": 11})
        rows = [decode_row(o)[0] for o in ep.shown]
        assert sorted(rows) == list(range(28)), cond
        image = env.digits.test_images[11]
        assert all(np.array_equal(decode_row(o)[1], image[decode_row(o)[0]]) for o in ep.shown)
        if cond == "unassisted":
            assert rows == list(range(28))
    r1 = [decode_row(o)[0] for o in run_episode(env, RandomRows(np.random.default_rng(9)), bandwidth_user(models)).shown]
    r2 = [decode_row(o)[0] for o in run_episode(env, RandomRows(np.random.default_rng(9)), bandwidth_user(models)).shown]
    assert r1 == r2 and r1 != list(range(28))


def test_ase_picks_the_row_that_lands_closest_to_the_full_image_state(models):
    """The first row ASE shows minimises ||f(row) - f(all rows)|| over all 28 rows (brute force)."""
    env = MNISTBandwidthEnv()
    enc = models.np_encoder
    for index in (0, 5, 9):
        obs, info = env.reset(options={"index": index})
        a = make_assistant("ase", models, np.random.default_rng(0))
        first = decode_row(a.reset(obs, info))[0]
        rows = np.asarray([np.r_[np.eye(28)[r], info["image"][r]] for r in range(28)], dtype=float)
        target = enc.mean(enc.run(rows))[0]
        dist = [np.sum((enc.mean(enc.run(rows[r:r + 1]))[0] - target) ** 2) for r in range(28)]
        assert first == int(np.argmin(dist))


def test_summary_area_is_the_sum_of_the_first_ten_accuracies():
    rng = np.random.default_rng(0)
    acc = rng.choice([0.0, 0.1, 1.0], size=(40, 28))
    s = summarize(acc)
    assert len(s["accuracy"]) == 28 and len(s["accuracy_se"]) == 28
    assert s["auc_1_10"] == pytest.approx(sum(s["accuracy"][:10]))
    assert s["auc_1_10_se"] == pytest.approx(stats.sem(acc[:, :10].sum(1)))


@pytest.mark.slow
def test_q1_with_the_full_weights():
    from domains.mnist.models import load_or_train

    full = load_or_train()
    results = [run_bandwidth(full, 300, seed, progress=False) for seed in SEEDS]
    _check_q1(results)
    for r in results:
        assert r["comparisons"]["ase_vs_random"]["p"] < 0.01
