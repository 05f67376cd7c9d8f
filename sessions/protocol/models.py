"""Study protocols: YAML files validated by a pydantic schema.

Every error names the file, the key path (``blocks[2].episodes``) and what was expected,
so an experimenter can fix a protocol without reading code.
"""

from __future__ import annotations

import re
import zlib
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import AfterValidator, BaseModel, ConfigDict, Field, field_validator, model_validator

from domains.registry import DomainNotAvailable, available_domains, get_plugin
from sessions.protocol.problems import PROBLEMS, option_problems, simulated_user_problems

STANDARD_CONDITIONS = ("unassisted", "random", "naive_ase", "ase")

# Bounds on what a protocol file may hold: a typo or a hostile file is refused with one
# line instead of a hang, a RecursionError or a run that never ends.
MAX_FILE_BYTES = 256 << 10  # a protocol is a few KB, instructions included
MAX_DEPTH = 64  # lists and mappings inside each other, aliases expanded
MAX_VALUES = 100_000  # YAML values (nodes) after aliases are expanded
MAX_SEED = 2**63 - 1  # the store keeps seeds as SQLite (64-bit signed) integers
MAX_BLOCK_EPISODES = 10_000
MAX_EPISODES = 100_000  # per participant, all blocks together
MAX_ITEMS = 100  # questionnaire items

PID_PATTERN = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.\-]{0,63}")  # use with fullmatch
PID_EXPECTED = "1-64 letters, digits, '_', '.' or '-', starting with a letter or digit"


def valid_pid(pid: object) -> bool:
    """Whether ``pid`` is a participant id: the whole string matches `PID_PATTERN`."""
    return isinstance(pid, str) and PID_PATTERN.fullmatch(pid) is not None


def _check_pid(pid: str) -> str:
    if not valid_pid(pid):
        raise ValueError(f"not a valid participant id; expected {PID_EXPECTED}")
    return pid


StrictBool = Annotated[bool, Field(strict=True)]  # true/false, not 1, 0 or "yes"


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


class Questionnaire(_Strict):
    """7-point Likert items, asked after each condition's run of episodes in the block
    (after the whole block when its conditions are interleaved)."""

    title: str = "About the episodes you just played"
    items: list[str] = Field(min_length=1, max_length=MAX_ITEMS)
    scale: int = Field(default=7, ge=2, le=11, strict=True)
    low_label: str = "Strongly disagree"
    high_label: str = "Strongly agree"


class Retrain(_Strict):
    """When the user model of the learning conditions is refit, and on which episodes.

    ``data_blocks``: blocks whose finished episodes are the training data; ``pool:
    study`` adds those of every participant who came before. ``before_block`` fits once
    before the block starts (the participant waits for it when ``wait``);
    ``after_each_episode`` refits in the background after every episode of the block,
    the next episode using the newest finished model.
    """

    data_blocks: list[str] = Field(min_length=1)
    pool: Literal["participant", "study"] = "participant"
    before_block: StrictBool = True
    after_each_episode: StrictBool = False
    include_block: StrictBool = False  # also train on this block's own finished episodes
    wait: StrictBool = True


class Block(_Strict):
    name: str = Field(min_length=1)
    conditions: list[str] = Field(min_length=1)
    episodes: int = Field(gt=0, le=MAX_BLOCK_EPISODES, strict=True, description="episodes in the block, all conditions together")
    ordering: Literal["fixed", "counterbalanced", "interleaved"] = "fixed"
    practice: StrictBool = False
    questionnaire: Questionnaire | None = None
    retrain: Retrain | None = None
    options: dict = Field(default_factory=dict, description="domain options for this block only")
    tasks: str | None = Field(
        default=None,
        min_length=1,
        description="blocks with the same tasks name see the same tasks: the k-th episode of each condition gets the k-th task",
    )
    intro: str | None = Field(
        default=None,
        min_length=1,
        max_length=5000,
        description="shown before the block's first episode (a transition: 'practice is over, ...')",
    )
    feedback: StrictBool = Field(False, description="after each episode of the block, show how it went (the outcome, the right answer)")

    @model_validator(mode="after")
    def _episodes_split_evenly(self):
        n = len(self.conditions)
        if self.ordering != "interleaved" and self.episodes % n:
            raise ValueError(
                f"episodes ({self.episodes}) must be a multiple of the number of conditions ({n}) unless ordering is interleaved"
            )
        if len(set(self.conditions)) != n:
            raise ValueError(f"conditions must not repeat: {self.conditions}")
        return self


