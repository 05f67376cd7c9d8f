"""Dry runs: a whole protocol with simulated users, through the real runner and store."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from tqdm import tqdm

from sessions.protocol import load_protocol
from sessions.runner import SessionRunner, Study
from sessions.store import Store


class SimulatedParticipant:
    """The domain's simulated user, re-created for each episode from that episode's user
    seed (so every episode can be reproduced alone), with seeded questionnaire answers."""

    def __init__(self, study: Study, index: int, pace: float = 0.0):
        self.study = study
        self.pace = pace
        self.inner = None
        self._likert = np.random.default_rng([study.protocol.seed, index, 7])

    def seed_episode(self, seeds: dict) -> None:
        self.inner = self.study.domain.study.make_participant(np.random.default_rng(seeds["user"]), self.study.protocol.simulated_user)

    def __getattr__(self, name):  # e.g. log_belief, which measures read
        inner = self.__dict__.get("inner")
        if inner is None:
            raise AttributeError(name)
        return getattr(inner, name)

    def reset(self, task) -> None:
        self.inner.reset(task)

    def act(self, shown):
        if self.pace:
            time.sleep(self.pace)
        return self.inner.act(shown)

    def answer_task(self, question):
        return self.inner.answer_task(question)

    def answer_questionnaire(self, title, items, scale=7) -> list[int]:
        return [int(v) for v in self._likert.integers(1, scale + 1, size=len(items))]


def simulate_study(protocol_path: str | Path, participants: int, db: str | Path, progress: bool | None = None,
                   pace: float = 0.0) -> dict:
    """Run (or resume) ``participants`` simulated participants ``sim-000``, ``sim-001``, ...

    Participants already finished in the store are skipped; an unfinished one resumes at
    its first unfinished episode. ``pace`` seconds per simulated step slow a dry run down
    to watch it live. Returns counts for a summary line.
    """
    path = Path(protocol_path)
    protocol = load_protocol(path)
    store = Store(db)
    try:
        study = Study(protocol, store, path.read_text(encoding="utf-8"))
        ran = resumed = skipped = 0
        for k in tqdm(range(participants), desc=f"{protocol.name} participants", disable=None if progress is None else not progress):
            pid = f"sim-{k:03d}"
            existing = store.participant(study.study_id, pid)
            if existing and existing["status"] == "finished":
                skipped += 1
                continue
            runner = SessionRunner(study, pid, SimulatedParticipant(study, existing["idx"] if existing else k, pace),
                                   wait_for_retraining=True)
            resumed += bool(existing)
            runner.run()
            ran += 1
        study.retrainer.wait_idle()
        study.retrainer.shutdown()
        episodes = store.query("SELECT status, COUNT(*) AS n FROM episodes GROUP BY status")
        return {"ran": ran, "resumed": resumed, "skipped": skipped, "episodes": {r["status"]: r["n"] for r in episodes}}
    finally:
        store.close()
