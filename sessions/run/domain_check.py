"""The domain contract checker for authors, like gymnasium's ``check_env``:
``check_domain(plugin)`` returns every problem found, each saying what to fix, and
``ase-study check-domain NAME`` prints them.

It checks what the platform relies on, in the order an author meets it: the options
(defaults valid, an unknown key refused), the declared parts (conditions, user-model
family, simulated users), the env (gymnasium's ``check_env``), the participant's screen
(an RGB uint8 frame), the codec (encode -> JSON -> decode gives the same observation back),
the measures and the task question on a real episode, the live belief view, and then a
short simulated study through the same runner and store that serve people (a baseline
episode, a fit, an episode of the learning condition) and its replay, which must reproduce
every shown observation. It lives in ``sessions`` because the study and the replay do.
"""

from __future__ import annotations

import json
import tempfile
import traceback
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from pydantic import ValidationError

from assistant.loop import run_episode
from domains.base import AssistantContext, Condition, DomainOptions, DomainPlugin, TaskQuestion, UserModelFamily

UNKNOWN_KEY = "no_such_option_of_check_domain"


class _Stop(Exception):
    """A problem after which the later checks cannot run."""


class _Enough(Exception):
    """A smoke-test episode has run its few steps."""


class _FewSteps:
    """A participant cut short after ``steps`` actions: enough to see a user or an
    assistant run, cheap on domains with networks."""

    def __init__(self, inner, steps: int = 3):
        self.inner, self.left = inner, steps

    def reset(self, task) -> None:
        self.inner.reset(task)

    def act(self, shown):
        if self.left == 0:
            raise _Enough
        self.left -= 1
        return self.inner.act(shown)

    def answer_task(self, question):
        return self.inner.answer_task(question)


def _smoke(plugin: DomainPlugin, opts, condition: str, user, seed: int) -> list[int]:
    """A few steps of an episode (their measures too); _Enough ends it. Returns the steps
    where an assistant other than unassisted showed an observation outside
    ``plugin.admissible``."""
    env = plugin.make_env(opts)
    outside: list[int] = []

    def on_show(t: int, info: dict, shown) -> None:
        allowed = plugin.admissible(opts, info)
        if condition != "unassisted" and allowed is not None and shown not in list(np.asarray(allowed).tolist()):
            outside.append(t)

    try:
        run_episode(
            env,
            _assistant(plugin, condition, opts, seed),
            _FewSteps(user),
            seed=seed,
            options=plugin.reset_options(opts, False),
            measure=plugin.measures,
            on_show=on_show,
        )
    except _Enough:
        pass
    finally:
        env.close()
    return outside


def _why(exc: BaseException) -> str:
    text = " ".join(str(exc).split()) or "no message"
    frame = traceback.extract_tb(exc.__traceback__)[-1] if exc.__traceback__ else None
    where = f" (at {Path(frame.filename).name}:{frame.lineno})" if frame else ""
    return f"{type(exc).__name__}: {text[:300]}{where}"


def check_domain(plugin: DomainPlugin, options: dict | None = None) -> list[str]:
    """Every problem of ``plugin`` with ``options`` (default: the domain's defaults), one
    line each naming the part and what to fix; an empty list when it is clean."""
    problems: list[str] = []
    try:
        opts = _check_options(plugin, options, problems)
        users = _check_parts(plugin, problems)
        episode = _check_env_and_episode(plugin, opts, users, problems)
        if episode is not None:
            _check_task_question(plugin, opts, episode, users, problems)
        _check_belief_view(plugin, opts, problems)
        _check_study_and_replay(plugin, opts, problems)
    except _Stop as stop:
        problems.append(str(stop))
    return problems


def _check_options(plugin: DomainPlugin, options: dict | None, problems: list[str]) -> DomainOptions:
    if not (isinstance(plugin.Options, type) and issubclass(plugin.Options, DomainOptions)):
        raise _Stop(
            "Options: not a domains.base.DomainOptions subclass; declare `class Options(DomainOptions)` with a default for every field"
        )
    try:
        defaults = plugin.options({})
    except ValidationError as exc:
        raise _Stop(f"Options: the defaults do not validate ({_why(exc)}); give every field a valid default") from None
    try:
        plugin.options({UNKNOWN_KEY: 1})
        problems.append(
            "Options: an unknown key was accepted; keep DomainOptions' model_config (extra='forbid') so typos in a protocol are refused"
        )
    except ValidationError:
        pass
    if json.loads(defaults.model_dump_json()) != json.loads(plugin.options(json.loads(defaults.model_dump_json())).model_dump_json()):
        problems.append("Options: the defaults do not survive a JSON round trip (what the store keeps); use JSON-friendly field types")
    if options is None:
        return defaults
    try:
        return plugin.options(options)
    except ValidationError as exc:
        raise _Stop(f"Options: the options given to the check do not validate: {_why(exc)}") from None


