"""What ASE knows about the tilt lander: the hard-coded policy and the user-model family b_theta.

User model (paper section 4.2.2): the user perceives the tilt indicator's angle ``o`` as
``b_theta(o) = -pi + 2 pi sigmoid(theta0 + theta1 o)`` and acts with the hard-coded policy:
fire the thruster that counters the perceived tilt once it passes a threshold. For the
fit the policy is made differentiable with soft thresholds (a softmax over {none, left,
right}) and a lapse floor, so that a stray key press cannot dominate the likelihood; both
the softness and the lapse rate are fitted with theta (see `ThrusterPolicy`).

`LanderFamily` is the family the platform trains: b_init is a user who perceives what is
shown (theta = (0, 2/pi)); every fit starts from b_init and the default policy, so a
version depends only on its demonstrations, options and seed.
"""

from __future__ import annotations

import math

import numpy as np
import torch
from torch import nn

from assistant.perception import LogisticPerception
from domains.base import ModelVersion
from domains.kinds.indicator import PerceptionFamily
from domains.lander.actions import N_ACTIONS, POLICY_THRESHOLD, hard_policy  # noqa: F401  (re-exported)
from domains.lander.indicator import TILT

ANGLE_RANGE = (TILT.low, TILT.high)
POLICY_TEMPERATURE = 0.02  # rad: initial softness of that threshold in the user model (fitted)
POLICY_LAPSE = 0.05  # initial probability of a random key press in the user model (fitted)


class ThrusterPolicy(nn.Module):
    """The hard-coded policy made differentiable: log p(a | perceived tilt), [N, 3] over (none, left, right).

    Tilted counter-clockwise (angle > 0) past ``threshold``: the right thruster, which turns
    the lander back clockwise; the mirror image for the left thruster. The threshold is part
    of the hard-coded policy and stays fixed, which is what makes the perception scale
    identifiable (a user who waits for larger tilts is one who perceives less tilt). How
    soft the threshold is (the user's noise) and how often the user presses a key at random
    are nuisance parameters, fitted alongside theta: fixed wrong values would bias theta.
    """

    def __init__(self, threshold: float = POLICY_THRESHOLD, temperature: float = POLICY_TEMPERATURE, lapse: float = POLICY_LAPSE):
        super().__init__()
        self.threshold = float(threshold)
        self.log_temperature = nn.Parameter(torch.tensor(math.log(temperature), dtype=torch.float64))
        self.lapse_logit = nn.Parameter(torch.tensor(math.log(lapse / (1 - lapse)), dtype=torch.float64))

    @property
    def temperature(self) -> torch.Tensor:
        return torch.exp(self.log_temperature)

    @property
    def lapse(self) -> torch.Tensor:
        return torch.sigmoid(self.lapse_logit)

    def forward(self, perceived: torch.Tensor) -> torch.Tensor:
        tau = self.temperature
        logits = torch.stack([torch.zeros_like(perceived), (-perceived - self.threshold) / tau, (perceived - self.threshold) / tau], dim=-1)
        logp = torch.log_softmax(logits, dim=-1)
        lapse = self.lapse
        return torch.logaddexp(logp + torch.log1p(-lapse), torch.log(lapse / N_ACTIONS).expand_as(logp))

    def parameters_dict(self) -> dict:
        return {"threshold": self.threshold, "temperature": float(self.temperature.detach()), "lapse": float(self.lapse.detach())}


def true_angle(obs, info: dict) -> float:
    """What the assistant sees: the lander's true tilt."""
    return TILT.value(obs, info)


def user_model(theta: tuple[float, float] | None = None) -> LogisticPerception:
    """b_theta over [-pi, pi]; the default theta is a user who perceives what is shown."""
    return LogisticPerception(*ANGLE_RANGE, theta=theta)


def perceived_at(theta, shown: float) -> float:
    """b_theta(shown) without torch: the angle a user with ``theta`` perceives for ``shown``."""
    lo, hi = ANGLE_RANGE
    return lo + (hi - lo) / (1.0 + math.exp(-(float(theta[0]) + float(theta[1]) * shown)))


class LanderFamily(PerceptionFamily):
    """theta = (theta0, theta1) of `LogisticPerception` plus the policy's nuisance parameters
    (`domains.kinds.indicator.PerceptionFamily` with the lander's tilt and `ThrusterPolicy`).

    Params (JSON): ``{"theta": [theta0, theta1], "policy": {"threshold", "temperature",
    "lapse"}}``, no artifact. ``load`` gives the perception model b_theta (what ASE inverts);
    the policy's parameters are stored for the record (and for `policy_of`).
    """

    indicator = TILT
    n_actions = N_ACTIONS

    def make_policy(self) -> ThrusterPolicy:
        return ThrusterPolicy()


def policy_of(version: ModelVersion) -> ThrusterPolicy:
    """The fitted hard-coded policy of a version (threshold fixed; softness and lapse as fitted)."""
    p = version.params.get("policy") or {}
    return ThrusterPolicy(**{k: float(p[k]) for k in ("threshold", "temperature", "lapse") if k in p})


def exaggeration_ratio(true_angles, shown, max_abs: float = 0.2) -> float:
    """shown / true for true angles under ``max_abs``: the least-squares slope through the origin.

    1 shows the truth; above 1 exaggerates the tilt. NaN when no such angle was seen.
    """
    t, s = np.asarray(true_angles, dtype=np.float64), np.asarray(shown, dtype=np.float64)
    keep = np.abs(t) < max_abs
    den = float(np.sum(t[keep] ** 2))
    return float(np.sum(s[keep] * t[keep]) / den) if den > 0 else float("nan")
