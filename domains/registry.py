"""The one place domains are found by name.

The rest of the code asks ``get_domain(name)`` and never imports a domain package
directly; packages load lazily, so naming one domain never pays for another's imports
(torch models, Box2D). Names listed without a module are known to protocols but not built.
"""

from __future__ import annotations

import importlib

# name -> module that defines DOMAIN (None: planned, not built yet)
KNOWN_DOMAINS: dict[str, str | None] = {
    "gridnav": "domains.gridnav",
    "mnist": "domains.mnist",
    "lander": "domains.lander",
    "carracing": None,
    "indoor": None,
}


class DomainNotAvailable(LookupError):
    """A domain name that is unknown, or known but not built yet."""


def available_domains() -> list[str]:
    """Domains that are built and can run."""
    return [name for name, module in KNOWN_DOMAINS.items() if module is not None]


def get_domain(name: str):
    """The ``DOMAIN`` object of a built domain, or a clear `DomainNotAvailable`."""
    if name not in KNOWN_DOMAINS:
        raise DomainNotAvailable(f"unknown domain {name!r}; known domains: {', '.join(KNOWN_DOMAINS)}")
    module = KNOWN_DOMAINS[name]
    if module is None:
        raise DomainNotAvailable(
            f"domain {name!r} is not built yet; available domains: {', '.join(available_domains())}"
        )
    return importlib.import_module(module).DOMAIN
