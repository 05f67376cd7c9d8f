"""Links that cannot be turned against the study: a crafted ``?websocket=`` / ``playbackPath``
connects nowhere else, a live session is taken over only with its link's secret, a long
``?pid=`` gets a page, a tab that says hello twice leaves the first participant."""

from __future__ import annotations

import socket
import threading
import time
from pathlib import Path

from browser_helpers import wait_page

SMALL = Path(__file__).resolve().parents[1] / "data" / "gridnav_small.yaml"


class Listener:
    """A second server: a TCP port that records every connection made to it."""

    def __init__(self):
        self.sock = socket.socket()
        self.sock.bind(("127.0.0.1", 0))
        self.sock.listen(16)
        self.port = self.sock.getsockname()[1]
        self.seen: list[bytes] = []
        self._stop = False
        threading.Thread(target=self._serve, daemon=True).start()

    def _serve(self):
        self.sock.settimeout(0.2)
        while not self._stop:
            try:
                conn, _ = self.sock.accept()
            except OSError:
                continue
            conn.settimeout(1.0)
            try:
                self.seen.append(conn.recv(2048))
            except OSError:
                self.seen.append(b"")
            conn.close()

    def close(self):
        self._stop = True
        self.sock.close()


def test_a_crafted_websocket_or_playback_link_makes_no_connection_elsewhere(make_app, open_url):
    app = make_app()
    other = Listener()
    try:
        evil = (
            f"&websocket=ws://127.0.0.1:{other.port}&playbackPath=http://127.0.0.1:{other.port}/rec.viser"
            "&darkMode=1&dummyWindowTitle=Enter+your+password"
        )
        page = open_url(app.server.participant_url("P07") + evil)
        wait_page(page, "instructions")  # connected to its own server: our page
        exp = open_url(app.server.experimenter_url + f"&websocket=ws://127.0.0.1:{other.port}")
        wait_page(exp, "experimenter")
        for tab in (page, exp):  # every request the pages make has been made (and answered)
            tab.wait_for_load_state("networkidle")
        assert other.seen == [], other.seen[:1]
        assert "websocket" not in page.url and "playbackPath" not in page.url and "pid=P07" in page.url
        assert sorted(page.evaluate("window.__aseDropped")) == ["darkMode", "dummyWindowTitle", "playbackPath", "websocket"]
        # and even a client told to connect elsewhere is stopped by the page's CSP
        blocked = page.evaluate(f"""() => new Promise(done => {{
            try {{ const w = new WebSocket('ws://127.0.0.1:{other.port}/'); w.onerror = () => done('blocked');
                   w.onopen = () => done('open'); }} catch (e) {{ done('blocked'); }} }})""")
        assert blocked == "blocked" and other.seen == []
    finally:
        other.close()


def test_taking_over_a_live_signed_session_needs_the_link(make_app, open_url):
    app = make_app()
    link = app.server.participant_url("P01")
    page = open_url(link)
    wait_page(page, "instructions")
    for bad in (
        app.server.url + "?pid=P01",
        link[:-2] + ("AA" if not link.endswith("AA") else "BB"),
        app.server.url + "?pid=P02&k=" + link.rsplit("k=", 1)[1],
    ):
        other = open_url(bad)
        wait_page(other, "invalid")
        assert "not valid" in other.inner_text("body") or "personal link" in other.inner_text("body")
    assert app.server.participant("P01").connected and app.server.participant("P02") is None
    assert page.evaluate("document.querySelector('[data-ase-page]').dataset.asePage") == "instructions"
    bare = open_url(app.server.url)
    wait_page(bare, "invalid")
    assert "personal link" in bare.inner_text("body")  # no form to type an id into


def test_taking_over_a_live_typed_session_needs_its_secret(make_app, open_url, tmp_path):
    typed = tmp_path / "typed.yaml"
    typed.write_text(SMALL.read_text() + "links: typed\n")
    app = make_app(protocol=typed)
    page = open_url(app.server.url + "?pid=T1")
    wait_page(page, "instructions")
    page.wait_for_function("location.search.includes('k=')")
    k = page.evaluate("new URLSearchParams(location.search).get('k')")
    assert len(k) >= 20
    thief = open_url(app.server.url + "?pid=T1")
    wait_page(thief, "refused")
    assert "open in another window" in thief.inner_text("body")
    assert app.server.participant("T1").tab.view is not None and app.server.participant("T1").connected
    again = open_url(app.server.url + f"?pid=T1&k={k}")  # the same person, a new tab: continues there
    wait_page(again, "instructions")
    wait_page(page, "replaced")


def test_a_ten_thousand_character_pid_gets_a_clear_page(make_app, open_url):
    app = make_app()
    page = open_url(app.server.url + "?pid=" + "x" * 10_000)
    wait_page(page, "invalid")
    assert "not valid" in page.inner_text("body")
    assert app.server.participants() == []


def test_a_second_hello_for_another_id_is_refused_and_leaves_the_first(server, open_tab):
    """The tab's websocket was let in for U1 (its handshake named U1): a hello on it that names
    U2 makes the tab invalid. U1 is left, no U2 is created, nothing of U1 reaches the tab."""
    tab = open_tab("?pid=U1")
    u1 = server.wait_for_participant("U1")
    u1.show_message("U1's page", title="U1")
    wait_page(tab, "message")
    tab.evaluate("window.__ase.send({e:'hello', q:'?pid=U2'})")
    wait_page(tab, "invalid")
    deadline = time.monotonic() + 10
    while u1.connected and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not u1.connected and server.registry.get("U1").connection == "disconnected"
    assert server.participant("U2") is None and "not valid" in tab.inner_text("body")
    u1.tab.control("pause")  # the experimenter pauses U1: nothing of U1 reaches the tab
    u1.show_message("U1 again", title="U1")
    (view,) = server._views.values()
    view.set_header(0, 1, "barrier 1")  # everything sent to this tab so far has arrived
    tab.wait_for_function("document.body.innerText.includes('barrier 1')")
    assert "U1 again" not in tab.inner_text("body") and "U1's page" not in tab.inner_text("body")
    tab.evaluate("window.__ase.send({e:'hello', q:'?token=' + 'x'.repeat(24)})")  # nor another role
    tab.wait_for_function("document.body.innerText.includes('Not found')")
    assert not any(v.role == "experimenter" for v in server._views.values())


def test_participants_see_the_protocols_title_not_its_description(make_app, open_url, tmp_path):
    titled = tmp_path / "titled.yaml"
    titled.write_text(
        SMALL.read_text().replace(
            "name: gridnav-small", "name: gridnav-small\ntitle: Finding your way\ndescription: with an incomplete mental map"
        )
    )
    app = make_app(protocol=titled)
    page = open_url(app.server.participant_url("P01"))
    wait_page(page, "instructions")
    assert "Finding your way" in page.inner_text(".ase-head") and "mental map" not in page.content()
    assert page.title() == "Finding your way"
    exp = open_url(app.server.experimenter_url)
    wait_page(exp, "experimenter")
    assert "incomplete mental map" in exp.inner_text(".ase-head")
