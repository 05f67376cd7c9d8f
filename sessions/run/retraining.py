"""Retraining the user model between episodes, off the participant's critical path.

Fits run on one background worker per study. The data are the finished, non-practice
episodes of the blocks a protocol names, from this participant alone or pooled with
every participant who came before (``pool: study``). Each fit becomes a stored model
version with the ids of the episodes it was trained on; an episode of a learning
condition uses the newest finished version, and the store records which.
"""

from __future__ import annotations

import json
import threading
import time
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor

import numpy as np

from domains.base import Demo


class Retrainer:
    def __init__(self, study):
        self.study = study
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="retrain")
        self._pending: dict[tuple, Future] = {}
        self._lock = threading.Lock()
        self.listeners: list[Callable[[dict], None]] = []

    def _notify(self, **event) -> None:
        for fn in list(self.listeners):
            fn(event)

    def training_episodes(self, participant_row: dict, item, spec) -> list[dict]:
        """The finished, non-practice episodes ``spec`` names (episode rows, no steps)."""
        store = self.study.store
        blocks = set(spec.data_blocks) | ({item.block} if spec.include_block else set())
        # pooled: every participant of the same kind who came before (a real participant's
        # model never learns from dry-run participants, nor the reverse)
        people = [
            p
            for p in store.read.participants(self.study.study_id)
            if p["id"] == participant_row["id"]
            or (spec.pool == "study" and p["simulated"] == participant_row["simulated"] and p["idx"] < participant_row["idx"])
        ]
        return [
            ep for p in people for ep in store.read.episodes(p["id"], status="finished") if not ep["practice"] and ep["block"] in blocks
        ]

    def demos(self, episodes: list[dict]) -> list[Demo]:
        """What the user-model fit trains on: shown observations (decoded by the domain's
        codec), actions and the stated task."""
        decode = self.study.plugin.codec.decode
        out = []
        for ep in episodes:
            steps = self.study.store.read.steps(ep["id"])
            out.append(
                Demo(
                    [decode(json.loads(s["shown"])) for s in steps], [json.loads(s["action"]) for s in steps], json.loads(ep["answer_task"])
                )
            )
        return out

    def submit(self, participant_row: dict, item, spec) -> Future:
        """Start a fit on the data ``spec`` names (or return the one running/done on the same data)."""
        episodes = self.training_episodes(participant_row, item, spec)
        ids = [int(ep["id"]) for ep in episodes]
        key = (participant_row["id"], tuple(ids))
        with self._lock:
            pending = self._pending.get(key)
            if pending is not None and not (pending.done() and pending.exception() is not None):
                return pending  # running, or done: a failed fit is not cached, it is tried again
            latest = self.study.store.read.latest_model(self.study.study_id, participant_row["id"])
            if latest is not None and json.loads(latest["trained_on"]) == ids:
                done: Future = Future()
                done.set_result(latest["id"])
                return done
            future = self._pool.submit(self._fit, participant_row, episodes, self.study.options(item.options))
            self._pending[key] = future
            return future

    def ensure(self, participant_row: dict, item, spec, wait: bool = True, tries: int = 3) -> float:
        """Make sure a model trained on ``spec``'s data exists (waiting for it when ``wait``;
        a failed fit is tried again, ``tries`` times in all). Returns the seconds waited."""
        t0 = time.perf_counter()
        for attempt in range(tries):
            future = self.submit(participant_row, item, spec)
            if not wait:
                break
            try:
                future.result()
                break
            except Exception:
                if attempt == tries - 1:
                    raise
        return time.perf_counter() - t0

    def _fit(self, participant_row: dict, episodes: list[dict], options) -> int:
        """On the worker thread: load the steps (off the participant's path), fit, store a version."""
        study = self.study
        started = time.time()
        ids = [int(ep["id"]) for ep in episodes]
        pid = participant_row["pid"]
        self._notify(state="started", pid=pid, episodes=len(ids))
        seed = int(np.random.SeedSequence([study.protocol.seed, participant_row["idx"], len(ids)]).generate_state(1)[0])

        def progress(fraction: float, stage: str) -> None:
            self._notify(state="progress", pid=pid, fraction=float(fraction), stage=stage)

        # one fit per participant and data at a time across every server on this database;
        # one that finished meanwhile elsewhere is used, not fitted again
        with study.store.exclusive(study.study_id, int(participant_row["id"])):
            latest = study.store.read.latest_model(study.study_id, participant_row["id"])
            if latest is not None and json.loads(latest["trained_on"]) == ids:
                return int(latest["id"])
            try:
                version = study.plugin.user_model.fit(self.demos(episodes), options, seed, progress)
            except Exception as exc:
                self._notify(state="failed", pid=pid, error=f"{type(exc).__name__}: {exc}")
                raise
            version_id = study.store.add_model_version(study.study_id, participant_row["id"], version, ids, started)
        self._notify(state="finished", pid=pid, version=version_id, params=version.params, seconds=time.time() - started)
        return version_id

    def wait_idle(self) -> None:
        with self._lock:
            futures = list(self._pending.values())
        for f in futures:
            f.result()

    def shutdown(self, wait: bool = True) -> None:
        """Stop the fits: ``wait`` for the queued and running ones, or (a server stopping)
        drop the queued ones and leave a running one to finish on its own; a fit not done
        is done again when its participant next needs it."""
        self._pool.shutdown(wait=wait, cancel_futures=not wait)
