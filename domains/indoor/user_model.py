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
(0.2, the paper's simulations); the assistant's own use 1e-9. The filter, the policies,
the fit and the conditions are the sparse tabular kind's (`domains.kinds.sparse_tabular`);
this module declares the floor's spec.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from domains.base import Demo, ModelVersion, Progress
from domains.indoor.env import NOTHING
from domains.indoor.floorplan import N_CATEGORIES, generate
from domains.indoor.world import IndoorWorld
from domains.kinds.sparse_tabular import SparseTabularFamily, SparseTabularModels, SparseTabularSpec
from domains.kinds.tabular import FLOOR, INITIAL_THETA

BANDWIDTH_THETA = 0.0  # b_H: ignores any observation of more than one object
OWN_THETA = INITIAL_THETA  # b: the assistant's own belief update
ALL_SINGLETONS = tuple(1 << k for k in range(N_CATEGORIES))


def is_single(obs: int) -> bool:
    obs = int(obs)
    return obs != 0 and obs & (obs - 1) == 0


class IndoorModels(SparseTabularModels):
    """A floor's spec on the sparse tabular kind: the observation likelihoods, the
    assistant's evidence (its camera) and the candidates it may show."""

    def __init__(self, world: IndoorWorld, dyn_smoothing: float = 0.2, step_cost: float = 3.0, horizon: int = 100, policy_cache: int = 512):
        self.world = world
        self.log_single = np.log(world.obs_prob + FLOOR)  # [S, K]
        self._bits = world.visible_bits
        spec = SparseTabularSpec(
            world.next_state,
            self.log_likelihood,
            self._evidence,
            self.candidates,
            horizon=int(horizon),
            step_cost=float(step_cost),
            xy=world.cells[np.arange(world.n_states) // 4],
            walkable=world.plan.walkable,
            dyn_smoothing=float(dyn_smoothing),
        )
        super().__init__(spec, policy_cache)

    def log_likelihood(self, obs: int, theta: float) -> np.ndarray:
        obs = int(obs)
        if obs == NOTHING:
            return np.zeros(self.world.n_states)
        if is_single(obs):
            return self.log_single[:, obs.bit_length() - 1]
        match = (self._bits == obs).astype(float)
        return np.log(theta * match + (1.0 - theta) * match.mean() + FLOOR)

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


class IndoorFamily(SparseTabularFamily):
    """The kind's theta family, or (``user_model: known``) the singleton {b_H} (see the module doc)."""

    def __init__(self):
        super().__init__(models_of)

    def initial(self, options) -> ModelVersion:
        return ModelVersion({"theta": BANDWIDTH_THETA}) if options.user_model == "known" else super().initial(options)

    def fit(self, demos: list[Demo], options, seed: int, progress: Progress | None = None) -> ModelVersion:
        if options.user_model == "known":
            return ModelVersion({"theta": BANDWIDTH_THETA})
        return super().fit(demos, options, seed, progress)
