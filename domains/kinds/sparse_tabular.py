"""The tabular kind's sparse backend: many states, deterministic dynamics as an index array.

`domains.kinds.tabular` keeps dense tables ([A, S, S'] dynamics, [S, O] observations): 86 MB
for 1,640 states, and no [S, O] at all when an observation is a set of things in view. Here
a domain declares a `SparseTabularSpec` instead (``next_state`` [A, S], the user-model
family's observation model as a function ``log_likelihood(obs, theta)``, the assistant's
evidence and what it may show, goal-reaching tasks with a cost per step) and subclasses
`SparseTabularDomain`; the rest comes with the kind, on `assistant.sparse`:

- the Bayes filter (Eq. 1) with the dynamics mixed with uniform in O(S), and the candidate
  search of Eq. 3 (`assistant.sparse.SparseASE`);
- the hindsight policy of each goal by soft Q-iteration, computed when asked and cached;
- the theta family b_theta (theta in [0, 1], what theta weighs is the domain's
  ``log_likelihood``), fitted by a bounded search over theta (`assistant.scalar_fit`);
- the conditions unassisted, random (an admissible observation), naive_ase (theta = 1)
  and ase (the newest version);
- a Bayes-filter simulated user (its own theta and dynamics noise; lapse, forget and
  temperature take it outside the family), the options of the dense kind's ``bayes``;
- simulated episodes stepped together (``run_batch``, `domains.kinds.tabular_batch`, as
  the dense kind's);
- the experimenter's belief map (`domains.kinds.tabular.draw_tabular_beliefs`).

Env contract as the dense kind's: ``info["state"]`` is the true state index; a task is a
goal state.
"""

from __future__ import annotations

import threading
from abc import abstractmethod
from collections import OrderedDict
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from domains.base import Condition, Demo, DomainOptions, DomainPlugin, ModelVersion, Progress, SimulatedUser, UserModelFamily
from domains.kinds.tabular import FLOOR, INITIAL_THETA, BayesUserOptions, conditions_of, draw_tabular_beliefs


@dataclass(frozen=True, eq=False)
class SparseTabularSpec:
    """What a sparse tabular domain declares.

    ``next_state`` [A, S]: the state after action a in s. ``log_likelihood(obs, theta)``:
    log p(obs | s) over states [S] under b_theta (theta = 1: the assistant's own reading).
    ``evidence(obs, info)``: the assistant's log-likelihood over states of a step.
    ``admissible(info)``: the observations it may show this step. ``step_cost``: the
    soft-optimal policy's cost per step; ``horizon``: its sweeps and the episode's length.
    ``xy`` [S, 2]: grid cell (column, row) of each state, ``walkable`` [rows, columns] the
    map's open cells (None: every cell), for the belief map. ``dyn_smoothing``: the user
    model's dynamics noise (mixed with uniform). The initial belief is uniform.
    """

    next_state: np.ndarray
    log_likelihood: Callable[[Any, float], np.ndarray]
    evidence: Callable[[Any, dict], np.ndarray]
    admissible: Callable[[dict], Sequence]
    horizon: int
    step_cost: float = 1.0
    xy: np.ndarray | None = None
    walkable: np.ndarray | None = None
    dyn_smoothing: float = 0.2

    def __post_init__(self):
        nxt = np.asarray(self.next_state)
        if nxt.ndim != 2 or not np.issubdtype(nxt.dtype, np.integer) or nxt.min() < 0 or nxt.max() >= nxt.shape[1]:
            raise ValueError(f"SparseTabularSpec.next_state: expected [A, S] state indices in 0..S-1, got shape {nxt.shape}")
        if self.xy is not None and np.shape(self.xy) != (nxt.shape[1], 2):
            raise ValueError(f"SparseTabularSpec.xy: expected [S={nxt.shape[1]}, 2] grid cells, got {np.shape(self.xy)}")
        if int(self.horizon) < 1:
            raise ValueError("SparseTabularSpec.horizon: expected at least 1 step")

    @property
    def n_states(self) -> int:
        return int(np.shape(self.next_state)[1])


