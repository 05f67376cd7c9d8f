"""The lander through the one step loop: headless (VirtualClock) and real time at 15 steps/s, with held keys."""

import subprocess
import sys
import time

import numpy as np

from assistant.loop import RealTimeClock, VirtualClock, run_episode
from domains.base import AssistantContext
from domains.lander.actions import LEFT, NOOP, RIGHT
from domains.lander.env import TiltLanderEnv
from domains.lander.users import simulated_user
from domains.registry import available_domains, get_plugin


def _assistant(plugin, condition):
    options = plugin.options({})
    family = plugin.user_model
    model = family.load(family.initial(options), options) if plugin.conditions()[condition].learns else None
    return plugin.conditions()[condition].make(AssistantContext(options, np.random.default_rng(0), model))


class HeldKeys:
    """A stand-in for a browser participant: the action is whatever key is held when the clock ticks."""

    def __init__(self, controls, schedule):
        self.controls, self.schedule, self.t = controls, schedule, 0
        self.tick_times: list[float] = []
        self.seen: list[float] = []

    def reset(self, task):
        self.t = 0

    def act(self, shown):
        self.tick_times.append(time.monotonic())
        self.seen.append(shown)
        key = self.schedule[self.t % len(self.schedule)]
        self.t += 1
        return self.controls.keys.get(key, self.controls.idle_action) if key else self.controls.idle_action


def test_domain_is_registered_with_real_time_controls():
    assert "lander" in available_domains()
    plugin = get_plugin("lander")
    assert plugin.env_id == "ase/TiltLander-v0" and plugin.condition_names() == ("unassisted", "ase")
    c = plugin.controls
    assert c.realtime and c.rate_hz == 15 and c.idle_action == NOOP
    assert c.keys == {"ArrowLeft": LEFT, "ArrowRight": RIGHT}
    assert isinstance(plugin.make_env(plugin.options({})), TiltLanderEnv)


def test_package_import_stays_light():
    code = "import sys, domains.lander.plugin; print(sorted(m for m in ('Box2D', 'torch', 'PIL') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_headless_episode_with_a_simulated_user():
    plugin = get_plugin("lander")
    user = simulated_user("unbiased", np.random.default_rng(0))
    ep = run_episode(TiltLanderEnv(), _assistant(plugin, "unassisted"), user, seed=3, clock=VirtualClock(), measure=plugin.measures)
    assert 50 < len(ep.steps) <= 150
    assert all(isinstance(s, float) for s in ep.shown)
    assert all(s.shown == s.measures["angle"] for s in ep.steps)  # unassisted: indicator at the true angle
    assert ep.steps[-1].measures["touchdown"] and "perceived" in ep.steps[0].measures
    summary = plugin.episode_measures([s.measures for s in ep.steps])
    assert set(summary) >= {"tilt_mean", "tilt_at_80", "landed"} and summary["tilt_mean"] >= 0


def test_real_time_episode_at_15_steps_per_second_with_held_keys():
    plugin = get_plugin("lander")
    env = TiltLanderEnv(max_steps=9)
    player = HeldKeys(plugin.controls, ["ArrowLeft"] * 3 + [None] * 3 + ["ArrowRight"] * 3)
    start = time.monotonic()
    ep = run_episode(env, _assistant(plugin, "ase"), player, seed=1, clock=RealTimeClock(plugin.controls.rate_hz), measure=plugin.measures)
    elapsed = time.monotonic() - start
    assert ep.actions == [LEFT] * 3 + [NOOP] * 3 + [RIGHT] * 3
    assert elapsed >= 8 / 15 - 0.02  # nine ticks at 15/s: the first at once, then 1/15 s apart
    gaps = np.diff(player.tick_times)
    assert np.all(gaps > 1 / 15 - 0.01)
    # the same seed and keys headless give the same trajectory: the clock only paces the loop
    replay = HeldKeys(plugin.controls, player.schedule)
    again = run_episode(
        TiltLanderEnv(max_steps=9), _assistant(plugin, "ase"), replay, seed=1, clock=VirtualClock(), measure=plugin.measures
    )
    assert [s.measures["angle"] for s in again.steps] == [s.measures["angle"] for s in ep.steps]
