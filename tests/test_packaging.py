"""The installable package: a wheel that works from any folder and writes nothing into itself,
shipped protocols by name, ``init``, the cache folder, and the one-line refusals of a missing
extra (simulated in a subprocess: the module is made unimportable, nothing is uninstalled)."""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import sys
import sysconfig
import tomllib
from importlib import metadata
from pathlib import Path

import pytest

from sessions.protocol import ProtocolError, resolve_protocol, shipped_protocols

ROOT = Path(__file__).resolve().parents[1]
PROTOCOLS = sorted(p.stem for p in (ROOT / "protocols").glob("*.yaml"))


def _cli(args: list[str], cwd: Path, shim: str = "", env: dict | None = None, timeout: float = 300):
    """``ase-study ARGS`` in a fresh interpreter; ``shim`` runs first (e.g. makes a module unimportable)."""
    code = f"import sys\n{shim}\nfrom study_app.cli import main\nsys.exit(main(sys.argv[1:]))"
    return subprocess.run(
        [sys.executable, "-c", code, *args], cwd=cwd, capture_output=True, text=True, timeout=timeout, env={**os.environ, **(env or {})}
    )


def _main(args: list[str], capsys) -> tuple[int, str, str]:
    """``ase-study ARGS`` in this process (the caller chdirs): exit code, stdout, stderr."""
    from study_app.cli import main

    try:
        code = main(args)
    except SystemExit as exc:  # argparse's refusals
        code = exc.code
    out = capsys.readouterr()
    return code, out.out, out.err


# -- (a) the wheel, installed outside the checkout --------------------------------------------
def _files(site: Path, tops: list[str]) -> dict[str, str]:
    """Every file of the installed package (its packages and dist-info) -> its SHA-256."""
    out = {}
    for top in tops:
        for f in sorted((site / top).rglob("*")):
            if f.is_file():
                out[str(f.relative_to(site))] = hashlib.sha256(f.read_bytes()).hexdigest()
    return out


