"""`ase/CarRacingDelay-v0`: gymnasium's checks, the delay pattern, the controls, the measures."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import domains  # noqa: F401  (registers the ids)
from domains.carracing.actions import LEFT, NOOP, RIGHT, continuous_action
from domains.carracing.env import CarRacingTask, ObservationDelay, frame_step, make_delay_env, model_frame
from domains.carracing.expert import NoisyExpert


@pytest.fixture(scope="module")
def env():
    e = make_delay_env(delay=3, max_steps=40)
    yield e
    e.close()


def test_passes_gymnasium_check():
    check_env(make_delay_env(delay=2, max_steps=30), skip_render_check=True)  # the wrapper over the task
    e = gym.make("ase/CarRacingDelay-v0", delay=4, max_steps=10)
    obs, _ = e.reset(seed=0)
    assert e.observation_space.contains(obs)
    e.close()


def test_delay_alternates_live_and_repeated_frames(env):
    obs, info = env.reset(seed=3)
    flags, frame_ts, live = [int(obs["delayed"])], [frame_step(obs)], [info["frame"]]
    shown = [obs["frame"]]
    for _ in range(12):
        obs, _, _, _, info = env.step(NOOP)
        flags.append(int(obs["delayed"]))
        frame_ts.append(frame_step(obs))
        shown.append(obs["frame"])
        live.append(info["frame"])
    assert flags == [(t // 3) % 2 for t in range(13)]
    assert frame_ts == [t if (t // 3) % 2 == 0 else (t // 3) * 3 - 1 for t in range(13)]
    for t, (f, s) in enumerate(zip(frame_ts, shown)):
        assert np.array_equal(s, live[f]), t  # a delayed step repeats the last live frame exactly


def test_no_delay_is_always_live():
    e = ObservationDelay(CarRacingTask(max_steps=20), 0)
    obs, info = e.reset(seed=1)
    for t in range(1, 8):
        obs, _, _, _, info = e.step(RIGHT)
        assert obs["delayed"] == 0 and frame_step(obs) == t and np.array_equal(obs["frame"], info["frame"])
    e.close()


def test_keys_steer_a_quarter_and_the_gas_pulses():
    assert continuous_action(LEFT, 0)[0] == -0.25 and continuous_action(RIGHT, 0)[0] == 0.25
    assert continuous_action(NOOP, 0)[0] == 0.0
    gas = [float(continuous_action(NOOP, t)[1]) for t in range(6)]
    assert 0 < sum(g > 0 for g in gas) < 6  # pulsed, not held


def test_same_seed_same_track_and_truncation():
    a, b = make_delay_env(0, 15), make_delay_env(0, 15)
    oa, _ = a.reset(seed=11)
    ob, _ = b.reset(seed=11)
    assert np.array_equal(oa["frame"], ob["frame"])
    for t in range(15):
        ra = a.step(LEFT if t % 4 else RIGHT)
        rb = b.step(LEFT if t % 4 else RIGHT)
        assert np.array_equal(ra[0]["frame"], rb[0]["frame"]) and ra[1] == rb[1]
    assert ra[3] and not ra[2]  # truncated after max_steps
    a.close()
    b.close()


def test_expert_stays_on_the_road_and_measures_say_so():
    e = make_delay_env(0, 150)
    e.reset(seed=5)
    expert = NoisyExpert(np.random.default_rng(0), noise=0.0)
    off, dist, reward = 0, [], 0.0
    for _ in range(150):
        _, r, term, trunc, info = e.step(expert(e))
        off += info["offroad"]
        dist.append(info["centre_distance"])
        reward += r
        assert info["reward"] == r
    assert off < 10 and np.mean(dist) < 4.0 and reward > 20
    e.close()


def test_model_frame_is_the_top_84_rows_at_64x64():
    frame = np.zeros((96, 96, 3), dtype=np.uint8)
    frame[84:] = 255  # gym's dashboard: not part of the model's view
    x = model_frame(frame)
    assert x.shape == (3, 64, 64) and x.dtype == np.float32 and x.max() == 0.0


def test_bad_actions_and_delays_are_refused():
    e = make_delay_env(2, 5)
    e.reset(seed=0)
    with pytest.raises(ValueError, match="invalid action"):
        e.step(3)
    with pytest.raises(ValueError, match="delay"):
        ObservationDelay(CarRacingTask(), -1)
    e.close()
