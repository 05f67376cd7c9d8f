"""What ASE knows about 2D navigation: the derived tables, and the user-model family b_theta.

theta weights how much of set (a) (unique but unknown objects) the user knows: b_init is
the assistant's own model (theta = 1, what naive ASE keeps); the fit (Eq. 5) starts from
theta = 0.5 on every call, so a version depends only on its data and seed.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from domains.gridnav.env import EPISODE_STEPS, reward_table
from domains.gridnav.world import UNKNOWN, GridWorld
from domains.kinds.tabular import FLOOR, INITIAL_THETA, TabularFamily, TabularModels, TabularSpec

ENV_SMOOTHING = FLOOR
__all__ = ["ENV_SMOOTHING", "INITIAL_THETA", "GridNavFamily", "GridNavModels", "models_for", "models_of"]


class GridNavModels(TabularModels):
    """A world's tables on the tabular kind (`domains.kinds.tabular`): soft-Q values for
    every goal (no terminal states: an episode may go on past the goal), the assistant's
    filter (it sees everything in front), what may be shown (what is in front), and the
    hypothesis space b_theta (theta weighs set (a)).

    ``dyn_smoothing`` is the user model's mixing of dynamics with uniform (0.1 in the
    paper's study, 0.2 in its simulations).
    """

    def __init__(self, world: GridWorld | None = None, dyn_smoothing: float = 0.2):
        self.world = w = world or GridWorld()
        self.dyn_smoothing = dyn_smoothing
        self._visible = w.visible_mask
        super().__init__(
            TabularSpec(
                w.trans_prob,
                w.obs_prob,
                reward_table(w),
                horizon=EPISODE_STEPS,
                initial=np.full(w.n_states, 1.0 / w.n_states),
                weighted=w.observation_indices(UNKNOWN),
                evidence=self._evidence,
                admissible=lambda info: info["visible"],
                xy=np.asarray([w.pose(s)[:2] for s in range(w.n_states)]),
                dyn_smoothing=dyn_smoothing,
            )
        )

    def _evidence(self, obs, info) -> np.ndarray:
        """The assistant sees everything in front: states with exactly that visible set."""
        seen = np.zeros(self.world.n_obs, dtype=bool)
        seen[info["visible"]] = True
        match = np.all(self._visible == seen, axis=1)
        return np.where(match, 0.0, np.log(ENV_SMOOTHING))

    def user_matrices(self, theta: float, dyn_smoothing: float | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """`user_model(theta, dyn_smoothing).matrices()`, once per value (simulated users and
        ASE's assistants are made per episode; the torch module costs milliseconds)."""
        return self.matrices(theta, dyn_smoothing)

    def consistent_states(self, shown: list[int], actions: list[int]) -> np.ndarray:
        """Poses consistent with the reports so far under the participant's mental map (practice shading).

        Reports of set (a) are uninformative to the participant, so they rule nothing out.
        """
        w = self.world
        known = self._visible.copy()
        known[:, w.observation_indices(UNKNOWN)] = True
        possible = known[:, shown[0]].copy()
        for a, o in zip(actions, shown[1:]):
            moved = np.zeros_like(possible)
            for s in np.flatnonzero(possible):
                moved[w.next_state(s, a)] = True
            possible = moved & known[:, o]
        return possible


@lru_cache(maxsize=8)
def models_for(dyn_smoothing: float = 0.1, layout_seed: int = 0, layout: str = "paper") -> GridNavModels:
    """Tables are derived once per process and setting (soft-Q over 100 goals is the cost)."""
    return GridNavModels(GridWorld(layout_seed=layout_seed, layout=layout), dyn_smoothing=dyn_smoothing)


def models_of(options) -> GridNavModels:
    return models_for(float(options.dyn_smoothing), int(options.layout_seed), str(options.layout))


class GridNavFamily(TabularFamily):
    """theta in [0, 1] (`ObservationWeighting`), JSON params ``{"theta": float}``, no artifact;
    the kind's family on gridnav's tables (b_init theta = 1, fits start from 0.5)."""

    def __init__(self):
        super().__init__(models_of)
