"""The import graph of the four packages, read from the source (ast), not by importing.

Every ``import`` counts, at module level and inside functions: an import moved into a
function hides a circle from Python, not from a reader. Two rules:

- no cycle between modules;
- the layers point one way, study_app -> sessions -> domains -> assistant: no module
  imports a package above its own;
- inside `sessions` and `study_app`, the rooms point one way too: run -> analysis -> store
  -> protocol -> extras, and cli -> serving -> participation -> bot -> web (each package's
  ``__init__.py`` says what its rooms own).
"""

from __future__ import annotations

import ast
import graphlib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("assistant", "domains", "sessions", "study_app")  # lowest layer first
LAYER = {name: rank for rank, name in enumerate(PACKAGES)}

# Edges of known circles allowed for now (none: every circle found so far has been opened).
KNOWN: set[tuple[str, str]] = set()


def _modules(root: Path = ROOT) -> dict[str, Path]:
    out = {}
    for package in PACKAGES:
        for path in sorted((root / package).rglob("*.py")):
            parts = list(path.relative_to(root).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join(parts)] = path
    return out


def import_graph(root: Path = ROOT) -> dict[str, set[str]]:
    """module -> the modules of the four packages it imports, anywhere in its source.

    ``from package import name`` is an import of ``package.name`` when that is a module,
    else of ``package``."""
    modules = _modules(root)
    graph: dict[str, set[str]] = {name: set() for name in modules}
    for name, path in modules.items():
        is_package = path.name == "__init__.py"
        for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
            targets: list[str] = []
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    here = name.split(".") if is_package else name.split(".")[:-1]
                    here = here[: len(here) - (node.level - 1)]
                    base = ".".join(here + ([base] if base else []))
                targets = [f"{base}.{alias.name}" if f"{base}.{alias.name}" in modules else base for alias in node.names]
            for target in targets:
                while target and target not in modules:  # import a.b.c of a module a.b's attribute
                    target = target.rpartition(".")[0]
                if target and target != name:
                    graph[name].add(target)
    return graph


def cycles(graph: dict[str, set[str]], known: set[tuple[str, str]] = frozenset()) -> list[list[str]]:
    """Every circle found (each reported once, then cut at its first edge to find the next)."""
    graph = {m: {t for t in ts if (m, t) not in known and (t, m) not in known} for m, ts in graph.items()}
    found = []
    while True:
        try:
            tuple(graphlib.TopologicalSorter(graph).static_order())
            return found
        except graphlib.CycleError as err:
            circle = list(err.args[1])  # [a, ..., a]: each depends on the next
            found.append(circle)
            a, b = circle[0], circle[1]
            graph[a].discard(b) if b in graph[a] else graph[b].discard(a)


def upward(graph: dict[str, set[str]]) -> list[str]:
    return sorted(f"{m} imports {t}" for m, ts in graph.items() for t in ts if LAYER[t.partition(".")[0]] > LAYER[m.partition(".")[0]])


ROOMS = {  # lowest first
    "sessions": ("sessions.extras", "sessions.protocol", "sessions.store", "sessions.analysis", "sessions.run"),
    "study_app": ("study_app.web", "study_app.bot", "study_app.participation", "study_app.serving", "study_app.cli"),
}
OUTSIDE_ROOMS = {"sessions", "sessions._moved", "study_app"}  # the packages themselves, the 0.1 aliases


def _room(module: str) -> tuple[str, int] | None:
    package = module.partition(".")[0]
    rooms = ROOMS.get(package, ())
    return next(((package, rank) for rank, room in enumerate(rooms) if module == room or module.startswith(room + ".")), None)


def upward_rooms(graph: dict[str, set[str]]) -> list[str]:
    """Imports from a room of a package into a room above it in the same package."""
    out = []
    for m, ts in graph.items():
        here = _room(m)
        for t in ts:
            there = _room(t)
            if here and there and here[0] == there[0] and there[1] > here[1]:
                out.append(f"{m} imports {t}")
    return sorted(out)


def test_no_import_cycle():
    found = cycles(import_graph(), KNOWN)
    assert not found, "import cycles:\n" + "\n".join(" -> ".join(c) for c in found)


def test_layers_point_down():
    assert upward(import_graph()) == []


def test_the_rooms_point_down():
    graph = import_graph()
    outside = sorted(m for m in graph if m.partition(".")[0] in ROOMS and m not in OUTSIDE_ROOMS and _room(m) is None)
    assert outside == [], "modules in no room"
    assert upward_rooms(graph) == []


def test_kinds_build_on_the_method_and_the_contract_only():
    """A kind is a building block for any domain: it imports `assistant` and `domains.base`, no domain."""
    graph = import_graph()
    kinds = [m for m in graph if m.startswith("domains.kinds")]
    assert kinds
    bad = sorted(
        f"{m} imports {t}"
        for m in kinds
        for t in graph[m]
        if not (t.startswith("assistant") or t == "domains.base" or t.startswith("domains.kinds"))
    )
    assert bad == []


def test_known_exceptions_are_still_needed():
    """An exception that no longer hides a circle is stale: remove it from KNOWN."""
    graph = import_graph()
    for a, b in KNOWN:
        assert b in graph[a] and a in graph[b], f"{a} <-> {b} is no longer a circle: remove it from KNOWN"


def _write(root: Path, files: dict[str, str]) -> None:
    for rel, text in files.items():
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)


@pytest.fixture
def tree(tmp_path):
    _write(tmp_path, {f"{p}/__init__.py": "" for p in PACKAGES})
    return tmp_path


def test_a_circle_through_a_function_level_import_is_found(tree):
    _write(
        tree,
        {
            "domains/x/__init__.py": "",
            "domains/x/env.py": "from domains.x.render import draw\n",
            "domains/x/render.py": "def f():\n    from domains.x import env\n    return env\n",
        },
    )
    found = cycles(import_graph(tree))
    assert len(found) == 1 and set(found[0]) == {"domains.x.env", "domains.x.render"}


def test_relative_imports_and_upward_imports_are_seen(tree):
    _write(
        tree,
        {
            "sessions/a.py": "from . import b\n",
            "sessions/b.py": "from .a import thing\n",
            "assistant/low.py": "def f():\n    import study_app.serving.server\n",
            "study_app/serving/server.py": "import assistant.low\n",
        },
    )
    graph = import_graph(tree)
    assert {"sessions.a", "sessions.b"} in [set(c) for c in cycles(graph)]
    assert upward(graph) == ["assistant.low imports study_app.serving.server"]


def test_an_import_up_the_rooms_is_seen(tree):
    _write(
        tree,
        {
            "sessions/store/__init__.py": "",
            "sessions/store/core.py": "def f():\n    from sessions.run.power import plan\n",
            "sessions/run/__init__.py": "",
            "sessions/run/power.py": "from sessions.store.core import f\n",
        },
    )
    assert upward_rooms(import_graph(tree)) == ["sessions.store.core imports sessions.run.power"]


def test_an_import_up_the_rooms_of_study_app_is_seen(tree):
    _write(
        tree,
        {
            "study_app/web/__init__.py": "",
            "study_app/web/keys.py": "from study_app.serving.app import StudyApp\n",
            "study_app/serving/__init__.py": "",
            "study_app/serving/app.py": "from study_app.web import keys\n",
        },
    )
    assert upward_rooms(import_graph(tree)) == ["study_app.web.keys imports study_app.serving.app"]