class SparseTabularModels:
    """What a spec gives: the assistant's `assistant.sparse.SparseProblem`, b_theta as
    `assistant.sparse.SparseBeliefModel` s, and soft-Q policies of the goals asked for
    (an LRU cache of ``policy_cache`` goals)."""

    def __init__(self, spec: SparseTabularSpec, policy_cache: int = 512):
        from assistant.sparse import SparseProblem

        self.spec = spec
        n = spec.n_states
        self.log_init = np.full(n, -np.log(n))
        self._policies: OrderedDict[int, np.ndarray] = OrderedDict()
        self._policy_cache = int(policy_cache)
        self._lock = threading.Lock()
        self._models: dict[tuple[float, float], Any] = {}
        self.own = self.belief_model(INITIAL_THETA, FLOOR)
        self.problem = SparseProblem(self.own, spec.evidence, spec.admissible)

    def belief_model(self, theta: float, dyn_smoothing: float | None = None):
        """b_theta with dynamics smoothed by ``dyn_smoothing`` (default: the spec's), once
        per value (frozen: the episodes that use it share it, and so do the rows of a
        batch, `domains.kinds.tabular_batch`)."""
        from assistant.sparse import SparseBeliefModel

        eps = self.spec.dyn_smoothing if dyn_smoothing is None else float(dyn_smoothing)
        theta = float(theta)
        with self._lock:
            hit = self._models.get((theta, eps))
        if hit is None:
            lik = self.spec.log_likelihood
            hit = SparseBeliefModel(self.log_init, self.spec.next_state, eps, lambda o: lik(o, theta), params={"theta": theta})
            with self._lock:
                hit = self._models.setdefault((theta, eps), hit)
        return hit

    def log_policy(self, goal: int) -> np.ndarray:
        """log pi(a | s; goal) [S, A] (Eq. 4's pi), soft Q-iteration for this goal only, cached."""
        from assistant.sparse import log_policy, soft_q_deterministic

        goal = int(goal)
        with self._lock:
            hit = self._policies.get(goal)
            if hit is not None:
                self._policies.move_to_end(goal)
                return hit
        pol = log_policy(soft_q_deterministic(self.spec.next_state, goal, float(self.spec.step_cost), int(self.spec.horizon)))
        pol.setflags(write=False)
        with self._lock:
            self._policies[goal] = pol
            while len(self._policies) > self._policy_cache:
                self._policies.popitem(last=False)
        return pol

    def action_log_likelihood(self, theta: float, demos: list[Demo]) -> float:
        """Eq. 4 summed over the demonstrations' actions, under b_theta."""
        from assistant.sparse import policy_logits

        model = self.belief_model(theta)
        total = 0.0
        for d in demos:
            pol = self.log_policy(int(d.task))
            beliefs = model.filter([int(o) for o in d.shown], [int(a) for a in d.actions])
            for b, a in zip(beliefs, d.actions):
                total += float(policy_logits(pol, b)[int(a)])
        return total

    def fit_theta(self, demos: list[Demo]) -> tuple[float, list[float]]:
        """Maximum-likelihood theta (Eq. 5) in [0, 1]; (theta, negative log-likelihoods tried).
        No demonstrations: theta = 1."""
        from assistant.scalar_fit import UNIT_GRID, minimise_scalar

        if not demos:
            return INITIAL_THETA, []
        return minimise_scalar(lambda t: -self.action_log_likelihood(t, demos), UNIT_GRID)


class SparseTabularFamily(UserModelFamily):
    """theta in [0, 1], JSON params ``{"theta": float}``, no artifact; b_init is theta = 1."""

    def __init__(self, models_of: Callable[[DomainOptions], SparseTabularModels]):
        self.models_of = models_of

    def initial(self, options) -> ModelVersion:
        return ModelVersion({"theta": INITIAL_THETA})

    def fit(self, demos: list[Demo], options, seed: int, progress: Progress | None = None) -> ModelVersion:
        theta, losses = self.models_of(options).fit_theta(demos)
        return ModelVersion({"theta": theta}, losses=tuple(losses))

    def load(self, version: ModelVersion, options):
        """b_theta as a `SparseBeliefModel` (what `SparseASE` reads)."""
        return self.models_of(options).belief_model(float(version.params["theta"]))


def sparse_conditions(models_of: Callable[[DomainOptions], SparseTabularModels]) -> dict[str, Condition]:
    """unassisted, random, naive_ase and ase, each a factory of one episode's assistant."""
    from assistant.sparse import SparseASE, SparseRandom

    return conditions_of(models_of, SparseASE, lambda problem, rng: SparseRandom(problem.candidates, rng))


