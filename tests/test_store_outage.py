"""A study served while its database goes away and comes back (`sessions.store.outage`):
a PostgreSQL server stopped and started again on the same data and port (a restart), a
full disk (a small tmpfs holding the SQLite file), and one that stays away past
``--db-outage-limit``. The participants are played in-process on the real server's
sessions (a view that records what it is shown, key presses and clicks as the browser's
channel delivers them): every step they made is stored once, the one playing continues,
one who arrives meanwhile waits on the paused page and starts once it is back."""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from recording_view import RecordingView

from sessions.store import StoreUnavailable
from study_app.serving.app import StudyApp, serve_forever
from study_app.serving.sessions_host import PAUSED_BANNER
from study_app.web.keys import BrowserEvent, KeyEvent
from study_app.web.links import Arrival

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

PROTOCOL = (Path(__file__).resolve().parents[1] / "tests" / "data" / "gridnav_outage.yaml").read_text()
STEPS = 2 * 25  # two episodes of 25 steps (end_at_goal: false)


class Player(threading.Thread):
    """One participant in a tab: answers every page (the first option of its one question: a
    submission of another length is refused whole, `study_app.participation.forms`), presses a task key
    on every new frame and writes down the action of each press that made a step.
    ``hold``: set, it presses nothing (a participant thinking)."""

    def __init__(self, app: StudyApp, pid: str):
        super().__init__(name=f"player-{pid}", daemon=True)
        self.app, self.pid, self.view = app, pid, RecordingView()
        self.actions: list[int] = []  # the action of every press, in order
        self.pressed: list[float] = []  # when (time.monotonic()): a press follows its frame within a few ms
        self.hold = threading.Event()
        self.stop = threading.Event()
        app.server._attach(self.view, Arrival(pid=pid))
        self.p = app.server.participant(pid)

    @property
    def finished(self) -> bool:
        status = self.app.registry.get(self.pid)
        return status is not None and status.state == "finished"

    def run(self) -> None:
        p, last_fid, last_rid, k = self.p, None, None, 0
        while not self.stop.is_set() and not self.finished:
            time.sleep(0.005)
            if self.hold.is_set():
                continue
            tab = p.tab
            with tab.cv:
                page, fid, rid, policy = tab.page_id, tab.fid, tab.request, p.policy
            if page == "task" and fid != last_fid and policy is not None:
                key = "wads"[k % 4]
                k += 1
                now = time.monotonic()
                self.actions.append(policy.keymap[key])
                self.pressed.append(now)
                p.handle_events(self.view, [KeyEvent(key, True, fid, 0.0, now), KeyEvent(key, False, fid, 0.0, now)])
                last_fid = fid
            elif page != "task" and rid is not None and rid != last_rid and page not in ("paused", "saved", "busy", "message"):
                data = {"r": rid, "a": "confirm"} if (page or "").endswith("_confirm") else {"r": rid, "a": "submit", "v": [0]}
                p.handle_events(self.view, [BrowserEvent("ui", data, time.monotonic() + 10)])
                last_rid = rid


def until(cond, timeout: float = 30.0, what: str = "") -> float:
    """Poll ``cond``; the seconds it took (fails after ``timeout``)."""
    t0 = time.monotonic()
    while not cond():
        assert time.monotonic() - t0 < timeout, f"timed out waiting for {what or cond}"
        time.sleep(0.01)
    return time.monotonic() - t0


@pytest.fixture(scope="module")
def own_postgres():
    """A PostgreSQL server of these tests alone: they stop and start it."""
    from postgres_server import PostgresServer

    server = PostgresServer().start()
    yield server
    server.stop()


def _steps_of(store, pid: str) -> tuple[list[int], list[dict]]:
    """The stored actions of ``pid`` in play order, and their episodes."""
    import json

    study_id = store.read.study("outage")["id"]
    row = store.read.participant(study_id, pid)
    eps = store.read.episodes(row["id"])
    actions = [json.loads(s["action"]) for e in eps for s in store.read.steps(e["id"])]
    return actions, eps


