"""`ase/IndoorNav-v0`: walk to a goal pose on a generated floor, told now and then about one thing in view."""

from __future__ import annotations

import gymnasium as gym
from gymnasium import spaces

from domains.indoor.floorplan import N_CATEGORIES
from domains.indoor.render import render_screen
from domains.indoor.reports import NOTHING, bits, categories_of  # noqa: F401  (re-exported)
from domains.indoor.world import N_ACTIONS, IndoorWorld

EPISODE_STEPS = 100  # the paper's T for Habitat navigation
OBS_EVERY = 5  # one report every 5 actions (the original code; the paper does not say)


class IndoorNavEnv(gym.Env):
    """The true world of the paper's Q3 experiment, on a generated floor.

    **State**: a pose (walkable cell, heading), 1,640 of them on the default floor
    (`domains.indoor.world`). **Actions** (``Discrete(4)``): turn left, turn right, move
    forward (blocked by walls and furniture), stay. **Observations**: a set of object
    categories, as a bit mask (``Discrete(2**34)``, the paper's power set of the 34
    categories). The environment's own (ambient) observation is one visible category drawn
    in proportion to the share of the view it fills, on every ``obs_every``-th step (t = 0,
    5, 10, ...), and the empty set (0, "nothing said") on the others.

    **Task**: a goal pose, drawn uniformly with the start (at a different cell), both in
    ``info["task"]`` / ``options={"start": s, "goal": g}``. **Reward**: -1 per step that
    does not reach the goal. **Termination**: at the goal pose; **truncation**: after
    ``max_steps`` (100) steps.

    ``info``: ``state``, ``task``, ``visible_bits`` and ``visible`` (everything in view:
    what the assistant's camera sees, every step), ``report`` (whether the user is told
    something this step), ``distance`` (floor distance to the goal's cell over the
    start's), ``at_goal``, ``t``.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(
        self, render_mode: str | None = None, world: IndoorWorld | None = None, max_steps: int = EPISODE_STEPS, obs_every: int = OBS_EVERY
    ):
        self.world = world or IndoorWorld()
        self.max_steps = int(max_steps)
        self.obs_every = int(obs_every)
        self.render_mode = render_mode
        self.observation_space = spaces.Discrete(2**N_CATEGORIES)
        self.action_space = spaces.Discrete(N_ACTIONS)
        self.state = self.goal = self.start = self.t = 0
        self.last_obs = NOTHING

    def _report_now(self) -> bool:
        return self.t % self.obs_every == 0

    def _observe(self) -> int:
        if not self._report_now():
            return NOTHING
        p = self.world.obs_prob[self.state]
        return 1 << int(self.np_random.choice(len(p), p=p))

    def _info(self) -> dict:
        w = self.world
        return {
            "state": self.state,
            "task": self.goal,
            "visible_bits": int(w.visible_bits[self.state]),
            "visible": w.visible(self.state),
            "report": self._report_now(),
            "distance": w.distance(self.state, self.goal) / max(1, w.distance(self.start, self.goal)),
            "at_goal": self.state == self.goal,
            "t": self.t,
        }

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        options = options or {}
        n = self.world.n_states
        while True:
            start, goal = (int(v) for v in self.np_random.integers(0, n, size=2))
            if self.world.distance(start, goal) > 0:
                break
        self.start = int(options.get("start", start))
        self.goal = int(options.get("goal", goal))
        if self.world.distance(self.start, self.goal) == 0:
            raise ValueError("start and goal must be at different cells")
        self.state, self.t = self.start, 0
        self.last_obs = self._observe()
        return self.last_obs, self._info()

    def step(self, action):
        if not self.action_space.contains(action):
            raise ValueError(f"invalid action {action!r}; expected one of 0..{N_ACTIONS - 1}")
        self.state = int(self.world.next_state[int(action), self.state])
        self.t += 1
        terminated = self.state == self.goal
        self.last_obs = self._observe()
        reward = 0.0 if terminated else -1.0
        return self.last_obs, reward, terminated, self.t >= self.max_steps and not terminated, self._info()

    def render(self):
        if self.render_mode == "rgb_array":
            return render_screen(self.world, self.goal, self.last_obs)
        return None
