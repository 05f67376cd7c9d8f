"""A protocol turned into one participant's exact sequence of episodes and questionnaires.

The schedule is a pure function of (protocol, participant index): the same participant
always gets the same orders and seeds, so a session can resume or be replayed anywhere.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass, field

import numpy as np

from sessions.protocol import Block, Protocol, Questionnaire, Retrain


def balanced_latin_square(n: int) -> list[list[int]]:
    """Williams design: every condition in every position, and every ordered pair of
    neighbours, equally often. n rows for even n; 2n rows (each row and its mirror) for odd n."""
    if n < 1:
        raise ValueError("need at least one condition")
    first, lo, hi = [0], 1, n - 1
    while len(first) < n:
        first.append(lo)
        lo += 1
        if len(first) < n:
            first.append(hi)
            hi -= 1
    rows = [[(c + r) % n for c in first] for r in range(n)]
    if n % 2:
        rows += [list(reversed(row)) for row in rows]
    return rows


def episode_seeds(
    study_seed: int, participant_index: int, schedule_index: int, attempt: int = 0, task: tuple[str, int] | None = None
) -> dict[str, int]:
    """Seeds of one episode, derived from (study, participant, episode[, attempt]).

    ``task`` = (tasks name, k) gives the env seed of the k-th task of that name instead,
    so episodes of blocks that share their tasks start alike (paired comparisons).
    """
    ss = np.random.SeedSequence([study_seed, participant_index, schedule_index, attempt])
    env, assistant, user = (int(v) for v in ss.generate_state(3))
    if task is not None:
        name, k = task
        env = int(np.random.SeedSequence([study_seed, participant_index, zlib.crc32(name.encode()), k, attempt]).generate_state(1)[0])
    return {"env": env, "assistant": assistant, "user": user}


@dataclass(frozen=True)
class EpisodeItem:
    index: int  # position in the schedule
    block: str
    condition: str
    practice: bool
    episode_in_block: int
    options: dict = field(default_factory=dict)
    retrain_before: Retrain | None = None
    retrain_after: Retrain | None = None
    task: tuple[str, int] | None = None  # (tasks name, k): the k-th task of a shared sequence

    kind = "episode"


@dataclass(frozen=True)
class QuestionnaireItem:
    index: int
    block: str
    condition: str | None  # None when the block's conditions were interleaved
    questionnaire: Questionnaire

    kind = "questionnaire"


Item = EpisodeItem | QuestionnaireItem


def _condition_runs(block: Block, participant_index: int, study_seed: int, block_index: int) -> list[tuple[str | None, list[str]]]:
    """The block's episodes as runs [(condition or None, [condition per episode])]."""
    conds, n = block.conditions, block.episodes
    if block.ordering == "interleaved":
        rng = np.random.default_rng([study_seed, participant_index, block_index])
        per = [n // len(conds) + (1 if i < n % len(conds) else 0) for i in range(len(conds))]
        per = [per[i] for i in rng.permutation(len(conds))]  # who gets the remainder varies too
        seq = [c for c, k in zip(conds, per) for _ in range(k)]
        return [(None, [seq[i] for i in rng.permutation(n)])]
    order = list(range(len(conds)))
    if block.ordering == "counterbalanced":
        square = balanced_latin_square(len(conds))
        order = square[participant_index % len(square)]
    each = n // len(conds)
    return [(conds[i], [conds[i]] * each) for i in order]


def build_schedule(protocol: Protocol, participant_index: int) -> list[Item]:
    items: list[Item] = []
    for bi, block in enumerate(protocol.blocks):
        options = {**protocol.options, **block.options}
        k = 0
        per_condition: dict[str, int] = {}
        for run_condition, run in _condition_runs(block, participant_index, protocol.seed, bi):
            for cond in run:
                ordinal = per_condition.get(cond, 0)
                per_condition[cond] = ordinal + 1
                retrain = block.retrain
                items.append(
                    EpisodeItem(
                        index=len(items),
                        block=block.name,
                        condition=cond,
                        practice=block.practice,
                        episode_in_block=k,
                        options=options,
                        retrain_before=retrain if retrain and retrain.before_block and k == 0 else None,
                        retrain_after=retrain if retrain and retrain.after_each_episode else None,
                        task=(block.tasks, ordinal) if block.tasks else None,
                    )
                )
                k += 1
            if block.questionnaire:
                items.append(QuestionnaireItem(len(items), block.name, run_condition, block.questionnaire))
    return items


def orders_needed(protocol: Protocol) -> int:
    """Participants per full counterbalancing cycle (lcm of every counterbalanced block's square)."""
    sizes = [len(balanced_latin_square(len(b.conditions))) for b in protocol.blocks if b.ordering == "counterbalanced"]
    return int(np.lcm.reduce(sizes)) if sizes else 1


def format_plan(protocol: Protocol, participants: int) -> str:
    lines = [
        f"protocol {protocol.name!r} (domain {protocol.domain}), {participants} participants; "
        f"counterbalancing repeats every {orders_needed(protocol)} participants"
    ]
    for p in range(participants):
        sched = build_schedule(protocol, p)
        n_eps = sum(1 for it in sched if it.kind == "episode")
        lines.append(f"participant {p}: {n_eps} episodes")
        for it in sched:
            if isinstance(it, EpisodeItem):
                flags = " practice" if it.practice else ""
                if it.retrain_before:
                    flags += f" [fit on {'+'.join(it.retrain_before.data_blocks)}, pool={it.retrain_before.pool}]"
                if it.retrain_after:
                    flags += " [refit after]"
                seeds = episode_seeds(protocol.seed, p, it.index, task=it.task)
                lines.append(f"  {it.index:>3}  {it.block:<12} {it.condition:<11} seed {seeds['env']:>10}{flags}")
            else:
                about = f" ({it.condition})" if it.condition else ""
                lines.append(f"  {it.index:>3}  {it.block:<12} questionnaire{about}: {len(it.questionnaire.items)} items")
    return "\n".join(lines)
