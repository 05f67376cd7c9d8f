"""The report of ``ase-study simulate <domain>``, built from the domain's `Simulation`
declaration and the analysed store (`sessions.analysis.StudyAnalysis`): no domain writes
report or table code.

The report (``--json``): ``user``, ``seed``, ``episodes`` (per condition), ``conditions``
(per condition ``n``, each measure and ``<measure>_se``, the declared per-step curves),
``comparisons`` (the declared paired differences), ``<param>_hat`` (the last fit) and
whatever the domain's ``extra_report`` adds. `format_simulation` prints it as a table:
measures as columns, "mean ± se".
"""

from __future__ import annotations

from domains.base import DomainPlugin, Simulation
from sessions.analysis.study import StudyAnalysis, finite_or_none, mean_se

GENERIC = ("user", "seed", "episodes", "conditions", "comparisons")


def simulation_of(plugin: DomainPlugin) -> Simulation:
    """The domain's `Simulation`; a one-line error for a domain that has none."""
    if plugin.simulation is None:
        raise ValueError(f"domain {plugin.name!r} has no simulation")
    return plugin.simulation


def _blocks(plugin: DomainPlugin, analysis: StudyAnalysis, order) -> dict:
    """condition -> the block its reported episodes come from (None: every block)."""
    blocks = simulation_of(plugin).blocks
    if blocks is not None:
        return dict(blocks(analysis))
    if plugin.analysis.last_block:
        return {c: analysis.last_block(c) for c in order}
    return {}


def _curve(episodes, measure: str) -> tuple[list, list]:
    """Per step: the mean and SE over the episodes that reached it."""
    steps = [[float(s[measure]) for s in ep.steps()] for ep in episodes]
    longest = max((len(s) for s in steps), default=0)
    pairs = [mean_se([s[t] for s in steps if len(s) > t]) for t in range(longest)]
    return [m for m, _ in pairs], [se for _, se in pairs]


def simulation_report(plugin: DomainPlugin, analysis: StudyAnalysis) -> dict:
    """The simulation's report (JSON-friendly: NaN becomes None)."""
    sim = simulation_of(plugin)
    order = plugin.condition_names()
    blocks = _blocks(plugin, analysis, order)
    present = [c for c in order if analysis.episodes(c, blocks.get(c))]
    measures = (sim.summary or plugin.analysis.measures or sorted(analysis.episodes()[0].measures)) if present else ()
    table = analysis.condition_table(measures, present, blocks)
    for key, step in sim.curves.items():
        for c in present:
            table[c][key], table[c][f"{key}_se"] = _curve(analysis.episodes(c, blocks.get(c)), step)
    report: dict = {
        "user": analysis.simulated_user,
        "seed": int(analysis.study["seed"]),
        "episodes": table[present[0]]["n"] if present else 0,
        "conditions": table,
    }
    if sim.paired:
        report["comparisons"] = {
            p.name: analysis.paired(p.measure, p.a, p.b, blocks.get(p.a), blocks.get(p.b))
            for p in sim.paired
            if p.a in present and p.b in present
        }
    if sim.fitted:
        params = analysis.final_params() or {}
        report.update({f"{name}_hat": params.get(name) for name in sim.fitted})
    extra = dict(sim.extra_report(analysis, report) or {}) if sim.extra_report else {}
    for c, row in (extra.pop("conditions", None) or {}).items():
        if c in table:
            table[c].update(row)
    report.update(extra)
    return finite_or_none(report)


def _number(v) -> str:
    if v is None:
        return "-"
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return str(v)
    return f"{v:.4g}"


def _short(v) -> bool:
    """A value the table prints inline: a number, a word, or a few of them."""
    if isinstance(v, (list, tuple)):
        return len(v) <= 6 and all(_short(x) and not isinstance(x, (list, tuple, dict)) for x in v)
    if isinstance(v, dict):
        return len(v) <= 6 and all(_short(x) and not isinstance(x, (list, tuple, dict)) for x in v.values())
    return v is None or isinstance(v, (bool, int, float, str))


def _inline(v) -> str:
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_number(x) for x in v) + "]"
    if isinstance(v, dict):
        return ", ".join(f"{k} {_number(x)}" for k, x in v.items())
    return _number(v)


def format_simulation(plugin: DomainPlugin, report: dict) -> str:
    """The report as a table: a row per condition, a column per measure ("mean ± se"); then
    the paired differences, the fitted parameters and the other short figures."""
    sim = simulation_of(plugin)
    rows = report["conditions"]
    measures = [m for m in (sim.summary or plugin.analysis.measures or ()) if any(m in r for r in rows.values())]
    lines = [f"{plugin.name}: {report['user']} user, {report['episodes']} episodes per condition, seed {report['seed']}"]

    def cell(r, m):
        se = r.get(f"{m}_se")
        return _number(r.get(m)) + ("" if se is None else f" ± {se:.2g}")

    width = {m: max(len(m), *(len(cell(r, m)) for r in rows.values())) for m in measures} if rows else {}
    lines.append(f"{'condition':<12} " + "  ".join(f"{m:>{width[m]}}" for m in measures))
    for c, r in rows.items():
        lines.append(f"{c:<12} " + "  ".join(f"{cell(r, m):>{width[m]}}" for m in measures))
    known = {"n", *measures, *(f"{m}_se" for m in measures), *sim.curves, *(f"{k}_se" for k in sim.curves)}
    for key in dict.fromkeys(k for r in rows.values() for k in r if k not in known):
        values = {c: r[key] for c, r in rows.items() if key in r}
        if all(_short(v) for v in values.values()):
            lines.append(f"{key}: " + "; ".join(f"{c} {_inline(v)}" for c, v in values.items()))
    measure_of = {p.name: p.measure for p in sim.paired}
    for name, d in (report.get("comparisons") or {}).items():
        what = f"{measure_of[name]} " if name in measure_of else ""
        se = "" if d.get("se") is None else f" ± {d['se']:.3g}"
        test = "" if d.get("t") is None else f" (paired t = {d['t']:.2f}, p = {d['p']:.2g}, n = {d['n']})"
        lines.append(f"{name}: {what}difference {_number(d.get('diff'))}{se}{test}")
    more = False
    for key, v in report.items():
        if key in GENERIC:
            continue
        if _short(v):
            lines.append(f"{key} = {_inline(v)}")
        else:
            more = True
    if more or sim.curves:
        lines.append("the full report: --json")
    return "\n".join(lines)
