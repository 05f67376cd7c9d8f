"""`run_parallel`: results in task order and identical in this process and on Ray's local
workers (each task carries its own seed); a failing task is named in one line."""

from __future__ import annotations

import numpy as np
import pytest

from sessions.run.parallel import TaskFailed, run_parallel


def draw(task):
    """A seeded draw; task 13 raises (a task that fails on a worker)."""
    seed, size = task
    if seed == 13:
        raise ValueError(f"seed {seed} is unlucky")
    return np.random.default_rng(seed).normal(size=size).round(12).tolist()


TASKS = [(s, 1 + s % 3) for s in range(8)]
# a local Ray per test at a time on this machine, under pytest-xdist too (tests/conftest.py)
pytestmark = pytest.mark.xdist_group("ray")


@pytest.fixture
def ray_stopped():
    """No Ray before the test and none left after it."""
    import ray  # a dependency: missing, the test fails (it must not skip in CI)

    assert not ray.is_initialized()
    yield ray
    if ray.is_initialized():
        ray.shutdown()


def test_one_worker_is_a_loop_in_task_order():
    assert run_parallel(draw, TASKS, progress=False) == [draw(t) for t in TASKS]
    assert run_parallel(draw, [], progress=False) == []


def test_two_ray_workers_give_the_same_results(ray_stopped):
    ray = ray_stopped
    assert run_parallel(draw, TASKS, workers=2, progress=False) == [draw(t) for t in TASKS]
    assert not ray.is_initialized()  # started here, so shut down here


def test_a_ray_already_running_is_used_and_a_failing_task_is_named(ray_stopped):
    from sessions.run.parallel import start_local_ray

    ray = ray_stopped
    start_local_ray(2)
    assert run_parallel(draw, TASKS[:3], workers=2, progress=False) == [draw(t) for t in TASKS[:3]]
    with pytest.raises(TaskFailed) as info:
        run_parallel(draw, [(1, 1), (13, 2), (2, 1)], workers=2, desc="sweep", progress=False)
    msg = str(info.value)
    assert msg == "sweep: task 2 of 3 ((13, 2)) failed: ValueError: seed 13 is unlucky"
    assert isinstance(info.value.cause, ValueError) and info.value.index == 1
    assert ray.is_initialized()  # not ours to stop


def test_a_failing_task_in_process_is_named():
    with pytest.raises(TaskFailed, match=r"^task 14 of 14 \(\(13, 2\)\) failed: ValueError: seed 13 is unlucky$"):
        run_parallel(draw, [(s, 2) for s in range(14)], progress=False)


@pytest.mark.parametrize("workers", [0, -1, 1.5, True, "2"])
def test_bad_worker_counts_are_refused(workers):
    with pytest.raises(ValueError, match="workers: expected a whole number >= 1"):
        run_parallel(draw, TASKS, workers=workers)
