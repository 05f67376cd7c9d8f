"""KL(p || q), the score of Eq. 3, once per kind of belief the method keeps.

- `categorical_kl`: tabular beliefs (log-probabilities over states, paper Eq. 1), as the
  candidate search, the batched gridnav filter and the experimenter's KL curve use it.
- `gaussian_kl`: diagonal-Gaussian beliefs (encoder beliefs, paper Eq. 2), as the
  Car Racing VAE's regulariser (against the standard normal) uses it. With a shared
  variance sigma^2 it is ``|mu_p - mu_q|^2 / (2 sigma^2)``: the squared distance
  `assistant.latent.nearest_latent` ranks candidates by is this KL up to its scale.
- `belief_kl`: either, from what an assistant's ``beliefs()`` gives (a `DiagonalGaussian`
  pair, a `GridBelief` pair over a scalar's values, or log-probabilities).

Both work on numpy arrays; `gaussian_kl` also on torch tensors (gradients flow), so that
a network's loss and an assistant's score are the same function.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np


def categorical_kl(log_p: np.ndarray, log_q: np.ndarray) -> np.ndarray:
    """KL(p || q) over the last axis, ``log_p`` broadcast against ``log_q`` (e.g. one p [S]
    against a batch q [K, S], or p [B, 1, S] against q [B, K, S]); states where p = 0
    contribute 0, states where p > 0 = q give infinity."""
    p = np.exp(log_p)
    support = p > 0
    with np.errstate(invalid="ignore"):  # -inf - -inf off the support of p, masked below
        diff = np.where(support, log_p - log_q, 0.0)
    return np.sum(np.where(support, p * diff, 0.0), axis=-1)


def _exp(x: Any) -> Any:
    return x.exp() if hasattr(x, "exp") else np.exp(x)  # torch tensors keep their graph


def gaussian_kl(mu_p: Any, logvar_p: Any, mu_q: Any = None, logvar_q: Any = None) -> Any:
    """KL(N(mu_p, exp(logvar_p)) || N(mu_q, exp(logvar_q))) for diagonal Gaussians, summed
    over the last axis. ``mu_q``/``logvar_q`` None: the standard normal (a VAE's prior),
    computed as ``-0.5 * sum(1 + logvar - mu^2 - exp(logvar))``."""
    if mu_q is None and logvar_q is None:
        return -0.5 * (1 + logvar_p - mu_p**2 - _exp(logvar_p)).sum(-1)
    mu_q = 0.0 if mu_q is None else mu_q
    logvar_q = 0.0 * logvar_p if logvar_q is None else logvar_q
    return 0.5 * (logvar_q - logvar_p + (_exp(logvar_p) + (mu_p - mu_q) ** 2) / _exp(logvar_q) - 1).sum(-1)


@dataclass(frozen=True)
class DiagonalGaussian:
    """An encoder belief N(mean, exp(logvar) I) as an assistant's ``beliefs()`` gives it.
    ``space`` names the model whose latent it is (pictures decode only their own space);
    ``seen``: what it was formed from (e.g. the observations shown so far), for pictures."""

    mean: np.ndarray
    logvar: np.ndarray
    space: str = ""
    seen: Any = None


@dataclass(frozen=True)
class GridBelief:
    """A belief over a scalar's values: log-probabilities ``log_p`` [N] at ``values`` [N], and
    values worth marking in a picture of it (e.g. ``{"true": 0.1}``)."""

    values: np.ndarray
    log_p: np.ndarray
    marks: dict = field(default_factory=dict)


def belief_kl(own: Any, user: Any) -> float:
    """KL(own || user) of one step's two beliefs: `DiagonalGaussian`s, `GridBelief`s on the
    same values, or log-probabilities."""
    if isinstance(own, DiagonalGaussian) and isinstance(user, DiagonalGaussian):
        return float(
            gaussian_kl(
                np.asarray(own.mean, float), np.asarray(own.logvar, float), np.asarray(user.mean, float), np.asarray(user.logvar, float)
            )
        )
    if isinstance(own, GridBelief) and isinstance(user, GridBelief):
        own, user = own.log_p, user.log_p
    return float(categorical_kl(np.asarray(own, dtype=float), np.asarray(user, dtype=float)))
