"""Study protocols: YAML files validated by a pydantic schema.

Every error names the file, the key path (``blocks[2].episodes``) and what was expected,
so an experimenter can fix a protocol without reading code.
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, PositiveInt, ValidationError, field_validator, model_validator

from domains.registry import KNOWN_DOMAINS, DomainNotAvailable, get_plugin

STANDARD_CONDITIONS = ("unassisted", "random", "naive_ase", "ase")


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
    items: list[str] = Field(min_length=1)
    scale: int = Field(default=7, ge=2, le=11)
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
    before_block: bool = True
    after_each_episode: bool = False
    include_block: bool = False  # also train on this block's own finished episodes
    wait: bool = True


class Block(_Strict):
    name: str = Field(min_length=1)
    conditions: list[str] = Field(min_length=1)
    episodes: PositiveInt = Field(description="episodes in the block, all conditions together")
    ordering: Literal["fixed", "counterbalanced", "interleaved"] = "fixed"
    practice: bool = False
    questionnaire: Questionnaire | None = None
    retrain: Retrain | None = None
    options: dict = Field(default_factory=dict, description="domain options for this block only")
    tasks: str | None = Field(
        default=None, min_length=1,
        description="blocks with the same tasks name see the same tasks: the k-th episode of each condition gets the k-th task",
    )

    @model_validator(mode="after")
    def _episodes_split_evenly(self):
        n = len(self.conditions)
        if self.ordering != "interleaved" and self.episodes % n:
            raise ValueError(f"episodes ({self.episodes}) must be a multiple of the number of conditions ({n}) unless ordering is interleaved")
        if len(set(self.conditions)) != n:
            raise ValueError(f"conditions must not repeat: {self.conditions}")
        return self


class SimulatedUserSpec(_Strict):
    """The simulated participants of dry runs and simulations: one of the domain's
    simulated users by name (default: the domain's own default) and its options."""

    name: str | None = None
    options: dict = Field(default_factory=dict)


class Protocol(_Strict):
    name: str = Field(min_length=1)
    domain: str
    description: str = ""
    instructions: str = Field(min_length=1)
    closing: str = "Thank you for taking part. You may close this window now."
    seed: int = 0
    resume: Literal["replay", "replace"] = Field(
        default="replay", description="an episode cut short is re-run with its seed (replay) or a fresh one (replace)"
    )
    options: dict = Field(default_factory=dict, description="domain options for every block")
    simulated_user: SimulatedUserSpec = Field(default_factory=SimulatedUserSpec)
    blocks: list[Block] = Field(min_length=1)

    @field_validator("domain")
    @classmethod
    def _known_domain(cls, v: str) -> str:
        if v not in KNOWN_DOMAINS:
            raise ValueError(f"unknown domain {v!r}; expected one of {', '.join(KNOWN_DOMAINS)}")
        return v

    @model_validator(mode="after")
    def _cross_checks(self):
        try:
            plugin = get_plugin(self.domain)
        except DomainNotAvailable:
            plugin = None  # not built yet: check against the standard conditions
        allowed = set(plugin.condition_names()) if plugin else set(STANDARD_CONDITIONS)
        learns = plugin is None or plugin.user_model is not None
        names: list[str] = []
        problems = []
        if plugin is not None:
            problems += _option_problems(plugin.Options, self.options, "options")
            problems += _simulated_user_problems(plugin, self.simulated_user)
        for i, b in enumerate(self.blocks):
            for j, c in enumerate(b.conditions):
                if c not in allowed:
                    problems.append(f"blocks[{i}].conditions[{j}]: unknown condition {c!r} for domain {self.domain!r}; expected one of {', '.join(sorted(allowed))}")
            if b.name in names:
                problems.append(f"blocks[{i}].name: block name {b.name!r} is used twice")
            if b.retrain and not learns:
                problems.append(f"blocks[{i}].retrain: domain {self.domain!r} has no user model to retrain; remove the retrain section")
            if b.retrain:
                for j, d in enumerate(b.retrain.data_blocks):
                    if d not in names:
                        problems.append(f"blocks[{i}].retrain.data_blocks[{j}]: {d!r} is not an earlier block; expected one of {names or '(none)'}")
            if plugin is not None and b.options:
                problems += _option_problems(plugin.Options, {**self.options, **b.options}, f"blocks[{i}].options", only=set(b.options))
            names.append(b.name)
        if problems:
            raise ValueError(_PROBLEMS + "\n".join(problems))
        return self

    def block(self, name: str) -> Block:
        return next(b for b in self.blocks if b.name == name)


_PROBLEMS = "protocol problems:\n"  # marks a cross-check error made of one line per problem


def _option_problems(model, values: dict, where: str, only: set | None = None) -> list[str]:
    """One line per bad option, named by its key path (``options.fit.lr``)."""
    try:
        model.model_validate(values)
    except ValidationError as exc:
        out = []
        for err in exc.errors():
            if only is not None and err["loc"] and err["loc"][0] not in only:
                continue  # a protocol-level option, reported there
            msg = "unknown option" if err["type"] == "extra_forbidden" else err["msg"]
            out.append(f"{where}.{_loc(err['loc'])}: {msg}{_got(err)}")
        return out
    return []


def _simulated_user_problems(plugin, spec: SimulatedUserSpec) -> list[str]:
    users = plugin.simulated_users()
    name = spec.name or plugin.default_user
    if not users:
        return []
    if name not in users:
        return [f"simulated_user.name: unknown simulated user {name!r} for domain {plugin.name!r}; expected one of {', '.join(users)}"]
    return _option_problems(users[name].Options, spec.options, "simulated_user.options")


def _got(err: dict) -> str:
    """`` (got X)`` for a bad scalar value; nothing for a missing key or a whole mapping or list."""
    got = err.get("input")
    return "" if err["type"] == "missing" or isinstance(got, (dict, list)) else f" (got {got!r})"


def _loc(loc: tuple) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out or "(top level)"


def protocol_data(text: str, path: str | Path = "<protocol>") -> dict:
    """The parsed YAML of a protocol (a mapping), before validation."""
    try:
        data = yaml.safe_load(text)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark
        where = f"{path}:{mark.line + 1}:{mark.column + 1}" if mark else str(path)
        raise ProtocolError(path, [f"{where}: malformed YAML: {exc.problem or exc}"]) from None
    except yaml.YAMLError as exc:
        raise ProtocolError(path, [f"{path}: malformed YAML: {exc}"]) from None
    if not isinstance(data, dict):
        raise ProtocolError(path, [f"{path}: (top level): expected a mapping of protocol keys, got {type(data).__name__}"])
    return data


def validate_protocol(data: dict, path: str | Path = "<protocol>") -> Protocol:
    """The protocol of parsed YAML data, or a `ProtocolError` with one line per problem."""
    try:
        return Protocol.model_validate(data)
    except ValidationError as exc:
        lines = []
        for err in exc.errors():
            msg = err["msg"].removeprefix("Value error, ")
            loc = _loc(err["loc"])
            if err["type"] == "value_error" and msg.startswith(_PROBLEMS):
                lines += [f"{path}: {part}" for part in msg.removeprefix(_PROBLEMS).splitlines()]
            else:
                lines.append(f"{path}: {loc}: {msg}{_got(err)}")
        raise ProtocolError(path, lines) from None


def parse_protocol(text: str, path: str | Path = "<protocol>") -> Protocol:
    return validate_protocol(protocol_data(text, path), path)


def load_protocol(path: str | Path) -> Protocol:
    p = Path(path)
    if not p.is_file():
        raise ProtocolError(p, [f"{p}: no such protocol file"])
    return parse_protocol(p.read_text(encoding="utf-8"), p)


def shipped_protocol(name: str) -> Path:
    """Path of a protocol shipped in ``protocols/`` (``gridnav`` -> protocols/gridnav.yaml)."""
    return Path(__file__).resolve().parent.parent / "protocols" / f"{name}.yaml"
