"""The networks of the MNIST domain, their training, and the versioned weight cache.

- The assistant's state encoder f (paper section 4.1.1): LSTM(32) over row observations in
  random order, then a 3-layer ReLU MLP (32 units) reconstructing all 784 pixels, trained
  with a class-balanced squared error at every step.
- The bandwidth-limited user's classifier: a small MLP from f's latent state to the label
  (the paper's user "is" the assistant's encoder, one row per step; its labels have to come
  from somewhere, so from a classifier on that latent).
- The Q4 user: a separate LSTM(32) with a linear 10-way head trained on the label at every
  step, so its state is not f's.

All three train on the CPU in well under a few minutes (`ase-study train mnist`), with a
progress bar and an optional callback for the experimenter view, and are cached under
the user cache folder (`domains.cache`, ``mnist/``) keyed by weights version, data fingerprint and training config.
"""

from __future__ import annotations

import hashlib
import json
import os
import threading
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np
import torch
from torch import nn

from assistant.latent import NumpyLSTM
from assistant.progress import progress_bar
from assistant.torch_threads import torch_threads
from domains.cache import cache_dir as cache_dir_of
from domains.mnist.data import N_CLASSES, OBS_DIM, SIDE, Digits, all_rows, batch_rollouts, load_digits

WEIGHTS_VERSION = 1

Progress = Callable[[float, str], None]  # (fraction done, what is running)


@dataclass(frozen=True)
class TrainConfig:
    hidden: int = 32
    decoder_hidden: int = 32
    classifier_hidden: int = 64
    encoder_iterations: int = 2500
    classifier_iterations: int = 1000
    user_iterations: int = 2500
    batch_size: int = 32
    lr: float = 1e-2
    seed: int = 0

    def key(self) -> str:
        return hashlib.sha256(json.dumps(asdict(self), sort_keys=True).encode()).hexdigest()[:10]

    @classmethod
    def tiny(cls, **kw) -> TrainConfig:
        """Small budgets for tests: enough to show the effects, a few seconds to train."""
        return replace(cls(encoder_iterations=800, classifier_iterations=300, user_iterations=400), **kw)


