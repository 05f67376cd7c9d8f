"""Simulated participants for 2D navigation: Bayes-filter users with a bias we set.

``bayes`` lies inside ASE's model family (it is b_theta itself, with the simulation's
dynamics noise); the others lie outside it, so that an effect measured with them does not
rest on the assistant's model being exactly right:

- ``dynamics``: its own dynamics noise differs from the one the model assumes (0.05, the
  model's 0.2 in simulation): it trusts its dead reckoning more.
- ``forgetful``: now and then (``forget`` per step) it loses its belief entirely and
  starts again from uniform; the model's filter never forgets.
- ``temperature``: acts with its policy's logits divided by ``temperature`` (2: noisier
  than the soft-optimal policy Eq. 4 assumes).

All of them know fraction ``theta`` of set (a) (0: none, as in the study) and may lapse
(a random key with probability ``lapse``).
"""

from __future__ import annotations

import numpy as np
from pydantic import Field
from scipy.special import logsumexp

from assistant.bayes import predict, update
from domains.base import DomainOptions, SimulatedUser


class BayesFilterUser:
    """Tracks a belief with its own (possibly wrong) models and acts soft-optimally on it.

    Actions follow Eq. 4: p(a) = sum_s pi(a|s, goal) b(s), with pi the soft-optimal policy,
    sampled with Gumbel noise. (Weighting Q-values instead of the policy, as the original
    code did, makes a user act as if at the most promising state with any belief at all.)
    ``forget`` and ``temperature`` (default 0 and 1: off) take the user outside that family.
    ``log_belief`` is exposed for measures only.
    """

    def __init__(self, log_init: np.ndarray, log_trans: np.ndarray, log_obs: np.ndarray, log_policies: np.ndarray,
                 rng: np.random.Generator, lapse: float = 0.0, forget: float = 0.0, temperature: float = 1.0):
        self.log_init, self.log_trans, self.log_obs = log_init, log_trans, log_obs
        self.lapse, self.forget, self.temperature = lapse, forget, temperature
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
        if self.log_belief is None:
            prior = self.log_init
        elif self.forget and self.rng.random() < self.forget:  # a lapse of memory: where was I?
            prior = self.log_init
        else:
            prior = predict(self.log_belief, self.log_trans[self.last_action])
        self.log_belief = update(prior, self.log_obs, int(shown))
        logits = logsumexp(self.log_policies[self.goal] + self.log_belief[:, None], axis=0) / self.temperature
        self.last_action = int(np.argmax(logits + self.rng.gumbel(size=logits.shape)))
        if self.lapse and self.rng.random() < self.lapse:  # a slip: any key, whatever the belief
            self.last_action = int(self.rng.integers(len(logits)))
        return self.last_action

    def internal_measures(self, info: dict) -> dict:
        """The user's log-belief in the true state after acting (a measure only it can report)."""
        return {} if self.log_belief is None else {"belief_true": float(self.log_belief[info["state"]])}

    def answer_task(self, question=None):
        return truthful_answer(self.goal, question)


def truthful_answer(goal: int, question=None):
    """A simulated user answers truthfully: the index of its goal among the options (the
    goal itself when asked without a multiple choice)."""
    return goal if question is None else question.index_of(goal)


class BayesUserOptions(DomainOptions):
    theta: float = Field(0.0, ge=0.0, le=1.0, description="how much of set (a) the user knows (0: none, as in the study)")
    dyn_smoothing: float = Field(0.2, ge=0.0, le=1.0, description="the user's own dynamics noise")
    lapse: float = Field(0.0, ge=0.0, le=1.0, description="probability of a random key, outside the model family")


class DynamicsUserOptions(BayesUserOptions):
    dyn_smoothing: float = Field(0.05, ge=0.0, le=1.0, description="the user's own dynamics noise (the model assumes the domain's)")


class ForgetfulUserOptions(BayesUserOptions):
    forget: float = Field(0.1, ge=0.0, le=1.0, description="probability per step of losing the belief (back to uniform)")


class TemperatureUserOptions(BayesUserOptions):
    temperature: float = Field(2.0, gt=0.0, description="the policy's temperature (the model's is 1)")


def make_bayes_user(options, user: BayesUserOptions, rng: np.random.Generator) -> BayesFilterUser:
    """A user who knows fraction ``theta`` of set (a) and runs their own Bayes filter."""
    from domains.gridnav.user_model import models_of

    models = models_of(options)
    log_init, log_trans, log_obs = models.user_matrices(user.theta, user.dyn_smoothing)
    return BayesFilterUser(log_init, log_trans, log_obs, models.log_policies, rng, lapse=user.lapse,
                           forget=getattr(user, "forget", 0.0), temperature=getattr(user, "temperature", 1.0))


SIMULATED_USERS = {
    "bayes": SimulatedUser(BayesUserOptions, make_bayes_user,
                           "a Bayes-filter user inside the model family: knows fraction theta of set (a)"),
    "dynamics": SimulatedUser(DynamicsUserOptions, make_bayes_user,
                              "outside the family: its own dynamics noise (0.05) is not the one the model assumes"),
    "forgetful": SimulatedUser(ForgetfulUserOptions, make_bayes_user,
                               "outside the family: loses its belief (back to uniform) with probability forget per step"),
    "temperature": SimulatedUser(TemperatureUserOptions, make_bayes_user,
                                 "outside the family: acts with its policy's logits divided by temperature (2)"),
}
USERS = tuple(SIMULATED_USERS)
