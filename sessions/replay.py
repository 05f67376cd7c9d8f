"""Replay: re-run stored episodes headless with their logged actions and check that every
shown observation is reproduced exactly (same seeds, same user-model version)."""

from __future__ import annotations

import json
from dataclasses import dataclass, field

from assistant.loop import run_episode
from domains.registry import get_domain
from sessions.runner import episode_assistant
from sessions.store import Store, dumps


class _ActionsExhausted(Exception):
    pass


class LoggedActions:
    """A participant that repeats the actions of a stored episode."""

    def __init__(self, actions: list):
        self.actions = actions
        self.t = 0

    def reset(self, task) -> None:
        self.t = 0

    def act(self, shown):
        if self.t >= len(self.actions):
            raise _ActionsExhausted
        a = self.actions[self.t]
        self.t += 1
        return a

    def answer_task(self, question):
        return None


@dataclass
class ReplayResult:
    episode_id: int
    pid: str
    steps: int
    mismatches: list[int] = field(default_factory=list)  # steps whose shown observation differs
    error: str | None = None

    @property
    def ok(self) -> bool:
        return not self.mismatches and self.error is None


def replay_episode(store: Store, episode: dict, domain) -> ReplayResult:
    stored = store.steps(episode["id"])
    pid = store.query("SELECT pid FROM participants WHERE id = ?", (episode["participant_id"],))[0]["pid"]
    result = ReplayResult(episode["id"], pid, len(stored))
    options = json.loads(episode["options"])
    model = store.model_version(episode["model_version_id"]) if episode["model_version_id"] else None
    assistant = episode_assistant(domain, episode["condition"], episode["assistant_seed"], model, options)
    replayed: list[str] = []
    env = domain.make_env()
    try:
        run_episode(env, assistant, LoggedActions([json.loads(s["action"]) for s in stored]), seed=episode["env_seed"],
                    options=dict(options), on_step=lambda step: replayed.append(dumps(step.shown)))
    except _ActionsExhausted:
        pass  # an aborted episode: compare the steps that were logged
    except Exception as exc:  # noqa: BLE001 - report, don't crash the whole replay
        result.error = f"{type(exc).__name__}: {exc}"
    finally:
        env.close()
    for s, got in zip(stored, replayed):
        if s["shown"] != got:
            result.mismatches.append(s["t"])
    if len(replayed) < len(stored) and result.error is None:
        result.error = f"replay ended after {len(replayed)} of {len(stored)} steps"
    return result


def replay(store: Store, pid: str | None = None, schedule_index: int | None = None) -> list[ReplayResult]:
    results = []
    for study in store.query("SELECT * FROM studies ORDER BY id"):
        domain = get_domain(study["domain"])
        for p in store.participants(study["id"]):
            if pid is not None and p["pid"] != pid:
                continue
            for ep in store.episodes(p["id"]):
                if schedule_index is not None and ep["schedule_index"] != schedule_index:
                    continue
                results.append(replay_episode(store, ep, domain))
    return results
