"""Fixtures shared by the whole suite."""

from __future__ import annotations

import pytest


def pytest_collection_modifyitems(items):
    """Under pytest-xdist (``scripts/test.sh`` runs ``-n auto --dist loadgroup``) the Car Racing
    tests run on one worker: on a clean machine the first of them trains the tiny world model
    (minutes, `domains.carracing.testing`), and another worker would sit idle on the cache's lock."""
    for item in items:
        if "carracing" in item.nodeid.lower():
            item.add_marker(pytest.mark.xdist_group("carracing"))


@pytest.fixture(scope="session")
def postgres():
    """A PostgreSQL server of this test session (`tests.postgres_server`)."""
    from postgres_server import PostgresServer

    server = PostgresServer().start()
    yield server
    server.stop()


@pytest.fixture
def postgres_url(postgres):
    """A fresh, empty PostgreSQL database."""
    return postgres.new_database()
