#!/usr/bin/env bash
# Regenerate requirements/dev.lock, the exact versions of the development environment
# (pyproject.toml's dependencies and its test, docs and dev extras, postgres and ray included), with
# pip-tools' pip-compile in a virtual environment of its own (.venv-lock). scripts/setup.sh
# installs from the lock, then the project itself (editable, --no-deps). Run this after a
# change to pyproject.toml's dependencies, and commit the lock with it.
set -euo pipefail
cd "$(dirname "$0")/.."
TOOLS=.venv-lock
if [ ! -x "$TOOLS/bin/pip-compile" ]; then
    "${ASE_STUDY_PYTHON:-python3}" -m venv "$TOOLS"
    "$TOOLS/bin/python" -m pip install --quiet pip-tools
fi
CUSTOM_COMPILE_COMMAND="bash scripts/lock.sh" "$TOOLS/bin/pip-compile" --quiet --extra test --extra docs --extra dev --allow-unsafe --strip-extras \
    --no-emit-index-url --no-emit-find-links --output-file requirements/dev.lock pyproject.toml
# the test extra names ase-study's own extras, which pip-compile writes as "ase-study @ file://<this folder>":
# a path of this machine, and setup.sh installs the project itself anyway
sed -i -e '/^ase-study @ file:/{N;/\n    # via ase-study (pyproject.toml)$/d}' requirements/dev.lock
if grep -nE '^(ase-study @|nvidia-|triton|cuda)' requirements/dev.lock; then
    echo "lock: error: requirements/dev.lock names a local path or CUDA packages (above)" >&2
    exit 1
fi
echo "lock: requirements/dev.lock: $(grep -cE '^[a-zA-Z0-9]' requirements/dev.lock) packages"
