"""The example outside the core (examples/frozenlake): installed as a package (a
dist-info folder on the path, as tests/test_domain_discovery.py does), a simulated study
where ASE beats unassisted on success, paired over the same tasks; and the same study with
the ASE condition's assistant replaced by the unassisted one shows no such gain."""

import dataclasses
from pathlib import Path

import pytest

from domains import registry
from sessions.analysis.study import StudyAnalysis
from sessions.run.simulate import simulate_study
from sessions.store import Reader

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "frozenlake"
STUDY = EXAMPLE / "frozenlake_fog" / "study.yaml"
PARTICIPANTS = 8


def install(site: Path, dist: str, name: str, value: str) -> None:
    info = site / f"{dist}-0.1.0.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {dist}\nVersion: 0.1.0\n")
    (info / "entry_points.txt").write_text(f"[{registry.ENTRY_POINT_GROUP}]\n{name} = {value}\n")


@pytest.fixture
def fog(tmp_path, monkeypatch):
    """The example's plugin, found through its entry point."""
    install(tmp_path / "site", "frozenlake-fog", "frozenlake_fog", "frozenlake_fog.plugin:PLUGIN")
    monkeypatch.syspath_prepend(str(EXAMPLE))
    monkeypatch.syspath_prepend(str(tmp_path / "site"))
    registry.refresh()
    yield registry.get_plugin("frozenlake_fog")
    monkeypatch.undo()
    registry.refresh()


def study(tmp_path) -> StudyAnalysis:
    db = tmp_path / "fog.sqlite"
    summary = simulate_study(STUDY, PARTICIPANTS, db, progress=False)
    assert summary["episodes"] == {"finished": PARTICIPANTS * 15}
    return StudyAnalysis(Reader.open(db), simulated=True)


def test_ase_beats_unassisted(fog, tmp_path):
    analysis = study(tmp_path)
    d = analysis.paired("success", "ase", "unassisted")
    assert d["n"] == PARTICIPANTS * 5
    assert d["diff"] > 0.1 and d["p"] < 0.05, d
    assert analysis.final_params()["theta"] < 0.05  # the blind column learned (the user's theta is 0)


def test_no_gain_when_ase_shows_the_ambient_report(fog, tmp_path, monkeypatch):
    conditions = dict(fog.conditions())
    conditions["ase"] = dataclasses.replace(conditions["ase"], make=conditions["unassisted"].make)
    monkeypatch.setitem(fog.__dict__, "_conditions", conditions)
    d = study(tmp_path).paired("success", "ase", "unassisted")
    assert not (d["diff"] > 0 and d["p"] < 0.05), d


def test_ase_beats_unassisted_for_a_user_outside_its_family(fog, tmp_path):
    """A user ASE's family cannot express (its policy at temperature 2, the model's at 1;
    its own dynamics noise too): the learned theta still pays, in a larger study (its gain
    is smaller: +0.125 to +0.175 with 16 participants at study seeds 11-13). A forgetful
    user with lapses (forget 0.1, lapse 0.05) gains nothing reliable (-0.11 to +0.15), so
    it is not asserted here."""
    import yaml

    data = yaml.safe_load(STUDY.read_text())
    data.update(seed=11, simulated_user={"name": "temperature", "options": {"theta": 0.0, "temperature": 2.0}})
    path = tmp_path / "outside.yaml"
    path.write_text(yaml.safe_dump(data))
    db = tmp_path / "outside.sqlite"
    simulate_study(path, 6 * PARTICIPANTS, db, progress=False)
    d = StudyAnalysis(Reader.open(db), simulated=True).paired("success", "ase", "unassisted")
    assert d["n"] == 6 * PARTICIPANTS * 5
    assert d["diff"] > 0.05 and d["p"] < 0.05, d
