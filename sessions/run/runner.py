"""Runs one participant's schedule through the one shared step loop, keeping every step safe.

The same `SessionRunner` serves a person in a browser, a simulated user in a dry run and
(through `sessions.run.replay`) a replay of logged actions. Participants may offer optional
session hooks, used when present:

- ``show_instructions(text)``, ``show_progress(done, total)``, ``show_closing(text)``
- ``answer_questionnaire(title, items, scale)`` -> list of ints in 1..scale
- ``begin_episode(context)`` with an `EpisodeContext` (the screen to draw, controls, ...)
- ``step_timing()`` -> {"frame_sent", "action_at", "lag_steps"} for the step just taken
"""

from __future__ import annotations

import dataclasses
import threading
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from assistant.loop import Episode, RealTimeClock, Step, VirtualClock, run_episode
from domains.base import AssistantContext, DomainOptions, DomainPlugin
from domains.registry import get_plugin
from sessions.protocol import Protocol
from sessions.protocol.schedule import EpisodeItem, QuestionnaireItem, build_schedule, episode_seeds
from sessions.run.retraining import Retrainer
from sessions.store import ParticipantIdInUse, Reader, Store
from sessions.store.provenance import collect as collect_provenance


class SessionAborted(RuntimeError):
    """The experimenter aborted this participant."""


@dataclass
class EpisodeContext:
    item: EpisodeItem
    number: int  # 1-based among all episodes of the schedule
    total: int
    screen: Any
    controls: Any
    max_steps: int | None = None
    options: Any = None  # the episode's validated domain options


@dataclass
class SessionControl:
    """Experimenter's handle on a running session: pause, resume, abort (thread-safe)."""

    _running: threading.Event = field(default_factory=threading.Event)
    aborted: bool = False

    def __post_init__(self):
        self._running.set()

    def pause(self) -> None:
        self._running.clear()

    def resume(self) -> None:
        self._running.set()

    def abort(self) -> None:
        self.aborted = True
        self._running.set()

    @property
    def paused(self) -> bool:
        return not self._running.is_set()

    def checkpoint(self) -> None:
        """Block while paused; raise if aborted."""
        self._running.wait()
        if self.aborted:
            raise SessionAborted("the experimenter aborted this session")


class _PausableClock:
    def __init__(self, inner, control: SessionControl):
        self.inner, self.control = inner, control

    def tick(self) -> None:
        self.control.checkpoint()
        self.inner.tick()


class Study:
    """A protocol bound to a store and its (built) domain plugin."""

    def __init__(self, protocol: Protocol, store: Store, protocol_text: str | None = None):
        self.protocol = protocol
        self.store = store
        self.plugin: DomainPlugin = get_plugin(protocol.domain)
        self.study_id = store.ensure_study(protocol.name, protocol.domain, protocol.seed, protocol_text or protocol.model_dump_json())
        store.record_run(self.study_id, collect_provenance(protocol.domain))
        self.retrainer = Retrainer(self)
        self.user_models = UserModels(self.plugin, store.read)

    def schedule(self, participant_index: int):
        return build_schedule(self.protocol, participant_index)

    def options(self, raw: dict) -> DomainOptions:
        return self.plugin.options(raw)


class UserModels:
    """Stored user-model versions as the domain's family loads them, once per version and
    options (a block's options may change how a version loads, e.g. mnist's ``readout``)."""

    def __init__(self, plugin: DomainPlugin, store: Reader):
        self.plugin, self.store = plugin, store
        self._loaded: dict[tuple[int, str], Any] = {}
        self._lock = threading.Lock()

    def get(self, version_id: int | None, options: DomainOptions):
        """The loaded model of a stored version (the family's initial one for None)."""
        family = self.plugin.user_model
        if family is None:
            raise ValueError(f"domain {self.plugin.name!r} has no user-model family (no condition of it learns)")
        if version_id is None:
            return family.load(family.initial(options), options)
        key = (version_id, options.model_dump_json())
        with self._lock:
            if key not in self._loaded:
                self._loaded[key] = family.load(self.store.load_model_version(version_id), options)
            return self._loaded[key]


