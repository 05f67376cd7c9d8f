"""The module paths of the previous release still import, for one release, with a warning.

Third-party domains and scripts written against the flat ``sessions/`` folder keep working
while they move to the rooms: the old name gives the new module itself."""

from __future__ import annotations

import importlib
import subprocess
import sys

import pytest

from sessions._moved import MOVED


@pytest.mark.parametrize("old", sorted(MOVED))
def test_an_old_path_warns_and_is_the_new_module(old):
    sys.modules.pop(old, None)
    with pytest.warns(DeprecationWarning, match=f"{old} moved to {MOVED[old]}"):
        module = importlib.import_module(old)
    assert module is importlib.import_module(MOVED[old])


def test_old_style_imports_of_names_work_in_a_fresh_interpreter():
    """As a script of the previous release would write them, each in its own form."""
    code = (
        "import warnings; warnings.simplefilter('error', DeprecationWarning)\n"
        "from sessions.protocol import load_protocol, ProtocolError, MAX_SEED\n"  # packages now: no warning
        "from sessions.store import Store, SCHEMA_VERSION\n"
        "from sessions.analysis import StudyAnalysis\n"
        "warnings.simplefilter('ignore', DeprecationWarning)\n"
        "from sessions.runner import Study, SessionRunner\n"
        "from sessions import provenance\n"
        "import sessions.simulate as simulate\n"
        "import sessions.run.simulate, sessions.store.provenance\n"
        "assert simulate is sessions.run.simulate and provenance is sessions.store.provenance\n"
        "print('ok')\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stderr


def test_an_unknown_old_name_is_still_an_import_error():
    with pytest.raises(ModuleNotFoundError):
        importlib.import_module("sessions.no_such_module")
