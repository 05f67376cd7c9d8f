"""The tidy (long) files of an export, in the style of jsPsych's data files: one row per
episode with the participant's id, the condition, block, index and each episode measure as
its own numeric column (``tidy_episodes.csv``), and one row per questionnaire item
(``tidy_answers.csv``). Answers get their own file rather than being joined onto episodes:
a questionnaire follows a block (or a condition's run within it), not one episode, so joining
it would repeat each answer on every episode of the block; ``pid`` + ``block`` (+
``condition``) join the two. The normalised tables stay the source of truth; these are
derived from them in the same snapshot.
"""

from __future__ import annotations

import json
import math
from collections import defaultdict
from typing import Any

from domains.registry import DomainNotAvailable, get_plugin
from sessions.store.readers import Reader

EPISODE_COLUMNS = (
    "pid",
    "simulated",
    "study",
    "domain",
    "episode_id",
    "trial_index",
    "schedule_index",
    "attempt",
    "block",
    "condition",
    "condition_label",
    "condition_index",
    "practice",
    "status",
    "steps",
    "paused_s",
    "answer",
    "started_iso",
    "ended_iso",
    "duration_s",
)
"""The fixed columns of ``tidy_episodes.csv``; the domain's episode measures follow, one
column each (named ``measure_<name>``)."""

ANSWER_COLUMNS = (
    "pid",
    "simulated",
    "study",
    "schedule_index",
    "block",
    "condition",
    "condition_label",
    "item_index",
    "item",
    "answer",
    "answered_iso",
)


def _number(x: Any) -> Any:
    """A measure as a plain number (None for a missing or non-finite one: an empty cell)."""
    if isinstance(x, bool):
        return int(x)
    if isinstance(x, (int, float)):
        return x if math.isfinite(x) else None
    try:
        value = float(x)
    except (TypeError, ValueError):
        return None
    return value if math.isfinite(value) else None


def _labels(domain: str) -> tuple[Any, dict[str, str]]:
    """The domain's plugin (None when not installed) and its conditions' readable labels
    (a condition's ``label`` where it has one, else its ``description``)."""
    try:
        plugin = get_plugin(domain)
    except DomainNotAvailable:
        return None, {}
    labels = {}
    for name, cond in plugin.conditions().items():
        labels[name] = getattr(cond, "label", "") or getattr(cond, "description", "") or ""
    return plugin, labels


def tidy_rows(store: Reader, iso) -> tuple[list[dict], list[str], list[dict]]:
    """Rows of ``tidy_episodes.csv`` (and its columns, measures included) and of
    ``tidy_answers.csv``, read from ``store`` (call inside its snapshot)."""
    has_simulated = store.has_column("participants", "simulated")
    studies = {s["id"]: s for s in store.query("SELECT id, name, domain FROM studies")}
    domain_of = {sid: _labels(s["domain"]) for sid, s in studies.items()}
    people = {
        p["id"]: p for p in store.query(f"SELECT id, study_id, pid, {'simulated' if has_simulated else '0 AS simulated'} FROM participants")
    }
    step_measures: dict[int, list[dict]] = defaultdict(list)
    paused: dict[int, float] = defaultdict(float)
    has_paused = store.has_column("steps", "paused_s")
    for s in store.query(
        f"SELECT episode_id, measures, {'paused_s' if has_paused else 'NULL AS paused_s'} FROM steps ORDER BY episode_id, t"
    ):
        step_measures[s["episode_id"]].append(json.loads(s["measures"]))
        paused[s["episode_id"]] += float(s["paused_s"] or 0.0)
    episodes = store.query("SELECT * FROM episodes ORDER BY participant_id, schedule_index, attempt")
    rows: list[dict] = []
    measure_names: dict[str, None] = {}
    trial: dict[int, int] = defaultdict(int)
    per_condition: dict[tuple[int, str, str], int] = defaultdict(int)
    for ep in episodes:
        person = people[ep["participant_id"]]
        study = studies[person["study_id"]]
        plugin, labels = domain_of[person["study_id"]]
        steps = step_measures.get(ep["id"], [])
        row = {
            "pid": person["pid"],
            "simulated": int(person["simulated"]),
            "study": study["name"],
            "domain": study["domain"],
            "episode_id": ep["id"],
            "trial_index": trial[ep["participant_id"]],
            "schedule_index": ep["schedule_index"],
            "attempt": ep["attempt"],
            "block": ep["block"],
            "condition": ep["condition"],
            "condition_label": labels.get(ep["condition"]) or None,
            "condition_index": per_condition[ep["participant_id"], ep["block"], ep["condition"]],
            "practice": int(ep["practice"]),
            "status": ep["status"],
            "steps": len(steps),
            "paused_s": round(paused.get(ep["id"], 0.0), 6),
            "answer": ep["answer"],
            "started_iso": iso(ep["started"]),
            "ended_iso": iso(ep["ended"]),
            "duration_s": None if ep["ended"] is None else round(float(ep["ended"]) - float(ep["started"]), 6),
        }
        trial[ep["participant_id"]] += 1
        per_condition[ep["participant_id"], ep["block"], ep["condition"]] += 1
        if plugin is not None and steps:
            for name, value in plugin.episode_measures(steps).items():
                measure_names[f"measure_{name}"] = None
                row[f"measure_{name}"] = _number(value)
        rows.append(row)
    for row in rows:  # every row has every measure column (empty where an episode has none)
        for name in measure_names:
            row.setdefault(name, None)
    answers = []
    for a in store.query("SELECT * FROM questionnaire_answers ORDER BY participant_id, schedule_index, item_index"):
        person = people[a["participant_id"]]
        _, labels = domain_of[person["study_id"]]
        answers.append(
            {
                "pid": person["pid"],
                "simulated": int(person["simulated"]),
                "study": studies[person["study_id"]]["name"],
                "schedule_index": a["schedule_index"],
                "block": a["block"],
                "condition": a["condition"],
                "condition_label": labels.get(a["condition"] or "") or None,
                "item_index": a["item_index"],
                "item": a["item"],
                "answer": a["answer"],
                "answered_iso": iso(a["answered"]),
            }
        )
    return rows, [*EPISODE_COLUMNS, *measure_names], answers
