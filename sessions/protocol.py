"""Study protocols: YAML files validated by a pydantic schema.

Every error names the file, the key path (``blocks[2].episodes``) and what was expected,
so an experimenter can fix a protocol without reading code.
"""

from __future__ import annotations

import re
import stat
import types
import typing
import zlib
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Annotated, Any, Literal, Union

import numpy as np
import yaml
from pydantic import AfterValidator, BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator
from yaml.nodes import MappingNode, ScalarNode, SequenceNode

from domains.registry import DomainNotAvailable, available_domains, get_plugin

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


class ProtocolError(ValueError):
    """A protocol file that cannot be used; ``errors`` lists one line per problem."""

    def __init__(self, path: str | Path, errors: list[str]):
        self.path, self.errors = str(path), errors
        super().__init__("\n".join(errors))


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
            problems += _option_problems(plugin.Options, self.options, "options")
            problems += _simulated_user_problems(plugin, self.simulated_user)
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
                problems += _option_problems(plugin.Options, {**self.options, **b.options}, f"blocks[{i}].options", only=set(b.options))
            names.append(b.name)
        if problems:
            raise ValueError(_PROBLEMS + "\n".join(problems))
        return self

    def block(self, name: str) -> Block:
        return next(b for b in self.blocks if b.name == name)

    def allows(self, pid: str) -> bool:
        """Whether ``pid`` may take part: a valid id, and listed in ``participants`` where
        the protocol gives that list."""
        return valid_pid(pid) and (self.participants is None or pid in self.participants)


_PROBLEMS = "protocol problems:\n"  # marks a cross-check error made of one line per problem


def _option_problems(model, values: dict, where: str, only: set | None = None) -> list[str]:
    """One line per bad option, named by its key path (``options.fit.lr``).

    Numbers are strict: a boolean, a numeric string or (for an integer) a float where the
    options model expects a number is refused, though pydantic's lax mode would take it."""
    strict = [(loc, msg) for loc, msg in _number_problems(model, values, ()) if only is None or loc[0] in only]
    out = [f"{where}.{_loc(loc)}: {msg}" for loc, msg in strict]
    flagged = {loc for loc, _ in strict}
    try:
        model.model_validate(values)
    except ValidationError as exc:
        for err in exc.errors():
            if only is not None and err["loc"] and err["loc"][0] not in only:
                continue  # a protocol-level option, reported there
            if tuple(err["loc"]) in flagged:
                continue  # already said, more precisely
            msg = "unknown option" if err["type"] == "extra_forbidden" else err["msg"]
            out.append(f"{where}.{_loc(err['loc'])}: {msg}{_got(err)}")
    return out


def _members(annotation) -> tuple:
    """The types a field annotation allows (``int | None`` -> (int, NoneType))."""
    if typing.get_origin(annotation) is Annotated:
        return _members(typing.get_args(annotation)[0])
    if typing.get_origin(annotation) in (Union, types.UnionType):
        return tuple(m for a in typing.get_args(annotation) for m in _members(a))
    return (annotation,)


def _number_problems(model, values, loc: tuple) -> list[tuple[tuple, str]]:
    """(key path, message) for each number-typed option of ``model`` given a bool, a
    string or, for an integer, a float; nested option models are walked too."""
    if not isinstance(values, dict) or not (isinstance(model, type) and issubclass(model, BaseModel)):
        return []
    out = []
    for name, field in model.model_fields.items():
        key = field.alias or name
        if key in values:
            out += _value_problems(field.annotation, values[key], (*loc, key))
    return out


