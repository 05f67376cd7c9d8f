"""`ase-study new-domain NAME --out DIR` writes a package that, installed (a dist-info
folder and the package on PYTHONPATH, which is what importlib.metadata reads), passes
check-domain, runs simulate-study on its protocol and analyze; bad input is one line."""

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def ase(*args, env=None, cwd=None):
    return subprocess.run([sys.executable, "-m", "study_app.cli", *args], env=env, cwd=cwd, capture_output=True, text=True, timeout=300)


def test_generated_package_installs_checks_simulates_and_analyzes(tmp_path):
    out = tmp_path / "demo"
    made = ase("new-domain", "demo_task", "--out", str(out))
    assert made.returncode == 0, made.stderr
    python = [p for p in out.rglob("*.py")]
    assert sum(len(p.read_text().splitlines()) for p in python) < 250
    assert (out / "pyproject.toml").read_text().count('demo_task = "demo_task.plugin:PLUGIN"') == 1
    info = tmp_path / "site" / "demo_task-0.1.0.dist-info"  # what pip install -e records, by hand
    info.mkdir(parents=True)
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: demo-task\nVersion: 0.1.0\n")
    (info / "entry_points.txt").write_text("[ase_study.domains]\ndemo_task = demo_task.plugin:PLUGIN\n")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tmp_path / "site"), str(out), str(ROOT)])}
    check = ase("check-domain", "demo_task", env=env)
    assert check.returncode == 0 and check.stdout.strip() == "demo_task: ok", check.stdout + check.stderr
    db = tmp_path / "demo.sqlite"
    sim = ase("simulate-study", str(out / "demo_task" / "study.yaml"), "--participants", "4", "--db", str(db), env=env)
    assert sim.returncode == 0 and "ran 4 participants" in sim.stdout and "finished 36" in sim.stdout, sim.stderr
    report = ase("analyze", "--db", str(db), env=env)
    assert report.returncode == 0 and "4 simulated participants, 36 episodes" in report.stdout, report.stderr
    own = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", str(out / "tests")],
        env=env,
        cwd=out,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert own.returncode == 0, own.stdout[-2000:]


def test_bad_names_and_folders_are_refused_in_one_line(tmp_path):
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "x").write_text("")
    cases = {
        ("9lives", "a"): "not a lower-case Python identifier",
        ("gridnav", "b"): "already installed",
        ("json", "c"): "already importable",
        ("fine_name", "full"): "is not an empty folder",
    }
    for (name, folder), text in cases.items():
        r = ase("new-domain", name, "--out", str(tmp_path / folder))
        assert r.returncode == 2 and text in r.stderr and r.stderr.count("\n") == 1, r.stderr
        assert not (tmp_path / "a").exists()
