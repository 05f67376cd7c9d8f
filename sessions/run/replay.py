"""Replay: re-run stored episodes headless with their logged actions and check that every
shown observation is reproduced exactly (same seeds, same user-model version)."""

from __future__ import annotations

import json
from dataclasses import dataclass, field

from assistant.loop import run_episode
from domains.registry import get_plugin
from sessions.run.runner import UserModels, episode_assistant
from sessions.store import Reader
from sessions.store.provenance import collect, differences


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


def replay_episode(store: Reader, plugin, user_models: UserModels, episode: dict) -> ReplayResult:
    stored = store.steps(episode["id"])
    pid = store.query("SELECT pid FROM participants WHERE id = ?", (episode["participant_id"],))[0]["pid"]
    result = ReplayResult(episode["id"], pid, len(stored))
    replayed: list = []
    env = None
    try:
        options = plugin.stored_options(json.loads(episode["options"]))
        assistant = episode_assistant(
            plugin, user_models, episode["condition"], episode["assistant_seed"], episode["model_version_id"], options
        )
        env = plugin.make_env(options)
        run_episode(
            env,
            assistant,
            LoggedActions([json.loads(s["action"]) for s in stored]),
            seed=episode["env_seed"],
            options=plugin.reset_options(options, bool(episode["practice"])),
            on_step=lambda step: replayed.append(step.shown),
        )
    except _ActionsExhausted:
        pass  # an aborted episode: compare the steps that were logged
    except Exception as exc:  # noqa: BLE001 - report, don't crash the whole replay
        result.error = f"{type(exc).__name__}: {exc}"
    finally:
        if env is not None:
            env.close()
    for s, got in zip(stored, replayed):
        if not plugin.codec.same(json.loads(s["shown"]), got):
            result.mismatches.append(s["t"])
    if len(replayed) < len(stored) and result.error is None:
        result.error = f"replay ended after {len(replayed)} of {len(stored)} steps"
    return result


def replay(store: Reader, pid: str | None = None, schedule_index: int | None = None) -> list[ReplayResult]:
    results = []
    for study in store.query("SELECT * FROM studies ORDER BY id"):
        plugin = get_plugin(study["domain"])
        user_models = UserModels(plugin, store)
        for p in store.participants(study["id"]):
            if pid is not None and p["pid"] != pid:
                continue
            for ep in store.episodes(p["id"]):
                if schedule_index is not None and ep["schedule_index"] != schedule_index:
                    continue
                results.append(replay_episode(store, plugin, user_models, ep))
    return results


def version_notes(store: Reader) -> list[str]:
    """One line per version (`sessions.store.provenance.COMPARED`) that differs between this process
    and the runs that recorded each study: a replay that mismatches may owe it to them."""
    notes = []
    for study in store.query("SELECT id, name, domain FROM studies ORDER BY id"):
        recorded = [r["provenance"] for r in store.runs(study["id"])]
        if recorded:
            notes += [
                f"note: study {study['name']!r}: {line} (replayed anyway)" for line in differences(recorded, collect(study["domain"]))
            ]
    return notes
