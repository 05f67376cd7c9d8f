#!/usr/bin/env bash
# Idempotent set-up on a fresh machine: a virtual environment with the project and its test tools,
# at the exact versions of requirements/dev.lock (scripts/lock.sh writes it from pyproject.toml), so
# two machines get the same environment; then the project itself, editable, without dependencies.
# pip runs only when pyproject.toml or the lock changed since the last successful set-up (a stamp
# in .venv), so `serve.sh` and `test.sh` start at once after the first time. ASE_STUDY_REINSTALL=1 forces it.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${ASE_STUDY_PYTHON:-python3}
STAMP=.venv/.ase-study-installed
LOCK=requirements/dev.lock
want="$(cat pyproject.toml "$LOCK" | sha256sum | cut -d' ' -f1)"
if [ -x .venv/bin/python ] && [ -f "$STAMP" ] && [ "$(cat "$STAMP")" = "$want" ] && [ "${ASE_STUDY_REINSTALL:-0}" != "1" ]; then
    exit 0
fi
t0=$SECONDS
if [ ! -x .venv/bin/python ]; then
    echo "setup: creating .venv (the first set-up downloads and installs the dependencies: a few minutes)" >&2
    "$PY" -m venv .venv
fi
echo "setup: installing $LOCK and the project into .venv (pyproject.toml or the lock changed, or first run)" >&2
.venv/bin/python -m pip install --quiet --upgrade pip
# one line per package as pip gets to it, instead of minutes of silence; pipefail: a failed pip fails here
{ .venv/bin/python -m pip install --progress-bar off -r "$LOCK" \
    && .venv/bin/python -m pip install --progress-bar off --no-deps --no-build-isolation -e .; } 2>&1 \
    | { grep --line-buffered -E "^(Collecting|Installing collected|Successfully installed|ERROR)" || true; } \
    | sed -u -e 's/^/setup: /' >&2
if ! .venv/bin/python -c "import study_app, jinja2, platformdirs, pytest_timeout" 2>/dev/null; then
    echo "setup: error: the install did not complete (run: .venv/bin/python -m pip install -r $LOCK to see why)" >&2
    exit 1
fi
echo "$want" > "$STAMP"
echo "setup: done in $((SECONDS - t0)) s" >&2
