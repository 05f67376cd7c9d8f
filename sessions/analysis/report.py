"""The paper's statistics from a store: what ``ase-study analyze`` reports.

Per dependent measure (the domain's `AnalysisSpec`), each participant's mean per condition,
a one-way repeated-measures ANOVA over conditions (statsmodels ``AnovaRM``: F, degrees of
freedom, p, partial eta squared) on the participants who have every condition, and paired
post-hoc t-tests with Holm's correction; the Likert items the same way; per-step curves
with standard errors; learning across episodes (OLS of the measure on the episode's index
within its condition). `build_report` returns one JSON-ready dict; `sessions.analysis.report_html`
draws it.
"""

from __future__ import annotations

import itertools
import math
import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np
from scipy import stats

from sessions.analysis.study import StudyAnalysis, finite_or_none
from sessions.store import provenance
from sessions.store.codebook import SESSION_EVENTS

Table = dict[str, dict[str, float]]  # participant id -> condition -> value


# -- statistics on a participant x condition table ------------------------------------------
def complete_cases(table: Table, conditions: Sequence[str]) -> Table:
    """The participants with a finite value in every condition."""
    return {
        pid: {c: row[c] for c in conditions} for pid, row in table.items() if all(c in row and math.isfinite(row[c]) for c in conditions)
    }


def anova_rm(table: Table, conditions: Sequence[str]) -> dict | None:
    """One-way repeated-measures ANOVA (statsmodels ``AnovaRM``) over ``conditions`` on the
    complete cases: F, df [conditions - 1, (conditions - 1)(n - 1)], p, partial eta squared.
    None with fewer than 2 conditions or 2 complete participants."""
    import pandas as pd
    from statsmodels.stats.anova import AnovaRM

    full = complete_cases(table, conditions)
    if len(conditions) < 2 or len(full) < 2:
        return None
    frame = pd.DataFrame([{"pid": pid, "condition": c, "value": v} for pid, row in full.items() for c, v in row.items()])
    values = frame["value"].to_numpy()
    if np.allclose(values, values[0]):
        return {"F": None, "df": [len(conditions) - 1, (len(conditions) - 1) * (len(full) - 1)], "p": None, "eta2_p": None, "n": len(full)}
    with np.errstate(divide="ignore", invalid="ignore"):
        res = AnovaRM(frame, depvar="value", subject="pid", within=["condition"]).fit().anova_table.iloc[0]
    F, df1, df2 = float(res["F Value"]), float(res["Num DF"]), float(res["Den DF"])
    eta = F * df1 / (F * df1 + df2) if math.isfinite(F) else float("nan")
    return finite_or_none({"F": F, "df": [int(df1), int(df2)], "p": float(res["Pr > F"]), "eta2_p": eta, "n": len(full)})


def paired_posthoc(table: Table, conditions: Sequence[str]) -> list[dict]:
    """Every pair of conditions: the mean paired difference (first minus second), its SE,
    d_z, a paired t-test, and Holm-corrected p over all pairs of this measure."""
    from statsmodels.stats.multitest import multipletests

    pairs = []
    for a, b in itertools.combinations(conditions, 2):
        full = complete_cases(table, (a, b))
        d = np.asarray([row[a] - row[b] for row in full.values()], dtype=float)
        entry: dict[str, Any] = {
            "a": a,
            "b": b,
            "n": int(d.size),
            "diff": float(d.mean()) if d.size else float("nan"),
            "se": float(stats.sem(d)) if d.size > 1 else float("nan"),
            "d_z": float("nan"),
            "t": float("nan"),
            "p": float("nan"),
        }
        if d.size > 1 and not np.allclose(d, d[0]):
            t, p = stats.ttest_rel([row[a] for row in full.values()], [row[b] for row in full.values()])
            entry.update(t=float(t), p=float(p), d_z=float(d.mean() / d.std(ddof=1)))
        pairs.append(entry)
    ps = [e["p"] for e in pairs]
    ok = [i for i, p in enumerate(ps) if math.isfinite(p)]
    holm = multipletests([ps[i] for i in ok], method="holm")[1] if ok else []
    for e in pairs:
        e["p_holm"] = float("nan")
    for i, p in zip(ok, holm):
        pairs[i]["p_holm"] = float(p)
    return finite_or_none(pairs)


def summarise(table: Table, conditions: Sequence[str]) -> dict:
    """Means and SEs over participants per condition, the ANOVA and the post-hoc pairs."""
    means, ses, ns = {}, {}, {}
    for c in conditions:
        v = np.asarray([row[c] for row in table.values() if c in row and math.isfinite(row[c])], dtype=float)
        means[c] = float(v.mean()) if v.size else float("nan")
        ses[c] = float(stats.sem(v)) if v.size > 1 else float("nan")
        ns[c] = int(v.size)
    return finite_or_none(
        {
            "means": means,
            "se": ses,
            "n": ns,
            "anova": anova_rm(table, conditions),
            "pairs": paired_posthoc(table, conditions),
            "per_participant": table,
        }
    )


