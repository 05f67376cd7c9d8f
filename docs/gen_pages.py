"""Pages written at ``mkdocs build`` time (mkdocs-gen-files), never committed.

- ``reference/protocol.md``: every protocol key, from the pydantic models of
  `sessions.protocol` and each domain's ``Options`` (found through `domains.registry`), so
  the reference cannot drift from what ``protocol check`` accepts.
- ``reference/cli.md``: every ``ase-study`` command, walked from `study_app.cli.build_parser`.
- ``write-a-domain.md``: the "Write a domain" walk-through, which is the FrozenLake
  example's README (``examples/frozenlake/README.md``), so the example and the page are one
  text; its links, relative to the example's folder, are rewritten for the site.
- ``architecture.md``: the repository's ``ARCHITECTURE.md``, links rewritten the same way.
- ``screenshots/*.png``: the participant's and experimenter's pages as the browser tests
  last saw them (``artifacts/``, gitignored), or a placeholder naming the test to run.
"""

from __future__ import annotations

import argparse
import enum
import io
import json
import os
import re
import sys
import types
import typing
from pathlib import Path

import mkdocs_gen_files
from pydantic import BaseModel
from pydantic.fields import FieldInfo
from pydantic_core import PydanticUndefined

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
os.environ["COLUMNS"] = "100"  # argparse wraps usage lines at the terminal's width: fix it

from domains.registry import available_domains, get_plugin  # noqa: E402
from sessions import protocol as P  # noqa: E402


# -- types, defaults and constraints of a pydantic field ------------------------------------
def _owner(model: type) -> str | None:
    """The domain a model belongs to (``domains.lander.plugin`` -> ``lander``), None for the protocol's own."""
    parts = model.__module__.split(".")
    return parts[1] if parts[0] == "domains" and len(parts) > 2 else None


def _anchor(model: type) -> str:
    """Unique per model: two domains may each have a ``FitOptions``."""
    owner = _owner(model)
    return f"{owner}-{model.__name__.lower()}" if owner else model.__name__.lower()


def type_text(annotation, models: list) -> str:
    """A readable type: ``list[str]``, ``"fixed" | "counterbalanced"``, a link to a nested model."""
    origin, args = typing.get_origin(annotation), typing.get_args(annotation)
    if origin is typing.Annotated:
        return type_text(args[0], models)
    if origin in (typing.Union, types.UnionType):
        return " | ".join(type_text(a, models) for a in args)
    if origin is typing.Literal:
        return " | ".join(f"`{a!r}`" if not isinstance(a, str) else f'`"{a}"`' for a in args)
    if annotation is type(None):
        return "null"
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        if annotation not in models:
            models.append(annotation)
        return f"[{annotation.__name__}](#{_anchor(annotation)})"
    if isinstance(annotation, type) and issubclass(annotation, enum.Enum):
        return " | ".join(f"`{m.value!r}`" for m in annotation)
    if origin is not None:
        name = getattr(origin, "__name__", str(origin))
        inner = ", ".join("..." if a is Ellipsis else type_text(a, models) for a in args)
        return f"{name}[{inner}]" if args else name
    if annotation is typing.Any:
        return "any"
    return getattr(annotation, "__name__", str(annotation))


CONSTRAINTS = {"gt": ">", "ge": "≥", "lt": "<", "le": "≤", "min_length": "length ≥", "max_length": "length ≤", "multiple_of": "multiple of"}


def constraints(field: FieldInfo) -> str:
    """The field's bounds (``≥ 0``, ``length ≥ 1``), ``strict`` and pattern, from its metadata
    (and from the ``Annotated`` metadata of its type)."""
    metadata = list(field.metadata)
    ann = field.annotation
    for a in typing.get_args(ann) if typing.get_origin(ann) in (typing.Union, types.UnionType) else (ann,):
        if typing.get_origin(a) is typing.Annotated:
            for m in typing.get_args(a)[1:]:
                metadata += list(getattr(m, "metadata", [])) + [m]
    out = []
    for m in metadata:
        for attr, word in CONSTRAINTS.items():
            value = getattr(m, attr, None)
            if value is not None and f"{word} {value}" not in out:
                out.append(f"{word} {value:g}" if isinstance(value, float) else f"{word} {value}")
        if getattr(m, "strict", None) and "strict" not in out:
            out.append("strict")
        if getattr(m, "pattern", None):
            out.append(f"pattern `{m.pattern}`")
        if getattr(m, "allow_inf_nan", None) is False and "finite" not in out:
            out.append("finite")
    return ", ".join(out)


