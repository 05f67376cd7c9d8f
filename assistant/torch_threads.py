"""Run torch and BLAS on few threads while fitting tiny user models or stepping batches.

The models fitted between episodes are small enough that a thread pool costs more than
it saves; on a busy machine (a study server, parallel tests) it made each Adam iteration
tens of times slower (measured: 70 ms vs 1.3 ms on the lander fit). numpy's OpenBLAS
does the same to the small matrix products of a batched filter or the gridnav fit: on a
loaded 2-core machine one likelihood of 120 episodes took 100 ms on OpenBLAS's threads
and 8 ms on one.
"""

from __future__ import annotations

from contextlib import contextmanager

import torch
from threadpoolctl import threadpool_limits


@contextmanager
def torch_threads(n: int | None = 1):
    """Within the block torch uses ``n`` intra-op threads and BLAS (numpy's, through
    threadpoolctl) at most ``n``; ``None`` leaves both alone."""
    if n is None:
        yield
        return
    before = torch.get_num_threads()
    torch.set_num_threads(n)
    try:
        with threadpool_limits(limits=n, user_api="blas"):
            yield
    finally:
        torch.set_num_threads(before)
