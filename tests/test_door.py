"""`study_app.web.door`: the policies a study puts in front of viser reach every request and
connection (the mechanism; the policies themselves are tested with what they do)."""

import threading

import viser
import websockets.sync.client

from study_app.web.client import viser_server
from study_app.web.door import Door


def test_every_request_and_connection_passes_the_door():
    seen, lock = [], threading.Lock()

    def note(what):
        with lock:
            seen.append(what)

    def on_response(connection, request, response):
        response.headers["X-Door"] = "1"
        return response

    door = Door(
        check_request=lambda c, r: note(("request", r.path)),
        on_response=on_response,
        guard=lambda c: note("guard"),
        closed=lambda c: note("closed"),
        max_message=1000,
    )
    server = viser_server("127.0.0.1", 0, door=door)
    try:
        import urllib.request

        url = f"http://127.0.0.1:{server.get_port()}/"
        with urllib.request.urlopen(url + "?pid=P1") as r:
            assert r.status == 200 and r.headers["X-Door"] == "1"
        ws = websockets.sync.client.connect(url.replace("http", "ws") + "?pid=P2", subprotocols=[f"viser-v{viser.__version__}"])
        ws.send(b"x" * 5000)  # over max_message: the server closes the connection
        try:
            while True:
                ws.recv(timeout=5)
        except websockets.exceptions.ConnectionClosedError as exc:
            assert exc.rcvd is not None and exc.rcvd.code == 1009
        ws.close()
    finally:
        server.stop()
    assert ("request", "/?pid=P1") in seen and ("request", "/?pid=P2") in seen
    assert seen.index("guard") < seen.index("closed")


def test_without_a_door_the_server_keeps_serving():
    server = viser_server("127.0.0.1", 0)
    try:
        import urllib.request

        with urllib.request.urlopen(f"http://127.0.0.1:{server.get_port()}/") as r:
            assert r.status == 200
    finally:
        server.stop()