Number = Annotated[float, Field(strict=True, allow_inf_nan=False)]
DISTRIBUTIONS = ("beta", "uniform", "normal", "choice")


class Distribution(_Strict):
    """How one option of the simulated user varies between simulated participants: exactly
    one of ``beta: [a, b]``, ``uniform: [lo, hi]``, ``normal: [mean, sd]`` (with an optional
    ``clip: [lo, hi]``) or ``choice: [values...]`` (equally likely)."""

    beta: tuple[Annotated[Number, Field(gt=0)], Annotated[Number, Field(gt=0)]] | None = None
    uniform: tuple[Number, Number] | None = None
    normal: tuple[Number, Annotated[Number, Field(ge=0)]] | None = None
    clip: tuple[Number, Number] | None = None
    choice: list[Any] | None = Field(default=None, min_length=1, max_length=MAX_ITEMS)

    @model_validator(mode="before")
    @classmethod
    def _one_known(cls, data):
        if not isinstance(data, dict):
            raise ValueError("expected a distribution such as {beta: [2, 5]} or {uniform: [0, 1]}")
        unknown = [k for k in data if k not in (*DISTRIBUTIONS, "clip")]
        if unknown:
            raise ValueError(
                f"unknown distribution {unknown[0]!r}; expected one of {', '.join(DISTRIBUTIONS)} (normal may add clip: [lo, hi])"
            )
        given = [k for k in DISTRIBUTIONS if k in data]
        if len(given) != 1:
            raise ValueError(f"expected exactly one distribution ({', '.join(DISTRIBUTIONS)}), got {', '.join(given) if given else 'none'}")
        if "clip" in data and given[0] != "normal":
            raise ValueError(f"clip goes with normal only, not {given[0]}")
        return data

    @model_validator(mode="after")
    def _ordered(self):
        for key in ("uniform", "clip"):
            pair = getattr(self, key)
            if pair is not None and not pair[0] <= pair[1]:
                raise ValueError(f"{key}: expected [lo, hi] with lo <= hi, got {list(pair)}")
        return self

    @property
    def kind(self) -> str:
        return next(k for k in DISTRIBUTIONS if getattr(self, k) is not None)

    def describe(self) -> str:
        extra = f" clipped to {list(self.clip)}" if self.clip else ""
        return f"{self.kind} {list(getattr(self, self.kind))}{extra}"

    def extremes(self) -> list:
        """The values a draw can come closest to (what the user's options must allow)."""
        if self.beta is not None:
            return [0.0, 1.0]
        if self.uniform is not None:
            return [float(v) for v in self.uniform]
        if self.normal is not None:
            return [float(v) for v in self.clip] if self.clip else [float("-inf"), float("inf")]
        assert self.choice is not None  # exactly one distribution (the validator above)
        return list(self.choice)

    def draw(self, rng: np.random.Generator):
        if self.beta is not None:
            return float(rng.beta(*self.beta))
        if self.uniform is not None:
            return float(rng.uniform(*self.uniform))
        if self.normal is not None:
            value = float(rng.normal(*self.normal))
            return float(np.clip(value, *self.clip)) if self.clip else value
        assert self.choice is not None  # exactly one distribution (the validator above)
        return self.choice[int(rng.integers(len(self.choice)))]


class SimulatedUserSpec(_Strict):
    """The simulated participants of dry runs and simulations: one of the domain's
    simulated users by name (default: the domain's own default), its options, and which
    options ``vary`` between participants (option -> `Distribution`; a drawn value replaces
    the option's value in ``options``)."""

    name: str | None = None
    options: dict = Field(default_factory=dict)
    vary: dict[str, Distribution] = Field(default_factory=dict)

    def draw(self, study_seed: int, participant_index: int) -> dict:
        """The varied options of one simulated participant: each drawn from its own rng,
        seeded by (study, participant, option name), so a participant's draws are the same
        alone or in any study size, and adding a varied option leaves the others' draws."""
        return {
            key: dist.draw(np.random.default_rng([study_seed, participant_index, 11, zlib.crc32(key.encode())]))
            for key, dist in self.vary.items()
        }

    def user_options(self, study_seed: int, participant_index: int) -> dict:
        """The options of one simulated participant: ``options`` with its drawn values."""
        return {**self.options, **self.draw(study_seed, participant_index)}


LINK_PLACEHOLDERS = ("pid", "PROLIFIC_PID", "STUDY_ID", "SESSION_ID", "workerId", "assignmentId", "hitId")
"""What a completion URL may name in braces (``{assignmentId}``): the participant's ids."""