def _value_problems(annotation, value, loc: tuple) -> list[tuple[tuple, str]]:
    members = _members(annotation)
    if any(m is Any or m is object for m in members):
        return []
    numbers = {m for m in members if m in (int, float)}
    if numbers and not any(
        isinstance(value, m) and not (m in (int, float) and isinstance(value, bool)) for m in members if isinstance(m, type)
    ):
        kind = "an integer" if numbers == {int} else "a number"
        if isinstance(value, bool):
            return [(loc, f"expected {kind}, not a boolean (got {value!r})")]
        if isinstance(value, str):
            return [(loc, f"expected {kind}, not a string (got {_short(value)})")]
        if isinstance(value, float) and numbers == {int}:
            return [(loc, f"expected an integer, not a decimal number (got {value!r})")]
        return []
    out = []
    for m in members:
        origin, args = typing.get_origin(m), typing.get_args(m)
        if isinstance(m, type) and issubclass(m, BaseModel) and isinstance(value, dict):
            out += _number_problems(m, value, loc)
        elif origin in (list, tuple, set, frozenset) and args and isinstance(value, list):
            for i, item in enumerate(value):
                arg = args[min(i, len(args) - 1)] if origin is tuple and args[-1] is not Ellipsis else args[0]
                out += _value_problems(arg, item, (*loc, i))
        elif origin is dict and len(args) == 2 and isinstance(value, dict):
            for k, item in value.items():
                out += _value_problems(args[1], item, (*loc, k))
    return out


def _simulated_user_problems(plugin, spec: SimulatedUserSpec) -> list[str]:
    users = plugin.simulated_users()
    name = spec.name or plugin.default_user
    if not users:
        return []
    if name not in users:
        return [f"simulated_user.name: unknown simulated user {name!r} for domain {plugin.name!r}; expected one of {', '.join(users)}"]
    model = users[name].Options
    out = _option_problems(model, spec.options, "simulated_user.options")
    known = {f.alias or k for k, f in model.model_fields.items()}
    for key, dist in spec.vary.items():
        where = f"simulated_user.vary.{key}"
        if key not in known:
            out.append(f"{where}: simulated user {name!r} has no option {key!r} to vary; expected one of {', '.join(sorted(known))}")
            continue
        for value in dist.extremes():
            bad = _option_problems(model, {**spec.options, key: value}, where, only={key})
            if bad:
                why = bad[0].split(": ", 1)[1].removesuffix(f" (got {_short(value)})")
                if dist.normal is not None and not dist.clip:
                    out.append(f"{where}: {dist.describe()} is unbounded and the option is not ({why}); add clip: [lo, hi]")
                else:
                    out.append(f"{where}: {dist.describe()} can draw {_short(value)}, which the option refuses ({why})")
                break
    return out


def _short(value, limit: int = 80) -> str:
    """``repr(value)`` on one line, cut to about ``limit`` characters."""
    text = repr(value)
    if len(text) <= limit:
        return text
    return text[: limit - 4] + "...'" if isinstance(value, str) else text[: limit - 3] + "..."


def _got(err: Mapping[str, Any]) -> str:
    """`` (got X)`` for a bad scalar value; nothing for a missing key or a whole mapping or list."""
    got = err.get("input")
    return "" if err["type"] == "missing" or isinstance(got, (dict, list)) else f" (got {_short(got)})"


def _loc(loc: tuple) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out or "(top level)"


# -- reading the YAML --------------------------------------------------------------------
class _Refused(Exception):
    """A bound of `_ProtocolLoader` was passed; ``mark`` (a yaml Mark or None) says where."""

    def __init__(self, message: str, mark=None):
        super().__init__(message)
        self.message, self.mark = message, mark


_MERGE = "tag:yaml.org,2002:merge"
_TOO_MANY = f"the YAML expands to more than {MAX_VALUES} values (aliases); write it out or use fewer aliases"
_TOO_LARGE = f"the YAML holds more than {MAX_VALUES} values; a protocol is expected to be far smaller"
_TOO_DEEP = f"nesting deeper than {MAX_DEPTH} levels"


