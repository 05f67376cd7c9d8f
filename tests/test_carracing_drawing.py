"""The vectorised road drawing gives gym's frames bit for bit (replay compares frame
digests), and the enlargement repeats pixels as before."""

from __future__ import annotations

import math

import numpy as np
import pytest
from gymnasium.envs.box2d.car_racing import CarRacing

from domains.carracing import drawing
from domains.carracing.env import CarRacingTask, make_delay_env
from domains.carracing.render import enlarge


def _frames(seed: int, steps: int) -> list[np.ndarray]:
    env = make_delay_env(0, steps + 1)
    obs, _ = env.reset(seed=seed)
    out = [obs["frame"]]
    for t in range(steps):
        obs, *_ = env.step((t // 6) % 3)  # none, left, right: the car turns and drives over new tiles
        out.append(obs["frame"])
    env.close()
    return out


@pytest.mark.parametrize("seed", [3, 11])
def test_the_frames_are_gyms(seed, monkeypatch):
    ours = _frames(seed, 60)
    monkeypatch.setattr(CarRacingTask, "_render_road", CarRacing._render_road)
    gyms = _frames(seed, 60)
    differ = [t for t, (a, b) in enumerate(zip(ours, gyms)) if not np.array_equal(a, b)]
    assert not differ, f"frames differ from gym's at steps {differ[:5]}"


def test_quarter_turns_take_gyms_own_path():
    assert drawing._quarter_turn(0.0) and drawing._quarter_turn(-math.pi / 2) and drawing._quarter_turn(3 * math.pi)
    assert not drawing._quarter_turn(0.1) and not drawing._quarter_turn(-2.0)


def test_enlarge_repeats_each_pixel():
    frame = np.random.default_rng(0).integers(0, 256, (96, 96, 3), dtype=np.uint8)
    for scale in (1, 5, 6):
        big = enlarge(frame, scale)
        assert big.shape == (96 * scale, 96 * scale, 3) and big.flags.writeable
        assert np.array_equal(big, np.repeat(np.repeat(frame, scale, axis=0), scale, axis=1))
