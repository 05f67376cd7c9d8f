"""The protocol: what a study is, read from a YAML file, and what each participant plays.

- `sessions.protocol.models`: the pydantic models of a protocol file and their limits;
- `sessions.protocol.loading`: the YAML loader with its safety bounds, validation, the
  shipped protocols (package data);
- `sessions.protocol.problems`: `ProtocolError` and the one-line problems it carries;
- `sessions.protocol.schedule`: one participant's exact sequence of episodes and
  questionnaires (counterbalancing, seeds);
- `sessions.protocol.scaffold`: ``ase-study protocols`` and ``ase-study init``.

Imports `domains` (to check a protocol against its domain) and nothing else of `sessions`
but `sessions.extras`. The names below are the public API (``from sessions.protocol import
load_protocol``), as they were when this was one module.
"""

from sessions.protocol.loading import (
    SHIPPED_PACKAGE,
    load_protocol,
    parse_protocol,
    protocol_argument,
    protocol_data,
    protocol_info,
    read_protocol_text,
    resolve_protocol,
    shipped_protocol,
    shipped_protocols,
    validate_protocol,
)
from sessions.protocol.models import (
    DISTRIBUTIONS,
    LINK_PLACEHOLDERS,
    MAX_BLOCK_EPISODES,
    MAX_DEPTH,
    MAX_EPISODES,
    MAX_FILE_BYTES,
    MAX_ITEMS,
    MAX_SEED,
    MAX_VALUES,
    PID_EXPECTED,
    PID_PATTERN,
    STANDARD_CONDITIONS,
    Block,
    Breaks,
    Completion,
    Confirm,
    Consent,
    Distribution,
    Protocol,
    Questionnaire,
    Retrain,
    Screening,
    SimulatedUserSpec,
    valid_pid,
)
from sessions.protocol.problems import ProtocolError

__all__ = [
    "DISTRIBUTIONS", "LINK_PLACEHOLDERS", "MAX_BLOCK_EPISODES", "MAX_DEPTH", "MAX_EPISODES", "MAX_FILE_BYTES", "MAX_ITEMS",
    "MAX_SEED", "MAX_VALUES", "PID_EXPECTED", "PID_PATTERN", "SHIPPED_PACKAGE", "STANDARD_CONDITIONS", "Block", "Breaks",
    "Completion", "Confirm", "Consent", "Distribution", "Protocol", "ProtocolError", "Questionnaire", "Retrain", "Screening",
    "SimulatedUserSpec", "load_protocol", "parse_protocol", "protocol_argument", "protocol_data", "protocol_info",
    "read_protocol_text", "resolve_protocol", "shipped_protocol", "shipped_protocols", "valid_pid", "validate_protocol",
]  # fmt: skip
