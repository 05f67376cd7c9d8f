#!/usr/bin/env bash
# Set up everything the tests need, then run the whole suite. Extra arguments go to pytest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
# The browser tests drive Debian's Chromium; install it when missing and we may (CI runs as root).
if [ ! -x /usr/bin/chromium ] && [ "$(id -u)" = "0" ] && command -v apt-get >/dev/null; then
    DEBIAN_FRONTEND=noninteractive apt-get update -qq && \
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null || \
    echo "warning: could not install chromium; browser tests will be skipped (fail under ASE_STUDY_REQUIRE_BROWSER=1, as in CI)" >&2
fi
# The PostgreSQL tests start a throwaway server from Debian's postgresql binaries.
if ! ls /usr/lib/postgresql/*/bin/initdb >/dev/null 2>&1 && ! command -v initdb >/dev/null \
   && [ "$(id -u)" = "0" ] && command -v apt-get >/dev/null; then
    DEBIAN_FRONTEND=noninteractive apt-get update -qq && \
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq postgresql >/dev/null || \
    echo "warning: could not install postgresql; its tests will fail" >&2
fi
# The tests' tiny models, trained once per machine into the user cache (a second when cached),
# the two families side by side.
.venv/bin/python scripts/warm_test_models.py --only carracing & warm_carracing=$!
.venv/bin/python scripts/warm_test_models.py --only mnist
wait "$warm_carracing"
# On every core (pytest-xdist); the tests that share a cached model or a server run on one worker
# (their xdist_group, tests/conftest.py). ASE_STUDY_TEST_WORKERS=0 runs them in this process.
exec .venv/bin/python -m pytest -n "${ASE_STUDY_TEST_WORKERS:-auto}" --dist loadgroup "$@"
