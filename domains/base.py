"""The domain contract: what every domain gives the rest of the platform, typed.

A domain is one folder (``env.py``, ``render.py``, ``users.py``, ``user_model.py``,
``conditions.py``, ``plugin.py``, ``networks.py`` where it has networks) whose
``plugin.py`` defines ``PLUGIN``, an instance of a `DomainPlugin` subclass, found by name
through `domains.registry`. ``plugin.py`` stays light (no torch, no Box2D at import): the
CLI imports every plugin for ``--help``; heavy modules load inside the methods.

Everything a study needs about a domain goes through the plugin:

- ``Options`` (a `DomainOptions` pydantic model, unknown keys refused): the protocol's
  ``options``; ``protocol check`` validates them with their key path.
- ``make_env(options)``: the true world, a gymnasium env.
- ``conditions()``: name -> `Condition`, a factory of a fresh assistant per episode.
- ``user_model``: the `UserModelFamily` (hypothesis space) ASE learns in, or None.
- ``simulated_users()``: name -> `SimulatedUser`, each with its own options model.
- ``make_screen``, ``task_question``, ``measures(info, action, next_info)``,
  ``episode_measures(steps)``, ``codec`` (what of an observation is stored), ``prepare``.
- ``simulation`` (a `Simulation`, declarative): which protocol ``ase-study simulate
  <name>`` runs and what its report shows; its flags come from the options models.
- ``analysis`` (an `AnalysisSpec`): which measures ``ase-study analyze`` reports, their
  names, per-step curves, and the paper's figures to print beside ours.
- ``codec.describe(value)``: a readable name of a stored observation, for exports.
- optional: ``train_command`` (``ase-study train <name>``), ``sweep_command``
  (``ase-study sweep <name>``), ``run_batch(jobs)`` (simulated episodes stepped together).
"""

from __future__ import annotations

import hashlib
import json
from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, ClassVar

from pydantic import BaseModel, ConfigDict

Progress = Callable[[float, str], None]  # (fraction done in [0, 1], what is happening)


class DomainOptions(BaseModel):
    """Base of every options model: immutable, and unknown keys are an error.

    ``absent_means``: for options added after data were first stored, what an episode
    stored without them ran with (its behaviour then), when that differs from today's
    default. The store keeps every episode's complete options, so only episodes written
    before an option existed lack it; replay and analysis read them through
    `DomainPlugin.stored_options` and reproduce exactly what ran.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)
    absent_means: ClassVar[dict[str, Any]] = {}


class NoOptions(DomainOptions):
    """A domain (or simulated user) without options."""


@dataclass(frozen=True)
class Controls:
    """How a participant drives the task: key -> action, turn-based or real-time at ``rate_hz``."""

    keys: dict[str, Any]
    legend: dict[str, str]
    realtime: bool = False
    rate_hz: float | None = None
    idle_action: Any = None  # real-time: the action when no key is held

    def __post_init__(self) -> None:
        if self.realtime and self.rate_hz is None:
            raise ValueError("Controls: realtime=True needs rate_hz (steps per second)")


@dataclass(frozen=True)
class Demo:
    """One finished episode as user-model training data: what was shown, what was done, the stated task."""

    shown: list
    actions: list
    task: Any


@dataclass(frozen=True)
class TaskQuestion:
    """The end-of-episode question: "what task were you doing?" as a multiple choice."""

    prompt: str
    options: tuple[str, ...]
    values: tuple  # the task each option stands for

    def task_for(self, answer: int) -> Any:
        if not 0 <= int(answer) < len(self.options):
            raise ValueError(f"answer {answer!r} is not one of the {len(self.options)} options")
        return self.values[int(answer)]

    def index_of(self, task: Any) -> int:
        return self.values.index(task)


class Screen:
    """Draws the participant's view of one episode; domains subclass it."""

    env: Any = None

    def bind(self, env: Any) -> None:
        """The episode's environment, for screens that draw the world itself (e.g. the lander)."""
        self.env = env

    def reset(self, task: Any) -> None:
        self.task = task

    def frame(self, shown: Any):
        """RGB uint8 array [H, W, 3] for the observation being shown."""
        raise NotImplementedError

    def observe_action(self, action: Any) -> None:
        """The participant acted (screens with history, e.g. practice shading, use this)."""

    def speech(self, shown: Any) -> str | None:
        """Words the browser says aloud with this frame (speech synthesis); None: silence."""
        return None


@dataclass(frozen=True)
class ModelVersion:
    """One user model: JSON ``params`` and, for network models, an ``artifact`` (bytes,
    e.g. a torch state dict) that `UserModelFamily.load` needs besides the params."""

    params: dict
    artifact: bytes | None = None
    losses: tuple[float, ...] = ()

    @property
    def sha256(self) -> str | None:
        return None if self.artifact is None else hashlib.sha256(self.artifact).hexdigest()


