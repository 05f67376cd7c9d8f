"""A throwaway PostgreSQL server for tests, from Debian's binaries, the way pytest-postgresql
starts one: ``initdb`` into a temporary folder, ``postgres`` on a free loopback port with
its socket in that folder, stopped and removed afterwards. Run as root (CI), the server
runs as the ``postgres`` user, which PostgreSQL requires.

No binaries is a failure, not a skip: ``scripts/test.sh`` installs Debian's ``postgresql``.
"""

from __future__ import annotations

import glob
import os
import shutil
import socket
import subprocess
import tempfile
import time
from pathlib import Path


def find_bin_dir() -> Path:
    for candidate in sorted(glob.glob("/usr/lib/postgresql/*/bin"), reverse=True):
        if Path(candidate, "initdb").is_file():
            return Path(candidate)
    initdb = shutil.which("initdb")
    if initdb:
        return Path(initdb).resolve().parent
    raise RuntimeError(
        "PostgreSQL's binaries (initdb, postgres) were not found; install Debian's postgresql package "
        "(scripts/test.sh does so when run as root)"
    )


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class PostgresServer:
    def __init__(self):
        self.bin = find_bin_dir()
        self.dir = Path(tempfile.mkdtemp(prefix="ase-pg-"))
        self.port = _free_port()
        self.root = os.geteuid() == 0
        self.proc: subprocess.Popen | None = None
        self._n = 0

    def _run_as(self) -> list[str]:
        return ["runuser", "-u", "postgres", "--"] if self.root else []

    def start(self) -> PostgresServer:
        data = self.dir / "data"
        if self.root:
            shutil.chown(self.dir, "postgres")
            os.chmod(self.dir, 0o755)
        subprocess.run(
            [*self._run_as(), str(self.bin / "initdb"), "-D", str(data), "-U", "postgres", "--auth=trust", "--no-sync", "-E", "UTF8"],
            check=True,
            capture_output=True,
            timeout=120,
        )
        self._spawn()
        return self

    def _spawn(self) -> None:
        """The server on the data folder and port (again after `pg_stop`)."""
        data = self.dir / "data"
        self.proc = subprocess.Popen(
            [
                *self._run_as(),
                str(self.bin / "postgres"),
                "-D",
                str(data),
                "-p",
                str(self.port),
                "-k",
                str(self.dir),
                "-c",
                "listen_addresses=127.0.0.1",
                "-c",
                "fsync=off",
                "-c",
                "max_connections=200",
            ],
            stdout=subprocess.DEVNULL,
            stderr=open(self.dir / "server.log", "ab"),
        )
        deadline = time.time() + 60
        while time.time() < deadline:
            try:
                with socket.create_connection(("127.0.0.1", self.port), timeout=1):
                    break
            except OSError:
                if self.proc.poll() is not None:
                    raise RuntimeError(f"postgres exited: {(self.dir / 'server.log').read_text()[-2000:]}") from None
                time.sleep(0.2)
        self._wait_accepting()

    def _wait_accepting(self) -> None:
        import psycopg

        deadline = time.time() + 60
        while True:
            try:
                psycopg.connect(self.url("postgres"), connect_timeout=2).close()
                return
            except psycopg.OperationalError:
                if time.time() > deadline:
                    raise
                time.sleep(0.2)

    def pg_stop(self) -> None:
        """``pg_ctl stop -m fast``: every session is ended (the clients see their connection
        closed), the server shuts down; `pg_start` brings it back on the same data and port."""
        subprocess.run(
            [*self._run_as(), str(self.bin / "pg_ctl"), "stop", "-D", str(self.dir / "data"), "-m", "fast", "-w"],
            check=True,
            capture_output=True,
            timeout=60,
        )
        if self.proc is not None:
            self.proc.wait(timeout=30)

    def pg_start(self) -> None:
        """The server again, after `pg_stop`; returns once it accepts connections."""
        self._spawn()

    def url(self, database: str) -> str:
        return f"postgresql://postgres@127.0.0.1:{self.port}/{database}"

    def new_database(self) -> str:
        """A fresh, empty database; its URL."""
        import psycopg

        self._n += 1
        name = f"ase_test_{self._n}"
        with psycopg.connect(self.url("postgres"), autocommit=True) as con:
            con.execute(f"CREATE DATABASE {name}")
        return self.url(name)

    def stop(self) -> None:
        if self.proc is not None and self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                self.proc.kill()
        shutil.rmtree(self.dir, ignore_errors=True)
