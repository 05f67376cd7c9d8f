"""Tiny trained networks for tests, trained once per machine and kept in the user cache folder.

Tests use `tiny_models()` (or a weights file of them, `tiny_weights`, for protocols'
``weights`` option) instead of the full weights, so that the suite neither depends on the
full weights nor spends a minute training. ``micro`` ones are smaller still, for plumbing that
needs no accuracy. `domains.cache.load_or_build` keys each file by its config, the digits,
the library versions and the source of the code that trains it (this package, the `assistant`
modules it uses): a change to any of them trains it again; the pytest-xdist workers train
each once between them (a file lock).
"""

from __future__ import annotations

from dataclasses import asdict
from functools import lru_cache
from pathlib import Path

import numpy as np
import torch

from domains.cache import cache_dir, load_or_build, source_key
from domains.mnist.data import load_digits
from domains.mnist.networks import WEIGHTS_VERSION, MNISTModels, TrainConfig, load_weights, save, train_models

MICRO = TrainConfig(encoder_iterations=150, classifier_iterations=60, user_iterations=40)
_ROOT = Path(__file__).resolve().parents[2]
SOURCES = (Path(__file__).parent, _ROOT / "assistant" / "latent.py", _ROOT / "assistant" / "torch_threads.py")


def tiny_models(seed: int = 0) -> MNISTModels:
    return _tiny(int(seed))


def cached_path(name: str, config: TrainConfig) -> Path:
    """Where the networks of ``config`` (trained on the default digits) are kept."""
    digits = load_digits()
    key = source_key(asdict(config), digits.fingerprint, WEIGHTS_VERSION, torch.__version__, np.__version__, sources=SOURCES)
    return cache_dir("mnist", "tests") / f"{name}-{key}.pt"


def _cached(name: str, config: TrainConfig) -> MNISTModels:
    return load_or_build(cached_path(name, config), load_weights, lambda: train_models(config=config, show_bar=False), save)


@lru_cache(maxsize=2)
def _tiny(seed: int) -> MNISTModels:
    return _cached(f"tiny-{seed}", TrainConfig.tiny(seed=seed))


@lru_cache(maxsize=1)
def micro_models() -> MNISTModels:
    return _cached("micro", MICRO)


def tiny_weights(directory: str | Path, seed: int = 0, micro: bool = False) -> str:
    """A weights file of the tiny (or micro) networks under ``directory``, for a protocol's ``weights``."""
    path = Path(directory) / ("micro.pt" if micro else f"tiny-{seed}.pt")
    if not path.is_file():
        save(micro_models() if micro else tiny_models(seed), path)
    return str(path)
