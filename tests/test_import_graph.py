"""The import graph of the four packages, read from the source (ast), not by importing.

Every ``import`` counts, at module level and inside functions: an import moved into a
function hides a circle from Python, not from a reader. Two rules:

- no cycle between modules;
- the layers point one way, study_app -> sessions -> domains -> assistant: no module
  imports a package above its own;
- inside `sessions`, the rooms point one way too: run -> analysis -> store -> protocol ->
  extras (`sessions/__init__.py` says what each owns).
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


ROOMS = ("sessions.extras", "sessions.protocol", "sessions.store", "sessions.analysis", "sessions.run")  # lowest first


def _room(module: str) -> int | None:
    return next((rank for rank, room in enumerate(ROOMS) if module == room or module.startswith(room + ".")), None)


def upward_rooms(graph: dict[str, set[str]]) -> list[str]:
    """Imports from a room of `sessions` into a room above it (`sessions` itself and its
    `_moved` aliases belong to no room)."""
    return sorted(
        f"{m} imports {t}" for m, ts in graph.items() for t in ts if _room(m) is not None and _room(t) is not None and _room(t) > _room(m)
    )


def test_no_import_cycle():
    found = cycles(import_graph(), KNOWN)
    assert not found, "import cycles:\n" + "\n".join(" -> ".join(c) for c in found)


def test_layers_point_down():
    assert upward(import_graph()) == []


def test_the_rooms_of_sessions_point_down():
    graph = import_graph()
    assert all(_room(m) is not None for m in graph if m.startswith("sessions.") and m != "sessions._moved"), "a module outside the rooms"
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
            "assistant/low.py": "def f():\n    import study_app.server\n",
            "study_app/server.py": "import assistant.low\n",
        },
    )
    graph = import_graph(tree)
    assert {"sessions.a", "sessions.b"} in [set(c) for c in cycles(graph)]
    assert upward(graph) == ["assistant.low imports study_app.server"]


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
