"""What every domain tells the rest of the platform about itself."""

from __future__ import annotations

import argparse
from dataclasses import dataclass, field
from typing import Any, Callable


@dataclass(frozen=True)
class Controls:
    """How a participant drives the task: key -> action, turn-based or real-time at ``rate_hz``."""

    keys: dict[str, Any]
    legend: dict[str, str]
    realtime: bool = False
    rate_hz: float | None = None
    idle_action: Any = None  # real-time: the action when no key is held


@dataclass(frozen=True)
class Domain:
    """A domain's entry in the registry.

    ``add_simulate_arguments`` / ``simulate`` / ``format_simulation`` back
    ``ase-study simulate <name>``: the domain's simulated-user experiment.
    """

    name: str
    env_id: str
    description: str
    conditions: tuple[str, ...]
    controls: Controls
    make_env: Callable[..., Any]
    add_simulate_arguments: Callable[[argparse.ArgumentParser], None]
    simulate: Callable[[argparse.Namespace], dict]
    format_simulation: Callable[[dict], str]
    extras: dict = field(default_factory=dict)