def test_a_postgres_restart_pauses_the_study_and_loses_no_step(own_postgres, tmp_path, capsys):
    """PostgreSQL stopped (``pg_ctl stop -m fast``) in the middle of an episode and started
    again 3 s later: the step pressed meanwhile waits under a pause banner and is stored
    once it is back; a participant who arrives meanwhile waits on the paused page, then
    plays; both finish with every step stored exactly once; the experimenter was told."""
    (tmp_path / "outage.yaml").write_text(PROTOCOL)
    url = own_postgres.new_database()
    app = StudyApp(tmp_path / "outage.yaml", url, port=0, db_outage_limit_s=60, watch_s=0.2, participant_options={"min_dwell_s": 0})
    changes: list[tuple[float, object]] = []
    app.store.availability.listen(lambda outage: changes.append((time.monotonic(), outage)))
    try:
        assert app.wait_ready(60)
        a = Player(app, "A")
        a.start()
        until(lambda: len(a.actions) >= 8, what="A plays 8 steps")
        a.hold.set()  # A thinks: the outage starts between two steps
        until(lambda: len(_steps_of(app.store, "A")[0]) == len(a.actions), what="A's steps stored")
        before = len(a.actions)

        t_stop = time.monotonic()
        own_postgres.pg_stop()
        a.hold.clear()  # A presses: that step cannot be stored now
        banner_s = until(lambda: a.p.tab.banner == PAUSED_BANNER, 10, "A's pause banner")
        assert len(a.actions) == before + 1
        until(lambda: "unreachable" in app.registry.alert, 5, "the experimenter's alert")
        b = Player(app, "B")
        b.start()
        b_wait_s = until(lambda: b.p.page_id == "paused", 10, "B's paused page")
        time.sleep(max(0.0, 3.0 - (time.monotonic() - t_stop)))
        assert a.p.page_id == "task" and len(a.actions) == before + 1  # nothing went on meanwhile
        assert b.p.page_id == "paused"

        t_start = time.monotonic()
        own_postgres.pg_start()
        t_back = time.monotonic()  # the server accepts connections again
        until(lambda: app.store.availability.up, 10, "the store back")
        until(lambda: len(a.actions) > before + 1, 10, "A's next frame")
        until(lambda: a.p.tab.banner != PAUSED_BANNER, 2, "A's pause banner gone")
        until(lambda: b.p.page_id not in ("paused", "message"), 10, "B starts")
        b_start_s = time.monotonic() - t_back
        until(lambda: a.finished and b.finished, 60, "both finish")
        assert app.registry.alert == ""
        assert [o is None for _, o in changes] == [False, True]  # one outage, seen once, over once
        back = changes[1][0]

        for player in (a, b):
            actions, eps = _steps_of(app.store, player.pid)
            assert actions == player.actions  # every step the participant made, once, in order
            assert len(actions) == STEPS and [e["status"] for e in eps] == ["finished", "finished"]
        study_id = app.store.read.study("outage")["id"]
        assert app.errors == [] and app.fatal is None
        assert len(app.store.read.participants(study_id)) == 2
        err = capsys.readouterr().err
        assert err.count("waiting: the database") == 1 and err.count("is back after") == 1
        print(
            f"\nserver down {t_start - t_stop:.2f} s, then {t_back - t_start:.2f} s to accept again; the store back "
            f"{back - t_start:.2f} s after the start ({back - t_back:+.2f} s from accepting); A's step held "
            f"{a.pressed[before + 1] - a.pressed[before]:.2f} s, its pause banner after {banner_s:.2f} s; B on the paused "
            f"page after {b_wait_s:.2f} s, playing {b_start_s:.2f} s after the server accepted; steps stored "
            f"{sum(len(_steps_of(app.store, x.pid)[0]) for x in (a, b))} of {len(a.actions) + len(b.actions)} made",
            file=sys.__stderr__,
        )
    finally:
        app.close()


def test_a_database_away_past_the_limit_stops_serving(own_postgres, tmp_path):
    """``serve_forever`` (what ``ase-study serve`` runs) raises once the database has been
    unreachable for longer than the limit, with one line naming it, even with nobody playing."""
    (tmp_path / "outage.yaml").write_text(PROTOCOL)
    url = own_postgres.new_database()
    app = StudyApp(tmp_path / "outage.yaml", url, port=0, db_outage_limit_s=1.5, watch_s=0.2)
    own_postgres.pg_stop()
    handlers = {sig: signal.getsignal(sig) for sig in (signal.SIGINT, signal.SIGTERM)}  # serve_forever sets its own
    try:
        t0 = time.monotonic()
        with pytest.raises(StoreUnavailable, match=r"has been unreachable for more than 1.5 s") as caught:
            serve_forever(app, prepare_first=False)
        took = time.monotonic() - t0
        assert "\n" not in str(caught.value) and "postgresql://postgres@127.0.0.1" in str(caught.value)
        assert 1.5 <= took < 10, took
        print(f"\nserve_forever raised {took:.2f} s after the server stopped (limit 1.5 s)", file=sys.__stderr__)
        assert "The study has stopped" in app.registry.alert
    finally:
        for sig, handler in handlers.items():
            signal.signal(sig, handler)
        own_postgres.pg_start()


