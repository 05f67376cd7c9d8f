"""The one place domains are found by name.

The rest of the code asks ``get_plugin(name)`` and never imports a domain package
directly. Each built domain's ``plugin.py`` is light (heavy modules load inside its
methods), so naming one domain never pays for another's torch models or Box2D. Names
listed without a module are known to protocols but not built yet.
"""

from __future__ import annotations

import importlib

# name -> module that defines PLUGIN (None: planned, not built yet)
KNOWN_DOMAINS: dict[str, str | None] = {
    "gridnav": "domains.gridnav.plugin",
    "mnist": "domains.mnist.plugin",
    "lander": "domains.lander.plugin",
    "carracing": "domains.carracing.plugin",
    "indoor": "domains.indoor.plugin",
}


class DomainNotAvailable(LookupError):
    """A domain name that is unknown, or known but not built yet."""


def available_domains() -> list[str]:
    """Domains that are built and can run."""
    return [name for name, module in KNOWN_DOMAINS.items() if module is not None]


def get_plugin(name: str):
    """The `DomainPlugin` of a built domain, or a clear `DomainNotAvailable`."""
    if name not in KNOWN_DOMAINS:
        raise DomainNotAvailable(f"unknown domain {name!r}; known domains: {', '.join(KNOWN_DOMAINS)}")
    module = KNOWN_DOMAINS[name]
    if module is None:
        raise DomainNotAvailable(
            f"domain {name!r} is not built yet; available domains: {', '.join(available_domains())}"
        )
    return importlib.import_module(module).PLUGIN
