"""A dropped connection: viser's page reconnects by itself and says hello with the same pid."""

from __future__ import annotations

from study_app.serving.server import StudyServer


def test_a_restarted_server_gets_the_same_participant_back_without_a_reload(browser):
    first = StudyServer("127.0.0.1", 0, participant_options={"min_dwell_s": 0.0})
    port = first.port
    ctx = browser.new_context()
    second = None
    try:
        page = ctx.new_page()
        page.goto(first.participant_url("again"))
        first.wait_for_participant("again").show_message("served by the first server")
        page.wait_for_selector("text=served by the first server")
        first.stop()  # the connection drops (a crash would look the same to the page)
        second = StudyServer("127.0.0.1", port, participant_options={"min_dwell_s": 0.0})
        p = second.wait_for_participant("again", timeout=30)
        p.show_message("served by the second server")
        page.wait_for_selector("text=served by the second server")
        assert page.evaluate("document.querySelectorAll('[data-ase-page]').length") == 1
        assert second.registry.get("again").connection == "connected"
    finally:
        ctx.close()
        if second is not None:
            second.stop()