def test_serve_exits_non_zero_past_the_outage_limit(own_postgres, tmp_path):
    """The command line: ``ase-study serve --db-outage-limit 2`` on a database that goes away
    exits 2 with one line saying so."""
    (tmp_path / "outage.yaml").write_text(PROTOCOL)
    url = own_postgres.new_database()
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "study_app.cli",
            "serve",
            str(tmp_path / "outage.yaml"),
            "--db",
            url,
            "--port",
            "0",
            "--db-outage-limit",
            "2",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        cwd=ROOT,
    )
    try:
        assert proc.stdout is not None
        for line in proc.stdout:  # the links are printed once it serves
            if "experimenter" in line.lower() or "http://" in line:
                break
        own_postgres.pg_stop()
        code = proc.wait(60)
        err = proc.stderr.read() if proc.stderr else ""
        assert code == 2, err
        errors = [line for line in err.splitlines() if "error:" in line]
        assert errors and all("has been unreachable for more than 2 s" in line for line in errors), err
        assert "Traceback" not in err
    finally:
        with contextlib.suppress(Exception):
            proc.kill()
        own_postgres.pg_start()


@contextlib.contextmanager
def _tmpfs(disk: Path, options: str = ""):
    """A 2 MiB tmpfs at ``disk`` (root only: CI runs as root)."""
    disk.mkdir()
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size=2m{options}", "tmpfs", str(disk)], capture_output=True, text=True)
    if r.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here (needs root): {r.stderr.strip()}")
    try:
        yield disk
    finally:
        subprocess.run(["umount", "-l", str(disk)], check=False)


@pytest.fixture
def small_disk(tmp_path):
    """A small disk; `_fill` fills what is left of it on demand."""
    with _tmpfs(tmp_path / "disk") as disk:
        yield disk


def _fill(disk: Path) -> Path:
    filler = disk / "filler"
    with open(filler, "wb", buffering=0) as fh, contextlib.suppress(OSError):
        while True:
            fh.write(b"\0" * 4096)
    return filler


def test_a_full_disk_stops_admitting_and_resumes_when_space_returns(small_disk, tmp_path, capsys):
    """SQLite on a tmpfs that fills up mid-episode: the step waits under a pause banner, a new
    participant waits on the paused page, the experimenter is told; once the filler file is
    removed both go on, and every step is stored once."""
    (tmp_path / "outage.yaml").write_text(PROTOCOL)
    app = StudyApp(tmp_path / "outage.yaml", small_disk / "study.sqlite", port=0, watch_s=0.2, participant_options={"min_dwell_s": 0})
    try:
        assert app.wait_ready(60)
        a = Player(app, "A")
        a.start()
        until(lambda: len(a.actions) >= 5, what="A plays 5 steps")
        a.hold.set()
        until(lambda: len(_steps_of(app.store, "A")[0]) == len(a.actions), what="A's steps stored")
        before = len(a.actions)
        filler = _fill(small_disk)
        a.hold.clear()
        until(lambda: app.store.availability.outage is not None, 20, "the full disk seen")
        assert app.store.availability.outage.state == "full"
        until(lambda: a.p.tab.banner == PAUSED_BANNER, 10, "A's pause banner")
        until(lambda: "disk of the database is full" in app.registry.alert, 5, "the experimenter's alert")
        b = Player(app, "B")
        b.start()
        until(lambda: b.p.page_id == "paused", 10, "B's paused page")
        time.sleep(1.0)
        held = len(a.actions)
        assert b.p.page_id == "paused" and held <= before + 2  # the full disk stopped the game
        filler.unlink()
        back_s = until(lambda: app.store.availability.up, 10, "space back")
        next_s = until(lambda: len(a.actions) > held, 10, "A's next frame") + back_s
        until(lambda: a.finished and b.finished, 60, "both finish")
        assert app.registry.alert == ""
        for player in (a, b):
            actions, eps = _steps_of(app.store, player.pid)
            assert actions == player.actions and len(actions) == STEPS
        err = capsys.readouterr().err
        assert err.count("waiting: the database") == 1 and err.count("is back after") == 1
        print(
            f"\nfull disk: the store up {back_s:.2f} s after space was freed, A's next frame {next_s:.2f} s after; "
            f"steps stored {sum(len(_steps_of(app.store, x.pid)[0]) for x in (a, b))} of {len(a.actions) + len(b.actions)} made",
            file=sys.__stderr__,
        )
    finally:
        app.close()


def _step(t: int):
    from assistant.loop import Step

    return Step(t=t, ambient=0, shown=0, action=t % 4, reward=0.0, measures={})


def _store_with_episode(url: str):
    from sessions.protocol.schedule import EpisodeItem
    from sessions.store import Store

    store = Store(url)
    study_id = store.ensure_study("outage", "gridnav", 3, "x")
    row = store.add_or_resume_participant(study_id, "P1")
    item = EpisodeItem(index=0, block="main", condition="unassisted", practice=False, episode_in_block=0)
    episode = store.begin_episode(row["id"], item, 0, {"env": 1, "assistant": 2, "user": 3}, None, 0)
    return store, episode


