"""Bad protocol files: each is refused by `load_protocol` with one line per problem naming
the file, the key (or line:column) and what was expected; never a traceback, a hang or a
silent acceptance. `protocol check A B C` reports every file."""

import os
from pathlib import Path

import pytest

import sessions.protocol.loading as protocol_mod  # where the file is opened
from sessions.protocol import (
    MAX_DEPTH,
    MAX_VALUES,
    PID_PATTERN,
    ProtocolError,
    load_protocol,
    parse_protocol,
    protocol_data,
    valid_pid,
    validate_protocol,
)
from study_app.cli import main

ROOT = Path(__file__).resolve().parent.parent

GOOD = """\
name: t
domain: gridnav
instructions: go
blocks:
  - name: a
    conditions: [unassisted, ase]
    ordering: counterbalanced
    episodes: 4
"""


def add(text: str) -> str:
    return GOOD + text


def replace(old: str, new: str) -> str:
    assert old in GOOD
    return GOOD.replace(old, new)


BOMB = add(
    "options:\n  l0: &l0 [x, x, x, x, x, x, x, x, x]\n"
    + "".join(f"  l{i}: &l{i} [{', '.join([f'*l{i - 1}'] * 9)}]\n" for i in range(1, 10))
)

# (name, file content as bytes or str, substrings every one of which must be in one error line)
CASES = [
    # 2. bytes that are not text
    ("binary", b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\xff\xfe", ["not UTF-8 text (byte 0x89 at offset 0)"]),
    ("latin1", GOOD.replace("go", "caf\xe9").encode("latin-1"), ["not UTF-8 text (byte 0xe9 at offset 41)"]),
    ("nul", add("description: a\x00b\n"), [":9:15: malformed YAML: character #x0000 is not allowed"]),
    ("control", add("description: a\x07b\n"), [":9:15: malformed YAML: character #x0007 is not allowed"]),
    # 3. duplicate keys, anywhere
    ("dup_top", add("name: u\n"), [":9:1: name: duplicate key 'name' (first at line 1, column 1); expected each key once"]),
    (
        "dup_block",
        replace("    episodes: 4\n", "    episodes: 4\n    episodes: 2\n"),
        [":9:5: blocks[0].episodes: duplicate key 'episodes' (first at line 8, column 5)"],
    ),
    ("dup_flow", add("options: {fit: {lr: 0.1, lr: 0.2}}\n"), [":9:26: options.fit.lr: duplicate key 'lr'"]),
    # 4. nesting depth
    ("deep_lists", add("options: " + "[" * 5000 + "]" * 5000 + "\n"), [f"nesting deeper than {MAX_DEPTH} levels"]),
    (
        "deep_maps",
        add("options:\n" + "".join("  " * i + f"k{i}:\n" for i in range(1, 200)) + "  " * 200 + "v: 1\n"),
        [f"nesting deeper than {MAX_DEPTH} levels"],
    ),
    (
        "deep_aliases",
        add("".join(f"a{i}: &a{i} [[[[[[[[[[ *a{i - 1} ]]]]]]]]]]\n" if i else "a0: &a0 x\n" for i in range(20))),
        [f"nesting deeper than {MAX_DEPTH} levels (aliases expanded)"],
    ),
    # 5. alias expansion
    ("alias_bomb", BOMB, [f"the YAML expands to more than {MAX_VALUES} values (aliases); write it out or use fewer aliases"]),
    ("recursive_alias", add("options: &o {self: *o}\n"), ["options.self: an alias refers to a list or mapping that holds it"]),
    (
        "too_many_values",
        add("options: {many: [" + "1," * (MAX_VALUES + 10) + "]}\n"),
        [f"the YAML holds more than {MAX_VALUES} values; a protocol is expected to be far smaller"],
    ),
    # 6. strict integers
    ("episodes_true", replace("episodes: 4", "episodes: true"), ["blocks[0].episodes: Input should be a valid integer (got True)"]),
    ("episodes_float", replace("episodes: 4", "episodes: 4.0"), ["blocks[0].episodes: Input should be a valid integer (got 4.0)"]),
    ("seed_float", add("seed: 1.5\n"), ["seed: Input should be a valid integer (got 1.5)"]),
    ("seed_string", add('seed: "3"\n'), ["seed: Input should be a valid integer (got '3')"]),
    (
        "scale_bool",
        replace("    episodes: 4\n", "    episodes: 4\n    questionnaire: {items: [q], scale: yes}\n"),
        ["blocks[0].questionnaire.scale: Input should be a valid integer (got True)"],
    ),
    (
        "practice_int",
        replace("    episodes: 4\n", "    episodes: 4\n    practice: 1\n"),
        ["blocks[0].practice: Input should be a valid boolean (got 1)"],
    ),
    # 7. seeds
    ("seed_negative", add("seed: -5\n"), ["seed: Input should be greater than or equal to 0 (got -5)"]),
    (
        "seed_huge",
        add("seed: 99999999999999999999999999\n"),
        ["seed: Input should be less than or equal to 9223372036854775807 (got 99999999999999999999999999)"],
    ),
    # 8. episode and questionnaire caps
    (
        "episodes_huge",
        replace("episodes: 4", "episodes: 100000000"),
        ["blocks[0].episodes: Input should be less than or equal to 10000 (got 100000000)"],
    ),
    (
        "episodes_total",
        "name: t\ndomain: gridnav\ninstructions: go\nblocks:\n"
        + "".join(f"  - {{name: b{i}, conditions: [unassisted], episodes: 10000}}\n" for i in range(11)),
        ["blocks: 110000 episodes per participant in all; expected at most 100000"],
    ),
    (
        "items_many",
        replace("    episodes: 4\n", "    episodes: 4\n    questionnaire: {items: [" + ", ".join(["q"] * 500) + "]}\n"),
        ["blocks[0].questionnaire.items: List should have at most 100 items"],
    ),
    # 9. participant ids
    ("pid_newline", add('participants: [P01, "P01\\n"]\n'), ["participants[1]: not a valid participant id; expected 1-64 letters"]),
    ("pid_space", add("participants: [P 01]\n"), ["participants[0]: not a valid participant id", "(got 'P 01')"]),
    ("pid_number", add("participants: [7]\n"), ["participants[0]: Input should be a valid string (got 7)"]),
    (
        "pid_twice",
        add("participants: [P01, P02, P01]\n"),
        ["participants[2]: participant id 'P01' is listed twice (first at participants[0])"],
    ),
    ("pid_empty_list", add("participants: []\n"), ["participants: List should have at least 1 item"]),
    # 10. domain options: bools, strings and decimals where a number is expected
    ("option_bool_int", add("options: {layout_seed: true}\n"), ["options.layout_seed: expected an integer, not a boolean (got True)"]),
    (
        "option_bool_float",
        add("options: {dyn_smoothing: false}\n"),
        ["options.dyn_smoothing: expected a number, not a boolean (got False)"],
    ),
    ("option_string", add('options: {fit: {lr: "0.1"}}\n'), ["options.fit.lr: expected a number, not a string (got '0.1')"]),
    (
        "option_decimal",
        add("options: {fit: {iterations: 2.0}}\n"),
        ["options.fit.iterations: expected an integer, not a decimal number (got 2.0)"],
    ),
    (
        "block_option_bool",
        replace("    episodes: 4\n", "    episodes: 4\n    options: {layout_seed: false}\n"),
        ["blocks[0].options.layout_seed: expected an integer, not a boolean (got False)"],
    ),
    (
        "user_option_bool",
        add("simulated_user: {name: bayes, options: {theta: true}}\n"),
        ["simulated_user.options.theta: expected a number, not a boolean (got True)"],
    ),
    # 11. the top level
    ("empty", "", ["(top level): the file is empty; expected a mapping of protocol keys"]),
    ("only_comments", "# nothing here\n", ["(top level): the file is empty"]),
    ("a_list", "- name: t\n", ["(top level): expected a mapping of protocol keys, got list"]),
    ("a_scalar", "hello\n", ["(top level): expected a mapping of protocol keys, got str"]),
    # YAML values PyYAML's resolver takes for a date or number but cannot build (ValueError inside PyYAML)
    ("bad_date", add("description: 2020-02-30\n"), [":9:14: malformed YAML: cannot read '2020-02-30' as timestamp"]),
    ("bad_float_tag", add("description: !!float abc\n"), [":9:14: malformed YAML: cannot read 'abc' as float"]),
    ("unknown_tag", add("description: !!python/object:os.system x\n"), [":9:14: malformed YAML:", "could not determine a constructor"]),
    ("malformed", replace("episodes: 4", "episodes: [4"), ["malformed YAML"]),
]


def _assert_one_line_errors(exc: ProtocolError, path: Path, wanted: list[str]) -> None:
    assert exc.errors, "a refusal lists at least one problem"
    for line in exc.errors:
        assert "\n" not in line and "Traceback" not in line, line
        assert line.startswith(str(path)), f"the line does not name the file: {line}"
        assert len(line) < 400, line
    assert any(all(w in line for w in wanted) for line in exc.errors), exc.errors


@pytest.mark.parametrize("name, content, wanted", CASES, ids=[c[0] for c in CASES])
def test_each_bad_file_is_refused_with_one_line_naming_file_and_key(tmp_path, name, content, wanted):
    path = tmp_path / f"{name}.yaml"
    if isinstance(content, str):
        path.write_text(content, encoding="utf-8")
    else:
        path.write_bytes(content)
    with pytest.raises(ProtocolError) as info:
        load_protocol(path)
    _assert_one_line_errors(info.value, path, wanted)


# 1. files that cannot be read at all
def test_missing_file(tmp_path):
    path = tmp_path / "missing.yaml"
    with pytest.raises(ProtocolError) as info:
        load_protocol(path)
    _assert_one_line_errors(info.value, path, ["no such protocol file"])


def test_directory(tmp_path):
    path = tmp_path / "folder.yaml"
    path.mkdir()
    with pytest.raises(ProtocolError) as info:
        load_protocol(path)
    _assert_one_line_errors(info.value, path, ["cannot read protocol file (Is a directory)"])


def test_not_a_regular_file(tmp_path):
    path = tmp_path / "fifo.yaml"
    os.mkfifo(path)  # opening it would wait for a writer forever
    with pytest.raises(ProtocolError) as info:
        load_protocol(path)
    _assert_one_line_errors(info.value, path, ["cannot read protocol file (not a regular file)"])


def test_permission_denied(tmp_path, monkeypatch):
    path = tmp_path / "secret.yaml"
    path.write_text(GOOD)
    path.chmod(0)
    if os.geteuid() == 0:  # root reads it anyway: make open() refuse as it would for a user

        def refuse(*args, **kwargs):
            raise PermissionError(13, "Permission denied", str(path))

        monkeypatch.setattr(protocol_mod, "open", refuse, raising=False)
    with pytest.raises(ProtocolError) as info:
        load_protocol(path)
    _assert_one_line_errors(info.value, path, ["cannot read protocol file (Permission denied)"])


def test_a_file_too_large_is_refused_without_parsing_it(tmp_path):
    path = tmp_path / "big.yaml"
    path.write_text(GOOD + "description: " + "x" * protocol_mod.MAX_FILE_BYTES + "\n")
    with pytest.raises(ProtocolError) as info:
        load_protocol(path)
    _assert_one_line_errors(info.value, path, [f"larger than {protocol_mod.MAX_FILE_BYTES} bytes"])


# the same checks through the other entry points
def test_protocol_data_is_the_one_parser(tmp_path):
    for text in (BOMB, add("name: u\n"), "options: " + "[" * 5000 + "]" * 5000):
        with pytest.raises(ProtocolError) as info:
            protocol_data(text, "sim.yaml")
        assert all(line.startswith("sim.yaml") for line in info.value.errors)
    with pytest.raises(ProtocolError) as info:
        protocol_data(b"\xff\xfe", "sim.yaml")
    assert info.value.errors == ["sim.yaml: not UTF-8 text (byte 0xff at offset 0); expected a YAML file saved as UTF-8"]
    with pytest.raises(ProtocolError) as info:
        validate_protocol(["not", "a", "mapping"], "sim.yaml")
    assert "expected a mapping" in info.value.errors[0]


def test_deep_data_given_directly_to_validate_is_refused_not_a_recursion_error():
    nested: list = []
    for _ in range(20_000):
        nested = [nested]
    data = protocol_data(GOOD, "p.yaml")
    data["options"] = {"deep": nested}
    with pytest.raises(ProtocolError) as info:
        validate_protocol(data, "p.yaml")
    assert all(line.startswith("p.yaml") and "\n" not in line for line in info.value.errors)


# positive controls
def test_shipped_protocols_still_load():
    shipped = sorted((ROOT / "protocols").glob("*.yaml"))
    assert len(shipped) >= 8
    for path in shipped:
        load_protocol(path)


def test_anchors_aliases_and_merge_keys_still_work(tmp_path):
    path = tmp_path / "anchors.yaml"
    path.write_text("""\
name: t
domain: gridnav
instructions: go
seed: 9223372036854775807
options: {dyn_smoothing: 0.2, fit: &fit {lr: 0.05, iterations: 10}}
blocks:
  - &block
    name: a
    conditions: [unassisted, ase]
    ordering: counterbalanced
    episodes: 4
    questionnaire: &items
      items: [one, two]
  - <<: *block
    name: b
    options: {fit: {<<: *fit, iterations: 20}}
    questionnaire: *items
participants: [P01, p.02, X-3_y]
""")
    p = load_protocol(path)
    assert p.seed == 2**63 - 1
    assert [(b.name, b.episodes, b.ordering) for b in p.blocks] == [("a", 4, "counterbalanced"), ("b", 4, "counterbalanced")]
    assert p.blocks[1].options == {"fit": {"lr": 0.05, "iterations": 20}}
    assert p.blocks[0].questionnaire.items == p.blocks[1].questionnaire.items == ["one", "two"]
    assert p.participants == ["P01", "p.02", "X-3_y"]


def test_an_alias_used_many_times_within_the_bound_is_fine():
    text = add("options:\n  l0: &l0 [x, x, x, x, x, x, x, x, x]\n  l1: &l1 [" + ", ".join(["*l0"] * 9) + "]\n")
    assert protocol_data(text, "p.yaml")["options"]["l1"][8] == ["x"] * 9  # 91 values expanded


def test_participant_ids_and_allows():
    assert isinstance(PID_PATTERN.pattern, str)
    for ok in ("P01", "a", "x" * 64, "A.b-c_d", "0"):
        assert valid_pid(ok), ok
    for bad in ("", "P01\n", "\nP01", " P01", "-P01", ".P01", "x" * 65, "P 01", "P/01", "Pé", None, 7):
        assert not valid_pid(bad), bad
    open_study = parse_protocol(GOOD, "p.yaml")
    assert open_study.participants is None and open_study.allows("anyone") and not open_study.allows("P01\n")
    listed = parse_protocol(add("participants: [P01, P02]\n"), "p.yaml")
    assert listed.allows("P01") and listed.allows("P02") and not listed.allows("P03") and not listed.allows("P01\n")


def test_integers_are_still_integers():
    p = parse_protocol(add("seed: 0\n"), "p.yaml")
    assert p.seed == 0 and p.blocks[0].episodes == 4 and isinstance(p.blocks[0].episodes, int)
    p = parse_protocol(add("options: {dyn_smoothing: 1, layout_seed: 3, fit: {lr: 1}}\n"), "p.yaml")
    assert p.options["layout_seed"] == 3  # an integer where a float is expected is fine


# protocol check A B C: every file reported, in order
def test_protocol_check_reports_every_file(tmp_path, capsys):
    good = tmp_path / "good.yaml"
    good.write_text(GOOD)
    files = [good]
    for name, content, _ in CASES:
        path = tmp_path / f"{name}.yaml"
        path.write_bytes(content if isinstance(content, bytes) else content.encode())
        files.append(path)
    unreadable = tmp_path / "folder.yaml"
    unreadable.mkdir()
    files += [unreadable, tmp_path / "missing.yaml", good]
    assert main(["protocol", "check", *map(str, files)]) == 1
    out, err = capsys.readouterr()
    assert "Traceback" not in out + err
    assert out.count(f"{good}: ok") == 2
    for path in files[1:-1]:
        assert any(line.startswith(str(path)) for line in err.splitlines()), f"{path} not reported"
    for line in err.splitlines():
        assert any(line.startswith(str(p)) for p in files[1:-1]), f"a line that names no file: {line}"
