"""Simulated participants: dry runs of a protocol, and ``ase-study simulate <domain>``.

A simulation is a study with simulated participants: the protocol runs through the same
`SessionRunner`, store and retraining that serve people, then `sessions.analysis` reads
the store back and `sessions.analysis.simulation_report` reports it as the domain's `Simulation`
declares.
"""

from __future__ import annotations

import argparse
import contextlib
from pathlib import Path

import yaml
from pydantic import BaseModel, Field

from assistant.progress import progress_bar
from domains.base import DomainPlugin, SimulateValues, Simulation
from domains.registry import get_plugin
from sessions.analysis.simulation_report import simulation_of, simulation_report
from sessions.analysis.study import StudyAnalysis
from sessions.protocol import (
    MAX_BLOCK_EPISODES,
    MAX_SEED,
    Protocol,
    ProtocolError,
    parse_protocol,
    protocol_argument,
    protocol_data,
    read_protocol_text,
    shipped_protocol,
    validate_protocol,
)
from sessions.run.batch import batches, run_batched
from sessions.run.flags import add_field_flag, arg_type, check, describe, flag_name, flaggable, given, parse
from sessions.run.runner import SessionRunner, Study
from sessions.run.simulated import SimulatedParticipant
from sessions.store import Store


def run_participants(
    study: Study, participants: int, *, pace: float = 0.0, progress: bool | None = None, prefix: str = "sim", batched: bool = True
) -> dict:
    """Run (or resume) ``participants`` simulated participants ``<prefix>-000``, ``-001``, ...

    They are flagged as simulated in the store. Participants already finished are skipped;
    an unfinished one resumes at its first unfinished episode; one that another run holds
    (its lease is live) is refused with `LeaseHeld`. Background fits are waited for before
    each episode (`SessionRunner` ``wait_for_retraining``). Returns counts for a summary line.

    Where the domain steps episodes together (`DomainPlugin.run_batch`) and no ``pace``
    slows the run down to watch it, the participants run together (`sessions.run.batch`),
    to the same store; ``batched=False`` runs them one by one anyway.
    """
    store = study.store
    if batched and not pace and batches(study):
        counts = run_batched(study, participants, prefix=prefix, progress=progress)
    else:
        counts = _run_one_by_one(study, participants, pace=pace, progress=progress, prefix=prefix)
    study.retrainer.wait_idle()
    store.check_file()
    prefixed = [p["id"] for p in store.read.participants(study.study_id, simulated=True) if p["pid"].startswith(f"{prefix}-")]
    episodes: dict[str, int] = {}
    for ep in store.read.episodes():
        if ep["participant_id"] in prefixed:
            episodes[ep["status"]] = episodes.get(ep["status"], 0) + 1
    return {**counts, "episodes": episodes}


def _run_one_by_one(study: Study, participants: int, *, pace: float, progress: bool | None, prefix: str) -> dict:
    """Each participant through its own `SessionRunner`, one after the other."""
    store = study.store
    ran = resumed = skipped = 0
    name = study.protocol.name
    for k in progress_bar(range(participants), desc=f"{name} participants", show=progress):
        pid = f"{prefix}-{k:03d}"
        existing = store.read.participant(study.study_id, pid)
        if existing and existing["status"] == "finished":
            skipped += 1
            continue
        runner = SessionRunner(
            study, pid, SimulatedParticipant(study, existing["idx"] if existing else k, pace), wait_for_retraining=True, simulated=True
        )
        resumed += bool(existing)
        runner.run()
        ran += 1
    return {"ran": ran, "resumed": resumed, "skipped": skipped}


@contextlib.contextmanager
def dry_run_store(db: str | Path, study_name: str, batch_steps: bool = False):
    """The store of a dry run: refused when real participants of ``study_name`` are in it
    (a dry run must not join a live study); removed again when the run fails before its
    first participant was written (a failed start leaves no database behind)."""
    store = Store(db, batch_steps=batch_steps)
    try:
        row = store.read.study(study_name)
        real = store.read.participants(row["id"], simulated=False) if row else []
        if real:
            raise ValueError(
                f"{store.path} holds {len(real)} real participant(s) of study {study_name!r}; a dry run must "
                f"not join it: use another --db, or --study NAME to run the dry run as a separate study"
            )
        yield store
    except BaseException:
        if not store.conn.memory and not store.read.query("SELECT 1 FROM participants LIMIT 1"):
            store.close()
            store.discard()
        raise
    finally:
        store.close()