class SparseFilterUser:
    """The dense kind's `BayesFilterUser` on a `SparseBeliefModel`: tracks a belief and acts
    soft-optimally on it, p(a) = sum_s pi(a|s; goal) b(s) (Eq. 4), sampled with Gumbel
    noise; ``forget``, ``lapse`` and a ``temperature`` other than 1 take it outside the
    family. ``log_belief`` is read for measures only."""

    def __init__(
        self,
        model,
        policy_for: Callable[[int], np.ndarray],
        rng: np.random.Generator,
        lapse: float = 0.0,
        forget: float = 0.0,
        temperature: float = 1.0,
    ):
        self.model, self.policy_for, self.rng, self.lapse = model, policy_for, rng, lapse
        self.forget, self.temperature = forget, temperature
        self.goal: int | None = None
        self.log_belief: np.ndarray | None = None
        self.last_action: int | None = None

    def reset(self, task) -> None:
        self.goal = int(task)
        self.log_policy = self.policy_for(self.goal)
        self.log_belief = None
        self.last_action = None

    def act(self, shown) -> int:
        from assistant.sparse import policy_logits

        if self.log_belief is None or (self.forget and self.rng.random() < self.forget):
            prior = self.model.log_init
        else:
            prior = self.model.predict(self.log_belief, self.last_action)
        self.log_belief = self.model.update(prior, int(shown))
        logits = policy_logits(self.log_policy, self.log_belief)
        if self.temperature != 1.0:
            logits = logits / self.temperature
        self.last_action = int(np.argmax(logits + self.rng.gumbel(size=logits.shape)))
        if self.lapse and self.rng.random() < self.lapse:
            self.last_action = int(self.rng.integers(len(logits)))
        return self.last_action

    def internal_measures(self, info: dict) -> dict:
        """The user's log-belief in the true state after acting."""
        return {} if self.log_belief is None else {"belief_true": float(self.log_belief[info["state"]])}

    def answer_task(self, question=None):
        """Truthful: the index of its goal among the options (the goal without options)."""
        return self.goal if question is None else question.index_of(self.goal)


def make_sparse_user(models: SparseTabularModels, user: BayesUserOptions, rng: np.random.Generator) -> SparseFilterUser:
    """A Bayes-filter user with ``user``'s theta and dynamics noise (forget and temperature
    where its options have them)."""
    return SparseFilterUser(
        models.belief_model(user.theta, user.dyn_smoothing),
        models.log_policy,
        rng,
        lapse=user.lapse,
        forget=getattr(user, "forget", 0.0),
        temperature=getattr(user, "temperature", 1.0),
    )


class SparseTabularDomain(DomainPlugin):
    """A `DomainPlugin` of the sparse tabular kind: implement ``models(options)`` (cached:
    the domain decides what its tables depend on), ``make_env``, ``make_screen``,
    ``controls`` and the measures; conditions, the family, a ``bayes`` simulated user and
    the belief map come with it."""

    @abstractmethod
    def models(self, options: DomainOptions) -> SparseTabularModels:
        """The kind's tables for these options (`SparseTabularModels` of the domain's spec)."""

    def conditions(self) -> dict[str, Condition]:
        if "_conditions" not in self.__dict__:
            self.__dict__["_conditions"] = sparse_conditions(self.models)
        return self.__dict__["_conditions"]

    @property
    def user_model(self) -> UserModelFamily:
        return SparseTabularFamily(self.models)

    def simulated_users(self) -> dict[str, SimulatedUser]:
        def make(options, user: BayesUserOptions, rng):
            return make_sparse_user(self.models(options), user, rng)

        return {
            "bayes": SimulatedUser(BayesUserOptions, make, "inside the model family: a Bayes filter that reads observations with theta")
        }

    def run_batch(self, jobs):
        """Simulated episodes stepped together (`domains.kinds.tabular_batch`)."""
        from domains.kinds.tabular_batch import run_batch

        return run_batch(self, jobs, sparse_users=(SparseFilterUser,))

    def draw_beliefs(self, options, assistant, user, info: dict):
        return draw_tabular_beliefs(self.models(options).spec, assistant, user, info.get("state"))
