"""Tabular ASE for large discrete worlds with deterministic dynamics, without dense tables.

`assistant.tabular` keeps ``log_trans[a, s, s']``: fine for 100 states, 86 MB and a
10 ms matrix product per step for 1,640. When the true dynamics are deterministic
(``next_state[a, s]``) and a model mixes them with uniform noise ``eps`` (paper:
smoothing), the prediction step is exact in O(S):

    p(s' | b, a) = (1 - eps) * sum_{s: next(s, a) = s'} b(s) + eps / S

so a belief model is its initial belief, the index array, ``eps`` and an observation
likelihood function (obs -> log p(obs | s) over states), and soft Q-iteration for a goal
is O(S x A) per sweep. The filter (Eq. 1), synthesis (Eq. 3: every candidate scored in
one array operation) and the Eq. 4 policy are the same as in `assistant.tabular`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from assistant.base import Assistant
from assistant.divergence import categorical_kl
from assistant.synthesis import argmin_random_tie


def logsumexp(a: np.ndarray, axis: int = -1, keepdims: bool = False) -> np.ndarray:
    """log sum exp along ``axis``, max-shifted: scipy's gives the same numbers at ~10x the
    cost on these small arrays, which is most of a step here."""
    m = np.max(a, axis=axis, keepdims=True)
    m = np.where(np.isfinite(m), m, 0.0)
    with np.errstate(divide="ignore"):
        out = np.log(np.sum(np.exp(a - m), axis=axis, keepdims=True)) + m
    return out if keepdims else np.squeeze(out, axis=axis)


def normalize(log_b: np.ndarray, axis: int = -1) -> np.ndarray:
    """Renormalise log-beliefs along ``axis`` (as `assistant.bayes.normalize`)."""
    z = logsumexp(log_b, axis=axis, keepdims=True)
    with np.errstate(invalid="ignore"):
        out = log_b - z
    return np.where(np.isfinite(z), out, -np.inf)


def log_policy(q: np.ndarray) -> np.ndarray:
    """log pi(a | s) = Q(s, a) - logsumexp_a Q(s, a)."""
    return q - logsumexp(q, axis=-1, keepdims=True)


def predict_deterministic(log_b: np.ndarray, next_a: np.ndarray, eps: float) -> np.ndarray:
    """log p(s') after one action with dynamics ``next_a`` [S] mixed with uniform by ``eps``."""
    m = np.max(log_b)
    moved = np.bincount(next_a, weights=np.exp(log_b - m), minlength=log_b.shape[0])
    total = moved.sum()
    with np.errstate(divide="ignore"):
        return np.log((1.0 - eps) * moved + eps * total / log_b.shape[0]) + m


@dataclass(frozen=True)
class SparseBeliefModel:
    """A Bayes-filter belief update with deterministic dynamics smoothed by ``dyn_smoothing``.

    ``log_likelihood(obs)`` is log p(obs | s) over states [S] (up to a constant: only its
    shape over states matters to the filter). ``params`` are the interpretable parameters
    (JSON), for stored model versions.
    """

    log_init: np.ndarray  # [S]
    next_state: np.ndarray  # [A, S]
    dyn_smoothing: float
    log_likelihood: Callable[[Any], np.ndarray]
    params: dict | None = None

    def predict(self, log_b: np.ndarray, action: int) -> np.ndarray:
        return predict_deterministic(log_b, self.next_state[int(action)], self.dyn_smoothing)

    def update(self, log_prior: np.ndarray, obs: Any) -> np.ndarray:
        return normalize(log_prior + self.log_likelihood(obs))

    def update_batch(self, log_prior: np.ndarray, candidates: Sequence) -> np.ndarray:
        """[K, S] posteriors after each candidate observation, in one array operation."""
        lik = np.stack([self.log_likelihood(o) for o in candidates])
        return normalize(log_prior[None, :] + lik, axis=-1)

    def filter(self, shown: Sequence, actions: Sequence) -> np.ndarray:
        """[T, S] log-beliefs after each shown observation (b_t: o_0..t, a_0..t-1)."""
        out = []
        b = self.log_init
        for t, o in enumerate(shown):
            prior = self.log_init if t == 0 else self.predict(b, actions[t - 1])
            b = self.update(prior, o)
            out.append(b)
        return np.stack(out) if out else np.zeros((0, self.log_init.shape[0]))


def soft_q_deterministic(next_state: np.ndarray, goal: int, step_cost: float = 1.0, horizon: int = 100, tol: float = 1e-12) -> np.ndarray:
    """Soft Q [S, A] of reaching ``goal`` with ``step_cost`` per move that does not reach it.

    Finite-horizon soft Q-iteration (gamma = 1): V = logsumexp_a Q, and
    Q(s, a) = -step_cost + V(next(s, a)), with 0 for a move onto the goal, which ends
    the episode (V(goal) = 0). With A actions the entropy bonus per step is up to log A,
    so ``step_cost`` above log A makes the soft-optimal policy take shortest paths. The
    sweeps stop early once no value moves by more than ``tol`` (then more sweeps change
    nothing).
    """
    n_states = next_state.shape[1]
    arrive = next_state == int(goal)
    reward = np.where(arrive, 0.0, -float(step_cost))  # [A, S]
    v = np.zeros(n_states)
    q = reward.T.copy()
    for _ in range(horizon):
        q = (reward + np.where(arrive, 0.0, v[next_state])).T
        new = logsumexp(q, axis=1)
        new[int(goal)] = 0.0
        done = np.max(np.abs(new - v)) <= tol
        v = new
        if done:
            break
    return q


def policy_logits(log_policy: np.ndarray, log_belief: np.ndarray) -> np.ndarray:
    """Eq. 4: log p(a) = log sum_s pi(a | s) b(s), for a log-policy [S, A] and a belief [S]."""
    return logsumexp(log_policy + log_belief[:, None], axis=0)


@dataclass
class SparseProblem:
    """The assistant's side: its own belief update, what an environment step tells it
    (``evidence(obs, info)``: log-likelihood over states), and what may be shown
    (``candidates(info)``: a sequence of observations)."""

    model: SparseBeliefModel
    evidence: Callable[[Any, dict], np.ndarray]
    candidates: Callable[[dict], Sequence]


class SparseRandom(Assistant):
    """Shows one of ``candidates(info)`` uniformly at random."""

    name = "random"

    def __init__(self, candidates: Callable[[dict], Sequence], rng: np.random.Generator):
        self.candidates, self.rng = candidates, rng

    def _pick(self, info):
        cand = list(self.candidates(info))
        return cand[0] if len(cand) == 1 else cand[int(self.rng.integers(len(cand)))]

    def reset(self, obs, info):
        return self._pick(info)

    def step(self, action, obs, info):
        return self._pick(info)


class SparseASE(Assistant):
    """Algorithm 1's inner loop with `SparseBeliefModel` s: the assistant's belief (its own
    model and evidence), the predicted user belief under ``user_model``, and the candidate
    of Eq. 3 (min KL(assistant belief || predicted user posterior), random tie-break)."""

    def __init__(self, problem: SparseProblem, user_model: SparseBeliefModel, rng: np.random.Generator, *, name: str = "ase"):
        self.problem, self.user, self.rng, self.name = problem, user_model, rng, name

    def beliefs(self):
        user = getattr(self, "user_belief", None)
        return None if user is None else (self.belief, user)

    def _synthesize(self, info: dict):
        cand = list(self.problem.candidates(info))
        posteriors = self.user.update_batch(self.user_prior, cand)
        self.last_scores = categorical_kl(self.belief, posteriors)
        k = argmin_random_tie(self.last_scores, self.rng)
        self.user_belief = posteriors[k]
        return cand[k]

    def reset(self, obs, info):
        self.belief = normalize(self.problem.model.log_init + self.problem.evidence(obs, info))
        self.user_prior = self.user.log_init
        return self._synthesize(info)

    def step(self, action, obs, info):
        prior = self.problem.model.predict(self.belief, action)
        self.belief = normalize(prior + self.problem.evidence(obs, info))
        self.user_prior = self.user.predict(self.user_belief, action)
        return self._synthesize(info)
