"""The one place domains are found by name: installed packages' entry points.

A domain is declared by any installed distribution in the entry-point group
``ase_study.domains`` (``NAME = "package.module:PLUGIN"``, PLUGIN a `DomainPlugin`
instance); the five shipped domains are declared by ase-study itself in its
``pyproject.toml``. The rest of the code asks ``get_plugin(name)`` and never imports a
domain package directly. A plugin module is light (heavy modules load inside its
methods), so naming one domain never pays for another's torch models or Box2D.

A domain whose entry point fails to load (an import error in a third-party package, an
object that is not a plugin) is kept as a one-line problem: ``get_plugin`` raises it as
`DomainNotAvailable`, ``broken_domains()`` lists it, and every other domain works.
"""

from __future__ import annotations

import importlib.metadata
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

ENTRY_POINT_GROUP = "ase_study.domains"


class DomainNotAvailable(LookupError):
    """A domain name that is unknown, or declared but failing to load."""


@dataclass(frozen=True)
class DomainEntry:
    """One declared domain: its name, the ``module:attr`` it points to, and the
    distribution (and version) that declares it."""

    name: str
    value: str
    distribution: str | None
    version: str | None


def _distribution(ep: importlib.metadata.EntryPoint) -> tuple[str | None, str | None]:
    dist = getattr(ep, "dist", None)
    if dist is None:
        return None, None
    return dist.metadata["Name"], dist.version


_loaded: dict[str, Any] = {}  # name -> plugin, once loaded
_problems: dict[str, str] = {}  # name -> why it does not load


@lru_cache(maxsize=1)
def _declared() -> dict[str, tuple[DomainEntry, importlib.metadata.EntryPoint]]:
    found: dict[str, tuple[DomainEntry, importlib.metadata.EntryPoint]] = {}
    for ep in sorted(importlib.metadata.entry_points(group=ENTRY_POINT_GROUP), key=lambda e: e.name):
        dist, version = _distribution(ep)
        entry = DomainEntry(ep.name, ep.value, dist, version)
        if ep.name in found and found[ep.name][0].value != ep.value:
            other = found[ep.name][0]
            _problems[ep.name] = (
                f"domain {ep.name!r} is declared twice: {other.value} ({other.distribution}) and {ep.value} ({dist}); uninstall one"
            )
        found.setdefault(ep.name, (entry, ep))
    return found


def refresh() -> None:
    """Read the installed entry points again (after installing a domain package in-process)."""
    _declared.cache_clear()
    _loaded.clear()
    _problems.clear()


def _load(name: str) -> Any:
    from domains.base import DomainPlugin

    entry, ep = _declared()[name]
    where = f"{entry.value}" + (f" from {entry.distribution} {entry.version}" if entry.distribution else "")
    try:
        plugin = ep.load()
    except Exception as exc:  # a third-party package may raise anything on import
        text = " ".join(str(exc).split()) or "no message"
        raise DomainNotAvailable(f"domain {name!r} ({where}) failed to load: {type(exc).__name__}: {text}") from exc
    if not isinstance(plugin, DomainPlugin):
        raise DomainNotAvailable(f"domain {name!r} ({where}) is a {type(plugin).__name__}, not a DomainPlugin instance")
    if plugin.name != name:
        raise DomainNotAvailable(f"domain {name!r} ({where}) names itself {plugin.name!r}; the entry point's name must be the plugin's")
    return plugin


def available_domains() -> list[str]:
    """Every declared domain's name (sorted), including any that fail to load."""
    return list(_declared())


def domain_entry(name: str) -> DomainEntry:
    """Where a declared domain comes from (its distribution and version, for provenance)."""
    if name not in _declared():
        raise DomainNotAvailable(_unknown(name))
    return _declared()[name][0]


def get_plugin(name: str):
    """The `DomainPlugin` of a declared domain, or a one-line `DomainNotAvailable`."""
    if name not in _declared():
        raise DomainNotAvailable(_unknown(name))
    if name in _problems:
        raise DomainNotAvailable(_problems[name])
    if name not in _loaded:
        try:
            _loaded[name] = _load(name)
        except DomainNotAvailable as exc:
            _problems[name] = str(exc)
            raise
    return _loaded[name]


def loadable_domains() -> dict[str, Any]:
    """name -> plugin for every domain that loads (the broken ones left out: `broken_domains`)."""
    plugins = {}
    for name in available_domains():
        try:
            plugins[name] = get_plugin(name)
        except DomainNotAvailable:
            pass
    return plugins


def broken_domains() -> dict[str, str]:
    """name -> the one-line problem of every declared domain that does not load."""
    loadable_domains()
    return {name: _problems[name] for name in available_domains() if name in _problems}


def _unknown(name: str) -> str:
    known = ", ".join(available_domains()) or "none (is ase-study installed? pip install -e .)"
    return f"unknown domain {name!r}; installed domains: {known}"
