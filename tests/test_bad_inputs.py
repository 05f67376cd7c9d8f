"""Every bad input gets a one-line answer: the real command line, one row per case.

Each row runs ``ase-study`` as a person would and checks: exit code 2, a line naming the
file, key or flag and what was expected, no Python traceback, and the database as it was
(unchanged where one existed, not created where none did).
"""

from __future__ import annotations

import hashlib
import os
import sqlite3
import subprocess
import sys
from pathlib import Path

import pytest

DATA = Path(__file__).resolve().parent / "data"
SMALL = DATA / "gridnav_small.yaml"
GOOD = SMALL.read_text()
ROOT = Path(__file__).resolve().parents[1]


def _protocol(tmp: Path, text: str | bytes, name: str = "bad.yaml") -> Path:
    path = tmp / name
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    return path


def _alias_bomb() -> str:
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
    for k in range(1, 9):
        lines.append(f"a{k}: &a{k} [" + ", ".join([f"*a{k - 1}"] * 10) + "]")
    return GOOD.replace(
        "options:\n  dyn_smoothing: 0.1",
        "bomb:\n" + "\n".join("  " + ln for ln in lines) + "\noptions:\n  dyn_smoothing: 0.1\n  extra: *a8",
    )


def _unreadable(tmp: Path) -> Path:
    if os.geteuid() == 0:  # root reads any mode; a file whose read fails
        return Path("/proc/1/mem")
    path = _protocol(tmp, GOOD, "locked.yaml")
    path.chmod(0)
    return path


def _corrupt_db(tmp: Path) -> Path:
    path = tmp / "corrupt.sqlite"
    path.write_bytes(b"SQLite format 3\x00" + os.urandom(4096))
    return path


def _text_file(tmp: Path) -> Path:
    path = tmp / "notes.txt"
    path.write_text("just some notes\n")
    return path


