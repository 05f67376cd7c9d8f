"""MNIST domain: the digits, the row observations, the environment, the screen and the registry entry."""

import gzip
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
    all_rows,
    batch_rollouts,
    binarise,
    decode_row,
    load_digits,
    row_observation,
)
from domains.mnist.env import NOT_SURE, MNISTBandwidthEnv, score
from domains.mnist.render import UNSHOWN, render_screen
from domains.registry import get_domain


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


def test_registry_entry_controls_and_light_import():
    d = get_domain("mnist")
    assert d.env_id == "ase/MNISTBandwidth-v0" and d.train is not None
    assert not d.controls.realtime
    assert {d.controls.keys[str(k)] for k in range(10)} == set(range(10)) and d.controls.keys["n"] == NOT_SURE
    frame = d.extras["render_screen"]([row_observation(load_digits().test_images[0], 5)])
    assert frame.shape[2] == 3
    code = "import sys, domains.mnist; sys.exit(int(any(m in sys.modules for m in ('torch', 'mlxtend'))))"
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0
