"""MNIST with a simulated user outside the assistant's model (issue 15).

The paper's Q1 user is the assistant's own encoder f fed one row per step, so Q1 measured
with it is circular. ``independent`` is a labeller trained apart (its own seed, an LSTM(64)
with an MLP head, its own data stream), outside Q1's model (it is not f) and outside Q4's
family (f_theta is an LSTM(32) with a linear head). Tests use its ``tiny`` preset and the
tiny assistant networks, trained in seconds into a temporary cache.
"""

import numpy as np
import pydantic
import pytest
from scipy import stats

from domains.mnist.data import all_rows, load_digits
from domains.mnist.testing import tiny_weights
from domains.registry import get_plugin
from sessions.run.simulate import run_simulation

PLUGIN = get_plugin("mnist")
SEEDS = (0, 1, 2)


@pytest.fixture(scope="module")
def weights(tmp_path_factory):
    return tiny_weights(tmp_path_factory.mktemp("mnist_weights"))


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return str(tmp_path_factory.mktemp("mnist_cache"))


def test_the_independent_user_is_trained_apart_cached_and_answers_differently(weights, cache):
    from domains.mnist.networks import IndependentConfig, independent_cache_path, independent_user_for

    user = independent_user_for("tiny", cache)
    assert user.net.rnn.hidden_size == 64 and len(user.net.head) == 3  # not f, not f_theta's LSTM(32) + linear head
    assert independent_user_for("tiny", cache) is user
    assert independent_cache_path(load_digits(), IndependentConfig.preset("tiny"), cache).is_file()
    assert (
        IndependentConfig.preset("full").seed != 0
        and IndependentConfig.preset("full").iterations > IndependentConfig.preset("tiny").iterations
    )
    options = PLUGIN.options({"weights": weights, "cache_dir": cache})
    users = PLUGIN.simulated_users()
    ind = users["independent"].make(options, users["independent"].Options(preset="tiny"), None)
    bw = users["bandwidth"].make(options, users["bandwidth"].Options(), None)
    digits = load_digits()
    differ = 0
    for image in digits.test_images[:20]:
        ind.reset(None), bw.reset(None)
        rows = all_rows(image)[[14, 10, 18, 6]]  # a partial image, middle rows first
        differ += sum(ind.act(r) != bw.act(r) for r in rows)
    assert differ > 5
    with pytest.raises(pydantic.ValidationError, match="weights"):
        users["independent"].Options(weights="x.pt")  # it has networks of its own


def test_q1_with_an_independent_user_ase_still_beats_random_and_unassisted(weights, cache):
    results = [
        run_simulation(
            "mnist",
            [
                "--episodes",
                "100",
                "--seed",
                str(s),
                "--weights",
                weights,
                "--cache-dir",
                cache,
                "--user",
                "independent",
                "--user-preset",
                "tiny",
            ],
        )
        for s in SEEDS
    ]
    diffs = {"random": [], "unassisted": []}
    for r in results:
        assert r["user"] == "independent" and r["design"] == "q1"
        for base in diffs:
            diffs[base].append(r["comparisons"][f"ase_vs_{base}"]["diff"])
        assert r["comparisons"]["ase_vs_unassisted"]["p"] < 1e-6
    print(f"\nindependent user, Q1: ASE - random {np.round(diffs['random'], 3)}, ASE - unassisted {np.round(diffs['unassisted'], 3)}")
    for base, d in diffs.items():
        assert all(x > 0 for x in d) and stats.ttest_1samp(d, 0.0, alternative="greater").pvalue < 0.05, (base, d)


def test_flags_pick_the_design_and_refuse_a_preset_for_another_user(weights, cache):
    import copy
    from pathlib import Path

    import yaml

    data = yaml.safe_load((Path(__file__).resolve().parents[1] / "protocols" / "mnist_sim.yaml").read_text())
    from sessions.run.simulate import configure_simulation, simulation_parser, simulation_values

    def configure(data, argv):
        return configure_simulation(PLUGIN, data, simulation_values(PLUGIN, simulation_parser(PLUGIN).parse_args(argv)))

    got = configure(copy.deepcopy(data), ["--design", "q4", "--user", "independent", "--user-preset", "tiny"])
    assert got["simulated_user"] == {"name": "independent", "options": {"preset": "tiny"}}
    names = [b["name"] for b in got["blocks"]]
    assert names[0] == "eval_0" and "readout_hidden" in names and names[-1] == "final"
    assert got["options"]["user_model"] == "rnn"
    q1 = configure(copy.deepcopy(data), ["--user", "independent"])
    assert q1["options"]["user_model"] == "encoder" and [b["name"] for b in q1["blocks"]] == ["unassisted", "random", "ase"]
    with pytest.raises(ValueError, match="--user-preset"):
        configure(copy.deepcopy(data), ["--user", "q4", "--user-preset", "tiny"])