def simulate_study(
    protocol_path: str | Path,
    participants: int,
    db: str | Path,
    progress: bool | None = None,
    pace: float = 0.0,
    pid_prefix: str = "sim",
    study_name: str | None = None,
) -> dict:
    """A dry run of a protocol file (``ase-study simulate-study``); ``pace`` seconds per
    simulated step slow it down to watch it live. ``study_name`` runs it as a study of
    that name instead of the protocol's (a dry run beside a live study on one database)."""
    path = Path(protocol_path)
    text = read_protocol_text(path)
    protocol = parse_protocol(text, path)
    if study_name is not None:
        protocol = protocol.model_copy(update={"name": study_name})
    with dry_run_store(db, protocol.name) as store:
        study = Study(protocol, store, text)
        try:
            return run_participants(study, participants, pace=pace, progress=progress, prefix=pid_prefix)
        finally:
            study.retrainer.shutdown()


# -- ase-study simulate <domain> -----------------------------------------------------------
OPTION, USER, FLAG = "option:", "user:", "flag:"  # where parsed flags are kept, by kind


class RunFlags(BaseModel):
    """The flags every simulation has (the rest come from the domain's models)."""

    episodes: int = Field(ge=1, le=MAX_BLOCK_EPISODES)
    seed: int | None = Field(None, ge=0, le=MAX_SEED)


def _user_flags(plugin: DomainPlugin) -> dict[str, tuple[object, str]]:
    """Every option of every simulated user -> (a field to parse it as, the merged help:
    each user's description and default, grouped where users agree)."""
    fields: dict[str, list] = {}
    for user, spec in plugin.simulated_users().items():
        for name, f in flaggable(spec.Options).items():
            fields.setdefault(name, []).append((user, f))
    users = list(plugin.simulated_users())
    out = {}
    for name, owners in fields.items():
        groups: dict[str, list[str]] = {}
        for user, f in owners:
            groups.setdefault(describe(f), []).append(user)
        if len(groups) == 1 and len(owners) == len(users):
            text = next(iter(groups))
        else:
            text = "; ".join(f"--user {', '.join(us)}: {h}" for h, us in groups.items())
        out[name] = (owners[0][1], text)
    return out


def default_protocol(sim: Simulation) -> Path:
    """``Simulation.protocol``: a YAML file's path (a domain in its own package ships its
    own), or the name of one in ``protocols/``."""
    return Path(sim.protocol) if _is_file(sim) else shipped_protocol(sim.protocol)


def _is_file(sim: Simulation) -> bool:
    return sim.protocol.endswith((".yaml", ".yml"))


def _shown(sim: Simulation) -> str:
    return sim.protocol if _is_file(sim) else f"the shipped {sim.protocol}"


def _defaults(sim: Simulation) -> dict:
    """The default protocol's data, for the help's defaults ({} when it does not read: the
    run names the problem, the other domains' flags still build)."""
    try:
        data = yaml.safe_load(default_protocol(sim).read_text())
    except (OSError, yaml.YAMLError, ProtocolError):
        return {}
    return data if isinstance(data, dict) else {}


def add_simulation_arguments(parser: argparse.ArgumentParser, plugin: DomainPlugin) -> None:
    """The flags of ``simulate <domain>``, all made from the domain's declarations."""
    sim = simulation_of(plugin)
    shipped = _defaults(sim)
    spec = shipped.get("simulated_user") or {}
    spec = spec if isinstance(spec, dict) else {}
    default_user = spec.get("name") or plugin.default_user
    users = plugin.simulated_users()
    taken = {"--episodes", "--seed", "--user", "--protocol", "--db", "--json", "-h", "--help"}
    parser.add_argument(
        "--episodes", type=arg_type(int), default=sim.episodes, help=f"episodes per condition in every block (default {sim.episodes})"
    )
    parser.add_argument(
        "--seed", type=arg_type(int), default=argparse.SUPPRESS, help=f"the study's seed (default {shipped.get('seed', 0)}, the protocol's)"
    )
    if users:
        parser.add_argument(
            "--user",
            choices=tuple(users),
            default=argparse.SUPPRESS,
            help="simulated user: " + "; ".join(f"{n}: {u.description}" for n, u in users.items()) + f" (default {default_user})",
        )

    def add(flag: str, dest: str, f, text: str) -> None:
        if flag not in taken:  # a field whose flag is taken (by a generic flag or an earlier field) gets none
            taken.add(flag)
            add_field_flag(parser, flag, dest, f, text)

    for name, f in flaggable(sim.Flags).items():
        add(flag_name(name), FLAG + name, f, describe(f))
    for name, (f, text) in _user_flags(plugin).items():
        add(flag_name(name, "user-"), USER + name, f, text)
    options = shipped.get("options")
    defaults: dict = options if isinstance(options, dict) else {}
    for name, f in flaggable(plugin.Options).items():
        if name not in sim.exclude:
            add(flag_name(name), OPTION + name, f, describe(f, defaults.get(name, ...)))
    parser.add_argument(
        "--protocol",
        default=None,
        type=protocol_argument,
        help=f"simulation protocol, a file or a shipped protocol's name (default {_shown(sim)}); the flags above apply to it",
    )
    parser.add_argument("--db", default=None, help="keep the store here (default: an in-memory one)")


