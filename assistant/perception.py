"""User models for a continuous quantity the user perceives through a distortion, and ASE for them.

The setting (the paper's Lunar Lander model, Eq. 2 with the encoder passing the latest
observation through and sigma -> 0): the state is a scalar in [low, high]; the shown
observation is a scalar in the same range; the user perceives ``b_theta(shown)`` and acts
on it with a known, differentiable (hard-coded) policy. theta is fitted by maximising the
likelihood of the user's actions (Eq. 5). Because the perceived value *is* the belief, the
optimal synthetic observation (Eq. 3) is the one whose perception equals the true value:
the inverse of the model, ``shown = b_theta^{-1}(true)``, clipped to the range.

Nothing here knows a domain: the domain supplies the policy (perceived -> action
log-probabilities) and which part of its observation is the quantity.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import torch
from torch import nn

from assistant.base import Assistant
from assistant.divergence import GridBelief
from assistant.torch_threads import torch_threads
from assistant.user_model import FitResult

# perceived [N] -> log p(a | perceived) [N, A]. An ``nn.Module`` policy may have parameters of
# its own (e.g. how soft its thresholds are): they are fitted alongside the perception model
# as nuisance parameters.
LogPolicy = Callable[[torch.Tensor], torch.Tensor]


class LogisticPerception(nn.Module):
    """perceived = low + (high - low) * sigmoid(theta0 + theta1 * shown).

    With ``theta0 = 0`` and ``theta1 = 4 / (high - low)`` (the default) it is the identity to
    first order around the middle of a symmetric range: the model of a user who perceives
    what is shown. It saturates toward the ends, so large values are compressed slightly.
    """

    def __init__(self, low: float, high: float, theta: tuple[float, float] | None = None, noise: float | None = None):
        super().__init__()
        if not high > low:
            raise ValueError(f"need low < high, got [{low}, {high}]")
        self.low, self.high = float(low), float(high)
        self.noise = noise  # spread of perception around b_theta(shown) (e.g. a fitted policy's softness); for views only
        theta = self.identity_theta() if theta is None else theta
        self.theta = nn.Parameter(torch.tensor([float(theta[0]), float(theta[1])], dtype=torch.float64))

    def identity_theta(self) -> tuple[float, float]:
        """theta whose perception matches the shown value (value and slope) at the range's middle."""
        width = self.high - self.low
        mid = 0.5 * (self.low + self.high)
        slope = 4.0 / width
        return (-slope * mid, slope)

    def forward(self, shown: torch.Tensor) -> torch.Tensor:
        z = self.theta[0] + self.theta[1] * shown
        return self.low + (self.high - self.low) * torch.sigmoid(z)

    def perceive(self, shown) -> np.ndarray:
        with torch.no_grad():
            return self(torch.as_tensor(np.asarray(shown, dtype=np.float64))).numpy()

    def inverse(self, target, eps: float = 1e-9) -> np.ndarray:
        """The shown value the model says is perceived as ``target``, clipped to [low, high].

        Targets the model cannot reach (outside its saturated range) get the nearest end.
        A model with theta1 = 0 (perception ignores what is shown) shows the target itself.
        """
        t0, t1 = (float(v) for v in self.theta.detach())
        target = np.asarray(target, dtype=np.float64)
        if abs(t1) < 1e-12:
            return np.clip(target, self.low, self.high)
        q = np.clip((target - self.low) / (self.high - self.low), eps, 1.0 - eps)
        shown = (np.log(q) - np.log1p(-q) - t0) / t1
        return np.clip(shown, self.low, self.high)

    def parameters_dict(self) -> dict:
        return {"theta": [float(v) for v in self.theta.detach()]}

    def set_theta(self, theta) -> None:
        with torch.no_grad():
            self.theta.copy_(torch.as_tensor(np.asarray(theta, dtype=np.float64)))


