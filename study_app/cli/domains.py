"""The installed domains and their authoring: ``domains`` (list them), ``check-domain NAME``
(against the contract) and ``new-domain NAME --out DIR`` (a package to start from)."""

from __future__ import annotations

import argparse
import json
import keyword
import sys
from importlib import resources
from importlib.util import find_spec
from pathlib import Path

from domains.registry import get_plugin
from study_app.cli.common import examples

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


def _cmd_domains(args: argparse.Namespace) -> int:
    """Every installed domain (entry-point group ``ase_study.domains``), and those that do not load."""
    from domains.registry import available_domains, broken_domains, domain_entry

    broken = broken_domains()
    rows = []
    for name in available_domains():
        entry = domain_entry(name)
        row = {"name": name, "entry_point": entry.value, "distribution": entry.distribution, "version": entry.version}
        if name in broken:
            row["error"] = broken[name]
        else:
            plugin = get_plugin(name)
            row.update(description=plugin.description, env_id=plugin.env_id, conditions=list(plugin.condition_names()))
        rows.append(row)
    if args.json:
        print(json.dumps(rows, indent=2))
    else:
        for row in rows:
            source = f"{row['distribution']} {row['version']}" if row["distribution"] else row["entry_point"]
            if "error" in row:
                print(f"{row['name']:<12} BROKEN  {row['error']}")
            else:
                print(f"{row['name']:<12} {row['env_id']:<24} {source:<22} {row['description']}")
    for name in broken:
        print(f"ase-study domains: error: {broken[name]}", file=sys.stderr)
    return 1 if broken else 0


def _cmd_check_domain(args: argparse.Namespace) -> int:
    from pydantic import ValidationError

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


def add_domains(sub) -> None:
    doms = sub.add_parser(
        "domains",
        help="list the installed domains (exit 1 when one of them does not load)",
        epilog=examples("ase-study domains", "ase-study domains --json"),
    )
    doms.add_argument("--json", action="store_true", help="print one JSON list")
    doms.set_defaults(func=_cmd_domains)


def add_check_domain(sub) -> None:
    check = sub.add_parser(
        "check-domain",
        help="check a domain against the contract (exit 1 and one line per problem when it fails)",
        epilog=examples("ase-study check-domain gridnav", """ase-study check-domain gridnav --options '{"layout": "sparse"}'"""),
    )
    check.add_argument("name", metavar="NAME", help="an installed domain (see ase-study domains)")
    check.add_argument(
        "--options",
        type=_options,
        default=None,
        metavar="JSON",
        help="the domain's options for the check, as a JSON object (default: its defaults)",
    )
    check.set_defaults(func=_cmd_check_domain)


def add_new_domain(sub) -> None:
    new = sub.add_parser(
        "new-domain",
        help="write a new, installable domain package (tabular kind) to start from",
        epilog=examples("ase-study new-domain my_task --out my-task"),
    )
    new.add_argument("name", metavar="NAME", help="the domain's name: a lower-case Python identifier, not installed yet")
    new.add_argument("--out", required=True, metavar="DIR", help="a new or empty folder for the package")
    new.set_defaults(func=_cmd_new_domain)


COMMANDS = {"domains": add_domains, "check-domain": add_check_domain, "new-domain": add_new_domain}
