"""``ase-study analyze``: the paper's statistics from a store, checked by hand, and the report."""

from __future__ import annotations

import csv
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from sessions.analysis.report import anova_rm, build_report, paired_posthoc
from sessions.analysis.study import StudyAnalysis
from sessions.run.simulate import simulate_study
from sessions.store.codebook import CODEBOOK, TIDY_CODEBOOK
from sessions.store.export import export_store

ROOT = Path(__file__).resolve().parents[1]
SMALL = ROOT / "tests" / "data" / "gridnav_small.yaml"

# a small fixed data set: 4 participants x 3 conditions
FIXED = {
    "p1": {"a": 8.0, "b": 6.0, "c": 7.0},
    "p2": {"a": 9.0, "b": 7.0, "c": 9.0},
    "p3": {"a": 7.0, "b": 4.0, "c": 6.0},
    "p4": {"a": 10.0, "b": 6.0, "c": 8.0},
}


def hand_anova(table, conds):
    """One-way repeated-measures ANOVA from its sums of squares."""
    y = np.array([[row[c] for c in conds] for row in table.values()])
    n, k = y.shape
    grand = y.mean()
    ss_cond = n * ((y.mean(axis=0) - grand) ** 2).sum()
    ss_subj = k * ((y.mean(axis=1) - grand) ** 2).sum()
    ss_err = ((y - grand) ** 2).sum() - ss_cond - ss_subj
    df1, df2 = k - 1, (k - 1) * (n - 1)
    F = (ss_cond / df1) / (ss_err / df2)
    return F, df1, df2, stats.f.sf(F, df1, df2), ss_cond / (ss_cond + ss_err)


def test_anova_matches_a_hand_computation():
    F, df1, df2, p, eta = hand_anova(FIXED, "abc")
    got = anova_rm(FIXED, list("abc"))
    assert got["df"] == [df1, df2] == [2, 6]
    assert got["F"] == pytest.approx(F) and got["p"] == pytest.approx(p) and got["eta2_p"] == pytest.approx(eta)
    assert F == pytest.approx(25.3636, rel=1e-4)  # SS_cond 15.5 over 2 df, SS_error 1.8333 over 6 df


def test_posthoc_pairs_are_paired_t_tests_with_holm():
    pairs = paired_posthoc(FIXED, list("abc"))
    raw = {}
    for x, y in (("a", "b"), ("a", "c"), ("b", "c")):
        d = np.array([FIXED[p][x] - FIXED[p][y] for p in FIXED])
        t = d.mean() / (d.std(ddof=1) / math.sqrt(len(d)))
        raw[(x, y)] = (d.mean(), 2 * stats.t.sf(abs(t), len(d) - 1), d.mean() / d.std(ddof=1))
    order = sorted(raw, key=lambda k: raw[k][1])  # Holm: the i-th smallest p times (m - i), kept monotone
    holm, running = {}, 0.0
    for i, key in enumerate(order):
        running = max(running, min(1.0, (len(order) - i) * raw[key][1]))
        holm[key] = running
    for e in pairs:
        diff, p, dz = raw[(e["a"], e["b"])]
        assert e["diff"] == pytest.approx(diff) and e["p"] == pytest.approx(p) and e["d_z"] == pytest.approx(dz)
        assert e["p_holm"] == pytest.approx(holm[(e["a"], e["b"])])


def test_incomplete_participants_are_left_out_of_the_anova():
    table = {**FIXED, "p5": {"a": 1.0, "b": 100.0}}  # no c
    assert anova_rm(table, list("abc"))["n"] == 4
    assert anova_rm(table, list("ab"))["n"] == 5
    assert anova_rm({"p1": {"a": 1.0, "b": 2.0}}, ["a", "b"]) is None  # one participant: no test


@pytest.fixture(scope="module")
def dry_run(tmp_path_factory):
    db = tmp_path_factory.mktemp("report") / "dry.sqlite"
    simulate_study(SMALL, 4, db, progress=False)
    return db


def test_the_report_is_what_the_store_holds(dry_run):
    analysis = StudyAnalysis.open(dry_run)
    report = build_report(analysis)
    assert report["participants"] == 4 and report["simulated"] is True
    assert report["conditions"] == ["unassisted", "naive_ase", "ase"]
    # time to goal by hand from the stored step rows: the first step at the goal pose
    store = analysis.store
    by_hand: dict[str, dict[str, list[float]]] = {}
    for p in store.participants(1):
        for ep in store.episodes(p["id"], status="finished"):
            if ep["practice"]:
                continue
            steps = [json.loads(s["measures"]) for s in store.steps(ep["id"])]
            hit = next((t + 1 for t, m in enumerate(steps) if m["at_goal"]), len(steps))
            by_hand.setdefault(p["pid"], {}).setdefault(ep["condition"], []).append(hit)
    table = report["measures"]["time_to_goal"]["per_participant"]
    for pid, row in by_hand.items():
        for cond, hits in row.items():
            assert table[pid][cond] == pytest.approx(np.mean(hits))
    assert report["measures"]["time_to_goal"]["anova"]["df"] == [2, 6]
    assert report["measures"]["time_to_goal"]["anova"] == anova_rm(table, report["conditions"])
    # the questionnaire: 2 items after the baseline's conditions, 1 after ASE
    assert set(report["likert"]) == {"I was often able to infer my current position and orientation", "I often found the guidance helpful"}
    helpful = report["likert"]["I often found the guidance helpful"]
    assert set(helpful["means"]) == {"unassisted", "naive_ase", "ase"} and helpful["anova"]["n"] == 4
    assert report["counts"]["episodes"] and report["counts"]["analysed"] == 4 * 6