def default_text(field: FieldInfo, models: list) -> str:
    if field.is_required():
        return "**required**"
    if field.default_factory is not None:
        value = field.default_factory()
    else:
        value = field.default
    if value is PydanticUndefined:
        return ""
    if isinstance(value, BaseModel):
        return "its defaults"
    try:  # as YAML reads it: true, null, [1, 2], "text"
        text = json.dumps(value, ensure_ascii=False)
    except TypeError:
        text = repr(value)
    return f"`{text}`" if len(text) < 60 else f"`{text[:56]}...`"


def cell(text: str) -> str:
    return " ".join(str(text).split()).replace("|", "\\|")


def model_section(model: type[BaseModel], models: list, title: str | None = None, level: int = 3) -> str:
    doc = " ".join((model.__doc__ or "").split()) if model.__doc__ and model.__doc__ is not BaseModel.__doc__ else ""
    owner = _owner(model)
    name = title or (f"{owner}: {model.__name__}" if owner else model.__name__)
    lines = [f"{'#' * level} {name} {{ #{_anchor(model)} }}", ""]
    if doc:
        lines += [doc, ""]
    if not model.model_fields:
        return "\n".join(lines + ["No keys.", ""])
    lines += ["| key | type | default | constraints | description |", "|---|---|---|---|---|"]
    for name, field in model.model_fields.items():
        key = field.alias or name
        lines.append(
            f"| `{key}` | {cell(type_text(field.annotation, models))} | {cell(default_text(field, models))} | "
            f"{cell(constraints(field))} | {cell(field.description or '')} |"
        )
    return "\n".join(lines + [""])


def models_page(root: type[BaseModel], seen: set, title: str | None = None, level: int = 3) -> str:
    """``root`` and every model its fields name, each once, in the order they are met."""
    queue, out = [root], []
    while queue:
        model = queue.pop(0)
        if model in seen:
            continue
        seen.add(model)
        found: list = []
        out.append(model_section(model, found, title if model is root else None, level))
        queue += [m for m in found if m not in seen]
    return "\n".join(out)


def protocol_reference() -> str:
    seen: set = set()
    parts = [
        "# Protocol reference",
        "",
        "Every key a protocol file may hold, generated from the pydantic models in `sessions/protocol/` "
        "and each domain's options model when the site is built. `ase-study protocol check FILE` validates a "
        "file against exactly these models: unknown keys are refused, and every error names the file, the key "
        "path (`blocks[2].episodes`) and what was expected. *strict* means no conversion: `true`/`false`, not "
        '`1` or `"yes"`; an integer, not `3.0`.',
        "",
        "See [Protocols](../guide/protocols.md) for how the keys work together.",
        "",
        "## The study",
        "",
        models_page(P.Protocol, seen, "Protocol (the top level)"),
        "## Domain options",
        "",
        "The top-level `options:` and each block's `options:` are the domain's options model: "
        "`domain: gridnav` takes the keys of `GridNavOptions`, and so on. A block's options override the "
        "protocol's for that block.",
        "",
    ]
    for name in available_domains():
        plugin = get_plugin(name)
        parts += [
            f"### `{name}`: {plugin.description}",
            "",
            f"Options model `{plugin.Options.__name__}`.",
            "",
            models_page(plugin.Options, seen, f"{name} options", level=4),
        ]
        users = plugin.simulated_users()
        if users:
            parts += [
                "",
                f"#### {name}: simulated users",
                "",
                f"`simulated_user.name` is one of: {', '.join(f'`{u}`' for u in users)} "
                f"(default `{plugin.default_user}`). Each takes its own `simulated_user.options`; any of them "
                "may be drawn per participant with `simulated_user.vary`.",
                "",
            ]
            for uname, user in users.items():
                desc = f" {user.description}" if user.description else ""
                parts += [
                    f"- **`{uname}`**:{desc} options: "
                    + (
                        ", ".join(f"`{f.alias or k}` (default {default_text(f, [])})" for k, f in user.Options.model_fields.items())
                        or "none"
                    )
                ]
            parts.append("")
    return "\n".join(parts)


