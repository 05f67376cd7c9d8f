"""What is wrong with a protocol, one line per problem: `ProtocolError` and the helpers that
name a bad value by its key path (``blocks[2].options.fit.lr``) and say what was expected."""

from __future__ import annotations

import types
import typing
from collections.abc import Mapping
from pathlib import Path
from typing import Annotated, Any, Union

from pydantic import BaseModel, ValidationError


class ProtocolError(ValueError):
    """A protocol file that cannot be used; ``errors`` lists one line per problem."""

    def __init__(self, path: str | Path, errors: list[str]):
        self.path, self.errors = str(path), errors
        super().__init__("\n".join(errors))


PROBLEMS = "protocol problems:\n"  # marks a cross-check error made of one line per problem


def option_problems(model, values: dict, where: str, only: set | None = None) -> list[str]:
    """One line per bad option, named by its key path (``options.fit.lr``).

    Numbers are strict: a boolean, a numeric string or (for an integer) a float where the
    options model expects a number is refused, though pydantic's lax mode would take it."""
    strict = [(loc, msg) for loc, msg in _number_problems(model, values, ()) if only is None or loc[0] in only]
    out = [f"{where}.{key_path(loc)}: {msg}" for loc, msg in strict]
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
            out.append(f"{where}.{key_path(err['loc'])}: {msg}{got(err)}")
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
            return [(loc, f"expected {kind}, not a string (got {short(value)})")]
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


def simulated_user_problems(plugin, spec) -> list[str]:
    users = plugin.simulated_users()
    name = spec.name or plugin.default_user
    if not users:
        return []
    if name not in users:
        return [f"simulated_user.name: unknown simulated user {name!r} for domain {plugin.name!r}; expected one of {', '.join(users)}"]
    model = users[name].Options
    out = option_problems(model, spec.options, "simulated_user.options")
    known = {f.alias or k for k, f in model.model_fields.items()}
    for key, dist in spec.vary.items():
        where = f"simulated_user.vary.{key}"
        if key not in known:
            out.append(f"{where}: simulated user {name!r} has no option {key!r} to vary; expected one of {', '.join(sorted(known))}")
            continue
        for value in dist.extremes():
            bad = option_problems(model, {**spec.options, key: value}, where, only={key})
            if bad:
                why = bad[0].split(": ", 1)[1].removesuffix(f" (got {short(value)})")
                if dist.normal is not None and not dist.clip:
                    out.append(f"{where}: {dist.describe()} is unbounded and the option is not ({why}); add clip: [lo, hi]")
                else:
                    out.append(f"{where}: {dist.describe()} can draw {short(value)}, which the option refuses ({why})")
                break
    return out


def short(value, limit: int = 80) -> str:
    """``repr(value)`` on one line, cut to about ``limit`` characters."""
    text = repr(value)
    if len(text) <= limit:
        return text
    return text[: limit - 4] + "...'" if isinstance(value, str) else text[: limit - 3] + "..."


def got(err: Mapping[str, Any]) -> str:
    """`` (got X)`` for a bad scalar value; nothing for a missing key or a whole mapping or list."""
    got = err.get("input")
    return "" if err["type"] == "missing" or isinstance(got, (dict, list)) else f" (got {short(got)})"


def key_path(loc: tuple) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out or "(top level)"