class RowEncoder(nn.Module):
    """f: LSTM over row observations; the decoder reconstructs the whole image from its state."""

    def __init__(self, hidden: int = 32, decoder_hidden: int = 32):
        super().__init__()
        self.rnn = nn.LSTM(OBS_DIM, hidden, batch_first=True)
        self.decoder = nn.Sequential(
            nn.Linear(hidden, decoder_hidden),
            nn.ReLU(),
            nn.Linear(decoder_hidden, decoder_hidden),
            nn.ReLU(),
            nn.Linear(decoder_hidden, SIDE * SIDE),
        )

    def forward(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(hidden states [B, T, H], reconstruction logits [B, T, 784])."""
        h, _ = self.rnn(obs)
        return h, self.decoder(h)


class LatentClassifier(nn.Module):
    """The bandwidth-limited user's labeller on f's latent state."""

    def __init__(self, hidden: int = 32, width: int = 64):
        super().__init__()
        self.net = nn.Sequential(nn.Linear(hidden, width), nn.ReLU(), nn.Linear(width, N_CLASSES))

    def forward(self, h: torch.Tensor) -> torch.Tensor:
        return self.net(h)


class LSTMClassifier(nn.Module):
    """The Q4 simulated user: LSTM(32), then a linear 10-way classifier at every step."""

    def __init__(self, hidden: int = 32):
        super().__init__()
        self.rnn = nn.LSTM(OBS_DIM, hidden, batch_first=True)
        self.head = nn.Linear(hidden, N_CLASSES)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        h, _ = self.rnn(obs)
        return self.head(h)


class NumpyMLP:
    """Inference copy of an ``nn.Sequential`` of Linear/ReLU layers (or one Linear)."""

    def __init__(self, module: nn.Module):
        layers = list(module) if isinstance(module, nn.Sequential) else [module]
        self.layers = []
        for layer in layers:
            if isinstance(layer, nn.Linear):
                self.layers.append(("linear", layer.weight.detach().double().numpy().T.copy(), layer.bias.detach().double().numpy().copy()))
            elif isinstance(layer, nn.ReLU):
                self.layers.append(("relu", None, None))
            else:
                raise TypeError(f"NumpyMLP cannot copy {type(layer).__name__}")

    def __call__(self, x: np.ndarray) -> np.ndarray:
        for kind, w, b in self.layers:
            x = x @ w + b if kind == "linear" else np.maximum(x, 0.0)
        return x


@dataclass
class MNISTModels:
    """The trained networks, in torch (for training and fitting) and numpy (for the step loop)."""

    encoder: RowEncoder
    classifier: LatentClassifier
    q4_user: LSTMClassifier
    config: TrainConfig
    metrics: dict
    path: Path | None = None
    from_cache: bool = False

    def __post_init__(self):
        for m in (self.encoder, self.classifier, self.q4_user):
            m.eval()
        self.np_encoder = NumpyLSTM(self.encoder.rnn, space="encoder")
        self.np_classifier = NumpyMLP(self.classifier.net)
        self.np_q4 = NumpyLSTM(self.q4_user.rnn)
        self.np_q4_head = NumpyMLP(self.q4_user.head)

    def state_dict(self) -> dict:
        return {
            "version": WEIGHTS_VERSION,
            "config": asdict(self.config),
            "metrics": self.metrics,
            "encoder": self.encoder.state_dict(),
            "classifier": self.classifier.state_dict(),
            "q4_user": self.q4_user.state_dict(),
        }

    @classmethod
    def from_state_dict(cls, sd: dict, path: Path | None = None) -> MNISTModels:
        config = TrainConfig(**sd["config"])
        enc, clf, user = _fresh(config)
        enc.load_state_dict(sd["encoder"])
        clf.load_state_dict(sd["classifier"])
        user.load_state_dict(sd["q4_user"])
        return cls(enc, clf, user, config, dict(sd["metrics"]), path)


def _fresh(config: TrainConfig) -> tuple[RowEncoder, LatentClassifier, LSTMClassifier]:
    torch.manual_seed(config.seed)
    enc = RowEncoder(config.hidden, config.decoder_hidden)
    clf = LatentClassifier(config.hidden, config.classifier_hidden)
    torch.manual_seed(config.seed + 1000)
    user = LSTMClassifier(config.hidden)
    return enc, clf, user


def _batches(images: np.ndarray, labels: np.ndarray, n: int, batch: int, rng: np.random.Generator):
    for _ in range(n):
        idx = rng.integers(0, len(images), size=batch)
        obs, _ = batch_rollouts(images[idx], rng)
        yield torch.from_numpy(obs), torch.from_numpy(images[idx].reshape(batch, -1).astype(np.float32)), torch.from_numpy(labels[idx])


def _accuracy_by_step(logits: torch.Tensor, labels: torch.Tensor) -> np.ndarray:
    return (logits.argmax(-1) == labels[:, None]).float().mean(0).numpy()


def train_models(
    digits: Digits | None = None,
    config: TrainConfig | None = None,
    *,
    progress: Progress | None = None,
    show_bar: bool | None = None,
) -> MNISTModels:
    """Train f, the latent classifier and the Q4 user; return them with test metrics.

    ``show_bar``: False hides the bar (`assistant.progress.progress_bar`). ``progress``: called with the
    fraction done, for a progress bar in the experimenter view.
    """
    with torch_threads(1):  # tiny networks: a thread pool on a shared CPU mostly waits (~10x slower)
        return _train_models(digits or load_digits(), config or TrainConfig(), progress, show_bar)


def _train_models(digits: Digits, config: TrainConfig, progress: Progress | None, show_bar: bool | None) -> MNISTModels:
    xtr, ytr = digits.train_images, digits.train_labels
    enc, clf, user = _fresh(config)
    rng = np.random.default_rng(config.seed)
    ink = float(xtr.mean())
    w_ink, w_bg = 0.5 / ink, 0.5 / (1.0 - ink)
    total = config.encoder_iterations + config.classifier_iterations + config.user_iterations
    bar = progress_bar(total=total, desc="train mnist", show=show_bar, leave=False)
    done = 0
    t0 = time.perf_counter()

    def tick(stage: str, loss: float) -> None:
        nonlocal done
        done += 1
        bar.update(1)
        if done % 50 == 0:
            bar.set_postfix(stage=stage, loss=f"{loss:.3f}")
        if progress and (done % 25 == 0 or done == total):
            progress(done / total, stage)

    timings = {}
    # 1. the assistant's encoder f
    s0 = time.perf_counter()
    opt = torch.optim.Adam(enc.parameters(), lr=config.lr)
    for obs, target, _ in _batches(xtr, ytr, config.encoder_iterations, config.batch_size, rng):
        _, logits = enc(obs)
        pred = torch.sigmoid(logits)
        tgt = target[:, None, :]
        weight = torch.where(tgt > 0.5, w_ink, w_bg)
        loss = (weight * (pred - tgt) ** 2).mean()
        opt.zero_grad()
        loss.backward()
        nn.utils.clip_grad_norm_(enc.parameters(), 1.0)
        opt.step()
        tick("encoder", float(loss.detach()))
    timings["encoder_s"] = time.perf_counter() - s0
    enc.eval()
    for p in enc.parameters():
        p.requires_grad_(False)

    # 2. the bandwidth-limited user's classifier on f's (frozen) latent state
    s0 = time.perf_counter()
    opt = torch.optim.Adam(clf.parameters(), lr=config.lr)
    ce = nn.CrossEntropyLoss()
    for obs, _, y in _batches(xtr, ytr, config.classifier_iterations, config.batch_size, rng):
        with torch.no_grad():
            h, _ = enc(obs)
        logits = clf(h)
        loss = ce(logits.reshape(-1, N_CLASSES), y.repeat_interleave(h.shape[1]))
        opt.zero_grad()
        loss.backward()
        opt.step()
        tick("classifier", float(loss.detach()))
    timings["classifier_s"] = time.perf_counter() - s0

    # 3. the Q4 user: its own LSTM classifier
    s0 = time.perf_counter()
    opt = torch.optim.Adam(user.parameters(), lr=config.lr)
    urng = np.random.default_rng(config.seed + 1)
    for obs, _, y in _batches(xtr, ytr, config.user_iterations, config.batch_size, urng):
        logits = user(obs)
        loss = ce(logits.reshape(-1, N_CLASSES), y.repeat_interleave(obs.shape[1]))
        opt.zero_grad()
        loss.backward()
        nn.utils.clip_grad_norm_(user.parameters(), 1.0)
        opt.step()
        tick("q4 user", float(loss.detach()))
    timings["q4_user_s"] = time.perf_counter() - s0
    bar.close()
    for p in enc.parameters():
        p.requires_grad_(True)
    metrics = evaluate_models(enc, clf, user, digits, seed=config.seed)
    metrics.update({k: round(v, 3) for k, v in timings.items()})
    metrics["train_s"] = round(time.perf_counter() - t0, 3)
    return MNISTModels(enc, clf, user, config, metrics)


@torch.no_grad()
def evaluate_models(enc: RowEncoder, clf: LatentClassifier, user: LSTMClassifier, digits: Digits, seed: int = 0) -> dict:
    """Test-split accuracy by number of rows seen (random order) and after all rows top to bottom."""
    enc.eval()
    clf.eval()
    user.eval()
    x, y = digits.test_images, digits.test_labels
    obs, _ = batch_rollouts(x, np.random.default_rng(seed + 7))
    obs_t, y_t = torch.from_numpy(obs), torch.from_numpy(y)
    h, _ = enc(obs_t)
    bw = _accuracy_by_step(clf(h), y_t)
    q4 = _accuracy_by_step(user(obs_t), y_t)
    full = torch.from_numpy(np.stack([all_rows(im) for im in x]))
    hf, rec = enc(full)
    rec_err = float(
        ((torch.sigmoid(rec[:, -1]) > 0.5).float() != torch.from_numpy(x.reshape(len(x), -1).astype(np.float32))).float().mean()
    )
    return {
        "bandwidth_user_accuracy_random_order": [round(float(a), 4) for a in bw],
        "q4_user_accuracy_random_order": [round(float(a), 4) for a in q4],
        "bandwidth_user_accuracy_full": float((clf(hf[:, -1]).argmax(-1) == y_t).float().mean()),
        "q4_user_accuracy_full": float((user(full)[:, -1].argmax(-1) == y_t).float().mean()),
        "reconstruction_pixel_error_full": rec_err,
        "test_images": int(len(x)),
    }


def cache_path(digits: Digits, config: TrainConfig, cache_dir: Path | str | None = None) -> Path:
    d = Path(cache_dir).expanduser() if cache_dir is not None else cache_dir_of("mnist")
    return d / f"mnist-v{WEIGHTS_VERSION}-{digits.fingerprint}-{config.key()}.pt"


def load_cached(digits: Digits, config: TrainConfig, cache_dir: Path | str | None = None) -> MNISTModels | None:
    path = cache_path(digits, config, cache_dir)
    if not path.is_file():
        return None
    sd = torch.load(path, map_location="cpu", weights_only=True)
    if sd.get("version") != WEIGHTS_VERSION:
        return None
    models = MNISTModels.from_state_dict(sd, path)
    models.from_cache = True
    return models


def load_weights(path: Path | str) -> MNISTModels:
    """Models from one weights file (any config), e.g. a version kept with a study's data."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no weights file {path}")
    sd = torch.load(path, map_location="cpu", weights_only=True)
    if sd.get("version") != WEIGHTS_VERSION:
        raise ValueError(f"{path}: weights version {sd.get('version')!r}, this code reads version {WEIGHTS_VERSION}")
    models = MNISTModels.from_state_dict(sd, path)
    models.from_cache = True
    return models


def save(models: MNISTModels, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
    torch.save(models.state_dict(), tmp)
    tmp.replace(path)  # atomic: a concurrent reader never sees half a file
    models.path = path
    return path


def load_or_train(
    digits: Digits | None = None,
    config: TrainConfig | None = None,
    *,
    cache_dir: Path | str | None = None,
    retrain: bool = False,
    progress: Progress | None = None,
    show_bar: bool | None = None,
) -> MNISTModels:
    """The cached models for this data and config, training (and caching) them on first use."""
    digits = digits or load_digits()
    config = config or TrainConfig()
    if not retrain:
        cached = load_cached(digits, config, cache_dir)
        if cached is not None:
            if progress:
                progress(1.0, "loaded from cache")
            return cached
    models = train_models(digits, config, progress=progress, show_bar=show_bar)
    save(models, cache_path(digits, config, cache_dir))
    return models


# -- the networks of a study's options, once per process ---------------------------------
_lock = threading.Lock()  # one load (or first-use training) at a time; sessions run in threads
_loaded: dict[tuple, MNISTModels] = {}


def networks_key(weights: str | None, cache_dir: str | None, data_dir: str | None) -> tuple:
    """What identifies a set of networks: the weights file, or (cache, data) when trained on first use."""
    if weights:
        return ("file", str(Path(weights).expanduser().resolve()))
    return (
        "cache",
        str(Path(cache_dir).expanduser().resolve()) if cache_dir else None,
        str(Path(data_dir).expanduser().resolve()) if data_dir else None,
    )


def networks_for(
    weights: str | None = None, cache_dir: str | None = None, data_dir: str | None = None, progress: Progress | None = None
) -> MNISTModels:
    """The networks for a weights file, or the cached default ones (trained on first use
    on ``data_dir``'s digits, ``progress(fraction, stage)``), loaded once per process."""
    key = networks_key(weights, cache_dir, data_dir)
    with _lock:
        if key not in _loaded:
            if weights:
                _loaded[key] = load_weights(Path(weights).expanduser())
            else:
                _loaded[key] = load_or_train(load_digits(data_dir), cache_dir=cache_dir, progress=progress)
        elif progress:
            progress(1.0, "loaded")
        return _loaded[key]


def networks_of(options) -> MNISTModels:
    """The networks a domain's options (`domains.mnist.plugin.MNISTOptions`) name."""
    return networks_for(options.weights, options.cache_dir, options.data_dir)


# -- an independently trained user (out of every family the assistant uses) -------------
INDEPENDENT_VERSION = 1


@dataclass(frozen=True)
class IndependentConfig:
    """A labeller trained apart from the assistant: its own seed, a wider LSTM and an MLP
    head, and a different data stream (rollouts that reveal rows in random order, like the
    Q4 user's, but from its own generator). ``tiny`` is the preset for tests."""

    hidden: int = 64
    head_hidden: int = 64
    iterations: int = 3000
    batch_size: int = 32
    lr: float = 5e-3
    seed: int = 20190

    def key(self) -> str:
        return hashlib.sha256(json.dumps(asdict(self), sort_keys=True).encode()).hexdigest()[:10]

    @classmethod
    def preset(cls, name: str) -> IndependentConfig:
        if name == "full":
            return cls()
        if name == "tiny":
            return cls(iterations=500)
        raise ValueError(f"unknown preset {name!r}; expected 'full' or 'tiny'")


class IndependentClassifier(nn.Module):
    """LSTM(64) over row observations, then a ReLU MLP to the 10 labels, at every step."""

    def __init__(self, hidden: int = 64, head_hidden: int = 64):
        super().__init__()
        self.rnn = nn.LSTM(OBS_DIM, hidden, batch_first=True)
        self.head = nn.Sequential(nn.Linear(hidden, head_hidden), nn.ReLU(), nn.Linear(head_hidden, N_CLASSES))

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        h, _ = self.rnn(obs)
        return self.head(h)


@dataclass
class IndependentUser:
    """The trained labeller with its numpy copies for the step loop."""

    net: IndependentClassifier
    config: IndependentConfig
    metrics: dict
    path: Path | None = None

    def __post_init__(self):
        self.net.eval()
        self.np_rnn = NumpyLSTM(self.net.rnn)
        self.np_head = NumpyMLP(self.net.head)


def train_independent(digits: Digits, config: IndependentConfig, show_bar: bool | None = None) -> IndependentUser:
    with torch_threads(1):
        torch.manual_seed(config.seed)
        net = IndependentClassifier(config.hidden, config.head_hidden)
        rng = np.random.default_rng(config.seed)
        opt = torch.optim.Adam(net.parameters(), lr=config.lr)
        ce = nn.CrossEntropyLoss()
        t0 = time.perf_counter()
        xtr, ytr = digits.train_images, digits.train_labels
        for obs, _, y in progress_bar(
            _batches(xtr, ytr, config.iterations, config.batch_size, rng),
            total=config.iterations,
            desc="train independent mnist user",
            show=show_bar,
            leave=False,
        ):
            loss = ce(net(obs).reshape(-1, N_CLASSES), y.repeat_interleave(obs.shape[1]))
            opt.zero_grad()
            loss.backward()
            nn.utils.clip_grad_norm_(net.parameters(), 1.0)
            opt.step()
        net.eval()
        with torch.no_grad():
            x, y = digits.test_images, digits.test_labels
            obs, _ = batch_rollouts(x, np.random.default_rng(config.seed + 7))
            acc = _accuracy_by_step(net(torch.from_numpy(obs)), torch.from_numpy(y))
            full = torch.from_numpy(np.stack([all_rows(im) for im in x]))
            full_acc = float((net(full)[:, -1].argmax(-1) == torch.from_numpy(y)).float().mean())
        metrics = {
            "accuracy_random_order": [round(float(a), 4) for a in acc],
            "accuracy_full": full_acc,
            "train_s": round(time.perf_counter() - t0, 3),
        }
    return IndependentUser(net, config, metrics)


def independent_cache_path(digits: Digits, config: IndependentConfig, cache_dir: Path | str | None = None) -> Path:
    d = Path(cache_dir).expanduser() if cache_dir is not None else cache_dir_of("mnist")
    return d / f"mnist-independent-v{INDEPENDENT_VERSION}-{digits.fingerprint}-{config.key()}.pt"


_independent: dict[tuple, IndependentUser] = {}


def independent_user_for(preset: str = "full", cache_dir: str | None = None, data_dir: str | None = None) -> IndependentUser:
    """The independent labeller of ``preset``, loaded from the cache or trained (and cached) on first use, once per process."""
    config = IndependentConfig.preset(preset)
    key = (preset, networks_key(None, cache_dir, data_dir))
    with _lock:
        if key not in _independent:
            digits = load_digits(data_dir)
            path = independent_cache_path(digits, config, cache_dir)
            sd = torch.load(path, map_location="cpu", weights_only=True) if path.is_file() else None
            if sd is not None and sd.get("version") == INDEPENDENT_VERSION and sd.get("config") == asdict(config):
                net = IndependentClassifier(config.hidden, config.head_hidden)
                net.load_state_dict(sd["net"])
                user = IndependentUser(net, config, dict(sd["metrics"]), path)
            else:
                user = train_independent(digits, config)
                path.parent.mkdir(parents=True, exist_ok=True)
                tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
                torch.save(
                    {"version": INDEPENDENT_VERSION, "config": asdict(config), "metrics": user.metrics, "net": user.net.state_dict()}, tmp
                )
                tmp.replace(path)
                user.path = path
            _independent[key] = user
        return _independent[key]
