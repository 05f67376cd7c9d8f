"""The tabular kind's batched stepper (`domains.kinds.tabular_batch`) writes the store that
running the participants one by one writes, row for row, and it replays exactly.

Indoor (the sparse backend) and the FrozenLake example (the dense one, a third-party
domain that gets the stepper from the kind). Every decision is compared exactly:
observations shown, actions, rewards, answers, fitted theta. The measures are compared
with the same 1e-12 that `tests/test_batched_simulation.py` allows gridnav, though here
the arrays are the ones a single episode makes, row by row, and they agree bit for bit.
"""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from store_comparison import assert_same_store, run, step_count
from test_batched_simulation import _protocol
from test_example_frozenlake import STUDY, fog  # noqa: F401  (fog: the example's plugin, a fixture)

from sessions.protocol import read_protocol_text, shipped_protocol, validate_protocol
from sessions.run.replay import replay
from sessions.store import Reader


def _small_indoor(episodes: int = 2, fit: bool = False, **changes):
    """indoor_sim with ``episodes`` per block (each block plays the same tasks); ``fit``:
    theta fitted on the naive-ASE block before the ASE block."""
    blocks = yaml.safe_load(read_protocol_text(shipped_protocol("indoor_sim")))["blocks"]
    for block in blocks:
        block["episodes"] = episodes
        if fit and block["name"] == "ase":
            block["retrain"] = {"data_blocks": ["naive_ase"], "before_block": True}
    return _protocol("indoor_sim", blocks=blocks, **changes)


INDOOR = {
    # the shipped study (ASE knows b_H): unassisted, indoor's own random, naive ASE, ASE
    "shipped": {},
    # theta fitted on the naive-ASE block before the ASE block; a user who forgets and lapses
    "fit, lapses": {
        "options": {"dyn_smoothing": 0.2, "obs_every": 1, "user_model": "fit"},
        "simulated_user": {"name": "bandwidth", "options": {"theta": 0.0, "lapse": 0.2, "dyn_smoothing": 0.1}},
    },
    # a report every third step, a user who takes in some of a set, the uniform ambient report
    "sparse reports, theta 0.3": {
        "options": {"obs_every": 3, "ambient": "uniform", "max_steps": 30},
        "simulated_user": {"name": "bandwidth", "options": {"theta": 0.3}},
    },
}


@pytest.mark.parametrize("case", INDOOR)
def test_batched_indoor_writes_the_store_one_by_one_writes(case):
    protocol, text = _small_indoor(fit=case == "fit, lapses", **INDOOR[case])
    one, counts_one = run(protocol, text, False, 2)
    many, counts_many = run(protocol, text, True, 2)
    assert counts_one == counts_many
    assert step_count(assert_same_store(one, many, protocol.name, 2, measures_tolerance=1e-12)) > 0


def test_a_user_the_kind_does_not_know_steps_through_its_own_act(monkeypatch):
    """A domain's own simulated user (here a subclass of the kind's) is not stepped as an
    array: its ``act`` runs row by row, beside ASE's batched rows, to the same store."""
    import dataclasses

    from domains.indoor import users
    from domains.kinds.sparse_tabular import SparseFilterUser

    class OwnUser(SparseFilterUser):
        acted = 0

        def act(self, shown):
            OwnUser.acted += 1
            return super().act(shown)

    def make(options, user, rng):
        base = users.make_map_user(options, user, rng)
        return OwnUser(base.model, base.policy_for, rng, lapse=base.lapse)

    monkeypatch.setitem(users.SIMULATED_USERS, "bandwidth", dataclasses.replace(users.SIMULATED_USERS["bandwidth"], make=make))
    protocol, text = _small_indoor(episodes=1)
    one, _ = run(protocol, text, False, 1)
    by_hand = OwnUser.acted
    many, _ = run(protocol, text, True, 1)
    assert by_hand > 0 and OwnUser.acted == 2 * by_hand  # the batched run called act() as often
    assert step_count(assert_same_store(one, many, protocol.name, 1, measures_tolerance=1e-12)) > 0


def test_a_batched_indoor_store_replays_exactly(tmp_path: Path):
    protocol, text = _small_indoor()
    store, _ = run(protocol, text, True, 2, db=tmp_path / "batched.sqlite")
    store.close()
    results = replay(Reader.open(tmp_path / "batched.sqlite"))
    assert len(results) == 2 * 4 * 2 and all(r.ok for r in results)


LAKE = {
    # the example's study: interleaved baseline, theta fitted, ASE
    "example": {},
    # users outside the family (the dense kind's): forgets and lapses; acts at temperature 2
    "forgetful, lapses": {"simulated_user": {"name": "forgetful", "options": {"theta": 0.0, "forget": 0.2, "lapse": 0.1}}},
    "temperature, slippery": {
        "simulated_user": {"name": "temperature", "options": {"theta": 0.3}},
        "options": {"map_name": "4x4", "is_slippery": True, "fog": 0.6},
    },
}


@pytest.mark.parametrize("case", LAKE)
def test_batched_frozenlake_writes_the_store_one_by_one_writes(fog, case):  # noqa: F811
    """A third-party domain of the dense kind is batched too (`TabularDomain.run_batch`)."""
    data = yaml.safe_load(STUDY.read_text())
    data.update(LAKE[case])
    text = yaml.safe_dump(data, sort_keys=False)
    protocol = validate_protocol(data, STUDY)
    one, counts_one = run(protocol, text, False, 2)
    many, counts_many = run(protocol, text, True, 2)
    assert counts_one == counts_many
    assert step_count(assert_same_store(one, many, protocol.name, 2, measures_tolerance=1e-12)) > 0
