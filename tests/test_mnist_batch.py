"""Simulated MNIST participants stepped together (`sessions.run.batch`, `MNISTPlugin.run_batch`)
write the store that running them one by one writes, row for row and bit for bit, and it
replays.

Bit for bit, measures included: each job keeps its own axis in every matrix product, so
BLAS makes the same product it makes one at a time (`domains.mnist.batch`); nothing is
compared with a tolerance. The cases cover the three conditions of the simulation, the
interleaved live protocol, a sampling user that also says "not sure", and Q4 (f_theta
fitted between blocks from pooled data, its two readouts, naive ASE and the Q4 user).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from store_comparison import assert_same_store, run

from domains.mnist import batch
from domains.mnist.testing import tiny_weights
from sessions.protocol import read_protocol_text, shipped_protocol, validate_protocol
from sessions.run.replay import replay
from sessions.store import Reader


@pytest.fixture(scope="module")
def weights(tmp_path_factory):
    return tiny_weights(tmp_path_factory.mktemp("mnist_batch"), micro=True)


def _protocol(name: str, weights: str, edit=None):
    path = shipped_protocol(name)
    data = yaml.safe_load(read_protocol_text(path))
    data["options"]["weights"] = weights
    if edit:
        edit(data)
    return validate_protocol(data, path), yaml.safe_dump(data, sort_keys=False)


def _episodes(n: int):
    def edit(data):
        for block in data["blocks"]:
            block["episodes"] = n * len(block["conditions"])

    return edit


def _sampling(data):
    _episodes(3)(data)
    data["simulated_user"]["options"] = {"temperature": 0.5, "not_sure_below": 0.6}


def _q4(data):
    data["options"]["fit"]["iterations"] = 20
    data["blocks"][0]["episodes"] = 4
    data["blocks"][1]["episodes"] = 2
    data["blocks"].append({**data["blocks"][1], "name": "hidden", "options": {"readout": "hidden"}})
    data["blocks"][-1]["retrain"] = {**data["blocks"][1]["retrain"], "data_blocks": ["baseline", "assisted"]}


CASES = {
    "the simulation's three conditions": ("mnist_sim", _episodes(4), 2),
    "the live protocol, interleaved": ("mnist", _episodes(2), 2),
    "a sampling user, not sure": ("mnist_sim", _sampling, 2),
    "Q4: fits between blocks, both readouts": ("mnist_q4", _q4, 3),
}


@pytest.mark.parametrize("case", CASES)
def test_batched_participants_write_the_store_one_by_one_writes(case, weights):
    name, edit, n = CASES[case]
    protocol, text = _protocol(name, weights, edit)
    many, counts_many = run(protocol, text, True, n)
    one, counts_one = run(protocol, text, False, n)
    assert counts_one == counts_many
    b = assert_same_store(one, many, protocol.name, n)
    assert all(len(steps) == 28 for p in b.values() for _, _, steps in p[2].values())
    if case == "a sampling user, not sure":  # the case exercises what it names
        actions = [s["action"] for p in b.values() for _, _, steps in p[2].values() for s in steps]
        assert "10" in actions and len(set(actions)) > 3


def test_a_batched_store_replays_exactly(tmp_path: Path, weights):
    protocol, text = _protocol("mnist_sim", weights, _episodes(3))
    store, _ = run(protocol, text, True, 2, db=tmp_path / "batched.sqlite")
    store.close()
    results = replay(Reader.open(tmp_path / "batched.sqlite"))
    assert len(results) == 2 * 9 and all(r.ok for r in results)


def test_row_products_are_exact_only_when_they_can_be():
    """`_exact_inputs` admits float32 weights whose every subset sum is exact in float64, and
    refuses float64 weights and weights spanning more than 53 bits."""
    rng = np.random.default_rng(0)
    w = rng.normal(size=(56, 128)).astype(np.float32).astype(np.float64)
    assert batch._exact_inputs(w)
    x = (rng.random((500, 56)) < 0.4).astype(np.float64)
    assert np.array_equal(x @ w, np.stack([x[i : i + 1] @ w for i in range(len(x))])[:, 0])
    assert not batch._exact_inputs(rng.normal(size=(56, 128)))
    tiny = w.copy()
    tiny[0, 0] = np.float32(1e-30)
    assert not batch._exact_inputs(tiny)


def test_ties_are_broken_by_each_episode_generator(weights):
    """A user model that cannot tell rows apart (all weights 0) ties every candidate at every
    step; each batched episode breaks them with its own generator, as it does alone, also
    where episodes on the same digit searched as one until the tie parted them."""
    import torch

    from assistant.latent import NumpyLSTM
    from assistant.loop import run_episode
    from domains.base import AssistantContext, EpisodeJob
    from domains.registry import get_plugin

    plugin = get_plugin("mnist")
    options = plugin.options({"weights": weights})
    lstm = torch.nn.LSTM(56, 8)
    for p in lstm.parameters():
        torch.nn.init.zeros_(p)
    model = NumpyLSTM(lstm)
    user = plugin.simulated_users()["bandwidth"]
    jobs = [
        EpisodeJob("ase", options, {"env": s % 2, "assistant": 100 + s, "user": 200 + s}, None, user, user.Options(temperature=1.0), model)
        for s in range(5)
    ]
    encode = plugin.codec.encode
    shown_orders = set()
    for job, result in zip(jobs, plugin.run_batch(jobs)):
        assistant = plugin.conditions()["ase"].make(AssistantContext(options, np.random.default_rng(job.seeds["assistant"]), model))
        alone = run_episode(
            plugin.make_env(options),
            assistant,
            user.make(options, job.user_options, np.random.default_rng(job.seeds["user"])),
            seed=job.seeds["env"],
            measure=plugin.measures,
        )
        steps = result.episode.steps
        assert [encode(s.shown) for s in alone.steps] == [encode(s.shown) for s in steps]
        assert [encode(s.ambient) for s in alone.steps] == [encode(s.ambient) for s in steps]
        assert [(s.t, s.action, s.reward, s.measures) for s in alone.steps] == [(s.t, s.action, s.reward, s.measures) for s in steps]
        shown_orders.add(tuple(s.shown[0] for s in steps))
    assert len(shown_orders) == len(jobs)  # the ties were broken at random, differently per episode


def test_jobs_it_cannot_step_go_one_at_a_time(weights):
    """A simulated user the domain does not ship (or a condition it has not) is not batched:
    ``run_batch`` says so (None) and `sessions.run.batch` runs the wave through the step loop."""
    from domains.base import EpisodeJob, SimulatedUser
    from domains.registry import get_plugin

    plugin = get_plugin("mnist")
    options = plugin.options({"weights": weights})
    shipped = plugin.simulated_users()["bandwidth"]
    own = SimulatedUser(shipped.Options, shipped.make, "the bandwidth user, declared elsewhere")
    seeds = {"env": 1, "assistant": 2, "user": 3}
    job = EpisodeJob("random", options, seeds, None, shipped, shipped.Options())
    assert batch.supports([job]) and plugin.run_batch([job]) is not None
    assert plugin.run_batch([job, EpisodeJob("random", options, seeds, None, own, shipped.Options())]) is None
    assert plugin.run_batch([EpisodeJob("oracle", options, seeds, None, shipped, shipped.Options())]) is None
