"""Simulated participants stepped together (`sessions.run.batch`, `GridNavPlugin.run_batch`)
write the store that running them one by one writes, row for row, and it replays.

Every decision is identical: observations shown, actions, rewards, answers, fitted theta.
The simulated user's log-belief in the true state (a measure only) is a sum of the
same terms in another order when the filters are rows of one matrix product, so it
agrees to the last few bits (1e-12), not bit for bit.
"""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from store_comparison import assert_same_store, dump, run

from sessions.protocol import read_protocol_text, shipped_protocol, validate_protocol
from sessions.run.replay import replay
from sessions.run.runner import Study
from sessions.run.simulate import run_participants
from sessions.store import Reader, Store


def _protocol(name: str, **changes):
    path = shipped_protocol(name)
    data = yaml.safe_load(read_protocol_text(path))
    for key, value in changes.items():
        data[key] = value
    return validate_protocol(data, path), yaml.safe_dump(data, sort_keys=False)


CASES = {
    # the paper's study: practice, counterbalanced baseline, questionnaires, pooled fits before ASE
    "shipped study": ("gridnav", {}, 4),
    # users outside the model family, with lapses, on the sparse layout, and an ablation block
    "forgetful, lapses, sparse": (
        "gridnav_sim",
        {"simulated_user": {"name": "forgetful", "options": {"lapse": 0.1}}, "options": {"layout": "sparse", "dyn_smoothing": 0.2}},
        2,
    ),
    "temperature, full episodes": (
        "gridnav_sim",
        {"simulated_user": {"name": "temperature", "options": {"theta": 0.4}}, "options": {"end_at_goal": False, "dyn_smoothing": 0.2}},
        2,
    ),
}


@pytest.mark.parametrize("case", CASES)
def test_batched_participants_write_the_store_one_by_one_writes(case):
    name, changes, n = CASES[case]
    protocol, text = _protocol(name, **changes)
    one, counts_one = run(protocol, text, False, n)
    many, counts_many = run(protocol, text, True, n)
    assert counts_one == counts_many
    assert_same_store(one, many, protocol.name, n, measures_tolerance=1e-12)


def test_a_batched_store_replays_exactly(tmp_path: Path):
    protocol, text = _protocol("gridnav")
    store, _ = run(protocol, text, True, 4, db=tmp_path / "batched.sqlite")
    store.close()
    results = replay(Reader.open(tmp_path / "batched.sqlite"))
    assert len(results) == 4 * 18 and all(r.ok for r in results)


def test_an_interrupted_batched_run_resumes_to_the_same_store(monkeypatch):
    """A batched dry run that dies after its first wave (a full disk, a kill) and is run
    again ends with the store one uninterrupted run writes."""
    import sessions.run.batch as batch

    protocol, text = _protocol("gridnav")
    whole, _ = run(protocol, text, True, 3)
    store = Store(":memory:", batch_steps=True)
    study = Study(protocol, store, text)
    play, waves = batch._play, []

    def dies_on_the_second_wave(study_, wave):
        waves.append(len(wave))
        if len(waves) == 2:
            raise OSError("the disk is full")
        play(study_, wave)

    monkeypatch.setattr(batch, "_play", dies_on_the_second_wave)
    with pytest.raises(OSError):
        run_participants(study, 3, progress=False)
    monkeypatch.setattr(batch, "_play", play)
    counts = run_participants(study, 3, progress=False)
    study.retrainer.shutdown()
    assert counts["resumed"] == 3 and counts["episodes"] == {"finished": 3 * 18}
    a, b = dump(whole.read, protocol.name), dump(store.read, protocol.name)
    for pid in a:
        assert a[pid][2].keys() == b[pid][2].keys()
        for index in a[pid][2]:  # batched both times: bit for bit
            assert a[pid][2][index] == b[pid][2][index], (pid, index)
