"""Figures (PNG and SVG) and a self-contained ``report.html`` from `sessions.analysis.report`.

The figures follow the paper's plots: one bar per condition with standard-error bars and
each participant's means joined across conditions; per-step curves with standard-error
bands; Likert means per item. ``report.html`` embeds the PNGs (no external files) with the
tables, the study's metadata, participant counts, the protocol as it ran and the codebook.
"""

from __future__ import annotations

import base64
import html
import io
import json
import math
import time
from pathlib import Path
from typing import Any

from sessions.store.codebook import CODEBOOK

COLORS = {"unassisted": "#7f7f7f", "random": "#bcbd22", "naive_ase": "#ff7f0e", "ase": "#1f77b4", "oracle": "#2ca02c"}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams.update({"font.size": 10, "axes.spines.top": False, "axes.spines.right": False, "svg.fonttype": "none"})
    return plt


def _color(condition: str, k: int) -> str:
    return COLORS.get(condition, f"C{k % 10}")


def _save(fig, out: Path, name: str) -> dict[str, str]:
    """PNG and SVG files; returns their names and the PNG as base64 for the page."""
    png, svg = out / f"{name}.png", out / f"{name}.svg"
    fig.savefig(png, dpi=130, bbox_inches="tight")
    fig.savefig(svg, bbox_inches="tight")
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
    _pyplot().close(fig)
    return {"png": png.name, "svg": svg.name, "b64": base64.b64encode(buf.getvalue()).decode("ascii")}


def measure_figure(name: str, m: dict, conditions: list[str], out: Path) -> dict[str, str]:
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(1.2 + 1.1 * len(conditions), 3.2))
    xs = range(len(conditions))
    means = [m["means"].get(c) for c in conditions]
    ses = [m["se"].get(c) or 0.0 for c in conditions]
    ax.bar(
        xs,
        [v if v is not None else 0.0 for v in means],
        yerr=ses,
        capsize=4,
        color=[_color(c, k) for k, c in enumerate(conditions)],
        alpha=0.85,
    )
    for row in m["per_participant"].values():  # each participant's means, joined
        pts = [(k, row[c]) for k, c in enumerate(conditions) if row.get(c) is not None]
        if len(pts) > 1:
            ax.plot(*zip(*pts), color="black", alpha=0.25, lw=0.8, marker="o", ms=2.5)
    ax.set_xticks(list(xs), [c.replace("_", " ") for c in conditions])
    ax.set_ylabel(m["label"])
    a = m.get("anova")
    if a and a.get("F") is not None:
        ax.set_title(f"F({a['df'][0]}, {a['df'][1]}) = {a['F']:.2f}, p {_p(a['p'])}", fontsize=9)
    return _save(fig, out, f"measure_{name}")


def curve_figure(name: str, label: str, curve: dict, out: Path) -> dict[str, str]:
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(5.2, 3.2))
    for k, (c, d) in enumerate(curve.items()):
        mean = [math.nan if v is None else v for v in d["mean"]]
        se = [0.0 if v is None else v for v in d["se"]]
        t = range(1, len(mean) + 1)
        ax.plot(t, mean, color=_color(c, k), label=c.replace("_", " "))
        ax.fill_between(t, [a - b for a, b in zip(mean, se)], [a + b for a, b in zip(mean, se)], color=_color(c, k), alpha=0.2)
    ax.set_xlabel("step")
    ax.set_ylabel(label)
    ax.legend(frameon=False)
    return _save(fig, out, f"curve_{name}")


def likert_figure(likert: dict, conditions: list[str], out: Path) -> dict[str, str]:
    plt = _pyplot()
    items = list(likert)
    fig, ax = plt.subplots(figsize=(7.5, 0.5 + 0.55 * len(items) * max(1, len(conditions)) / 2))
    height = 0.8 / max(1, len(conditions))
    for k, c in enumerate(conditions):
        ys = [i + k * height for i in range(len(items))]
        ax.barh(
            ys,
            [likert[it]["means"].get(c) or 0 for it in items],
            height=height,
            xerr=[likert[it]["se"].get(c) or 0 for it in items],
            color=_color(c, k),
            label=c.replace("_", " "),
            capsize=2,
        )
    ax.set_yticks([i + 0.4 - height / 2 for i in range(len(items))], [_short(it) for it in items])
    ax.invert_yaxis()
    ax.set_xlim(1, 7)
    ax.set_xlabel("mean answer (1 = strongly disagree, 7 = strongly agree)")
    ax.legend(frameon=False, fontsize=8, loc="lower right")
    return _save(fig, out, "likert")


def _short(text: str, n: int = 48) -> str:
    return text if len(text) <= n else text[: n - 1] + "…"


def _p(p: Any) -> str:
    """``= 0.012`` or ``< .001`` (written after "p")."""
    if p is None:
        return "= –"
    return "< .001" if p < 0.001 else f"= {p:.3f}"


