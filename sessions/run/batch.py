"""Simulated participants run together: their episodes stepped in batches.

A dry run of N simulated participants through `sessions.run.runner.SessionRunner` plays one
episode at a time. Here the same schedules, seeds, user-model versions and store rows
are produced in *waves*: each wave takes, from every participant, the episodes it can
play now (up to its next fit), and the domain's `DomainPlugin.run_batch` steps all of
them together; the fits run between waves, in participant order. A participant's pooled
fit (``pool: study``) waits until every earlier participant has finished the blocks it
pools, so it sees the data the one-at-a-time run would have given it. The result is the
store the one-at-a-time run writes (`tests/test_batched_simulation.py` compares them
row by row, and replays it).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from assistant.loop import Step, run_episode
from assistant.progress import progress_bar
from domains.base import BatchedEpisode, DomainOptions, DomainPlugin, EpisodeJob
from sessions.protocol.schedule import EpisodeItem, QuestionnaireItem, episode_seeds
from sessions.run.runner import Study, episode_assistant
from sessions.run.simulated import SimulatedParticipant


@dataclass
class _Participant:
    pid: str
    row: dict
    sim: SimulatedParticipant
    items: list  # what is left of the schedule, in order
    fitted: set = field(default_factory=set)  # schedule indices whose retrain_before is done
    playing: list = field(default_factory=list)  # taken into the wave being made: not played yet

    def remaining_in(self, blocks) -> bool:
        return any(it.kind == "episode" and it.block in blocks for it in [*self.playing, *self.items])


def batches(study: Study) -> bool:
    """Whether the study's domain steps simulated episodes together."""
    return type(study.plugin).run_batch is not DomainPlugin.run_batch


def run_batched(study: Study, participants: int, *, prefix: str = "sim", progress: bool | None = None) -> dict:
    """`sessions.run.simulate.run_participants` for a domain with `DomainPlugin.run_batch`:
    the same participants ``<prefix>-000``... (resumed or skipped alike), the same counts."""
    store = study.store
    people: list[_Participant] = []
    skipped = resumed = 0
    leased = []
    try:
        for k in range(participants):
            pid = f"{prefix}-{k:03d}"
            existing = store.read.participant(study.study_id, pid)
            if existing and existing["status"] == "finished":
                skipped += 1
                continue
            store.leases.acquire(study.study_id, pid)
            leased.append(pid)
            row = store.add_or_resume_participant(study.study_id, pid, True)
            if existing:
                resumed += 1
                store.abort_running(row["id"])
            done = store.read.done_items(row["id"])
            people.append(
                _Participant(
                    pid,
                    row,
                    SimulatedParticipant(study, int(row["idx"])),
                    [it for it in study.schedule(int(row["idx"])) if it.index not in done],
                )
            )
        total = sum(1 for p in people for it in p.items if it.kind == "episode")
        from assistant.torch_threads import torch_threads  # torch: not at import (the CLI's --help builds on this module)

        with (
            torch_threads(1),
            progress_bar(total=total, desc=f"{study.protocol.name} episodes (batched)", show=progress) as bar,
        ):
            while any(p.items for p in people):
                store.check_file()
                wave = _next_wave(study, people)
                if not wave:
                    raise RuntimeError("batched simulation: no participant can go on (a fit waits on data that never comes)")
                _play(study, wave)
                bar.update(len(wave))
                for person, item in wave:
                    if item.retrain_after:
                        study.retrainer.submit(person.row, item, item.retrain_after).result()
        for p in people:
            store.set_participant_status(p.row["id"], "finished")
        store.check_file()
    finally:
        for pid in leased:
            store.leases.release(study.study_id, pid)
    return {"ran": len(people), "resumed": resumed, "skipped": skipped}


def _next_wave(study: Study, people: list[_Participant]) -> list[tuple[_Participant, EpisodeItem]]:
    """From every participant in order: its questionnaires answered, its fits made when
    their data are complete, then its episodes up to the next fit."""
    wave = []
    for person in people:
        person.playing = []
    for person in people:
        taken = False
        while person.items:
            item = person.items[0]
            if isinstance(item, QuestionnaireItem):
                q = item.questionnaire
                study.store.save_questionnaire(person.row["id"], item, person.sim.answer_questionnaire(q.title, q.items, q.scale))
                person.items.pop(0)
                continue
            spec = item.retrain_before
            if spec and item.index not in person.fitted:
                if taken or not _data_complete(person, people, spec, item.block):
                    break
                study.retrainer.ensure(person.row, item, spec, wait=True)
                person.fitted.add(item.index)
            if item.retrain_after and not _pooled_complete(person, people, item.retrain_after, item.block):
                break
            wave.append((person, person.items.pop(0)))
            person.playing.append(item)
            taken = True
            if item.retrain_after:
                break
    return wave