def test_without_waiting_a_lost_database_is_one_line_and_the_next_call_reconnects(own_postgres):
    """The command line's store (no `wait_out`): the first write after a restart fails at
    once with one line naming the database, the next one reconnects."""
    store, episode = _store_with_episode(own_postgres.new_database())
    try:
        store.append_step(episode, _step(0))
        own_postgres.pg_stop()
        own_postgres.pg_start()
        with pytest.raises(StoreUnavailable, match=r"the database postgresql://\S+ is unreachable \(") as caught:
            store.append_step(episode, _step(1))
        assert "\n" not in str(caught.value)
        store.append_step(episode, _step(1))
        assert [s["t"] for s in store.read.steps(episode)] == [0, 1] and store.availability.up
    finally:
        store.close()


@pytest.fixture
def pg_small_disk(own_postgres):
    """A small disk the server can write to (in its own folder, owned by its user)."""
    import pwd

    uid = pwd.getpwnam("postgres").pw_uid if own_postgres.root else os.geteuid()
    with _tmpfs(own_postgres.dir / f"small{own_postgres._n}", f",uid={uid},mode=0700") as disk:
        yield disk


@pytest.fixture
def pg_small_tablespace(own_postgres, pg_small_disk):
    """A fresh database whose ``steps`` table lives on the small disk (a tablespace there)."""
    import psycopg

    url = own_postgres.new_database()
    name = url.rsplit("/", 1)[1] + "_small"
    store, episode = _store_with_episode(url)
    with psycopg.connect(url, autocommit=True) as con:
        con.execute(f"CREATE TABLESPACE {name} LOCATION '{pg_small_disk}'")
        con.execute(f"ALTER TABLE steps SET TABLESPACE {name}")
    try:
        yield store, episode
    finally:
        store.close()
        with psycopg.connect(url, autocommit=True) as con:
            con.execute("ALTER TABLE steps SET TABLESPACE pg_default")
            con.execute(f"DROP TABLESPACE {name}")


def test_postgres_on_a_full_disk_waits_and_writes_each_step_once(pg_small_tablespace, pg_small_disk):
    """PostgreSQL's ``disk_full`` (a table that cannot grow on its tablespace): the writes
    wait, the store says the disk is full, and once space is freed every step is there once."""
    store, episode = pg_small_tablespace
    store.wait_out(30)
    filler = _fill(pg_small_disk)
    done: list[int] = []

    def play() -> None:
        for t in range(400):  # the table's last page takes a few rows before it must grow
            store.append_step(episode, _step(t))
            done.append(t)

    player = threading.Thread(target=play, daemon=True)
    player.start()
    until(lambda: store.availability.outage is not None, 30, "the full disk seen")
    assert store.availability.outage.state == "full" and "disk" in store.availability.outage.detail.lower()
    held = len(done)
    time.sleep(1.0)
    assert len(done) == held and player.is_alive()  # waiting, not failing
    filler.unlink()
    player.join(30)
    assert not player.is_alive() and done == list(range(400))
    assert [s["t"] for s in store.read.steps(episode)] == list(range(400))
    until(lambda: store.availability.up, 5, "the store up")


def test_a_write_whose_reply_was_lost_is_not_written_twice(own_postgres, monkeypatch):
    """The worst moment of a restart: the server committed a write, then the connection was
    lost before its reply came. The retry finds the row and writes nothing more: one step,
    one episode, one event."""
    import psycopg

    from sessions.protocol.schedule import EpisodeItem
    from sessions.store.postgres import PgConnection

    store, episode = _store_with_episode(own_postgres.new_database())
    store.wait_out(30)
    study_id = store.read.study("outage")["id"]
    row = store.read.participant(study_id, "P1")
    real = PgConnection.execute
    lost: list[str] = []

    def execute(self, sql, args=()):
        result = real(self, sql, args)
        if sql.lstrip().startswith("INSERT") and not lost:  # committed (autocommit), and then the reply is lost
            lost.append(sql.split("(")[0])
            self._conn.close()
            raise psycopg.OperationalError("server closed the connection unexpectedly")
        return result

    monkeypatch.setattr(PgConnection, "execute", execute)
    try:
        store.append_step(episode, _step(0))
        assert lost and [s["t"] for s in store.read.steps(episode)] == [0]
        lost.clear()
        item = EpisodeItem(index=1, block="main", condition="unassisted", practice=False, episode_in_block=1)
        second = store.begin_episode(row["id"], item, 0, {"env": 1, "assistant": 2, "user": 3}, None, 0)
        assert lost and [e["id"] for e in store.read.episodes(row["id"])] == [episode, second]
        lost.clear()
        store.add_participant_event(study_id, "P1", "consent")
        assert lost and [e["kind"] for e in store.read.participant_events(study_id, "P1")] == ["consent"]
        assert store.availability.up
    finally:
        monkeypatch.undo()
        store.close()
