"""`ase-study`: the one command line of the platform.

Each subcommand is small and loads what it needs lazily, so ``ase-study simulate`` never
imports the web server and ``--help`` is instant.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import sqlite3
import sys
import traceback
from pathlib import Path
from typing import Annotated

from pydantic import AfterValidator, Field

from domains.registry import DomainNotAvailable, get_plugin, loadable_domains
from sessions.protocol import MAX_SEED
from sessions.run.flags import arg_type, count
from study_app import __version__


class _Parser(argparse.ArgumentParser):
    """argparse, with every refusal on one line (usage stays in ``--help``)."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _check(test, message: str = ""):
    """A validator for `arg_type`: refuses a value ``test`` finds wrong (``message``: the
    whole refusal; empty: "expected <words>, got <text>")."""

    def check(value):
        if not test(value):
            raise ValueError(message.format(value=value))
        return value

    return AfterValidator(check)


def _valid_pid_prefix(text: str) -> bool:
    from sessions.protocol import valid_pid

    return valid_pid(f"{text}-000")


_port = arg_type(Annotated[int, Field(ge=0, le=65535)], "a port number 0-65535")
_count = count
_seconds = arg_type(Annotated[float, Field(ge=0, allow_inf_nan=False)], "seconds (a finite number >= 0)")
_pid_prefix = arg_type(Annotated[str, _check(_valid_pid_prefix)], "letters, digits, - _ . (a participant id prefix)")
_study_name = arg_type(Annotated[str, _check(str.strip)], "a study name")


def _cmd_simulate(args: argparse.Namespace) -> int:
    from sessions.analysis.simulation_report import format_simulation
    from sessions.run.simulate import simulate

    plugin = get_plugin(args.domain)
    result = simulate(plugin, args)
    print(json.dumps(result) if args.json else format_simulation(plugin, result))
    return 0


def _cmd_sweep(args: argparse.Namespace) -> int:
    from sessions.extras import require_ray
    from sessions.run.sweep import run_sweep

    require_ray(args.workers, args.ray_address)
    plugin = get_plugin(args.domain)
    result = run_sweep(plugin, args)
    print(json.dumps(result) if args.json else plugin.sweep_command.format(result))
    return 0


TRAIN = "train:"  # where the parsed flags of `train <domain>` are kept


def _cmd_train(args: argparse.Namespace) -> int:
    from sessions.run.flags import options_from

    command = get_plugin(args.domain).train_command
    result = command.run(options_from(command.Options, args, TRAIN))
    print(json.dumps(result) if args.json else "\n".join(f"{k}: {v}" for k, v in result.items()))
    return 0


DEFAULT_DB = "ase-study.sqlite"


def _cmd_domains(args: argparse.Namespace) -> int:
    """Every installed domain (entry-point group ``ase_study.domains``), and those that do not load."""
    from domains.registry import available_domains, broken_domains, domain_entry

    broken = broken_domains()
    rows = []
    for name in available_domains():
        entry = domain_entry(name)
        row = {"name": name, "entry_point": entry.value, "distribution": entry.distribution, "version": entry.version}
        if name in broken:
            row["error"] = broken[name]
        else:
            plugin = get_plugin(name)
            row.update(description=plugin.description, env_id=plugin.env_id, conditions=list(plugin.condition_names()))
        rows.append(row)
    if args.json:
        print(json.dumps(rows, indent=2))
    else:
        for row in rows:
            source = f"{row['distribution']} {row['version']}" if row["distribution"] else row["entry_point"]
            if "error" in row:
                print(f"{row['name']:<12} BROKEN  {row['error']}")
            else:
                print(f"{row['name']:<12} {row['env_id']:<24} {source:<22} {row['description']}")
    for name in broken:
        print(f"ase-study domains: error: {broken[name]}", file=sys.stderr)
    return 1 if broken else 0


def _cmd_protocol_check(args: argparse.Namespace) -> int:
    from sessions.protocol import ProtocolError, load_protocol

    ok = True
    for path in args.files:
        try:
            p = load_protocol(path)
        except ProtocolError as exc:
            ok = False
            for line in exc.errors:
                print(line, file=sys.stderr)
            continue
        episodes = sum(b.episodes for b in p.blocks)
        print(f"{path}: ok ({p.domain}, {len(p.blocks)} blocks, {episodes} episodes per participant)")
    return 0 if ok else 1