def class_weights(actions: np.ndarray, n_actions: int) -> np.ndarray:
    """Per-action weights [A]: every action taken weighs the same in total, all weights sum to 1 over the data.

    Users mostly do nothing; unweighted, the fit would mostly explain the no-ops.
    """
    actions = np.asarray(actions, dtype=np.int64)
    counts = np.bincount(actions, minlength=n_actions).astype(np.float64)
    present = int((counts > 0).sum())
    return np.where(counts > 0, 1.0 / (present * np.maximum(counts, 1.0)), 0.0)


def fit_perception_model(
    model: nn.Module,
    log_policy: LogPolicy,
    shown,
    actions,
    *,
    n_actions: int,
    class_balanced: bool = True,
    logit_adjusted: bool = True,
    lr: float = 1e-2,
    iterations: int = 2000,
    batch_size: int | None = None,
    rel_tol: float = 1e-7,
    seed: int = 0,
    num_threads: int | None = 1,
    progress: Callable[[float, str], None] | None = None,
) -> FitResult:
    """Maximum-likelihood perception parameters (Eq. 5) by Adam.

    Minimises the negative log-likelihood of ``actions`` under ``log_policy(model(shown))``,
    class-balanced by default (each action weighs the same in total). Reweighting classes
    alone would bias the fit: its optimum is the policy whose action odds are scaled by the
    class weights, and a model with a fixed threshold can only produce that by distorting
    theta. With ``logit_adjusted`` the policy's log-probabilities are shifted by the log
    class weights (and renormalised) inside the loss, which moves the balanced optimum back
    onto the true policy (logit adjustment, as for case-control sampling).

    Full batch unless ``batch_size`` is given and smaller than the data; full-batch runs
    stop early once the loss changes by less than ``rel_tol`` (relative) between iterations.
    ``model`` (and ``log_policy``'s own parameters, if it has any) are updated in place,
    continuing from their current values.

    The models are tiny, so torch runs on ``num_threads`` threads (1 by default) during
    the fit: its thread pool costs more than it saves here, and on a busy machine it makes
    each iteration tens of times slower. ``None`` leaves torch's setting alone.
    ``progress(fraction, message)``, if given, hears how far the iterations are (every 100).
    """
    with torch_threads(num_threads):
        return _fit(
            model,
            log_policy,
            shown,
            actions,
            n_actions,
            class_balanced,
            logit_adjusted,
            lr,
            iterations,
            batch_size,
            rel_tol,
            seed,
            progress,
        )


def _fit(model, log_policy, shown, actions, n_actions, class_balanced, logit_adjusted, lr, iterations, batch_size, rel_tol, seed, progress):
    shown_t = torch.as_tensor(np.asarray(shown, dtype=np.float64).reshape(-1))
    act = np.asarray(actions, dtype=np.int64).reshape(-1)
    if shown_t.numel() != act.size:
        raise ValueError(f"{shown_t.numel()} shown values but {act.size} actions")
    if act.size == 0:
        return FitResult(params=model.parameters_dict())
    if act.min() < 0 or act.max() >= n_actions:
        raise ValueError(f"actions must be in 0..{n_actions - 1}")
    cw = class_weights(act, n_actions) if class_balanced else np.full(n_actions, 1.0 / act.size)
    w_t = torch.as_tensor(cw[act])
    adjust = torch.as_tensor(np.log(np.maximum(cw, 1e-300))) if class_balanced and logit_adjusted else None
    act_t = torch.as_tensor(act)
    gen = torch.Generator().manual_seed(seed)
    params = list(model.parameters())
    if isinstance(log_policy, nn.Module):
        params += list(log_policy.parameters())
    opt = torch.optim.Adam(params, lr=lr)
    full_batch = batch_size is None or batch_size >= act.size
    losses: list[float] = []
    it = 0
    for it in range(1, iterations + 1):
        if full_batch:
            s, a, w = shown_t, act_t, w_t
        else:
            idx = torch.randint(act.size, (batch_size,), generator=gen)
            s, a, w = shown_t[idx], act_t[idx], w_t[idx]
        logp = log_policy(model(s))
        if adjust is not None:
            logp = torch.log_softmax(logp + adjust, dim=-1)
        nll = -logp.gather(1, a[:, None]).squeeze(1)
        loss = (w * nll).sum() / w.sum()
        opt.zero_grad()
        loss.backward()
        opt.step()
        losses.append(float(loss.detach()))
        if progress is not None and it % 100 == 0:
            progress(it / iterations, f"iteration {it}/{iterations}, loss {losses[-1]:.4f}")
        if full_batch and len(losses) > 1 and abs(losses[-2] - losses[-1]) <= rel_tol * abs(losses[-2]):
            break
    return FitResult(params=model.parameters_dict(), losses=losses, iterations=it)


