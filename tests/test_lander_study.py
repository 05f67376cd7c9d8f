"""The lander's study hooks (domains.base.StudySupport): stored model versions, the fit, the bound screen."""

import math

import numpy as np
import pytest

from assistant.loop import run_episode
from domains.base import Demo
from domains.lander.env import TiltLanderEnv
from domains.lander.render import render_screen
from domains.registry import get_domain


@pytest.fixture(scope="module")
def study():
    return get_domain("lander").study


def test_fit_then_ase_from_the_stored_version(study):
    env, rng = TiltLanderEnv(), np.random.default_rng(0)
    user = study.make_participant(rng, {"user": "half"})
    demos = []
    for seed in range(10):
        ep = run_episode(env, study.make_assistant("unassisted", rng, None, {}), user, seed=seed, measure=study.measure)
        demos.append(Demo(ep.shown, ep.actions, None))
    fit = study.fit_user_model(demos, {}, 0)
    assert fit["params"]["theta"][1] == pytest.approx(1 / math.pi, rel=0.1) and fit["losses"]
    assert set(fit["params"]["policy"]) == {"threshold", "temperature", "lapse"}
    a, b = (study.make_assistant("ase", np.random.default_rng(k), fit["params"], {}) for k in (1, 2))
    assert a.reset(None, {"angle": 0.1}) == b.reset(None, {"angle": 0.1}) == pytest.approx(0.2, rel=0.1)
    assert study.make_assistant("ase", rng, None, {}).reset(None, {"angle": 0.1}) == pytest.approx(0.1, abs=1e-3)
    assert study.task_question(None, rng) is None and study.learning_conditions == ("ase",)


def test_screen_draws_the_bound_env(study):
    env = TiltLanderEnv()
    env.reset(seed=0)
    screen = study.make_screen({}, True)
    with pytest.raises(RuntimeError):
        screen.frame(0.1)
    np.testing.assert_array_equal(screen.bind(env).frame(0.1), render_screen(env, 0.1, practice=True))
    np.testing.assert_array_equal(study.make_screen({}, False, env=env).frame(-0.2), render_screen(env, -0.2))
