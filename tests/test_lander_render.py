"""The participant's screen: body blended into the sky, the indicator at the shown angle."""

import math

import numpy as np
import pytest

from domains.lander.env import NOOP, SCALE, TiltLanderEnv
from domains.lander.render import BODY_FILL, FRAME_H, FRAME_W, SKY, blend, render_screen
from domains.registry import get_plugin


@pytest.fixture(scope="module")
def env():
    e = TiltLanderEnv(render_mode="rgb_array")
    e.reset(seed=2)
    for _ in range(40):
        e.step(NOOP)
    return e


def _red(frame):
    r, g, b = (frame[..., i].astype(int) for i in range(3))
    return (r > 180) & (g < 90) & (b < 90)


def _centre_px(env):
    x, y = env.lander.position
    return x * SCALE, FRAME_H - y * SCALE


def _needle_angle(frame, env):
    ys, xs = np.nonzero(_red(frame))
    cx, cy = _centre_px(env)
    far = np.argmax((xs - cx) ** 2 + (ys - cy) ** 2)  # the needle's tip
    return math.atan2(-(xs[far] - cx), cy - ys[far])  # 0 = straight up, counter-clockwise positive


@pytest.mark.parametrize("shown", [-1.2, -0.3, -0.05, 0.0, 0.1, 0.5, 1.4])
def test_indicator_is_drawn_at_the_shown_angle(env, shown):
    frame = render_screen(env, shown)
    assert frame.shape == (FRAME_H, FRAME_W, 3) and frame.dtype == np.uint8
    assert _red(frame).sum() > 200  # clearly visible: a 2-unit needle, 5 px wide
    assert _needle_angle(frame, env) == pytest.approx(shown, abs=0.04)


def test_indicator_is_visible_from_the_first_frame():
    e = TiltLanderEnv()
    e.reset(seed=0)
    frame = render_screen(e, 0.0)
    ys, _ = np.nonzero(_red(frame))
    assert ys.min() >= 0 and _red(frame).sum() > 200 and _needle_angle(frame, e) == pytest.approx(0.0, abs=0.04)


def test_body_is_blended_into_the_background_except_in_practice(env):
    study, practice = render_screen(env, 0.3), render_screen(env, 0.3, practice=True)
    body_colour = np.all(practice == np.array(BODY_FILL, dtype=np.uint8), axis=-1)
    assert body_colour.sum() > 300  # practice: the body in gym's colours
    assert not np.any(np.all(study == np.array(BODY_FILL, dtype=np.uint8), axis=-1))
    dim = np.all(study == np.array(blend(BODY_FILL), dtype=np.uint8), axis=-1)
    assert dim.sum() > 300  # study: the same body at 0.1 of its colour over the sky
    expected = 0.1 * np.array(BODY_FILL) + 0.9 * np.array(SKY)
    assert np.abs(np.array(blend(BODY_FILL)) - expected).max() <= 0.5
    # only the indicator and the body differ between two indicator angles
    other = render_screen(env, -0.3)
    changed = np.any(study != other, axis=-1)
    assert np.all(_red(study) | _red(other) | ~changed | dim)


def test_env_render_and_domain_renderer_agree(env):
    np.testing.assert_array_equal(env.render(), render_screen(env, env.angle, practice=env.practice))
    plugin = get_plugin("lander")
    screen = plugin.make_screen(plugin.options({}), True)
    screen.bind(env)
    np.testing.assert_array_equal(screen.frame(0.2), render_screen(env, 0.2, practice=True, dead_zone=0.1))  # the default's dead zone
    half = render_screen(env, 0.2, scale=0.5)
    assert half.shape == (round(FRAME_H * 0.5), round(FRAME_W * 0.5), 3)


def test_dead_zone_shrinks_the_needle_toward_level(env):
    assert _needle_angle(render_screen(env, 0.08, dead_zone=0.1), env) == pytest.approx(0.0, abs=0.04)
    assert _needle_angle(render_screen(env, 0.5, dead_zone=0.1), env) == pytest.approx(0.4, abs=0.04)