class _ProtocolLoader(yaml.SafeLoader):
    """`yaml.SafeLoader` that refuses duplicate keys, nesting deeper than `MAX_DEPTH` and
    more than `MAX_VALUES` values once aliases are expanded (a "billion laughs" file);
    merge keys (``<<: *defaults``) and ordinary anchors and aliases work as usual."""

    def __init__(self, stream):
        super().__init__(stream)
        self._depth = 0
        self._nodes = 0

    # composing: bounded while the file is read, before any recursion gets deep
    def compose_node(self, parent, index):
        self._nodes += 1
        if self._nodes > MAX_VALUES:
            raise _Refused(_TOO_LARGE, self.peek_event().start_mark)
        return super().compose_node(parent, index)

    def compose_sequence_node(self, anchor):
        return self._nested(super().compose_sequence_node, anchor)

    def compose_mapping_node(self, anchor):
        return self._nested(super().compose_mapping_node, anchor)

    def _nested(self, compose, anchor):
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                raise _Refused(_TOO_DEEP, self.peek_event().start_mark)
            return compose(anchor)
        finally:
            self._depth -= 1

    def get_single_node(self):
        node = super().get_single_node()
        if node is not None:
            self._check_tree(node)
        return node

    def _check_tree(self, root) -> None:
        """Walk the node graph once (iteratively, each node once): duplicate keys, and the
        size and depth of the data once aliases are expanded."""
        size: dict[int, int] = {}
        depth: dict[int, int] = {}
        open_: set[int] = set()  # the nodes on the current path (an alias to one: a cycle)
        stack = [(root, (), False)]
        while stack:
            node, loc, done = stack.pop()
            kids = _children(node)
            if done:
                open_.discard(id(node))
                size[id(node)] = n = 1 + sum(size[id(k)] for k, _ in kids)
                depth[id(node)] = d = (not isinstance(node, ScalarNode)) + max((depth[id(k)] for k, _ in kids), default=0)
                if n > MAX_VALUES:
                    raise _Refused(_TOO_MANY)
                if d > MAX_DEPTH:
                    raise _Refused(f"{_TOO_DEEP} (aliases expanded)")
                continue
            if id(node) in size:
                continue
            if id(node) in open_:
                raise _Refused(f"{_loc(loc)}: an alias refers to a list or mapping that holds it; expected a finite value", node.start_mark)
            if isinstance(node, MappingNode):
                self._check_duplicates(node, loc)
            open_.add(id(node))
            stack.append((node, loc, True))
            stack += [(k, (*loc, *part), False) for k, part in kids if id(k) not in size]

    def _check_duplicates(self, node: MappingNode, loc: tuple) -> None:
        first: dict = {}
        for key, _ in node.value:
            if not isinstance(key, ScalarNode) or key.tag == _MERGE:
                continue  # a merge key may repeat; a non-scalar key is refused by the constructor
            value = self.construct_object(key)
            try:
                ident = (type(value), value)
                seen = first.get(ident)
            except TypeError:
                continue
            if seen is not None:
                raise _Refused(
                    f"{_loc((*loc, key.value))}: duplicate key {key.value!r} (first at line {seen.line + 1}, "
                    f"column {seen.column + 1}); expected each key once",
                    key.start_mark,
                )
            first[ident] = key.start_mark

    # constructing: a value the resolver took for a timestamp or number but is not one
    # (``2020-02-30``, ``!!float abc``) raises ValueError in PyYAML; name where it is
    def construct_object(self, node, deep=False):
        try:
            return super().construct_object(node, deep)
        except (ValueError, TypeError, OverflowError) as exc:
            raise yaml.constructor.ConstructorError(
                None, None, f"cannot read {_short(getattr(node, 'value', ''))} as {node.tag.rsplit(':', 1)[-1]}: {exc}", node.start_mark
            ) from None


def _children(node) -> list[tuple[object, tuple]]:
    """(child node, key path below ``node``) for a sequence's items and a mapping's keys and values."""
    if isinstance(node, SequenceNode):
        return [(child, (i,)) for i, child in enumerate(node.value)]
    if isinstance(node, MappingNode):
        out: list[tuple[object, tuple]] = []
        for key, value in node.value:
            out.append((key, ()))
            part = () if key.tag == _MERGE else ((key.value,) if isinstance(key, ScalarNode) else ("?",))
            out.append((value, part))
        return out
    return []


