"""Study sessions, in four rooms, each importing only those listed before it:

- `sessions.protocol`: the protocol file (pydantic models, the safe YAML loader, one-line
  problems) and the schedule it gives each participant;
- `sessions.store`: the durable store (schema and migrations, the writer a running study
  holds, read-only readers, leases, PostgreSQL), its export and provenance;
- `sessions.analysis`: reading a study back, the paper's statistics, report.html;
- `sessions.run`: running participants through the step loop, real or simulated, with
  their refits: the runner, the retrainer, batching, parallel runs, replay, power, sweeps.

`sessions.extras` (which optional extras are installed) sits below all four.
The module paths of the previous release (``sessions.runner``, ``sessions.batch``, ...)
still import, with a `DeprecationWarning` (`sessions._moved`).
"""

from sessions import _moved

_moved.install()
