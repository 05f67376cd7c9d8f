"""`ase/TiltLander-v0`: gymnasium's LunarLander adapted as in the paper's tilt study.

The adaptation (paper section 4.2.2 and its appendix; numbers from the original study):

- gymnasium's own physics with the study's constants: main engine power 5 (gym: 13), side
  engine power 0.02 (gym: 0.6), initial random force 250 (gym: 1000), plus an initial push
  of (+-300, 50) whose sign is drawn per episode. gym reads these constants as module
  globals, so rather than copying its source or patching its installed module (which the
  original code did, by hand), we execute gym's ``lunar_lander.py`` a second time as a
  private module, set the constants there, and subclass its ``LunarLander``. Gym's own
  module and any stock ``LunarLander`` in the process are untouched.
- flat terrain at gym's helipad height (gym draws a random skyline).
- the main engine fires automatically while airborne; the player only has the side
  thrusters: action 0 = none, 1 = left thruster (turns the lander counter-clockwise, the
  angle grows), 2 = right thruster (clockwise, the angle shrinks).
- the episode ends when the lander first touches the ground (legs or hull), leaves the
  screen, or after 150 steps. Each step is gym's 1/50 s of physics; the study plays it at
  15 steps/s, so an episode lasts up to 10 s on screen and touches down after ~115 steps.

Observations stay gym's 8-vector (angle at index 4). ``info`` adds the true ``angle``
(what the assistant sees and shows, or not), ``airborne`` and, once over, how it ended.
"""

from __future__ import annotations

import math

import numpy as np
from gymnasium import spaces
from gymnasium.utils import EzPickle

from domains.lander.actions import ACTION_NAMES, LEFT, NOOP, RIGHT  # noqa: F401  (re-exported)
from domains.lander.physics import (  # noqa: F401  (re-exported)
    INITIAL_RANDOM,
    MAIN_ENGINE_POWER,
    SCALE,
    SIDE_ENGINE_POWER,
    VIEWPORT_H,
    VIEWPORT_W,
    WORLD_H,
    WORLD_W,
    _gym_ll,
)
from domains.lander.render import render_screen

INITIAL_PUSH = (300.0, 50.0)  # (+-x, y) force on the first step; the x sign is drawn
EPISODE_STEPS = 150
STEPS_PER_SECOND = 15
LANDING_TILT = 0.2  # |angle| (rad) below which a touchdown on the legs counts as a landing

_LATERAL = {NOOP: 0.0, LEFT: -1.0, RIGHT: 1.0}  # gym's continuous side-engine command per action


class TiltLanderEnv(_gym_ll.LunarLander):
    """The true world of the tilt study (see the module docstring).

    ``render_mode="rgb_array"`` renders the participant's screen with the indicator at the
    true angle (the unassisted view); studies draw the participant's frame with the angle its
    assistant chose (`domains.lander.plugin.LanderScreen`). ``reset(options={"practice": True})`` makes ``render()`` show the body
    normally, as in practice episodes.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": STEPS_PER_SECOND}

    def __init__(self, render_mode: str | None = None, max_steps: int = EPISODE_STEPS):
        super().__init__(render_mode=None, continuous=True)
        EzPickle.__init__(self, render_mode=render_mode, max_steps=max_steps)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']}, got {render_mode!r}")
        # gym adds exhaust particles when a render mode is set: decoration only, they never
        # touch the lander (trajectories are identical with and without; tested)
        self.render_mode = render_mode
        self.max_steps = int(max_steps)
        self.action_space = spaces.Discrete(3)
        self.t = 0
        self.practice = False
        self._resetting = False
        self._outcome: dict = {}

    # -- gym API ---------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        self._resetting = True
        try:
            obs, _ = super().reset(seed=seed)  # world, lander, random force, one physics step
        finally:
            self._resetting = False
        self._flatten_terrain()
        sign = 1.0 if self.np_random.random() < 0.5 else -1.0
        self.lander.ApplyForceToCenter((sign * INITIAL_PUSH[0], INITIAL_PUSH[1]), True)
        self.t = 0
        self.practice = bool((options or {}).get("practice", False))
        self._outcome = {}
        return obs, self._info()

    def step(self, action):
        if self._resetting:  # gym's reset takes its first physics step through self.step
            return super().step(action)
        if not self.action_space.contains(action):
            raise ValueError(f"invalid action {action!r}; expected 0 (none), 1 (left) or 2 (right)")
        main = 1.0 if self.airborne else -1.0
        obs, reward, terminated, _, _ = super().step(np.array([main, _LATERAL[int(action)]], dtype=np.float32))
        self.t += 1
        crashed = bool(self.game_over)
        out = bool(abs(obs[0]) >= 1.0)
        touchdown = crashed or not self.airborne
        terminated = bool(terminated or touchdown or out)
        if terminated:
            angle = self.angle
            self._outcome = {
                "touchdown": touchdown,
                "crashed": crashed,
                "out_of_bounds": out,
                "landed": touchdown and not crashed and not out and abs(angle) < LANDING_TILT,
            }
        truncated = (not terminated) and self.t >= self.max_steps
        return obs, float(reward), terminated, truncated, self._info()

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        return render_screen(self, self.angle, practice=self.practice)

    # -- helpers ---------------------------------------------------------------------
    @property
    def angle(self) -> float:
        """The lander's true tilt in radians, wrapped to [-pi, pi) (positive: counter-clockwise)."""
        return float((self.lander.angle + math.pi) % (2 * math.pi) - math.pi)

    @property
    def airborne(self) -> bool:
        return not (self.legs[0].ground_contact or self.legs[1].ground_contact or self.game_over)

    def _flatten_terrain(self) -> None:
        """Replace gym's random skyline with flat ground at the helipad height."""
        for fixture in list(self.moon.fixtures):
            self.moon.DestroyFixture(fixture)
        y = self.helipad_y
        self.moon.CreateEdgeFixture(vertices=[(0.0, y), (WORLD_W, y)], density=0, friction=0.1)
        self.sky_polys = [[(0.0, y), (WORLD_W, y), (WORLD_W, WORLD_H), (0.0, WORLD_H)]]

    def _info(self) -> dict:
        return {"angle": self.angle, "airborne": self.airborne, "t": self.t, **self._outcome}
