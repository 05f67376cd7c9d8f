"""Simulated participants stepped together (`sessions.run.batch`, `GridNavPlugin.run_batch`)
write the store that running them one by one writes, row for row, and it replays.

Every decision is identical: observations shown, actions, rewards, answers, fitted theta.
The simulated user's log-belief in the true state (a measure only) is a sum of the
same terms in another order when the filters are rows of one matrix product, so it
agrees to the last few bits (1e-12), not bit for bit.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from sessions.protocol import read_protocol_text, shipped_protocol, validate_protocol
from sessions.run.replay import replay
from sessions.run.runner import Study
from sessions.run.simulate import run_participants
from sessions.store import Reader, Store

IGNORED = {
    "id",
    "participant_id",
    "episode_id",
    "model_version_id",
    "started",
    "ended",
    "created",
    "started_iso",
    "ended_iso",
    "trained_at",
    "fit_started",
    "fit_finished",
    "seconds",
    "logged",
    "logged_iso",
}


def _dump(store: Reader, study_name: str) -> dict:
    """Everything a run decides, keyed by participant and schedule position (no ids, no clocks)."""
    study = store.study(study_name)
    out = {}
    for p in store.participants(study["id"]):
        episodes = {}
        for ep in store.episodes(p["id"]):
            version = store.load_model_version(ep["model_version_id"]).params if ep["model_version_id"] else None
            steps = [
                {k: (json.loads(v) if k == "measures" else v) for k, v in s.items() if k not in IGNORED} for s in store.steps(ep["id"])
            ]
            episodes[ep["schedule_index"]] = ({k: v for k, v in ep.items() if k not in IGNORED}, version, steps)
        answers = store.query(
            "SELECT schedule_index, item, answer FROM questionnaire_answers WHERE participant_id = ? ORDER BY schedule_index, item",
            (p["id"],),
        )
        out[p["pid"]] = (p["idx"], p["status"], episodes, [tuple(a.values()) for a in answers])
    return out


def _run(protocol, text, batched: bool, participants: int, db=":memory:"):
    store = Store(db, batch_steps=True)
    study = Study(protocol, store, text)
    try:
        counts = run_participants(study, participants, progress=False, batched=batched)
    finally:
        study.retrainer.shutdown()
    return store, counts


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
    one, counts_one = _run(protocol, text, False, n)
    many, counts_many = _run(protocol, text, True, n)
    assert counts_one == counts_many
    a, b = _dump(one.read, protocol.name), _dump(many.read, protocol.name)
    assert a.keys() == b.keys() and len(a) == n
    for pid in a:
        assert a[pid][:2] == b[pid][:2] and a[pid][3] == b[pid][3], pid
        assert a[pid][2].keys() == b[pid][2].keys(), pid
        for index in a[pid][2]:
            (ep_a, version_a, steps_a), (ep_b, version_b, steps_b) = a[pid][2][index], b[pid][2][index]
            assert ep_a == ep_b and version_a == version_b, (pid, index)
            assert len(steps_a) == len(steps_b), (pid, index)
            for sa, sb in zip(steps_a, steps_b):
                ma, mb = sa.pop("measures"), sb.pop("measures")
                assert sa == sb, (pid, index, sa["t"])
                assert ma == pytest.approx(mb, rel=1e-12, abs=1e-12), (pid, index, sa["t"])


def test_a_batched_store_replays_exactly(tmp_path: Path):
    protocol, text = _protocol("gridnav")
    store, _ = _run(protocol, text, True, 4, db=tmp_path / "batched.sqlite")
    store.close()
    results = replay(Reader.open(tmp_path / "batched.sqlite"))
    assert len(results) == 4 * 18 and all(r.ok for r in results)


def test_an_interrupted_batched_run_resumes_to_the_same_store(monkeypatch):
    """A batched dry run that dies after its first wave (a full disk, a kill) and is run
    again ends with the store one uninterrupted run writes."""
    import sessions.run.batch as batch

    protocol, text = _protocol("gridnav")
    whole, _ = _run(protocol, text, True, 3)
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
    a, b = _dump(whole.read, protocol.name), _dump(store.read, protocol.name)
    for pid in a:
        assert a[pid][2].keys() == b[pid][2].keys()
        for index in a[pid][2]:  # batched both times: bit for bit
            assert a[pid][2][index] == b[pid][2][index], (pid, index)