def _check_url(url: str) -> str:
    """An http(s) URL with a host, no spaces or control characters; placeholders only from
    `LINK_PLACEHOLDERS` (so a typo is refused by ``protocol check``, not met by a participant)."""
    from string import Formatter
    from urllib.parse import urlsplit

    if any(c.isspace() or ord(c) < 32 for c in url):
        raise ValueError("expected a URL without spaces or control characters")
    try:
        names = [f for _, f, _, _ in Formatter().parse(url) if f is not None]
    except ValueError as exc:
        raise ValueError(f"unbalanced braces ({exc}); expected {{name}} placeholders only") from None
    bad = [n for n in names if n not in LINK_PLACEHOLDERS]
    if bad:
        raise ValueError(f"unknown placeholder {{{bad[0]}}}; expected one of {', '.join('{' + n + '}' for n in LINK_PLACEHOLDERS)}")
    parts = urlsplit(url.replace("{", "").replace("}", ""))
    if parts.scheme not in ("http", "https") or not parts.netloc:
        raise ValueError("expected an http:// or https:// URL with a host")
    return url


Url = Annotated[str, Field(min_length=1, max_length=2000), AfterValidator(_check_url)]
Seconds = Annotated[float, Field(strict=True, allow_inf_nan=False)]


class Consent(_Strict):
    """The consent page, shown first. Declining ends the session; only the refusal is stored."""

    text: str = Field(min_length=1)
    title: str = Field("Consent to take part", min_length=1)
    agree: str = Field("I agree to take part", min_length=1)
    decline: str = Field("I do not agree", min_length=1)
    declined_url: Url | None = Field(
        default=None, description="where a participant who declines is sent (e.g. the platform's no-consent return)"
    )


class Completion(_Strict):
    """The end of a crowdsourced session: a completion code shown on the closing page and a
    URL the browser is sent to (e.g. Prolific's ``.../submissions/complete?cc=CODE``)."""

    code: str | None = Field(default=None, min_length=1, max_length=64, pattern=r"^[A-Za-z0-9_.\-]+$")
    url: Url | None = None
    redirect_after_s: Seconds = Field(5.0, ge=0, le=600, description="seconds before the browser follows url (0: at once)")

    @model_validator(mode="after")
    def _something(self):
        if self.code is None and self.url is None:
            raise ValueError("expected a code, a url or both")
        return self


class Screening(_Strict):
    """Checks before the instructions: the device (a keyboard, no touch-only screen, a window
    of at least min_width x min_height) and the connection (round-trip time and frames
    delivered, measured for ``seconds`` with frames sent at ``rate_hz``)."""

    max_rtt_ms: Seconds | None = Field(default=None, gt=0, le=60_000)
    min_fps: Seconds | None = Field(default=None, gt=0, le=240)
    seconds: Seconds = Field(3.0, ge=0.5, le=30)
    rate_hz: Seconds = Field(30.0, gt=0, le=120)
    on_fail: Literal["refuse", "warn"] = "refuse"
    keyboard: StrictBool = True
    min_width: int = Field(0, ge=0, le=10_000, strict=True)
    min_height: int = Field(0, ge=0, le=10_000, strict=True)

    @model_validator(mode="after")
    def _reachable(self):
        if self.min_fps is not None and self.min_fps > self.rate_hz:
            raise ValueError(
                f"min_fps ({self.min_fps:g}) is above rate_hz ({self.rate_hz:g}), so nobody could pass; expected min_fps <= rate_hz"
            )
        return self


class Breaks(_Strict):
    """A pause page every ``every`` episodes (not at a block's start: its intro is the pause)."""

    every: int = Field(gt=0, le=MAX_BLOCK_EPISODES, strict=True)
    text: str = Field("Take a short break if you like. Continue when you are ready.", min_length=1, max_length=2000)


class Confirm(_Strict):
    """Which answers get a "check your answers" page before they are stored."""

    task: StrictBool = False
    questionnaire: StrictBool = True


