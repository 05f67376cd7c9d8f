"""Tabular, goal-conditioned soft Q-iteration: the hindsight policy of paper Eq. 4.

Maximum-entropy RL with gamma = 1 over a finite horizon: V = logsumexp_a Q and
Q(s, a) = sum_s' p(s'|s, a) (R(s') + gamma V(s')). All goals are solved in one batched
recursion, so a study can ask for the policy of whatever goal a participant reports.

Terminal states (``terminal``: a goal reached, a hole fallen into) are absorbing: arriving
in one earns its reward R(s') once, and nothing after, so V(s') = 0 there and Q(s, .) = 0
at a terminal s (its values frozen). Without this, a state that loops on itself keeps
earning R(s') every step and, worse in maximum-entropy RL, log |A| of entropy bonus per
remaining step whatever its reward, so a zero-reward trap looks better than a long safe
path. A domain whose episodes go on after the goal (gridnav without ``end_at_goal``)
passes no terminal states and gets the recursion above unchanged.
"""

from __future__ import annotations

import numpy as np
from scipy.special import logsumexp


def soft_q_iteration(
    trans: np.ndarray, rewards: np.ndarray, horizon: int, gamma: float = 1.0, terminal: np.ndarray | None = None
) -> np.ndarray:
    """Soft Q-values for every goal.

    trans: ``[A, S, S']`` transition probabilities. rewards: ``[G, S']`` reward on arriving in
    ``s'`` when the goal is ``g`` (a single ``[S']`` vector is treated as one goal).
    terminal: absorbing states, ``[S]`` (the same for every goal) or ``[G, S]`` (e.g. each
    goal terminal for its own task only); None: none.
    Returns ``Q[G, S, A]`` (or ``[S, A]`` for a single goal).
    """
    single = rewards.ndim == 1
    r = rewards[None, :] if single else rewards
    v = np.zeros_like(r, dtype=np.float64)
    q = np.zeros((r.shape[0], trans.shape[1], trans.shape[0]))
    done = None if terminal is None else np.broadcast_to(np.asarray(terminal, dtype=bool), r.shape)
    for _ in range(horizon):
        q = np.einsum("ast,gt->gsa", trans, r + gamma * v)
        if done is not None:
            q = np.where(done[:, :, None], 0.0, q)
        v = logsumexp(q, axis=-1)
        if done is not None:
            v = np.where(done, 0.0, v)
    return q[0] if single else q


def log_policy(q: np.ndarray) -> np.ndarray:
    """Soft-optimal log-policy from Q-values: log pi(a|s) = Q(s, a) - logsumexp_a Q(s, a)."""
    return q - logsumexp(q, axis=-1, keepdims=True)
