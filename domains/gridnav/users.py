"""Simulated participants for 2D navigation: Bayes-filter users with a bias we set (the
tabular kind's `BayesFilterUser`, with gridnav's option defaults and descriptions).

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

from domains.base import DomainOptions, SimulatedUser
from domains.kinds.tabular import BayesFilterUser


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
    temperature: float = Field(2.0, gt=0.0, le=1000.0, description="the policy's temperature (the model's is 1)")


def make_bayes_user(options, user: BayesUserOptions, rng: np.random.Generator) -> BayesFilterUser:
    """A user who knows fraction ``theta`` of set (a) and runs their own Bayes filter."""
    from domains.gridnav.user_model import models_of
    from domains.kinds.tabular import make_bayes_user as make

    return make(models_of(options), user, rng)


SIMULATED_USERS = {
    "bayes": SimulatedUser(
        BayesUserOptions, make_bayes_user, "a Bayes-filter user inside the model family: knows fraction theta of set (a)"
    ),
    "dynamics": SimulatedUser(
        DynamicsUserOptions, make_bayes_user, "outside the family: its own dynamics noise (0.05) is not the one the model assumes"
    ),
    "forgetful": SimulatedUser(
        ForgetfulUserOptions, make_bayes_user, "outside the family: loses its belief (back to uniform) with probability forget per step"
    ),
    "temperature": SimulatedUser(
        TemperatureUserOptions, make_bayes_user, "outside the family: acts with its policy's logits divided by temperature (2)"
    ),
}
USERS = tuple(SIMULATED_USERS)
