"""Domains come from installed packages' entry points (group ``ase_study.domains``).

A package is "installed" here as a ``*.dist-info`` folder on PYTHONPATH, which is all
importlib.metadata reads: nothing in this repository names these domains.
"""

import json
import os
import sqlite3
import subprocess
import sys
from pathlib import Path

import pytest

from domains.registry import ENTRY_POINT_GROUP, available_domains, domain_entry, get_plugin

ROOT = Path(__file__).resolve().parents[1]
ASE = [sys.executable, "-m", "study_app.cli"]
SHIPPED = {"gridnav", "mnist", "lander", "carracing", "indoor"}


def _install(site: Path, dist: str, version: str, entry_points: dict[str, str], modules: dict[str, str]) -> None:
    info = site / f"{dist}-{version}.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {dist}\nVersion: {version}\n")
    lines = "".join(f"{name} = {value}\n" for name, value in entry_points.items())
    (info / "entry_points.txt").write_text(f"[{ENTRY_POINT_GROUP}]\n{lines}")
    for name, text in modules.items():
        (site / f"{name}.py").write_text(text)


MYGRID = """
from domains.gridnav.plugin import GridNavPlugin

class MyGrid(GridNavPlugin):
    name = "mygrid"
    description = "gridnav under another name, from a package outside ase-study"

PLUGIN = MyGrid()
"""


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    site = tmp_path_factory.mktemp("site")
    _install(
        site,
        "broken-domains",
        "0.3",
        {
            "crashing": "crashing_domain:PLUGIN",
            "notaplugin": "notaplugin_domain:PLUGIN",
            "misnamed": "mygrid_domain:PLUGIN",
        },
        {
            "crashing_domain": "raise RuntimeError('this package is broken on import')\n",
            "notaplugin_domain": "PLUGIN = object()\n",
        },
    )
    _install(site, "mygrid-domain", "1.2.3", {"mygrid": "mygrid_domain:PLUGIN"}, {"mygrid_domain": MYGRID})
    return site


def _run(site, *args, cwd=None):
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(site), str(ROOT)])}
    return subprocess.run([*ASE, *args], env=env, cwd=cwd, capture_output=True, text=True, timeout=300)


def test_the_shipped_domains_are_entry_points_of_ase_study():
    assert SHIPPED <= set(available_domains())
    for name in SHIPPED:
        entry = domain_entry(name)
        assert entry.distribution == "ase-study" and entry.value == f"domains.{name}.plugin:PLUGIN"
        assert get_plugin(name).name == name


def test_broken_domains_are_named_and_break_nothing_else(site):
    help_ = _run(site, "--help")
    assert help_.returncode == 0 and "simulate" in help_.stdout and not help_.stderr
    listing = _run(site, "domains")
    assert listing.returncode == 1
    lines = listing.stdout.splitlines()
    assert {line.split()[0] for line in lines} == SHIPPED | {"mygrid", "crashing", "notaplugin", "misnamed"}
    broken = {line.split()[0]: line for line in lines if " BROKEN " in line}
    assert set(broken) == {"crashing", "notaplugin", "misnamed"}
    assert "failed to load: RuntimeError: this package is broken on import" in broken["crashing"]
    assert "from broken-domains 0.3" in broken["crashing"]
    assert "not a DomainPlugin instance" in broken["notaplugin"]
    assert "names itself 'mygrid'" in broken["misnamed"]
    errors = listing.stderr.strip().splitlines()
    assert len(errors) == 3 and all(e.startswith("ase-study domains: error: domain '") for e in errors)
    rows = {r["name"]: r for r in json.loads(_run(site, "domains", "--json").stdout)}
    assert rows["mygrid"]["distribution"] == "mygrid-domain" and rows["mygrid"]["version"] == "1.2.3"
    assert rows["gridnav"]["conditions"][:1] == ["unassisted"] and "error" in rows["crashing"]
    # the others still run
    ok = _run(site, "protocol", "check", str(ROOT / "protocols/gridnav.yaml"))
    assert ok.returncode == 0, ok.stderr


def test_a_protocol_naming_a_broken_domain_gets_its_problem_in_one_line(site, tmp_path):
    proto = tmp_path / "p.yaml"
    proto.write_text((ROOT / "protocols/gridnav_sim.yaml").read_text().replace("domain: gridnav", "domain: crashing"))
    out = _run(site, "simulate-study", str(proto), "--participants", "1", "--db", str(tmp_path / "x.sqlite"))
    assert out.returncode == 2
    assert out.stderr.strip().count("\n") == 0 and "RuntimeError: this package is broken on import" in out.stderr
    assert "Traceback" not in out.stderr and not (tmp_path / "x.sqlite").exists()


def test_a_domain_from_another_package_runs_a_study(site, tmp_path):
    proto = tmp_path / "p.yaml"
    proto.write_text((ROOT / "protocols/gridnav_sim.yaml").read_text().replace("domain: gridnav", "domain: mygrid"))
    db = tmp_path / "d.sqlite"
    run = _run(site, "simulate-study", str(proto), "--participants", "1", "--db", str(db), cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    replay = _run(site, "replay", "--db", str(db), cwd=tmp_path)
    assert replay.returncode == 0, replay.stderr + replay.stdout
    with sqlite3.connect(db) as con:  # provenance: the version of the package that declares the domain
        (record,) = [json.loads(r[0]) for r in con.execute("SELECT provenance FROM study_runs")]
    assert (record["domain"], record["domain_distribution"], record["domain_version"]) == ("mygrid", "mygrid-domain", "1.2.3")
