"""MNIST domain: the digits, the row observations and their stored form, the environment, the
screen, the options and the plugin's registry entry."""

import gzip
import json
import struct
import subprocess
import sys

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import domains  # noqa: F401  (registers the gymnasium ids)
from domains.mnist.data import (
    N_ROWS,
    OBS_DIM,
    SIDE,
    RowCodec,
    all_rows,
    batch_rollouts,
    binarise,
    decode_row,
    load_digits,
    row_observation,
)
from domains.mnist.env import NOT_SURE, MNISTBandwidthEnv, score
from domains.mnist.render import UNSHOWN, MNISTScreen, render_screen
from domains.registry import get_plugin


def test_shipped_digits_are_binary_and_split_the_same_way_every_time():
    d = load_digits()
    assert d.train_images.shape == (4000, 28, 28) and d.test_images.shape == (1000, 28, 28)
    assert set(np.unique(d.train_images)) == {0, 1}
    assert set(np.unique(d.test_labels)) == set(range(10))
    load_digits.cache_clear()
    again = load_digits()
    assert again.fingerprint == d.fingerprint and again is not d
    # train and test are disjoint digits: no test image appears in the train split
    train_keys = {im.tobytes() for im in d.train_images}
    assert sum(im.tobytes() in train_keys for im in d.test_images) < 5  # a few duplicate drawings at most


def test_binarise_thresholds_at_half():
    x = np.array([[0, 127, 128, 255] * 196])
    assert binarise(x).reshape(-1)[:4].tolist() == [0, 0, 1, 1]
    assert binarise(x / 255.0).reshape(-1)[:4].tolist() == [0, 0, 1, 1]


def _write_idx(path, array, gz=False):
    header = struct.pack(">HBB", 0, 8, array.ndim) + struct.pack(">" + "I" * array.ndim, *array.shape)
    data = header + array.astype(np.uint8).tobytes()
    (gzip.open if gz else open)(path, "wb").write(data)


def test_idx_directory_official_split_and_single_pair(tmp_path):
    rng = np.random.default_rng(0)
    tr, te = rng.integers(0, 256, (30, 28, 28)), rng.integers(0, 256, (10, 28, 28))
    _write_idx(tmp_path / "train-images-idx3-ubyte.gz", tr, gz=True)
    _write_idx(tmp_path / "train-labels-idx1-ubyte.gz", np.arange(30) % 10, gz=True)
    _write_idx(tmp_path / "t10k-images-idx3-ubyte", te)
    _write_idx(tmp_path / "t10k-labels-idx1-ubyte", np.arange(10) % 10)
    d = load_digits(str(tmp_path))
    assert d.train_images.shape == (30, 28, 28) and d.test_images.shape == (10, 28, 28)
    assert np.array_equal(d.test_images, binarise(te)) and d.test_labels.tolist() == list(range(10))

    only = tmp_path / "only"
    only.mkdir()
    _write_idx(only / "train-images-idx3-ubyte", tr)
    _write_idx(only / "train-labels-idx1-ubyte", np.arange(30) % 10)
    d1 = load_digits(str(only))
    assert len(d1.train_labels) == 24 and len(d1.test_labels) == 6

    with pytest.raises(FileNotFoundError):
        load_digits(str(tmp_path / "missing"))
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(FileNotFoundError, match="IDX"):
        load_digits(str(empty))


def test_row_observations_round_trip():
    image = load_digits().test_images[3]
    rows = all_rows(image)
    assert rows.shape == (N_ROWS, OBS_DIM)
    for r in (0, 13, 27):
        assert np.array_equal(rows[r], row_observation(image, r))
        idx, pixels = decode_row(rows[r])
        assert idx == r and np.array_equal(pixels, image[r])


def test_random_order_rollouts_show_every_row_once():
    images = load_digits().train_images[:5]
    obs, orders = batch_rollouts(images, np.random.default_rng(1))
    assert obs.shape == (5, N_ROWS, OBS_DIM)
    for b in range(5):
        assert sorted(orders[b]) == list(range(N_ROWS))
        assert [decode_row(o)[0] for o in obs[b]] == orders[b].tolist()
        assert all(np.array_equal(decode_row(o)[1], images[b][decode_row(o)[0]]) for o in obs[b])


