"""Per-episode feedback (a protocol block's ``feedback: true``): how the episode went, in words.

From what the store keeps of the episode: with a task question, whether the answer was
right (and what was right, when the task is a plain value among the options, e.g. MNIST's
digit); otherwise what its last step recorded: a ``label`` and the answer's ``correct``
score (MNIST: the digit, and whether the last answer was right), or an outcome (the
lander's landed, crashed, ...).
"""

from __future__ import annotations

import json
from typing import Any

OUTCOMES = {
    "landed": "You landed safely.",
    "crashed": "The lander crashed.",
    "out_of_bounds": "The lander left the screen.",
    "touchdown": "The lander touched down, but too tilted to count as a landing.",
}


def _load(value: Any) -> Any:
    if isinstance(value, str):
        try:
            return json.loads(value)
        except ValueError:
            return value
    return value


def episode_feedback(episode: dict, last_measures: dict) -> str | None:
    """The feedback text for one stored episode (a row of ``episodes``) and the measures of
    its last step; None when there is nothing to say."""
    options, answer = _load(episode.get("question")), _load(episode.get("answer"))
    if isinstance(options, list) and isinstance(answer, int) and 0 <= answer < len(options):
        task, chosen = _load(episode.get("task")), _load(episode.get("answer_task"))
        right = chosen == task
        truth = str(task) if isinstance(task, (int, str)) and str(task) in map(str, options) else None
        if right:
            return f"Right: your answer, {options[answer]}, was correct."
        return f"Not this time: you answered {options[answer]}" + (f"; it was {truth}." if truth else ".")
    if "label" in last_measures and "correct" in last_measures:
        score = float(last_measures["correct"])
        verdict = (
            "Your last answer was right."
            if score >= 1.0
            else 'Your last answer was "not sure".'
            if score > 0
            else "Your last answer was not right."
        )
        return f"It was a {last_measures['label']}. {verdict}"
    for key, text in OUTCOMES.items():
        if last_measures.get(key):
            return text
    return None
