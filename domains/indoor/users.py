"""Simulated participants for indoor navigation: the paper's bandwidth-limited user.

Light on purpose (numpy and pydantic at import): protocol checks list the simulated users.
"""

from __future__ import annotations

import numpy as np
from pydantic import Field

from assistant.sparse import SparseBeliefModel, policy_logits
from domains.base import DomainOptions, SimulatedUser


class MapUser:
    """Knows the map, tracks a belief with its own update and walks the soft-shortest path.

    The belief update is b_theta (`domains.indoor.user_model`): theta = 0 ignores any
    observation of more than one object (the paper's bandwidth limit). Actions follow
    Eq. 4, p(a) = sum_s pi(a | s; goal) b(s) with pi soft-optimal (soft Q-iteration, a
    constant cost per step), sampled with Gumbel noise; with probability ``lapse`` a random
    key instead (outside the model family). ``log_belief`` is exposed for measures only.
    """

    def __init__(self, model: SparseBeliefModel, policy_for, rng: np.random.Generator, lapse: float = 0.0):
        self.model, self.policy_for, self.rng, self.lapse = model, policy_for, rng, lapse
        self.goal = None
        self.log_belief: np.ndarray | None = None
        self.last_action: int | None = None

    def reset(self, task) -> None:
        self.goal = int(task)
        self.log_policy = self.policy_for(self.goal)
        self.log_belief = None
        self.last_action = None

    def act(self, shown) -> int:
        prior = self.model.log_init if self.log_belief is None else self.model.predict(self.log_belief, self.last_action)
        self.log_belief = self.model.update(prior, int(shown))
        logits = policy_logits(self.log_policy, self.log_belief)
        self.last_action = int(np.argmax(logits + self.rng.gumbel(size=logits.shape)))
        if self.lapse and self.rng.random() < self.lapse:
            self.last_action = int(self.rng.integers(len(logits)))
        return self.last_action

    def internal_measures(self, info: dict) -> dict:
        """The user's log-belief in the true pose after this step's report (only it can say)."""
        return {} if self.log_belief is None else {"belief_true": float(self.log_belief[info["state"]])}

    def answer_task(self, question=None):
        """Truthful: the index of its goal among the options (the goal without options)."""
        return self.goal if question is None else question.index_of(self.goal)


class MapUserOptions(DomainOptions):
    theta: float = Field(
        0.0, ge=0.0, le=1.0, description="how much of a multi-object observation the user takes in (0: ignores it, the bandwidth limit)"
    )
    dyn_smoothing: float = Field(0.2, ge=0.0, le=1.0, description="the user's own dynamics noise")
    lapse: float = Field(0.0, ge=0.0, le=1.0, description="probability of a random key, outside the model family")


def make_map_user(options, user: MapUserOptions, rng: np.random.Generator) -> MapUser:
    from domains.indoor.user_model import models_of

    models = models_of(options)
    return MapUser(models.belief_model(user.theta, user.dyn_smoothing), models.log_policy, rng, lapse=user.lapse)


SIMULATED_USERS = {
    "bandwidth": SimulatedUser(
        MapUserOptions,
        make_map_user,
        "knows the map, ignores any observation of more than one object (theta = 0), walks soft-shortest paths",
    ),
}