def _cmd_protocols(args: argparse.Namespace) -> int:
    from sessions.protocol.scaffold import format_protocols, list_protocols

    rows = list_protocols()
    print(json.dumps(rows) if args.json else format_protocols(rows))
    return 0


def _cmd_init(args: argparse.Namespace) -> int:
    from sessions.protocol.scaffold import init_study

    files = init_study(args.folder, args.source)
    print(f"{args.folder}: wrote {', '.join(f.name for f in files)}; next: cd {args.folder} && ase-study protocol check protocol.yaml")
    return 0


def _cmd_protocol_plan(args: argparse.Namespace) -> int:
    from sessions.protocol import load_protocol
    from sessions.protocol.schedule import format_plan

    print(format_plan(load_protocol(args.file), args.participants))
    return 0


def _runnable_protocol(path: str):
    """Load a protocol and refuse, clearly, one whose domain cannot run yet."""
    from sessions.protocol import load_protocol

    protocol = load_protocol(path)
    get_plugin(protocol.domain)  # raises DomainNotAvailable for a domain that does not load
    return protocol


def _cmd_serve(args: argparse.Namespace) -> int:
    from sessions.protocol import shipped_protocol
    from study_app.app import StudyApp, serve_forever

    path = args.protocol or str(shipped_protocol("gridnav"))
    _runnable_protocol(path)
    app = StudyApp(
        path,
        args.db,
        host=args.host,
        port=args.port,
        token=args.token,
        require_start=args.require_start,
        reconnect_grace_s=args.reconnect_grace,
        public_url=args.public_url,
    )
    serve_forever(app)  # raises when the database vanished while serving
    return 0


def _is_base_url(text: str) -> bool:
    from urllib.parse import urlsplit

    parts = urlsplit(text)
    return (
        parts.scheme in ("http", "https")
        and bool(parts.netloc)
        and not parts.query
        and not parts.fragment
        and not any(c.isspace() for c in text)
    )


_base_url = arg_type(
    Annotated[str, _check(_is_base_url), AfterValidator(lambda t: t if t.endswith("/") else t + "/")],
    "the study's address, http(s)://HOST[:PORT]/[PATH/] without ? or #",
)


def _cmd_links(args: argparse.Namespace) -> int:
    """One signed link per participant, from the study's key in the store (made on first use)."""
    from sessions.protocol import read_protocol_text
    from sessions.store import Store
    from study_app.links import LinkSigner

    protocol = _runnable_protocol(args.protocol)
    if protocol.links != "signed":
        raise ValueError(
            f"{args.protocol}: links: {protocol.links} gives no links to hand out; signed links need 'links: signed' (the default)"
        )
    ids = list(protocol.participants or [])[: args.participants]
    if len(ids) < args.participants:
        if protocol.participants:
            raise ValueError(
                f"{args.protocol}: participants lists {len(protocol.participants)} ids; --participants {args.participants} asks for more"
            )
        width = max(2, len(str(args.participants)))
        ids = [f"P{i:0{width}d}" for i in range(1, args.participants + 1)]
    store = Store(args.db)
    try:
        study_id = store.ensure_study(protocol.name, protocol.domain, protocol.seed, read_protocol_text(args.protocol))
        signer = LinkSigner(store.link_key(study_id), protocol.name)
    except BaseException:
        store.close()
        store.discard()
        raise
    store.close()
    for pid in ids:
        print(f"{pid}\t{signer.url(args.base_url, pid)}")
    return 0


def _cmd_simulate_study(args: argparse.Namespace) -> int:
    from sessions.run.simulate import simulate_study

    _runnable_protocol(args.protocol)
    summary = simulate_study(args.protocol, args.participants, args.db, pace=args.pace, pid_prefix=args.pid_prefix, study_name=args.study)
    eps = summary["episodes"]
    print(
        f"{args.db}: ran {summary['ran']} participants ({summary['resumed']} resumed, {summary['skipped']} already finished); "
        f"episodes finished {eps.get('finished', 0)}, aborted {eps.get('aborted', 0)}"
    )
    return 0


@contextlib.contextmanager
def _existing_store(path: str):
    """Open an ase-study database read-only (replay, export never create or change one)."""
    from sessions.store import Reader

    store = Reader.open(path)
    try:
        yield store
    finally:
        store.close()