class UserModelFamily(ABC):
    """The hypothesis space b_theta of how a participant forms beliefs (paper Eq. 4-5).

    ``initial`` is b_init (naive ASE uses it throughout; ASE until its first fit), ``fit``
    the maximum-likelihood model on demonstrations (Eq. 5), ``load`` turns a stored version
    into what the domain's conditions use. All three are deterministic given their
    arguments, so replay rebuilds exactly the model an episode had.
    """

    @abstractmethod
    def initial(self, options: DomainOptions) -> ModelVersion: ...

    @abstractmethod
    def fit(self, demos: list[Demo], options: DomainOptions, seed: int, progress: Progress | None = None) -> ModelVersion: ...

    @abstractmethod
    def load(self, version: ModelVersion, options: DomainOptions) -> Any: ...


@dataclass(frozen=True)
class AssistantContext:
    """What a condition's factory gets for one episode. ``user_model`` is the loaded model
    version for conditions that learn (None otherwise); ``rng`` the episode's assistant
    generator, the only randomness an assistant may use (replay depends on it)."""

    options: DomainOptions
    rng: Any  # numpy.random.Generator
    user_model: Any = None


@dataclass(frozen=True)
class Condition:
    """A condition of the domain: ``make(context)`` builds a fresh assistant for one episode.
    ``learns``: it uses the newest fitted user-model version (the initial one until a fit)."""

    make: Callable[[AssistantContext], Any]
    learns: bool = False
    description: str = ""


@dataclass(frozen=True)
class SimulatedUser:
    """A simulated participant: ``make(domain_options, user_options, rng)`` builds one for
    one episode. It acts like any participant (``reset``, ``act``, ``answer_task``) and may
    offer ``internal_measures(info) -> dict``: its internal state scored against the true
    ``info`` after it acted (e.g. its log-belief in the true state), stored with the step's
    measures and never shown to an assistant."""

    Options: type[DomainOptions]
    make: Callable[[DomainOptions, DomainOptions, Any], Any]
    description: str = ""


class ObservationCodec:
    """What of an observation is stored, and how replay compares it.

    ``encode`` returns a JSON-friendly value (stored canonically); ``decode`` gives back
    what the domain's user-model fit and screens take. The default stores ints, floats and
    arrays as they are (floats round-trip exactly through JSON).
    """

    def encode(self, obs: Any) -> Any:
        return _plain(obs)

    def decode(self, data: Any) -> Any:
        return data

    def same(self, stored: Any, replayed: Any) -> bool:
        """``stored`` is the decoded JSON of the stored value, ``replayed`` a fresh observation."""
        return json.dumps(stored, sort_keys=True) == json.dumps(self.encode(replayed), sort_keys=True)

    def describe(self, stored: Any) -> str | None:
        """A readable name of a stored observation (the decoded JSON), for exports and
        reports; None when the domain has none (the stored value speaks for itself)."""
        return None


def _plain(value: Any) -> Any:
    if hasattr(value, "tolist"):  # numpy arrays and scalars
        return value.tolist()
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    return value


@dataclass
class EpisodeJob:
    """One simulated episode for `DomainPlugin.run_batch`: everything the one-at-a-time
    path (`sessions.run.runner.SessionRunner.run_episode`) would build it from. ``seeds``:
    `sessions.protocol.schedule.episode_seeds`; ``user_model``: the loaded version of a learning
    condition (None otherwise); ``user``/``user_options``: the simulated participant."""

    condition: str
    options: DomainOptions
    seeds: dict
    reset_options: dict | None
    user: SimulatedUser
    user_options: DomainOptions
    user_model: Any = None


@dataclass
class BatchedEpisode:
    """What `DomainPlugin.run_batch` gives back per job: the episode as the step loop
    would have produced it, and the simulated user's ``answer_task(question)``."""

    episode: Any  # assistant.loop.Episode
    answer_task: Callable[[Any], Any]


@dataclass(frozen=True)
class SimulateValues:
    """What ``ase-study simulate <domain>`` was asked for, validated (plain values, no parser):
    ``episodes`` per condition, ``seed`` and ``user`` (None: the protocol's), ``options``
    the domain options given as flags, ``user_options`` the ``--user-*`` flags given, and
    ``flags`` the simulation's own flags (an instance of `Simulation.Flags`, defaults filled)."""

    episodes: int
    seed: int | None = None
    user: str | None = None
    options: dict = field(default_factory=dict)
    user_options: dict = field(default_factory=dict)
    flags: Any = None


