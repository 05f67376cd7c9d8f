"""`study_app.web.gate` against raw clients (``websockets.sync.client``, ``urllib``, sockets): who
may open a websocket, the pages a browser without a valid link gets, the headers of every
response, the caps, the hello deadline, and logs that count instead of repeating."""

from __future__ import annotations

import logging
import socket
import time
import urllib.error
import urllib.request

import pytest
import viser
import websockets.sync.client
from websockets.exceptions import ConnectionClosed, InvalidStatus

from study_app.serving.server import StudyServer
from study_app.web.gate import HEADERS
from study_app.web.links import LinkSigner

PROTOCOL = [f"viser-v{viser.__version__}"]
SIGNER = LinkSigner(b"k" * 32, "gate-study")


@pytest.fixture
def make_server():
    servers = []

    def make(**kwargs):
        kwargs.setdefault("links", "signed")
        if kwargs["links"] == "signed":
            kwargs.setdefault("signer", SIGNER)
        s = StudyServer("127.0.0.1", 0, participant_options={"min_dwell_s": 0.0}, refresh_s=0.2, **kwargs)
        servers.append(s)
        return s

    yield make
    for s in servers:
        s.stop()


def ws_url(server, query: str = "") -> str:
    return f"ws://127.0.0.1:{server.port}/{query}"


def connect(server, query: str = "", **kwargs):
    return websockets.sync.client.connect(ws_url(server, query), subprotocols=PROTOCOL, open_timeout=10, **kwargs)


def refused(server, query: str = "", **kwargs) -> InvalidStatus:
    with pytest.raises(InvalidStatus) as info:
        connect(server, query, **kwargs).close()
    return info.value


def get(url: str):
    """(status, headers, body) of a GET, whatever the status."""
    try:
        with urllib.request.urlopen(url, timeout=10) as r:
            return r.status, r.headers, r.read().decode()
    except urllib.error.HTTPError as e:
        return e.code, e.headers, e.read().decode()


def signed(pid: str) -> str:
    return f"?pid={pid}&k={SIGNER.sign(pid)}"


def test_a_handshake_without_a_valid_identity_is_refused_and_creates_nothing(make_server):
    server = make_server()
    for query, headers in [
        ("", {}),  # no query at all: what viser's client sent before the page passed its query on
        ("?pid=P01", {}),  # no signature
        ("?pid=P01&k=" + SIGNER.sign("P02"), {}),  # another participant's signature
        ("?token=" + "x" * 24, {}),  # a wrong experimenter token
        ("?pid=" + "x" * 5000, {}),  # longer than any link
        (signed("P01"), {"Origin": "http://evil.example"}),  # a valid link from a foreign page
        (signed("P01"), {"Origin": "null"}),
    ]:
        err = refused(server, query, additional_headers=headers)
        assert err.response.status_code == 403, (query, headers)
    time.sleep(0.3)
    assert server._views == {} and server.participants() == [] and server._gate.connections() == 0
    assert server._gate.tally.count("refused a websocket without a valid link", "127.0.0.1") == 5
    assert server._gate.tally.count("refused a websocket from a foreign origin", "127.0.0.1") == 2
    # and the honest ones are let in, with who they are
    for query, origin in [(signed("P01"), f"http://127.0.0.1:{server.port}"), ("?token=" + server.token, None)]:
        ws = connect(server, query, **({"origin": origin} if origin else {}))
        assert ws.response.status_code == 101
        ws.close()


def test_the_origin_may_be_the_public_url_behind_a_proxy(make_server):
    server = make_server()
    assert refused(server, signed("P01"), origin="https://study.example.org").response.status_code == 403
    server.public_url = "https://study.example.org/"
    connect(server, signed("P01"), origin="https://study.example.org").close()


def test_a_browser_without_a_valid_link_gets_a_page_not_viser(make_server):
    signed_server, typed = make_server(), make_server(links="typed", pid_allowed=lambda pid: pid != "X99")
    viser_page = 'data-p="'  # viser's inlined client
    cases = [
        (signed_server.url, 403, "invalid", "personal link"),
        (signed_server.url + "?pid=P01&k=AAAA", 403, "invalid", "This link is not valid"),
        (signed_server.url + "?token=wrong-token-wrong-token", 404, "invalid", "Not found"),
        (signed_server.url + "?pid=" + "x" * 5000, 403, "invalid", "characters long"),
        (typed.url, 200, "pid", "Please type the participant ID"),
        (typed.url + "?pid=bad%20id!", 200, "pid", "not a valid participant ID"),
        (typed.url + "?pid=X99", 200, "pid", "not on this study&#39;s list"),
    ]
    for url, status, page_id, text in cases:
        got, headers, body = get(url)
        assert (got, f'data-ase-page="{page_id}"' in body, text in body) == (status, True, True), url[:80]
        assert viser_page not in body and headers["Content-Type"].startswith("text/html")
    _, _, form = get(typed.url)
    assert '<form class="ase-card ase-pid" method="get">' in form and 'name="pid"' in form  # reloads with ?pid=
    for url in (signed_server.url + signed("P01"), signed_server.url + "?token=" + signed_server.token, typed.url + "?pid=P01"):
        status, _, body = get(url)
        assert status == 200 and viser_page in body
    # a typed id with spaces around it is that id
    request = urllib.request.Request(typed.url + "?pid=%20P01%20")
    opener = urllib.request.build_opener(NoRedirect)
    with pytest.raises(urllib.error.HTTPError) as info:
        opener.open(request, timeout=10)
    assert info.value.code == 303 and info.value.headers["Location"] == "?pid=P01"
    assert signed_server._views == {} and typed._views == {}


class NoRedirect(urllib.request.HTTPRedirectHandler):
    def redirect_request(self, *args, **kwargs):
        return None