def _where(path, mark) -> str:
    return f"{path}:{mark.line + 1}:{mark.column + 1}" if mark is not None else str(path)


def _one_line(text: object) -> str:
    return " ".join(str(text).split())


def _decode(data: bytes, path) -> str:
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ProtocolError(
            path, [f"{path}: not UTF-8 text (byte 0x{data[exc.start]:02x} at offset {exc.start}); expected a YAML file saved as UTF-8"]
        ) from None


def protocol_data(text: str | bytes, path: str | Path = "<protocol>") -> dict:
    """The parsed YAML of a protocol (a mapping), before validation.

    The one place protocol YAML is parsed: every refusal is a `ProtocolError` with one
    line naming the file (and line:column where known)."""
    if isinstance(text, (bytes, bytearray)):
        text = _decode(bytes(text), path)
    if len(text) > MAX_FILE_BYTES:
        raise ProtocolError(path, [f"{path}: {len(text)} characters; a protocol is expected to be at most {MAX_FILE_BYTES}"])
    loader = None
    try:
        loader = _ProtocolLoader(text)
        data = loader.get_single_data()
    except _Refused as exc:
        raise ProtocolError(path, [f"{_where(path, exc.mark)}: {exc.message}"]) from None
    except yaml.reader.ReaderError as exc:  # not a MarkedYAMLError: a character YAML does not allow
        before = text[: exc.position]
        line, col = before.count("\n") + 1, exc.position - (before.rfind("\n") + 1) + 1
        char = f"#x{exc.character:04x}" if isinstance(exc.character, int) else repr(exc.character)
        raise ProtocolError(
            path,
            [
                f"{path}:{line}:{col}: malformed YAML: character {char} is not allowed "
                "(control characters and NUL bytes cannot appear in YAML); expected text"
            ],
        ) from None
    except yaml.MarkedYAMLError as exc:
        problem = " ".join(p for p in (exc.context, exc.problem) if p) or str(exc)
        raise ProtocolError(path, [f"{_where(path, exc.problem_mark)}: malformed YAML: {_one_line(problem)}"]) from None
    except yaml.YAMLError as exc:
        raise ProtocolError(path, [f"{path}: malformed YAML: {_one_line(exc)}"]) from None
    except RecursionError:  # the bounds above should come first; never a traceback
        raise ProtocolError(path, [f"{path}: {_TOO_DEEP}"]) from None
    finally:
        if loader is not None:
            loader.dispose()
    if data is None:
        raise ProtocolError(
            path, [f"{path}: (top level): the file is empty; expected a mapping of protocol keys (name, domain, instructions, blocks)"]
        )
    if not isinstance(data, dict):
        raise ProtocolError(path, [f"{path}: (top level): expected a mapping of protocol keys, got {type(data).__name__}"])
    return data


def validate_protocol(data: dict, path: str | Path = "<protocol>") -> Protocol:
    """The protocol of parsed YAML data, or a `ProtocolError` with one line per problem."""
    if not isinstance(data, dict):
        raise ProtocolError(path, [f"{path}: (top level): expected a mapping of protocol keys, got {type(data).__name__}"])
    try:
        return Protocol.model_validate(data)
    except RecursionError:
        raise ProtocolError(path, [f"{path}: {_TOO_DEEP}"]) from None
    except ValidationError as exc:
        lines = []
        for err in exc.errors():
            msg = err["msg"].removeprefix("Value error, ")
            loc = _loc(err["loc"])
            if err["type"] == "value_error" and msg.startswith(_PROBLEMS):
                lines += [f"{path}: {part}" for part in msg.removeprefix(_PROBLEMS).splitlines()]
            else:
                lines.append(f"{path}: {loc}: {_one_line(msg)}{_got(err)}")
        raise ProtocolError(path, lines) from None


def parse_protocol(text: str | bytes, path: str | Path = "<protocol>") -> Protocol:
    return validate_protocol(protocol_data(text, path), path)


