"""Simulated lander participants stepped together (`sessions.run.batch`, `LanderPlugin.run_batch`)
write the store that running them one by one writes, row for row, and it replays.

Bit for bit, with no tolerance: each env is the same Box2D world stepped with the same
actions, every draw comes from the episode's own generators in the same order, and the
arithmetic around them (ASE's inverse of the perception model, the needle's dead zone,
the user's perception) is the same element-wise operations on rows of an array, which
numpy computes as it does one number at a time. No sums change order here, unlike
gridnav's matrix products.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from store_comparison import assert_same_store, run, step_count

from domains.base import EpisodeJob
from domains.lander.plugin import PLUGIN
from sessions.protocol import read_protocol_text, shipped_protocol, validate_protocol
from sessions.run.replay import replay
from sessions.store import Reader


def _protocol(name: str, episodes: dict, **changes):
    """A shipped protocol with fewer episodes per block and a shorter fit (200 Adam
    iterations, not 2000): seconds, not minutes, with every part of the study still there."""
    path = shipped_protocol(name)
    data = yaml.safe_load(read_protocol_text(path))
    for block in data["blocks"]:
        block["episodes"] = episodes[block["name"]]
    data.update(changes)
    data["options"] = {**data.get("options", {}), "fit": {"iterations": 200}}
    return validate_protocol(data, path), yaml.safe_dump(data, sort_keys=False)


FEW = {"practice": 1, "unassisted": 3, "training": 1, "assisted": 3}
CASES = {
    # the paper's study: practice, questionnaires, a fit before and after the training episode
    "shipped study": ("lander", FEW, {}, 2),
    # outside the family: lapses that hold a key for several steps (often: lapse 0.3); an
    # assisted block of 8 episodes sharing one fitted model, cut at 60 steps
    "noisy, held lapses": (
        "lander_sim",
        {"unassisted": 2, "training": 1, "assisted": 8},
        {"simulated_user": {"name": "noisy", "options": {"lapse": 0.3}}, "options": {"dead_zone": 0.1, "max_steps": 60}},
        2,
    ),
    # no dead zone on the needle; the user's own offset drawn per participant
    "offset varied, no dead zone": (
        "lander_sim",
        FEW,
        {
            "options": {"dead_zone": 0.0, "max_steps": 90},
            "simulated_user": {"name": "offset", "vary": {"offset": {"uniform": [-0.2, 0.2]}}},
        },
        3,
    ),
}


@pytest.mark.parametrize("case", CASES)
def test_batched_lander_participants_write_the_store_one_by_one_writes(case):
    name, episodes, changes, n = CASES[case]
    protocol, text = _protocol(name, episodes, **changes)
    one, counts_one = run(protocol, text, False, n, batch_steps=False)
    many, counts_many = run(protocol, text, True, n, batch_steps=False)
    assert counts_one == counts_many and counts_one["episodes"]
    batched = assert_same_store(one, many, protocol.name, n)
    assert step_count(batched) > 50 * sum(counts_one["episodes"].values())  # whole episodes, not a few steps


def test_a_batched_lander_store_replays_exactly(tmp_path: Path):
    protocol, text = _protocol("lander", FEW)
    store, counts = run(protocol, text, True, 2, db=tmp_path / "batched.sqlite", batch_steps=False)
    store.close()
    results = replay(Reader.open(tmp_path / "batched.sqlite"))
    assert len(results) == sum(counts["episodes"].values()) == 2 * sum(FEW.values()) and all(r.ok for r in results)


def test_jobs_the_batch_does_not_know_run_one_at_a_time():
    """A condition or a user the batch has no arrays for: `run_batch` declines (None)
    and `sessions.run.batch` plays those jobs through the shared step loop instead."""
    options = PLUGIN.options({})
    users = PLUGIN.simulated_users()
    job = EpisodeJob("unassisted", options, {"env": 1, "user": 2, "assistant": 3}, None, users["half"], users["half"].Options())
    assert PLUGIN.run_batch([job]) is not None
    other = type(users["half"])(users["half"].Options, users["half"].make, "a user from elsewhere")
    assert PLUGIN.run_batch([job, EpisodeJob("unassisted", options, job.seeds, None, other, other.Options())]) is None
    assert PLUGIN.run_batch([EpisodeJob("random", options, job.seeds, None, users["half"], users["half"].Options())]) is None
    np.testing.assert_array_equal(
        [s.action for s in PLUGIN.run_batch([job, job])[0].episode.steps], [s.action for s in PLUGIN.run_batch([job])[0].episode.steps]
    )
