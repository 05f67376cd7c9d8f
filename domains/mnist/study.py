"""MNIST in a study session: assistants per condition, the simulated participant, the screen, measures.

The paper's MNIST study (section 4.1.1) had a known user: ASE's user model is the
assistant's own encoder f, so nothing is learned during the study (``learning_conditions``
is empty and `fit_user_model` refuses). Conditions: unassisted (rows top to bottom),
random (unshown rows in a seeded random order) and ase (the row that brings f's state
closest to its state after the whole digit); naive_ase is the same assistant under its
other name.

Options (protocol ``options``, or a block's):

- ``weights``: a weights file (``ase-study train mnist`` writes one under ``.cache/mnist/``;
  tests save tiny ones) to use instead of the cache. A relative path is taken from the
  current directory. The path is stored with every episode's options, so replay loads the
  same file.
- ``cache_dir``: where cached weights live (default ``.cache/mnist``). Without ``weights``
  the study uses the cached default models, training and caching them on first use (as
  ``ase-study simulate mnist`` does; a few minutes on a CPU); nothing is downloaded.
  Replay then needs the same cached weights: retraining them (``train mnist --force``)
  changes what ASE shows.
- ``index`` (read by the env): a fixed digit of the test split instead of a seeded one.

Simulated participants of dry runs (protocol ``simulated_user``):

- ``user``: ``bandwidth`` (default: the paper's user, f fed one row per step, labelling
  with the classifier on f's latent) or ``q4`` (a separate LSTM classifier).
- ``not_sure_below`` (answer "not sure" when the top probability is below it) and
  ``temperature`` (sample labels), see `domains.mnist.users`.
- ``weights``: the simulated user's networks; default: those of the study's assistants
  (the models the episode's assistant was just built with: the runner builds the
  assistant before the participant), else the cached default models.

The shown observation is a row observation (56 float32 numbers, exactly 0 or 1, stored as
JSON lists), and the action is the label: 0-9 or 10 for "not sure". The task is fixed
(say which digit it is), so there is no end-of-episode question.
"""

from __future__ import annotations

import threading
from pathlib import Path
from typing import Any

import numpy as np

from domains.base import Screen, StudySupport
from domains.mnist.assist import CONDITIONS, make_assistant as _make_condition
from domains.mnist.data import decode_row
from domains.mnist.env import NOT_SURE, score
from domains.mnist.render import render_screen
from domains.mnist.users import LatentLabelUser, bandwidth_user, q4_user

SIMULATED_USERS = ("bandwidth", "q4")

_lock = threading.Lock()  # one load (or first-use training) at a time; sessions run in threads
_models: dict[tuple, Any] = {}
_last: list = []  # the models most recently resolved for an assistant


def _key(options: dict | None) -> tuple:
    options = options or {}
    weights = options.get("weights")
    cache_dir = options.get("cache_dir")
    return (str(Path(weights).expanduser().resolve()) if weights else None, str(cache_dir) if cache_dir else None)


def models_for(options: dict | None = None, progress=None):
    """The networks for these options, loaded once per process (trained on first use when
    nothing is cached and no ``weights`` file is named; ``progress(fraction, stage)``)."""
    key = _key(options)
    with _lock:
        if key not in _models:
            weights, cache_dir = key
            if weights is not None:
                from domains.mnist.models import load_weights

                _models[key] = load_weights(weights)
            else:
                from domains.mnist import ensure_models

                _models[key] = ensure_models(cache_dir=cache_dir, progress=progress)
        return _models[key]


def make_assistant(condition: str, rng: np.random.Generator, user_model_params: dict | None, options: dict | None = None):
    """One episode's assistant. Deterministic given ``rng``: random draws its row order
    from it, ASE only its tie-breaks."""
    if condition not in CONDITIONS:
        raise ValueError(f"unknown condition {condition!r} for mnist; expected one of {', '.join(CONDITIONS)}")
    if user_model_params is not None:
        raise ValueError("the mnist study has a known user model (the assistant's encoder); it takes no fitted parameters")
    models = models_for(options)
    _last[:] = [models]
    return _make_condition(condition, models, rng)


