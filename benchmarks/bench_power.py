"""Power analysis at scale: simulated gridnav studies per second with 1 and 2 workers, and
the power curve of the paper's 2D-navigation study (time to goal, unassisted vs ASE).

Each worker count runs the same `sessions.run.power.power_analysis` (``ase-study power``) on
protocols/gridnav.yaml: ``--studies`` whole simulated studies per sample size, run in
memory and analysed as ``analyze`` does. Ray is started before the clock (its start-up is
printed apart) and shut down after. Prints studies/s per worker count, whether the curves
are identical (they must be: every study carries its own seed), the curve with its 95%
Wilson intervals, and the power the paper's 12 participants had under our simulated
users beside the paper's own effect (d_z = sqrt(F / n) from its F(1, 11) = 18.02).

    nice -n 10 .venv/bin/python benchmarks/bench_power.py --studies 100
    nice -n 10 .venv/bin/python benchmarks/bench_power.py --studies 50 --theta-beta 2,5   # theta varies per participant
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from domains.registry import get_plugin  # noqa: E402
from sessions.protocol import protocol_data, read_protocol_text, shipped_protocol, validate_protocol  # noqa: E402
from sessions.run.power import format_power, plot_power, power_analysis  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--studies", type=int, default=100, help="studies per sample size (default 100)")
    ap.add_argument("--participants", default="4,8,12,16")
    ap.add_argument("--workers", default="1,2", help="worker counts to compare (default 1,2)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--protocol", default=str(shipped_protocol("gridnav")))
    ap.add_argument(
        "--theta-beta",
        default=None,
        metavar="A,B",
        help="vary the simulated user's theta per participant as Beta(A, B) (default: the protocol's user)",
    )
    ap.add_argument("--plot", default=None, help="draw the curve into this PNG")
    ap.add_argument("--json", default=None, help="write the result (and timings) to this JSON file")
    args = ap.parse_args()

    data = protocol_data(read_protocol_text(args.protocol), args.protocol)
    if args.theta_beta:
        a, b = (float(v) for v in args.theta_beta.split(","))
        data.setdefault("simulated_user", {})["vary"] = {"theta": {"beta": [a, b]}}
    protocol = validate_protocol(data, args.protocol)
    sizes = [int(v) for v in args.participants.split(",")]
    total = args.studies * len(sizes)
    people = args.studies * sum(sizes)
    print(
        f"{protocol.name}: {args.studies} studies per size {sizes} ({total} studies, {people} simulated participants), "
        f"seed {args.seed}{f', theta ~ Beta({args.theta_beta})' if args.theta_beta else ''}"
    )
    results, timings = {}, {}
    for workers in (int(v) for v in args.workers.split(",")):
        started = 0.0
        if workers > 1:
            import ray

            from sessions.run.parallel import start_local_ray

            t0 = time.perf_counter()
            start_local_ray(workers)
            started = time.perf_counter() - t0
        t0 = time.perf_counter()
        try:
            results[workers] = power_analysis(protocol, sizes, args.studies, args.seed, workers=workers, progress=True)
        finally:
            if workers > 1:
                ray.shutdown()
        wall = time.perf_counter() - t0
        timings[workers] = {"seconds": wall, "studies_per_s": total / wall, "participants_per_s": people / wall, "ray_start_s": started}
        print(
            f"workers {workers}: {wall:.1f} s, {total / wall:.2f} studies/s ({people / wall:.1f} simulated participants/s)"
            + (f"; Ray started in {started:.1f} s" if workers > 1 else "")
        )
    first = next(iter(results.values()))
    same = all(r == first for r in results.values())
    print(f"identical results for workers {', '.join(map(str, results))}: {same}")
    print(format_power(first))
    ref = next(iter(get_plugin(protocol.domain).analysis.paper), None)
    if ref is not None and 12 in sizes and ref.measure in first["power"]:
        i = sizes.index(12)
        lo, hi = first["ci"][ref.measure][i]
        dz = first["mean_d_z"][ref.measure][i] if first["mean_d_z"].get(ref.measure) else None
        print(
            f"the paper's 12 participants: power {first['power'][ref.measure][i]:.2f} [{lo:.2f}, {hi:.2f}] under our simulated "
            f"users (mean d_z {dz:.2f}); the paper's people: F({ref.df[0]}, {ref.df[1]}) = {ref.F}, "
            f"d_z = {math.sqrt(ref.F / ref.participants):.2f}"
        )
    if args.plot:
        plot_power(first, args.plot)
    if args.json:
        Path(args.json).write_text(json.dumps({"result": first, "identical": same, "timings": timings}, indent=1))


if __name__ == "__main__":
    main()
