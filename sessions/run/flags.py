"""Command-line flags from typed fields: the one way the CLI turns a type into a flag.

Every flag of ``simulate``, ``sweep`` and ``train`` is a field of a pydantic model (the
domain's ``Options``, a simulated user's, a command's own): ``fit_iterations`` becomes
``--fit-iterations``, its description the help, a Literal the choices, a bool
``--x/--no-x``, a list comma-separated values. argparse only turns the text into the
field's type (`arg_type`); the model validates the values (bounds, validators), and a
refusal names the flag in one line (`parse`, `check`). The platform's own flags (``--port``,
``--participants``, ...) use `arg_type` too, with the words of what was expected.
"""

from __future__ import annotations

import argparse
import types
import typing
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, Any, Literal, TypeVar, Union

from pydantic import BaseModel, Field, TypeAdapter, ValidationError

M = TypeVar("M", bound=BaseModel)
_WORDS = {int: "a whole number", float: "a number", str: "text", Path: "a path"}


def _unwrap(annotation: Any) -> Any:
    """``X | None`` -> ``X`` (a flag never gives None); ``Annotated[X, ...]`` -> ``X``."""
    if typing.get_origin(annotation) is typing.Annotated:
        annotation = typing.get_args(annotation)[0]
    if typing.get_origin(annotation) in (Union, types.UnionType):
        args = [a for a in typing.get_args(annotation) if a is not type(None)]
        if len(args) == 1:
            return _unwrap(args[0])
    return annotation


def _is_list(annotation: Any) -> bool:
    return typing.get_origin(_unwrap(annotation)) in (list, tuple)


def _words(annotation: Any) -> str:
    base = _unwrap(annotation)
    if _is_list(base):
        inner = _WORDS.get(typing.get_args(base)[0], "values").removeprefix("a ")
        return f"comma-separated {inner}s"
    return _WORDS.get(base, str(getattr(base, "__name__", base)))


def arg_type(annotation: Any, expected: str | None = None) -> Callable[[str], Any]:
    """An argparse ``type=``: the text validated as ``annotation`` by pydantic (so
    ``Annotated`` bounds and validators apply; a list is comma-separated). A refusal reads
    ``expected <expected>, got <text>``, or is a validator's own ValueError message (a
    validator that raises ``ValueError()`` gets the first)."""
    adapter = TypeAdapter(annotation)
    words = expected or _words(annotation)
    listed = _is_list(annotation)

    def convert(text: str) -> Any:
        try:
            return adapter.validate_python([v.strip() for v in text.split(",")] if listed else text)
        except ValidationError as exc:
            error = exc.errors()[0]
            own = str(error["ctx"]["error"]) if error["type"] == "value_error" else ""
            shown = text if _numeric(text) else repr(text)
            raise argparse.ArgumentTypeError(own or f"expected {words}, got {shown}") from None

    convert.__name__ = words
    return convert


def _numeric(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def flaggable(model: type[BaseModel]) -> dict[str, Any]:
    """The fields of ``model`` that a flag can set: scalars, Literals, bools and lists of
    scalars (nested models and dicts are set in a protocol file)."""
    out = {}
    for name, field in model.model_fields.items():
        base = _unwrap(field.annotation)
        if typing.get_origin(base) is Literal or base in (bool, *_WORDS) or (_is_list(base) and typing.get_args(base)[0] in _WORDS):
            out[name] = field
    return out


def flag_name(field: str, prefix: str = "") -> str:
    return f"--{prefix}{field.replace('_', '-')}"


def add_field_flag(parser, flag: str, dest: str, field, help: str) -> None:
    """One flag for one field, stored at ``dest`` only when given (argparse.SUPPRESS)."""
    base = _unwrap(field.annotation)
    kw: dict[str, Any] = {"dest": dest, "default": argparse.SUPPRESS, "help": help}
    if base is bool:
        parser.add_argument(flag, action=argparse.BooleanOptionalAction, **kw)
    elif typing.get_origin(base) is Literal:
        choices = typing.get_args(base)
        parser.add_argument(flag, choices=choices, type=type(choices[0]), metavar="{" + ",".join(map(str, choices)) + "}", **kw)
    else:
        parser.add_argument(flag, type=arg_type(base), metavar=dest.rsplit(":", 1)[-1].upper(), **kw)


def describe(field, default: Any = ...) -> str:
    """A field's help: its description and default (``default`` overrides the field's, e.g.
    the value a simulation protocol sets)."""
    value = field.default if default is ... else default
    text = field.description or ""
    if value is None or value == []:
        return text
    shown = ",".join(map(str, value)) if isinstance(value, (list, tuple)) else value
    return f"{text} (default {shown})" if text else f"default {shown}"


def add_model_flags(parser, model: type[BaseModel], dest_prefix: str) -> None:
    """A flag per flaggable field of ``model`` (``--field-name``), stored at
    ``dest_prefix + field`` when given (`options_from` reads them back)."""
    for name, field in flaggable(model).items():
        add_field_flag(parser, flag_name(name), dest_prefix + name, field, describe(field))


def given(args: argparse.Namespace, dest_prefix: str) -> dict[str, Any]:
    """The flags given on the command line under ``dest_prefix``, by field name."""
    return {k[len(dest_prefix) :]: v for k, v in vars(args).items() if k.startswith(dest_prefix)}


def refusal(exc: ValidationError, flags: dict[str, str]) -> str | None:
    """The first error on a field set by a flag, as one line naming the flag (None: the
    error is on a value no flag gave, which the protocol's check names by its key)."""
    for error in exc.errors():
        if not error["loc"]:  # the model's own validator, on several fields
            return str(error["msg"]).removeprefix("Value error, ")
        key = error["loc"][0]
        if key not in flags:
            continue
        flag, ctx = flags[key], error.get("ctx") or {}
        kind = error["type"]
        if kind == "greater_than_equal":
            return f"{flag} must not be negative" if ctx["ge"] == 0 else f"{flag} must be at least {ctx['ge']}"
        if kind == "less_than_equal":
            return f"{flag} must be at most {ctx['le']}"
        if kind == "greater_than":
            return f"{flag} must be positive" if ctx["gt"] == 0 else f"{flag} must be greater than {ctx['gt']}"
        if kind == "less_than":
            return f"{flag} must be less than {ctx['lt']}"
        if kind == "value_error":
            return f"{flag}: {ctx['error']}"
        return f"{flag}: {error['msg'][:1].lower()}{error['msg'][1:]}"
    return None


def check(model: type[BaseModel], values: dict, flags: dict[str, str]) -> None:
    """ValueError naming the flag when ``model`` refuses a flag's value in ``values``; an
    error on a value no flag gave is left to the protocol's check (it names the key)."""
    try:
        model.model_validate(values)
    except ValidationError as exc:
        line = refusal(exc, flags)
        if line is not None:
            raise ValueError(line) from None


def parse(model: type[M], values: dict, flags: dict[str, str]) -> M:
    """``model`` from flag values; ValueError naming the flag for a refused one."""
    try:
        return model.model_validate(values)
    except ValidationError as exc:
        raise ValueError(refusal(exc, flags) or " ".join(str(exc).split())) from None


def options_from(model: type[M], args: argparse.Namespace, dest_prefix: str) -> M:
    """A command's options (`add_model_flags`) from the parsed flags: the model's defaults
    for flags not given; ValueError naming the flag for a refused value."""
    values = given(args, dest_prefix)
    return parse(model, values, {k: flag_name(k) for k in values})


count = arg_type(Annotated[int, Field(ge=1)], "a whole number >= 1")