def _check_parts(plugin: DomainPlugin, problems: list[str]) -> dict:
    for attr in ("name", "description", "env_id"):
        if not isinstance(getattr(plugin, attr, None), str) or not getattr(plugin, attr):
            problems.append(f"{attr}: missing; set the class attribute {attr} to a non-empty string")
    controls = getattr(plugin, "controls", None)
    if controls is None or not getattr(controls, "keys", None):
        problems.append("controls: missing or without keys; set controls = Controls(keys={'w': action, ...}, legend={...})")
    try:
        conditions = plugin.conditions()
    except Exception as exc:  # noqa: BLE001 - an author's code may raise anything
        raise _Stop(f"conditions(): raised {_why(exc)}; return a dict name -> Condition") from None
    if not isinstance(conditions, dict) or not all(isinstance(c, Condition) for c in conditions.values()):
        raise _Stop("conditions(): expected a dict name -> domains.base.Condition")
    if "unassisted" not in conditions:
        problems.append(
            "conditions(): no 'unassisted' condition; add the baseline (assistant.base.Unassisted passes the ambient observation through)"
        )
    family = plugin.user_model
    learning = [n for n, c in conditions.items() if c.learns]
    if family is not None and not isinstance(family, UserModelFamily):
        problems.append(f"user_model: a {type(family).__name__}, not a domains.base.UserModelFamily; return one (or None)")
    if learning and family is None:
        problems.append(f"conditions(): {', '.join(learning)} learn(s) but user_model is None; give a UserModelFamily or set learns=False")
    users = plugin.simulated_users()
    if not users:
        problems.append("simulated_users(): none; add at least one SimulatedUser so studies can be dry-run")
    elif plugin.default_user not in users:
        problems.append(f"default_user: {plugin.default_user!r} is not one of simulated_users() ({', '.join(users)}); name one of them")
    for name, user in users.items():
        try:
            user.Options()
        except ValidationError as exc:
            problems.append(f"simulated_users()[{name!r}].Options: the defaults do not validate ({_why(exc)}); give every field a default")
    return users


def _user(plugin: DomainPlugin, users: dict, name: str | None, opts, seed: int):
    spec = users[name or plugin.default_user]
    return spec.make(opts, spec.Options(), np.random.default_rng(seed))


def _assistant(plugin: DomainPlugin, condition: str, opts, seed: int):
    cond = plugin.conditions()[condition]
    model = None
    family = plugin.user_model
    if cond.learns and family is not None:  # (a learning condition without a family is a problem of its own)
        model = family.load(family.initial(opts), opts)
    return cond.make(AssistantContext(opts, np.random.default_rng(seed), model))


