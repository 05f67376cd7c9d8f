"""A self-contained ``report.html`` (plus ``report.json`` and the figures) from
`sessions.analysis.report`.

The page is the Jinja2 template ``templates/report.html.j2``, autoescaped like the
participant pages: every string that comes from a study (its name, conditions, questionnaire
items, the protocol as it ran, provenance) is escaped; only the template's own markup is
HTML. It embeds the PNGs of `sessions.analysis.figures` (no external files) with the tables,
the study's metadata, participant counts, the protocol as it ran and the codebook.
"""

from __future__ import annotations

import json
import time
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

import jinja2

from sessions.analysis.figures import curve_figure, likert_figure, measure_figure, p_text
from sessions.store.codebook import CODEBOOK


def number(x: Any, digits: int = 3) -> str:
    """A value for a table cell: floats to ``digits`` significant digits, None as a dash."""
    if x is None:
        return "–"
    if isinstance(x, float):
        return f"{x:.{digits}g}"
    return str(x)


def _when(seconds: float) -> str:
    return time.strftime("%Y-%m-%d %H:%M", time.localtime(seconds))


def _template_source(name: str) -> str:
    return resources.files("sessions.analysis").joinpath("templates", name).read_text(encoding="utf-8")


@lru_cache(maxsize=1)
def environment() -> jinja2.Environment:
    env = jinja2.Environment(
        loader=jinja2.FunctionLoader(_template_source),
        autoescape=True,
        trim_blocks=True,
        lstrip_blocks=True,
        undefined=jinja2.StrictUndefined,
    )
    env.filters.update(num=number, p=p_text, when=_when)
    return env


def write_report(report: dict, out: Path, protocol_yaml: str = "") -> Path:
    """Figures and ``report.html`` (plus ``report.json``) into the folder ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    conditions = report["conditions"]
    figures = {name: measure_figure(name, m, conditions, out) for name, m in report["measures"].items()}
    curves = {name: curve_figure(name, report["curve_labels"].get(name, name), c, out) for name, c in report["curves"].items()}
    likert = likert_figure(report["likert"], conditions, out) if report["likert"] else None
    (out / "report.json").write_text(json.dumps(report, indent=1), encoding="utf-8")
    page = (
        environment()
        .get_template("report.html.j2")
        .render(
            report=report,
            figures=figures,
            curves=curves,
            likert=likert,
            protocol_yaml=protocol_yaml,
            codebook=CODEBOOK,
            made=time.strftime("%Y-%m-%d %H:%M"),
        )
    )
    path = out / "report.html"
    path.write_text(page, encoding="utf-8")
    return path
