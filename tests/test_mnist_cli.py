"""`ase-study simulate mnist` and `ase-study train mnist` as a user runs them (tiny weights)."""

import json
from dataclasses import dataclass

import pytest

import domains.mnist.networks as mnist_networks
from domains.mnist.testing import tiny_weights
from domains.registry import get_plugin
from study_app.cli import main

PLUGIN = get_plugin("mnist")


@pytest.fixture(scope="module")
def weights(tmp_path_factory):
    return tiny_weights(tmp_path_factory.mktemp("mnist"))


def test_json_has_the_issues_keys(weights, capsys):
    assert main(["simulate", "mnist", "--episodes", "5", "--seed", "3", "--json", "--weights", weights]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["user"] == "bandwidth" and out["seed"] == 3 and out["episodes"] == 5
    assert set(out["conditions"]) == {"unassisted", "random", "ase"}
    for c in out["conditions"].values():
        assert c["n"] == 5 and len(c["accuracy"]) == 28 and all(0.0 <= a <= 1.0 for a in c["accuracy"])
        assert c["auc_1_10"] == pytest.approx(sum(c["accuracy"][:10]))
        assert c["auc_all"] == pytest.approx(sum(c["accuracy"]))
        assert "auc_1_10_se" in c and len(c["accuracy_se"]) == 28
    assert set(out["comparisons"]) == {"ase_vs_random", "ase_vs_unassisted"}
    assert set(out["comparisons"]["ase_vs_random"]) == {"diff", "se", "t", "p", "n"}


def test_table_output(weights, capsys):
    assert main(["simulate", "mnist", "--episodes", "3", "--weights", weights]) == 0
    text = capsys.readouterr().out
    assert "auc_1_10" in text and "ase_vs_random" in text and "unassisted" in text and "seed 0" in text


@pytest.mark.parametrize(
    "args",
    [
        ["--episodes", "0"],
        ["--weights", "/nonexistent/w.pt"],
        ["--data-dir", "/nonexistent"],
        ["--rounds", "-1"],
        ["--fit-iterations", "0"],
    ],
)
def test_bad_arguments_give_a_clear_error(args, capsys):
    assert main(["simulate", "mnist", *args]) == 2
    assert "error" in capsys.readouterr().err


def test_configure_applies_the_flags_to_the_simulation_protocol(weights):
    from sessions.protocol import protocol_data, shipped_protocol, validate_protocol
    from sessions.run.simulate import configure_simulation, simulation_parser, simulation_values

    def configured(argv):
        values = simulation_values(PLUGIN, simulation_parser(PLUGIN).parse_args(argv))
        return validate_protocol(configure_simulation(PLUGIN, protocol_data(path.read_text()), values))

    path = shipped_protocol(PLUGIN.simulation.protocol)
    argv = ["--episodes", "7", "--seed", "4", "--weights", weights, "--readout", "hidden"]
    q1 = configured(argv)
    assert q1.seed == 4 and q1.options["weights"] == weights and q1.options["user_model"] == "encoder"
    assert [(b.name, b.episodes, b.tasks) for b in q1.blocks] == [(c, 7, "mnist-eval") for c in ("unassisted", "random", "ase")]
    assert q1.simulated_user.name == "bandwidth"
    q4 = configured(argv + ["--user", "q4"])
    assert q4.options["user_model"] == "rnn" and q4.options["readout"] == "hidden"
    assert q4.options["fit"] == {"iterations": 6000, "lr_schedule": "cosine"}
    assert q4.simulated_user.name == "q4" and q4.blocks[0].name == "eval_0" and q4.blocks[-1].name == "final"


def test_train_caches_versioned_weights_and_reuses_them(tmp_path, monkeypatch, capsys):
    @dataclass(frozen=True)
    class Quick(mnist_networks.TrainConfig):  # the command's default config, shrunk for the test
        encoder_iterations: int = 30
        classifier_iterations: int = 20
        user_iterations: int = 30

    monkeypatch.setattr(mnist_networks, "TrainConfig", Quick)
    assert main(["train", "mnist", "--cache-dir", str(tmp_path), "--json"]) == 0
    first = json.loads(capsys.readouterr().out)
    assert first["from_cache"] is False
    files = list(tmp_path.glob("mnist-v*.pt"))
    assert [str(f) for f in files] == [first["weights"]]
    assert f"mnist-v{mnist_networks.WEIGHTS_VERSION}-" in files[0].name
    assert main(["train", "mnist", "--cache-dir", str(tmp_path), "--json"]) == 0
    second = json.loads(capsys.readouterr().out)
    assert second["from_cache"] is True and second["weights"] == first["weights"]
    assert main(["train", "mnist", "--cache-dir", str(tmp_path), "--force"]) == 0
    assert "from_cache: False" in capsys.readouterr().out


def test_prepare_trains_on_first_use_with_progress_for_the_experimenter_view(tmp_path, monkeypatch):
    @dataclass(frozen=True)
    class Quick(mnist_networks.TrainConfig):
        encoder_iterations: int = 50
        classifier_iterations: int = 25
        user_iterations: int = 25

    monkeypatch.setattr(mnist_networks, "TrainConfig", Quick)
    seen = []
    options = PLUGIN.options({"cache_dir": str(tmp_path)})
    PLUGIN.prepare(options, progress=lambda f, stage: seen.append((f, stage)))
    models = mnist_networks.networks_of(options)
    assert not models.from_cache and models.path.is_file()
    fractions = [f for f, _ in seen]
    assert fractions == sorted(fractions) and fractions[-1] == 1.0 and len(fractions) >= 4
    assert {"encoder", "classifier", "q4 user"} <= {stage for _, stage in seen}
    seen.clear()
    PLUGIN.prepare(options, progress=lambda f, stage: seen.append((f, stage)))  # loaded once per process
    assert seen == [(1.0, "loaded")] and mnist_networks.networks_of(options) is models
    del mnist_networks._loaded[mnist_networks.networks_key(None, str(tmp_path), None)]  # as in a new process: from the cache
    PLUGIN.prepare(options, progress=lambda f, stage: seen.append((f, stage)))
    assert seen[-1] == (1.0, "loaded from cache") and mnist_networks.networks_of(options).from_cache


def test_help_lists_train_and_simulate_for_mnist(capsys):
    with pytest.raises(SystemExit):
        main(["train", "--help"])
    assert "mnist" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        main(["simulate", "mnist", "--help"])
    text = capsys.readouterr().out
    assert "--initial-episodes" in text and "--readout" in text and "--weights" in text
