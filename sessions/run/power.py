"""Power analysis of a protocol: ``ase-study power``.

For each sample size n, ``studies`` whole studies are simulated: the protocol with its
seed replaced by one derived from (``seed``, n, study number), so tasks, simulated users
and their varied options (``simulated_user.vary``) differ between studies, run by
simulated participants in an in-memory store (`sessions.run.simulate.run_participants`, the
path ``simulate-study`` takes) and analysed as ``ase-study analyze`` does
(`sessions.analysis.report`: each participant's mean per condition in the condition's analysed
block, then the one-way repeated-measures ANOVA). Power is the fraction of studies with
p < alpha, with a 95% Wilson interval (statsmodels ``proportion_confint``).

What is tested per measure: the paper's comparison when the domain reports one for that
measure (gridnav time to goal: unassisted vs ASE), otherwise every condition the protocol
runs outside practice (the omnibus ANOVA of ``analyze``); ``conditions`` picks others.
With two conditions the ANOVA's p is the paired t-test's.

Sample sizes must be whole counterbalancing cycles (`sessions.protocol.schedule.orders_needed`):
a study whose orders are not balanced is not the design an experimenter would run, and
its power would mix in the order effect.

``pilot`` (a pilot study's store, read-only) replaces simulation by a parametric
bootstrap: each complete pilot participant's means per condition, and per simulated
study of size n, n participants drawn from a multivariate normal with the pilot's mean
vector and covariance over the tested conditions (with two conditions this is a normal of
the within-participant differences with the pilot's mean and SD; more conditions keep
their correlations), tested the same way. It takes the pilot's effect as the truth, so it
is as optimistic as the pilot was lucky.

Every study is one task of `sessions.run.parallel.run_parallel` (one per (size, study)),
seeded by its coordinates: the numbers are the same for any number of workers.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from domains.registry import get_plugin
from sessions.protocol import MAX_SEED, Protocol

CI_LEVEL = 0.95


@dataclass(frozen=True)
class PowerTest:
    """One measure compared between conditions by the repeated-measures ANOVA."""

    measure: str
    conditions: tuple[str, ...]


@dataclass(frozen=True)
class StudyTask:
    """One simulated study: the protocol run with ``seed`` by ``participants`` simulated participants."""

    protocol: Protocol
    participants: int
    study: int
    seed: int
    tests: tuple[PowerTest, ...]

    def __repr__(self) -> str:  # what a failing task's message names
        return f"study {self.study} of {self.participants} participants, protocol seed {self.seed}"


@dataclass(frozen=True)
class PilotTask:
    """One bootstrap study: ``participants`` drawn from each test's (mean, covariance)."""

    participants: int
    study: int
    seed: int
    tests: tuple[PowerTest, ...]
    means: tuple[tuple[float, ...], ...]
    covs: tuple[tuple[tuple[float, ...], ...], ...]

    def __repr__(self) -> str:
        return f"bootstrap study {self.study} of {self.participants} participants, seed {self.seed}"


def study_seed(seed: int, participants: int, study: int) -> int:
    """The protocol seed of study number ``study`` of size ``participants``."""
    return int(np.random.SeedSequence([seed, participants, study]).generate_state(1, np.uint64)[0]) % MAX_SEED


def run_conditions(protocol: Protocol) -> list[str]:
    """The conditions the protocol runs outside practice, in the domain's order."""
    ran = {c for b in protocol.blocks if not b.practice for c in b.conditions}
    return [c for c in get_plugin(protocol.domain).condition_names() if c in ran]


