"""FrozenLake in fog: cross gymnasium's frozen lake to the goal from foggy reports of
where you are. The report names the true cell, or (with probability
``fog``) one of its neighbours. The assistant sees the true cell and chooses which report
to show among those the fog could have given. The simulated participant, lost in the fog,
doubts their own moves and ignores reports of the lake's rightmost column (theta = 0
there: ASE learns theta from their moves).
"""

from __future__ import annotations

from typing import Literal

import gymnasium as gym
import numpy as np
from gymnasium.envs.toy_text.frozen_lake import MAPS, FrozenLakeEnv
from pydantic import Field

from domains.base import AnalysisSpec, Controls
from domains.kinds.tabular import GridScreen, TabularDomain, TabularOptions, TabularSpec, exact_evidence

LEFT, DOWN, RIGHT, UP = range(4)
COLORS = {b"S": (200, 225, 245), b"F": (200, 225, 245), b"H": (30, 60, 110), b"G": (46, 170, 80)}


class FogOptions(TabularOptions):
    map_name: Literal["4x4", "8x8"] = Field("4x4", description="gymnasium's map")
    is_slippery: bool = Field(False, description="the ice is slippery: a move may go sideways (gymnasium's default is true)")
    fog: float = Field(0.6, ge=0.0, le=1.0, description="probability that the report names a neighbour of the true cell")
    max_steps: int = Field(30, ge=1, strict=True, description="steps per episode")
    blind_columns: int = Field(
        1,
        ge=0,
        le=8,
        strict=True,
        description="theta weighs the reports of this many rightmost columns (the part a participant may ignore)",
    )
    user_dyn_smoothing: float = Field(0.5, ge=0.0, le=1.0, description="the user model's doubt in its own moves (dynamics noise)")
    start: Literal["corner", "anywhere"] = Field("corner", description="corner: gymnasium's start; anywhere: any frozen cell")


def neighbours(cell: int, side: int) -> list[int]:
    y, x = divmod(cell, side)
    return [ny * side + nx for nx, ny in ((x - 1, y), (x + 1, y), (x, y - 1), (x, y + 1)) if 0 <= nx < side and 0 <= ny < side]


class FoggyLake(gym.Env):
    """FrozenLake whose observation is a foggy report of the cell (``info["state"]`` is the true one)."""

    def __init__(self, options: FogOptions | None = None):
        options = options or FogOptions()
        self.lake = FrozenLakeEnv(map_name=options.map_name, is_slippery=options.is_slippery)
        self.fog, self.max_steps, self.side = options.fog, options.max_steps, len(MAPS[options.map_name])
        self.starts = np.flatnonzero(np.isin(self.lake.desc.flatten(), [b"S", b"F"])) if options.start == "anywhere" else [0]
        self.observation_space, self.action_space = self.lake.observation_space, self.lake.action_space

    def _answer(self, cell: int):
        near = neighbours(cell, self.side)
        report = int(self.np_random.choice(near)) if self.np_random.random() < self.fog else cell
        kind = self.lake.desc.flat[cell]
        return report, {
            "state": cell,
            "task": 0,
            "admissible": sorted([cell, *near]),
            "t": self.t,
            "success": kind == b"G",
            "failed": kind == b"H",
        }

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.lake.reset(seed=int(self.np_random.integers(2**31)))
        self.lake.s, self.t = int(self.np_random.choice(self.starts)), 0
        return self._answer(self.lake.s)

    def step(self, action):
        cell, reward, terminated, _, _ = self.lake.step(int(action))
        self.t += 1
        report, info = self._answer(int(cell))
        return report, float(reward), bool(terminated), (not terminated) and self.t >= self.max_steps, info


class FrozenLakeFog(TabularDomain):
    name = "frozenlake_fog"
    description = "FrozenLake with a foggy position report"
    env_id = "frozenlake_fog/FoggyLake-v0"
    env_entry_point = "frozenlake_fog.plugin:FoggyLake"
    controls = Controls(keys={"a": LEFT, "s": DOWN, "d": RIGHT, "w": UP}, legend={"W": "up", "A": "left", "S": "down", "D": "right"})
    Options = FogOptions
    analysis = AnalysisSpec(
        measures=("success", "steps", "failed", "belief_true"), labels={"success": "reached the goal", "failed": "fell into a hole"}
    )

    def spec(self, options: FogOptions) -> TabularSpec:
        lake = FrozenLakeEnv(map_name=options.map_name, is_slippery=options.is_slippery)
        n, side, kinds = lake.observation_space.n, len(MAPS[options.map_name]), lake.desc.flatten()
        transition = np.zeros((4, n, n))
        for s, moves in lake.P.items():
            for a, outcomes in moves.items():
                for p, s2, _, _ in outcomes:
                    transition[a, s, s2] += p
        observation = np.zeros((n, n))  # p(report | cell): the fog's, as the env draws it
        for s in range(n):
            near = neighbours(s, side)
            observation[s, s] = 1 - options.fog
            observation[s, near] += options.fog / len(near)
        rewards = np.select([kinds == b"G", kinds == b"H"], [30.0, -30.0], -6.0)  # a step cost outweighs wandering's entropy
        starts = np.isin(kinds, [b"S", b"F"]) if options.start == "anywhere" else np.arange(n) == 0
        return TabularSpec(
            transition,
            observation,
            rewards,
            horizon=options.max_steps,
            initial=starts / starts.sum(),
            terminal=np.isin(kinds, [b"G", b"H"]),
            evidence=exact_evidence(n),
            weighted=np.flatnonzero(np.arange(n) % side >= side - options.blind_columns),
            admissible=lambda info: info["admissible"],
            xy=np.array([(s % side, s // side) for s in range(n)]),
            dyn_smoothing=options.user_dyn_smoothing,
        )

    def make_env(self, options: FogOptions):
        return FoggyLake(options)

    def make_screen(self, options: FogOptions, practice: bool) -> GridScreen:
        desc = FrozenLakeEnv(map_name=options.map_name).desc
        side = len(desc)
        colors = np.array([[COLORS[c] for c in row] for row in desc], np.uint8)
        return GridScreen(
            colors,
            lambda shown: (int(shown) % side, int(shown) // side),
            lambda shown: "The fog says you are at the orange ring. Reach the green goal.",
        )


PLUGIN = FrozenLakeFog()
