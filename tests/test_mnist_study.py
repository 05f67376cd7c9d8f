"""MNIST in a study session: dry runs of the live protocols (protocols/mnist.yaml and the Q4
one, protocols/mnist_q4.yaml, where f_theta is refit between a person's episodes) through
the real runner and store with micro networks, what the database holds, and exact replays."""

import json
import sqlite3
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from domains.mnist.data import N_ROWS, RowCodec, decode_row
from domains.mnist.env import NOT_SURE
from domains.mnist.testing import tiny_weights
from domains.registry import get_plugin
from sessions.protocol import load_protocol
from sessions.protocol.schedule import build_schedule
from sessions.run.replay import replay
from sessions.run.simulate import simulate_study
from sessions.store import Store

ROOT = Path(__file__).resolve().parents[1]
PLUGIN = get_plugin("mnist")


@pytest.fixture(scope="module")
def weights(tmp_path_factory):
    return tiny_weights(tmp_path_factory.mktemp("weights"), micro=True)


def _small(name: str, d: Path, weights: str, edit) -> Path:
    """A shipped protocol with the micro networks and fewer episodes."""
    proto = yaml.safe_load((ROOT / "protocols" / f"{name}.yaml").read_text())
    proto.setdefault("options", {})["weights"] = weights
    edit(proto)
    path = d / f"{name}_small.yaml"
    path.write_text(yaml.safe_dump(proto))
    return path


@pytest.fixture(scope="module")
def dry_run(tmp_path_factory, weights):
    d = tmp_path_factory.mktemp("mnist_study")

    def edit(p):
        p["blocks"][0]["episodes"] = 6
        p["simulated_user"]["options"] = {"not_sure_below": 0.5}  # some "not sure" answers, so their 0.1 is exercised

    path = _small("mnist", d, weights, edit)
    t0 = time.perf_counter()
    summary = simulate_study(path, 2, d / "m.sqlite", progress=False)
    seconds = time.perf_counter() - t0
    assert summary["ran"] == 2 and summary["episodes"] == {"finished": 12}
    assert seconds < 30, f"dry run took {seconds:.1f} s"
    return path, d / "m.sqlite"


def test_store_holds_interleaved_episodes_of_28_scored_steps(dry_run):
    path, db = dry_run
    protocol = load_protocol(path)
    store = Store(db)
    codec = RowCodec()
    try:
        orders = []
        for p in store.read.participants(1):
            eps = store.read.episodes(p["id"])
            conds = [e["condition"] for e in eps]
            assert conds == [it.condition for it in build_schedule(protocol, p["idx"]) if it.kind == "episode"]
            assert sorted(conds) == ["ase", "ase", "random", "random", "unassisted", "unassisted"]
            orders.append(conds)
            for e in eps:
                assert e["status"] == "finished" and json.loads(e["task"]) is None and json.loads(e["question"]) is None
                assert json.loads(e["options"])["weights"] == protocol.options["weights"]
                steps = store.read.steps(e["id"])
                assert [s["t"] for s in steps] == list(range(N_ROWS))
                stored = [json.loads(s["shown"]) for s in steps]
                assert all(isinstance(x, list) and len(x) == 2 and len(x[1]) == 28 for x in stored)  # [row, "bits"]
                rows = [decode_row(codec.decode(x))[0] for x in stored]
                assert sorted(rows) == list(range(N_ROWS))  # every row shown once
                if e["condition"] == "unassisted":
                    assert rows == list(range(N_ROWS))
                    assert all(json.loads(s["shown"]) == json.loads(s["ambient"]) for s in steps)
                else:
                    assert rows != list(range(N_ROWS))
                for s in steps:
                    m, action = json.loads(s["measures"]), json.loads(s["action"])
                    assert set(m) == {"digit", "label", "correct", "not_sure", "p_true"}
                    assert m["correct"] == s["reward"] == (0.1 if action == NOT_SURE else float(action == m["label"]))
                    assert m["not_sure"] == (action == NOT_SURE) and 0.0 <= m["p_true"] <= 1.0
                assert len({json.loads(s["measures"])["digit"] for s in steps}) == 1
                assert e["model_version_id"] is None  # the encoder family: nothing is fitted
        assert orders[0] != orders[1]  # the interleaving is per participant
        answers = [json.loads(s["action"]) for e in store.read.episodes() for s in store.read.steps(e["id"])]
        assert NOT_SURE in answers and set(answers) - {NOT_SURE}
    finally:
        store.close()