def power_tests(
    protocol: Protocol, measures: Sequence[str] | None = None, conditions: Sequence[str] | None = None
) -> tuple[PowerTest, ...]:
    """What is tested (see the module doc); a ValueError naming a measure or condition
    the domain or protocol does not have."""
    spec = get_plugin(protocol.domain).analysis
    ran = run_conditions(protocol)
    paper = {r.measure: tuple(r.conditions) for r in spec.paper}
    if measures is None:
        measures = list(paper) or list(spec.measures or ())
        if not measures:
            raise ValueError(f"domain {protocol.domain!r} names no measures to test; give --measure")
    known = list(spec.measures) if spec.measures is not None else None
    if conditions is not None:
        bad = [c for c in conditions if c not in ran]
        if bad:
            raise ValueError(f"--conditions: {protocol.name!r} runs no {bad[0]!r} outside practice; expected some of {', '.join(ran)}")
        if len(set(conditions)) < 2 or len(set(conditions)) != len(conditions):
            raise ValueError(f"--conditions: expected at least two different conditions, got {','.join(conditions)}")
    out = []
    for m in measures:
        if known is not None and m not in known:
            raise ValueError(f"--measure: domain {protocol.domain!r} has no measure {m!r}; expected one of {', '.join(known)}")
        conds = tuple(conditions) if conditions is not None else paper.get(m) if set(paper.get(m, ())) <= set(ran) else None
        conds = conds or tuple(ran)
        if len(conds) < 2:
            raise ValueError(f"{protocol.name!r} compares {len(conds)} condition(s) outside practice; a power analysis needs two")
        out.append(PowerTest(m, conds))
    return tuple(out)


def check_sizes(protocol: Protocol, participants: Sequence[int]) -> int:
    """The counterbalancing cycle; a ValueError for a size that is not whole cycles."""
    from sessions.protocol.schedule import orders_needed

    orders = orders_needed(protocol)
    for n in participants:
        if n < 2:
            raise ValueError(f"--participants: {n} participant(s) cannot be tested; expected at least 2")
        if n % orders:
            raise ValueError(
                f"--participants: {n} is not a multiple of {orders}, the participants per counterbalancing "
                f"cycle of {protocol.name!r}; expected whole cycles such as {orders * max(1, n // orders)} "
                f"or {orders * (n // orders + 1)}"
            )
    return orders


# -- one study --------------------------------------------------------------------------
def analyse_study(analysis, tests: Sequence[PowerTest]) -> dict[str, dict]:
    """Per test: the ANOVA's p (None when undefined) and d_z for two conditions, as ``analyze`` computes them."""
    from sessions.analysis.report import _blocks, measure_table

    order = [c for c in analysis.plugin.condition_names() if c in analysis.conditions()]
    blocks = _blocks(analysis, order)
    return {
        t.measure: table_test(measure_table(analysis, t.measure, {c: blocks.get(c) for c in t.conditions}), t.conditions) for t in tests
    }


def table_test(table: dict, conditions: Sequence[str]) -> dict:
    """The ANOVA's p; for two conditions also d_z, signed (first minus second), from its F
    as `sessions.analysis.report.paper_comparison` reads the paper's: sqrt(F / n)."""
    from sessions.analysis.report import anova_rm, complete_cases

    anova = anova_rm(table, conditions)
    d_z = None
    if anova and anova.get("F") is not None and len(conditions) == 2:
        a, b = conditions
        diff = np.mean([row[a] - row[b] for row in complete_cases(table, conditions).values()])
        d_z = float(np.sign(diff) * np.sqrt(anova["F"] / anova["n"]))
    return {"p": anova["p"] if anova else None, "d_z": d_z, "n": anova["n"] if anova else 0}


def simulated_study(task: StudyTask) -> dict[str, dict]:
    """Run one simulated study in memory and test it."""
    from sessions.analysis.study import StudyAnalysis
    from sessions.run.runner import Study
    from sessions.run.simulate import run_participants
    from sessions.store import Store

    protocol = task.protocol.model_copy(update={"seed": task.seed})
    store = Store(":memory:")
    try:
        study = Study(protocol, store)
        try:
            run_participants(study, task.participants, progress=False)
        finally:
            study.retrainer.shutdown()
        return analyse_study(StudyAnalysis(store.read, protocol.name), task.tests)
    finally:
        store.close()


def bootstrap_study(task: PilotTask) -> dict[str, dict]:
    """Draw one study of pilot-like participants and test it."""
    out = {}
    for k, (t, mean, cov) in enumerate(zip(task.tests, task.means, task.covs)):
        rng = np.random.default_rng([task.seed, task.participants, task.study, k])
        rows = rng.multivariate_normal(np.asarray(mean), np.asarray(cov), size=task.participants, method="svd")
        out[t.measure] = table_test({f"p{i}": dict(zip(t.conditions, map(float, r))) for i, r in enumerate(rows)}, t.conditions)
    return out


