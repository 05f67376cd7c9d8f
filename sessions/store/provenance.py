"""What produced a study: the versions of the code, its domain and the libraries that shape
its numbers, recorded with every run of the study (`sessions.store.Store.record_run`).

A result can then be traced back: ``analyze`` prints the records in report.html, ``export``
writes provenance.csv, and ``replay`` notes each version that differs from the ones that
recorded the study. Library versions come from the installed distributions' metadata
(nothing is imported for it); the git commit only when this code runs from a git checkout
(none from an installed package, or where git is missing).
"""

from __future__ import annotations

import functools
import platform
import subprocess
import sys
from importlib import metadata
from pathlib import Path

DIST = "ase-study"
LIBRARIES = ("numpy", "torch", "gymnasium", "viser")
FIELDS = (
    "ase_study",
    "git_commit",
    "git_dirty",
    "python",
    *LIBRARIES,
    "platform",
    "domain",
    "domain_distribution",
    "domain_version",
    "command",
)
"""What `collect` records, in this order (provenance.csv's columns)."""
COMPARED = ("ase_study", "git_commit", "git_dirty", "python", *LIBRARIES, "platform", "domain_version")
"""The fields `differences` compares (the others say where and how it ran)."""
LABELS = {"ase_study": "ase-study", "git_commit": "git commit", "git_dirty": "uncommitted changes", "domain_version": "domain version"}


def package_version() -> str:
    """ase-study's version, from the installed package's metadata (pyproject.toml is its one source)."""
    try:
        return metadata.version(DIST)
    except metadata.PackageNotFoundError:  # a source tree on sys.path that was never installed
        return "0+unknown"


def _dist_version(name: str) -> str | None:
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return None


@functools.lru_cache(maxsize=1)
def git_state() -> tuple[str | None, bool | None]:
    """(commit, dirty) of the checkout this code runs from; (None, None) from an installed
    package (even one installed inside a checkout: this file must be tracked there), without
    git, or outside any repository. Dirty: tracked files differ from the commit."""
    here = Path(__file__).resolve()

    def git(*args: str) -> str:
        return subprocess.run(["git", "-C", str(here.parent), *args], capture_output=True, text=True, timeout=10, check=True).stdout.strip()

    try:
        git("ls-files", "--error-unmatch", here.name)
        commit = git("rev-parse", "HEAD")
        dirty = bool(git("status", "--porcelain", "--untracked-files=no"))
    except (OSError, subprocess.SubprocessError):
        return None, None
    return commit or None, dirty


def domain_version(domain: str) -> tuple[str | None, str | None]:
    """(distribution, version) that declares ``domain``'s entry point: ase-study's for a
    shipped domain, a third-party package's own for its domain (None, None: not declared)."""
    from domains.registry import DomainNotAvailable, domain_entry

    try:
        entry = domain_entry(domain)
    except DomainNotAvailable:
        return None, None
    return entry.distribution, entry.version


def command() -> str:
    """What this process is: ``ase-study simulate-study`` (the console script, or ``python -m
    study_app.cli``), else the program's name (``pytest``, ``bench_batch.py``)."""
    path = Path(sys.argv[0]) if sys.argv and sys.argv[0] else Path("python")
    if path.name in ("ase-study", "cli.py") or path.parts[-2:] == ("cli", "__main__.py"):  # cli.py: release 0.1's module
        return "ase-study" + (f" {sys.argv[1]}" if len(sys.argv) > 1 else "")
    return path.name


@functools.cache
def _collect(domain: str) -> tuple[tuple[str, object], ...]:
    commit, dirty = git_state()
    dist, version = domain_version(domain)
    record: dict[str, object] = {
        "ase_study": package_version(),
        "git_commit": commit,
        "git_dirty": dirty,
        "python": platform.python_version(),
    }
    record.update({lib: _dist_version(lib) for lib in LIBRARIES})
    record.update({"platform": platform.platform(), "domain": domain, "domain_distribution": dist, "domain_version": version})
    return tuple(record.items())


def collect(domain: str) -> dict:
    """This process's record for a run of a ``domain`` study (computed once per process)."""
    return {**dict(_collect(domain)), "command": command()}


def differences(recorded: list[dict], current: dict) -> list[str]:
    """One line per compared field whose current value differs from any recorded run's."""
    notes = []
    for key in COMPARED:
        then = [r[key] for r in recorded if key in r]
        now = current.get(key)
        if any(v != now for v in then):
            label = LABELS.get(key, key)
            seen = ", ".join(dict.fromkeys(_text(v) for v in then))
            notes.append(f"{label}: the study was recorded with {seen}; this is {_text(now)}")
    return notes


def _text(value: object) -> str:
    if value is None:
        return "none"
    if isinstance(value, bool):
        return "yes" if value else "no"
    return str(value)


def table(runs: list[dict], study_names: dict[int, str]) -> list[dict]:
    """The runs (`sessions.store.Store.runs`) as flat rows, one column per field (provenance.csv,
    the report): study, run, started, then `FIELDS`; fields this version does not know, as JSON."""
    import json

    rows = []
    for r in runs:
        prov = r["provenance"]
        other = {k: v for k, v in prov.items() if k not in FIELDS}
        rows.append(
            {
                "study_id": r["study_id"],
                "study": study_names.get(r["study_id"]),
                "run": r["id"],
                "started": r["started"],
                **{k: prov.get(k) for k in FIELDS},
                "other": json.dumps(other, sort_keys=True) if other else None,
            }
        )
    return rows
