"""The tabular kind (domains/kinds/tabular.py): spec checks, its env, belief map and fit."""

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from assistant.loop import run_episode
from domains.base import AssistantContext, Controls, Demo
from domains.kinds.tabular import GridScreen, TabularDomain, TabularEnv, TabularSpec


def corridor(n: int = 6) -> TabularSpec:
    """A corridor: left/right moves, a report of the cell that is wrong half the time."""
    trans = np.zeros((2, n, n))
    for s in range(n):
        trans[0, s, max(s - 1, 0)] = trans[1, s, min(s + 1, n - 1)] = 1.0
    obs = np.full((n, n), 0.5 / (n - 1)) + np.eye(n) * (0.5 - 0.5 / (n - 1))
    return TabularSpec(trans, obs, rewards=np.eye(n)[[1, n - 2]] * 40 - 4, horizon=12, terminal=np.eye(n, dtype=bool)[[1, n - 2]])


class Corridor(TabularDomain):
    name, description, env_id = "corridor", "a corridor", "test/Corridor-v0"
    controls = Controls(keys={"a": 0, "d": 1}, legend={"A": "left", "D": "right"})

    def spec(self, options):
        return corridor()

    def make_screen(self, options, practice):
        return GridScreen(np.full((1, 6, 3), 200, np.uint8), lambda shown: (int(shown), 0))


def test_spec_refuses_bad_arrays_naming_the_field():
    good = corridor()
    with pytest.raises(ValueError, match="TabularSpec.transition"):
        TabularSpec(good.transition * 2, good.observation, good.rewards, 5)
    with pytest.raises(ValueError, match="TabularSpec.observation"):
        TabularSpec(good.transition, good.observation[:3], good.rewards, 5)
    with pytest.raises(ValueError, match="TabularSpec.rewards"):
        TabularSpec(good.transition, good.observation, np.zeros(4), 5)


def test_env_belief_map_and_question():
    plugin = Corridor()
    options = plugin.options({})
    check_env(TabularEnv(corridor()), skip_render_check=True)
    env = plugin.make_env(options)
    a = plugin.conditions()["naive_ase"].make(AssistantContext(options, np.random.default_rng(0)))
    user = plugin.simulated_users()["bayes"].make(options, plugin.simulated_users()["bayes"].Options(), np.random.default_rng(1))
    ep = run_episode(env, a, user, seed=3, measure=plugin.measures)
    image = plugin.draw_beliefs(options, *a.beliefs(), env._info())
    assert image.dtype == np.uint8 and image.shape[2] == 3
    assert plugin.task_question(ep.task, np.random.default_rng(0), options).values[0] in (0, 1)
    assert set(plugin.episode_measures([s.measures for s in ep.steps])) == {"success", "failed", "steps", "belief_true"}


@pytest.mark.parametrize("theta", [0.0, 1.0])
def test_fit_recovers_the_users_theta(theta):
    plugin = Corridor()
    options = plugin.options({})
    users = plugin.simulated_users()
    demos = []
    for seed in range(60):
        user = users["bayes"].make(options, users["bayes"].Options(theta=theta, dyn_smoothing=0.1), np.random.default_rng(seed))
        ep = run_episode(plugin.make_env(options), plugin.conditions()["unassisted"].make(None), user, seed=seed)
        demos.append(Demo(ep.shown, ep.actions, ep.task))
    fitted = plugin.user_model.fit(demos, options, seed=0).params["theta"]
    assert abs(fitted - theta) < 0.3, fitted
