"""Task domains: each a gymnasium environment plus what a study needs about it (`domains.base`).

Importing this package registers the gymnasium ids (``ase/GridNav-v0``, ...); the
environments themselves load lazily through their entry points.
"""

import gymnasium

from domains.registry import DomainNotAvailable, available_domains, get_plugin

_GYM_IDS = {
    "ase/GridNav-v0": "domains.gridnav.env:GridNavEnv",
    "ase/MNISTBandwidth-v0": "domains.mnist.env:MNISTBandwidthEnv",
    "ase/TiltLander-v0": "domains.lander.env:TiltLanderEnv",
    "ase/IndoorNav-v0": "domains.indoor.env:IndoorNavEnv",
    "ase/CarRacingDelay-v0": "domains.carracing.env:make_delay_env",
}

for _env_id, _entry in _GYM_IDS.items():
    if _env_id not in gymnasium.registry:
        gymnasium.register(id=_env_id, entry_point=_entry)

__all__ = ["get_plugin", "available_domains", "DomainNotAvailable"]
