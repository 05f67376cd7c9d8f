"""Assistants for tabular POMDPs: random, naive ASE and ASE (Algorithm 1).

The domain supplies a `TabularProblem`: the assistant's own (true) models, how an
environment observation becomes evidence about the state, which observations may be
shown at a step, and the hindsight log-policy of a task.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from assistant.base import Assistant
from assistant.bayes import normalize, predict
from assistant.synthesis import synthesize_observation
from assistant.user_model import TabularBeliefModel


@dataclass
class TabularProblem:
    log_init: np.ndarray  # [S]
    log_trans: np.ndarray  # [A, S, S']
    n_obs: int
    evidence: Callable[[Any, dict], np.ndarray]  # (obs, info) -> log-likelihood over states [S]
    candidates: Callable[[dict], np.ndarray | None]  # info -> observations that may be shown (None: all)
    hindsight_log_policy: Callable[[Any], np.ndarray]  # task -> log pi [S, A]


class RandomAssistant(Assistant):
    """Shows a uniformly random admissible observation (the paper's Random baseline)."""

    name = "random"

    def __init__(self, problem: TabularProblem, rng: np.random.Generator):
        self.problem, self.rng = problem, rng

    def _pick(self, info):
        cand = self.problem.candidates(info)
        return int(self.rng.choice(cand if cand is not None else self.problem.n_obs))

    def reset(self, obs, info):
        return self._pick(info)

    def step(self, action, obs, info):
        return self._pick(info)


class TabularASE(Assistant):
    """Algorithm 1's inner loop for a discrete state space, with a given user model.

    Keeps the assistant's belief (true models, Eq. 1) and a prediction of the user's
    belief under ``user_model``, and shows the observation of Eq. 3. Which model it gets
    (the initial one for naive ASE, the newest fitted version for ASE) is the session's
    business (`sessions.run.retraining` fits between episodes), not the assistant's.
    """

    def __init__(
        self,
        problem: TabularProblem,
        user_model: TabularBeliefModel,
        rng: np.random.Generator,
        *,
        name: str = "ase",
    ):
        self.problem = problem
        self.model = user_model
        self.rng = rng
        self.name = name
        self._u_init, self._u_trans, self._u_obs = user_model.matrices()

    # -- the step loop ----------------------------------------------------------
    def _synthesize(self, info: dict):
        shown, self.user_belief, self.last_scores = synthesize_observation(
            self.belief, self.user_prior, self._u_obs, self.rng, self.problem.candidates(info)
        )
        return shown

    def beliefs(self):
        user = getattr(self, "user_belief", None)
        return None if user is None else (self.belief, user)

    def reset(self, obs, info):
        self.belief = normalize(self.problem.log_init + self.problem.evidence(obs, info))
        self.user_prior = self._u_init
        return self._synthesize(info)

    def step(self, action, obs, info):
        prior = predict(self.belief, self.problem.log_trans[action])
        self.belief = normalize(prior + self.problem.evidence(obs, info))
        self.user_prior = predict(self.user_belief, self._u_trans[action])
        return self._synthesize(info)
