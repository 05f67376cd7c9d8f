"""Where trained weights and other caches live: the user's cache folder, never the package.

``platformdirs.user_cache_dir("ase-study")`` (``~/.cache/ase-study`` on Linux), or the
folder in ``ASE_STUDY_CACHE``; each domain keeps its files in a sub-folder
(``cache_dir("mnist")``). Read at each call, so a test or a shell can point it elsewhere.
An explicit ``cache_dir`` option or ``--cache-dir`` flag still wins where a domain has one.
"""

from __future__ import annotations

import os
from pathlib import Path

ENV_VAR = "ASE_STUDY_CACHE"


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