@dataclass(frozen=True)
class Paired:
    """A paired difference in the simulation report: ``a`` minus ``b`` in ``measure`` over
    episodes on the same tasks (`sessions.analysis.StudyAnalysis.paired`), reported as
    ``comparisons[key]`` (default ``<a>_vs_<b>``) when both conditions ran."""

    measure: str
    a: str
    b: str
    key: str | None = None

    @property
    def name(self) -> str:
        return self.key or f"{self.a}_vs_{self.b}"


@dataclass(frozen=True)
class Simulation:
    """``ase-study simulate <domain>``: a simulation is a study with simulated participants.

    Declarative: the CLI makes the flags (``--episodes``, ``--seed``, ``--user``, a
    ``--user-<option>`` per option of every simulated user, a ``--<option>`` per scalar field
    of the domain's ``Options``, a flag per field of ``Flags``; help from the fields'
    descriptions) and applies them to ``protocols/<protocol>.yaml`` (``--episodes`` per
    condition of every block); ``configure(data, values)`` then makes the domain's own edits
    (edit ``data`` in place or return a new dict). ``exclude``: options ``configure`` sets
    itself (no flag). ``episodes``: the default of ``--episodes``. ``protocol``: the name
    of a protocol in ``protocols/`` or the path of a YAML file (a domain in its own package
    ships its own: ``str(Path(__file__).with_name("simulation.yaml"))``).

    The report (``--json``, or a table) is built from the analysed store: per condition
    that ran (in the domain's order; its episodes from ``blocks(analysis)`` -> condition ->
    block, default every episode, or the last block with `AnalysisSpec.last_block`) ``n``
    and each ``summary`` measure (default
    `AnalysisSpec.measures`) with ``<measure>_se``; ``curves``: report key -> step measure,
    its per-step mean and SE; ``paired`` differences under ``comparisons``; ``fitted``:
    the last fit's parameters as ``<name>_hat``; ``extra_report(analysis, report)``: more
    keys (data, not text) added to or replacing the report's, its ``conditions`` entries
    added to each condition's row.
    """

    protocol: str
    episodes: int = 10
    Flags: type[BaseModel] = NoOptions
    configure: Callable[[dict, SimulateValues], dict | None] | None = None
    exclude: tuple[str, ...] = ()
    summary: tuple[str, ...] | None = None
    curves: dict[str, str] = field(default_factory=dict)
    paired: tuple[Paired, ...] = ()
    fitted: tuple[str, ...] = ()
    blocks: Callable[[Any], dict[str, str | None]] | None = None
    extra_report: Callable[[Any, dict], dict | None] | None = None


@dataclass(frozen=True)
class PaperResult:
    """A statistic the paper reports for people, printed beside ours by ``analyze``:
    ``measure`` compared between ``conditions`` by a one-way repeated-measures ANOVA."""

    measure: str
    conditions: tuple[str, ...]
    F: float
    df: tuple[int, int]
    note: str = ""
    participants: int | None = None  # people in the within-subject test: d_z = sqrt(F / n) for a 1-df F


@dataclass(frozen=True)
class AnalysisSpec:
    """How ``ase-study analyze`` reads a domain's study.

    ``measures``: the dependent measures (keys of ``episode_measures``), in report order
    (None: every one); ``labels``: their readable names; ``curves``: step measures drawn
    per step with standard-error bands (name -> label); ``last_block``: each condition is
    analysed in the last block it ran in (its evaluation, when it also trained earlier);
    ``paper``: the paper's statistics for people.
    """

    measures: tuple[str, ...] | None = None
    labels: dict[str, str] = field(default_factory=dict)
    curves: dict[str, str] = field(default_factory=dict)
    last_block: bool = False
    paper: tuple[PaperResult, ...] = ()

    def label(self, measure: str) -> str:
        return self.labels.get(measure, measure.replace("_", " "))


@dataclass(frozen=True)
class TrainCommand:
    """``ase-study train <domain>``, for domains with networks to train before a study:
    ``Options`` (a pydantic model) gives the flags (one per field, its description the
    help), ``run(options)`` trains and returns what to print (``--json``: as one object)."""

    Options: type[BaseModel]
    run: Callable[[Any], dict]


@dataclass(frozen=True)
class SweepCommand:
    """``ase-study sweep <domain>``: ``ase-study simulate <domain>`` at every point of a
    grid (`sessions.run.sweep` runs the points, in parallel with ``--workers``/``--ray-address``).

    ``Options`` (a pydantic model) gives the sweep's flags, as for `TrainCommand`;
    ``prepare(options)`` does what every point needs done once (training a network) before
    the points start; ``points(options)`` gives each point's ``simulate`` arguments (each
    point seeded by its own flags, so results do not depend on the worker count);
    ``aggregate(options, reports)`` turns the points' reports, in order, into the result
    (``--json`` prints it), ``format`` into a table."""

    Options: type[BaseModel]
    points: Callable[[Any], list[list[str]]]
    aggregate: Callable[[Any, list[dict]], dict]
    format: Callable[[dict], str] = json.dumps
    prepare: Callable[[Any], None] = lambda options: None


