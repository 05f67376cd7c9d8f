"""The tilt lander environment: gym's LunarLander with the study's physics, terrain and controls."""

import gymnasium as gym
import gymnasium.envs.box2d.lunar_lander as gym_ll
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import domains  # noqa: F401  (registers the gymnasium ids)
from domains.lander.env import (
    EPISODE_STEPS,
    LEFT,
    MAIN_ENGINE_POWER,
    NOOP,
    RIGHT,
    SIDE_ENGINE_POWER,
    TiltLanderEnv,
    _gym_ll,
)
from domains.lander.render import FRAME_H, FRAME_W


def _angles(env, action, seed, steps):
    env.reset(seed=seed)
    out = []
    for _ in range(steps):
        _, _, term, trunc, info = env.step(action)
        out.append(info["angle"])
        if term or trunc:
            break
    return np.array(out)


def test_registered_and_passes_gymnasium_checker():
    env = gym.make("ase/TiltLander-v0", render_mode="rgb_array")
    assert isinstance(env.unwrapped, TiltLanderEnv)
    check_env(env.unwrapped, skip_render_check=False)
    env.reset(seed=0)
    assert env.render().shape == (FRAME_H, FRAME_W, 3)


def test_study_constants_live_in_a_private_copy_of_gym_not_in_gym():
    assert (_gym_ll.MAIN_ENGINE_POWER, _gym_ll.SIDE_ENGINE_POWER, _gym_ll.INITIAL_RANDOM) == (MAIN_ENGINE_POWER, SIDE_ENGINE_POWER, 250.0)
    assert (MAIN_ENGINE_POWER, SIDE_ENGINE_POWER) == (5.0, 0.02)
    assert (gym_ll.MAIN_ENGINE_POWER, gym_ll.SIDE_ENGINE_POWER, gym_ll.INITIAL_RANDOM) == (13.0, 0.6, 1000.0)
    assert issubclass(TiltLanderEnv, _gym_ll.LunarLander) and _gym_ll is not gym_ll


def test_terrain_is_flat():
    env = TiltLanderEnv()
    for seed in range(3):
        env.reset(seed=seed)
        edges = [f.shape.vertices for f in env.moon.fixtures]
        assert len(edges) == 1
        (x0, y0), (x1, y1) = edges[0]
        assert y0 == y1 == pytest.approx(env.helipad_y) and x0 == 0 and x1 > 19


def test_side_thrusters_turn_the_lander_and_the_main_engine_fires_by_itself():
    env = TiltLanderEnv()
    for seed in range(3):
        none, left, right = (_angles(env, a, seed, 60) for a in (NOOP, LEFT, RIGHT))
        assert left[-1] > none[-1] + 0.05  # left thruster: counter-clockwise, the angle grows
        assert right[-1] < none[-1] - 0.05
    env.reset(seed=0)
    for _ in range(30):
        env.step(NOOP)
    free_fall = -10.0 * 30 / 50  # m/s after 30 physics steps of 1/50 s without an engine
    assert env.lander.linearVelocity.y > 0.6 * free_fall


def test_episode_ends_at_touchdown_or_after_150_steps():
    env = TiltLanderEnv()
    lengths = []
    for seed in range(5):
        env.reset(seed=seed)
        for t in range(1, EPISODE_STEPS + 1):  # noqa: B007 (t is read after the loop: the episode's length)
            _, _, term, trunc, info = env.step(NOOP)
            if term or trunc:
                break
        assert term and info["touchdown"] and not info["airborne"]
        assert set(info) >= {"landed", "crashed", "out_of_bounds", "angle", "t"}
        lengths.append(t)
    assert 90 < np.mean(lengths) < 140  # the paper: touchdown typically after ~115 steps
    short = TiltLanderEnv(max_steps=20)
    short.reset(seed=0)
    for _ in range(20):
        _, _, term, trunc, _ = short.step(NOOP)
    assert trunc and not term


def test_seeded_episodes_repeat_and_the_push_is_drawn_both_ways():
    env = TiltLanderEnv()
    np.testing.assert_array_equal(_angles(env, NOOP, 7, 50), _angles(env, NOOP, 7, 50))
    # rendering (gym's exhaust particles) changes nothing in the physics
    np.testing.assert_array_equal(_angles(env, LEFT, 5, 130), _angles(TiltLanderEnv(render_mode="rgb_array"), LEFT, 5, 130))
    signs = set()
    for seed in range(12):
        env.reset(seed=seed)
        env.step(NOOP)
        signs.add(np.sign(env.lander.linearVelocity.x))
    assert signs == {-1.0, 1.0}


def test_reset_info_and_invalid_actions():
    env = TiltLanderEnv()
    obs, info = env.reset(seed=0)
    assert obs.shape == (8,) and info["airborne"] and info["t"] == 0
    assert info["angle"] == pytest.approx(float(obs[4]), abs=1e-6)
    with pytest.raises(ValueError):
        env.step(3)
    _, info = env.reset(seed=0, options={"practice": True})
    assert env.practice and "landed" not in info
