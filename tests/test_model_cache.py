"""`domains.cache.load_or_build` and `source_key`: how the tests' tiny models (and any other
cached model) are kept: built once, by one process at a time, keyed by what made them; a file
cut short is built again."""

from __future__ import annotations

import json
import os
import threading
import time
from pathlib import Path

import pytest

from domains.cache import load_or_build, source_key


class Builds:
    """A stand-in model: ``build()`` counts its calls; files are JSON written atomically."""

    def __init__(self, value: dict, delay: float = 0.0):
        self.value, self.delay, self.calls = value, delay, 0

    def build(self) -> dict:
        self.calls += 1
        time.sleep(self.delay)
        return dict(self.value)

    @staticmethod
    def save(value: dict, path: Path) -> None:
        tmp = path.with_name(f"{path.name}.{os.getpid()}.{threading.get_ident()}.tmp")
        tmp.write_text(json.dumps(value))
        tmp.replace(path)

    @staticmethod
    def load(path: Path) -> dict:
        return json.loads(path.read_text())


def _get(path: Path, b: Builds) -> dict:
    return load_or_build(path, b.load, b.build, b.save)


def test_built_once_then_loaded(tmp_path):
    b = Builds({"w": 1})
    path = tmp_path / "sub" / "m.json"
    assert _get(path, b) == {"w": 1} and b.calls == 1 and path.is_file()
    assert _get(path, b) == {"w": 1} and b.calls == 1


@pytest.mark.parametrize("content", [b'{"w": ', b"", b"\x00garbage"])
def test_a_file_cut_short_or_corrupt_is_built_again(tmp_path, capsys, content):
    path = tmp_path / "m.json"
    path.write_bytes(content)
    b = Builds({"w": 2})
    assert _get(path, b) == {"w": 2} and b.calls == 1
    assert Builds.load(path) == {"w": 2}  # replaced by a whole file
    assert f"cache: {path} does not load" in capsys.readouterr().err


def test_callers_at_once_build_it_once(tmp_path):
    """The file lock: of four callers at once, one builds while the others wait, then load."""
    b = Builds({"w": 3}, delay=0.3)
    path = tmp_path / "m.json"
    got: list[dict] = []
    threads = [threading.Thread(target=lambda: got.append(_get(path, b))) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(30)
    assert got == [{"w": 3}] * 4 and b.calls == 1


def test_a_failed_build_leaves_no_file_and_the_next_call_builds(tmp_path):
    path = tmp_path / "m.json"

    def fail() -> dict:
        raise RuntimeError("interrupted")

    with pytest.raises(RuntimeError, match="interrupted"):
        load_or_build(path, Builds.load, fail, Builds.save)
    assert not path.exists()
    b = Builds({"w": 4})
    assert _get(path, b) == {"w": 4} and b.calls == 1


def test_source_key_follows_the_config_and_the_code(tmp_path):
    code = tmp_path / "pkg"
    code.mkdir()
    (code / "train.py").write_text("LR = 1e-3\n")
    (code / "notes.txt").write_text("not code")
    key = source_key({"lr": 1e-3}, "torch 2", sources=[code])
    assert key == source_key({"lr": 1e-3}, "torch 2", sources=[code])  # stable
    assert key != source_key({"lr": 2e-3}, "torch 2", sources=[code])  # the config
    assert key != source_key({"lr": 1e-3}, "torch 3", sources=[code])  # a library version
    (code / "notes.txt").write_text("changed")
    assert key == source_key({"lr": 1e-3}, "torch 2", sources=[code])  # only .py files count
    (code / "train.py").write_text("LR = 2e-3\n")
    assert key != source_key({"lr": 1e-3}, "torch 2", sources=[code])  # the code
    assert source_key(sources=[code / "train.py"]) == source_key(sources=[code])  # a file or its folder


def test_the_tiny_models_live_in_the_cache_folder_keyed_by_their_config(tmp_path, monkeypatch):
    from domains.carracing import testing as car
    from domains.mnist import testing as mnist
    from domains.mnist.networks import TrainConfig

    monkeypatch.setenv("ASE_STUDY_CACHE", str(tmp_path))
    assert car.tiny_path().parent == tmp_path / "carracing" / "tests"
    tiny0, tiny1 = mnist.cached_path("tiny-0", TrainConfig.tiny(seed=0)), mnist.cached_path("tiny-1", TrainConfig.tiny(seed=1))
    assert tiny0.parent == tmp_path / "mnist" / "tests" and tiny0.name != tiny1.name.replace("tiny-1", "tiny-0")
    assert mnist.cached_path("m", mnist.MICRO) != mnist.cached_path("m", TrainConfig.tiny())
