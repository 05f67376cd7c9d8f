"""What ASE knows about indoor navigation: the tables derived from a floor, and b_theta.

Observations are sets of categories (bit masks, `domains.indoor.env`). The belief update
of the paper's assistant, b, reads them as follows (log-likelihoods over poses):

- the empty set (nothing said): uninformative;
- one category k: p(k | s), the share of the view k fills among the visible categories
  (what an ambient report would be);
- several categories V: 1 where exactly V is in view, else the floor 1e-9 (what the
  assistant's camera tells it, every step, as its own evidence).

The user-model family b_theta has one parameter, theta in [0, 1]: how much of a
multi-object observation the user takes in, theta * p(V | s) + (1 - theta) * mean_s p(V | s).
theta = 1 is b itself; theta = 0 ignores every observation of more than one object: the
paper's bandwidth-limited b_H. Two families, by the domain option ``user_model``:

- ``known`` (default; the paper's Q3, "the assistant knows b_H"): the singleton {b_H};
  every version, fitted or not, is ``{"theta": 0.0}``;
- ``fit``: b_init is b (theta = 1); a fit maximises the action likelihood of Eq. 5 over
  theta in [0, 1] (a grid that includes both ends, refined by bounded Brent; exact,
  deterministic, no gradients: one scalar).

Dynamics in every user model are the true ones mixed with uniform by ``dyn_smoothing``
(0.2, the paper's simulations); the assistant's own use 1e-9.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from functools import lru_cache

import numpy as np

from assistant.scalar_fit import UNIT_GRID, minimise_scalar
from assistant.sparse import SparseBeliefModel, SparseProblem, log_policy, policy_logits, soft_q_deterministic
from domains.base import Demo, ModelVersion, Progress, UserModelFamily
from domains.indoor.env import NOTHING
from domains.indoor.floorplan import N_CATEGORIES, generate
from domains.indoor.world import IndoorWorld

FLOOR = 1e-9  # likelihood floor, and the true env's dynamics smoothing
BANDWIDTH_THETA = 0.0  # b_H: ignores any observation of more than one object
OWN_THETA = 1.0  # b: the assistant's own belief update
FIT_GRID = UNIT_GRID
ALL_SINGLETONS = tuple(1 << k for k in range(N_CATEGORIES))


def is_single(obs: int) -> bool:
    obs = int(obs)
    return obs != 0 and obs & (obs - 1) == 0


class IndoorModels:
    """Tables derived once from a floor: the assistant's filter, its evidence, the
    candidates it may show, b_theta, and soft-Q policies for the goals asked for (cached)."""

    def __init__(self, world: IndoorWorld, dyn_smoothing: float = 0.2, step_cost: float = 3.0, horizon: int = 100, policy_cache: int = 512):
        self.world = world
        self.dyn_smoothing = float(dyn_smoothing)
        self.step_cost = float(step_cost)
        self.horizon = int(horizon)
        n = world.n_states
        self.log_init = np.full(n, -np.log(n))
        self.log_single = np.log(world.obs_prob + FLOOR)  # [S, K]
        self._bits = world.visible_bits
        self._policies: OrderedDict[int, np.ndarray] = OrderedDict()
        self._policy_cache = int(policy_cache)
        self._lock = threading.Lock()
        self.own = self.belief_model(OWN_THETA, FLOOR)
        self.problem = SparseProblem(self.own, self._evidence, self.candidates)

    # -- observation likelihoods ------------------------------------------------
    def log_likelihood(self, obs: int, theta: float) -> np.ndarray:
        obs = int(obs)
        if obs == NOTHING:
            return np.zeros(self.world.n_states)
        if is_single(obs):
            return self.log_single[:, obs.bit_length() - 1]
        match = (self._bits == obs).astype(float)
        return np.log(theta * match + (1.0 - theta) * match.mean() + FLOOR)

    def belief_model(self, theta: float, dyn_smoothing: float | None = None) -> SparseBeliefModel:
        """b_theta with dynamics smoothed by ``dyn_smoothing`` (default: the model's)."""
        eps = self.dyn_smoothing if dyn_smoothing is None else float(dyn_smoothing)
        theta = float(theta)
        return SparseBeliefModel(
            self.log_init, self.world.next_state, eps, lambda o: self.log_likelihood(o, theta), params={"theta": theta}
        )

    # -- the assistant's side ---------------------------------------------------
    def _evidence(self, obs, info: dict) -> np.ndarray:
        """The assistant's camera: exactly the set in view, every step (the report aside)."""
        return np.where(self._bits == int(info["visible_bits"]), 0.0, np.log(FLOOR))

    def candidates(self, info: dict) -> list[int]:
        """What may be shown: nothing on a step without a report; otherwise each visible
        category alone, and the whole visible set."""
        if not info["report"]:
            return [NOTHING]
        out = [1 << k for k in info["visible"]]
        if len(out) > 1:
            out.append(int(info["visible_bits"]))
        return out

    # -- the hindsight policy (Eq. 4) ---------------------------------------------
    def log_policy(self, goal: int) -> np.ndarray:
        """log pi(a | s; goal) [S, A], soft Q-iteration for this goal only, cached."""
        goal = int(goal)
        with self._lock:
            hit = self._policies.get(goal)
            if hit is not None:
                self._policies.move_to_end(goal)
                return hit
        q = soft_q_deterministic(self.world.next_state, goal, self.step_cost, self.horizon)
        pol = log_policy(q)
        pol.setflags(write=False)
        with self._lock:
            self._policies[goal] = pol
            while len(self._policies) > self._policy_cache:
                self._policies.popitem(last=False)
        return pol

    def action_log_likelihood(self, theta: float, demos: list[Demo]) -> float:
        """Eq. 4 summed over the demonstrations' actions, under b_theta."""
        model = self.belief_model(theta)
        total = 0.0
        for d in demos:
            pol = self.log_policy(int(d.task))
            beliefs = model.filter([int(o) for o in d.shown], [int(a) for a in d.actions])
            for b, a in zip(beliefs, d.actions):
                total += float(policy_logits(pol, b)[int(a)])
        return total


@lru_cache(maxsize=4)
def world_for(floor_seed: int = 0, ambient: str = "share") -> IndoorWorld:
    return IndoorWorld(generate(floor_seed), ambient=ambient)


@lru_cache(maxsize=8)
def models_for(
    floor_seed: int = 0, dyn_smoothing: float = 0.2, step_cost: float = 3.0, horizon: int = 100, ambient: str = "share"
) -> IndoorModels:
    """One set of tables per process and setting (the ray cast is the cost, ~0.2 s, once per floor)."""
    return IndoorModels(world_for(floor_seed, ambient), dyn_smoothing, step_cost, horizon)


def models_of(options) -> IndoorModels:
    return models_for(
        int(options.floor_seed), float(options.dyn_smoothing), float(options.step_cost), int(options.max_steps), str(options.ambient)
    )


def fit_theta(models: IndoorModels, demos: list[Demo]) -> tuple[float, list[float]]:
    """Maximum-likelihood theta (Eq. 5) in [0, 1] (`assistant.scalar_fit`); returns
    (theta, negative log-likelihoods tried)."""
    if not demos:
        return OWN_THETA, []
    return minimise_scalar(lambda t: -models.action_log_likelihood(t, demos), FIT_GRID)


class IndoorFamily(UserModelFamily):
    """theta in [0, 1], JSON params ``{"theta": float}``, no artifact (see the module doc)."""

    def initial(self, options) -> ModelVersion:
        return ModelVersion({"theta": BANDWIDTH_THETA if options.user_model == "known" else OWN_THETA})

    def fit(self, demos: list[Demo], options, seed: int, progress: Progress | None = None) -> ModelVersion:
        if options.user_model == "known":
            return ModelVersion({"theta": BANDWIDTH_THETA})
        theta, losses = fit_theta(models_of(options), demos)
        return ModelVersion({"theta": theta}, losses=tuple(losses))

    def load(self, version: ModelVersion, options) -> SparseBeliefModel:
        return models_of(options).belief_model(float(version.params["theta"]))
