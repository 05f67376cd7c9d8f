"""One study server for the multi-server tests: ``python tests/postgres_worker.py DB PROTOCOL PREFIX N``.

It starts `StudyApp` on DB (its viser server on a free port, its store, its retrainer),
then runs N participants ``PREFIX01``... at the same time through that app's study, each
played by a scripted client (a simulated user standing in for a person at the keys, not
flagged as simulated), and prints one JSON line of what it ran.
"""

from __future__ import annotations

import json
import sys
import threading

from sessions.run.runner import SessionRunner
from sessions.run.simulate import SimulatedParticipant
from study_app.serving.app import StudyApp


def main(db: str, protocol: str, prefix: str, n: int) -> None:
    app = StudyApp(protocol, db, port=0)
    errors: list[str] = []

    def play(k: int) -> None:
        try:
            SessionRunner(app.study, f"{prefix}{k:02d}", SimulatedParticipant(app.study, k), wait_for_retraining=True).run()
        except Exception as exc:  # reported, the test fails on it
            errors.append(f"{type(exc).__name__}: {exc}")

    threads = [threading.Thread(target=play, args=(k,)) for k in range(n)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    app.study.retrainer.wait_idle()
    app.close()
    print(json.dumps({"prefix": prefix, "participants": n, "errors": errors}))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4]))
