"""Run torch on few threads while fitting tiny user models.

The models fitted between episodes are small enough that torch's thread pool costs more
than it saves; on a busy machine (a study server, parallel tests) it made each Adam
iteration tens of times slower (measured: 70 ms vs 1.3 ms on the lander fit).
"""

from __future__ import annotations

from contextlib import contextmanager

import torch


@contextmanager
def torch_threads(n: int | None = 1):
    """Within the block torch uses ``n`` intra-op threads; ``None`` leaves the setting alone."""
    if n is None:
        yield
        return
    before = torch.get_num_threads()
    torch.set_num_threads(n)
    try:
        yield
    finally:
        torch.set_num_threads(before)