# -- from the store -----------------------------------------------------------------------
def _blocks(analysis: StudyAnalysis, conditions: Sequence[str]) -> dict[str, str | None]:
    if not analysis.plugin.analysis.last_block:
        return {c: None for c in conditions}
    return {c: analysis.last_block(c) for c in conditions}


def measure_table(analysis: StudyAnalysis, measure: str, blocks: dict[str, str | None]) -> Table:
    """Each participant's mean of ``measure`` per condition (NaN episodes left out)."""
    table: Table = {}
    for c, block in blocks.items():
        values: dict[str, list[float]] = {}
        for e in analysis.episodes(c, block):
            v = float(e.measures.get(measure, float("nan")))
            if math.isfinite(v):
                values.setdefault(e.pid, []).append(v)
        for pid, vs in values.items():
            table.setdefault(pid, {})[c] = float(np.mean(vs))
    return table


def measure_names(analysis: StudyAnalysis) -> list[str]:
    spec = analysis.plugin.analysis
    if spec.measures is not None:
        return list(spec.measures)
    names: dict[str, None] = {}
    for e in analysis.episodes()[:50]:
        names.update({k: None for k, v in e.measures.items() if isinstance(v, (int, float))})
    return list(names)


def likert_tables(analysis: StudyAnalysis, conditions: Sequence[str]) -> dict[str, dict]:
    """Per questionnaire item (in the order asked): participant x condition mean answers."""
    ids = [p["id"] for p in analysis.participants]
    if not ids:
        return {}
    pid_of = {p["id"]: p["pid"] for p in analysis.participants}
    rows = analysis.store.query(
        f"SELECT * FROM questionnaire_answers WHERE participant_id IN ({','.join('?' * len(ids))}) ORDER BY id", ids
    )
    items: dict[str, dict[str, dict[str, list[int]]]] = {}
    for r in rows:
        if r["condition"] is None:
            continue
        items.setdefault(r["item"], {}).setdefault(pid_of[r["participant_id"]], {}).setdefault(r["condition"], []).append(r["answer"])
    out = {}
    for item, by_pid in items.items():
        table = {pid: {c: float(np.mean(v)) for c, v in row.items()} for pid, row in by_pid.items()}
        asked = [c for c in conditions if any(c in row for row in table.values())]
        out[item] = summarise(table, asked)
    return out


def step_curves(analysis: StudyAnalysis, blocks: dict[str, str | None]) -> dict[str, dict]:
    """Per curve measure and condition: mean and SE over episodes at each step (up to the
    last step that a quarter of the episodes reached: the tail of a few is noise)."""
    out: dict[str, dict] = {}
    for name in analysis.plugin.analysis.curves:
        per_cond = {}
        for c, block in blocks.items():
            series = [[float(m[name]) for m in e.steps() if name in m] for e in analysis.episodes(c, block)]
            series = [s for s in series if s]
            if not series:
                continue
            width = max(len(s) for s in series)
            grid = np.full((len(series), width), np.nan)
            for i, s in enumerate(series):
                grid[i, : len(s)] = s
            n = np.isfinite(grid).sum(axis=0)
            with np.errstate(invalid="ignore", divide="ignore"), warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)  # steps only one episode reached: no SE
                mean = np.nanmean(grid, axis=0)
                se = np.nanstd(grid, axis=0, ddof=1) / np.sqrt(n)
            keep = int(np.max(np.nonzero(n >= max(2, len(series) / 4))[0], initial=0)) + 1  # steps a quarter of episodes reached
            per_cond[c] = finite_or_none({"mean": mean[:keep].tolist(), "se": se[:keep].tolist(), "n": n[:keep].tolist()})
        if per_cond:
            out[name] = per_cond
    return out


def learning(analysis: StudyAnalysis, measure: str, blocks: dict[str, str | None]) -> dict[str, dict]:
    """Per condition: OLS of the measure on the episode's index within its condition (0 for
    a participant's first episode of it): slope per episode, its SE and p."""
    import statsmodels.api as sm

    out = {}
    for c, block in blocks.items():
        xs, ys = [], []
        seen: dict[str, int] = {}
        for e in analysis.episodes(c, block):
            k = seen.get(e.pid, 0)
            seen[e.pid] = k + 1
            v = float(e.measures.get(measure, float("nan")))
            if math.isfinite(v):
                xs.append(k)
                ys.append(v)
        if len(set(xs)) < 2 or len(ys) < 3:
            continue
        fit = sm.OLS(np.asarray(ys), sm.add_constant(np.asarray(xs, dtype=float))).fit()
        out[c] = finite_or_none(
            {
                "slope": float(fit.params[1]),
                "se": float(fit.bse[1]),
                "p": float(fit.pvalues[1]),
                "intercept": float(fit.params[0]),
                "n": len(ys),
            }
        )
    return out


