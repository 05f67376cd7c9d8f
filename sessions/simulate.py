"""Simulated participants: dry runs of a protocol, and ``ase-study simulate <domain>``.

A simulation is a study with simulated participants: the protocol runs through the same
`SessionRunner`, store and retraining that serve people, then `sessions.analysis` reads
the store back and the domain's `Simulation.report` says what it found.
"""

from __future__ import annotations

import argparse
import contextlib
from pathlib import Path
from typing import Any

import yaml
from tqdm import tqdm

from domains.base import DomainOptions, DomainPlugin, Simulation
from domains.registry import get_plugin
from sessions.analysis import StudyAnalysis, finite_or_none
from sessions.batch import batches, run_batched
from sessions.protocol import (
    Protocol,
    parse_protocol,
    protocol_argument,
    protocol_data,
    read_protocol_text,
    shipped_protocol,
    validate_protocol,
)
from sessions.runner import SessionRunner, Study
from sessions.simulated import SimulatedParticipant
from sessions.store import Store


def run_participants(study: Study, participants: int, *, pace: float = 0.0, progress: bool | None = None,
                     prefix: str = "sim", batched: bool = True) -> dict:
    """Run (or resume) ``participants`` simulated participants ``<prefix>-000``, ``-001``, ...

    They are flagged as simulated in the store. Participants already finished are skipped;
    an unfinished one resumes at its first unfinished episode; one that another run holds
    (its lease is live) is refused with `LeaseHeld`. Background fits are waited for before
    each episode (`SessionRunner` ``wait_for_retraining``). Returns counts for a summary line.

    Where the domain steps episodes together (`DomainPlugin.run_batch`) and no ``pace``
    slows the run down to watch it, the participants run together (`sessions.batch`),
    to the same store; ``batched=False`` runs them one by one anyway.
    """
    store = study.store
    if batched and not pace and batches(study):
        counts = run_batched(study, participants, prefix=prefix, progress=progress)
    else:
        counts = _run_one_by_one(study, participants, pace=pace, progress=progress, prefix=prefix)
    study.retrainer.wait_idle()
    store.check_file()
    prefixed = [p["id"] for p in store.participants(study.study_id, simulated=True) if p["pid"].startswith(f"{prefix}-")]
    episodes: dict[str, int] = {}
    for ep in store.episodes():
        if ep["participant_id"] in prefixed:
            episodes[ep["status"]] = episodes.get(ep["status"], 0) + 1
    return {**counts, "episodes": episodes}


def _run_one_by_one(study: Study, participants: int, *, pace: float, progress: bool | None, prefix: str) -> dict:
    """Each participant through its own `SessionRunner`, one after the other."""
    store = study.store
    ran = resumed = skipped = 0
    name = study.protocol.name
    for k in tqdm(range(participants), desc=f"{name} participants", disable=None if progress is None else not progress):
        pid = f"{prefix}-{k:03d}"
        existing = store.participant(study.study_id, pid)
        if existing and existing["status"] == "finished":
            skipped += 1
            continue
        runner = SessionRunner(study, pid, SimulatedParticipant(study, existing["idx"] if existing else k, pace),
                               wait_for_retraining=True, simulated=True)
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
        row = store.study(study_name)
        real = store.participants(row["id"], simulated=False) if row else []
        if real:
            raise ValueError(f"{store.path} holds {len(real)} real participant(s) of study {study_name!r}; a dry run must "
                             f"not join it: use another --db, or --study NAME to run the dry run as a separate study")
        yield store
    except BaseException:
        if not store.memory and not store.query("SELECT 1 FROM participants LIMIT 1"):
            store.close()
            store.discard()
        raise
    finally:
        store.close()


def simulate_study(protocol_path: str | Path, participants: int, db: str | Path, progress: bool | None = None,
                   pace: float = 0.0, pid_prefix: str = "sim", study_name: str | None = None) -> dict:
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
def simulation_of(plugin: DomainPlugin) -> Simulation:
    """The domain's `Simulation`; a one-line error for a domain that has none."""
    if plugin.simulation is None:
        raise ValueError(f"domain {plugin.name!r} has no simulation")
    return plugin.simulation


def add_simulation_arguments(parser: argparse.ArgumentParser, plugin: DomainPlugin) -> None:
    sim = simulation_of(plugin)
    sim.add_arguments(parser)
    parser.add_argument("--protocol", default=None, type=protocol_argument,
                        help=f"simulation protocol, a file or a shipped protocol's name (default {sim.protocol}); "
                        "the flags above apply to it")
    parser.add_argument("--db", default=None, help="keep the store here (default: an in-memory one)")


def simulation_protocol(plugin: DomainPlugin, args: argparse.Namespace) -> tuple[Protocol, str]:
    """The simulation's protocol (the shipped one or ``--protocol``) with the flags applied,
    validated; and its YAML text as stored with the study."""
    sim = simulation_of(plugin)
    path = Path(args.protocol) if args.protocol else shipped_protocol(sim.protocol)
    data = sim.configure(protocol_data(read_protocol_text(path), path), args)
    return validate_protocol(data, path), yaml.safe_dump(data, sort_keys=False)


def simulate(plugin: DomainPlugin, args: argparse.Namespace, progress: bool | None = None) -> dict:
    """Run the domain's simulation protocol with simulated participants and report it."""
    sim = simulation_of(plugin)
    protocol, text = simulation_protocol(plugin, args)
    with dry_run_store(args.db or ":memory:", protocol.name, batch_steps=True) as store:
        study = Study(protocol, store, text)
        try:
            run_participants(study, sim.participants(args), progress=progress)
        finally:
            study.retrainer.shutdown()
        return finite_or_none(sim.report(StudyAnalysis(store, protocol.name)))


def run_simulation(domain: str, argv: list[str] | None = None, progress: bool | None = False) -> dict:
    """``ase-study simulate <domain> ARGV...`` as a function: the report dict (tests, notebooks)."""
    plugin = get_plugin(domain)
    parser = argparse.ArgumentParser(prog=f"ase-study simulate {domain}")
    add_simulation_arguments(parser, plugin)
    return simulate(plugin, parser.parse_args(argv or []), progress=progress)
