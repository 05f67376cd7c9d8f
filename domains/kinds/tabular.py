"""The tabular kind: a domain with discrete states whose observation model is an array.

An author declares a `TabularSpec` (dynamics [A, S, S'], what each observation that may be
shown means [S, O], rewards per task [G, S'], terminal states, the admissible observations
of a step) from the domain's options, and subclasses `TabularDomain`; the rest comes with
the kind, built on `assistant`:

- the assistant's Bayes filter (Eq. 1, `assistant.bayes`) and the candidate search of
  Eq. 3 over the admissible observations (`assistant.tabular.TabularASE`);
- the hindsight policy of every task by soft Q-iteration, terminal states absorbing
  (`assistant.soft_q`);
- the user-model family b_theta (`assistant.user_model.ObservationWeighting`): the user
  reads the observations in ``weighted`` (default: all) as ``theta * p(o|s) + (1 - theta)
  * mean_s p(o|s)``, so theta = 1 is the true model and theta = 0 a user blind to them;
  its fit is a bounded search over theta in [0, 1] (`assistant.scalar_fit`);
- the conditions unassisted, random, naive_ase (theta = 1 throughout) and ase (the newest fit);
- simulated users: ``bayes`` (inside the family: a Bayes filter with its own theta and
  dynamics noise), and outside it ``forgetful`` (loses its belief now and then) and
  ``dynamics`` (trusts its dead reckoning more than the model assumes) and ``temperature``
  (acts more randomly than the soft-optimal policy); all may lapse;
- simulated episodes stepped together (``run_batch``, `domains.kinds.tabular_batch`):
  ASE's and the Bayes-filter users' filters as rows of one array per step, the store the
  one-by-one run writes;
- the experimenter's live belief map (`draw_beliefs`), a grid screen (`GridScreen`) and,
  for tasks without an env of their own, `TabularEnv`, which samples the spec itself.

Env contract: ``info`` carries ``state`` (the true state index, for the belief map and the
simulated users' measures) and ``task`` (the task index into ``rewards``); the kind's
default measures read ``success`` and ``failed`` there when present.

Heavy modules (torch, through `assistant.user_model`) load inside functions, so a
domain's ``plugin.py`` built on this module stays light.
"""

from __future__ import annotations

import math
import threading
from abc import abstractmethod
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, ClassVar, Literal

import gymnasium as gym
import numpy as np
from pydantic import Field

from domains.base import (
    Condition,
    Demo,
    DomainOptions,
    DomainPlugin,
    ModelVersion,
    Progress,
    Screen,
    SimulatedUser,
    TaskQuestion,
    UserModelFamily,
)

INITIAL_THETA = 1.0  # b_init: the assistant's own observation model (what naive ASE keeps)
FIT_START_THETA = 0.5  # where Adam starts (the bounded search ignores it)
FLOOR = 1e-9  # likelihood floor and the assistant's own dynamics smoothing