class SessionRunner:
    def __init__(
        self,
        study: Study,
        pid: str,
        participant,
        *,
        realtime: bool = False,
        control: SessionControl | None = None,
        on_status: Callable[[dict], None] | None = None,
        wait_for_retraining: bool = False,
        simulated: bool = False,
    ):
        """``wait_for_retraining``: finish every background fit before the next episode.
        Headless dry runs use it: their episodes take milliseconds, a person's take seconds,
        so without it a dry run would always play with a stale model.

        ``simulated``: a simulated participant (flagged in the store, counted apart from
        real participants, never pooled into a real participant's fit).

        The runner holds the participant's lease in the store from here until `run`
        returns (`LeaseHeld` when another runner has it). A new participant is written to
        the store only when the first episode starts, so an opened and closed link takes
        no counterbalancing slot; until then the schedule is that of the next free index.
        """
        self.study, self.pid, self.participant = study, pid, participant
        self.watch: Callable[[Any, int, dict, Any], None] | None = None  # (assistant, t, info, options): a belief view
        self.wait_for_retraining = wait_for_retraining
        self.simulated = simulated
        self.realtime = realtime
        self.control = control or SessionControl()
        self.on_status = on_status or (lambda status: None)
        store = study.store
        self.row = store.read.participant(study.study_id, pid)
        if self.row is not None and self.row["status"] == "finished":
            raise ParticipantIdInUse(f"participant id {pid!r} has already finished this study; use a new id")
        if self.row is not None and bool(self.row["simulated"]) != simulated:
            kind = "a simulated" if self.row["simulated"] else "a real"
            raise ParticipantIdInUse(f"participant id {pid!r} is already {kind} participant of this study; use another id")
        store.leases.acquire(study.study_id, pid)
        self.recovered = 0
        if self.row is not None:
            self.recovered = store.abort_running(self.row["id"])  # a crash left these running: keep, mark aborted
        self._index = int(self.row["idx"]) if self.row is not None else store.read.next_index(study.study_id, simulated)
        self.schedule = study.schedule(self._index)

    def _ensure_row(self) -> dict:
        """Write the participant to the store (at the first episode); a participant who
        arrived meanwhile may have taken the index, and the schedule follows the one given.
        The participant's row."""
        if self.row is not None:
            return self.row
        self.row = row = self.study.store.add_or_resume_participant(self.study.study_id, self.pid, self.simulated)
        if int(row["idx"]) != self._index:
            self._index = int(row["idx"])
            self.schedule = self.study.schedule(self._index)
        return row

    @property
    def index(self) -> int:
        return self._index

    def _hook(self, name: str, *args, **kwargs):
        fn = getattr(self.participant, name, None)
        return fn(*args, **kwargs) if callable(fn) else None

    def _status(self, **fields) -> None:
        self.on_status({"pid": self.pid, "index": self.index, **fields})

    def remaining(self) -> list:
        done = self.study.store.read.done_items(self.row["id"]) if self.row is not None else set()
        return [it for it in self.schedule if it.index not in done]

    def run(self) -> None:
        try:
            self._run()
        finally:
            self.study.store.leases.release(self.study.study_id, self.pid)

    def _run(self) -> None:
        store, protocol = self.study.store, self.study.protocol
        if len(self.remaining()) == len(self.schedule):
            self._hook("show_instructions", protocol.instructions)
        row = self._ensure_row()
        remaining = self.remaining()
        n_episodes = sum(1 for it in self.schedule if it.kind == "episode")
        done = n_episodes - sum(1 for it in remaining if it.kind == "episode")
        for item in remaining:
            self.control.checkpoint()
            store.check_file()
            self._hook("show_progress", done, n_episodes)
            if isinstance(item, QuestionnaireItem):
                self._status(block=item.block, condition=item.condition, state="questionnaire")
                q = item.questionnaire
                answers = self._hook("answer_questionnaire", q.title, q.items, q.scale)
                if answers is None:  # a participant without questionnaires (e.g. a replay)
                    continue
                store.save_questionnaire(row["id"], item, list(answers))
            else:
                self.run_episode(item, done + 1, n_episodes)
                done += 1
        store.check_file()
        self._hook("show_progress", n_episodes, n_episodes)
        store.set_participant_status(row["id"], "finished")
        self._status(state="finished")
        self._hook("show_closing", protocol.closing)

    # -- one episode ------------------------------------------------------------
    def _model_for(self, item: EpisodeItem) -> int | None:
        """The id of the newest finished user model for this participant (learning
        conditions only; None: the family's initial model)."""
        if not self.study.plugin.conditions()[item.condition].learns:
            return None
        row = self.study.store.read.latest_model(self.study.study_id, self._ensure_row()["id"])
        return None if row is None else int(row["id"])

    def run_episode(self, item: EpisodeItem, number: int, total: int) -> Episode:
        study, store, plugin = self.study, self.study.store, self.study.plugin
        row = self._ensure_row()
        if item.retrain_before:
            self._status(block=item.block, condition=item.condition, state="waiting for the user model")
            study.retrainer.ensure(row, item, item.retrain_before, wait=item.retrain_before.wait)
        attempt = store.read.attempts(row["id"], item.index)
        seeds = episode_seeds(
            study.protocol.seed, self.index, item.index, attempt if study.protocol.resume == "replace" else 0, task=item.task
        )
        options = study.options(item.options)
        version_id = self._model_for(item)
        assistant = episode_assistant(plugin, study.user_models, item.condition, seeds["assistant"], version_id, options)
        env = plugin.make_env(options)
        screen = plugin.make_screen(options, item.practice)
        screen.bind(env)
        self._hook("begin_episode", EpisodeContext(item, number, total, screen, plugin.controls, _horizon(env), options))
        self._hook("seed_episode", seeds)
        controls = plugin.controls
        rate = controls.rate_hz  # never None for real-time controls (Controls checks it)
        clock = RealTimeClock(rate) if self.realtime and controls.realtime and rate is not None else VirtualClock()
        state: dict[str, Any] = {}

        def on_start(episode: Episode, info: dict) -> None:
            state["id"] = store.begin_episode(row["id"], item, attempt, seeds, version_id, episode.task, options.model_dump(mode="json"))
            self._status(block=item.block, condition=item.condition, episode=number, step=0, state="playing")

        encode = plugin.codec.encode

        def on_step(step: Step) -> None:
            stored = dataclasses.replace(step, ambient=encode(step.ambient), shown=encode(step.shown))
            store.append_step(state["id"], stored, self._hook("step_timing"))
            self._status(step=step.t + 1)

        def on_show(t: int, info: dict, shown: Any) -> None:
            watch = self.watch
            if watch is not None:
                watch(assistant, t, info, options)

        try:
            episode = run_episode(
                env,
                assistant,
                self.participant,
                seed=seeds["env"],
                options=plugin.reset_options(options, item.practice),
                clock=_PausableClock(clock, self.control),
                measure=plugin.measures,
                on_start=on_start,
                on_step=on_step,
                on_show=on_show,
            )
            question = plugin.task_question(episode.task, np.random.default_rng(seeds["env"]), options)
            if question is None:  # a fixed task: nothing to ask
                store.finish_episode(state["id"], None, None, episode.task)
            else:
                self._status(state="task question")
                answer = self.participant.answer_task(question)
                store.finish_episode(state["id"], question.options, answer, question.task_for(answer))
        except BaseException:
            if "id" in state:
                store.abort_episode(state["id"])
            raise
        finally:
            env.close()
        self._after_episode(item)
        return episode

    def _after_episode(self, item: EpisodeItem) -> None:
        retrainer = self.study.retrainer
        if item.retrain_after:
            future = retrainer.submit(self._ensure_row(), item, item.retrain_after)
            if self.wait_for_retraining:
                future.result()
        # start a fit for a later block as soon as its data is complete, so that the
        # participant's questionnaire overlaps it
        episodes_left = [it for it in self.remaining() if it.kind == "episode"]
        nxt = episodes_left[0] if episodes_left else None
        if nxt is not None and nxt.retrain_before and nxt is not item:
            needed = set(nxt.retrain_before.data_blocks)
            left = [it for it in episodes_left if it.block in needed]
            if not left:
                retrainer.submit(self._ensure_row(), nxt, nxt.retrain_before)


def episode_assistant(
    plugin: DomainPlugin, user_models: UserModels, condition: str, assistant_seed: int, version_id: int | None, options: DomainOptions
):
    """The assistant of one episode, from what the store records about it (condition,
    seed, user-model version). The runner and replay both build it here, so a replay gets
    exactly the assistant the episode had."""
    cond = plugin.conditions()[condition]
    user_model = user_models.get(version_id, options) if cond.learns else None
    return cond.make(AssistantContext(options, np.random.default_rng(assistant_seed), user_model))


def _horizon(env) -> int | None:
    """Steps per episode, for the participant's "steps left": the env's TimeLimit or its own max_steps."""
    spec = getattr(env, "spec", None)
    return getattr(spec, "max_episode_steps", None) or getattr(env.unwrapped, "max_steps", None)