def test_every_response_has_the_security_headers(make_server):
    server = make_server()
    responses = [get(server.url + signed("P01")), get(server.url + "index.html" + signed("P01"))]  # viser's page
    responses += [get(server.url), get(server.url + "?token=nope-nope-nope-nope")]  # the gate's pages
    responses += [get(server.url + "assets/missing.js")]  # viser's 404
    status = [r[0] for r in responses]
    assert status == [200, 200, 403, 404, 404]
    headers = [r[1] for r in responses] + [refused(server).response.headers]  # a refused websocket
    ws = connect(server, signed("P01"))
    headers.append(ws.response.headers)  # the accepted handshake too
    ws.close()
    for h in headers:
        assert {k: h[k] for k in HEADERS} == HEADERS
    csp = HEADERS["Content-Security-Policy"]
    assert "frame-ancestors 'none'" in csp and "connect-src 'self' data:;" in csp
    assert HEADERS["X-Frame-Options"] == "DENY" and HEADERS["X-Content-Type-Options"] == "nosniff"


def test_a_connection_that_says_no_hello_is_closed(make_server):
    server = make_server(hello_timeout_s=0.5)
    ws = connect(server, signed("P01"))
    t0 = time.monotonic()
    with pytest.raises(ConnectionClosed) as info:
        while True:
            ws.recv(timeout=10)
    assert info.value.rcvd is not None and info.value.rcvd.code == 1008
    assert time.monotonic() - t0 < 5
    assert server._gate.tally.count("a connection closed for sending no hello", "127.0.0.1") == 1


def test_websockets_per_address_and_in_all_are_capped(make_server):
    server = make_server(max_per_address=3, max_connections=5)
    held = [connect(server, signed(f"P0{i}")) for i in range(3)]
    assert refused(server, signed("P09")).response.status_code == 429
    held.pop().close()
    deadline = time.monotonic() + 5
    while server._gate.connections("127.0.0.1") > 2:
        assert time.monotonic() < deadline
        time.sleep(0.02)
    held.append(connect(server, signed("P09")))  # room again
    # behind a proxy of the operator's, the last X-Forwarded-For entry is the client
    assert refused(server, signed("P10"), additional_headers={"X-Forwarded-For": "10.0.0.1"}).response.status_code == 429
    server.trusted_proxy = True
    held += [connect(server, signed("P10"), additional_headers={"X-Forwarded-For": f"1.2.3.4, 10.0.0.{i}"}) for i in (1, 2)]
    assert server._gate.connections("10.0.0.1") == 1 and server._gate.connections() == 5
    assert refused(server, signed("P11"), additional_headers={"X-Forwarded-For": "10.0.0.3"}).response.status_code == 503
    for ws in held:
        ws.close()


def test_malformed_requests_are_logged_once_per_address_with_a_count(make_server, caplog):
    server = make_server()
    caplog.set_level(logging.INFO)
    for i in range(25):
        with socket.create_connection(("127.0.0.1", server.port), timeout=5) as s:
            s.sendall(b"NOT HTTP AT ALL\r\n\r\n" if i % 2 else b"GET / HTTP/1.1\r\nHost: x\r\n" + b"X: " + b"y" * 70_000 + b"\r\n\r\n")
            try:
                s.recv(100)
            except OSError:
                pass
    for _ in range(12):
        refused(server)
    deadline = time.monotonic() + 5
    while server._gate.tally.count("a malformed or dropped request", "127.0.0.1") < 25:
        assert time.monotonic() < deadline
        time.sleep(0.02)
    lines = [r.getMessage() for r in caplog.records if r.name == "ase_study.gate"]
    malformed = [ln for ln in lines if "malformed" in ln]
    assert len(malformed) == 2 and "from 127.0.0.1" in malformed[0] and malformed[1].startswith("ase-study: 10 times")
    assert len([ln for ln in lines if "without a valid link" in ln]) == 2  # the first, and the 10th
    assert not [r for r in caplog.records if r.name.startswith("websockets") and r.levelno >= logging.ERROR]


def test_security_md_names_tests_that_exist():
    """SECURITY.md says which tests show each defence: every file and test it names exists
    (``::name`` alone is a test of the file named before it)."""
    import re
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    text = (root / "SECURITY.md").read_text()
    named, current = [], None
    for path, name in re.findall(r"`(tests/[\w/]+\.py)?(?:::(\w+))?`", text):
        current = path or current
        if path or name:
            named.append((current, name))
    assert len(named) >= 10
    for path, name in named:
        source = (root / path).read_text()
        assert not name or f"def {name}(" in source, f"SECURITY.md names {path}::{name}, which does not exist"


def test_serve_takes_the_cap_per_address(tmp_path):
    import subprocess
    import sys
    from pathlib import Path

    from study_app.serving.app import StudyApp

    small = Path(__file__).resolve().parent / "data" / "gridnav_small.yaml"
    app = StudyApp(small, tmp_path / "s.sqlite", port=0, connections_per_address=2, trust_proxy=True)
    try:
        assert app.server._gate.max_per_address == 2 and app.server.trusted_proxy is True
        held = [connect(app.server, app.server.participant_url(f"P0{i}")[len(app.server.url) :]) for i in (1, 2)]
        assert refused(app.server, app.server.participant_url("P03")[len(app.server.url) :]).response.status_code == 429
        for ws in held:
            ws.close()
    finally:
        app.close()
    out = subprocess.run(
        [sys.executable, "-m", "study_app.cli", "serve", str(small), "--connections-per-address", "0"], capture_output=True, text=True
    )
    assert out.returncode == 2 and "--connections-per-address" in out.stderr and "Traceback" not in out.stderr