def _data_complete(person: _Participant, people: list[_Participant], spec, block: str) -> bool:
    """The blocks a fit trains on are done: the participant's own, and with ``pool: study``
    those of everyone before it (all of them, as when participants came one by one)."""
    return _pooled_complete(person, people, spec, block) and not person.remaining_in(spec.data_blocks)


def _pooled_complete(person: _Participant, people: list[_Participant], spec, block: str) -> bool:
    """With ``pool: study``, everyone before the participant has finished the blocks the fit
    pools: its data blocks, and with ``include_block`` the fit's own block (a fit after each
    episode of it, or before it, sees them whole when participants come one by one)."""
    if spec.pool != "study":
        return True
    blocks = {*spec.data_blocks, block} if spec.include_block else set(spec.data_blocks)
    return not any(p.remaining_in(blocks) for p in people if p.row["idx"] < person.row["idx"])


def _play(study: Study, wave: list[tuple[_Participant, EpisodeItem]]) -> None:
    plugin, store, protocol = study.plugin, study.store, study.protocol
    jobs, meta = [], []
    conditions = plugin.conditions()
    validated: dict[str, DomainOptions] = {}
    for person, item in wave:
        attempt = store.read.attempts(person.row["id"], item.index)
        seeds = episode_seeds(
            protocol.seed, int(person.row["idx"]), item.index, attempt if protocol.resume == "replace" else 0, task=item.task
        )
        key = repr(item.options)
        options = validated[key] if key in validated else validated.setdefault(key, study.options(item.options))
        cond = conditions[item.condition]
        version_id = None
        if cond.learns:
            latest = store.read.latest_model(study.study_id, person.row["id"])
            version_id = None if latest is None else int(latest["id"])
        jobs.append(
            EpisodeJob(
                item.condition,
                options,
                seeds,
                plugin.reset_options(options, item.practice),
                person.sim.user,
                person.sim.user_options,
                study.user_models.get(version_id, options) if cond.learns else None,
            )
        )
        meta.append((person, item, attempt, version_id))
    results = plugin.run_batch(jobs) or [_one_at_a_time(study, job, version_id) for job, (_, _, _, version_id) in zip(jobs, meta)]
    encode = plugin.codec.encode
    held, store.batch_steps = store.batch_steps, True  # an episode is whole before it is written: one transaction, not one per step
    try:
        _write(study, jobs, meta, results, encode)
    finally:
        store.batch_steps = held


def _write(study: Study, jobs: list[EpisodeJob], meta: list, results: list[BatchedEpisode], encode) -> None:
    plugin, store = study.plugin, study.store
    for job, (person, item, attempt, version_id), result in zip(jobs, meta, results):
        episode = result.episode
        eid = store.begin_episode(person.row["id"], item, attempt, job.seeds, version_id, episode.task, job.options.model_dump(mode="json"))
        for step in episode.steps:
            store.append_step(eid, Step(step.t, encode(step.ambient), encode(step.shown), step.action, step.reward, step.measures), None)
        question = plugin.task_question(episode.task, np.random.default_rng(job.seeds["env"]), job.options)
        if question is None:
            store.finish_episode(eid, None, None, episode.task)
        else:
            answer = result.answer_task(question)
            store.finish_episode(eid, question.options, answer, question.task_for(answer))


def _one_at_a_time(study: Study, job: EpisodeJob, version_id: int | None) -> BatchedEpisode:
    """A job the domain does not batch, through the one shared step loop."""
    plugin = study.plugin
    env = plugin.make_env(job.options)
    try:
        assistant = episode_assistant(plugin, study.user_models, job.condition, job.seeds["assistant"], version_id, job.options)
        user = job.user.make(job.options, job.user_options, np.random.default_rng(job.seeds["user"]))
        episode = run_episode(env, assistant, user, seed=job.seeds["env"], options=job.reset_options, measure=plugin.measures)
    finally:
        env.close()
    return BatchedEpisode(episode, user.answer_task)
