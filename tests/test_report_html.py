"""report.html is an autoescaped template: whatever a study writes (its name, title,
description, instructions, questionnaire items, conditions, notes, provenance) is shown as
text, never run as markup."""

from __future__ import annotations

from html.parser import HTMLParser
from pathlib import Path

from sessions.analysis.report import build_report
from sessions.analysis.report_html import write_report
from sessions.analysis.study import StudyAnalysis
from sessions.run.simulate import simulate_study

SCRIPT = "<script>alert(1)</script>"
AMP = "Tom & Jerry"
QUOTE = '" onerror="alert(2)'  # would open an attribute of the figure's <img alt="...">
HOSTILE = f"{SCRIPT} {AMP} {QUOTE}"


class _Page(HTMLParser):
    """The tags, attributes and text of a page as a browser reads them."""

    def __init__(self, text: str):
        super().__init__(convert_charrefs=True)
        self.tags: list[str] = []
        self.attributes: set[str] = set()
        self.texts: list[str] = []
        self.feed(text)

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        self.attributes.update(name for name, _ in attrs)
        self.texts.extend(value for name, value in attrs if name == "alt")

    def handle_data(self, data):
        self.texts.append(data)


def _assert_shown_as_text(page: str, where: str) -> _Page:
    parsed = _Page(page)
    assert "script" not in parsed.tags and "onerror" not in parsed.attributes, where
    assert SCRIPT not in page and "&lt;script&gt;alert(1)&lt;/script&gt;" in page, where
    assert AMP not in page and "Tom &amp; Jerry" in page, where
    return parsed


def _report(condition: str, item: str) -> dict:
    """A report as `build_report` shapes it, with study-controlled text in every place it can be."""
    conditions = [condition, "ase"]
    stats = {
        "means": {condition: 2.0, "ase": 1.0},
        "se": {condition: 0.5, "ase": 0.25},
        "anova": {"F": 12.0, "df": [1, 3], "p": 0.0004, "eta2_p": 0.8, "n": 4},
        "pairs": [{"a": condition, "b": "ase", "diff": 1.0, "d_z": 0.9, "p_holm": 0.04}],
        "per_participant": {"p1": {condition: 2.5, "ase": 1.0}, "p2": {condition: 1.5, "ase": 1.0}},
    }
    return {
        "study": HOSTILE,
        "domain": "gridnav",
        "seed": 7,
        "created": 0.0,
        "simulated": True,
        "participants": 2,
        "conditions": conditions,
        "counts": {
            "participants": {"real": 0, "simulated": 2, "finished": 2},
            "episodes": [{"simulated": True, "status": "finished", "practice": False, "n": 4}],
            "analysed": 4,
        },
        "measures": {"m": {"label": HOSTILE, **stats, "learning": {condition: {"slope": 0.1, "se": 0.05, "p": 0.2, "n": 2}}}},
        "likert": {item: stats},
        "curves": {"m": {c: {"mean": [1.0, 2.0], "se": [0.1, None]} for c in conditions}},
        "curve_labels": {"m": HOSTILE},
        "paper": [
            {"measure": "m", "conditions": conditions, "note": HOSTILE, "paper": {"F": 18.02, "df": [1, 11], "d_z": 1.2}, "ours": None}
        ],
        "analysed_by": "0.1.0",
        "provenance": [{"run": 1, "started": 0.0, "command": HOSTILE, "ase_study": "0.1.0"}],
    }


def test_every_study_controlled_text_of_the_report_is_escaped(tmp_path):
    item = f"I liked it {HOSTILE}"
    page = write_report(_report(f"cond {HOSTILE}", item), tmp_path / "rep", f"title: {HOSTILE}\n").read_text()
    parsed = _assert_shown_as_text(page, "report.html")
    shown = "".join(parsed.texts)
    for text in (HOSTILE, item, f"cond {HOSTILE}", f"title: {HOSTILE}"):
        assert text in shown  # shown as it was written, not dropped
    assert page.count("d<sub>z</sub>") == 4 and "p<sub>Holm</sub>" in page  # the template's own markup stays markup
    assert page.count("data:image/png;base64,") == 3


SMALL_HOSTILE = f"""
name: 'study {HOSTILE}'
domain: gridnav
title: 'Title {HOSTILE}'
description: 'Description {HOSTILE}'
seed: 3
options: {{end_at_goal: false}}
instructions: 'Instructions {HOSTILE}'
blocks:
  - name: only
    conditions: [unassisted, naive_ase]
    ordering: counterbalanced
    episodes: 2
    questionnaire:
      items: ['Item {HOSTILE}']
"""


def test_a_protocols_own_words_are_escaped_in_the_report_it_gives(tmp_path):
    protocol = tmp_path / "hostile.yaml"
    protocol.write_text(SMALL_HOSTILE)
    db = tmp_path / "h.sqlite"
    simulate_study(protocol, 2, db, progress=False)
    analysis = StudyAnalysis.open(db)
    report = build_report(analysis)
    page = write_report(report, tmp_path / "rep", analysis.study["protocol_yaml"]).read_text()
    analysis.store.close()
    shown = "".join(_assert_shown_as_text(page, "report.html").texts)
    for text in (f"study {HOSTILE}", f"Title {HOSTILE}", f"Description {HOSTILE}", f"Instructions {HOSTILE}", f"Item {HOSTILE}"):
        assert text in shown, text
    assert Path(tmp_path / "rep" / "likert.png").is_file()
