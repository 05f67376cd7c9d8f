"""`ase/GridNav-v0`: navigate to a goal pose from text reports of the object in front."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from domains.gridnav.render import render_screen
from domains.gridnav.world import GridWorld

EPISODE_STEPS = 25
GOAL_REWARD = 10.0


class GridNavEnv(gym.Env):
    """The true world. Observations are the ambient object report (an index into 78).

    The task is a goal pose, given in ``info["task"]`` at reset (or chosen with
    ``options={"goal": s, "start": s}``). Start and goal are at different positions so the
    normalised distance is defined. Reward 10 on reaching the goal pose. With
    ``end_at_goal`` the episode terminates there, as the original code did; without it, it
    goes on (reward 10 on every step spent at the goal) until it is truncated after 25
    steps. The domain's option ``end_at_goal`` (default on) is what studies and simulations
    use (`GridNavPlugin.make_env`); the bare env keeps the old behaviour by default, for
    callers that drive it with a fixed number of steps.
    ``info["visible"]`` lists everything in front: what the assistant sees.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(
        self, render_mode: str | None = None, world: GridWorld | None = None, max_steps: int = EPISODE_STEPS, end_at_goal: bool = False
    ):
        self.world = world or GridWorld()
        self.max_steps = max_steps
        self.end_at_goal = bool(end_at_goal)
        self.render_mode = render_mode
        self.observation_space = spaces.Discrete(self.world.n_obs)
        self.action_space = spaces.Discrete(self.world.n_actions)
        self.state = 0
        self.goal = 0
        self.start = 0
        self.t = 0
        self.last_obs = 0

    def _sample_pose_pair(self) -> tuple[int, int]:
        while True:
            start, goal = (int(v) for v in self.np_random.integers(0, self.world.n_states, size=2))
            if self.world.cell_distance(start, goal) > 0:
                return start, goal

    def _observe(self) -> int:
        return int(self.np_random.choice(self.world.visible(self.state)))

    def _info(self) -> dict:
        d0 = self.world.cell_distance(self.start, self.goal)
        return {
            "state": self.state,
            "task": self.goal,
            "visible": self.world.visible(self.state),
            "distance": self.world.cell_distance(self.state, self.goal) / d0,
            "at_goal": self.state == self.goal,
            "t": self.t,
        }

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        options = options or {}
        start, goal = self._sample_pose_pair()
        self.start = int(options.get("start", start))
        self.goal = int(options.get("goal", goal))
        if self.world.cell_distance(self.start, self.goal) == 0:
            raise ValueError("start and goal must be at different positions")
        self.state, self.t = self.start, 0
        self.last_obs = self._observe()
        return self.last_obs, self._info()

    def step(self, action):
        if not self.action_space.contains(action):
            raise ValueError(f"invalid action {action!r}; expected one of 0..{self.world.n_actions - 1}")
        self.state = self.world.next_state(self.state, int(action))
        self.t += 1
        reward = GOAL_REWARD if self.state == self.goal else 0.0
        self.last_obs = self._observe()
        terminated = self.end_at_goal and self.state == self.goal
        return self.last_obs, reward, terminated, (not terminated) and self.t >= self.max_steps, self._info()

    def render(self):
        if self.render_mode == "rgb_array":
            return render_screen(self.world, self.goal, self.last_obs)
        return None


def reward_table(world: GridWorld) -> np.ndarray:
    """[G, S'] reward on arriving at s' with goal g (the identity times the goal reward)."""
    return GOAL_REWARD * np.eye(world.n_states)