@dataclass(frozen=True, eq=False)
class TabularSpec:
    """What a tabular domain declares (probabilities, not logs; checked on creation).

    ``transition`` [A, S, S']: p(s'|s, a). ``observation`` [S, O]: p(o|s) of the
    observations the env reports and the assistant may show. ``rewards`` [G, S'] (or [S']
    for one task): reward on arriving in s' for task g, the hindsight policy's. ``horizon``:
    the episode's step limit. ``initial`` [S]: p(s_0) (None: uniform). ``terminal`` [S] or
    [G, S]: absorbing states (goal, holes). ``weighted``: the observations theta weighs
    (None: all). ``evidence(obs, info)``: the assistant's log-likelihood over states of a
    step (None: log ``observation[:, obs]``; `exact_evidence` when it sees the true state).
    ``admissible(info)``: the observation ids the assistant may show this step (None: all).
    ``xy`` [S, 2]: grid cell (column, row) of each state, for the belief map (None: states
    in rows). ``dyn_smoothing``: the user model's dynamics noise (mixed with uniform).
    """

    transition: np.ndarray
    observation: np.ndarray
    rewards: np.ndarray
    horizon: int
    initial: np.ndarray | None = None
    terminal: np.ndarray | None = None
    weighted: np.ndarray | None = None
    evidence: Callable[[Any, dict], np.ndarray] | None = None
    admissible: Callable[[dict], Any] | None = None
    xy: np.ndarray | None = None
    dyn_smoothing: float = 0.1

    def __post_init__(self):
        t, o = np.asarray(self.transition, float), np.asarray(self.observation, float)
        if t.ndim != 3 or t.shape[1] != t.shape[2]:
            raise ValueError(f"TabularSpec.transition: expected shape [A, S, S], got {t.shape}")
        n = t.shape[1]
        if not np.allclose(t.sum(-1), 1.0) or (t < 0).any():
            raise ValueError("TabularSpec.transition: every row p(.|s, a) must be a distribution (non-negative, summing to 1)")
        if o.ndim != 2 or o.shape[0] != n or not np.allclose(o.sum(-1), 1.0) or (o < 0).any():
            raise ValueError(f"TabularSpec.observation: expected [S={n}, O] rows p(.|s) summing to 1, got shape {o.shape}")
        r = np.atleast_2d(np.asarray(self.rewards, float))
        if r.shape[1] != n:
            raise ValueError(f"TabularSpec.rewards: expected [G, S={n}], got shape {np.shape(self.rewards)}")
        if self.initial is not None and (np.shape(self.initial) != (n,) or not np.isclose(np.sum(self.initial), 1.0)):
            raise ValueError(f"TabularSpec.initial: expected a distribution over the {n} states")
        if self.terminal is not None and np.shape(self.terminal) not in ((n,), r.shape):
            raise ValueError(f"TabularSpec.terminal: expected [S={n}] or [G, S]={r.shape}, got {np.shape(self.terminal)}")
        if self.xy is not None and np.shape(self.xy) != (n, 2):
            raise ValueError(f"TabularSpec.xy: expected [S={n}, 2] grid cells, got {np.shape(self.xy)}")
        if int(self.horizon) < 1:
            raise ValueError("TabularSpec.horizon: expected at least 1 step")
        object.__setattr__(self, "transition", t)
        object.__setattr__(self, "observation", o)
        object.__setattr__(self, "rewards", r)

    @property
    def n_states(self) -> int:
        return self.transition.shape[1]

    @property
    def n_obs(self) -> int:
        return self.observation.shape[1]

    def initial_prob(self) -> np.ndarray:
        return np.full(self.n_states, 1.0 / self.n_states) if self.initial is None else np.asarray(self.initial, float)


def exact_evidence(n_states: int, key: str = "state") -> Callable[[Any, dict], np.ndarray]:
    """An assistant that sees the true state (``info[key]``): its log-likelihood is 0 there, log FLOOR elsewhere."""

    def evidence(obs, info) -> np.ndarray:
        out = np.full(n_states, math.log(FLOOR))
        out[int(info[key])] = 0.0
        return out

    return evidence