# -- the pilot --------------------------------------------------------------------------
def pilot_moments(db: str | Path, protocol: Protocol, tests: Sequence[PowerTest]) -> tuple[list, list, dict]:
    """Per test: the mean vector and covariance of the pilot's complete participants'
    condition means (read-only); and what was read, for the report."""
    from sessions.analysis.report import _blocks, complete_cases, measure_table
    from sessions.analysis.study import StudyAnalysis
    from sessions.store import Reader

    store = Reader.open(db)
    try:
        names = [s["name"] for s in store.query("SELECT name FROM studies ORDER BY id")]
        if protocol.name not in names and len(names) != 1:
            raise ValueError(
                f"{db}: no pilot study named {protocol.name!r} (the protocol's name) and not one study to "
                f"take instead; studies here: {', '.join(names) or '(none)'}"
            )
        analysis = StudyAnalysis(store, protocol.name if protocol.name in names else names[0])
        if analysis.study["domain"] != protocol.domain:
            raise ValueError(
                f"{db}: the pilot study {analysis.study['name']!r} is of domain {analysis.study['domain']!r}, "
                f"the protocol's is {protocol.domain!r}"
            )
        order = [c for c in analysis.plugin.condition_names() if c in analysis.conditions()]
        blocks = _blocks(analysis, order)
        means, covs, used = [], [], {}
        for t in tests:
            table = complete_cases(measure_table(analysis, t.measure, {c: blocks.get(c) for c in t.conditions}), t.conditions)
            if len(table) < 2:
                raise ValueError(
                    f"{db}: the pilot study {analysis.study['name']!r} has {len(table)} participant(s) with "
                    f"{t.measure} in every condition of {', '.join(t.conditions)}; expected at least 2"
                )
            x = np.asarray([[row[c] for c in t.conditions] for row in table.values()], dtype=float)
            means.append(tuple(x.mean(axis=0).tolist()))
            covs.append(tuple(map(tuple, np.atleast_2d(np.cov(x, rowvar=False)).tolist())))
            d = x[:, 0] - x[:, 1] if len(t.conditions) == 2 else None
            used[t.measure] = {
                "participants": len(table),
                "means": dict(zip(t.conditions, means[-1])),
                "diff_mean": float(d.mean()) if d is not None else None,
                "diff_sd": float(d.std(ddof=1)) if d is not None else None,
            }
        return means, covs, {"study": analysis.study["name"], "simulated": analysis.simulated, "measures": used}
    finally:
        store.close()


# -- the analysis -----------------------------------------------------------------------
def power_analysis(
    protocol: Protocol,
    participants: Sequence[int],
    studies: int,
    seed: int,
    *,
    alpha: float = 0.05,
    measures: Sequence[str] | None = None,
    conditions: Sequence[str] | None = None,
    workers: int = 1,
    ray_address: str | None = None,
    pilot: str | Path | None = None,
    progress: bool | None = None,
) -> dict:
    """The power curve of ``protocol`` (see the module doc), JSON-ready."""
    from statsmodels.stats.proportion import proportion_confint

    from sessions.analysis.study import finite_or_none
    from sessions.run.parallel import run_parallel

    if not 0 < alpha < 1:
        raise ValueError(f"--alpha: expected a number between 0 and 1, got {alpha}")
    tests = power_tests(protocol, measures, conditions)
    orders = check_sizes(protocol, participants)
    coords = [(n, j) for n in participants for j in range(studies)]
    tasks: Sequence[PilotTask | StudyTask]
    fn: Callable[[Any], dict]
    if pilot is not None:
        means, covs, source = pilot_moments(pilot, protocol, tests)
        source = {"kind": "pilot", "db": str(pilot), **source}
        tasks = [PilotTask(n, j, seed, tests, tuple(means), tuple(covs)) for n, j in coords]
        fn = bootstrap_study
    else:
        spec = protocol.simulated_user
        source = {
            "kind": "simulated",
            "user": spec.name or get_plugin(protocol.domain).default_user,
            "options": spec.options,
            "vary": {k: d.describe() for k, d in spec.vary.items()},
        }
        tasks = [StudyTask(protocol, n, j, study_seed(seed, n, j), tests) for n, j in coords]
        fn = simulated_study
    results = run_parallel(fn, tasks, workers=workers, ray_address=ray_address, desc=f"power {protocol.name}", progress=progress)
    by_size = {n: results[i * studies : (i + 1) * studies] for i, n in enumerate(participants)}
    power, ci, significant, undefined, d_z = {}, {}, {}, {}, {}
    for t in tests:
        m = t.measure
        ps = {n: [r[m]["p"] for r in by_size[n]] for n in participants}
        k = [sum(p is not None and p < alpha for p in ps[n]) for n in participants]
        significant[m] = k
        undefined[m] = [sum(p is None for p in ps[n]) for n in participants]
        power[m] = [ki / studies for ki in k]
        ci[m] = [[float(v) for v in proportion_confint(ki, studies, alpha=1 - CI_LEVEL, method="wilson")] for ki in k]
        dz = [[r[m]["d_z"] for r in by_size[n] if r[m]["d_z"] is not None] for n in participants]
        d_z[m] = [float(np.mean(v)) if v else None for v in dz] if len(t.conditions) == 2 else None
    return finite_or_none(
        {
            "protocol": protocol.name,
            "domain": protocol.domain,
            "source": source,
            "participants": list(participants),
            "studies": studies,
            "seed": seed,
            "alpha": alpha,
            "ci_level": CI_LEVEL,
            "orders": orders,
            "tests": {t.measure: {"conditions": list(t.conditions), "test": "repeated-measures ANOVA"} for t in tests},
            "power": power,
            "ci": ci,
            "significant": significant,
            "undefined": undefined,
            "mean_d_z": d_z,
        }
    )