def test_gymnasium_id_passes_check_env():
    env = gymnasium.make("ase/MNISTBandwidth-v0")
    check_env(env.unwrapped)
    env.close()


def test_episode_shows_rows_top_to_bottom_and_scores_answers():
    env = MNISTBandwidthEnv()
    obs, info = env.reset(options={"index": 7})
    image, label = info["image"], info["label"]
    assert np.array_equal(image, env.digits.test_images[7]) and info["task"] is None
    seen, rewards, steps = [decode_row(obs)[0]], [], 0
    while True:
        action = label if steps % 3 == 0 else (NOT_SURE if steps % 3 == 1 else (label + 1) % 10)
        obs, reward, terminated, truncated, info = env.step(action)
        rewards.append(reward)
        steps += 1
        assert not terminated
        if truncated:
            break
        seen.append(decode_row(obs)[0])
    assert steps == 28 and seen == list(range(28))
    assert rewards[:3] == [1.0, 0.1, 0.0]
    assert score(NOT_SURE, 3) == 0.1 and score(3, 3) == 1.0 and score(2, 3) == 0.0
    with pytest.raises(ValueError):
        env.step(11)
    with pytest.raises(ValueError):
        env.reset(options={"index": 10_000})


def test_seeded_reset_is_reproducible():
    a, b = MNISTBandwidthEnv(), MNISTBandwidthEnv()
    assert a.reset(seed=5)[1]["index"] == b.reset(seed=5)[1]["index"]