class TabularModels:
    """Tables derived once from a spec: soft-Q policies of every task, the assistant's
    `assistant.tabular.TabularProblem`, and the family b_theta (matrices cached per theta)."""

    def __init__(self, spec: TabularSpec):
        from assistant.bayes import smooth_log
        from assistant.soft_q import log_policy, soft_q_iteration
        from assistant.tabular import TabularProblem

        self.spec = spec
        self.log_policies = log_policy(soft_q_iteration(spec.transition, spec.rewards, int(spec.horizon), terminal=spec.terminal))
        init = spec.initial_prob()
        self.init_prob = (1 - FLOOR) * init + FLOOR / spec.n_states if (init == 0).any() else init  # full support: KL stays finite
        log_obs = np.log(spec.observation + FLOOR)
        admissible = spec.admissible or (lambda info: None)
        self.problem = TabularProblem(
            log_init=np.log(self.init_prob),
            log_trans=smooth_log(spec.transition, FLOOR),
            n_obs=spec.n_obs,
            evidence=spec.evidence or (lambda obs, info: log_obs[:, int(obs)]),
            candidates=lambda info: None if (c := admissible(info)) is None else np.asarray(c, dtype=int),
            hindsight_log_policy=lambda task: self.log_policies[int(task)],
        )
        self._matrices: dict[tuple, tuple] = {}
        self._lock = threading.Lock()

    def user_model(self, theta: float, dyn_smoothing: float | None = None):
        """b_theta as a torch module (`assistant.user_model.ObservationWeighting`), for the fit."""
        from assistant.user_model import ObservationWeighting

        s = self.spec
        weighted = np.arange(s.n_obs) if s.weighted is None else np.asarray(s.weighted, dtype=int)
        return ObservationWeighting(
            s.observation,
            s.transition,
            self.init_prob,
            weighted=weighted,
            theta=theta,
            dyn_smoothing=s.dyn_smoothing if dyn_smoothing is None else dyn_smoothing,
            obs_floor=FLOOR,
        )

    def matrices(self, theta: float, dyn_smoothing: float | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(log_init, log_trans, log_obs) of b_theta, once per value (assistants and users are made per episode)."""
        key = (float(theta), dyn_smoothing)
        with self._lock:
            if key not in self._matrices:
                self._matrices[key] = self.user_model(theta, dyn_smoothing).matrices()
            return self._matrices[key]

    def belief_model(self, theta: float) -> LoadedModel:
        return LoadedModel(float(theta), self.matrices(theta))


@dataclass(frozen=True)
class LoadedModel:
    """A loaded user-model version: theta and its matrices (what `TabularASE` reads)."""

    theta: float
    _matrices: tuple

    def matrices(self):
        return self._matrices


# -- options, family, conditions --------------------------------------------------------
class FitOptions(DomainOptions):
    """Eq. 5: theta is one bounded scalar, so ``auto`` searches [0, 1] directly; ``adam``
    steps through the unrolled filter with ``lr`` and ``iterations``."""

    method: Literal["auto", "adam", "bounded"] = Field("auto", description="auto: a bounded 1-D search; adam: gradient steps")
    lr: float = Field(5e-2, gt=0, description="Adam's step size")
    iterations: int = Field(1000, ge=1, strict=True, description="Adam's most iterations")
    rel_tol: float = Field(1e-6, ge=0, description="Adam stops when the loss changes less than this (relative)")
    param_tol: float = Field(1e-4, ge=0, description="Adam stops when theta moves less than this")


class TabularOptions(DomainOptions):
    """Options every tabular domain has; a domain's own Options subclass this."""

    fit: FitOptions = Field(FitOptions(), description="how theta is fitted (Eq. 5)")


class TabularFamily(UserModelFamily):
    """theta in [0, 1], JSON params ``{"theta": float}``, no artifact."""

    def __init__(self, models_of: Callable[[DomainOptions], TabularModels]):
        self.models_of = models_of

    def initial(self, options) -> ModelVersion:
        return ModelVersion({"theta": INITIAL_THETA})

    def fit(self, demos: list[Demo], options, seed: int, progress: Progress | None = None) -> ModelVersion:
        from assistant.user_model import Demonstration, fit_user_model

        models = self.models_of(options)
        data = [
            Demonstration(np.asarray(d.shown, dtype=int), np.asarray(d.actions, dtype=int), models.log_policies[int(d.task)]) for d in demos
        ]
        fit = getattr(options, "fit", None) or FitOptions()
        result = fit_user_model(models.user_model(FIT_START_THETA), data, seed=seed, **fit.model_dump())
        return ModelVersion(result.params, losses=tuple(result.losses))

    def load(self, version: ModelVersion, options):
        """b_theta as a torch module (`ObservationWeighting`): its ``theta``, its ``matrices()``."""
        return self.models_of(options).user_model(float(version.params["theta"]))


def standard_conditions(models_of: Callable[[DomainOptions], TabularModels]) -> dict[str, Condition]:
    """unassisted, random, naive_ase and ase, each a factory of one episode's assistant."""
    from assistant.tabular import RandomAssistant, TabularASE

    return conditions_of(models_of, TabularASE, lambda problem, rng: RandomAssistant(problem, rng))


def conditions_of(models_of: Callable[[DomainOptions], Any], ase_class: Any, random_of: Callable[[Any, Any], Any]) -> dict[str, Condition]:
    """The four standard conditions over any backend: ``ase_class(problem, belief_model,
    rng, name=...)`` (Eq. 3 with a user model) and ``random_of(problem, rng)``; the models
    give ``problem`` and ``belief_model(theta)`` (`TabularModels`, the sparse kind's)."""
    from assistant.base import Unassisted

    def naive(ctx):
        m = models_of(ctx.options)
        return ase_class(m.problem, m.belief_model(INITIAL_THETA), ctx.rng, name="naive_ase")

    def ase(ctx):
        if ctx.user_model is None:
            raise ValueError("the ase condition needs a loaded user model (ctx.user_model)")
        return ase_class(models_of(ctx.options).problem, ctx.user_model, ctx.rng, name="ase")

    return {
        "unassisted": Condition(lambda ctx: Unassisted(), description="the ambient observation, passed through"),
        "random": Condition(
            lambda ctx: random_of(models_of(ctx.options).problem, ctx.rng),
            description="an admissible observation, uniformly at random",
        ),
        "naive_ase": Condition(naive, description="ASE with the initial user model (theta = 1) throughout"),
        "ase": Condition(ase, learns=True, description="ASE with the newest fitted theta"),
    }


# -- simulated users --------------------------------------------------------------------
class BayesFilterUser:
    """Tracks a belief with its own (possibly wrong) models and acts soft-optimally on it:
    p(a) = sum_s pi(a|s, task) b(s) (Eq. 4), sampled with Gumbel noise. ``forget`` (the
    belief back to the prior now and then) and ``lapse`` (a random action) take it outside
    the model family, as does a ``temperature`` other than 1 (its logits divided by it);
    ``log_belief`` is read for measures only."""

    def __init__(
        self,
        matrices: tuple,
        log_policies: np.ndarray,
        rng: np.random.Generator,
        lapse: float = 0.0,
        forget: float = 0.0,
        temperature: float = 1.0,
    ):
        self.log_init, self.log_trans, self.log_obs = matrices
        self.log_policies, self.rng, self.lapse, self.forget = log_policies, rng, lapse, forget
        self.temperature = temperature
        self.task = 0
        self.log_belief: np.ndarray | None = None
        self.last_action: int | None = None

    def reset(self, task) -> None:
        self.task, self.log_belief, self.last_action = int(task), None, None

    def act(self, shown) -> int:
        from scipy.special import logsumexp

        from assistant.bayes import predict, update

        if self.log_belief is None or (self.forget and self.rng.random() < self.forget):
            prior = self.log_init
        else:
            prior = predict(self.log_belief, self.log_trans[self.last_action])
        self.log_belief = update(prior, self.log_obs, int(shown))
        logits = logsumexp(self.log_policies[self.task] + self.log_belief[:, None], axis=0) / self.temperature
        self.last_action = int(np.argmax(logits + self.rng.gumbel(size=logits.shape)))
        if self.lapse and self.rng.random() < self.lapse:
            self.last_action = int(self.rng.integers(len(logits)))
        return self.last_action

    def internal_measures(self, info: dict) -> dict:
        """The user's log-belief in the true state after acting."""
        return {} if self.log_belief is None else {"belief_true": float(self.log_belief[int(info["state"])])}

    def answer_task(self, question=None):
        return self.task if question is None else question.index_of(self.task)


class BayesUserOptions(DomainOptions):
    theta: float = Field(
        0.0, ge=0.0, le=1.0, description="how much the user reads the weighted observations (1: their true meaning, 0: none)"
    )
    dyn_smoothing: float = Field(0.2, ge=0.0, le=1.0, description="the user's own dynamics noise")
    lapse: float = Field(0.0, ge=0.0, le=1.0, description="probability of a random action, outside the model family")


class ForgetfulUserOptions(BayesUserOptions):
    forget: float = Field(0.1, ge=0.0, le=1.0, description="probability per step of losing the belief (back to the prior)")


class DynamicsUserOptions(BayesUserOptions):
    dyn_smoothing: float = Field(0.02, ge=0.0, le=1.0, description="the user's own dynamics noise (the model assumes the spec's)")


class TemperatureUserOptions(BayesUserOptions):
    temperature: float = Field(2.0, gt=0.0, description="the policy's temperature (the model's is 1)")


def make_bayes_user(models: TabularModels, user: BayesUserOptions, rng: np.random.Generator) -> BayesFilterUser:
    """A Bayes-filter user with ``user``'s theta and dynamics noise (and forget,
    temperature where its options have them)."""
    return BayesFilterUser(
        models.matrices(user.theta, user.dyn_smoothing),
        models.log_policies,
        rng,
        lapse=user.lapse,
        forget=getattr(user, "forget", 0.0),
        temperature=getattr(user, "temperature", 1.0),
    )


def standard_users(models_of: Callable[[DomainOptions], TabularModels]) -> dict[str, SimulatedUser]:
    def make(options, user: BayesUserOptions, rng):
        return make_bayes_user(models_of(options), user, rng)

    return {
        "bayes": SimulatedUser(
            BayesUserOptions, make, "inside the model family: a Bayes filter that reads the weighted observations with theta"
        ),
        "forgetful": SimulatedUser(ForgetfulUserOptions, make, "outside the family: loses its belief with probability forget per step"),
        "dynamics": SimulatedUser(DynamicsUserOptions, make, "outside the family: its own dynamics noise (0.02) is not the model's"),
        "temperature": SimulatedUser(
            TemperatureUserOptions, make, "outside the family: acts with its policy's logits divided by temperature (2)"
        ),
    }


# -- what the experimenter and the participant see -----------------------------------------
def draw_tabular_beliefs(spec: Any, assistant: np.ndarray, user: np.ndarray, state: int | None) -> np.ndarray:
    """The assistant's and the predicted participant's belief (log-probabilities over
    states), summed per grid cell of ``spec.xy``; the true cell marked (and, for a sparse
    spec with a ``walkable`` map, the closed cells greyed)."""
    from domains.kinds.belief_maps import draw_belief_maps

    xy = np.asarray(spec.xy if spec.xy is not None else _rows(spec.n_states), dtype=int)
    true_xy = None if state is None else tuple(int(v) for v in xy[int(state)])
    walkable = getattr(spec, "walkable", None)
    h, w = walkable.shape if walkable is not None else (int(xy[:, 1].max()) + 1, int(xy[:, 0].max()) + 1)
    return draw_belief_maps(xy, w, h, np.exp(assistant), np.exp(user), true_xy, walkable=walkable)


def _rows(n: int) -> np.ndarray:
    w = math.ceil(math.sqrt(n))
    return np.array([(s % w, s // w) for s in range(n)])


class GridScreen(Screen):
    """A map of coloured cells ([rows, columns, 3] uint8 ``colors``) with the cell of the
    shown observation ringed (``cell_of(shown)`` -> (column, row) or None), a caption, and
    the episode's goal outlined in green (``goal_of(task)`` -> (column, row) or None), so
    that the participant knows the task they are asked about at the end."""

    task: Any = None

    def __init__(
        self,
        colors: np.ndarray,
        cell_of: Callable[[Any], tuple[int, int] | None],
        caption: Callable[[Any], str] = lambda shown: "",
        cell_px: int = 96,
        goal_of: Callable[[Any], tuple[int, int] | None] | None = None,
    ):
        self.colors, self.cell_of, self.caption, self.cell_px = np.asarray(colors, np.uint8), cell_of, caption, cell_px
        self.goal_of = goal_of

    def frame(self, shown) -> np.ndarray:
        from PIL import Image, ImageDraw, ImageFont

        px, (rows, cols) = self.cell_px, self.colors.shape[:2]
        img = Image.new("RGB", (cols * px, rows * px + 48), (250, 250, 247))
        img.paste(Image.fromarray(self.colors).resize((cols * px, rows * px), Image.NEAREST))
        draw = ImageDraw.Draw(img)
        for i in range(1, cols):
            draw.line([(i * px, 0), (i * px, rows * px)], fill=(120, 120, 130))
        for j in range(1, rows):
            draw.line([(0, j * px), (cols * px, j * px)], fill=(120, 120, 130))
        goal = self.goal_of(self.task) if self.goal_of is not None and self.task is not None else None
        if goal is not None:
            gx, gy = goal
            draw.rectangle([gx * px + 4, gy * px + 4, (gx + 1) * px - 4, (gy + 1) * px - 4], outline=(30, 150, 60), width=max(4, px // 14))
        cell = self.cell_of(shown)
        if cell is not None:
            x, y = cell
            draw.ellipse(
                [x * px + px // 5, y * px + px // 5, (x + 1) * px - px // 5, (y + 1) * px - px // 5],
                outline=(245, 140, 20),
                width=max(3, px // 12),
            )
        draw.text((8, rows * px + 12), self.caption(shown), fill=(30, 32, 38), font=ImageFont.load_default(size=20))
        return np.asarray(img, dtype=np.uint8)


class TabularEnv(gym.Env):
    """A gymnasium env that samples a spec: s_0 ~ initial, o ~ observation[s],
    s' ~ transition[a, s]; reward ``rewards[task, s']``; it ends in a terminal state and is
    truncated after ``horizon`` steps. The task is drawn uniformly (``reset(options={"task": g})``
    picks it). ``info``: state, task, t, success (arrived where the task rewards), failed
    (in another terminal state)."""

    metadata = {"render_modes": []}

    def __init__(self, spec: TabularSpec):
        self.tabular = spec  # (gymnasium's env.spec is its registration)
        self.observation_space = gym.spaces.Discrete(spec.n_obs)
        self.action_space = gym.spaces.Discrete(spec.transition.shape[0])
        self._terminal = np.zeros(spec.rewards.shape, bool) if spec.terminal is None else np.broadcast_to(spec.terminal, spec.rewards.shape)
        self.state = self.task = self.t = 0

    def _obs(self) -> int:
        return int(self.np_random.choice(self.tabular.n_obs, p=self.tabular.observation[self.state]))

    def _info(self) -> dict:
        done = bool(self._terminal[self.task, self.state])
        success = done and self.tabular.rewards[self.task, self.state] > 0
        return {"state": int(self.state), "task": int(self.task), "t": self.t, "success": bool(success), "failed": done and not success}

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        task = int(self.np_random.integers(self.tabular.rewards.shape[0]))
        self.task = int((options or {}).get("task", task))
        self.state, self.t = int(self.np_random.choice(self.tabular.n_states, p=self.tabular.initial_prob())), 0
        return self._obs(), self._info()

    def step(self, action):
        if not self.action_space.contains(action):
            raise ValueError(f"invalid action {action!r}; expected one of 0..{self.action_space.n - 1}")
        self.state = int(self.np_random.choice(self.tabular.n_states, p=self.tabular.transition[int(action), self.state]))
        self.t += 1
        terminated = bool(self._terminal[self.task, self.state])
        return (
            self._obs(),
            float(self.tabular.rewards[self.task, self.state]),
            terminated,
            (not terminated) and self.t >= self.tabular.horizon,
            self._info(),
        )


# -- the plugin base ----------------------------------------------------------------------
class TabularDomain(DomainPlugin):
    """A `DomainPlugin` of the tabular kind: implement ``spec(options)`` (cached per
    options), ``make_env``, ``make_screen`` and ``controls``; conditions, the user-model
    family, simulated users, the belief map, measures (``success``, ``failed``, ``steps``
    from ``info``) and the task question (none for one task) come with it."""

    Options: ClassVar[type[DomainOptions]] = TabularOptions
    default_user: ClassVar[str | None] = "bayes"
    _lock: ClassVar[threading.Lock] = threading.Lock()

    @abstractmethod
    def spec(self, options: DomainOptions) -> TabularSpec:
        """The domain's arrays for these options."""

    def models(self, options: DomainOptions) -> TabularModels:
        key = options.model_dump_json()
        with self._lock:
            cache = self.__dict__.setdefault("_models", {})
            if key not in cache:
                cache[key] = TabularModels(self.spec(options))
            return cache[key]

    def make_env(self, options):
        return TabularEnv(self.spec(options))

    def run_batch(self, jobs):
        """Simulated episodes stepped together (`domains.kinds.tabular_batch`)."""
        from domains.kinds.tabular_batch import run_batch

        return run_batch(self, jobs, dense_users=(BayesFilterUser,))

    def conditions(self) -> dict[str, Condition]:
        if "_conditions" not in self.__dict__:
            self.__dict__["_conditions"] = standard_conditions(self.models)
        return self.__dict__["_conditions"]

    @property
    def user_model(self) -> UserModelFamily:
        return TabularFamily(self.models)

    def simulated_users(self) -> dict[str, SimulatedUser]:
        return standard_users(self.models)

    def admissible(self, options, info: dict):
        return self.models(options).problem.candidates(info)

    def draw_beliefs(self, options, assistant, user, info: dict):
        return draw_tabular_beliefs(self.models(options).spec, assistant, user, info.get("state"))

    def describe_task(self, task: int) -> str:
        return f"task {int(task) + 1}"

    def task_question(self, task, rng, options) -> TaskQuestion | None:
        """None for one task; otherwise the task among up to three others, shuffled."""
        n = self.models(options).spec.rewards.shape[0]
        if n == 1:
            return None
        others = [int(g) for g in rng.permutation(n) if int(g) != int(task)][:3]
        values = [int(task), *others]
        values = tuple(values[i] for i in rng.permutation(len(values)))
        return TaskQuestion("Which was your task?", tuple(self.describe_task(g) for g in values), values)

    def measures(self, info: dict, action, next_info: dict) -> dict:
        return {"success": bool(next_info.get("success", False)), "failed": bool(next_info.get("failed", False))}

    def episode_measures(self, steps: list[dict]) -> dict[str, float]:
        """success (reached the task's goal), failed (another terminal state), steps (to
        the end), and the mean log-belief in the true state (simulated users)."""
        beliefs = [m["belief_true"] for m in steps if "belief_true" in m]
        return {
            "success": float(any(m["success"] for m in steps)),
            "failed": float(any(m["failed"] for m in steps)),
            "steps": float(len(steps)),
            "belief_true": float(np.mean(beliefs)) if beliefs else float("nan"),
        }