def test_the_wheel_installed_elsewhere_runs_a_study_from_an_empty_folder_and_writes_nothing_into_itself(tmp_path):
    src = tmp_path / "src"  # a copy: the build writes build/ and egg-info beside the sources
    shutil.copytree(
        ROOT,
        src,
        ignore=shutil.ignore_patterns(
            ".git", ".venv*", "__pycache__", "build", "dist", "*.egg-info", ".cache", "tests", "*.sqlite*", "site", "artifacts"
        ),  # artifacts/: screenshots, which other pytest-xdist workers may be writing as it copies
    )
    wheels = tmp_path / "wheels"
    r = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", "-w", str(wheels), str(src)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    (wheel,) = wheels.glob("ase_study-*.whl")
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True, timeout=120)
    python = venv / "bin" / "python"
    site = Path(
        subprocess.run(
            [str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"], capture_output=True, text=True, check=True
        ).stdout.strip()
    )
    # the dependencies come from this environment's site-packages (a .pth line adds a path and
    # runs none of that folder's own .pth files, so the checkout's editable finder stays out)
    (site / "ase-deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    r = subprocess.run(
        [sys.executable, "-m", "pip", "--python", str(python), "install", "-q", "--no-deps", str(wheel)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    tops = sorted(
        {p.name for p in site.iterdir() if p.name in ("assistant", "domains", "sessions", "study_app") or p.name.startswith("ase_study-")}
    )
    assert len(tops) == 5, tops
    before = _files(site, tops)
    assert {f"sessions/shipped_protocols/{name}.yaml" for name in PROTOCOLS} <= set(before)

    work = tmp_path / "empty"
    work.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    env["ASE_STUDY_CACHE"] = str(tmp_path / "cache")
    exe = str(venv / "bin" / "ase-study")

    def run(*args: str) -> str:
        r = subprocess.run([exe, *args], cwd=work, capture_output=True, text=True, timeout=300, env=env)
        assert r.returncode == 0, f"ase-study {' '.join(args)}: {r.stderr[-2000:]}"
        return r.stdout

    code = "import json, sys, sessions, study_app; print(json.dumps([sessions.__file__, study_app.__file__, sys.path]))"
    *files, path = json.loads(
        subprocess.run([str(python), "-c", code], cwd=work, capture_output=True, text=True, env=env, check=True).stdout
    )
    assert all(f.startswith(str(site)) for f in files)  # the installed copy
    deps = sysconfig.get_paths()["purelib"]  # the checkout is not on sys.path (only this environment's dependencies)
    assert not [p for p in path if p != deps and (p == str(ROOT) or p.startswith(f"{ROOT}{os.sep}"))], path
    version = metadata.version("ase-study")
    assert run("--version").strip() == f"ase-study {version}"
    listed = run("protocols")
    assert all(name in listed for name in PROTOCOLS)
    run("init", "study1")
    assert (work / "study1" / "protocol.yaml").read_text() == (ROOT / "protocols" / "gridnav.yaml").read_text()
    run("simulate-study", "study1/protocol.yaml", "--participants", "2", "--db", "d.sqlite")
    run("analyze", "--db", "d.sqlite", "--out", "rep")
    report = (work / "rep" / "report.html").read_text()
    assert f"ase-study {version}" in report and 'id="provenance"' in report
    assert _files(site, tops) == before  # nothing written into the installed package, nothing changed
    import sqlite3

    (record,) = [json.loads(r[0]) for r in sqlite3.connect(work / "d.sqlite").execute("SELECT provenance FROM study_runs")]
    assert record["ase_study"] == version and record["git_commit"] is None  # an installed package: no commit


def test_pyproject_lists_every_package_on_disk():
    """pyproject.toml lists the packages (to map protocols/ into the wheel): a new one must be listed."""
    from setuptools import find_namespace_packages

    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    found = {
        p
        for p in find_namespace_packages(str(ROOT), include=["assistant*", "domains*", "sessions*", "study_app*"])
        if "__pycache__" not in p
    }
    assert set(config["packages"]) == found | {"sessions.shipped_protocols"}
    assert config["package-dir"] == {"sessions.shipped_protocols": "protocols"}


# -- (e) shipped protocols by name ----------------------------------------------------------
def test_shipped_protocols_are_read_as_package_data_and_named_by_any_command(tmp_path, monkeypatch, capsys):
    shipped = shipped_protocols()
    assert sorted(shipped) == PROTOCOLS
    assert all(path.read_text() == (ROOT / "protocols" / f"{name}.yaml").read_text() for name, path in shipped.items())
    monkeypatch.chdir(tmp_path)
    code, out, _ = _main(["protocol", "check", "gridnav", "lander_sim"], capsys)
    assert code == 0 and "gridnav.yaml: ok (gridnav" in out and "lander_sim.yaml: ok (lander" in out
    code, out, _ = _main(["protocol", "plan", "gridnav", "--participants", "2"], capsys)
    assert code == 0 and out.strip()
    code, out, _ = _main(["protocols", "--json"], capsys)
    rows = {row["name"]: row for row in json.loads(out)}
    assert sorted(rows) == PROTOCOLS and rows["lander_sim"]["domain"] == "lander" and rows["gridnav"]["description"]


def test_an_existing_path_wins_over_a_shipped_name(tmp_path, monkeypatch, capsys):
    mine = (ROOT / "tests" / "data" / "gridnav_small.yaml").read_text()
    (tmp_path / "gridnav").write_text(mine)
    monkeypatch.chdir(tmp_path)
    assert resolve_protocol("gridnav") == Path("gridnav")
    code, out, _ = _main(["protocol", "check", "gridnav"], capsys)
    assert code == 0 and out.startswith("gridnav: ok")
    assert resolve_protocol("missing.yaml") == Path("missing.yaml")  # a path stays a path: "no such protocol file"


def test_an_unknown_name_gets_one_line_listing_the_shipped_ones(tmp_path, monkeypatch, capsys):
    with pytest.raises(ProtocolError) as info:
        resolve_protocol("gridnab")
    assert info.value.errors == [f"gridnab: no such protocol file, and no shipped protocol of that name (shipped: {', '.join(PROTOCOLS)})"]
    monkeypatch.chdir(tmp_path)
    for args in (
        ["serve", "gridnab", "--port", "0"],
        ["simulate-study", "gridnab"],
        ["protocol", "check", "gridnab"],
        ["links", "gridnab"],
        ["power", "gridnab", "--participants", "4,8"],
        ["simulate", "gridnav", "--protocol", "gridnab"],
    ):
        code, _, err = _main(args, capsys)
        lines = err.strip().splitlines()
        assert code == 2 and len(lines) == 1 and "no shipped protocol of that name (shipped: carracing," in lines[0], (args, err)
    assert list(tmp_path.iterdir()) == []  # nothing written


# -- (d) init ----------------------------------------------------------------------------------
def test_init_writes_a_study_folder(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    code, _, err = _main(["init", "mystudy", "--from", "lander"], capsys)
    assert code == 0, err
    folder = tmp_path / "mystudy"
    assert sorted(p.name for p in folder.iterdir()) == [".gitignore", "README.md", "protocol.yaml"]
    assert (folder / "protocol.yaml").read_text() == (ROOT / "protocols" / "lander.yaml").read_text()
    readme = (folder / "README.md").read_text()
    for command in ("protocol check", "protocol plan", "simulate-study", "serve", "links", "analyze", "export"):
        assert f"ase-study {command} " in readme
    ignored = (folder / ".gitignore").read_text().split()
    assert {"*.sqlite", "*.sqlite-wal", "export/", "report/"} <= set(ignored)
    assert _main(["protocol", "check", "mystudy/protocol.yaml"], capsys)[0] == 0
    (tmp_path / "empty").mkdir()
    assert _main(["init", "empty"], capsys)[0] == 0  # an empty folder is fine; gridnav by default
    assert (tmp_path / "empty" / "protocol.yaml").read_text() == (ROOT / "protocols" / "gridnav.yaml").read_text()


@pytest.mark.parametrize("case", ["not empty", "a file", "unknown --from"])
def test_init_refuses_in_one_line(tmp_path, monkeypatch, capsys, case):
    target, args = tmp_path / "s", []
    if case == "not empty":
        target.mkdir()
        (target / "notes.txt").write_text("mine")
    elif case == "a file":
        target.write_text("mine")
    else:
        args = ["--from", "gridnab"]
    monkeypatch.chdir(tmp_path)
    code, _, err = _main(["init", "s", *args], capsys)
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and lines[0].startswith("ase-study init: error: ")
    assert {
        "not empty": "s: exists and is not empty",
        "a file": "s: exists and is a file",
        "unknown --from": "gridnab: no such protocol file, and no shipped protocol",
    }[case] in lines[0]
    assert not (tmp_path / "s").is_dir() or [p.name for p in (tmp_path / "s").iterdir()] == ["notes.txt"]


# -- the cache folder ----------------------------------------------------------------------------
def test_caches_live_in_the_user_cache_folder_or_ase_study_cache(tmp_path, monkeypatch):
    import platformdirs

    from domains.cache import cache_dir, cache_root
    from domains.carracing.networks import TrainConfig as CarConfig
    from domains.carracing.networks import cache_path as car_cache
    from domains.mnist.data import load_digits
    from domains.mnist.networks import TrainConfig as MnistConfig
    from domains.mnist.networks import cache_path as mnist_cache

    monkeypatch.delenv("ASE_STUDY_CACHE", raising=False)
    assert cache_root() == Path(platformdirs.user_cache_dir("ase-study", appauthor=False))
    monkeypatch.setenv("ASE_STUDY_CACHE", str(tmp_path / "c"))
    assert cache_dir("mnist") == tmp_path / "c" / "mnist"
    assert car_cache(CarConfig.preset("tiny")).parent == tmp_path / "c" / "carracing"
    assert mnist_cache(load_digits(), MnistConfig()).parent == tmp_path / "c" / "mnist"
    assert car_cache(CarConfig.preset("tiny"), tmp_path / "mine").parent == tmp_path / "mine"  # --cache-dir still wins
    assert mnist_cache(load_digits(), MnistConfig(), str(tmp_path / "mine")).parent == tmp_path / "mine"
    for package in ("domains", "sessions", "study_app", "assistant"):  # nothing resolves a cache beside the code
        for f in (ROOT / package).rglob("*.py"):
            assert '".cache"' not in f.read_text(), f


# -- (c) a missing extra ---------------------------------------------------------------------------
PG = "postgresql://nobody@127.0.0.1:1/none"


@pytest.mark.parametrize(
    "args, shim, message",
    [
        (
            ["serve", "gridnav", "--port", "0", "--db", PG],
            "psycopg",
            "--db postgresql://... needs the postgres extra: pip install 'ase-study[postgres]'",
        ),
        (
            ["simulate-study", "gridnav_sim", "--participants", "1", "--db", PG],
            "psycopg",
            "--db postgresql://... needs the postgres extra: pip install 'ase-study[postgres]'",
        ),
        (
            ["power", "gridnav", "--participants", "4,8", "--studies", "2", "--workers", "2"],
            "ray",
            "--workers 2 needs the ray extra: pip install 'ase-study[ray]'",
        ),
        (
            ["power", "gridnav", "--participants", "4,8", "--studies", "2", "--ray-address", "127.0.0.1:1"],
            "ray",
            "--ray-address 127.0.0.1:1 needs the ray extra: pip install 'ase-study[ray]'",
        ),
        (["sweep", "carracing", "--workers", "3"], "ray", "--workers 3 needs the ray extra: pip install 'ase-study[ray]'"),
    ],
)
def test_a_missing_extra_is_named_in_one_line(tmp_path, args, shim, message):
    r = _cli(args, tmp_path, shim=f"sys.modules[{shim!r}] = None  # as if the extra were not installed")
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and lines == [f"ase-study {args[0]}: error: {message}"], r.stderr
    assert list(tmp_path.iterdir()) == []


def test_without_either_extra_serve_and_a_dry_run_work(tmp_path):
    import signal

    shim = "sys.modules['psycopg'] = None; sys.modules['ray'] = None  # a core install, no extras"
    r = _cli(["simulate-study", "gridnav_sim", "--participants", "1", "--db", "d.sqlite"], tmp_path, shim=shim)
    assert r.returncode == 0, r.stderr
    code = f"import sys\n{shim}\nfrom study_app.cli import main\nsys.exit(main(sys.argv[1:]))"
    proc = subprocess.Popen(
        [sys.executable, "-c", code, "serve", "gridnav", "--db", "s.sqlite", "--port", "0"],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        lines = [proc.stdout.readline() for _ in range(3)]
        assert any(line.startswith("participants: ") for line in lines), lines
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 0, err


def test_every_third_party_import_is_a_declared_dependency():
    """Each module imported anywhere in the four packages is the standard library's, ours, or
    comes from a distribution pyproject.toml declares (a dependency or an extra's)."""
    import ast

    from packaging.requirements import Requirement
    from packaging.utils import canonicalize_name

    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    declared = {canonicalize_name(Requirement(r).name) for r in project["dependencies"]}
    declared |= {canonicalize_name(Requirement(r).name) for reqs in project["optional-dependencies"].values() for r in reqs}
    ours = {"assistant", "domains", "sessions", "study_app"}
    imported: dict[str, str] = {}
    for package in sorted(ours):
        for f in sorted((ROOT / package).rglob("*.py")):
            for node in ast.walk(ast.parse(f.read_text(), str(f))):
                names = (
                    [a.name for a in node.names]
                    if isinstance(node, ast.Import)
                    else [node.module]
                    if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module
                    else []
                )
                for name in names:
                    top = name.split(".")[0]
                    if top not in ours and top not in sys.stdlib_module_names:
                        imported.setdefault(top, str(f.relative_to(ROOT)))
    dists = metadata.packages_distributions()
    assert {"pandas", "markupsafe", "websockets", "platformdirs", "psycopg", "ray"} <= set(imported)
    undeclared = {top: where for top, where in imported.items() if not {canonicalize_name(d) for d in dists.get(top, [top])} & declared}
    assert not undeclared, f"imported but not declared in pyproject.toml: {undeclared}"
