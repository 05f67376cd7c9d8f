"""The protocol's simulated user as a participant of the step loop.

Apart from `sessions.run.simulate` (which runs participants one by one or batched) so that
`sessions.run.batch` can build them without importing the module that calls it.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from domains.base import DomainOptions
from sessions.run.runner import Study


class SimulatedParticipant:
    """The protocol's simulated user, re-created for each episode from that episode's
    options and user seed (so every episode can be reproduced alone), with seeded
    questionnaire answers."""

    def __init__(self, study: Study, index: int, pace: float = 0.0):
        self.study = study
        self.pace = pace
        self.inner: Any = None  # the domain's simulated user of this episode
        self._options: DomainOptions | None = None
        spec = study.protocol.simulated_user
        name = spec.name or study.plugin.default_user
        users = study.plugin.simulated_users()
        if name not in users:
            raise ValueError(f"domain {study.plugin.name!r} has no simulated user {name!r}; expected one of {', '.join(users) or '(none)'}")
        self.user = users[name]
        self.user_options = self.user.Options.model_validate(spec.user_options(study.protocol.seed, index))  # vary: drawn
        self._likert = np.random.default_rng([study.protocol.seed, index, 7])

    def begin_episode(self, context) -> None:
        self._options = context.options

    def seed_episode(self, seeds: dict) -> None:
        assert self._options is not None, "begin_episode comes first"
        self.inner = self.user.make(self._options, self.user_options, np.random.default_rng(seeds["user"]))

    def __getattr__(self, name):  # e.g. internal_measures, which the step loop reads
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