# id, argv (strings; {db} {tmp} {good} are filled in; a callable makes a path), expected text
CASES = [
    ("port-too-big", ["serve", "{good}", "--db", "{db}", "--port", "99999"], "--port: expected a port number 0-65535, got 99999"),
    ("port-negative", ["serve", "{good}", "--db", "{db}", "--port", "-1"], "expected a port number 0-65535"),
    (
        "host-not-here",
        ["serve", "{good}", "--db", "{db}", "--port", "0", "--host", "203.0.113.7"],
        "--host 203.0.113.7: cannot listen on 203.0.113.7:0",
    ),
    (
        "host-unknown",
        ["serve", "{good}", "--db", "{db}", "--port", "0", "--host", "no-such-host.invalid"],
        "--host no-such-host.invalid: not a known host name",
    ),
    ("reconnect-grace-negative", ["serve", "{good}", "--db", "{db}", "--reconnect-grace", "-1"], "--reconnect-grace: expected seconds"),
    ("reconnect-grace-nan", ["serve", "{good}", "--db", "{db}", "--reconnect-grace", "nan"], "--reconnect-grace: expected seconds"),
    ("db-is-a-directory", ["simulate-study", "{good}", "--db", "{tmp}"], "is a directory, not a database file"),
    ("db-in-proc", ["simulate-study", "{good}", "--db", "/proc/ase-study.sqlite"], "/proc/ase-study.sqlite"),
    ("db-is-a-text-file", ["simulate-study", "{good}", "--db", _text_file], "is not an ase-study database (not an SQLite file)"),
    ("db-is-corrupt", ["simulate-study", "{good}", "--db", _corrupt_db], "corrupt.sqlite"),
    ("db-folder-missing", ["simulate-study", "{good}", "--db", "{tmp}/no/such/folder/s.sqlite"], "does not exist"),
    ("replay-no-db", ["replay", "--db", "{tmp}/missing.sqlite"], "no database at"),
    ("export-out-is-a-file", ["export", "--db", "{study}", "--out", _text_file], "already exists and is a file"),
    (
        "participants-negative",
        ["simulate-study", "{good}", "--db", "{db}", "--participants", "-2"],
        "--participants: expected a number of participants from 1 to 10,000, got -2",
    ),
    (
        "participants-zero-plan",
        ["protocol", "plan", "{good}", "--participants", "0"],
        "--participants: expected a number of participants from 1",
    ),
    # every count and duration has an upper bound (these once hung or ran for hours)
    (
        "participants-huge-plan",
        ["protocol", "plan", "{good}", "--participants", "10000000000"],
        "--participants: expected a number of participants from 1 to 10,000, got 10000000000",
    ),
    (
        "participants-huge-links",
        ["links", "{good}", "--db", "{db}", "--participants", "10000000000"],
        "--participants: expected a number of participants from 1 to 10,000, got 10000000000",
    ),
    (
        "participants-huge-simulate",
        ["simulate-study", "{good}", "--db", "{db}", "--participants", "100001"],
        "--participants: expected a number of participants from 1 to 10,000",
    ),
    ("power-sizes-huge", ["power", "{good}", "--participants", "4,100000"], "--participants: expected at most 100 different"),
    ("power-studies-huge", ["power", "{good}", "--participants", "4", "--studies", "1e9"], "--studies: expected a number of studies"),
    (
        "power-workers-huge",
        ["power", "{good}", "--participants", "4", "--workers", "100000"],
        "--workers: expected a number of workers from 1 to 1,024",
    ),
    (
        "reconnect-grace-huge",
        ["serve", "{good}", "--db", "{db}", "--reconnect-grace", "1e308"],
        "--reconnect-grace: expected seconds from 0 to 86,400",
    ),
    ("pace-huge", ["simulate-study", "{good}", "--db", "{db}", "--pace", "3600"], "--pace: expected seconds from 0 to 60, got 3600"),
    (
        "replay-episode-negative",
        ["replay", "--db", "{study}", "--episode", "-1"],
        "--episode: expected a schedule index from 0 to 99,999, got -1",
    ),
    ("pace-negative", ["simulate-study", "{good}", "--db", "{db}", "--pace", "-1"], "--pace: expected seconds"),
    ("pid-prefix-bad", ["simulate-study", "{good}", "--db", "{db}", "--pid-prefix", "a b"], "--pid-prefix: expected letters"),
    ("protocol-unreadable", ["simulate-study", _unreadable, "--db", "{db}"], "cannot read"),
    ("protocol-binary", ["simulate-study", lambda t: _protocol(t, os.urandom(64) + b"\xff\xfe"), "--db", "{db}"], "bad.yaml"),
    ("protocol-nesting", ["simulate-study", lambda t: _protocol(t, "x: " + "[" * 5000 + "]" * 5000), "--db", "{db}"], "nest"),
    ("protocol-alias-bomb", ["simulate-study", lambda t: _protocol(t, _alias_bomb()), "--db", "{db}"], "alias"),
    (
        "seed-huge",
        ["simulate-study", lambda t: _protocol(t, GOOD.replace("seed: 7", "seed: 99999999999999999999999999")), "--db", "{db}"],
        "seed",
    ),
    ("seed-negative", ["simulate-study", lambda t: _protocol(t, GOOD.replace("seed: 7", "seed: -5")), "--db", "{db}"], "seed"),
    (
        "episodes-bool",
        ["simulate-study", lambda t: _protocol(t, GOOD.replace("episodes: 1", "episodes: true")), "--db", "{db}"],
        "blocks[0].episodes",
    ),
    ("duplicate-key", ["simulate-study", lambda t: _protocol(t, GOOD.replace("seed: 7", "seed: 7\nseed: 8")), "--db", "{db}"], "seed"),
    (
        "unknown-domain-option",
        ["simulate-study", lambda t: _protocol(t, GOOD.replace("dyn_smoothing: 0.1", "warp_speed: 9")), "--db", "{db}"],
        "options.warp_speed: unknown option",
    ),
    # (every shipped domain is built: tests/test_protocols.py checks "not built yet" with one made unbuilt)
    (
        "domain-unknown",
        ["simulate-study", lambda t: _protocol(t, GOOD.replace("domain: gridnav", "domain: spaceship")), "--db", "{db}"],
        "domain: unknown domain 'spaceship'",
    ),
    (
        "retrain-on-practice-only",
        ["simulate-study", lambda t: _protocol(t, GOOD.replace("data_blocks: [baseline]", "data_blocks: [practice]")), "--db", "{db}"],
        "blocks[2].retrain.data_blocks: only practice blocks",
    ),
    ("study-empty-name", ["simulate-study", "{good}", "--db", "{db}", "--study", " "], "--study: expected a study name"),
    ("dry-run-on-live-study", ["simulate-study", "{good}", "--db", "{live}"], "real participant(s) of study 'gridnav-small'"),
]


