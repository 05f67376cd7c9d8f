"""Observation synthesis (paper Eq. 3): show what makes the user's belief match the assistant's."""

from __future__ import annotations

import numpy as np

from assistant.bayes import update_batch
from assistant.divergence import categorical_kl

kl_divergence = categorical_kl  # KL(p || q) of one p [S] against a batch q [K, S] (`assistant.divergence`)


def argmin_random_tie(scores: np.ndarray, rng: np.random.Generator, rtol: float = 1e-6, atol: float = 1e-9) -> int:
    """Index of the smallest score; ties (within tolerance) broken uniformly by ``rng``."""
    best = np.min(scores)
    tied = np.flatnonzero(np.isclose(scores, best, rtol=rtol, atol=atol) | (scores == best))
    return int(tied[0] if len(tied) == 1 else rng.choice(tied))


def synthesize_observation(
    assistant_log_belief: np.ndarray,
    user_log_prior: np.ndarray,
    user_log_obs: np.ndarray,
    rng: np.random.Generator,
    candidates: np.ndarray | None = None,
) -> tuple[int, np.ndarray, np.ndarray]:
    """Choose the observation minimising KL(assistant belief || predicted user belief).

    ``user_log_prior`` is the user model's belief before this step's observation (already
    pushed through the dynamics); ``user_log_obs`` [S, O] is the user model's observation
    model. All candidates are scored in one vectorised call.

    Returns (chosen observation, the user's predicted posterior after it, the KL of every candidate).
    """
    cand = np.arange(user_log_obs.shape[1]) if candidates is None else np.asarray(candidates)
    posteriors = update_batch(user_log_prior, user_log_obs, cand)
    scores = categorical_kl(assistant_log_belief, posteriors)
    k = argmin_random_tie(scores, rng)
    return int(cand[k]), posteriors[k], scores
