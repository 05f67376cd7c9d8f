"""What ASE needs to know about the tilt lander: the hard-coded policy, the hypothesis space, the conditions.

User model (paper section 4.2.2): the user perceives the tilt indicator's angle ``o`` as
``b_theta(o) = -pi + 2 pi sigmoid(theta0 + theta1 o)`` and acts with the hard-coded policy:
fire the thruster that counters the perceived tilt once it passes a threshold. For the
fit the policy is made differentiable with soft thresholds (a softmax over {none, left,
right}) and a lapse floor, so that a stray key press cannot dominate the likelihood; both
the softness and the lapse rate are fitted with theta (see `ThrusterPolicy`).
"""

from __future__ import annotations

import math

import numpy as np
import torch
from torch import nn

from assistant.base import Assistant
from assistant.perception import LogisticPerception, PerceptionASE, ShowFeature
from domains.lander.actions import LEFT, NOOP, RIGHT

CONDITIONS = ("unassisted", "ase")
N_ACTIONS = 3
ANGLE_RANGE = (-math.pi, math.pi)
POLICY_THRESHOLD = 0.05  # rad: the perceived tilt at which the hard-coded policy fires a thruster
POLICY_TEMPERATURE = 0.02  # rad: initial softness of that threshold in the user model (fitted)
POLICY_LAPSE = 0.05  # initial probability of a random key press in the user model (fitted)
# Adam on the full batch (D holds at most a few thousand steps); the paper's original used
# lr 1e-3 with 5000 mini-batch iterations of 32, which reaches the same optimum far slower.
FIT_DEFAULTS = {"lr": 5e-2, "iterations": 2000, "rel_tol": 1e-7}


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
        logits = torch.stack(
            [torch.zeros_like(perceived), (-perceived - self.threshold) / tau, (perceived - self.threshold) / tau], dim=-1
        )
        logp = torch.log_softmax(logits, dim=-1)
        lapse = self.lapse
        return torch.logaddexp(logp + torch.log1p(-lapse), torch.log(lapse / N_ACTIONS).expand_as(logp))

    def parameters_dict(self) -> dict:
        return {"threshold": self.threshold, "temperature": float(self.temperature.detach()), "lapse": float(self.lapse.detach())}


def hard_policy(perceived: float, threshold: float = POLICY_THRESHOLD) -> int:
    """The hard-coded policy itself: counter the perceived tilt once past the threshold."""
    if perceived > threshold:
        return RIGHT
    if perceived < -threshold:
        return LEFT
    return NOOP


def true_angle(obs, info: dict) -> float:
    """What the assistant sees: the lander's true tilt."""
    return float(info["angle"])


def user_model(theta: tuple[float, float] | None = None) -> LogisticPerception:
    """b_theta over [-pi, pi]; the default theta is a user who perceives what is shown."""
    return LogisticPerception(*ANGLE_RANGE, theta=theta)


def make_assistant(condition: str, *, theta: tuple[float, float] | None = None, fit_kwargs: dict | None = None) -> Assistant:
    """The assistant of a condition: unassisted shows the true angle; ASE its learned inverse."""
    if condition == "unassisted":
        return ShowFeature(true_angle)
    if condition == "ase":
        return PerceptionASE(
            user_model(theta), ThrusterPolicy(), true_angle, N_ACTIONS, fit_kwargs={**FIT_DEFAULTS, **(fit_kwargs or {})}
        )
    raise ValueError(f"unknown condition {condition!r} for lander; expected one of {', '.join(CONDITIONS)}")


def exaggeration_ratio(true_angles, shown, max_abs: float = 0.2) -> float:
    """shown / true for true angles under ``max_abs``: the least-squares slope through the origin.

    1 shows the truth; above 1 exaggerates the tilt. NaN when no such angle was seen.
    """
    t, s = np.asarray(true_angles, dtype=np.float64), np.asarray(shown, dtype=np.float64)
    keep = np.abs(t) < max_abs
    den = float(np.sum(t[keep] ** 2))
    return float(np.sum(s[keep] * t[keep]) / den) if den > 0 else float("nan")
