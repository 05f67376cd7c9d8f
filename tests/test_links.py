"""Signed participant links, the store's schema 4 (participant events, the link key) and
`ase-study links`, without a browser."""

from __future__ import annotations

import sqlite3
import subprocess
import sys
from pathlib import Path

import pytest

from sessions.store import SCHEMA_VERSION, Store

SMALL = Path(__file__).resolve().parent / "data" / "gridnav_small.yaml"


def test_schema_4_events_and_link_key(tmp_path):
    store = Store(tmp_path / "s.sqlite")
    sid = store.ensure_study("s", "gridnav", 0, "yaml")
    assert store.schema_version == SCHEMA_VERSION == 4
    store.add_participant_event(sid, "P01", "screening", {"rtt_ms": 12.5, "fps": 29})
    store.add_participant_event(sid, "P02", "consent_declined")
    assert [e["data"]["fps"] for e in store.participant_events(sid, "P01")] == [29]
    assert [e["pid"] for e in store.participant_events(sid, kind="consent_declined")] == ["P02"]
    key = store.link_key(sid)
    assert len(key) == 32 and store.link_key(sid) == key
    store.close()
    assert Store(tmp_path / "s.sqlite").link_key(sid) == key  # kept in the store


def test_a_schema_3_store_migrates_to_4(tmp_path):
    db = tmp_path / "old.sqlite"
    store = Store(db)
    store.ensure_study("s", "gridnav", 0, "yaml")
    store.close()
    con = sqlite3.connect(db)
    con.execute("DROP TABLE participant_events")
    con.execute("DROP TABLE link_keys")
    con.execute("PRAGMA user_version = 3")
    con.commit()
    con.close()
    reader = Store(db, read_only=True)
    assert reader.schema_version == 3 and reader.participant_events(1) == []
    reader.close()
    writer = Store(db)
    assert writer.query("PRAGMA user_version")[0]["user_version"] == 4
    writer.add_participant_event(1, "P01", "consent")
    assert len(writer.participant_events(1)) == 1 and len(writer.link_key(1)) == 32


def test_signed_links_verify_and_refuse_forgeries():
    from study_app.links import LinkSigner

    a, b = LinkSigner(b"k" * 32, "study"), LinkSigner(b"j" * 32, "study")
    k = a.sign("P01")
    assert a.verify("P01", k) and len(k) >= 22
    assert not a.verify("P02", k) and not b.verify("P01", k) and not a.verify("P01", k[:-1] + "A")
    assert not a.verify("P01", None) and not a.verify("P01", "")
    assert LinkSigner(b"k" * 32, "other").sign("P01") != k  # the study is part of what is signed


def _cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "study_app.cli", *args], capture_output=True, text=True, cwd=cwd)


def test_links_command_prints_signed_links_from_the_stores_key(tmp_path):
    db = tmp_path / "study.sqlite"
    out = _cli("links", str(SMALL), "--participants", "12", "--db", str(db), "--base-url", "https://study.example.org/x/")
    assert out.returncode == 0, out.stderr
    lines = out.stdout.strip().splitlines()
    assert len(lines) == 12 and lines[0].startswith("P01\thttps://study.example.org/x/?pid=P01&k=")
    again = _cli("links", str(SMALL), "--participants", "2", "--db", str(db), "--base-url", "https://study.example.org/x/")
    assert again.stdout.strip().splitlines() == lines[:2]  # the same key: the same links
    from study_app.links import LinkSigner

    store = Store(db)
    study = store.study("gridnav-small")
    signer = LinkSigner(store.link_key(study["id"]), "gridnav-small")
    pid, url = lines[4].split("\t")
    assert signer.verify(pid, url.rsplit("k=", 1)[1])


@pytest.mark.parametrize("args, message", [
    (["--participants", "0"], "--participants"),
    (["--base-url", "ftp://x/"], "--base-url"),
    (["--base-url", "https://x/?a=1"], "--base-url"),
])
def test_links_command_refuses_bad_values_in_one_line(tmp_path, args, message):
    db = tmp_path / "never.sqlite"
    out = _cli("links", str(SMALL), "--db", str(db), *args)
    assert out.returncode == 2 and message in out.stderr and len(out.stderr.strip().splitlines()) == 1
    assert not db.exists()


def test_links_for_a_typed_id_protocol_are_refused(tmp_path):
    typed = tmp_path / "typed.yaml"
    typed.write_text(SMALL.read_text() + "links: typed\n")
    out = _cli("links", str(typed), "--db", str(tmp_path / "x.sqlite"))
    assert out.returncode == 2 and "links: typed" in out.stderr
