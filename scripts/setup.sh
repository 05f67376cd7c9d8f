#!/usr/bin/env bash
# Idempotent set-up on a fresh machine: a virtual environment with the project and its test tools.
# pip runs only when pyproject.toml changed since the last successful set-up (a stamp in .venv),
# so `serve.sh` and `test.sh` start at once after the first time. ASE_STUDY_REINSTALL=1 forces it.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${ASE_STUDY_PYTHON:-python3}
STAMP=.venv/.ase-study-installed
want="$(sha256sum pyproject.toml | cut -d' ' -f1)"
if [ -x .venv/bin/python ] && [ -f "$STAMP" ] && [ "$(cat "$STAMP")" = "$want" ] && [ "${ASE_STUDY_REINSTALL:-0}" != "1" ]; then
    exit 0
fi
t0=$SECONDS
if [ ! -x .venv/bin/python ]; then
    echo "setup: creating .venv (the first set-up downloads and installs the dependencies: a few minutes)" >&2
    "$PY" -m venv .venv
fi
echo "setup: installing the project and its dependencies into .venv (pyproject.toml changed or first run)" >&2
.venv/bin/python -m pip install --quiet --upgrade pip
# one line per package as pip gets to it, instead of minutes of silence
.venv/bin/python -m pip install --progress-bar off -e ".[test,docs,dev]" 2>&1 \
    | { grep --line-buffered -E "^(Collecting|Installing collected|Successfully installed|ERROR)" || true; } \
    | sed -u -e 's/^/setup: /' >&2
if ! .venv/bin/python -c "import study_app, jinja2, pytest_timeout" 2>/dev/null; then
    echo "setup: error: the install did not complete (run: .venv/bin/python -m pip install -e '.[test,docs,dev]' to see why)" >&2
    exit 1
fi
echo "$want" > "$STAMP"
echo "setup: done in $((SECONDS - t0)) s" >&2
