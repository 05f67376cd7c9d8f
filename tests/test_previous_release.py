"""A store written by the previous release (0.1.0, git a7b3de4) reads back as it did then.

`store_release01_gridnav.sql.gz` is that release's
``ase-study simulate-study tests/data/gridnav_small.yaml --participants 4`` (schema 5),
dumped with sqlite3's ``iterdump()``; beside it, what that release's ``analyze --json``
printed and the SHA-256 of each file its ``export`` wrote. Today's code must give the same
analysis (every figure, to the last bit), the same exported files, and replay every episode:
a refactoring that changes what a user gets fails here.
"""

from __future__ import annotations

import gzip
import hashlib
import json
import sqlite3
import subprocess
import sys
from pathlib import Path

import pytest

DATA = Path(__file__).resolve().parent / "data"
DUMP = DATA / "store_release01_gridnav.sql.gz"
ANALYSIS = DATA / "store_release01_gridnav.analyze.json"
EXPORT = DATA / "store_release01_gridnav.export.json"
VERSIONED = {"analysed_by"}  # the version of the code that analysed it: expected to change


def cli(*args):
    return subprocess.run([sys.executable, "-m", "study_app.cli", *map(str, args)], capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="module")
def old_store(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("release01") / "study.sqlite"
    db = sqlite3.connect(path)
    db.executescript(gzip.decompress(DUMP.read_bytes()).decode())
    db.close()
    return path


def test_analyze_json_is_what_the_previous_release_printed(old_store):
    before = hashlib.sha256(old_store.read_bytes()).digest()
    r = cli("analyze", "--db", old_store, "--json")
    assert r.returncode == 0, r.stderr
    now, then = json.loads(r.stdout), json.loads(ANALYSIS.read_text())
    assert {k: v for k, v in now.items() if k not in VERSIONED} == {k: v for k, v in then.items() if k not in VERSIONED}
    assert hashlib.sha256(old_store.read_bytes()).digest() == before  # analysis reads, never migrates


def test_export_writes_the_files_the_previous_release_wrote(old_store, tmp_path):
    r = cli("export", "--db", old_store, "--out", tmp_path / "out")
    assert r.returncode == 0, r.stderr
    digests = {
        p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted((tmp_path / "out").iterdir()) if p.name != "manifest.json"
    }
    assert digests == json.loads(EXPORT.read_text())


def test_every_episode_replays(old_store):
    r = cli("replay", "--db", old_store)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "replayed 28 episodes, 700 steps: 28 reproduced exactly, 0 mismatched" in r.stdout
