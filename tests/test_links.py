"""Signed participant links, the store's schema 4 (participant events, the link key) and
`ase-study links`, without a browser."""

from __future__ import annotations

import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from sessions.store import SCHEMA_VERSION, Reader, Store

SMALL = Path(__file__).resolve().parent / "data" / "gridnav_small.yaml"


def test_schema_4_events_and_link_key(tmp_path):
    store = Store(tmp_path / "s.sqlite")
    sid = store.ensure_study("s", "gridnav", 0, "yaml")
    assert store.schema_version == SCHEMA_VERSION == 5
    store.add_participant_event(sid, "P01", "screening", {"rtt_ms": 12.5, "fps": 29})
    store.add_participant_event(sid, "P02", "consent_declined")
    assert [e["data"]["fps"] for e in store.read.participant_events(sid, "P01")] == [29]
    assert [e["pid"] for e in store.read.participant_events(sid, kind="consent_declined")] == ["P02"]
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
    con.execute("DROP TABLE study_runs")
    con.execute("PRAGMA user_version = 3")
    con.commit()
    con.close()
    reader = Reader.open(db)
    assert reader.schema_version == 3 and reader.participant_events(1) == []
    reader.close()
    writer = Store(db)
    assert writer.read.query("PRAGMA user_version")[0]["user_version"] == SCHEMA_VERSION and "study_runs" in writer.read.tables()
    writer.add_participant_event(1, "P01", "consent")
    assert len(writer.read.participant_events(1)) == 1 and len(writer.link_key(1)) == 32


def test_signed_links_verify_and_refuse_forgeries():
    from study_app.web.links import LinkSigner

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
    from study_app.web.links import LinkSigner

    store = Store(db)
    study = store.read.study("gridnav-small")
    signer = LinkSigner(store.link_key(study["id"]), "gridnav-small")
    pid, url = lines[4].split("\t")
    assert signer.verify(pid, url.rsplit("k=", 1)[1])


@pytest.mark.parametrize(
    "args, message",
    [
        (["--participants", "0"], "--participants"),
        (["--base-url", "ftp://x/"], "--base-url"),
        (["--base-url", "https://x/?a=1"], "--base-url"),
    ],
)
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


def test_a_short_experimenter_token_is_refused_in_one_line(tmp_path):
    db = tmp_path / "t.sqlite"
    out = _cli("serve", str(SMALL), "--db", str(db), "--port", "0", "--token", "secret")
    assert out.returncode == 2 and "--token: at least 16 characters" in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1 and not db.exists()


def test_serving_beyond_the_loopback_warns_about_plain_http(tmp_path, capsys):
    from study_app.serving.app import StudyApp, is_loopback

    assert is_loopback("127.0.0.1") and is_loopback("localhost") and not is_loopback("0.0.0.0")
    with StudyApp(SMALL, tmp_path / "a.sqlite", host="0.0.0.0", port=0) as app:
        app.print_urls()
    err = capsys.readouterr().err
    assert "warning: --host 0.0.0.0 serves plain HTTP" in err and "TLS" in err
    with StudyApp(SMALL, tmp_path / "b.sqlite", host="127.0.0.1", port=0) as app:
        app.print_urls()
    assert "warning" not in capsys.readouterr().err


def test_retraining_progress_is_estimated_from_earlier_fits_when_the_domain_reports_none(tmp_path):
    from study_app.serving.app import StudyApp

    with StudyApp(SMALL, tmp_path / "r.sqlite", port=0) as app:
        app.fits.on_event({"state": "started", "pid": "P01", "episodes": 4})
        t = app.registry.training
        assert t.fraction is None and t.since is not None  # first fit: how long it has run, no fake 0%
        app.store.add_model_version(
            app.study.study_id,
            None,
            __import__("domains.base", fromlist=["ModelVersion"]).ModelVersion({"theta": 0.1}),
            [],
            time.time() - 2.0,
        )
        app.fits.on_event({"state": "started", "pid": "P02", "episodes": 4})
        time.sleep(1.2)
        t = app.registry.training
        assert t.fraction is not None and 0.2 < t.fraction <= 0.95 and "estimated" in t.label
        app.fits.on_event({"state": "progress", "pid": "P02", "fraction": 0.5, "stage": "iteration 500"})
        assert app.registry.training.fraction == 0.5  # a domain's own progress wins


@pytest.mark.parametrize(
    "extra, key",
    [
        ("screening: {min_fps: 40, rate_hz: 30}\n", "screening"),
        ("completion: {redirect_after_s: 3}\n", "completion"),
        ("completion: {url: 'https://x.org/{nope}'}\n", "completion.url"),
        ("consent: {text: ''}\n", "consent.text"),
        ("links: open\n", "links"),
        ("screening: {seconds: true}\n", "screening.seconds"),
    ],
)
def test_new_protocol_keys_refused_in_one_line_naming_the_key(tmp_path, extra, key):
    bad = tmp_path / "bad.yaml"
    bad.write_text(SMALL.read_text() + extra)
    out = _cli("protocol", "check", str(bad))
    lines = out.stderr.strip().splitlines()
    assert out.returncode == 1 and len(lines) == 1 and f": {key}" in lines[0], lines