def test_practice_and_aborted_episodes_are_left_out_unless_asked(dry_run, tmp_path):
    assert len(StudyAnalysis.open(dry_run).episodes()) == 24
    with_practice = StudyAnalysis.open(dry_run, include_practice=True)
    assert len(with_practice.episodes()) == 28
    assert build_report(with_practice)["counts"]["analysed"] == 28


def test_analyze_writes_a_report_folder_with_every_figure_and_table(dry_run, tmp_path):
    out = tmp_path / "report"
    r = subprocess.run(
        [sys.executable, "-m", "study_app.cli", "analyze", "--db", str(dry_run), "--out", str(out), "--json"],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=ROOT,
    )
    assert r.returncode == 0, r.stderr
    report = json.loads(r.stdout)
    assert set(report) >= {"study", "participants", "measures", "likert"}
    for name, m in report["measures"].items():
        assert set(m) >= {"means", "se", "anova", "pairs"}
        assert (out / f"measure_{name}.png").stat().st_size > 1000 and (out / f"measure_{name}.svg").is_file()
    assert (out / "likert.png").is_file() and json.loads((out / "report.json").read_text())["study"] == report["study"]
    page = (out / "report.html").read_text()
    for anchor in ('id="metadata"', 'id="episode-counts"', 'id="measures"', 'id="likert"', 'id="learning"', 'id="codebook"'):
        assert anchor in page
    assert page.count("data:image/png;base64,") == len(report["measures"]) + len(report["curves"]) + 1
    assert 'src="http' not in page  # self-contained


def test_analyze_refuses_a_store_with_several_studies_until_one_is_named(dry_run, tmp_path):
    import shutil

    db = tmp_path / "two.sqlite"
    shutil.copy(dry_run, db)
    simulate_study(SMALL, 1, db, progress=False, study_name="second")
    r = subprocess.run(
        [sys.executable, "-m", "study_app.cli", "analyze", "--db", str(db)], capture_output=True, text=True, timeout=120, cwd=ROOT
    )
    assert r.returncode == 2 and "name one study to analyse (--study NAME)" in r.stderr
    r = subprocess.run(
        [sys.executable, "-m", "study_app.cli", "analyze", "--db", str(db), "--study", "second"],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=ROOT,
    )
    assert r.returncode == 0 and "1 simulated participants" in r.stdout


def test_export_has_readable_columns_and_a_codebook_of_every_column(dry_run, tmp_path):
    from sessions.store import Reader

    store = Reader.open(dry_run)
    export_store(store, tmp_path / "out")
    store.close()
    out = tmp_path / "out"
    documented = {(row["file"], row["column"]) for row in csv.DictReader((out / "codebook.csv").open())}
    for table in [*CODEBOOK, *TIDY_CODEBOOK]:
        if table == "manifest":
            continue
        with (out / f"{table}.csv").open() as fh:
            reader = csv.DictReader(fh)
            first = next(reader, {})
        for col in reader.fieldnames:
            documented_as = "measure_<name>" if col.startswith("measure_") else col
            assert (f"{table}.csv", documented_as) in documented, f"{table}.{col} is not in the codebook"
        if first.get("created"):
            assert first["created_iso"].startswith("20") and first["created_iso"].endswith("+00:00")
    with (out / "steps.csv").open() as fh:
        step = next(csv.DictReader(fh))
    assert step["logged_iso"] and "shown_name" in step


@pytest.mark.slow
def test_a_dry_run_of_the_shipped_gridnav_study_shows_the_papers_effect(tmp_path):
    """12 simulated participants through protocols/gridnav.yaml (about 2.5 minutes): ASE's
    time to goal is below unassisted's, significantly, as the paper found (F(1, 11) = 18.02)."""
    db = tmp_path / "gridnav12.sqlite"
    simulate_study(ROOT / "protocols" / "gridnav.yaml", 12, db, progress=False)
    report = build_report(StudyAnalysis.open(db))
    ttg = report["measures"]["time_to_goal"]
    assert report["participants"] == 12 and ttg["means"]["ase"] < ttg["means"]["unassisted"]
    ours = report["paper"][0]["ours"]["anova"]
    assert report["paper"][0]["paper"]["F"] == 18.02 and ours["df"] == [1, 11] and ours["p"] < 0.05
    print(json.dumps({"means": ttg["means"], "anova": ttg["anova"], "ase_vs_unassisted": ours}))
