#!/usr/bin/env bash
# Code hygiene as CI checks it (configured in pyproject.toml): ruff's lint rules, ruff's
# formatting, and mypy on assistant/, sessions/ and domains/base.py. All three run; the exit
# status is non-zero when any of them failed. `.venv/bin/ruff format .` fixes the formatting.
set -uo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh || exit 1
status=0
check() {
    echo "lint: $*" >&2
    "$@" || { status=1; echo "lint: failed: $*" >&2; }
}
check .venv/bin/ruff check .
check .venv/bin/ruff format --check .
check .venv/bin/mypy
exit $status