def read_protocol_text(path: str | Path) -> str:
    """The text of a protocol file, or a `ProtocolError` saying in one line why it cannot be
    read (missing, a directory, no permission, too large, not UTF-8)."""
    p = Path(path)
    try:
        st = p.stat()
    except FileNotFoundError:
        raise ProtocolError(p, [f"{p}: no such protocol file"]) from None
    except OSError as exc:
        raise ProtocolError(p, [f"{p}: cannot read protocol file ({exc.strerror or exc})"]) from None
    if stat.S_ISDIR(st.st_mode):
        raise ProtocolError(p, [f"{p}: cannot read protocol file (Is a directory); expected a YAML file"])
    if not stat.S_ISREG(st.st_mode):
        raise ProtocolError(p, [f"{p}: cannot read protocol file (not a regular file); expected a YAML file"])
    try:
        with open(p, "rb") as f:
            data = f.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise ProtocolError(p, [f"{p}: cannot read protocol file ({exc.strerror or exc})"]) from None
    if len(data) > MAX_FILE_BYTES:
        raise ProtocolError(p, [f"{p}: larger than {MAX_FILE_BYTES} bytes; a protocol is expected to be a few KB"])
    return _decode(data, p)


def load_protocol(path: str | Path) -> Protocol:
    p = Path(path)
    return parse_protocol(read_protocol_text(p), p)


SHIPPED_PACKAGE = "sessions.shipped_protocols"
"""Where the shipped protocols live once installed: the repository's top-level ``protocols/``
folder, mapped to this package by pyproject.toml (in a checkout's editable install too)."""


def shipped_protocols() -> dict[str, Path]:
    """Every shipped protocol, name -> file (``gridnav`` -> .../gridnav.yaml), by name.

    Read with importlib.resources, so it works wherever the package is installed; the
    package must lie on disk (not in a zip), since the commands read protocols as files."""
    root = resources.files(SHIPPED_PACKAGE)
    return {f.name.removesuffix(".yaml"): Path(str(f)) for f in sorted(root.iterdir(), key=lambda f: f.name) if f.name.endswith(".yaml")}


def shipped_protocol(name: str) -> Path:
    """The file of the shipped protocol ``name`` (``gridnav``), or a one-line `ProtocolError`
    listing the shipped names."""
    shipped = shipped_protocols()
    if name not in shipped:
        raise ProtocolError(name, [f"{name}: no such protocol file, and no shipped protocol of that name (shipped: {', '.join(shipped)})"])
    return shipped[name]


def resolve_protocol(text: str | Path) -> Path:
    """A protocol argument as a file: an existing path wins; otherwise a bare name (no folder,
    no .yaml/.yml suffix) is a shipped protocol's (`shipped_protocol`); anything else stays
    the path it names (reading it then says it does not exist)."""
    path = Path(text)
    if path.exists() or path.suffix.lower() in (".yaml", ".yml") or len(path.parts) != 1 or str(text) in ("", "."):
        return path
    return shipped_protocol(str(text))


def protocol_argument(text: str) -> str:
    """argparse ``type=`` of every protocol argument: a file or a shipped protocol's name."""
    import argparse

    try:
        return str(resolve_protocol(text))
    except ProtocolError as exc:
        raise argparse.ArgumentTypeError(exc.errors[0]) from None


def protocol_info(path: Path) -> dict:
    """A protocol's file name, domain, title and description (its first words when it has
    none), for ``ase-study protocols``; a file that does not validate gets its error."""
    try:
        p = load_protocol(path)
    except ProtocolError as exc:
        return {"name": path.stem, "domain": None, "title": None, "description": None, "error": exc.errors[0]}
    words = " ".join((p.description or p.instructions).split())
    return {"name": path.stem, "domain": p.domain, "title": p.title, "description": _first_words(words)}


def _first_words(text: str, limit: int = 100) -> str:
    return text if len(text) <= limit else text[: limit - 3].rsplit(" ", 1)[0] + "..."
