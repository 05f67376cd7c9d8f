#!/usr/bin/env bash
# How tests/data/store_release0_1_gridnav.sql and its expected outputs were made: a store
# written by release 0.1 (commit a7b3de4, before sessions/ moved into rooms and Store was
# split), dumped as SQL, with what that release's `analyze --json` and `export` gave.
# Run from the repository root: bash tests/data/make_store_release0_1.sh
set -euo pipefail
ROOT=$(pwd)
PY="$ROOT/.venv/bin/python"
WORK=$(mktemp -d)
git worktree add -q "$WORK/old" a7b3de4
trap 'git worktree remove --force "$WORK/old"; rm -rf "$WORK"' EXIT
cd "$WORK/old"
export PYTHONPATH="$WORK/old"
"$PY" -m study_app.cli simulate-study tests/data/gridnav_small.yaml --participants 2 --db "$WORK/old.sqlite"
"$PY" - "$WORK/old.sqlite" <<'PY'
import sys
from sessions.store import Store  # release 0.1's Store, one class
store = Store(sys.argv[1])
store.add_participant_event(1, "P01", "consent", {"version": 1})
store.add_participant_event(1, "P02", "consent_declined")
store.link_key(1)
store.close()
PY
"$PY" -m study_app.cli analyze --db "$WORK/old.sqlite" --json > "$ROOT/tests/data/store_release0_1_analyze.json"
"$PY" -m study_app.cli export --db "$WORK/old.sqlite" --out "$WORK/export"
"$PY" - "$WORK/old.sqlite" "$WORK/export" "$ROOT/tests/data" <<'PY'
import hashlib, json, sqlite3, sys
from pathlib import Path
db, export, data = sys.argv[1], Path(sys.argv[2]), Path(sys.argv[3])
con = sqlite3.connect(db)
version = con.execute("PRAGMA user_version").fetchone()[0]
dump = "\n".join(con.iterdump()) + f"\nPRAGMA user_version = {version};\n"  # iterdump leaves the version out
(data / "store_release0_1_gridnav.sql").write_text(dump)
digests = {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(export.glob("*.csv"))}
(data / "store_release0_1_export.json").write_text(json.dumps(digests, indent=1, sort_keys=True) + "\n")
PY
