"""Independent tasks run in this process or on Ray workers: power analyses and sweeps.

``run_parallel(fn, tasks, *, workers=1, ray_address=None, desc="", progress=None)``
returns ``[fn(t) for t in tasks]``, in task order, with a tqdm progress bar:

- ``workers == 1`` and no ``ray_address``: a plain loop in this process (no Ray at all);
- ``workers > 1``: a local Ray of ``workers`` CPUs, started here (no dashboard, a small
  object store) and shut down when done; a Ray already initialised in this process (a
  notebook, a test) is used as it is and left running;
- ``ray_address`` (``ray://HOST:10001``, ``HOST:6379`` or ``auto``): tasks run on that
  existing cluster, one CPU each; ``workers`` is then ignored.

``fn`` and the tasks must pickle (a module-level function, plain data). Results are the
same for any ``workers`` because nothing may depend on where or when a task runs: every
task carries its own seed (derive it from the sweep's seed and the task's coordinates,
e.g. ``numpy.random.SeedSequence([seed, size, study])``), and results are put back in
task order. ``progress``: False hides the bar; None or True show it (a bar on a terminal,
a line every few seconds elsewhere: `assistant.progress`).

A task that raises stops the run: the other tasks are cancelled and `TaskFailed` says in
one line which task (index and the task itself) failed and why; ``cause`` holds the
task's own exception.
"""

from __future__ import annotations

import logging
import os
import sys
from collections.abc import Callable, Iterable, Sequence
from typing import Any

from assistant.progress import progress_bar
from sessions.extras import require_ray

RAY_OBJECT_STORE_BYTES = 128 << 20  # results are small (a few numbers per task)


class TaskFailed(RuntimeError):
    """A task of `run_parallel` raised: ``index``, ``task`` and the task's ``cause``."""

    def __init__(self, index: int, total: int, task: Any, cause: BaseException, desc: str = ""):
        self.index, self.task, self.cause = index, task, cause
        what = " ".join(str(cause).split()) or type(cause).__name__
        where = f"{desc}: " if desc else ""
        super().__init__(f"{where}task {index + 1} of {total} ({_short(task)}) failed: {type(cause).__name__}: {what}")


def _short(task: Any, limit: int = 120) -> str:
    text = " ".join(repr(task).split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


def run_parallel(
    fn: Callable[[Any], Any],
    tasks: Iterable[Any],
    *,
    workers: int = 1,
    ray_address: str | None = None,
    desc: str = "",
    progress: bool | None = None,
) -> list:
    """``[fn(t) for t in tasks]`` in task order, in this process or on Ray (see the module doc)."""
    tasks = list(tasks)
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers: expected a whole number >= 1, got {workers!r}")
    require_ray(workers, ray_address)
    if workers == 1 and ray_address is None:
        out = []
        for i, task in enumerate(progress_bar(tasks, desc=desc or None, show=progress)):
            try:
                out.append(fn(task))
            except Exception as exc:
                raise TaskFailed(i, len(tasks), task, exc, desc) from exc
        return out
    return _run_ray(fn, tasks, workers, ray_address, desc, progress)


def start_local_ray(workers: int) -> None:
    """Initialise a local Ray of ``workers`` CPUs as `run_parallel` does (no dashboard, a
    small object store; workers import what this process can: a test module, a script's
    folder). For a caller that runs several sweeps on one Ray; ``ray.shutdown()`` ends it."""
    import ray

    path = os.pathsep.join(p for p in sys.path if p)
    ray.init(
        num_cpus=workers,
        include_dashboard=False,
        object_store_memory=RAY_OBJECT_STORE_BYTES,
        logging_level=logging.ERROR,
        log_to_driver=False,
        runtime_env={"env_vars": {"PYTHONPATH": path}},
    )


def check_reachable(address: str, timeout_s: float = 5.0) -> None:
    """A ValueError in one line when a cluster address is malformed or nothing answers
    there (Ray itself retries an unreachable address for minutes); ``auto`` is Ray's to find."""
    import socket

    if address == "auto":
        return
    hostport = address.removeprefix("ray://")
    host, _, port = hostport.rpartition(":")
    if not host or not port.isdigit() or not 0 < int(port) < 65536 or "/" in hostport:
        raise ValueError(f"ray address {address!r}: expected HOST:PORT, ray://HOST:PORT or auto")
    try:
        socket.create_connection((host.strip("[]"), int(port)), timeout=timeout_s).close()
    except OSError as exc:
        raise ValueError(
            f"ray address {address!r}: nothing answers at {host}:{port} ({exc.strerror or exc}); "
            "expected a running Ray cluster (ray start --head)"
        ) from None


def _run_ray(fn, tasks: Sequence, workers: int, address: str | None, desc: str, progress: bool | None) -> list:
    import ray

    started = not ray.is_initialized()
    if started:
        if address is not None:
            check_reachable(address)
            ray.init(address=address, logging_level=logging.ERROR, log_to_driver=False)
        else:
            start_local_ray(workers)
    try:
        call = ray.remote(num_cpus=1, max_retries=0)(_call)
        fn_ref = ray.put(fn)
        refs = [call.remote(fn_ref, t) for t in tasks]
        index = {ref: i for i, ref in enumerate(refs)}
        results: list = [None] * len(tasks)
        pending = list(refs)
        with progress_bar(total=len(tasks), desc=desc or None, show=progress) as bar:
            while pending:
                done, pending = ray.wait(pending, num_returns=1)
                for ref in done:
                    i = index[ref]
                    try:
                        results[i] = ray.get(ref)
                    except ray.exceptions.RayError as exc:  # the task raised, or its worker died
                        for other in pending:
                            ray.cancel(other, force=True)
                        cause = getattr(exc, "cause", None) if isinstance(exc, ray.exceptions.RayTaskError) else None
                        raise TaskFailed(i, len(tasks), tasks[i], cause or _first_line(exc), desc) from None
                    bar.update()
        return results
    finally:
        if started:
            ray.shutdown()


def _first_line(exc: BaseException) -> BaseException:
    """A Ray system error with its message cut to the first line (it carries a traceback)."""
    lines = str(exc).strip().splitlines()
    if not lines:
        return exc
    try:
        return type(exc)(lines[0])
    except Exception:
        return RuntimeError(lines[0])


def _call(fn, task):
    return fn(task)
