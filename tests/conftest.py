"""Fixtures shared by the whole suite."""

from __future__ import annotations

import pytest


def pytest_collection_modifyitems(items):
    """Under pytest-xdist (``scripts/test.sh`` runs ``-n auto --dist loadgroup``) the tests of
    one file run on one worker, so a module's fixtures (simulations, trained fits) are made
    once, and so do the tests that share something costly across files: the Car Racing ones
    (on a clean machine the first trains the tiny world model, minutes,
    `domains.carracing.testing`; another worker would sit idle on the cache's lock) and the
    PostgreSQL ones (one throwaway server, not one per worker). The local Ray tests mark
    themselves (``xdist_group("ray")``)."""
    for item in items:
        if item.get_closest_marker("xdist_group"):
            continue
        if "carracing" in item.nodeid.lower():
            group = "carracing"
        elif "postgres" in getattr(item, "fixturenames", ()):
            group = "postgres"
        else:
            group = item.nodeid.split("::")[0]
        item.add_marker(pytest.mark.xdist_group(group))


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
