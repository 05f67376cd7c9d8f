"""Tiny trained networks for tests: trained once per process (seconds), never cached on disk.

Tests use `tiny_models()` (or a weights file of them, `tiny_weights`, for protocols'
``weights`` option) instead of the full weights, so that the suite neither depends on
what is in the cache folder nor spends a minute training. ``micro`` ones are smaller still, for
plumbing that needs no accuracy.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from domains.mnist.networks import MNISTModels, TrainConfig, save, train_models

MICRO = TrainConfig(encoder_iterations=150, classifier_iterations=60, user_iterations=40)


def tiny_models(seed: int = 0) -> MNISTModels:
    return _tiny(int(seed))


@lru_cache(maxsize=2)
def _tiny(seed: int) -> MNISTModels:
    return train_models(config=TrainConfig.tiny(seed=seed), show_bar=False)


@lru_cache(maxsize=1)
def micro_models() -> MNISTModels:
    return train_models(config=MICRO, show_bar=False)


def tiny_weights(directory: str | Path, seed: int = 0, micro: bool = False) -> str:
    """A weights file of the tiny (or micro) networks under ``directory``, for a protocol's ``weights``."""
    path = Path(directory) / ("micro.pt" if micro else f"tiny-{seed}.pt")
    if not path.is_file():
        save(micro_models() if micro else tiny_models(seed), path)
    return str(path)
