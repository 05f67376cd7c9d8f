"""MNIST in a study session (domains.mnist.study): a dry run through the real runner and
store with tiny networks, what the database holds, and an exact replay."""

import json
import sqlite3
import subprocess
import sys
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import yaml

from domains.mnist.data import N_ROWS, decode_row, row_observation
from domains.mnist.env import MNISTBandwidthEnv, NOT_SURE
from domains.mnist.models import TrainConfig, save, train_models
from domains.mnist.render import render_screen
from domains.registry import get_domain
from sessions.protocol import load_protocol
from sessions.replay import replay
from sessions.schedule import build_schedule
from sessions.simulate import simulate_study
from sessions.store import Store

ROOT = Path(__file__).resolve().parents[1]
SMALL = ROOT / "tests" / "data" / "mnist_small.yaml"
# smaller than testing.tiny_models (~3 s to train instead of ~13): the plumbing needs no accuracy
MICRO = TrainConfig(encoder_iterations=150, classifier_iterations=60, user_iterations=40)


@pytest.fixture(scope="module")
def weights(tmp_path_factory):
    return save(train_models(config=MICRO, show_bar=False), tmp_path_factory.mktemp("weights") / "micro.pt")


@pytest.fixture(scope="module")
def dry_run(tmp_path_factory, weights):
    d = tmp_path_factory.mktemp("mnist_study")
    proto = yaml.safe_load(SMALL.read_text())
    proto["options"] = {"weights": str(weights)}
    path = d / "mnist_small.yaml"
    path.write_text(yaml.safe_dump(proto))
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
    try:
        orders = []
        for p in store.participants(1):
            eps = store.episodes(p["id"])
            conds = [e["condition"] for e in eps]
            assert conds == [it.condition for it in build_schedule(protocol, p["idx"]) if it.kind == "episode"]
            assert sorted(conds) == ["ase", "ase", "random", "random", "unassisted", "unassisted"]
            orders.append(conds)
            for e in eps:
                assert e["status"] == "finished" and json.loads(e["task"]) is None and json.loads(e["question"]) is None
                assert json.loads(e["options"])["weights"] == protocol.options["weights"]
                steps = store.steps(e["id"])
                assert [s["t"] for s in steps] == list(range(N_ROWS))
                rows = [decode_row(np.asarray(json.loads(s["shown"])))[0] for s in steps]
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
        assert orders[0] != orders[1]  # the interleaving is per participant
        answers = [json.loads(s["action"]) for e in store.episodes() for s in store.steps(e["id"])]
        assert NOT_SURE in answers and set(answers) - {NOT_SURE}
    finally:
        store.close()


def test_replay_reproduces_every_shown_observation(dry_run):
    _, db = dry_run
    store = Store(db)
    try:
        results = replay(store)
        assert len(results) == 12 and all(r.ok for r in results), [(r.episode_id, r.mismatches, r.error) for r in results if not r.ok]
        assert sum(r.steps for r in results) == 12 * N_ROWS
        # and a changed stored observation is caught
        ep = store.episodes()[-1]
        with sqlite3.connect(db) as con:
            con.execute("UPDATE steps SET shown = ? WHERE episode_id = ? AND t = 3", (json.dumps([0.0] * 56), ep["id"]))
        (bad,) = replay(store, schedule_index=ep["schedule_index"], pid="sim-001")
        assert bad.mismatches == [3]
    finally:
        store.close()


def test_hooks(weights):
    study = get_domain("mnist").study
    assert study.learning_conditions == () and study.task_question(None, np.random.default_rng(0), {}) is None
    with pytest.raises(NotImplementedError, match="known user"):
        study.fit_user_model([], {}, 0)
    opts = {"weights": str(weights)}
    with pytest.raises(ValueError, match="unknown condition"):
        study.make_assistant("oracle", np.random.default_rng(0), None, opts)
    with pytest.raises(ValueError, match="known user model"):
        study.make_assistant("ase", np.random.default_rng(0), {"theta": 1}, opts)
    with pytest.raises(FileNotFoundError):
        study.make_assistant("ase", np.random.default_rng(0), None, {"weights": str(weights) + ".missing"})
    with pytest.raises(ValueError, match="simulated_user.user"):
        study.make_participant(np.random.default_rng(0), {"user": "oracle", **opts})
    # same rng seed, same rows: what replay relies on
    env = MNISTBandwidthEnv()
    obs, info = env.reset(seed=5)
    for cond in ("random", "ase"):
        a, b = (study.make_assistant(cond, np.random.default_rng(9), None, opts) for _ in range(2))
        seq_a, seq_b = [a.reset(obs, info)], [b.reset(obs, info)]
        for _ in range(5):
            seq_a.append(a.step(0, obs, info))
            seq_b.append(b.step(0, obs, info))
        assert json.dumps([s.tolist() for s in seq_a]) == json.dumps([s.tolist() for s in seq_b])


def test_measures_read_the_answer_from_a_browser_participant_too():
    measure = get_domain("mnist").study.measure
    info = {"label": 4, "index": 17}
    browser_like = SimpleNamespace(last_timing=SimpleNamespace(action=NOT_SURE))  # study_app's BrowserParticipant
    assert measure(info, info, browser_like) == {"digit": 17, "label": 4, "correct": 0.1, "not_sure": True}
    assert measure(info, info, SimpleNamespace(last_action=4))["correct"] == 1.0
    assert measure(info, info, object()) == {"digit": 17, "label": 4}  # answer unknown: the reward still has it


def test_screen_shows_the_rows_so_far_at_their_positions():
    study = get_domain("mnist").study
    screen = study.make_screen({}, False)
    screen.bind(MNISTBandwidthEnv())
    image = np.zeros((28, 28), dtype=np.uint8)
    image[5, 3:9] = 1
    image[20, 10] = 1
    screen.reset(None)
    screen.frame(row_observation(image, 20))
    frame = screen.frame(row_observation(image, 5))
    np.testing.assert_array_equal(frame, render_screen({20: image[20], 5: image[5]}, latest=5))
    np.testing.assert_array_equal(screen.frame(row_observation(image, 5)), frame)  # drawn again: the same
    screen.reset(None)
    np.testing.assert_array_equal(screen.frame(row_observation(image, 0)), render_screen({0: image[0]}, latest=0))
    assert frame.dtype == np.uint8 and frame.shape[2] == 3


def test_import_stays_light():
    code = "import sys, domains.mnist as m; assert m.DOMAIN.study is not None; assert 'torch' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT)
