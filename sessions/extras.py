"""Optional parts of ase-study (pyproject's extras) and the one-line refusal when one is missing.

Most studies need neither PostgreSQL nor Ray, so ``psycopg`` and ``ray`` are extras
(``pip install 'ase-study[postgres]'``, ``'ase-study[ray]'``). A command that needs one
says which, naming the flag that asked for it, instead of failing on an import deep inside.
"""

from __future__ import annotations

import importlib


class MissingExtra(ValueError):
    """A flag needs an extra that is not installed (one line: which flag, which extra)."""


def require(module: str, extra: str, what: str):
    """``module`` imported, or `MissingExtra`: "WHAT needs the EXTRA extra: pip install 'ase-study[EXTRA]'"."""
    try:
        return importlib.import_module(module)
    except ImportError:
        raise MissingExtra(f"{what} needs the {extra} extra: pip install 'ase-study[{extra}]'") from None


def require_ray(workers: int = 1, ray_address: str | None = None) -> None:
    """Ray, when ``--workers`` above 1 or ``--ray-address`` asks for it (nothing otherwise)."""
    if ray_address is not None:
        require("ray", "ray", f"--ray-address {ray_address}")
    elif workers > 1:
        require("ray", "ray", f"--workers {workers}")
