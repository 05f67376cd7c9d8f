"""The tiny world model for tests, from the versioned cache (`networks.load_or_train`).

The first test session on a machine trains it (716 s on a heavily shared 2-core machine) and
caches it in the user cache folder (`domains.cache`) keyed by weights version and config, as
``ase-study train carracing --preset tiny`` would; later sessions load it in a second.
Tests pass `tiny_weights()` as a protocol's ``weights`` option.
"""

from __future__ import annotations

from functools import lru_cache

from domains.carracing.networks import TrainConfig, WorldModel, load_or_train


@lru_cache(maxsize=1)
def tiny_world_model() -> WorldModel:
    return load_or_train(TrainConfig.preset("tiny"), show_bar=False)


def tiny_weights() -> str:
    """The tiny world model's weights file in the versioned cache."""
    return str(tiny_world_model().path)