def _cmd_replay(args: argparse.Namespace) -> int:
    from sessions.run.replay import replay, version_notes

    with _existing_store(args.db) as store:
        for note in version_notes(store):
            print(note, file=sys.stderr)
        results = replay(store, args.participant, args.episode)
    bad = [r for r in results if not r.ok]
    for r in bad:
        detail = r.error or f"shown observation differs at steps {r.mismatches[:10]}"
        print(f"MISMATCH episode {r.episode_id} ({r.pid}): {detail}", file=sys.stderr)
    steps = sum(r.steps for r in results)
    print(f"replayed {len(results)} episodes, {steps} steps: {len(results) - len(bad)} reproduced exactly, {len(bad)} mismatched")
    if not results:
        print("nothing to replay (no matching episodes)", file=sys.stderr)
        return 1
    return 1 if bad else 0


def _cmd_export(args: argparse.Namespace) -> int:
    from sessions.store.export import check_export_target, export_store

    check_export_target(args.out)  # before opening anything
    with _existing_store(args.db) as store:
        files = export_store(store, args.out)
    print(f"wrote {len(files)} files to {args.out}")
    return 0


def _cmd_analyze(args: argparse.Namespace) -> int:
    from sessions.analysis.report import build_report
    from sessions.analysis.report_html import write_report
    from sessions.analysis.study import StudyAnalysis
    from sessions.store.export import atomic_folder, check_export_target

    if args.out:
        check_export_target(args.out)
    with _existing_store(args.db) as store:
        analysis = StudyAnalysis(
            store, args.study, args.simulated, include_practice=args.include_practice, include_aborted=args.include_aborted
        )
        report = build_report(analysis)
        if args.out:
            with atomic_folder(args.out) as folder:
                write_report(report, folder, analysis.study["protocol_yaml"])
    if args.json:
        print(json.dumps(report))
    else:
        print(format_report(report))
        if args.out:
            print(f"report: {Path(args.out) / 'report.html'}")
    return 0


def format_report(report: dict) -> str:
    """The report's measures as a short text table."""
    lines = [
        f"{report['study']} ({report['domain']}): {report['participants']} "
        f"{'simulated ' if report['simulated'] else ''}participants, {report['counts']['analysed']} episodes"
    ]
    for m in report["measures"].values():
        cells = ", ".join(f"{c} {m['means'][c]:.3g} ± {m['se'][c] or 0:.2g}" for c in report["conditions"] if m["means"].get(c) is not None)
        a = m.get("anova")
        test = f"; F({a['df'][0]}, {a['df'][1]}) = {a['F']:.2f}, p = {a['p']:.3g}" if a and a.get("F") is not None else ""
        lines.append(f"  {m['label']}: {cells}{test}")
    for p in report["paper"]:
        ours = (p.get("ours") or {}).get("anova") or {}
        mine = f"F({ours['df'][0]}, {ours['df'][1]}) = {ours['F']:.2f}" if ours.get("F") is not None else "-"
        lines.append(
            f"  paper, {p['measure']} ({' vs '.join(p['conditions'])}): F({p['paper']['df'][0]}, "
            f"{p['paper']['df'][1]}) = {p['paper']['F']}; here {mine}"
        )
    return "\n".join(lines)


def _png_path(path: Path) -> Path:
    if path.suffix.lower() != ".png":
        raise ValueError(f"expected a .png file name, got {str(path)!r}")
    if not path.parent.is_dir():
        raise ValueError(f"no folder {str(path.parent)!r} to write {path.name} into")
    if path.is_dir():
        raise ValueError(f"{str(path)!r} is a folder; expected a .png file name")
    return path


_sizes = arg_type(
    Annotated[
        list[int],
        _check(lambda v: min(v) >= 2 and len(set(v)) == len(v), "expected different participant counts of at least 2 each, got {value}"),
    ],
    "participant counts separated by commas (4,8,12,16)",
)
_names = arg_type(Annotated[list[str], _check(all)], "names separated by commas")
_alpha = arg_type(Annotated[float, Field(gt=0, lt=1)], "a significance level between 0 and 1")
_seed = arg_type(Annotated[int, Field(ge=0, le=MAX_SEED)], f"a seed 0-{MAX_SEED}")
_png = arg_type(Annotated[Path, AfterValidator(_png_path)], "a .png file name")