# -- the command line --------------------------------------------------------------------------
def _subparsers(parser: argparse.ArgumentParser) -> list[tuple[str, str, argparse.ArgumentParser]]:
    out = []
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            helps = {a.dest: a.help or "" for a in action._choices_actions}
            seen = set()
            for name, sub in action.choices.items():
                if id(sub) not in seen:
                    seen.add(id(sub))
                    out.append((name, helps.get(name, ""), sub))
    return out


def _argument_row(action: argparse.Action) -> str | None:
    if isinstance(action, (argparse._HelpAction, argparse._SubParsersAction)):
        return None
    if action.option_strings:
        names = ", ".join(f"`{s}`" for s in action.option_strings)
        if action.nargs != 0:
            names += f" `{action.metavar or action.dest.upper()}`"
    else:
        names = f"`{action.metavar or action.dest}`"
    kind = ""
    if action.choices:
        kind = " | ".join(f"`{c}`" for c in action.choices)
    default = action.default
    unset = default is None or default is False or default == argparse.SUPPRESS
    shown = "" if unset or action.nargs == 0 else f"`{default}`"
    if action.required and action.option_strings:
        shown = "**required**"
    help_text = (action.help or "").replace("%(default)s", str(default)).replace("%%", "%")
    if action.help == argparse.SUPPRESS:
        return None
    return f"| {names} | {cell(kind)} | {cell(shown)} | {cell(help_text)} |"


def cli_section(path: list[str], help_text: str, parser: argparse.ArgumentParser, level: int) -> list[str]:
    lines = [f"{'#' * min(level, 6)} `{' '.join(path)}`", ""]
    if help_text:
        lines += [help_text[0].upper() + help_text[1:] + ("" if help_text.endswith(".") else "."), ""]
    if parser.description and parser.description != help_text:
        lines += [" ".join(parser.description.split()), ""]
    lines += ["```text", parser.format_usage().strip().removeprefix("usage: "), "```", ""]
    rows = [r for r in (_argument_row(a) for a in parser._actions) if r]
    if rows:
        lines += ["| argument | values | default | what it does |", "|---|---|---|---|", *rows, ""]
    if parser.epilog:  # the command's examples, as --help ends
        lines += ["```text", parser.epilog.strip(), "```", ""]
    for name, sub_help, sub in _subparsers(parser):
        lines += cli_section([*path, name], sub_help, sub, level + 1)
    return lines


def cli_reference() -> str:
    from study_app.cli import build_parser

    parser = build_parser()
    parser.prog = "ase-study"
    head = [
        "# CLI reference",
        "",
        "Every `ase-study` command and argument, generated from the command's own parser "
        "(`study_app.cli.build_parser`) when the site is built, so it is what `ase-study COMMAND --help` "
        "prints. Domain commands (`simulate`, `train`, `sweep`) list the domains that offer them; their "
        "flags come from each domain's plugin.",
        "",
        "Every refusal is one line per problem, `ase-study CMD: error: ...`, with exit code 2; "
        "`ase-study --debug CMD ...` also prints the traceback.",
        "",
    ]
    return "\n".join(head + cli_section(["ase-study"], "", parser, 2))


# -- the FrozenLake example's README, as the page "Write a domain" ------------------------------
EXAMPLE = ROOT / "examples" / "frozenlake"
LINK = re.compile(r"(?<!!)\[([^\]]+)\]\(([^)\s]+)\)")


def site_link(target: str, folder: Path = EXAMPLE) -> str | None:
    """Where a link of a README in ``folder`` points on the site (the page is written at the
    docs root): a page under ``docs/`` becomes that page, a web or in-page link stays, and a
    link to a file of the repository that is not a page gives None (the text stays, unlinked)."""
    if target.startswith(("http://", "https://", "mailto:", "#")):
        return target
    path, _, anchor = target.partition("#")
    resolved = (folder / path).resolve()
    docs = ROOT / "docs"
    if resolved.suffix == ".md" and resolved.is_relative_to(docs) and resolved.is_file():
        return resolved.relative_to(docs).as_posix() + (f"#{anchor}" if anchor else "")
    return None


