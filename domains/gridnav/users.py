"""Simulated participants for 2D navigation: a Bayes-filter user with a known bias."""

from __future__ import annotations

import numpy as np
from scipy.special import logsumexp

from pydantic import Field

from assistant.bayes import predict, update
from domains.base import DomainOptions, SimulatedUser


class BayesFilterUser:
    """Tracks a belief with its own (possibly wrong) models and acts soft-optimally on it.

    Actions follow Eq. 4: p(a) = sum_s pi(a|s, goal) b(s), with pi the soft-optimal policy,
    sampled with Gumbel noise. (Weighting Q-values instead of the policy, as the original
    code did, makes a user act as if at the most promising state with any belief at all.)
    ``log_belief`` is exposed for measures only.
    """

    def __init__(self, log_init: np.ndarray, log_trans: np.ndarray, log_obs: np.ndarray, log_policies: np.ndarray,
                 rng: np.random.Generator, lapse: float = 0.0):
        self.log_init, self.log_trans, self.log_obs = log_init, log_trans, log_obs
        self.lapse = lapse
        self.log_policies = log_policies
        self.rng = rng
        self.goal = None
        self.log_belief: np.ndarray | None = None
        self.last_action: int | None = None

    def reset(self, task) -> None:
        self.goal = int(task)
        self.log_belief = None
        self.last_action = None

    def act(self, shown) -> int:
        prior = self.log_init if self.log_belief is None else predict(self.log_belief, self.log_trans[self.last_action])
        self.log_belief = update(prior, self.log_obs, int(shown))
        logits = logsumexp(self.log_policies[self.goal] + self.log_belief[:, None], axis=0)
        self.last_action = int(np.argmax(logits + self.rng.gumbel(size=logits.shape)))
        if self.lapse and self.rng.random() < self.lapse:  # a slip: any key, whatever the belief
            self.last_action = int(self.rng.integers(len(logits)))
        return self.last_action

    def internal_measures(self, info: dict) -> dict:
        """The user's log-belief in the true state after acting (a measure only it can report)."""
        return {} if self.log_belief is None else {"belief_true": float(self.log_belief[info["state"]])}

    def answer_task(self, question=None):
        """A simulated user answers truthfully: the index of its goal among the options
        (the goal itself when asked without a multiple choice)."""
        return self.goal if question is None else question.index_of(self.goal)


class BayesUserOptions(DomainOptions):
    theta: float = Field(0.0, ge=0.0, le=1.0, description="how much of set (a) the user knows (0: none, as in the study)")
    dyn_smoothing: float = Field(0.2, ge=0.0, le=1.0, description="the user's own dynamics noise")
    lapse: float = Field(0.0, ge=0.0, le=1.0, description="probability of a random key, outside the model family")


def make_bayes_user(options, user: BayesUserOptions, rng: np.random.Generator) -> BayesFilterUser:
    """A user who knows fraction ``theta`` of set (a) and runs their own Bayes filter."""
    from domains.gridnav.user_model import models_of

    models = models_of(options)
    log_init, log_trans, log_obs = models.user_model(user.theta, user.dyn_smoothing).matrices()
    return BayesFilterUser(log_init, log_trans, log_obs, models.log_policies, rng, lapse=user.lapse)


SIMULATED_USERS = {
    "bayes": SimulatedUser(BayesUserOptions, make_bayes_user,
                           "a Bayes-filter user inside the model family: knows fraction theta of set (a)"),
}