def _cmd_power(args: argparse.Namespace) -> int:
    from sessions.extras import require_ray
    from sessions.run.parallel import TaskFailed
    from sessions.run.power import format_power, plot_power, power_analysis

    require_ray(args.workers, args.ray_address)
    protocol = _runnable_protocol(args.protocol)
    if args.pilot is not None and not Path(args.pilot).is_file():
        raise ValueError(f"--pilot: no database at {args.pilot}")
    try:
        result = power_analysis(
            protocol,
            args.participants,
            args.studies,
            args.seed,
            alpha=args.alpha,
            measures=args.measure,
            conditions=args.conditions,
            workers=args.workers,
            ray_address=args.ray_address,
            pilot=args.pilot,
        )
    except TaskFailed as exc:
        raise ValueError(str(exc)) from exc
    if args.plot:
        plot_power(result, args.plot)
    print(json.dumps(result) if args.json else format_power(result))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="ase-study", description="Assisted-perception user studies (ASE).")
    parser.add_argument("--debug", action="store_true", help="show the Python traceback of an error")
    parser.add_argument("--version", action="version", version=f"ase-study {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    from sessions.protocol import protocol_argument
    from sessions.run.flags import add_model_flags
    from sessions.run.simulate import add_simulation_arguments
    from sessions.run.sweep import add_sweep_arguments

    sim = sub.add_parser("simulate", help="run a domain's simulation protocol with simulated participants (Algorithm 1)")
    dom_sub = sim.add_subparsers(dest="domain", required=True, metavar="DOMAIN")
    train = sub.add_parser("train", help="train a domain's networks and cache the weights")
    train_sub = train.add_subparsers(dest="domain", required=True, metavar="DOMAIN")
    sweep = sub.add_parser("sweep", help="run a domain's simulation over a grid of settings and seeds (e.g. carracing's delays, Q5)")
    sweep_sub = sweep.add_subparsers(dest="domain", required=True, metavar="DOMAIN")
    for name, plugin in loadable_domains().items():  # a broken one is named by `ase-study domains`
        if plugin.simulation is not None:
            p = dom_sub.add_parser(name, help=plugin.description)
            add_simulation_arguments(p, plugin)
            p.add_argument("--json", action="store_true", help="print one JSON object instead of a table")
            p.set_defaults(func=_cmd_simulate)
        if plugin.train_command is not None:
            p = train_sub.add_parser(name, help=plugin.description)
            add_model_flags(p, plugin.train_command.Options, TRAIN)
            p.add_argument("--json", action="store_true", help="print one JSON object")
            p.set_defaults(func=_cmd_train)
        if plugin.sweep_command is not None:
            p = sweep_sub.add_parser(name, help=plugin.description)
            add_sweep_arguments(p, plugin, _count)
            p.add_argument("--json", action="store_true", help="print one JSON object instead of a table")
            p.set_defaults(func=_cmd_sweep)
    doms = sub.add_parser("domains", help="list the installed domains (exit 1 when one of them does not load)")
    doms.add_argument("--json", action="store_true", help="print one JSON list")
    doms.set_defaults(func=_cmd_domains)
    protos = sub.add_parser("protocols", help="list the shipped protocols (any command takes one's name for a protocol file)")
    protos.add_argument("--json", action="store_true", help="print one JSON list")
    protos.set_defaults(func=_cmd_protocols)
    init = sub.add_parser("init", help="make a study folder: a shipped protocol to edit, a README of the next commands, a .gitignore")
    init.add_argument("folder", metavar="DIR", help="a new (or empty) folder")
    init.add_argument(
        "--from",
        dest="source",
        default="gridnav",
        metavar="NAME",
        help="the shipped protocol to start from (default gridnav; see ase-study protocols)",
    )
    init.set_defaults(func=_cmd_init)
    proto = sub.add_parser("protocol", help="check a protocol file or print its schedules")
    proto_sub = proto.add_subparsers(dest="protocol_command", required=True, metavar="ACTION")
    check = proto_sub.add_parser("check", help="validate protocol files (exit 0 only when all are valid)")
    check.add_argument("files", nargs="+", type=protocol_argument, help="protocol files or shipped protocols' names")
    check.set_defaults(func=_cmd_protocol_check)
    plan = proto_sub.add_parser("plan", help="print every participant's schedule")
    plan.add_argument("file", type=protocol_argument, help="a protocol file or a shipped protocol's name")
    plan.add_argument("--participants", type=_count, default=12)
    plan.set_defaults(func=_cmd_protocol_plan)

    serve = sub.add_parser("serve", help="serve a study to browsers (default: the shipped gridnav study)")
    serve.add_argument(
        "protocol", nargs="?", type=protocol_argument, help="protocol file or a shipped protocol's name (default: the shipped gridnav)"
    )
    serve.add_argument("--db", default=DEFAULT_DB, help=f"SQLite store (default {DEFAULT_DB})")
    serve.add_argument("--port", type=_port, default=8080, help="port (default 8080; 0 picks a free one)")
    serve.add_argument("--host", default="127.0.0.1", help="interface (default 127.0.0.1; 0.0.0.0 for other machines)")
    serve.add_argument("--token", help="experimenter token (default: a random one, printed)")
    serve.add_argument("--require-start", action="store_true", help="participants wait until the experimenter starts them")
    serve.add_argument(
        "--reconnect-grace",
        type=_seconds,
        default=60.0,
        help="seconds a closed tab may take to come back and continue the same step (default 60)",
    )
    serve.add_argument(
        "--public-url",
        type=_base_url,
        default=None,
        help="the address participants use (e.g. https://study.example.org/ behind a TLS proxy), for the printed links",
    )
    serve.set_defaults(func=_cmd_serve)

    links = sub.add_parser("links", help="print one signed participant link per participant (protocols with links: signed)")
    links.add_argument("protocol", type=protocol_argument, help="a protocol file or a shipped protocol's name")
    links.add_argument("--participants", type=_count, default=12)
    links.add_argument(
        "--db",
        default=DEFAULT_DB,
        help=f"SQLite store whose study key signs the links (default {DEFAULT_DB}); serve the study with the same --db",
    )
    links.add_argument(
        "--base-url",
        type=_base_url,
        default="http://localhost:8080/",
        help="the address participants open (default http://localhost:8080/)",
    )
    links.set_defaults(func=_cmd_links)

    sim_study = sub.add_parser("simulate-study", help="run a whole protocol with simulated participants (a dry run)")
    sim_study.add_argument("protocol", type=protocol_argument, help="a protocol file or a shipped protocol's name")
    sim_study.add_argument("--participants", type=_count, default=12)
    sim_study.add_argument("--db", default=DEFAULT_DB, help=f"SQLite store (default {DEFAULT_DB})")
    sim_study.add_argument("--pace", type=_seconds, default=0.0, help="seconds per simulated step, to watch a dry run live")
    sim_study.add_argument(
        "--pid-prefix",
        type=_pid_prefix,
        default="sim",
        help="simulated participants are PREFIX-000, PREFIX-001, ... (default sim); runs with different prefixes can share a database",
    )
    sim_study.add_argument(
        "--study",
        type=_study_name,
        default=None,
        help="run as a study of this name instead of the protocol's (a dry run beside a live study)",
    )
    sim_study.set_defaults(func=_cmd_simulate_study)

    rep = sub.add_parser("replay", help="re-run stored episodes with their logged actions; non-zero exit on any mismatch")
    rep.add_argument("--db", default=DEFAULT_DB)
    rep.add_argument("--participant", help="participant id")
    rep.add_argument("--episode", type=int, help="schedule index of the episode")
    rep.set_defaults(func=_cmd_replay)

    ana = sub.add_parser("analyze", help="the paper's statistics and figures from a store (read-only): a report folder")
    ana.add_argument("--db", default=DEFAULT_DB)
    ana.add_argument("--study", help="the study to analyse (needed when the store holds several)")
    ana.add_argument("--out", help="write report.html, report.json and the figures (PNG, SVG) into this new folder")
    ana.add_argument("--json", action="store_true", help="print the report as one JSON object")
    kind = ana.add_mutually_exclusive_group()
    kind.add_argument(
        "--simulated",
        dest="simulated",
        action="store_true",
        default=None,
        help="analyse the simulated participants (default: the real ones when there are any)",
    )
    kind.add_argument("--real", dest="simulated", action="store_false", help="analyse the real participants")
    ana.add_argument("--include-practice", action="store_true", help="analyse practice episodes too")
    ana.add_argument("--include-aborted", action="store_true", help="analyse aborted episodes too (their steps so far)")
    ana.set_defaults(func=_cmd_analyze)

    pw = sub.add_parser(
        "power",
        help="power of a protocol per sample size, from simulated studies or a pilot study",
        description="Simulate whole studies of PROTOCOL (a fresh seed per study) with its simulated participants, "
        "their options drawn per participant as simulated_user.vary says, analyse each as analyze does "
        "(repeated-measures ANOVA of the measure over the compared conditions) and report the fraction with "
        "p < alpha per sample size, with a 95% Wilson interval. Sample sizes must be whole counterbalancing "
        "cycles (a multiple of the protocol's number of orders, see protocol plan): an incomplete cycle is not "
        "the design a careful experimenter runs, so such counts are refused rather than warned about.",
    )
    pw.add_argument("protocol", type=protocol_argument, help="a protocol file or a shipped protocol's name")
    pw.add_argument(
        "--participants",
        type=_sizes,
        required=True,
        metavar="N,N,...",
        help="sample sizes, e.g. 4,8,12,16 (each a multiple of the counterbalancing cycle)",
    )
    pw.add_argument("--studies", type=_count, default=200, help="studies per sample size (default 200)")
    pw.add_argument("--seed", type=_seed, default=0, help="seed of the whole analysis; study k of size n gets its own (default 0)")
    pw.add_argument(
        "--measure",
        type=_names,
        default=None,
        metavar="M[,M...]",
        help="measures to test (default: the domain's paper measure, e.g. gridnav time_to_goal)",
    )
    pw.add_argument(
        "--conditions",
        type=_names,
        default=None,
        metavar="A,B[,...]",
        help="conditions compared (default: the paper's for its measure, otherwise every condition run)",
    )
    pw.add_argument("--alpha", type=_alpha, default=0.05, help="significance level (default 0.05)")
    where = pw.add_mutually_exclusive_group()
    where.add_argument("--workers", type=_count, default=1, help="local Ray workers (default 1: no Ray, this process)")
    where.add_argument(
        "--ray-address", default=None, metavar="ADDR", help="run on an existing Ray cluster (ray://HOST:10001, HOST:6379 or auto)"
    )
    pw.add_argument(
        "--pilot",
        default=None,
        metavar="DB",
        help="instead of simulating, bootstrap from a pilot study's store (read-only): participants drawn "
        "from a normal with the pilot's per-condition means and covariance",
    )
    pw.add_argument("--json", action="store_true", help="print the result as one JSON object")
    pw.add_argument("--plot", type=_png, default=None, metavar="FILE.png", help="draw the power curve into this PNG")
    pw.set_defaults(func=_cmd_power)

    exp = sub.add_parser("export", help="write every table as CSV (and Parquet with pyarrow)")
    exp.add_argument("--db", default=DEFAULT_DB)
    exp.add_argument("--out", required=True)
    exp.set_defaults(func=_cmd_export)
    from study_app.authoring import add_parsers as add_authoring_parsers  # check-domain, new-domain

    add_authoring_parsers(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Every refusal is one line per problem, ``ase-study CMD: error: ...``, exit code 2
    (``--debug`` shows the traceback too)."""
    from sessions.protocol import ProtocolError

    if (sys.argv[1:] if argv is None else argv) == ["--version"]:  # without building the parser (it loads every domain)
        print(f"ase-study {__version__}")
        return 0
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except KeyboardInterrupt:
        print(f"ase-study {args.command}: interrupted", file=sys.stderr)
        return 130
    except (DomainNotAvailable, ValueError, OSError, sqlite3.Error, RecursionError, MemoryError) as exc:
        if args.debug:
            traceback.print_exc()
        lines = exc.errors if isinstance(exc, ProtocolError) else [_one_line(exc)]
        for line in lines:
            print(f"ase-study {args.command}: error: {line}", file=sys.stderr)
        return 2


def _one_line(exc: BaseException) -> str:
    if isinstance(exc, sqlite3.Error):
        from sessions.store.connection import describe

        return f"database: {describe(exc)}"
    if isinstance(exc, OSError) and exc.strerror and exc.filename:
        return f"{exc.filename}: {exc.strerror}"
    if isinstance(exc, RecursionError):
        return "input nested too deeply"
    if isinstance(exc, MemoryError):
        return "out of memory"
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text


if __name__ == "__main__":
    sys.exit(main())