def _check_env_and_episode(plugin: DomainPlugin, opts, users: dict, problems: list[str]):
    from gymnasium.utils.env_checker import check_env

    try:
        env = plugin.make_env(opts)
    except Exception as exc:  # noqa: BLE001
        raise _Stop(f"make_env(options): raised {_why(exc)}") from None
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            check_env(env.unwrapped, skip_render_check=True)
        problems += [f"env: gymnasium's check_env warns: {' '.join(str(w.message).split())[:200]}" for w in caught]
    except Exception as exc:  # noqa: BLE001
        problems.append(f"env: gymnasium's check_env fails: {_why(exc)}; fix the env's spaces, reset or step")
    try:
        obs, info = env.reset(seed=1, options=plugin.reset_options(opts, True))
        screen = plugin.make_screen(opts, True)
        screen.bind(env)
        screen.reset(info.get("task"))
        frame = np.asarray(screen.frame(_assistant(plugin, "unassisted", opts, 0).reset(obs, info)))
        if frame.dtype != np.uint8 or frame.ndim != 3 or frame.shape[2] != 3 or min(frame.shape[:2]) < 16:
            problems.append(f"make_screen(...).frame: got {frame.dtype} {frame.shape}; expected an RGB image, uint8 [H, W, 3]")
    except Exception as exc:  # noqa: BLE001
        problems.append(f"screen: drawing the first frame raised {_why(exc)}")
    finally:
        env.close()
    if not users or plugin.default_user not in users or "unassisted" not in plugin.conditions():
        return None
    env = plugin.make_env(opts)
    try:
        episode = run_episode(
            env,
            _assistant(plugin, "unassisted", opts, 0),
            _user(plugin, users, None, opts, 0),
            seed=2,
            options=plugin.reset_options(opts, False),
            measure=plugin.measures,
        )
    except Exception as exc:  # noqa: BLE001
        raise _Stop(f"episode: an unassisted episode with the default simulated user raised {_why(exc)}") from None
    finally:
        env.close()
    codec = plugin.codec
    for t, step in enumerate(episode.steps[:10]):
        for what in ("ambient", "shown"):
            try:
                stored = json.loads(json.dumps(codec.encode(getattr(step, what))))
                again = json.loads(json.dumps(codec.encode(codec.decode(stored))))
            except (TypeError, ValueError) as exc:
                problems.append(
                    f"codec: the {what} observation of step {t} does not go through JSON ({_why(exc)}); "
                    "make encode return JSON-friendly values"
                )
                return episode
            if json.dumps(again, sort_keys=True) != json.dumps(stored, sort_keys=True) or not codec.same(stored, getattr(step, what)):
                problems.append(
                    f"codec: the {what} observation of step {t} does not round-trip (encode -> JSON -> decode -> encode differs); "
                    "make decode the inverse of encode and same() compare them"
                )
                return episode
    try:
        json.dumps([s.measures for s in episode.steps])
        summary = plugin.episode_measures([json.loads(json.dumps(s.measures)) for s in episode.steps])
        if not all(isinstance(v, float) for v in summary.values()):
            problems.append(f"episode_measures: expected floats, got {summary}; return float values")
        unknown = set(plugin.analysis.measures or ()) - set(summary)
        if unknown:
            problems.append(f"analysis.measures: {', '.join(sorted(unknown))} not among episode_measures' keys ({', '.join(summary)})")
    except (TypeError, ValueError) as exc:
        problems.append(f"measures: not JSON-friendly or episode_measures failed ({_why(exc)}); return plain numbers and bools")
    for name in users:  # every simulated user plays a few steps
        try:
            _smoke(plugin, opts, "unassisted", _user(plugin, users, name, opts, 1), seed=3)
        except Exception as exc:  # noqa: BLE001
            problems.append(f"simulated_users()[{name!r}]: an episode raised {_why(exc)}")
    for name in plugin.conditions():  # and every condition's assistant
        try:
            outside = _smoke(plugin, opts, name, _user(plugin, users, None, opts, 2), seed=4)
        except Exception as exc:  # noqa: BLE001
            problems.append(f"conditions()[{name!r}]: an episode with the initial user model raised {_why(exc)}")
            continue
        if outside:
            problems.append(
                f"conditions()[{name!r}]: showed observations outside admissible(options, info) at steps {outside}; "
                "choose among the admissible ones"
            )
    return episode


def _check_task_question(plugin: DomainPlugin, opts, episode, users: dict, problems: list[str]) -> None:
    try:
        q = plugin.task_question(episode.task, np.random.default_rng(0), opts)
    except Exception as exc:  # noqa: BLE001
        problems.append(f"task_question: raised {_why(exc)}")
        return
    if q is None:
        return
    if not isinstance(q, TaskQuestion) or len(q.options) != len(q.values) or len(q.options) < 2:
        problems.append("task_question: expected a TaskQuestion with as many options as values (at least two), or None for a fixed task")
        return
    if episode.task not in q.values:
        problems.append(f"task_question: the episode's task {episode.task!r} is not among the values {q.values!r}; include it")
        return
    answer = _user(plugin, users, None, opts, 0)
    answer.reset(episode.task)
    try:
        q.task_for(answer.answer_task(q))
    except (ValueError, TypeError) as exc:
        problems.append(f"simulated_users()[{plugin.default_user!r}].answer_task: not an option index ({_why(exc)})")
    json.dumps(q.values)


