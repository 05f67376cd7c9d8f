"""The documentation's generated references (docs/gen_pages.py) cover the code they are
generated from: every protocol key, every domain's options, every command and flag."""

from __future__ import annotations

import importlib.util
import io
from pathlib import Path

import pytest
from cli_help import walk
from pydantic import BaseModel

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def gen():
    spec = importlib.util.spec_from_file_location("gen_pages_under_test", ROOT / "docs" / "gen_pages.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)  # not "<run_path>": defines the generators, writes nothing
    return module


def _models(root: type[BaseModel]) -> set[type[BaseModel]]:
    """``root`` and every pydantic model its fields reach, however nested in the annotation."""
    import typing

    seen, queue = set(), [root]
    while queue:
        model = queue.pop()
        if model in seen:
            continue
        seen.add(model)
        for field in model.model_fields.values():
            stack = [field.annotation]
            while stack:
                a = stack.pop()
                if isinstance(a, type) and issubclass(a, BaseModel):
                    queue.append(a)
                stack += list(typing.get_args(a))
    return seen


def test_protocol_reference_lists_every_key_of_every_model(gen):
    from domains.registry import available_domains, get_plugin
    from sessions.protocol import Protocol

    text = gen.protocol_reference()
    roots = [Protocol] + [get_plugin(name).Options for name in available_domains()]
    for root in roots:
        for model in _models(root):
            assert f"{{ #{gen._anchor(model)} }}" in text, f"no section for {model.__module__}.{model.__name__}"
            for name, field in model.model_fields.items():
                assert f"| `{field.alias or name}` |" in text, f"{model.__name__}.{name} missing"
    for name in available_domains():
        for user in get_plugin(name).simulated_users():
            assert f"**`{user}`**" in text


def test_protocol_reference_shows_defaults_as_yaml_and_constraints(gen):
    text = gen.protocol_reference()
    assert "| `practice` | bool | `false` | strict |" in text
    assert "| `episodes` | int | **required** | strict, > 0, ≤ 10000 |" in text


def test_cli_reference_lists_every_command_and_flag(gen):
    from study_app.cli import build_parser

    text = gen.cli_reference()
    for path, parser in walk(build_parser(), ("ase-study",)):
        assert f"`{' '.join(path)}`" in text, f"{' '.join(path)} missing"
        for line in (parser.epilog or "").splitlines()[1:]:  # the examples of --help
            assert f"\n{line}\n" in text, f"{' '.join(path)}: example {line.strip()!r} missing"
        for action in parser._actions:
            for flag in action.option_strings:
                if flag not in ("-h", "--help"):
                    assert f"`{flag}`" in text, f"{' '.join(path)} {flag} missing"


def test_every_section_anchor_is_unique(gen):
    import re

    anchors = re.findall(r"\{ #([a-z0-9_-]+) \}", gen.protocol_reference())
    assert len(anchors) == len(set(anchors)), sorted(a for a in anchors if anchors.count(a) > 1)


def test_a_missing_screenshot_is_a_png_naming_its_test(gen):
    from PIL import Image

    data = gen.placeholder("tests/browser/test_participant_layout.py")
    assert Image.open(io.BytesIO(data)).format == "PNG"
    tests = set(gen.SCREENSHOTS.values())
    assert all((ROOT / t).is_file() for t in tests), tests


def test_the_architecture_page_is_the_repository_file_with_site_links(gen):
    page = gen.architecture_page()
    assert page.startswith("# Architecture") and "tests/test_import_graph.py" in page
    assert "[Benchmarks](benchmarks.md)" in page  # docs/benchmarks.md from the root, a page of the site
    assert "](docs/" not in page
    for room in ("sessions/protocol/", "sessions/store/", "sessions/analysis/", "sessions/run/"):
        assert f"`{room}`" in page  # each room of sessions is described