def write_a_domain_page(folder: Path = EXAMPLE) -> str:
    """The example's README with its links made site links (see `site_link`)."""

    def rewrite(match: re.Match) -> str:
        text, target = match.groups()
        link = site_link(target, folder)
        return f"[{text}]({link})" if link is not None else text

    text = (folder / "README.md").read_text()
    note = (
        '\n\n!!! note "The example"\n    This page is the README of `examples/frozenlake/` in the repository: '
        "the package it describes is there, ready to `pip install -e examples/frozenlake`.\n"
    )
    head, sep, rest = text.partition("\n\n")  # after the title line
    return LINK.sub(rewrite, head + note + "\n" + rest if sep else text)


def architecture_page(path: Path = ROOT / "ARCHITECTURE.md") -> str:
    """The repository's ARCHITECTURE.md, its links made site links: one text for both."""

    def rewrite(match: re.Match) -> str:
        text, target = match.groups()
        link = site_link(target, path.parent)
        return f"[{text}]({link})" if link is not None else text

    return LINK.sub(rewrite, path.read_text())


# -- screenshots ---------------------------------------------------------------------------------
SHOTS = ROOT / "artifacts" / "docs"  # tests/browser/browser_helpers.docs_screenshot writes here
# screenshot name -> the browser test that takes it
SCREENSHOTS = {
    "pid": "tests/browser/test_participant_layout.py",
    "consent": "tests/browser/test_participant_layout.py",
    "screening_key": "tests/browser/test_participant_layout.py",
    "instructions": "tests/browser/test_participant_layout.py",
    "answer_task": "tests/browser/test_participant_layout.py",
    "questionnaire": "tests/browser/test_participant_layout.py",
    "closing": "tests/browser/test_participant_layout.py",
    "task_gridnav": "tests/browser/test_experimenter_results.py",
    "experimenter": "tests/browser/test_experimenter_results.py",
    "task_indoor": "tests/browser/test_belief_view.py",
    "beliefs": "tests/browser/test_belief_view.py",
    "task_lander": "tests/browser/test_lander_browser.py",
    "closing_code": "tests/browser/test_crowdsourcing.py",
}


def placeholder(test: str) -> bytes:
    """A PNG that says which test takes the missing screenshot."""
    from PIL import Image, ImageDraw, ImageFont

    img = Image.new("RGB", (720, 200), (236, 239, 241))
    draw = ImageDraw.Draw(img)
    font = ImageFont.load_default(size=18)
    draw.rectangle([0, 0, 719, 199], outline=(144, 164, 174), width=2)
    for i, line in enumerate(("Screenshot not taken yet: run", f".venv/bin/pytest {test}", "then build the site again")):
        draw.text((24, 60 + 32 * i), line, fill=(55, 71, 79), font=font)
    buf = io.BytesIO()
    img.save(buf, format="PNG")
    return buf.getvalue()


def screenshots() -> list[str]:
    missing = []
    for name, test in SCREENSHOTS.items():
        path = SHOTS / f"{name}.png"
        data = path.read_bytes() if path.is_file() else None
        if data is None:
            missing.append(name)
            data = placeholder(test)
        with mkdocs_gen_files.open(f"screenshots/{name}.png", "wb") as f:
            f.write(data)
    return missing


def main() -> None:
    with mkdocs_gen_files.open("reference/protocol.md", "w") as f:
        f.write(protocol_reference())
    with mkdocs_gen_files.open("reference/cli.md", "w") as f:
        f.write(cli_reference())
    with mkdocs_gen_files.open("write-a-domain.md", "w") as f:
        f.write(write_a_domain_page())
    with mkdocs_gen_files.open("architecture.md", "w") as f:
        f.write(architecture_page())
    missing = screenshots()
    if missing:
        print(
            f"docs: {len(missing)} screenshot(s) not taken yet, placeholders shown: {', '.join(missing)} "
            "(run the browser tests: .venv/bin/pytest tests/browser)",
            file=sys.stderr,
        )


# mkdocs-gen-files runs this file with runpy.run_path (this name); tests import it to check
# the generators without writing anything
if __name__ == "<run_path>":
    main()