class Protocol(_Strict):
    name: str = Field(min_length=1)
    domain: str
    description: str = Field("", description="for the experimenter only (it may name the manipulation)")
    title: str = Field("A study", min_length=1, max_length=120, description="what participants see as the study's title")
    links: Literal["signed", "typed", "prolific", "mturk"] = Field(
        default="signed",
        description="how participants are identified: signed links (ase-study links), typed ids, "
        "Prolific's PROLIFIC_PID or MTurk's workerId",
    )
    consent: Consent | None = None
    screening: Screening | None = None
    debrief: str | None = Field(default=None, min_length=1, description="shown after the last item, before the closing page")
    completion: Completion | None = None
    full_url: Url | None = Field(
        default=None,
        description="with links: prolific or mturk, where a participant turned away because the study is full may go "
        "instead of coming back later (e.g. a Prolific completion URL whose code you set to ask for a return; "
        "placeholders as in completion.url; default: consent.declined_url)",
    )
    instructions: str = Field(min_length=1)
    closing: str = "Thank you for taking part. You may close this window now."
    breaks: Breaks | None = None
    confirm: Confirm = Field(default_factory=Confirm)
    seed: int = Field(default=0, ge=0, le=MAX_SEED, strict=True)
    resume: Literal["replay", "replace"] = Field(
        default="replay", description="an episode cut short is re-run with its seed (replay) or a fresh one (replace)"
    )
    options: dict = Field(default_factory=dict, description="domain options for every block")
    simulated_user: SimulatedUserSpec = Field(default_factory=SimulatedUserSpec)
    blocks: list[Block] = Field(min_length=1)
    participants: list[Annotated[str, AfterValidator(_check_pid)]] | None = Field(
        default=None,
        min_length=1,
        description="the participant ids allowed to take part (default: any valid id)",
    )

    @field_validator("domain")
    @classmethod
    def _known_domain(cls, v: str) -> str:
        if v not in available_domains():
            raise ValueError(f"unknown domain {v!r}; installed domains: {', '.join(available_domains())}")
        try:
            get_plugin(v)
        except DomainNotAvailable as exc:  # declared, but it does not load: say why
            raise ValueError(str(exc)) from None
        return v

    @model_validator(mode="after")
    def _cross_checks(self):
        try:
            plugin = get_plugin(self.domain)
        except DomainNotAvailable:
            plugin = None  # (the domain's own check has named the problem)
        allowed = set(plugin.condition_names()) if plugin else set(STANDARD_CONDITIONS)
        learns = plugin is None or plugin.user_model is not None
        names: list[str] = []
        problems = []
        total = sum(b.episodes for b in self.blocks)
        if total > MAX_EPISODES:
            problems.append(f"blocks: {total} episodes per participant in all; expected at most {MAX_EPISODES}")
        seen: dict[str, int] = {}
        for i, pid in enumerate(self.participants or ()):
            if pid in seen:
                problems.append(
                    f"participants[{i}]: participant id {pid!r} is listed twice (first at participants[{seen[pid]}]); expected unique ids"
                )
            seen.setdefault(pid, i)
        if plugin is not None:
            problems += option_problems(plugin.Options, self.options, "options")
            problems += simulated_user_problems(plugin, self.simulated_user)
        for i, b in enumerate(self.blocks):
            for j, c in enumerate(b.conditions):
                if c not in allowed:
                    problems.append(
                        f"blocks[{i}].conditions[{j}]: unknown condition {c!r} for domain {self.domain!r}; "
                        f"expected one of {', '.join(sorted(allowed))}"
                    )
            if b.name in names:
                problems.append(f"blocks[{i}].name: block name {b.name!r} is used twice")
            if b.retrain and not learns:
                problems.append(f"blocks[{i}].retrain: domain {self.domain!r} has no user model to retrain; remove the retrain section")
            if b.retrain:
                for j, d in enumerate(b.retrain.data_blocks):
                    if d not in names:
                        problems.append(
                            f"blocks[{i}].retrain.data_blocks[{j}]: {d!r} is not an earlier block; expected one of {names or '(none)'}"
                        )
                known = [self.blocks[names.index(d)] for d in b.retrain.data_blocks if d in names]
                if known and all(k.practice for k in known) and not (b.retrain.include_block and not b.practice):
                    problems.append(
                        f"blocks[{i}].retrain.data_blocks: only practice blocks ({', '.join(k.name for k in known)}), "
                        f"which are never trained on; expected at least one block that is not practice"
                    )
            if plugin is not None and b.options:
                problems += option_problems(plugin.Options, {**self.options, **b.options}, f"blocks[{i}].options", only=set(b.options))
            names.append(b.name)
        if problems:
            raise ValueError(PROBLEMS + "\n".join(problems))
        return self

    def block(self, name: str) -> Block:
        return next(b for b in self.blocks if b.name == name)

    def allows(self, pid: str) -> bool:
        """Whether ``pid`` may take part: a valid id, and listed in ``participants`` where
        the protocol gives that list."""
        return valid_pid(pid) and (self.participants is None or pid in self.participants)
