"""Task domains: each a gymnasium environment plus what a study needs about it (`domains.base`).

Domains are found through the entry-point group ``ase_study.domains`` (`domains.registry`).
Importing this package registers each loadable domain's gymnasium id (``ase/GridNav-v0``,
...) from its plugin's ``env_id`` and ``env_entry_point``; the environments themselves load
lazily through those entry points.
"""

import gymnasium

from domains.registry import DomainNotAvailable, available_domains, get_plugin, loadable_domains


def register_envs() -> None:
    """Register every loadable domain's env id with gymnasium (idempotent)."""
    for plugin in loadable_domains().values():
        if plugin.env_entry_point and plugin.env_id not in gymnasium.registry:
            gymnasium.register(id=plugin.env_id, entry_point=plugin.env_entry_point)


register_envs()

__all__ = ["get_plugin", "available_domains", "DomainNotAvailable", "register_envs"]