def fit_user_model(demos, options: dict | None, seed: int) -> dict:
    raise NotImplementedError(
        "the mnist study has a known user (the assistant's encoder f, as in the paper's study): "
        "there is no user model to fit, so a mnist protocol must not have a retrain section"
    )


class SimulatedLabeller:
    """A dry run's participant: a `LatentLabelUser` that remembers its last answer (for measures)."""

    def __init__(self, user: LatentLabelUser):
        self.user = user
        self.last_action: int | None = None

    @property
    def probs(self) -> np.ndarray | None:
        return self.user.probs

    def reset(self, task) -> None:
        self.user.reset(task)
        self.last_action = None

    def act(self, shown) -> int:
        self.last_action = int(self.user.act(shown))
        return self.last_action

    def answer_task(self, question=None):
        return None  # the task is fixed: nothing is asked


def make_participant(rng: np.random.Generator, options: dict | None = None) -> SimulatedLabeller:
    options = options or {}
    kind = str(options.get("user", "bandwidth"))
    if kind not in SIMULATED_USERS:
        raise ValueError(f"simulated_user.user must be one of {', '.join(SIMULATED_USERS)}, not {kind!r}")
    if options.get("weights") or not _last:
        models = models_for({k: options[k] for k in ("weights", "cache_dir") if k in options})
    else:
        models = _last[0]
    temperature = float(options.get("temperature", 0.0))
    make = bandwidth_user if kind == "bandwidth" else q4_user
    return SimulatedLabeller(make(models, rng if temperature > 0 else None,
                                  not_sure_below=float(options.get("not_sure_below", 0.0)), temperature=temperature))


def task_question(task: Any, rng: np.random.Generator, options: dict | None = None):
    return None  # the task is always "which digit is this?"


def _last_action(participant) -> int | None:
    """The answer just given: a simulated labeller's ``last_action``, or the browser
    participant's last step timing (study_app's ``BrowserParticipant.last_timing.action``)."""
    action = getattr(participant, "last_action", None)
    if action is None:
        action = getattr(getattr(participant, "last_timing", None), "action", None)
    return None if action is None else int(action)


def step_measures(info: dict, next_info: dict, participant) -> dict:
    """Per step: the digit (test-split index) and its label; the answer's correctness (1
    right, 0.1 "not sure", 0 wrong: the same score as the step's reward) and whether it was
    "not sure", when the participant's answer is known; a simulated user's probability of
    the true label after this row."""
    label = int(info["label"])
    m: dict = {"digit": int(info["index"]), "label": label}
    action = _last_action(participant)
    if action is not None:
        m["correct"] = float(score(action, label))
        m["not_sure"] = action == NOT_SURE
    probs = getattr(participant, "probs", None)
    if probs is not None:
        m["p_true"] = float(probs[label])
    return m


class MNISTScreen(Screen):
    """The participant's view: the rows shown so far at their true positions, unshown rows a
    neutral grey, the newest row marked. Practice episodes look the same."""

    def __init__(self, options: dict | None = None, practice: bool = False, env=None):
        self.practice = bool(practice)
        self.env = env
        self.task = None
        self.rows: dict[int, np.ndarray] = {}

    def reset(self, task) -> None:
        self.task = task
        self.rows = {}
        self.answer: str | None = None

    def frame(self, shown):
        row, pixels = decode_row(np.asarray(shown, dtype=np.float64))
        self.rows[row] = pixels  # keyed by row: drawing a frame again changes nothing
        return render_screen(self.rows, latest=row, answer=self.answer)

    def observe_action(self, action) -> None:
        """The participant's latest label, shown under the image from the next frame on."""
        self.answer = "not sure" if int(action) == NOT_SURE else str(int(action))


STUDY = StudySupport(
    make_assistant=make_assistant,
    fit_user_model=fit_user_model,
    make_participant=make_participant,
    task_question=task_question,
    make_screen=MNISTScreen,
    measure=step_measures,
    learning_conditions=(),
    prepare=models_for,  # a study server loads (or trains) the networks before anyone plays
)
