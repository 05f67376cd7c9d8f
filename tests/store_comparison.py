"""Two stores of one study compared row for row: a batched simulated run against the
one-by-one run (`tests/test_batched_simulation.py` and each domain's batch test)."""

from __future__ import annotations

import json

import pytest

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
"""Row ids and clocks: what differs between two runs that decide the same."""


def run(protocol, text, batched: bool, participants: int, db=":memory:", batch_steps: bool = True):
    """Dry-run ``participants`` simulated participants of ``protocol`` into a new store."""
    store = Store(db, batch_steps=batch_steps)
    study = Study(protocol, store, text)
    try:
        counts = run_participants(study, participants, progress=False, batched=batched)
    finally:
        study.retrainer.shutdown()
    return store, counts


def dump(store: Reader, study_name: str, decode: tuple[str, ...] = ()) -> dict:
    """Everything a run decides, keyed by participant and schedule position (no ids, no
    clocks): pid -> (index, status, {schedule index: (episode, (params, artifact), steps)},
    answers). Step columns named in ``decode`` are JSON-decoded, the others kept as stored."""
    study = store.study(study_name)
    out = {}
    for p in store.participants(study["id"]):
        episodes = {}
        for ep in store.episodes(p["id"]):
            version = store.load_model_version(ep["model_version_id"]) if ep["model_version_id"] else None
            steps = [{k: (json.loads(v) if k in decode else v) for k, v in s.items() if k not in IGNORED} for s in store.steps(ep["id"])]
            episodes[ep["schedule_index"]] = (
                {k: v for k, v in ep.items() if k not in IGNORED},
                None if version is None else (version.params, version.artifact),
                steps,
            )
        answers = store.query(
            "SELECT schedule_index, item, answer FROM questionnaire_answers WHERE participant_id = ? ORDER BY schedule_index, item",
            (p["id"],),
        )
        out[p["pid"]] = (p["idx"], p["status"], episodes, [tuple(a.values()) for a in answers])
    return out


def assert_same_store(one: Store, many: Store, study_name: str, participants: int, measures_tolerance: float | None = None) -> dict:
    """Assert that the two stores hold the same rows: every decision exactly, and the steps'
    measures exactly too or, with ``measures_tolerance``, to that relative and absolute error
    (a filter's sums taken in another order). Returns the dump of ``many``."""
    decode = ("measures",) if measures_tolerance is not None else ()
    a, b = dump(one.read, study_name, decode), dump(many.read, study_name, decode)
    assert a.keys() == b.keys() and len(a) == participants
    for pid in a:
        assert a[pid][:2] == b[pid][:2] and a[pid][3] == b[pid][3], pid
        assert a[pid][2].keys() == b[pid][2].keys(), pid
        for index in a[pid][2]:
            (ep_a, version_a, steps_a), (ep_b, version_b, steps_b) = a[pid][2][index], b[pid][2][index]
            assert ep_a == ep_b and version_a == version_b, (pid, index)
            assert len(steps_a) == len(steps_b), (pid, index)
            for sa, sb in zip(steps_a, steps_b):
                if measures_tolerance is None:
                    assert sa == sb, (pid, index, sa["t"])
                    continue
                sa, sb = dict(sa), dict(sb)
                ma, mb = sa.pop("measures"), sb.pop("measures")
                assert sa == sb, (pid, index, sa["t"])
                assert ma == pytest.approx(mb, rel=measures_tolerance, abs=measures_tolerance), (pid, index, sa["t"])
    return b


def step_count(store_dump: dict) -> int:
    return sum(len(steps) for person in store_dump.values() for _, _, steps in person[2].values())
