"""Tabular, goal-conditioned soft Q-iteration: the hindsight policy of paper Eq. 4.

Maximum-entropy RL with gamma = 1 over a finite horizon: V = logsumexp_a Q and
Q(s, a) = sum_s' p(s'|s, a) (R(s') + gamma V(s')). All goals are solved in one batched
recursion, so a study can ask for the policy of whatever goal a participant reports.
"""

from __future__ import annotations

import numpy as np
from scipy.special import logsumexp


def soft_q_iteration(trans: np.ndarray, rewards: np.ndarray, horizon: int, gamma: float = 1.0) -> np.ndarray:
    """Soft Q-values for every goal.

    trans: ``[A, S, S']`` transition probabilities. rewards: ``[G, S']`` reward on arriving in
    ``s'`` when the goal is ``g`` (a single ``[S']`` vector is treated as one goal).
    Returns ``Q[G, S, A]`` (or ``[S, A]`` for a single goal).
    """
    single = rewards.ndim == 1
    r = rewards[None, :] if single else rewards
    v = np.zeros_like(r, dtype=np.float64)
    q = np.zeros((r.shape[0], trans.shape[1], trans.shape[0]))
    for _ in range(horizon):
        q = np.einsum("ast,gt->gsa", trans, r + gamma * v)
        v = logsumexp(q, axis=-1)
    return q[0] if single else q


def log_policy(q: np.ndarray) -> np.ndarray:
    """Soft-optimal log-policy from Q-values: log pi(a|s) = Q(s, a) - logsumexp_a Q(s, a)."""
    return q - logsumexp(q, axis=-1, keepdims=True)
