"""The tiny world model for tests, trained once per machine and kept in the user cache folder.

`domains.cache.load_or_build` keys the file by the tiny preset, the library versions and the
source of the code that trains it (this package, the `assistant` modules it uses), so a change
to any of them trains it again, and the pytest-xdist workers train it once between them (a file
lock); later sessions load it in a second. Tests pass `tiny_weights()` as a protocol's
``weights`` option.
"""

from __future__ import annotations

from dataclasses import asdict
from functools import lru_cache
from pathlib import Path

import gymnasium
import numpy as np
import torch

from domains.cache import cache_dir, load_or_build, source_key
from domains.carracing.networks import WEIGHTS_VERSION, TrainConfig, WorldModel, load_weights, save, train_world_model

_ROOT = Path(__file__).resolve().parents[2]
# the code a rollout, a training step or a saved file goes through
SOURCES = (
    Path(__file__).parent,
    _ROOT / "assistant" / "divergence.py",
    _ROOT / "assistant" / "latent.py",
    _ROOT / "assistant" / "torch_threads.py",
)


def tiny_path() -> Path:
    config = TrainConfig.preset("tiny")
    key = source_key(asdict(config), WEIGHTS_VERSION, torch.__version__, np.__version__, gymnasium.__version__, sources=SOURCES)
    return cache_dir("carracing", "tests") / f"tiny-{key}.pt"


@lru_cache(maxsize=1)
def tiny_world_model() -> WorldModel:
    config = TrainConfig.preset("tiny")
    return load_or_build(tiny_path(), load_weights, lambda: train_world_model(config, show_bar=False), save)


def tiny_weights() -> str:
    """The tiny world model's weights file in the cache."""
    return str(tiny_world_model().path)
