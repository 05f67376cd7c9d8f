"""Real-browser fixtures: a StudyServer on a free port and headless Debian Chromium.

Chromium is looked for at /usr/bin/chromium (Debian's package; ``scripts/test.sh`` installs
it when run as root; ``ASE_CHROMIUM`` names another binary). Without it every browser test
here is skipped with a message saying so, or fails where ``ASE_STUDY_REQUIRE_BROWSER=1``
(``.ci/run`` sets it: in CI a missing browser must not pass as a skip). Tests that need no
browser live outside this folder (``tests/test_study_app_*.py``).
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

CHROMIUM = os.environ.get("ASE_CHROMIUM", "/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]
ARTIFACTS = Path(__file__).resolve().parents[2] / "artifacts"


def pytest_collection_modifyitems(items):
    for item in items:
        if "browser" in getattr(item, "fixturenames", ()):
            item.add_marker(pytest.mark.browser)


REQUIRE_BROWSER = os.environ.get("ASE_STUDY_REQUIRE_BROWSER", "") not in ("", "0")


def missing(why: str):
    """Skip, or fail where a browser is required (CI)."""
    if REQUIRE_BROWSER:
        pytest.fail(f"{why} (ASE_STUDY_REQUIRE_BROWSER=1: a browser test may not be skipped)", pytrace=False)
    pytest.skip(f"{why}; browser tests skipped")


@pytest.fixture(scope="session")
def browser():
    if not os.access(CHROMIUM, os.X_OK):
        missing(f"Debian Chromium not found at {CHROMIUM} (apt-get install chromium)")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        missing("playwright for Python is not installed")
    with sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS, headless=True)
        yield b
        b.close()


@pytest.fixture
def server():
    from study_app.serving.server import StudyServer

    s = StudyServer("127.0.0.1", 0, participant_options={"min_dwell_s": 0.0}, refresh_s=0.1)
    yield s
    s.stop()


@pytest.fixture
def open_url(browser):
    """``open_url(url) -> page``, each in its own browser context (own cookies, own storage:
    like two people on two machines). Waits until our page layer is up: viser's page with
    the channel, or a page the gate serves instead (no link, a link that is not valid)."""
    contexts = []

    def open_(url: str, *, width: int = 1000, height: int = 760):
        ctx = browser.new_context(viewport={"width": width, "height": height}, accept_downloads=True)
        contexts.append(ctx)
        page = ctx.new_page()
        page.goto(url)
        page.wait_for_function(
            "(window.__ase !== undefined && window.__ase.el !== null) || document.body.dataset.aseStatic !== undefined", timeout=20000
        )
        return page

    yield open_
    for ctx in contexts:
        try:
            ctx.close()
        except Exception:
            pass


@pytest.fixture
def open_tab(open_url, server):
    """``open_tab(query="?pid=p1") -> page`` on the ``server`` fixture."""
    return lambda query="", **size: open_url(server.url + query, **size)


@pytest.fixture
def pool():
    ex = ThreadPoolExecutor(max_workers=4)
    yield ex
    ex.shutdown(wait=False, cancel_futures=True)


@pytest.fixture
def artifacts() -> Path:
    ARTIFACTS.mkdir(exist_ok=True)
    return ARTIFACTS


SMALL_PROTOCOL = Path(__file__).resolve().parents[1] / "data" / "gridnav_small.yaml"


@pytest.fixture
def make_app(tmp_path):
    """``make_app(protocol=gridnav_small, db=tmp/study.sqlite, **StudyApp kwargs)``: a study
    server on a free port, closed after the test."""
    from study_app.serving.app import StudyApp

    apps = []

    def make(protocol=SMALL_PROTOCOL, db=None, **kwargs):
        kwargs.setdefault("participant_options", {"min_dwell_s": 0.0})
        app = StudyApp(protocol, db or tmp_path / "study.sqlite", port=0, **kwargs)
        apps.append(app)
        return app

    yield make
    for app in apps:
        app.close()
