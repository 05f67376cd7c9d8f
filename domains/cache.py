"""Where trained weights and other caches live: the user's cache folder, never the package.

``platformdirs.user_cache_dir("ase-study")`` (``~/.cache/ase-study`` on Linux), or the
folder in ``ASE_STUDY_CACHE``; each domain keeps its files in a sub-folder
(``cache_dir("mnist")``). Read at each call, so a test or a shell can point it elsewhere.
An explicit ``cache_dir`` option or ``--cache-dir`` flag still wins where a domain has one.

`load_or_build` is the one way a model is cached: keyed by `source_key` (the configuration and
the code that made it), built by one process at a time, written whole or not at all.
"""

from __future__ import annotations

import hashlib
import json
import os
import sys
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import TypeVar

from filelock import FileLock

ENV_VAR = "ASE_STUDY_CACHE"
T = TypeVar("T")


def cache_root() -> Path:
    """``$ASE_STUDY_CACHE`` when set (and not empty), else the user's cache folder for ase-study."""
    value = os.environ.get(ENV_VAR, "").strip()
    if value:
        return Path(value).expanduser()
    import platformdirs

    return Path(platformdirs.user_cache_dir("ase-study", appauthor=False))


def cache_dir(*parts: str) -> Path:
    """A folder under `cache_root` (not created: writers create it when they save)."""
    return cache_root().joinpath(*parts)


def source_key(*parts: object, sources: Iterable[str | Path] = ()) -> str:
    """A short hash of ``parts`` (a configuration, library versions: anything JSON can write) and
    of the code in ``sources`` (files, or folders of ``.py`` files): a change to the code that
    trains a model, or to what it was asked, names a new file, so a stale model is never loaded."""
    h = hashlib.sha256(json.dumps(parts, sort_keys=True, default=str).encode())
    for source in sources:
        source = Path(source)
        for path in sorted(source.rglob("*.py")) if source.is_dir() else [source]:
            h.update(f"{path.name}\0".encode())
            h.update(path.read_bytes())
    return h.hexdigest()[:16]


def load_or_build(path: Path, load: Callable[[Path], T], build: Callable[[], T], save: Callable[[T, Path], object]) -> T:
    """``load(path)``, or else ``build()`` it and ``save`` it there, under a file lock beside it:
    of several processes (pytest-xdist workers, study servers) that want the same file, one builds
    while the others wait, then load it. ``save`` writes to a temporary file and renames it
    (``os.replace``), so the path holds a whole file or none; a file that does not load (cut short,
    corrupt) is built again."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with FileLock(f"{path}.lock"):
        if path.is_file():
            try:
                return load(path)
            except Exception as exc:  # any unreadable file is built again, and said so
                print(f"cache: {path} does not load ({type(exc).__name__}: {exc}); building it again", file=sys.stderr)
                path.unlink(missing_ok=True)
        value = build()
        save(value, path)
        return value