class ShowFeature(Assistant):
    """Unassisted for a continuous quantity: shows its true value, ``feature(obs, info)``."""

    name = "unassisted"

    def __init__(self, feature: Callable[[Any, dict], float]):
        self.feature = feature

    def reset(self, obs, info):
        return float(self.feature(obs, info))

    def step(self, action, obs, info):
        return float(self.feature(obs, info))


class RandomFeature(ShowFeature):
    """Shows a value drawn uniformly from [low, high] by the episode's assistant generator."""

    name = "random"

    def __init__(self, low: float, high: float, rng: np.random.Generator):
        super().__init__(lambda obs, info: float(rng.uniform(low, high)))


class PerceptionASE(Assistant):
    """ASE for a perceived scalar (Eq. 3 with the perceived value as the belief): show the
    inverse of the perception model it is given, ``model.inverse(feature(obs, info))``.

    It does not learn: the model is one version of the domain's user-model family (fitted
    between episodes by the family, `domains.base.UserModelFamily.fit`), so an episode's
    assistant is determined by the version it was built with.

    ``beliefs()`` (the experimenter's view) are on ``points`` values over ``view`` (default
    the model's range): its own, all mass at the true value; the participant's, a logistic
    of scale ``model.noise`` (1% of the view when None) around ``b_theta(shown)``.
    """

    def __init__(
        self,
        model: LogisticPerception,
        feature: Callable[[Any, dict], float],
        *,
        name: str = "ase",
        view: tuple[float, float] | None = None,
        points: int = 241,
    ):
        self.model = model
        self.feature = feature
        self.name = name
        self.grid = np.linspace(*(view or (model.low, model.high)), points)
        self.last: tuple[float, float] | None = None  # (true, shown) of the latest step

    def show(self, value: float) -> float:
        shown = float(self.model.inverse(value))
        self.last = (float(value), shown)
        return shown

    def reset(self, obs, info):
        return self.show(self.feature(obs, info))

    def step(self, action, obs, info):
        return self.show(self.feature(obs, info))

    def beliefs(self):
        if self.last is None:
            return None
        true, shown = self.last
        perceived = float(self.model.perceive(shown))
        own = GridBelief(self.grid, point_belief(true, self.grid), {"true": true})
        scale = getattr(self.model, "noise", None) or 0.01 * float(self.grid[-1] - self.grid[0])
        user = GridBelief(self.grid, logistic_belief(perceived, scale, self.grid), {"shown": shown, "perceived": perceived})
        return own, user


def point_belief(value: float, grid: np.ndarray) -> np.ndarray:
    """log p on ``grid``: all mass on the point nearest ``value``."""
    out = np.full(grid.size, -np.inf)
    out[int(np.argmin(np.abs(grid - value)))] = 0.0
    return out


def logistic_belief(centre: float, scale: float, grid: np.ndarray) -> np.ndarray:
    """log p on ``grid`` of a logistic(centre, scale): each point's mass between the midpoints
    to its neighbours, the tails on the end points."""
    edges = np.concatenate([[-np.inf], 0.5 * (grid[1:] + grid[:-1]), [np.inf]])
    cdf = 0.5 * (np.tanh(0.5 * (edges - centre) / max(float(scale), 1e-12)) + 1.0)
    with np.errstate(divide="ignore"):
        return np.log(np.diff(cdf))