def test_screen_draws_shown_rows_at_their_positions_and_the_rest_neutral():
    from domains.mnist.render import MARGIN, PIXEL

    image = load_digits().test_images[0]
    shown = [row_observation(image, r) for r in (14, 3, 20)]
    frame = render_screen(shown)
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3

    def cell(r, c):
        return frame[MARGIN + r * PIXEL + PIXEL // 2, MARGIN + c * PIXEL + PIXEL // 2]

    for r in range(28):
        for c in range(28):
            if r in (14, 3, 20):
                expected = (20, 20, 24) if image[r, c] else (255, 255, 255)
            else:
                expected = UNSHOWN
            assert tuple(cell(r, c)) == expected, (r, c)
    # the mapping form and the env's own (unassisted) screen agree with it
    assert np.array_equal(render_screen({14: image[14], 3: image[3], 20: image[20]}, latest=20), frame)
    env = MNISTBandwidthEnv(render_mode="rgb_array")
    env.reset(options={"index": 0})
    env.step(0)
    assert np.array_equal(env.render(), render_screen([row_observation(image, 0), row_observation(image, 1)]))


def test_codec_stores_a_row_compactly_and_gives_back_the_exact_observation():
    codec = RowCodec()
    image = load_digits().test_images[3]
    for r in range(N_ROWS):
        obs = row_observation(image, r)
        stored = codec.encode(obs)
        assert stored == [r, "".join(str(int(p)) for p in image[r])]
        back = codec.decode(json.loads(json.dumps(stored)))  # through the store's JSON
        assert back.dtype == np.float32 and back.shape == (OBS_DIM,) and np.array_equal(back, obs)
        assert codec.same(stored, obs) and codec.same(back, obs)
        other = obs.copy()
        other[SIDE + 3] = 1.0 - other[SIDE + 3]
        assert not codec.same(stored, other)
        assert not codec.same(stored, row_observation(image, (r + 1) % N_ROWS))  # another row index
    # anything that is not a row observation is kept as its plain list, exactly
    odd = np.zeros(OBS_DIM, dtype=np.float32)
    assert codec.encode(odd) == [0.0] * OBS_DIM and np.array_equal(codec.decode(codec.encode(odd)), odd)
    with pytest.raises(ValueError):
        codec.decode([3, "012"])


def test_options_are_typed_and_refuse_unknown_keys():
    from pydantic import ValidationError

    plugin = get_plugin("mnist")
    o = plugin.options({})
    assert (o.split, o.index, o.user_model, o.readout, o.weights) == ("test", None, "encoder", "policy", None)
    assert (o.fit.iterations, o.fit.lr_schedule, o.fit.batch_size) == (6000, "cosine", 32)
    assert plugin.reset_options(o, practice=False) is None
    assert plugin.reset_options(plugin.options({"index": 7}), practice=True) == {"index": 7}
    assert plugin.options({"user_model": "rnn", "fit": {"iterations": 20}}).fit.iterations == 20
    for bad in ({"weigths": "x.pt"}, {"split": "validation"}, {"user_model": "lstm"}, {"fit": {"iters": 3}}, {"index": -1}):
        with pytest.raises(ValidationError):
            plugin.options(bad)
    env = plugin.make_env(plugin.options({"split": "train"}))
    assert len(env.labels) == 4000
    obs, info = env.reset(options=plugin.reset_options(plugin.options({"index": 12}), False))
    assert info["index"] == 12


def test_measures_score_the_answer_passed_in():
    plugin = get_plugin("mnist")
    info = {"label": 4, "index": 17}
    assert plugin.measures(info, NOT_SURE, info) == {"digit": 17, "label": 4, "correct": 0.1, "not_sure": True}
    assert plugin.measures(info, 4, info)["correct"] == 1.0 and plugin.measures(info, 3, info)["correct"] == 0.0
    steps = [{"correct": c, "not_sure": c == 0.1, "p_true": 0.5} for c in [0.0, 0.1] + [1.0] * 26]
    m = plugin.episode_measures(steps)
    assert m["auc_1_10"] == pytest.approx(8.1) and m["auc_all"] == pytest.approx(26.1)
    assert m["correct_first"] == 0.0 and m["correct_last"] == 1.0 and m["not_sure"] == pytest.approx(1 / 28)
    assert m["p_true"] == 0.5 and all(isinstance(v, float) for v in m.values())
    assert np.isnan(plugin.episode_measures([{k: v for k, v in s.items() if k != "p_true"} for s in steps])["p_true"])


def test_screen_shows_the_rows_so_far_at_their_positions_and_the_answer():
    screen = get_plugin("mnist").make_screen(get_plugin("mnist").options({}), False)
    assert isinstance(screen, MNISTScreen)
    screen.bind(MNISTBandwidthEnv())
    image = np.zeros((28, 28), dtype=np.uint8)
    image[5, 3:9] = 1
    image[20, 10] = 1
    screen.reset(None)
    screen.frame(row_observation(image, 20))
    frame = screen.frame(RowCodec().encode(row_observation(image, 5)))  # the stored form draws the same
    np.testing.assert_array_equal(frame, render_screen({20: image[20], 5: image[5]}, latest=5))
    np.testing.assert_array_equal(screen.frame(row_observation(image, 5)), frame)  # drawn again: the same
    screen.observe_action(NOT_SURE)
    assert not np.array_equal(screen.frame(row_observation(image, 5)), frame)  # "your answer: not sure"
    np.testing.assert_array_equal(
        screen.frame(row_observation(image, 5)), render_screen({20: image[20], 5: image[5]}, latest=5, answer="not sure")
    )
    screen.reset(None)
    np.testing.assert_array_equal(screen.frame(row_observation(image, 0)), render_screen({0: image[0]}, latest=0))
    assert frame.dtype == np.uint8 and frame.shape[2] == 3


def test_registry_entry_controls_and_light_import():
    plugin = get_plugin("mnist")
    assert plugin.env_id == "ase/MNISTBandwidth-v0" and plugin.train_command is not None and plugin.simulation is not None
    assert not plugin.controls.realtime and plugin.default_user == "bandwidth"
    assert {plugin.controls.keys[str(k)] for k in range(10)} == set(range(10)) and plugin.controls.keys["n"] == NOT_SURE
    assert set(plugin.condition_names()) == {"unassisted", "random", "naive_ase", "ase"}
    assert plugin.learning_conditions() == ("ase",) and set(plugin.simulated_users()) == {"bandwidth", "q4", "independent"}
    assert plugin.task_question(None, np.random.default_rng(0), plugin.options({})) is None
    code = (
        "import sys, domains.mnist.plugin as p; p.PLUGIN.options({}); p.PLUGIN.codec.encode([0.0] * 56); "
        "sys.exit(int(any(m in sys.modules for m in ('torch', 'mlxtend', 'PIL', 'scipy'))))"
    )
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0
