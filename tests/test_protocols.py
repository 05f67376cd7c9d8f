"""Protocol files: the shipped studies validate; broken files get messages naming file and key."""

from pathlib import Path

import pytest

from sessions.protocol import ProtocolError, load_protocol, parse_protocol
from study_app.cli import main

ROOT = Path(__file__).resolve().parent.parent
SHIPPED = sorted((ROOT / "protocols").glob("*.yaml"))

GOOD = """
name: t
domain: gridnav
instructions: go
blocks:
  - name: a
    conditions: [unassisted, ase]
    ordering: counterbalanced
    episodes: 4
"""


def test_the_four_studies_ship_and_validate():
    studies = {p.stem for p in SHIPPED}
    assert {"gridnav", "mnist", "lander", "carracing", "mnist_q4"} <= studies
    assert {"gridnav_sim", "lander_sim", "mnist_sim"} <= studies  # what `ase-study simulate <domain>` runs
    for path in SHIPPED:
        load_protocol(path)


def test_shipped_numbers_match_the_paper():
    g = load_protocol(ROOT / "protocols/gridnav.yaml")
    assert [(b.name, b.episodes, b.ordering) for b in g.blocks] == [
        ("practice", 3, "fixed"),
        ("baseline", 10, "counterbalanced"),
        ("assisted", 5, "fixed"),
    ]
    assert g.blocks[2].retrain.pool == "study" and g.blocks[2].retrain.data_blocks == ["baseline"]
    assert len(g.blocks[1].questionnaire.items) == 4
    m = load_protocol(ROOT / "protocols/mnist.yaml")
    assert m.blocks[0].episodes == 25 and m.blocks[0].ordering == "interleaved" and len(m.blocks[0].conditions) == 3
    lander = load_protocol(ROOT / "protocols/lander.yaml")
    assert [b.episodes for b in lander.blocks] == [5, 10, 5, 10] and lander.blocks[2].retrain.after_each_episode
    car = load_protocol(ROOT / "protocols/carracing.yaml")
    assert [b.episodes for b in car.blocks] == [2, 6] and car.blocks[0].options == {"delay": 0}


def errors_of(text: str, name="bad.yaml") -> list[str]:
    with pytest.raises(ProtocolError) as info:
        parse_protocol(text, name)
    return info.value.errors


@pytest.mark.parametrize(
    "change, expected",
    [
        (("domain: gridnav", "domain: chess"), ["bad.yaml: domain: unknown domain 'chess'"]),
        (("[unassisted, ase]", "[unassisted, telepathy]"), ["bad.yaml: blocks[0].conditions[1]: unknown condition 'telepathy'"]),
        (("episodes: 4", "episodes: -2"), ["bad.yaml: blocks[0].episodes: Input should be greater than 0 (got -2)"]),
        (("    episodes: 4\n", ""), ["bad.yaml: blocks[0].episodes: Field required"]),
        (("episodes: 4", "episodes: 3"), ["multiple of the number of conditions"]),
        (
            ("    episodes: 4\n", "    episodes: 4\n    questionnaire:\n      items: []\n"),
            ["bad.yaml: blocks[0].questionnaire.items: List should have at least 1 item"],
        ),
        (
            ("    episodes: 4\n", "    episodes: 4\n    retrain: {data_blocks: [later]}\n"),
            ["blocks[0].retrain.data_blocks[0]: 'later' is not an earlier block"],
        ),
        (("instructions: go", "instructions: go\ncolour: red"), ["bad.yaml: colour: Extra inputs are not permitted"]),
    ],
)
def test_each_error_names_file_key_and_expectation(change, expected):
    old, new = change
    assert old in GOOD
    errors = errors_of(GOOD.replace(old, new))
    for want in expected:
        assert any(want in e for e in errors), errors