@pytest.fixture(scope="module")
def study_db(tmp_path_factory):
    """A finished dry run (the database rows that use an existing store point at a copy)."""
    from sessions.run.simulate import simulate_study

    db = tmp_path_factory.mktemp("study") / "study.sqlite"
    simulate_study(SMALL, 1, db, progress=False)
    return db


@pytest.fixture(scope="module")
def live_db(tmp_path_factory):
    from sessions.protocol import load_protocol
    from sessions.run.runner import SessionRunner, Study
    from sessions.run.simulate import SimulatedParticipant
    from sessions.store import Store

    db = tmp_path_factory.mktemp("live") / "live.sqlite"
    store = Store(db)
    study = Study(load_protocol(SMALL), store)
    SessionRunner(study, "P01", SimulatedParticipant(study, 0)).run()  # a real (unflagged) participant
    study.retrainer.shutdown()
    store.close()
    return db


def _digest(path: Path) -> str | None:
    return hashlib.sha256(path.read_bytes()).hexdigest() if path.is_file() else None


@pytest.mark.parametrize("argv, expected", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_a_bad_input_is_refused_in_one_line(argv, expected, tmp_path, study_db, live_db):
    db = tmp_path / "fresh.sqlite"
    fill = {"db": str(db), "tmp": str(tmp_path), "good": str(SMALL), "study": str(study_db), "live": str(live_db)}
    args = [str(a(tmp_path)) if callable(a) else a.format(**fill) for a in argv]
    existing = [Path(a) for a in args if Path(a).suffix == ".sqlite" and Path(a).is_file()]
    before = {p: _digest(p) for p in existing}
    r = subprocess.run([sys.executable, "-m", "study_app.cli", *args], capture_output=True, text=True, timeout=60, cwd=ROOT)
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    assert "Traceback" not in r.stderr and len(lines) >= 1, r.stderr
    assert all(line.startswith("ase-study") for line in lines), r.stderr  # every line is a whole message
    assert expected in r.stderr, r.stderr
    assert not db.exists() and not Path(f"{db}-wal").exists(), "a refused start left a database behind"
    for p, digest in before.items():
        assert _digest(p) == digest, f"{p} changed"


def test_protocol_check_reports_every_file(tmp_path):
    """Binary garbage in one file does not stop the others from being checked."""
    garbage = _protocol(tmp_path, os.urandom(64) + b"\xff", "garbage.yaml")
    dup = _protocol(tmp_path, GOOD.replace("seed: 7", "seed: 7\nseed: 8"), "dup.yaml")
    r = subprocess.run(
        [sys.executable, "-m", "study_app.cli", "protocol", "check", str(garbage), str(SMALL), str(dup)],
        capture_output=True,
        text=True,
        timeout=60,
        cwd=ROOT,
    )
    assert r.returncode != 0 and "Traceback" not in r.stderr
    assert "garbage.yaml" in r.stderr and "dup.yaml" in r.stderr and f"{SMALL}: ok" in r.stdout


def test_a_full_disk_is_one_line_and_the_data_so_far_survive(tmp_path, monkeypatch, capsys):
    """SQLite's page limit stands in for a full disk: the run stops with one line, and
    what was committed before is still readable."""
    import sessions.store.connection as store_module
    from study_app.cli import main

    real = store_module.sqlite3.connect

    def small_disk(*args, **kwargs):
        con = real(*args, **kwargs)
        con.execute("PRAGMA max_page_count = 30")
        return con

    monkeypatch.setattr(store_module.sqlite3, "connect", small_disk)
    db = tmp_path / "full.sqlite"
    code = main(["simulate-study", str(SMALL), "--participants", "12", "--db", str(db)])
    err = capsys.readouterr().err
    assert code == 2 and "the disk is full" in err and "Traceback" not in err, err
    monkeypatch.undo()
    con = sqlite3.connect(db)
    assert con.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    assert con.execute("SELECT COUNT(*) FROM steps").fetchone()[0] > 0
    con.close()
