"""The lander through the one step loop: headless (VirtualClock) and real time at 15 steps/s, with held keys."""

import subprocess
import sys
import time

import numpy as np

from assistant.loop import RealTimeClock, VirtualClock, run_episode
from domains.lander import USERS
from domains.lander.actions import LEFT, NOOP, RIGHT
from domains.lander.env import TiltLanderEnv
from domains.lander.experiment import episode_summary, step_measures
from domains.lander.users import USERS as USER_NAMES
from domains.lander.users import simulated_user
from domains.registry import available_domains, get_domain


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
    domain = get_domain("lander")
    assert domain.env_id == "ase/TiltLander-v0" and domain.conditions == ("unassisted", "ase")
    c = domain.controls
    assert c.realtime and c.rate_hz == 15 and c.idle_action == NOOP
    assert c.keys == {"ArrowLeft": LEFT, "ArrowRight": RIGHT}
    assert USERS == USER_NAMES
    assert isinstance(domain.make_env(), TiltLanderEnv)


def test_package_import_stays_light():
    code = "import sys, domains.lander; print(sorted(m for m in ('Box2D', 'torch', 'PIL') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_headless_episode_with_a_simulated_user():
    env = TiltLanderEnv()
    ase = get_domain("lander").extras["make_assistant"]("unassisted")
    user = simulated_user("unbiased", np.random.default_rng(0))
    ep = run_episode(env, ase, user, seed=3, clock=VirtualClock(), measure=step_measures)
    assert 50 < len(ep.steps) <= 150
    assert all(isinstance(s, float) for s in ep.shown)
    assert all(s.shown == s.measures["angle"] for s in ep.steps)  # unassisted: indicator at the true angle
    assert ep.steps[-1].measures["touchdown"] and "perceived" in ep.steps[0].measures
    summary = episode_summary(ep)
    assert set(summary) >= {"tilt_mean", "tilt_at_80", "landed"} and summary["tilt_mean"] >= 0


def test_real_time_episode_at_15_steps_per_second_with_held_keys():
    domain = get_domain("lander")
    env = TiltLanderEnv(max_steps=9)
    player = HeldKeys(domain.controls, ["ArrowLeft"] * 3 + [None] * 3 + ["ArrowRight"] * 3)
    start = time.monotonic()
    ep = run_episode(env, domain.extras["make_assistant"]("ase"), player, seed=1, clock=RealTimeClock(domain.controls.rate_hz), measure=step_measures)
    elapsed = time.monotonic() - start
    assert ep.actions == [LEFT] * 3 + [NOOP] * 3 + [RIGHT] * 3
    assert elapsed >= 8 / 15 - 0.02  # nine ticks at 15/s: the first at once, then 1/15 s apart
    gaps = np.diff(player.tick_times)
    assert np.all(gaps > 1 / 15 - 0.01)
    # the same seed and keys headless give the same trajectory: the clock only paces the loop
    replay = HeldKeys(domain.controls, player.schedule)
    again = run_episode(TiltLanderEnv(max_steps=9), domain.extras["make_assistant"]("ase"), replay, seed=1, clock=VirtualClock(), measure=step_measures)
    assert [s.measures["angle"] for s in again.steps] == [s.measures["angle"] for s in ep.steps]