def episode_counts(analysis: StudyAnalysis) -> dict:
    """What the store holds for this study, by kind and status (what was left out, too)."""
    study_id = analysis.study["id"]
    kind = "p.simulated" if analysis.store.has_column("participants", "simulated") else "0"  # older schemas: all real
    rows = analysis.store.query(
        f"""SELECT {kind} AS simulated, e.status AS status, e.practice AS practice, COUNT(*) AS n
            FROM episodes e JOIN participants p ON p.id = e.participant_id WHERE p.study_id = ?
            GROUP BY simulated, e.status, e.practice""",
        (study_id,),
    )
    people = analysis.store.participants(study_id)
    return {
        "participants": {
            "real": sum(not p["simulated"] for p in people),
            "simulated": sum(bool(p["simulated"]) for p in people),
            "finished": sum(p["status"] == "finished" for p in people),
        },
        "episodes": [
            {"simulated": bool(r["simulated"]), "status": r["status"], "practice": bool(r["practice"]), "n": r["n"]} for r in rows
        ],
        "analysed": len(analysis.episodes()),
    }


def paper_comparison(analysis: StudyAnalysis, measures: dict[str, dict]) -> list[dict]:
    """The paper's people beside ours: its F(df) and d_z = sqrt(F / n) (a 1-df within
    factor), and ours on the same conditions."""
    out = []
    for ref in analysis.plugin.analysis.paper:
        ours = measures.get(ref.measure)
        entry = {
            "measure": ref.measure,
            "conditions": list(ref.conditions),
            "note": ref.note,
            "paper": {
                "F": ref.F,
                "df": list(ref.df),
                "d_z": math.sqrt(ref.F / ref.participants) if ref.df[0] == 1 and ref.participants else None,
            },
            "ours": None,
        }
        if ours is not None:
            table = {pid: {c: row[c] for c in ref.conditions if c in row} for pid, row in ours["per_participant"].items()}
            anova = anova_rm(table, ref.conditions)
            pair = next(iter(paired_posthoc(table, ref.conditions)), None) if len(ref.conditions) == 2 else None
            entry["ours"] = {
                "anova": anova,
                "d_z": pair["d_z"] if pair else None,
                "means": {c: ours["means"].get(c) for c in ref.conditions},
            }
        out.append(entry)
    return finite_or_none(out)


def session_events(analysis: StudyAnalysis) -> dict[str, dict]:
    """Per analysed participant: how many of each session event (reloads, takeovers, hidden
    tab, disconnections, returns) and the seconds hidden and away in all, for exclusion rules."""
    events = analysis.store.participant_events(analysis.study["id"])
    out: dict[str, dict] = {p["pid"]: {**dict.fromkeys(SESSION_EVENTS, 0), "hidden_s": 0.0, "away_s": 0.0} for p in analysis.participants}
    for e in events:
        row = out.get(e["pid"])
        if row is None or e["kind"] not in SESSION_EVENTS:
            continue
        row[e["kind"]] += 1
        data = e["data"] if isinstance(e["data"], dict) else {}
        if e["kind"] == "hidden":
            row["hidden_s"] += float(data.get("hidden_s") or 0.0)
        if e["kind"] in ("reload", "back_forward", "takeover", "reconnected"):
            row["away_s"] += float(data.get("away_s") or 0.0)
    for row in out.values():
        row["hidden_s"], row["away_s"] = round(row["hidden_s"], 3), round(row["away_s"], 3)
    return out


def build_report(analysis: StudyAnalysis) -> dict:
    """Everything ``analyze`` reports, JSON-ready."""
    spec = analysis.plugin.analysis
    order = [c for c in analysis.plugin.condition_names() if c in analysis.conditions()]
    blocks = _blocks(analysis, order)
    measures = {}
    for m in measure_names(analysis):
        table = measure_table(analysis, m, blocks)
        if not table:
            continue
        measures[m] = {"label": spec.label(m), **summarise(table, order), "learning": learning(analysis, m, blocks)}
    study = analysis.study
    return finite_or_none(
        {
            "study": study["name"],
            "domain": study["domain"],
            "seed": study["seed"],
            "created": study["created"],
            "simulated": analysis.simulated,
            "participants": len({e.pid for e in analysis.episodes()}),
            "conditions": order,
            "blocks": blocks,
            "counts": episode_counts(analysis),
            "participant_events": session_events(analysis),
            "measures": measures,
            "likert": likert_tables(analysis, order),
            "curves": step_curves(analysis, blocks),
            "curve_labels": dict(spec.curves),
            "paper": paper_comparison(analysis, measures),
            "analysed_by": provenance.package_version(),
            "provenance": [
                {k: v for k, v in r.items() if k not in ("study_id", "study")}
                for r in provenance.table(analysis.store.runs(study["id"]), {})
            ],
        }
    )