def test_retraining_a_domain_without_a_user_model_is_refused(monkeypatch):
    from domains.gridnav.plugin import GridNavPlugin

    monkeypatch.setattr(GridNavPlugin, "user_model", None)
    text = GOOD.replace(
        "    episodes: 4\n", "    episodes: 4\n  - name: b\n    conditions: [ase]\n    episodes: 2\n    retrain: {data_blocks: [a]}\n"
    )
    errors = errors_of(text)
    assert any("blocks[1].retrain: domain 'gridnav' has no user model to retrain" in e for e in errors), errors


@pytest.mark.parametrize(
    "options, where",
    [
        ("{warp_speed: 9}", "options.warp_speed: unknown option (got 9)"),
        ("{dyn_smoothing: banana}", "options.dyn_smoothing"),
        ("{fit: {lr: -1}}", "options.fit.lr"),
    ],
)
def test_domain_options_are_checked_with_their_key_path(options, where):
    errors = errors_of(GOOD.replace("instructions: go\n", f"instructions: go\noptions: {options}\n"))
    assert any(where in e for e in errors), errors


def test_block_options_and_simulated_users_are_checked():
    text = GOOD.replace("    episodes: 4\n", "    episodes: 4\n    options: {layout_seed: -1}\n", 1)
    text = text.replace("instructions: go\n", "instructions: go\nsimulated_user: {name: bayes, options: {theta: 2}}\n")
    errors = errors_of(text)
    assert any("blocks[0].options.layout_seed" in e for e in errors), errors
    assert any("simulated_user.options.theta" in e for e in errors), errors
    errors = errors_of(GOOD.replace("instructions: go\n", "instructions: go\nsimulated_user: {name: nobody}\n"))
    assert any("simulated_user.name: unknown simulated user 'nobody'" in e for e in errors), errors


def test_malformed_yaml_names_the_line():
    errors = errors_of(GOOD.replace("    episodes: 4", "    episodes: [4"))
    assert len(errors) == 1 and errors[0].startswith("bad.yaml:") and "malformed YAML" in errors[0]
    line = int(errors[0].split(":")[1])
    assert 8 <= line <= 10


def test_not_a_mapping():
    assert "expected a mapping" in errors_of("- just\n- a list\n")[0]


def test_a_domain_that_does_not_load_is_refused_with_its_problem(tmp_path, capsys, monkeypatch):
    """A declared domain whose plugin fails to load (tests/test_domain_discovery.py makes real
    ones): every command that needs it says why in one line."""
    from domains import registry

    monkeypatch.setitem(registry._problems, "carracing", "domain 'carracing' (x:PLUGIN) failed to load: ImportError: no")
    path = ROOT / "protocols/carracing.yaml"
    assert main(["protocol", "check", str(path)]) == 1
    assert "domain: domain 'carracing' (x:PLUGIN) failed to load: ImportError: no" in capsys.readouterr().err
    assert main(["simulate-study", str(path), "--participants", "1", "--db", str(tmp_path / "x.sqlite")]) == 2
    assert "failed to load: ImportError: no" in capsys.readouterr().err
    assert main(["serve", str(path), "--db", str(tmp_path / "x.sqlite"), "--port", "0"]) == 2
    assert "failed to load: ImportError: no" in capsys.readouterr().err
    assert not (tmp_path / "x.sqlite").exists()


def test_check_command_exit_codes(tmp_path, capsys):
    bad = tmp_path / "broken.yaml"
    bad.write_text(GOOD.replace("episodes: 4", "episodes: zero"))
    assert main(["protocol", "check", str(bad)]) == 1
    err = capsys.readouterr().err
    assert str(bad) in err and "blocks[0].episodes" in err
    assert main(["protocol", "check", *map(str, SHIPPED)]) == 0
    assert main(["protocol", "check", str(tmp_path / "missing.yaml")]) == 1
    assert "no such protocol file" in capsys.readouterr().err


def test_plan_prints_every_participant(capsys):
    assert main(["protocol", "plan", str(ROOT / "protocols/gridnav.yaml"), "--participants", "12"]) == 0
    out = capsys.readouterr().out
    assert all(f"participant {k}:" in out for k in range(12))