def _f(x: Any, digits: int = 3) -> str:
    if x is None:
        return "–"
    if isinstance(x, float):
        return f"{x:.{digits}g}"
    return html.escape(str(x))


def _stats_table(rows: dict[str, dict], conditions: list[str], label_of) -> str:
    head = "".join(f"<th>{html.escape(c)}</th>" for c in conditions)
    body = []
    for name, m in rows.items():
        cells = "".join(f"<td>{_f(m['means'].get(c))} ± {_f(m['se'].get(c), 2)}</td>" for c in conditions)
        a = m.get("anova") or {}
        anova = (
            (f"F({a['df'][0]}, {a['df'][1]}) = {_f(a.get('F'))}, p {_p(a.get('p'))}, η²p = {_f(a.get('eta2_p'), 2)}")
            if a.get("F") is not None
            else "–"
        )
        pairs = "<br>".join(
            f"{html.escape(p['a'])} − {html.escape(p['b'])}: {_f(p['diff'])} "
            f"(d<sub>z</sub> {_f(p.get('d_z'), 2)}, p<sub>Holm</sub> {_p(p.get('p_holm'))})"
            for p in m["pairs"]
        )
        body.append(f"<tr><td>{html.escape(label_of(name, m))}</td>{cells}<td>{anova}</td><td class=small>{pairs}</td></tr>")
    return (
        f"<table><thead><tr><th></th>{head}<th>repeated-measures ANOVA</th><th>paired post-hoc (Holm)</th></tr></thead>"
        f"<tbody>{''.join(body)}</tbody></table>"
    )


def codebook_html() -> str:
    rows = "".join(
        f"<tr><td>{html.escape(t)}</td><td><code>{html.escape(c)}</code></td><td>{html.escape(d)}</td></tr>"
        for t, cols in CODEBOOK.items()
        for c, d in cols.items()
    )
    return f"<table><thead><tr><th>file</th><th>column</th><th>meaning</th></tr></thead><tbody>{rows}</tbody></table>"


def provenance_html(runs: list[dict]) -> str:
    """The runs' versions as a table, one column per run (the fields down the side)."""
    if not runs:
        return "<p>No provenance recorded (a store written before ase-study recorded it).</p>"
    fields = [k for k in runs[0] if k not in ("run", "started")]
    head = "".join(f"<th>run {r['run']}, {time.strftime('%Y-%m-%d %H:%M', time.localtime(r['started']))}</th>" for r in runs)
    body = "".join(
        f"<tr><td>{html.escape(k)}</td>"
        + "".join(f"<td>{html.escape('' if r.get(k) is None else str(r.get(k)))}</td>" for r in runs)
        + "</tr>"
        for k in fields
    )
    return f'<table class="meta"><thead><tr><th>field</th>{head}</tr></thead><tbody>{body}</tbody></table>'


STYLE = """
body{font-family:system-ui,-apple-system,'Segoe UI',sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}
h1{margin-bottom:.2em}h2{margin-top:1.6em;border-bottom:1px solid #ddd;padding-bottom:.2em}
table{border-collapse:collapse;margin:.6em 0;font-size:.92em}td,th{border:1px solid #ddd;padding:.3em .55em;vertical-align:top;text-align:left}
th{background:#f4f4f4}.small{font-size:.85em}.figs{display:flex;flex-wrap:wrap;gap:1em}.figs figure{margin:0}
figcaption{font-size:.85em;color:#555}.meta td:first-child{font-weight:600}pre{background:#f7f7f7;padding:.8em;overflow:auto;font-size:.85em}
.note{color:#555;font-size:.9em}
"""


