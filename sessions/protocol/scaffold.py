"""``ase-study protocols`` and ``ase-study init``: the shipped protocols, and a new study
folder made from one (a protocol to edit, a README of the next commands, a .gitignore)."""

from __future__ import annotations

from pathlib import Path

from sessions.protocol import protocol_info, resolve_protocol, shipped_protocols

GITIGNORE = """\
# made by ase-study: databases (and their WAL files), exports, reports
*.sqlite
*.sqlite-wal
*.sqlite-shm
*.sqlite-journal
export/
report/
*-report/
"""

README = """\
# {name}

A study of the `{domain}` domain, made by `ase-study init` from the shipped protocol
`{source}`. Edit `protocol.yaml`, then, in this folder:

```
ase-study protocol check protocol.yaml                          # validate it
ase-study protocol plan protocol.yaml --participants 12         # every participant's schedule
ase-study simulate-study protocol.yaml --participants 12 --db dry-run.sqlite   # a dry run
ase-study analyze --db dry-run.sqlite --out dry-run-report      # its report.html
ase-study serve protocol.yaml --db study.sqlite                 # serve it to browsers
ase-study links protocol.yaml --participants 12 --db study.sqlite --base-url http://localhost:8080/
ase-study analyze --db study.sqlite --out report                # the study's report
ase-study export --db study.sqlite --out export                 # every table as CSV
```

`ase-study COMMAND --help` says more; `ase-study protocols` lists the shipped protocols.
"""


def list_protocols() -> list[dict]:
    """Every shipped protocol's name, domain, title and description (`protocol_info`)."""
    return [protocol_info(path) for path in shipped_protocols().values()]


def format_protocols(rows: list[dict]) -> str:
    width = max(len(r["name"]) for r in rows)
    dom = max(len(r["domain"] or "?") for r in rows)
    return "\n".join(f"{r['name']:<{width}}  {r['domain'] or '?':<{dom}}  {r.get('error') or r['description']}" for r in rows)


def init_study(folder: str | Path, source: str = "gridnav") -> list[Path]:
    """Write a study folder: ``protocol.yaml`` (a copy of the shipped protocol ``source``, or of
    that file), ``README.md``, ``.gitignore``. Refuses a folder that exists and is not empty.
    Returns the files written."""
    out = Path(folder)
    if out.exists() and not out.is_dir():
        raise ValueError(f"{out}: exists and is a file; choose a new folder")
    if out.is_dir() and any(out.iterdir()):
        raise ValueError(f"{out}: exists and is not empty; choose a new folder")
    path = resolve_protocol(source)  # an unknown name: one line listing the shipped ones
    info = protocol_info(path)
    if info.get("error"):
        raise ValueError(info["error"])
    text = path.read_text(encoding="utf-8")
    out.mkdir(parents=True, exist_ok=True)
    files = {
        "protocol.yaml": text,
        "README.md": README.format(name=out.resolve().name, domain=info["domain"], source=source),
        ".gitignore": GITIGNORE,
    }
    written = []
    for name, content in files.items():
        (out / name).write_text(content, encoding="utf-8")
        written.append(out / name)
    return written