def format_power(result: dict) -> str:
    """The power curve as a text table per measure."""
    spec = get_plugin(result["domain"]).analysis
    src = result["source"]
    what = (
        f"bootstrap from pilot {src['db']} ({src['study']})"
        if src["kind"] == "pilot"
        else f"simulated user {src['user']}"
        + (f", varied: {', '.join(f'{k} ~ {v}' for k, v in src['vary'].items())}" if src["vary"] else "")
    )
    lines = [
        f"power of {result['protocol']} ({result['domain']}): {result['studies']} studies per size, "
        f"alpha {result['alpha']:g}, seed {result['seed']}; {what}"
    ]
    for m, test in result["tests"].items():
        lines.append(f"{spec.label(m)} ({' vs '.join(test['conditions'])}, {test['test']}):")
        lines.append(
            f"  {'participants':>12}  {'power':>5}  {int(result['ci_level'] * 100)}% CI (Wilson)  "
            f"significant{'  mean d_z' if result['mean_d_z'].get(m) else ''}"
        )
        for i, n in enumerate(result["participants"]):
            lo, hi = result["ci"][m][i]
            dz = result["mean_d_z"].get(m)
            dz_text = f"  {dz[i]:8.2f}" if dz and dz[i] is not None else ""
            lines.append(
                f"  {n:>12}  {result['power'][m][i]:5.2f}  [{lo:.2f}, {hi:.2f}]{'':>6}  "
                f"{result['significant'][m][i]:>4}/{result['studies']}{dz_text}"
            )
    return "\n".join(lines)


def plot_power(result: dict, path: str | Path) -> Path:
    """The power curve(s) with their intervals as a PNG (the report figures' style)."""
    from sessions.analysis.figures import pyplot

    plt = pyplot()
    spec = get_plugin(result["domain"]).analysis
    fig, ax = plt.subplots(figsize=(5.2, 3.2))
    xs = result["participants"]
    for k, m in enumerate(result["power"]):
        lo, hi = zip(*result["ci"][m])
        ax.plot(xs, result["power"][m], marker="o", color=f"C{k % 10}", label=spec.label(m))
        ax.fill_between(xs, lo, hi, color=f"C{k % 10}", alpha=0.2, lw=0)
    ax.axhline(result["alpha"], color="#7f7f7f", ls=":", lw=1, label=f"alpha {result['alpha']:g}")
    ax.axhline(0.8, color="#7f7f7f", ls="--", lw=0.8, label="power 0.8")
    ax.set_xticks(xs)
    ax.set_ylim(0, 1.02)
    ax.set_xlabel("participants")
    ax.set_ylabel(f"power (p < {result['alpha']:g})")
    ax.set_title(f"{result['protocol']}: {result['studies']} studies per size", fontsize=9)
    ax.legend(fontsize=8, frameon=False)
    path = Path(path)
    fig.savefig(path, dpi=130, bbox_inches="tight")
    plt.close(fig)
    return path