def test_replay_reproduces_every_shown_observation(dry_run):
    _, db = dry_run
    store = Store(db)
    try:
        results = replay(store.read)
        assert len(results) == 12 and all(r.ok for r in results), [(r.episode_id, r.mismatches, r.error) for r in results if not r.ok]
        assert sum(r.steps for r in results) == 12 * N_ROWS
        # and a changed stored observation is caught
        ep = store.read.episodes()[-1]
        shown = json.loads(store.read.steps(ep["id"])[3]["shown"])
        flipped = [shown[0], ("1" if shown[1][0] == "0" else "0") + shown[1][1:]]
        with sqlite3.connect(db) as con:
            con.execute("UPDATE steps SET shown = ? WHERE episode_id = ? AND t = 3", (json.dumps(flipped), ep["id"]))
        (bad,) = replay(store.read, schedule_index=ep["schedule_index"], pid="sim-001")
        assert bad.mismatches == [3]
    finally:
        store.close()


def test_live_q4_study_refits_f_theta_between_episodes_and_replays_exactly(tmp_path, weights):
    def edit(p):
        p["options"]["fit"]["iterations"] = 20
        p["blocks"][0]["episodes"] = 4
        p["blocks"][1]["episodes"] = 3

    path = _small("mnist_q4", tmp_path, weights, edit)
    db = tmp_path / "q4.sqlite"
    summary = simulate_study(path, 2, db, progress=False)
    assert summary["episodes"] == {"finished": 14}
    store = Store(db)
    try:
        versions = store.read.model_versions(1)
        by_id = {int(v["id"]): v for v in versions}
        # participant 0: a fit before the ASE block on its baseline, then one after each ASE episode
        # (the last is for nobody's episode); participant 1 starts from everyone's earlier data
        sizes = [len(json.loads(v["trained_on"])) for v in versions]
        assert sizes == [4, 5, 6, 7, 4 + 7, 4 + 7 + 1, 4 + 7 + 2, 4 + 7 + 3], sizes
        assert all(v["artifact"] and v["artifact_sha256"] for v in versions)
        for p in store.read.participants(1):
            ase = [e for e in store.read.episodes(p["id"]) if e["condition"] == "ase"]
            used = [e["model_version_id"] for e in ase]
            assert None not in used and used == sorted(used) and len(set(used)) == 3  # the newest fit each time
            assert json.loads(by_id[used[0]]["params"])["kind"] == "rnn"
            for e in store.read.episodes(p["id"]):
                if e["condition"] != "ase":
                    assert e["model_version_id"] is None
        results = replay(store.read)
        assert len(results) == 14 and all(r.ok for r in results), [(r.episode_id, r.mismatches, r.error) for r in results if not r.ok]
    finally:
        store.close()


def test_shipped_protocols_validate_and_a_live_refit_takes_seconds(weights):
    from domains.base import Demo

    for name in ("mnist", "mnist_q4", "mnist_sim"):
        load_protocol(ROOT / "protocols" / f"{name}.yaml")
    q4 = load_protocol(ROOT / "protocols" / "mnist_q4.yaml")
    options = PLUGIN.options({**q4.options, "weights": weights})
    assert options.user_model == "rnn" and q4.blocks[1].retrain.after_each_episode
    rng = np.random.default_rng(0)
    codec = RowCodec()
    image = rng.integers(0, 2, (28, 28))
    demos = [
        Demo(
            [codec.encode(np.r_[np.eye(28)[r], image[r]].astype(np.float32)) for r in rng.permutation(28)],
            list(rng.integers(0, 11, 28)),
            None,
        )
        for _ in range(120)
    ]  # ten people's worth of D
    t0 = time.perf_counter()
    PLUGIN.user_model.fit(demos, options, seed=0)
    assert time.perf_counter() - t0 < 10.0
