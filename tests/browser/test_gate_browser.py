"""The gate (`study_app.web.gate`) with a real browser: the page passes its link to viser's
websocket, the page and its policy log no error while a participant plays, anonymous raw
websockets are refused while the honest tab goes on, the typed-id form starts and a reload
resumes, and no other site can frame the study."""

from __future__ import annotations

from pathlib import Path

import pytest
import viser
import websockets.sync.client
from browser_helpers import current_page, play_step, wait_page
from websockets.exceptions import InvalidStatus

from study_app.web.gate import HEADERS

SMALL = Path(__file__).resolve().parents[1] / "data" / "gridnav_small.yaml"


def watch_console(page) -> list[str]:
    """Every console error and uncaught exception of ``page`` from now on."""
    errors: list[str] = []
    page.on("console", lambda m: errors.append(f"console: {m.text[:300]}") if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(f"pageerror: {e}"))
    return errors


def test_a_participant_plays_with_no_console_error_while_anonymous_sockets_are_refused(make_app, browser):
    app = make_app()
    ctx = browser.new_context()
    page = ctx.new_page()
    errors = watch_console(page)
    sockets: list[str] = []
    page.on("websocket", lambda ws: sockets.append(ws.url))
    response = page.goto(app.server.participant_url("P01"))
    assert {k: response.headers[k.lower()] for k in HEADERS} == HEADERS
    wait_page(page, "instructions")
    assert sockets and all("pid=P01&k=" in url for url in sockets)  # the link went with the websocket
    url = f"ws://127.0.0.1:{app.server.port}/"
    for query in ("", "?pid=P01", "?pid=P01&k=AAAAAAAAAAAAAAAAAAAAAA"):  # anonymous, unsigned, badly signed
        with pytest.raises(InvalidStatus) as info:
            websockets.sync.client.connect(url + query, subprotocols=[f"viser-v{viser.__version__}"]).close()
        assert info.value.response.status_code == 403
    assert [v.identity.pid for v in app.server._views.values()] == ["P01"]  # only the honest tab has a view
    presses, seen = 0, []
    while len(seen) < 12 and not app.errors:  # the instructions, then steps of the task
        now, presses = play_step(page, presses)
        seen.append(now)
    assert "task" in seen and presses >= 5 and not app.errors
    assert errors == [], errors[:3]
    ctx.close()


def test_the_typed_id_form_starts_the_session_and_a_reload_resumes(make_app, browser, tmp_path):
    typed = tmp_path / "typed.yaml"
    typed.write_text(SMALL.read_text() + "links: typed\n")
    app = make_app(protocol=typed)
    ctx = browser.new_context()
    page = ctx.new_page()
    errors = watch_console(page)
    response = page.goto(app.server.url)
    assert response.status == 200 and {k: response.headers[k.lower()] for k in HEADERS} == HEADERS
    wait_page(page, "pid")
    assert page.evaluate("window.__ase === undefined")  # the gate's page: nothing of viser runs
    page.fill("#ase-pid", "P01")
    page.press("#ase-pid", "Enter")  # a plain form: the page reloads with ?pid=P01
    wait_page(page, "instructions")
    page.click("#ase-continue")
    wait_page(page, "task")
    page.wait_for_function("location.search.startsWith('?pid=P01&k=')")
    page.reload()
    wait_page(page, "task")  # the same participant, where they were
    assert [p.pid for p in app.server.participants()] == ["P01"] and current_page(page) == "task"
    assert errors == [], errors[:3]
    ctx.close()


def test_no_other_site_can_frame_the_study(make_app, browser):
    app = make_app()
    ctx = browser.new_context()
    page = ctx.new_page()
    messages: list[str] = []
    page.on("console", lambda m: messages.append(m.text))
    page.set_content(f'<iframe id="f" src="{app.server.participant_url("P01")}" width="600" height="400"></iframe>')
    page.wait_for_timeout(1500)
    assert any("frame-ancestors" in m for m in messages), messages
    assert app.server._views == {}  # the framed page never ran
    ctx.close()
