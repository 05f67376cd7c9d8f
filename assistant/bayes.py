"""Tabular Bayes filter (paper Eq. 1) in log space.

Conventions used throughout `assistant`:

- ``log_trans[a, s, s']`` = log p(s' | s, a)
- ``log_obs[s, o]``      = log p(o | s)
- a belief is a vector of log-probabilities over states, normalised with logsumexp.

Working in log space keeps near-deterministic models (smoothing 1e-9) numerically safe.
"""

from __future__ import annotations

import numpy as np
from scipy.special import logsumexp


def normalize(log_b: np.ndarray, axis: int = -1) -> np.ndarray:
    """Renormalise log-beliefs along ``axis`` (a row of all -inf stays all -inf)."""
    z = logsumexp(log_b, axis=axis, keepdims=True)
    with np.errstate(invalid="ignore"):
        out = log_b - z
    return np.where(np.isfinite(z), out, -np.inf)


def predict(log_b: np.ndarray, log_trans_a: np.ndarray) -> np.ndarray:
    """Push a belief through one action's dynamics: log sum_s p(s'|s,a) b(s).

    Computed as a max-shifted matrix product, which is exact to floating point and far
    cheaper than a logsumexp over an [S, S] array.
    """
    m = np.max(log_b, axis=-1, keepdims=True)
    with np.errstate(divide="ignore"):
        return np.log(np.exp(log_b - m) @ np.exp(log_trans_a)) + m


def update_batch(log_prior: np.ndarray, log_obs: np.ndarray, candidates: np.ndarray | None = None) -> np.ndarray:
    """Posterior for every candidate observation at once.

    Returns an array ``[K, S]``: row k is the belief after observing ``candidates[k]``
    (all observations when ``candidates`` is None). One array operation, no loop.
    """
    lik = log_obs if candidates is None else log_obs[:, candidates]
    return normalize(log_prior[None, :] + lik.T, axis=-1)


def update(log_prior: np.ndarray, log_obs: np.ndarray, obs: int) -> np.ndarray:
    """Posterior after a single observation."""
    return normalize(log_prior + log_obs[:, obs])


def filter_step(log_b: np.ndarray, log_trans: np.ndarray, action: int | None, log_obs: np.ndarray, obs: int) -> np.ndarray:
    """One full Eq. 1 step: predict with the previous action (if any), then condition on ``obs``."""
    prior = log_b if action is None else predict(log_b, log_trans[action])
    return update(prior, log_obs, obs)


def smooth_log(p: np.ndarray, eps: float, axis: int = -1) -> np.ndarray:
    """log((1 - eps) p + eps * uniform) along ``axis``: mixes a model with uniform noise."""
    n = p.shape[axis]
    with np.errstate(divide="ignore"):
        return np.log((1.0 - eps) * p + eps / n)
