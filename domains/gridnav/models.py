"""What ASE needs to know about 2D navigation: its models, hypothesis space and conditions."""

from __future__ import annotations

import numpy as np

from assistant.base import Assistant, Unassisted
from assistant.bayes import smooth_log
from assistant.soft_q import log_policy, soft_q_iteration
from assistant.tabular import RandomAssistant, TabularASE, TabularProblem
from assistant.user_model import ObservationWeighting
from domains.gridnav.env import EPISODE_STEPS, reward_table
from domains.gridnav.users import BayesFilterUser
from domains.gridnav.world import UNKNOWN, GridWorld

CONDITIONS = ("unassisted", "random", "naive_ase", "ase")
ENV_SMOOTHING = 1e-9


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

    def make_assistant(self, condition: str, rng: np.random.Generator, fit_kwargs: dict | None = None) -> Assistant:
        if condition == "unassisted":
            return Unassisted()
        if condition == "random":
            return RandomAssistant(self.problem, rng)
        if condition == "naive_ase":
            return TabularASE(self.problem, self.user_model(theta=1.0), rng, learn=False)
        if condition == "ase":
            return TabularASE(self.problem, self.user_model(theta=0.5), rng, learn=True, fit_kwargs=fit_kwargs)
        raise ValueError(f"unknown condition {condition!r} for gridnav; expected one of {', '.join(CONDITIONS)}")

    def simulated_user(self, theta: float, rng: np.random.Generator, dyn_smoothing: float | None = None) -> BayesFilterUser:
        """A user who knows fraction ``theta`` of set (a) and runs their own Bayes filter."""
        log_init, log_trans, log_obs = self.user_model(theta, dyn_smoothing).matrices()
        return BayesFilterUser(log_init, log_trans, log_obs, self.log_policies, rng)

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