class DomainPlugin(ABC):
    """One domain, as the platform sees it. Subclasses set the class attributes and
    implement the abstract methods; see the module docstring for what each part is."""

    name: ClassVar[str]
    description: ClassVar[str]
    env_id: ClassVar[str]
    env_entry_point: ClassVar[str | None] = None  # "module:callable" that gymnasium.register gets for env_id
    controls: ClassVar[Controls]
    Options: ClassVar[type[DomainOptions]] = NoOptions
    default_user: ClassVar[str | None] = None
    codec: ClassVar[ObservationCodec] = ObservationCodec()
    simulation: ClassVar[Simulation | None] = None
    train_command: ClassVar[TrainCommand | None] = None
    sweep_command: ClassVar[SweepCommand | None] = None
    analysis: ClassVar[AnalysisSpec] = AnalysisSpec()

    def admissible(self, options: DomainOptions, info: dict) -> Any:
        """The observations an assistant may show at the step whose true ``info`` this is
        (e.g. the reports the env could have given there); None: any observation of the
        env's observation space. Tabular domains declare it in their spec."""
        return None

    def draw_beliefs(self, options: DomainOptions, assistant: Any, user: Any, info: dict) -> Any:
        """The experimenter's live belief view of one step: an RGB image of the assistant's
        belief and the belief it predicts the participant holds (`Assistant.beliefs`),
        ``info`` the step's true state; None when the domain has no such picture."""
        return None

    # -- options ----------------------------------------------------------------
    def options(self, raw: dict | DomainOptions | None = None) -> DomainOptions:
        """Validated options (raises pydantic's ValidationError naming the bad key)."""
        if isinstance(raw, self.Options):
            return raw
        return self.Options.model_validate(dict(raw or {}))

    def stored_options(self, stored: dict) -> DomainOptions:
        """The options an episode ran with, from what the store kept (`DomainOptions.absent_means`)."""
        return self.Options.model_validate({**self.Options.absent_means, **stored})

    # -- the world --------------------------------------------------------------
    @abstractmethod
    def make_env(self, options: DomainOptions):
        """A fresh gymnasium env for one episode."""

    def run_batch(self, jobs: list[EpisodeJob]) -> list[BatchedEpisode] | None:
        """Simulated episodes stepped together (their filters in one array operation), each
        exactly as `assistant.loop.run_episode` would have run it alone with the same seeds
        (replay checks that). None: this domain (or one of these jobs' users) runs one
        episode at a time, which is the default."""
        return None

    def reset_options(self, options: DomainOptions, practice: bool) -> dict | None:
        """What ``env.reset(options=...)`` gets for an episode (None: nothing)."""
        return None

    # -- conditions and user models ---------------------------------------------
    @abstractmethod
    def conditions(self) -> dict[str, Condition]:
        """name -> condition (import heavy modules here, not at module level)."""

    @property
    def user_model(self) -> UserModelFamily | None:
        """The family ASE learns in (None: nothing to learn; protocols may not retrain)."""
        return None

    def condition_names(self) -> tuple[str, ...]:
        return tuple(self.conditions())

    def learning_conditions(self) -> tuple[str, ...]:
        return tuple(n for n, c in self.conditions().items() if c.learns)

    # -- participants -----------------------------------------------------------
    def simulated_users(self) -> dict[str, SimulatedUser]:
        return {}

    # -- what participants see and answer ---------------------------------------
    @abstractmethod
    def make_screen(self, options: DomainOptions, practice: bool) -> Screen: ...

    def task_question(self, task: Any, rng, options: DomainOptions) -> TaskQuestion | None:
        """The end-of-episode question for ``task`` (None: the task is fixed, nothing to ask)."""
        return None

    # -- measures ---------------------------------------------------------------
    @abstractmethod
    def measures(self, info: dict, action: Any, next_info: dict) -> dict:
        """Per-step dependent measures (JSON-friendly) from the step's true info before and after ``action``."""

    def episode_measures(self, steps: list[dict]) -> dict[str, float]:
        """An episode's dependent measures from its steps' stored ``measures`` (one dict per step)."""
        return {}

    # -- one-off work -----------------------------------------------------------
    def prepare(self, options: DomainOptions, progress: Progress | None = None) -> None:  # noqa: B027 (an optional hook, a no-op by default)
        """Work needed before the first episode (e.g. training networks on first use)."""
