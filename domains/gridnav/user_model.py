"""What ASE knows about 2D navigation: the derived tables, and the user-model family b_theta.

theta weights how much of set (a) (unique but unknown objects) the user knows: b_init is
the assistant's own model (theta = 1, what naive ASE keeps); the fit (Eq. 5) starts from
theta = 0.5 on every call, so a version depends only on its data and seed.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from assistant.bayes import smooth_log
from assistant.soft_q import log_policy, soft_q_iteration
from assistant.tabular import TabularProblem
from assistant.user_model import Demonstration, ObservationWeighting, fit_user_model
from domains.base import Demo, ModelVersion, Progress, UserModelFamily
from domains.gridnav.env import EPISODE_STEPS, reward_table
from domains.gridnav.world import UNKNOWN, GridWorld

ENV_SMOOTHING = 1e-9
INITIAL_THETA = 1.0  # b_init: the assistant's own observation model
FIT_START_THETA = 0.5


class GridNavModels:
    """Tables derived once from a world: soft-Q values for every goal, the assistant's
    filter, and the user-model hypothesis space (theta weights set (a)).

    ``dyn_smoothing`` is the user model's mixing of dynamics with uniform (0.1 in the
    paper's study, 0.2 in its simulations).
    """

    def __init__(self, world: GridWorld | None = None, dyn_smoothing: float = 0.2):
        self.world = world or GridWorld()
        self.dyn_smoothing = dyn_smoothing
        w = self.world
        self.q_values = soft_q_iteration(w.trans_prob, reward_table(w), horizon=EPISODE_STEPS)
        self.log_policies = log_policy(self.q_values)
        self.init_prob = np.full(w.n_states, 1.0 / w.n_states)
        self._visible = w.visible_mask
        self.problem = TabularProblem(
            log_init=np.log(self.init_prob),
            log_trans=smooth_log(w.trans_prob, ENV_SMOOTHING),
            n_obs=w.n_obs,
            evidence=self._evidence,
            candidates=lambda info: np.asarray(info["visible"]),
            hindsight_log_policy=lambda goal: self.log_policies[int(goal)],
        )

    def _evidence(self, obs, info) -> np.ndarray:
        """The assistant sees everything in front: states with exactly that visible set."""
        seen = np.zeros(self.world.n_obs, dtype=bool)
        seen[info["visible"]] = True
        match = np.all(self._visible == seen, axis=1)
        return np.where(match, 0.0, np.log(ENV_SMOOTHING))

    def user_model(self, theta: float = 0.5, dyn_smoothing: float | None = None) -> ObservationWeighting:
        """The hypothesis space b_theta: theta weights how much the user knows of set (a)."""
        return ObservationWeighting(
            self.world.obs_prob,
            self.world.trans_prob,
            self.init_prob,
            weighted=self.world.observation_indices(UNKNOWN),
            theta=theta,
            dyn_smoothing=self.dyn_smoothing if dyn_smoothing is None else dyn_smoothing,
            obs_floor=ENV_SMOOTHING,
        )

    @lru_cache(maxsize=64)  # noqa: B019 (bounded, and models_for keeps these objects for the process anyway)
    def user_matrices(self, theta: float, dyn_smoothing: float | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """`user_model(theta, dyn_smoothing).matrices()`, once per value (simulated users and
        ASE's assistants are made per episode; the torch module costs milliseconds)."""
        return self.user_model(theta, dyn_smoothing).matrices()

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


class GridNavFamily(UserModelFamily):
    """theta in [0, 1] (`ObservationWeighting`), JSON params ``{"theta": float}``, no artifact."""

    def initial(self, options) -> ModelVersion:
        return ModelVersion({"theta": INITIAL_THETA})

    def fit(self, demos: list[Demo], options, seed: int, progress: Progress | None = None) -> ModelVersion:
        models = models_of(options)
        model = models.user_model(FIT_START_THETA)
        data = [Demonstration(np.asarray(d.shown), np.asarray(d.actions), models.log_policies[int(d.task)]) for d in demos]
        result = fit_user_model(model, data, seed=seed, **options.fit.model_dump())
        return ModelVersion(result.params, losses=tuple(result.losses))

    def load(self, version: ModelVersion, options) -> ObservationWeighting:
        return models_of(options).user_model(float(version.params["theta"]))
