"""The store's parts: a writer with its reader and leases, a reader that cannot write, and
release 0.1's calls still working for one release, each with a `DeprecationWarning`."""

from __future__ import annotations

import sqlite3
import warnings

import pytest

from sessions.store import LeaseHeld, Reader, Store


def _writer(tmp_path):
    store = Store(tmp_path / "s.sqlite", owner="test-writer")
    sid = store.ensure_study("s", "gridnav", 1, "name: s\n")
    return store, sid


def test_the_writer_reads_its_own_writes_through_its_reader(tmp_path):
    store, sid = _writer(tmp_path)
    try:
        row = store.add_or_resume_participant(sid, "P01")
        assert store.read.participant(sid, "P01") == row and store.read.next_index(sid) == 1
        store.leases.acquire(sid, "P01")
        assert [(r["pid"], r["owner"]) for r in store.read.leases(sid)] == [("P01", "test-writer")]
        other = Store(tmp_path / "s.sqlite", owner="another")
        with pytest.raises(LeaseHeld, match="already being run by test-writer"):
            other.leases.acquire(sid, "P01")
        other.close()
    finally:
        store.close()
    with Reader.open(tmp_path / "s.sqlite") as reader:
        assert reader.leases(sid) == []  # closing the writer let its lease go


def test_a_reader_opened_alone_cannot_write(tmp_path):
    store, sid = _writer(tmp_path)
    store.close()
    with Reader.open(tmp_path / "s.sqlite") as reader:
        assert not hasattr(reader, "ensure_study")  # no writes on a reader
        with pytest.raises(sqlite3.OperationalError, match="readonly"):
            reader.query("DELETE FROM studies")
        assert [s["name"] for s in reader.query("SELECT name FROM studies")] == ["s"]


def test_release_0_1_calls_warn_and_still_work(tmp_path):
    store, sid = _writer(tmp_path)
    try:
        with pytest.warns(DeprecationWarning, match=r"Store\.participants is Store\.read\.participants"):
            assert store.participants(sid) == []
        with pytest.raises(AttributeError, match="no attribute 'no_such_method'"):
            store.no_such_method  # noqa: B018 (only the reads forward)
    finally:
        store.close()
    with pytest.warns(DeprecationWarning, match=r"read_only=True\) is Reader\.open"):
        reader = Store(tmp_path / "s.sqlite", read_only=True)
    assert isinstance(reader, Reader) and reader.study("s")["id"] == sid
    reader.close()


def test_the_new_calls_do_not_warn(tmp_path):
    with warnings.catch_warnings():
        warnings.simplefilter("error", DeprecationWarning)
        store, sid = _writer(tmp_path)
        store.read.participants(sid)
        store.close()
        Reader.open(tmp_path / "s.sqlite").close()
