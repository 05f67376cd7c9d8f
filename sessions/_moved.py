"""The module paths of release 0.1 (one flat ``sessions/`` folder), kept importing for one
release: ``import sessions.runner`` warns and gives the module `sessions.run.runner` itself
(the same object, so attributes patched through either name are one attribute)."""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys
import warnings

MOVED = {
    "sessions.schedule": "sessions.protocol.schedule",
    "sessions.scaffold": "sessions.protocol.scaffold",
    "sessions.store_pg": "sessions.store.postgres",
    "sessions.export": "sessions.store.export",
    "sessions.provenance": "sessions.store.provenance",
    "sessions.codebook": "sessions.store.codebook",
    "sessions.report": "sessions.analysis.report",
    "sessions.report_html": "sessions.analysis.report_html",
    "sessions.simulation_report": "sessions.analysis.simulation_report",
    "sessions.runner": "sessions.run.runner",
    "sessions.training": "sessions.run.retraining",
    "sessions.simulated": "sessions.run.simulated",
    "sessions.batch": "sessions.run.batch",
    "sessions.parallel": "sessions.run.parallel",
    "sessions.replay": "sessions.run.replay",
    "sessions.simulate": "sessions.run.simulate",
    "sessions.sweep": "sessions.run.sweep",
    "sessions.power": "sessions.run.power",
    "sessions.flags": "sessions.run.flags",
    "sessions.domain_check": "sessions.run.domain_check",
}
"""Old module path -> where it lives now. ``sessions.protocol``, ``sessions.store`` and
``sessions.analysis`` are packages now and re-export what the old modules held."""


class _Alias(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    def find_spec(self, fullname, path=None, target=None):
        if fullname not in MOVED:
            return None
        return importlib.util.spec_from_loader(fullname, self)

    def create_module(self, spec):
        new = MOVED[spec.name]
        warnings.warn(f"{spec.name} moved to {new}; the old path goes in the next release", DeprecationWarning, stacklevel=2)
        return importlib.import_module(new)

    def exec_module(self, module):
        """Nothing to run: the module was imported under its new name (the import system
        then files it under the old name too, keeping its own ``__name__`` and ``__spec__``)."""


def install() -> None:
    if not any(isinstance(f, _Alias) for f in sys.meta_path):
        sys.meta_path.append(_Alias())