def write_report(report: dict, out: Path, protocol_yaml: str = "") -> Path:
    """Figures and ``report.html`` (plus ``report.json``) into the folder ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    conditions = report["conditions"]
    figs = {name: measure_figure(name, m, conditions, out) for name, m in report["measures"].items()}
    curves = {name: curve_figure(name, report["curve_labels"].get(name, name), c, out) for name, c in report["curves"].items()}
    likert = likert_figure(report["likert"], conditions, out) if report["likert"] else None
    (out / "report.json").write_text(json.dumps(report, indent=1), encoding="utf-8")

    def img(f: dict, caption: str) -> str:
        return (
            f'<figure><img alt="{html.escape(caption)}" src="data:image/png;base64,{f["b64"]}" style="max-width:520px">'
            f"<figcaption>{html.escape(caption)} ({f['png']}, {f['svg']})</figcaption></figure>"
        )

    counts = report["counts"]
    eps = "".join(
        f"<tr><td>{'simulated' if r['simulated'] else 'real'}</td><td>{r['status']}</td>"
        f"<td>{'practice' if r['practice'] else 'study'}</td><td>{r['n']}</td></tr>"
        for r in counts["episodes"]
    )
    kind = "simulated participants (a dry run)" if report["simulated"] else "real participants"
    paper = ""
    if report["paper"]:
        rows = []
        for p in report["paper"]:
            ours = p.get("ours") or {}
            a = ours.get("anova") or {}
            ours_txt = f"F({a['df'][0]}, {a['df'][1]}) = {_f(a.get('F'))}, p {_p(a.get('p'))}" if a.get("F") is not None else "–"
            rows.append(
                f"<tr><td>{html.escape(p['measure'])}</td><td>{html.escape(' vs '.join(p['conditions']))}</td>"
                f"<td>F({p['paper']['df'][0]}, {p['paper']['df'][1]}) = {p['paper']['F']}, d<sub>z</sub> {_f(p['paper'].get('d_z'), 2)}</td>"
                f"<td>{ours_txt}, d<sub>z</sub> {_f(ours.get('d_z'), 2)}</td><td class=small>{html.escape(p['note'])}</td></tr>"
            )
        paper = (
            "<h2>Beside the paper</h2><table><thead><tr><th>measure</th><th>conditions</th><th>paper (people)</th>"
            f"<th>this study</th><th></th></tr></thead><tbody>{''.join(rows)}</tbody></table>"
        )
    learning_rows = "".join(
        f"<tr><td>{html.escape(m['label'])}</td><td>{html.escape(c)}</td><td>{_f(fit['slope'])} ± {_f(fit['se'], 2)}</td>"
        f"<td>p {_p(fit['p'])}</td><td>{fit['n']}</td></tr>"
        for m in report["measures"].values()
        for c, fit in m.get("learning", {}).items()
    )
    page = f"""<!doctype html><html lang="en"><head><meta charset="utf-8"><title>{html.escape(report["study"])}: report</title>
<style>{STYLE}</style></head><body>
<h1 id="title">{html.escape(report["study"])}</h1>
<p class="note">Made by <code>ase-study analyze</code> (ase-study {html.escape(str(report.get("analysed_by")))}) on {time.strftime("%Y-%m-%d %H:%M")}; every number below is computed from the store.</p>
<table class="meta" id="metadata"><tr><td>domain</td><td>{html.escape(report["domain"])}</td></tr>
<tr><td>study seed</td><td>{report["seed"]}</td></tr>
<tr><td>started</td><td>{time.strftime("%Y-%m-%d %H:%M", time.localtime(report["created"]))}</td></tr>
<tr><td>analysed</td><td>{report["participants"]} {kind}, {counts["analysed"]} episodes</td></tr>
<tr><td>in the store</td><td>{counts["participants"]["real"]} real and {counts["participants"]["simulated"]} simulated participants, {counts["participants"]["finished"]} finished</td></tr>
<tr><td>conditions</td><td>{html.escape(", ".join(conditions))}</td></tr></table>
<table id="episode-counts"><thead><tr><th>participants</th><th>status</th><th>kind</th><th>episodes</th></tr></thead><tbody>{eps}</tbody></table>
<p class="note">Practice, aborted and (in a study with real participants) simulated episodes are left out unless asked for.</p>
<h2>Dependent measures</h2>
<p class="note">Each participant's mean per condition; a one-way repeated-measures ANOVA on the participants who have every condition; paired t-tests with Holm's correction.</p>
<div id="measures">{_stats_table(report["measures"], conditions, lambda n, m: m["label"])}</div>
<div class="figs">{"".join(img(f, report["measures"][n]["label"]) for n, f in figs.items())}</div>
{paper}
<h2>Per step</h2><div class="figs" id="curves">{"".join(img(f, report["curve_labels"].get(n, n) + " by step (mean ± SE)") for n, f in curves.items()) or "<p>No per-step curves for this domain.</p>"}</div>
<h2>Questionnaire</h2><div id="likert">{_stats_table(report["likert"], conditions, lambda n, m: n) if report["likert"] else "<p>No questionnaire answers.</p>"}</div>
{img(likert, "Likert means per item (± SE)") if likert else ""}
<h2>Learning across episodes</h2>
<p class="note">OLS of each measure on the episode's index within its condition (0 = a participant's first episode of it).</p>
<table id="learning"><thead><tr><th>measure</th><th>condition</th><th>slope per episode</th><th>p</th><th>episodes</th></tr></thead><tbody>{learning_rows}</tbody></table>
<h2>Provenance</h2>
<p class="note">What ran the study: one row per run (a serve, a dry run, a resume), oldest first.</p>
<div id="provenance">{provenance_html(report.get("provenance") or [])}</div>
<h2>Protocol as it ran</h2><details><summary>YAML</summary><pre>{html.escape(protocol_yaml)}</pre></details>
<h2>Codebook</h2><div id="codebook">{codebook_html()}</div>
</body></html>"""
    path = out / "report.html"
    path.write_text(page, encoding="utf-8")
    return path