def simulation_parser(plugin: DomainPlugin) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog=f"ase-study simulate {plugin.name}")
    add_simulation_arguments(parser, plugin)
    return parser


def simulation_values(plugin: DomainPlugin, args: argparse.Namespace) -> SimulateValues:
    """The parsed flags, validated by their models (a refusal names the flag)."""
    run = parse(
        RunFlags,
        {"episodes": args.episodes, **({"seed": args.seed} if "seed" in args else {})},
        {"episodes": "--episodes", "seed": "--seed"},
    )
    flags = given(args, FLAG)
    return SimulateValues(
        episodes=run.episodes,
        seed=run.seed,
        user=getattr(args, "user", None),
        options=given(args, OPTION),
        user_options=given(args, USER),
        flags=parse(simulation_of(plugin).Flags, flags, {k: flag_name(k) for k in flags}),
    )


def configure_simulation(plugin: DomainPlugin, data: dict, values: SimulateValues) -> dict:
    """The flags onto a simulation protocol's data (the parsed YAML): ``--seed``, the option
    flags onto ``options``, ``--episodes`` per condition of every block, the simulated user
    (the protocol's with its options; another ``--user`` starts from that user's defaults)
    with ``--user-*`` on top; then the domain's `Simulation.configure`."""
    if values.seed is not None:
        data["seed"] = values.seed
    options = {**dict(data.get("options") or {}), **values.options}
    check(plugin.Options, options, {k: flag_name(k) for k in values.options})
    data["options"] = options
    for block in data.get("blocks") or []:
        block["episodes"] = values.episodes * len(block.get("conditions") or [None])
    spec = dict(data.get("simulated_user") or {})
    protocol_user = spec.get("name") or plugin.default_user
    name = values.user or protocol_user
    if name != protocol_user:
        spec = {}
    user_options = {**dict(spec.get("options") or {}), **values.user_options}
    users = plugin.simulated_users()
    if name in users:
        model = users[name].Options
        for key in values.user_options:
            if key not in model.model_fields:
                raise ValueError(
                    f"{flag_name(key, 'user-')} is not an option of --user {name} (its options: {', '.join(model.model_fields) or 'none'})"
                )
        check(model, user_options, {k: flag_name(k, "user-") for k in values.user_options})
    data["simulated_user"] = {**spec, "name": name, "options": user_options}
    configure = simulation_of(plugin).configure
    return (configure(data, values) or data) if configure else data


def simulation_protocol(plugin: DomainPlugin, args: argparse.Namespace) -> tuple[Protocol, str]:
    """The simulation's protocol (the shipped one or ``--protocol``) with the flags applied,
    validated; and its YAML text as stored with the study."""
    values = simulation_values(plugin, args)
    path = Path(args.protocol) if args.protocol else default_protocol(simulation_of(plugin))
    data = configure_simulation(plugin, protocol_data(read_protocol_text(path), path), values)
    return validate_protocol(data, path), yaml.safe_dump(data, sort_keys=False)


def simulate(plugin: DomainPlugin, args: argparse.Namespace, progress: bool | None = None) -> dict:
    """Run the domain's simulation protocol with simulated participants and report it."""
    protocol, text = simulation_protocol(plugin, args)
    with dry_run_store(args.db or ":memory:", protocol.name, batch_steps=True) as store:
        study = Study(protocol, store, text)
        try:
            run_participants(study, 1, progress=progress)
        finally:
            study.retrainer.shutdown()
        return simulation_report(plugin, StudyAnalysis(store.read, protocol.name))


def run_simulation(domain: str, argv: list[str] | None = None, progress: bool | None = False) -> dict:
    """``ase-study simulate <domain> ARGV...`` as a function: the report dict (tests, notebooks)."""
    plugin = get_plugin(domain)
    return simulate(plugin, simulation_parser(plugin).parse_args(argv or []), progress=progress)
