"""`ase-study simulate mnist` and `ase-study train mnist` as a user runs them (tiny weights)."""

import json
from dataclasses import dataclass

import pytest

import domains.mnist.models as mnist_models
from domains.mnist.testing import tiny_models
from study_app.cli import main


@pytest.fixture(scope="module")
def weights(tmp_path_factory):
    path = tmp_path_factory.mktemp("mnist") / "tiny.pt"
    mnist_models.save(tiny_models(), path)
    return str(path)


def test_json_has_the_issues_keys(weights, capsys):
    assert main(["simulate", "mnist", "--episodes", "5", "--seed", "3", "--json", "--weights", weights]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out["conditions"]) == {"unassisted", "random", "ase"}
    for c in out["conditions"].values():
        assert len(c["accuracy"]) == 28 and all(0.0 <= a <= 1.0 for a in c["accuracy"])
        assert c["auc_1_10"] == pytest.approx(sum(c["accuracy"][:10]))
        assert "auc_1_10_se" in c and len(c["accuracy_se"]) == 28


def test_q4_json_adds_naive_ase_and_a_learning_curve(weights, capsys):
    args = ["simulate", "mnist", "--user", "q4", "--episodes", "4", "--seed", "1", "--json", "--weights", weights,
            "--initial-episodes", "10", "--rounds", "1", "--round-episodes", "10", "--fit-iterations", "5"]
    assert main(args) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out["conditions"]) == {"unassisted", "random", "naive_ase", "ase"}
    assert [n for n, _ in out["learning_curve"]] == [0, 20, 30]
    assert all(isinstance(auc, float) for _, auc in out["learning_curve"])


def test_table_output(weights, capsys):
    assert main(["simulate", "mnist", "--episodes", "3", "--weights", weights]) == 0
    text = capsys.readouterr().out
    assert "area 1-10" in text and "ase_vs_random" in text and "unassisted" in text


@pytest.mark.parametrize("args", [["--episodes", "0"], ["--weights", "/nonexistent/w.pt"], ["--data-dir", "/nonexistent"]])
def test_bad_arguments_give_a_clear_error(args, capsys):
    assert main(["simulate", "mnist", *args]) == 2
    assert "error" in capsys.readouterr().err


def test_train_caches_versioned_weights_and_reuses_them(tmp_path, monkeypatch, capsys):
    @dataclass(frozen=True)
    class Quick(mnist_models.TrainConfig):  # the command's default config, shrunk for the test
        encoder_iterations: int = 30
        classifier_iterations: int = 20
        user_iterations: int = 30

    monkeypatch.setattr(mnist_models, "TrainConfig", Quick)
    assert main(["train", "mnist", "--cache-dir", str(tmp_path), "--json"]) == 0
    first = json.loads(capsys.readouterr().out)
    assert first["from_cache"] is False
    files = list(tmp_path.glob("mnist-v*.pt"))
    assert [str(f) for f in files] == [first["weights"]]
    assert f"mnist-v{mnist_models.WEIGHTS_VERSION}-" in files[0].name
    assert main(["train", "mnist", "--cache-dir", str(tmp_path), "--json"]) == 0
    second = json.loads(capsys.readouterr().out)
    assert second["from_cache"] is True and second["weights"] == first["weights"]
    assert main(["train", "mnist", "--cache-dir", str(tmp_path), "--force"]) == 0
    assert "from_cache: False" in capsys.readouterr().out


def test_first_use_trains_with_progress_for_the_experimenter_view(tmp_path, monkeypatch):
    from domains.mnist import DOMAIN

    @dataclass(frozen=True)
    class Quick(mnist_models.TrainConfig):
        encoder_iterations: int = 50
        classifier_iterations: int = 25
        user_iterations: int = 25

    monkeypatch.setattr(mnist_models, "TrainConfig", Quick)
    seen = []
    models = DOMAIN.extras["ensure_models"](cache_dir=str(tmp_path), progress=lambda f, stage: seen.append((f, stage)))
    assert not models.from_cache and models.path.is_file()
    fractions = [f for f, _ in seen]
    assert fractions == sorted(fractions) and fractions[-1] == 1.0 and len(fractions) >= 4
    assert {"encoder", "classifier", "q4 user"} <= {stage for _, stage in seen}
    seen.clear()
    again = DOMAIN.extras["ensure_models"](cache_dir=str(tmp_path), progress=lambda f, stage: seen.append((f, stage)))
    assert again.from_cache and seen == [(1.0, "loaded from cache")]


def test_help_lists_train_for_mnist(capsys):
    with pytest.raises(SystemExit):
        main(["train", "--help"])
    assert "mnist" in capsys.readouterr().out
