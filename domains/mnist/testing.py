"""Tiny trained models for tests: trained once per process (a few seconds), never cached on disk.

Tests import `tiny_models()` instead of the full weights so that the suite neither depends
on what is in ``.cache/`` nor spends a minute training.
"""

from __future__ import annotations

from functools import lru_cache

from domains.mnist.models import MNISTModels, TrainConfig, train_models


@lru_cache(maxsize=2)
def tiny_models(seed: int = 0) -> MNISTModels:
    return train_models(config=TrainConfig.tiny(seed=seed), show_bar=False)
