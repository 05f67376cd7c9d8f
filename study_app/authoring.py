"""Authoring commands: ``ase-study check-domain NAME`` and ``ase-study new-domain NAME --out DIR``.

Kept apart from `study_app.cli` (which hooks them in with `add_parsers`): they are for
domain authors, not for running studies.
"""

from __future__ import annotations

import argparse
import json
import keyword
from importlib import resources
from importlib.util import find_spec
from pathlib import Path

TEMPLATE = ("pyproject.toml", "README.md", "{name}/__init__.py", "{name}/plugin.py", "{name}/study.yaml", "tests/test_{name}.py")
SOURCES = {
    "{name}/plugin.py": "plugin.py",
    "{name}/study.yaml": "study.yaml",
    "tests/test_{name}.py": "test_domain.py",
    "pyproject.toml": "pyproject.toml",
    "README.md": "README.md",
}


def _options(text: str) -> dict:
    try:
        value = json.loads(text)
    except json.JSONDecodeError as exc:
        raise argparse.ArgumentTypeError(f"expected the domain's options as a JSON object, got {text!r} ({exc.msg})") from None
    if not isinstance(value, dict):
        raise argparse.ArgumentTypeError(f"expected a JSON object of options, got {text!r}")
    return value


def _cmd_check_domain(args: argparse.Namespace) -> int:
    from pydantic import ValidationError

    from domains.registry import get_plugin
    from sessions.run.domain_check import check_domain, format_problems

    plugin = get_plugin(args.name)
    if args.options is not None:
        try:
            plugin.options(args.options)
        except ValidationError as exc:  # one line naming each bad key
            raise ValueError("--options: " + "; ".join(f"{'.'.join(map(str, e['loc']))}: {e['msg']}" for e in exc.errors())) from None
    problems = check_domain(plugin, args.options)
    print(format_problems(args.name, problems))
    return 1 if problems else 0


def new_domain(name: str, out: str | Path) -> list[Path]:
    """Write an installable domain package named ``name`` into the new or empty folder ``out``."""
    from domains.registry import available_domains

    if not name.isidentifier() or keyword.iskeyword(name) or name != name.lower():
        raise ValueError(f"NAME: {name!r} is not a lower-case Python identifier (letters, digits, _; e.g. my_task)")
    if name in available_domains():
        raise ValueError(f"NAME: a domain {name!r} is already installed; choose another name")
    if find_spec(name) is not None:
        raise ValueError(f"NAME: a module {name!r} is already importable here; choose a name that does not shadow it")
    root = Path(out)
    if root.exists() and (not root.is_dir() or any(root.iterdir())):
        raise ValueError(f"--out: {root} exists and is not an empty folder; give a new or empty one")
    templates = resources.files("study_app") / "domain_template"
    written = []
    for target in TEMPLATE:
        path = root / target.format(name=name)
        path.parent.mkdir(parents=True, exist_ok=True)
        source = SOURCES.get(target)
        text = "" if source is None else (templates / f"{source}.tmpl").read_text().format(name=name, dist=name.replace("_", "-"))
        path.write_text(text if source else f'"""The {name} domain for ase-study."""\n')
        written.append(path)
    return written


def _cmd_new_domain(args: argparse.Namespace) -> int:
    files = new_domain(args.name, args.out)
    print(f"wrote {len(files)} files to {args.out}; next: pip install -e {args.out} && ase-study check-domain {args.name}")
    return 0


def add_parsers(sub) -> None:
    """The authoring subcommands, on ``ase-study``'s subparsers."""
    check = sub.add_parser("check-domain", help="check a domain against the contract (exit 1 and one line per problem when it fails)")
    check.add_argument("name", metavar="NAME", help="an installed domain (see ase-study domains)")
    check.add_argument(
        "--options",
        type=_options,
        default=None,
        metavar="JSON",
        help="the domain's options for the check, as a JSON object (default: its defaults)",
    )
    check.set_defaults(func=_cmd_check_domain)
    new = sub.add_parser("new-domain", help="write a new, installable domain package (tabular kind) to start from")
    new.add_argument("name", metavar="NAME", help="the domain's name: a lower-case Python identifier, not installed yet")
    new.add_argument("--out", required=True, metavar="DIR", help="a new or empty folder for the package")
    new.set_defaults(func=_cmd_new_domain)
