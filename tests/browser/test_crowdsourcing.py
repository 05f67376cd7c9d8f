"""Crowdsourcing in a real browser: a Prolific-style session from its URL parameters to the
redirect with the completion code, consent declined (only the refusal is kept), an MTurk
preview, and a Prolific session that cannot be taken over with another SESSION_ID."""

from __future__ import annotations

import http.server
import threading
import time

from browser_helpers import current_page, docs_screenshot, play_step, wait_page

PROTOCOL = """
name: crowd
domain: gridnav
title: Finding your way
instructions: Reach the green goal pose.
links: {links}
consent:
  text: "You will play a short game. Your key presses are recorded. You may stop at any time."
  declined_url: "http://127.0.0.1:{port}/declined?pid={{pid}}"
debrief: "This study tests how a computer assistant can choose what to show you."
completion:
  code: C0DE42
  url: "http://127.0.0.1:{port}/done?cc=C0DE42&who={{PROLIFIC_PID}}"
  redirect_after_s: 1.5
blocks:
  - name: main
    conditions: [unassisted]
    episodes: 1
"""


class Landing:
    """The platform's return address: records the paths the browser was sent to."""

    def __init__(self):
        seen = self.seen = []

        class H(http.server.BaseHTTPRequestHandler):
            def do_GET(self):
                seen.append(self.path)
                body = b"<html><title>platform</title><body>returned</body></html>"
                self.send_response(200)
                self.send_header("Content-Type", "text/html")
                self.send_header("Content-Length", str(len(body)))
                self.end_headers()
                self.wfile.write(body)

            def log_message(self, *a):
                pass

        self.httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), H)
        self.port = self.httpd.server_address[1]
        threading.Thread(target=self.httpd.serve_forever, daemon=True).start()

    def close(self):
        self.httpd.shutdown()


def _app(make_app, tmp_path, links="prolific"):
    landing = Landing()
    path = tmp_path / "crowd.yaml"
    path.write_text(PROTOCOL.format(links=links, port=landing.port))
    return make_app(protocol=path), landing


PROLIFIC = "?PROLIFIC_PID=5f0c1a2b3c4d5e6f7a8b9c0d&STUDY_ID=60aa11bb22cc&SESSION_ID=s3ss10n0001"


def test_a_prolific_session_from_its_url_to_the_redirect_with_the_code(make_app, open_url, tmp_path, artifacts):
    app, landing = _app(make_app, tmp_path)
    try:
        page = open_url(app.server.url + PROLIFIC)
        wait_page(page, "consent")
        assert "Finding your way" in page.inner_text(".ase-head")
        page.click("#ase-agree")
        presses, t0, code = 0, time.monotonic(), None
        while time.monotonic() - t0 < 90 and not app.errors:
            now = current_page(page)
            if now == "debrief":
                assert "computer assistant" in page.inner_text("body")
                page.click("#ase-continue")
                page.wait_for_function("document.querySelector('[data-ase-page]').dataset.asePage !== 'debrief'")
                continue
            if now == "closing":
                code = page.inner_text("#ase-code")
                page.screenshot(path=str(artifacts / "crowdsourcing_closing.png"))
                docs_screenshot(page, "closing_code")
                break
            _, presses = play_step(page, presses)
        assert code == "C0DE42", app.errors
        page.wait_for_url("**/done?**", timeout=15000)  # followed by itself after redirect_after_s
        assert [p for p in landing.seen if "favicon" not in p] == ["/done?cc=C0DE42&who=5f0c1a2b3c4d5e6f7a8b9c0d"]
        sid = app.study.study_id
        row = app.store.read.participant(sid, "5f0c1a2b3c4d5e6f7a8b9c0d")
        assert row["status"] == "finished"
        kinds = [e["kind"] for e in app.store.read.participant_events(sid, row["pid"])]
        assert kinds == ["consent", "crowdsourcing"]
        ids = app.store.read.participant_events(sid, row["pid"], kind="crowdsourcing")[0]["data"]
        assert ids == {
            "platform": "prolific",
            "PROLIFIC_PID": "5f0c1a2b3c4d5e6f7a8b9c0d",
            "STUDY_ID": "60aa11bb22cc",
            "SESSION_ID": "s3ss10n0001",
        }
        again = open_url(app.server.url + PROLIFIC)  # came back: the code again, not a second session
        wait_page(again, "closing")
        assert again.inner_text("#ase-code") == "C0DE42"
    finally:
        landing.close()


def test_consent_declined_keeps_only_the_refusal(make_app, open_url, tmp_path):
    app, landing = _app(make_app, tmp_path, links="typed")
    try:
        page = open_url(app.server.url + "?pid=N01")
        wait_page(page, "consent")
        page.click("#ase-decline")
        wait_page(page, "consent_confirm")
        page.click("#ase-back")  # a misclick can be taken back
        wait_page(page, "consent")
        page.click("#ase-decline")
        wait_page(page, "consent_confirm")
        page.click("#ase-confirm")
        wait_page(page, "declined")
        assert "Nothing about you was kept" in page.inner_text("body")
        page.wait_for_url("**/declined?**", timeout=15000)
        sid = app.study.study_id
        assert app.store.read.participants(sid) == [] and app.store.read.episodes() == []
        events = app.store.read.participant_events(sid)
        assert [(e["pid"], e["kind"], e["data"]) for e in events] == [("N01", "consent_declined", {})]
        assert app.store.read.query("SELECT COUNT(*) AS n FROM questionnaire_answers")[0]["n"] == 0
        again = open_url(app.server.url + "?pid=N01")
        wait_page(again, "declined")
        assert len(app.store.read.participant_events(sid)) == 1
    finally:
        landing.close()


def test_an_mturk_preview_is_asked_to_accept_first(make_app, open_url, tmp_path):
    app, landing = _app(make_app, tmp_path, links="mturk")
    try:
        page = open_url(app.server.url + "?assignmentId=ASSIGNMENT_ID_NOT_AVAILABLE&hitId=H1")
        wait_page(page, "invalid")
        assert "accept the HIT" in page.inner_text("body")
        page = open_url(app.server.url + "?workerId=W123&assignmentId=A9&hitId=H1&turkSubmitTo=https://evil.example")
        wait_page(page, "consent")
        assert "turkSubmitTo" not in page.url  # not ours: dropped before anything reads it
    finally:
        landing.close()


def test_a_prolific_session_is_not_taken_over_with_another_session_id(make_app, open_url, tmp_path):
    app, landing = _app(make_app, tmp_path)
    try:
        page = open_url(app.server.url + PROLIFIC)
        wait_page(page, "consent")
        other = open_url(app.server.url + PROLIFIC.replace("s3ss10n0001", "s3ss10n0002"))
        wait_page(other, "refused")
        assert app.server.participant("5f0c1a2b3c4d5e6f7a8b9c0d").connected
    finally:
        landing.close()
