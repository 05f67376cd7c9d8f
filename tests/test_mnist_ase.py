"""Paper Q1 on MNIST: with the bandwidth-limited user, ASE's accuracy over the first ten steps
beats unassisted (top to bottom) and random rows, over several seeds.

The claim runs through the one pipeline (`ase-study simulate mnist`: the simulation
protocol, the session runner, the store, the analysis, the plugin's report). The fast test
uses tiny networks trained in seconds (`domains.mnist.testing`); the slow one repeats the
claim with the full, cached weights.
"""

import numpy as np
import pytest
from scipy import stats

from assistant.loop import run_episode
from domains.base import AssistantContext
from domains.mnist.conditions import RandomRows
from domains.mnist.data import decode_row
from domains.mnist.env import MNISTBandwidthEnv
from domains.mnist.testing import tiny_models, tiny_weights
from domains.registry import get_plugin
from sessions.run.simulate import run_simulation

SEEDS = (0, 1, 2)
PLUGIN = get_plugin("mnist")


@pytest.fixture(scope="module")
def weights(tmp_path_factory):
    return tiny_weights(tmp_path_factory.mktemp("mnist_weights"))


def _check_q1(results, p_random: float):
    """ASE's area over steps 1-10 is above both baselines for every seed, each seed's paired
    difference is significant, and the per-seed differences are positive across seeds."""
    diffs = {"random": [], "unassisted": []}
    for seed, r in zip(SEEDS, results):
        c = r["conditions"]
        for base in diffs:
            assert c["ase"]["auc_1_10"] > c[base]["auc_1_10"], (seed, base, c["ase"]["auc_1_10"], c[base]["auc_1_10"])
            assert c[base]["auc_1_10_se"] > 0
            comp = r["comparisons"][f"ase_vs_{base}"]
            assert comp["n"] == c["ase"]["n"] and comp["diff"] == pytest.approx(c["ase"]["auc_1_10"] - c[base]["auc_1_10"])
            diffs[base].append(comp["diff"])
        assert r["comparisons"]["ase_vs_unassisted"]["p"] < 1e-6
        assert r["comparisons"]["ase_vs_random"]["p"] < p_random, (seed, r["comparisons"]["ase_vs_random"])
    for base, d in diffs.items():
        t = stats.ttest_1samp(d, 0.0, alternative="greater")
        assert t.pvalue < 0.05, (base, d, t)
    return diffs


def test_ase_beats_unassisted_and_random_over_three_seeds(weights):
    results = [run_simulation("mnist", ["--episodes", "100", "--seed", str(s), "--weights", weights]) for s in SEEDS]
    _check_q1(results, p_random=0.01)
    for r in results:
        assert r["user"] == "bandwidth" and set(r["conditions"]) == {"unassisted", "random", "ase"}
        # ASE looks at the middle of the digit first; unassisted starts at the top edge
        assert 9 < r["conditions"]["ase"]["mean_row_first_5"] < 19
        assert r["conditions"]["unassisted"]["mean_row_first_5"] == 2.0
    # the seeds differ: different digits
    assert len({r["conditions"]["unassisted"]["auc_all"] for r in results}) > 1


def _ctx(options, seed, user_model=None):
    return AssistantContext(options, np.random.default_rng(seed), user_model)


def test_every_condition_shows_each_row_exactly_once_and_is_seeded(weights):
    options = PLUGIN.options({"weights": weights})
    env = PLUGIN.make_env(options)
    family = PLUGIN.user_model
    encoder = family.load(family.initial(options), options)
    user = PLUGIN.simulated_users()["bandwidth"]
    for name, cond in PLUGIN.conditions().items():
        runs = []
        for _ in range(2):
            a = cond.make(_ctx(options, 3, encoder if cond.learns else None))
            ep = run_episode(env, a, user.make(options, user.Options(), np.random.default_rng(0)), options={"index": 11})
            runs.append([decode_row(o)[0] for o in ep.shown])
            image = env.digits.test_images[11]
            assert all(np.array_equal(decode_row(o)[1], image[decode_row(o)[0]]) for o in ep.shown)
        rows = runs[0]
        assert sorted(rows) == list(range(28)), name
        assert runs[0] == runs[1], name  # the same assistant generator: the same rows (replay relies on it)
        assert (rows == list(range(28))) == (name == "unassisted"), name
    r1 = [decode_row(o)[0] for o in run_episode(env, RandomRows(np.random.default_rng(9)), user.make(options, user.Options(), None)).shown]
    r2 = [decode_row(o)[0] for o in run_episode(env, RandomRows(np.random.default_rng(10)), user.make(options, user.Options(), None)).shown]
    assert r1 != r2


def test_ase_picks_the_row_that_lands_closest_to_the_full_image_state(weights):
    """The first row ASE shows minimises ||f(row) - f(all rows)|| over all 28 rows (brute force);
    with the encoder family, ase and naive_ase are the same assistant."""
    options = PLUGIN.options({"weights": weights})
    env = MNISTBandwidthEnv()
    enc = tiny_models().np_encoder
    family = PLUGIN.user_model
    loaded = family.load(family.initial(options), options)
    assert family.initial(options).params == {"kind": "encoder"} and family.initial(options).artifact is None
    for index in (0, 5, 9):
        obs, info = env.reset(options={"index": index})
        a = PLUGIN.conditions()["ase"].make(_ctx(options, 0, loaded))
        naive = PLUGIN.conditions()["naive_ase"].make(_ctx(options, 0))
        first = decode_row(a.reset(obs, info))[0]
        assert decode_row(naive.reset(obs, info))[0] == first
        rows = np.asarray([np.r_[np.eye(28)[r], info["image"][r]] for r in range(28)], dtype=float)
        target = enc.mean(enc.run(rows))[0]
        dist = [np.sum((enc.mean(enc.run(rows[r : r + 1]))[0] - target) ** 2) for r in range(28)]
        assert first == int(np.argmin(dist))


def test_ase_without_a_user_model_is_refused(weights):
    with pytest.raises(ValueError, match="user model"):
        PLUGIN.conditions()["ase"].make(_ctx(PLUGIN.options({"weights": weights}), 0, None))


@pytest.mark.slow
def test_q1_with_the_full_weights():
    results = [run_simulation("mnist", ["--episodes", "300", "--seed", str(s)]) for s in SEEDS]
    _check_q1(results, p_random=1e-4)
