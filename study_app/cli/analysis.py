"""Reading a store back (read-only): ``analyze`` (the paper's statistics and the report
folder), ``export`` (every table as CSV) and ``replay`` (re-run the logged actions)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from sessions.protocol import MAX_EPISODES
from study_app.cli.common import DEFAULT_DB, between, examples, existing_store


def _cmd_replay(args: argparse.Namespace) -> int:
    from sessions.run.replay import replay, version_notes

    with existing_store(args.db) as store:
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
    with existing_store(args.db) as store:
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
    with existing_store(args.db) as store:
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


def add_replay(sub) -> None:
    rep = sub.add_parser(
        "replay",
        help="re-run stored episodes with their logged actions; non-zero exit on any mismatch",
        epilog=examples("ase-study replay --db study.sqlite", "ase-study replay --db study.sqlite --participant P01 --episode 3"),
    )
    rep.add_argument("--db", default=DEFAULT_DB, help=f"the store to replay, read-only (default {DEFAULT_DB})")
    rep.add_argument("--participant", help="participant id")
    rep.add_argument("--episode", type=between(int, 0, MAX_EPISODES - 1, "a schedule index"), help="schedule index of the episode")
    rep.set_defaults(func=_cmd_replay)


def add_analyze(sub) -> None:
    ana = sub.add_parser(
        "analyze",
        help="the paper's statistics and figures from a store (read-only): a report folder",
        epilog=examples("ase-study analyze --db study.sqlite --out report", "ase-study analyze --db dry-run.sqlite --simulated --json"),
    )
    ana.add_argument("--db", default=DEFAULT_DB, help=f"the store to analyse, read-only (default {DEFAULT_DB})")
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


def add_export(sub) -> None:
    exp = sub.add_parser(
        "export",
        help="write every table as CSV (and Parquet with pyarrow)",
        epilog=examples("ase-study export --db study.sqlite --out study-data"),
    )
    exp.add_argument("--db", default=DEFAULT_DB, help=f"the store to export, read-only (default {DEFAULT_DB})")
    exp.add_argument("--out", required=True, metavar="DIR", help="a new folder for the CSV files and their codebook")
    exp.set_defaults(func=_cmd_export)


COMMANDS = {"replay": add_replay, "analyze": add_analyze, "export": add_export}
