#!/usr/bin/env bash
# Set up, then run the main job. Extra arguments go to `ase-study`.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
if [ "$#" -eq 0 ]; then
    set -- serve
fi
exec .venv/bin/ase-study "$@"