def _check_belief_view(plugin: DomainPlugin, opts, problems: list[str]) -> None:
    for name in plugin.conditions():
        env = plugin.make_env(opts)
        try:
            obs, info = env.reset(seed=5, options=plugin.reset_options(opts, False))
            assistant = _assistant(plugin, name, opts, 3)
            assistant.reset(obs, info)
            beliefs = assistant.beliefs()
            if beliefs is None:
                continue
            own, predicted = beliefs
            image = plugin.draw_beliefs(opts, own, predicted, info)
            if image is not None:
                image = np.asarray(image)
                if image.dtype != np.uint8 or image.ndim != 3 or image.shape[2] != 3:
                    problems.append(f"draw_beliefs: got {image.dtype} {image.shape} for {name}; expected RGB uint8 [H, W, 3] or None")
            return
        except Exception as exc:  # noqa: BLE001
            problems.append(f"draw_beliefs: raised {_why(exc)} for the {name} condition's beliefs")
            return
        finally:
            env.close()


def minimal_protocol(plugin: DomainPlugin, opts) -> dict:
    """The smallest study that exercises the platform: an unassisted episode, then (where
    the domain learns) a fit on it and an episode of the first learning condition."""
    blocks: list[dict[str, Any]] = [{"name": "base", "conditions": ["unassisted"], "episodes": 1}]
    learning = plugin.learning_conditions()
    if learning:
        blocks.append({"name": "learn", "conditions": [learning[0]], "episodes": 1, "retrain": {"data_blocks": ["base"]}})
    return {
        "name": f"check-{plugin.name}",
        "domain": plugin.name,
        "seed": 3,
        "instructions": "check-domain",
        "options": json.loads(opts.model_dump_json()),
        "blocks": blocks,
    }


def _check_study_and_replay(plugin: DomainPlugin, opts, problems: list[str]) -> None:
    from domains.registry import DomainNotAvailable, get_plugin
    from sessions.protocol import ProtocolError, parse_protocol
    from sessions.run.replay import replay
    from sessions.run.runner import Study
    from sessions.run.simulate import run_participants
    from sessions.store import Store

    try:
        registered = get_plugin(plugin.name)
    except DomainNotAvailable as exc:
        problems.append(
            f"entry point: {exc}; declare NAME = 'package.module:PLUGIN' in the entry-point group ase_study.domains and install the package"
        )
        return
    if type(registered) is not type(plugin):
        problems.append(f"entry point: {plugin.name!r} is declared by another plugin ({type(registered).__name__}); rename one")
        return
    try:
        protocol = parse_protocol(yaml.safe_dump(minimal_protocol(plugin, opts)), f"<check-domain {plugin.name}>")
    except ProtocolError as exc:
        problems += [f"protocol: {line}" for line in exc.errors]
        return
    with tempfile.TemporaryDirectory(prefix="check-domain-") as tmp:
        store = Store(Path(tmp) / "check.sqlite")
        try:
            study = Study(protocol, store)
            try:
                run_participants(study, 1, progress=False)
            finally:
                study.retrainer.shutdown()
            episodes = store.read.episodes(status="finished")
            if len(episodes) != len(protocol.blocks):
                problems.append(f"study: {len(episodes)} of {len(protocol.blocks)} episodes finished")
            if len(protocol.blocks) > 1 and episodes and episodes[-1]["model_version_id"] is None:
                problems.append("study: the learning episode ran without a fitted user model; fit must return a ModelVersion")
            for r in replay(store.read):
                if not r.ok:
                    detail = r.error or f"shown observation differs at steps {r.mismatches[:10]}"
                    problems.append(
                        f"replay: episode {r.episode_id} does not reproduce ({detail}); draw every random number "
                        "from the env's np_random, the assistant's ctx.rng or the user's rng"
                    )
        except Exception as exc:  # noqa: BLE001
            problems.append(f"study: a one-participant simulated study raised {_why(exc)}")
        finally:
            store.close()


def format_problems(name: str, problems: list[str]) -> str:
    if not problems:
        return f"{name}: ok"
    return "\n".join([f"{name}: {len(problems)} problem{'s' if len(problems) > 1 else ''}", *(f"  - {p}" for p in problems)])
