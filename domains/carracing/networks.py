"""The Car Racing world model and the simulated driver: their networks, training on the CPU, the weight cache.

- VAE (the original's shapes): conv 32/64/128/256 (kernel 4, stride 2) to a 32-d latent;
  deconv 128/64/32/3 (kernels 5/5/6/6) with a sigmoid output, 64x64 RGB; KL tolerance 0.5
  per latent dimension.
- MDN-RNN: LSTM(256) on (z_t, a_t) (35 inputs), a per-dimension mixture of 5 Gaussians
  over z_{t+1}. Forward prediction takes the mixture mode (the mean of each dimension's
  most probable component), as the original did.
- The simulated driver's controller: an MLP on (z_t, h_t) cloned from the privileged
  expert's (noise-free) key at every step of the rollouts.

Rollouts come from the noisy expert (`domains.carracing.expert`) on tracks of their own
seeds. ``ase-study train carracing --preset tiny|default`` trains and caches one preset
under the user cache folder (`domains.cache`, ``carracing/``) keyed by weights version and config; `world_model_for` loads
(or trains on first use) once per process. Inference runs single-threaded in torch for
the convolutions and in numpy (`assistant.latent.NumpyLSTM`) for the LSTM, so a replay in
another process computes bit-identical latents.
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

from assistant.divergence import gaussian_kl
from assistant.latent import NumpyLSTM
from assistant.progress import progress_bar
from assistant.torch_threads import torch_threads
from domains.cache import cache_dir as cache_dir_of
from domains.carracing.actions import N_ACTIONS, continuous_action
from domains.carracing.env import make_delay_env, model_frame
from domains.carracing.expert import NoisyExpert, expert_key

WEIGHTS_VERSION = 1
Z, H, MIX, A = 32, 256, 5, 3
PRESETS = ("tiny", "default")

Progress = Callable[[float, str], None]


@dataclass(frozen=True)
class TrainConfig:
    rollouts: int = 32
    rollout_steps: int = 300
    noise: float = 0.05
    vae_epochs: int = 6
    vae_batch: int = 32  # the original's 100 on 10k episodes; on a CPU budget more, smaller steps learn faster
    vae_lr: float = 1e-3
    kl_tolerance: float = 0.5
    rnn_iterations: int = 1200
    rnn_batch: int = 32
    rnn_seq: int = 64
    rnn_lr: float = 1e-3
    policy_iterations: int = 1500
    policy_hidden: int = 64
    policy_lr: float = 3e-3
    seed: int = 0

    def key(self) -> str:
        return hashlib.sha256(json.dumps(asdict(self), sort_keys=True).encode()).hexdigest()[:10]

    @classmethod
    def preset(cls, name: str, **kw) -> TrainConfig:
        if name == "default":
            return replace(cls(), **kw)
        if name == "tiny":  # for tests: a couple of minutes at most on two loaded cores
            return replace(
                cls(rollouts=8, rollout_steps=200, vae_epochs=8, vae_lr=2e-3, rnn_iterations=400, rnn_seq=48, policy_iterations=600), **kw
            )
        raise ValueError(f"unknown preset {name!r}; expected one of {', '.join(PRESETS)}")


# -- the networks ------------------------------------------------------------------------
class VAE(nn.Module):
    def __init__(self, z: int = Z):
        super().__init__()
        self.enc = nn.Sequential(
            nn.Conv2d(3, 32, 4, 2),
            nn.ReLU(),
            nn.Conv2d(32, 64, 4, 2),
            nn.ReLU(),
            nn.Conv2d(64, 128, 4, 2),
            nn.ReLU(),
            nn.Conv2d(128, 256, 4, 2),
            nn.ReLU(),
            nn.Flatten(),
        )
        self.mu = nn.Linear(1024, z)
        self.logvar = nn.Linear(1024, z)
        self.fc = nn.Linear(z, 1024)
        self.dec = nn.Sequential(
            nn.ConvTranspose2d(1024, 128, 5, 2),
            nn.ReLU(),
            nn.ConvTranspose2d(128, 64, 5, 2),
            nn.ReLU(),
            nn.ConvTranspose2d(64, 32, 6, 2),
            nn.ReLU(),
            nn.ConvTranspose2d(32, 3, 6, 2),
            nn.Sigmoid(),
        )

    def encode(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        e = self.enc(x)
        return self.mu(e), self.logvar(e)

    def decode(self, z: torch.Tensor) -> torch.Tensor:
        return self.dec(self.fc(z).view(-1, 1024, 1, 1))


class MDNRNN(nn.Module):
    def __init__(self, z: int = Z, hidden: int = H, mixtures: int = MIX, actions: int = A):
        super().__init__()
        self.z, self.mixtures = z, mixtures
        self.rnn = nn.LSTM(z + actions, hidden, batch_first=True)
        self.head = nn.Linear(hidden, 3 * mixtures * z)

    def mixture(self, h: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """(log weights, means, log sds), each [..., z, mixtures], from hidden states [..., H]."""
        out = self.head(h).view(*h.shape[:-1], self.z, 3 * self.mixtures)
        logpi, mu, logsd = out.split(self.mixtures, dim=-1)
        return torch.log_softmax(logpi, dim=-1), mu, logsd.clamp(-6.0, 3.0)

    def nll(self, h: torch.Tensor, z_next: torch.Tensor) -> torch.Tensor:
        logpi, mu, logsd = self.mixture(h)
        x = z_next.unsqueeze(-1)
        logp = -0.5 * ((x - mu) / logsd.exp()) ** 2 - logsd - 0.5 * np.log(2 * np.pi)
        return -torch.logsumexp(logpi + logp, dim=-1).mean()


class Controller(nn.Module):
    """The driver's policy on (z_t, h_t): logits over the three keys."""

    def __init__(self, hidden: int = 64):
        super().__init__()
        self.net = nn.Sequential(nn.Linear(Z + H, hidden), nn.ReLU(), nn.Linear(hidden, N_ACTIONS))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.net(x)


# -- inference ---------------------------------------------------------------------------
class WorldModel:
    """The trained networks, with the single-step operations the assistant and the driver use."""

    def __init__(
        self,
        vae: VAE,
        rnn: MDNRNN,
        controller: Controller,
        config: TrainConfig,
        metrics: dict,
        path: Path | None = None,
        from_cache: bool = False,
    ):
        # The step loop's convolutions run on one torch thread (bit-identical results in a
        # replay, and no pool to wake per frame). Switching the thread count around every
        # call costs more than the convolution, so a process that steps a world model keeps
        # one thread; every trainer here sets its own count (`torch_threads`).
        _one_thread()
        self.vae, self.rnn, self.controller = vae.eval(), rnn.eval(), controller.eval()
        self.config, self.metrics, self.path, self.from_cache = config, metrics, path, from_cache
        self.lstm = NumpyLSTM(rnn.rnn)
        sd = {k: v.detach().double().numpy() for k, v in rnn.head.state_dict().items()}
        self._head_w, self._head_b = sd["weight"].T.copy(), sd["bias"].copy()
        # the decoder's first layer sees a 1x1 input: it is a matrix product, which torch's
        # transposed convolution computes ~10x slower on a CPU (measured: 8 ms of a 13 ms decode)
        first = vae.dec[0]
        self._dec0_w = first.weight.detach().reshape(first.in_channels, -1).contiguous()
        self._dec0_b = first.bias.detach().repeat_interleave(first.kernel_size[0] * first.kernel_size[1])
        self._dec0_shape = (1, first.out_channels, *first.kernel_size)
        layers = [m for m in controller.net if isinstance(m, nn.Linear)]
        self._pol = [(m.weight.detach().double().numpy().T.copy(), m.bias.detach().double().numpy().copy()) for m in layers]

    @property
    def sha256(self) -> str:
        return _state_sha(self.state_dict())

    def state_dict(self) -> dict:
        return {
            "version": WEIGHTS_VERSION,
            "config": asdict(self.config),
            "metrics": self.metrics,
            "vae": self.vae.state_dict(),
            "rnn": self.rnn.state_dict(),
            "controller": self.controller.state_dict(),
        }

    @classmethod
    def from_state_dict(cls, sd: dict, path: Path | None = None) -> WorldModel:
        config = TrainConfig(**sd["config"])
        vae, rnn, ctl = VAE(), MDNRNN(), Controller(config.policy_hidden)
        vae.load_state_dict(sd["vae"])
        rnn.load_state_dict(sd["rnn"])
        ctl.load_state_dict(sd["controller"])
        return cls(vae, rnn, ctl, config, dict(sd["metrics"]), path, from_cache=True)

    # each op is deterministic: one torch thread for the convolutions (see __init__), numpy for the rest
    def encode(self, frame: np.ndarray) -> np.ndarray:
        """A 96x96 uint8 frame -> z (the VAE's mean), float64 [32]."""
        return self.encode_model_frame(model_frame(frame))

    def encode_model_frame(self, x: np.ndarray) -> np.ndarray:
        """A [3, 64, 64] float frame in [0, 1] -> z, float64 [32]."""
        _one_thread()
        with torch.no_grad():
            mu, _ = self.vae.encode(torch.from_numpy(np.ascontiguousarray(x, dtype=np.float32))[None])
        return mu[0].double().numpy()

    def decode(self, z: np.ndarray) -> np.ndarray:
        """z -> the VAE's 64x64 frame, float32 [3, 64, 64] in [0, 1]."""
        _one_thread()
        with torch.no_grad():
            h = self.vae.fc(torch.from_numpy(np.asarray(z, dtype=np.float32))[None])
            x = torch.relu(h @ self._dec0_w + self._dec0_b).view(self._dec0_shape)
            x = self.vae.dec[2:](x)
        return x[0].numpy()

    def initial_state(self) -> tuple[np.ndarray, np.ndarray]:
        return self.lstm.initial_state()

    def step(self, state, z: np.ndarray, key: int, t: int):
        """The RNN state after seeing z_t and taking key ``key`` at step ``t``."""
        x = np.concatenate([np.asarray(z, dtype=np.float64), continuous_action(key, t).astype(np.float64)])[None]
        return self.lstm.step(state, x)

    def predict(self, state) -> np.ndarray:
        """The mixture mode of z_{t+1} from the RNN state: each dimension's most probable component's mean."""
        out = (state[0] @ self._head_w + self._head_b).reshape(Z, 3 * MIX)
        logpi, mu = out[:, :MIX], out[:, MIX : 2 * MIX]
        return mu[np.arange(Z), logpi.argmax(axis=1)]

    def policy_logits(self, z: np.ndarray, state) -> np.ndarray:
        x = np.concatenate([np.asarray(z, dtype=np.float64), state[0][0]])
        (w1, b1), (w2, b2) = self._pol
        return np.maximum(x @ w1 + b1, 0.0) @ w2 + b2


def _one_thread() -> None:
    if torch.get_num_threads() != 1:
        torch.set_num_threads(1)


def _state_sha(sd: dict) -> str:
    h = hashlib.sha256()
    for part in ("vae", "rnn", "controller"):
        for k, v in sd[part].items():
            h.update(k.encode())
            h.update(v.detach().cpu().numpy().tobytes())
    return h.hexdigest()


# -- training ----------------------------------------------------------------------------
@dataclass
class Rollouts:
    frames: np.ndarray  # [N, T, 3, 64, 64] uint8
    keys: np.ndarray  # [N, T] the key taken (noisy expert)
    labels: np.ndarray  # [N, T] the noise-free expert's key (the driver's target)
    actions: np.ndarray  # [N, T, 3] the continuous action applied
    offroad: float


def collect_rollouts(config: TrainConfig, tick: Callable[[], None]) -> Rollouts:
    n, T = config.rollouts, config.rollout_steps
    frames = np.zeros((n, T, 3, 64, 64), dtype=np.uint8)
    keys = np.zeros((n, T), dtype=np.int64)
    labels = np.zeros((n, T), dtype=np.int64)
    actions = np.zeros((n, T, A), dtype=np.float32)
    off = 0
    for i in range(n):
        env = make_delay_env(delay=0, max_steps=T + 1)
        obs, _ = env.reset(seed=1_000_000 * (config.seed + 1) + i)
        expert = NoisyExpert(np.random.default_rng([config.seed, i]), noise=config.noise)
        for t in range(T):
            frames[i, t] = np.round(model_frame(obs["frame"]) * 255.0).astype(np.uint8)
            labels[i, t] = expert_key(env)
            keys[i, t] = expert(env)
            actions[i, t] = continuous_action(int(keys[i, t]), t)
            obs, _, terminated, truncated, info = env.step(int(keys[i, t]))
            off += bool(info["offroad"])
            tick()
            if terminated:  # left the playfield: repeat the last frame (rare; the expert stays on)
                frames[i, t + 1 :] = frames[i, t]
                break
        env.close()
    return Rollouts(frames, keys, labels, actions, off / (n * T))


def train_world_model(config: TrainConfig, *, progress: Progress | None = None, show_bar: bool | None = None) -> WorldModel:
    """Rollouts, then the VAE, the MDN-RNN and the driver's controller, with a progress bar
    (``show_bar``: False hides it; `assistant.progress.progress_bar`) and ``progress(fraction, stage)``."""
    with torch_threads(1):  # on a shared CPU a thread pool mostly waits (as `domains.mnist.networks` found)
        return _train(config, progress, show_bar)


def _train(config: TrainConfig, progress: Progress | None, show_bar: bool | None) -> WorldModel:
    t0 = time.perf_counter()
    torch.manual_seed(config.seed)
    rng = np.random.default_rng(config.seed)
    n_frames = config.rollouts * config.rollout_steps
    vae_batches = config.vae_epochs * -(-n_frames // config.vae_batch)
    # a rollout step costs about as much as a VAE batch; the weights only steer the bar
    units = {
        "rollouts": n_frames / 10,
        "vae": vae_batches,
        "encode": n_frames / 500,
        "rnn": config.rnn_iterations / 2,
        "policy": config.policy_iterations / 10,
    }
    total = sum(units.values())
    bar = progress_bar(
        total=100,
        desc="train carracing",
        show=show_bar,
        leave=False,
        bar_format="{l_bar}{bar}| {n:.0f}/{total} [{elapsed}<{remaining}{postfix}]",
    )
    state = {"done": 0.0, "shown": 0.0}

    def tick(stage: str, weight: float) -> None:
        state["done"] += weight
        pct = 100.0 * state["done"] / total
        if pct - state["shown"] >= 0.5 or state["done"] >= total - 1e-9:
            bar.update(pct - state["shown"])
            bar.set_postfix_str(stage)
            state["shown"] = pct
            if progress:
                progress(min(1.0, state["done"] / total), f"training the world model: {stage}")

    timings = {}
    s = time.perf_counter()
    data = collect_rollouts(config, lambda: tick("rollouts", 0.1))
    timings["rollouts_s"] = time.perf_counter() - s

    # VAE
    s = time.perf_counter()
    vae = VAE()
    opt = torch.optim.Adam(vae.parameters(), lr=config.vae_lr)
    flat = data.frames.reshape(n_frames, 3, 64, 64)
    tol = config.kl_tolerance * Z
    for _ in range(config.vae_epochs):
        order = rng.permutation(n_frames)
        for b in range(0, n_frames, config.vae_batch):
            x = torch.from_numpy(flat[order[b : b + config.vae_batch]].astype(np.float32) / 255.0)
            mu, logvar = vae.encode(x)
            zs = mu + torch.randn_like(mu) * (0.5 * logvar).exp()
            rec = ((vae.decode(zs) - x) ** 2).sum(dim=(1, 2, 3)).mean()
            kl = gaussian_kl(mu, logvar).mean()
            loss = rec + torch.clamp(kl, min=tol)
            opt.zero_grad()
            loss.backward()
            opt.step()
            tick(f"VAE loss {float(rec.detach()):.1f}", 1.0)
    vae.eval()
    timings["vae_s"] = time.perf_counter() - s

    s = time.perf_counter()
    with torch.no_grad():
        z = np.concatenate(
            [vae.encode(torch.from_numpy(flat[b : b + 500].astype(np.float32) / 255.0))[0].numpy() for b in range(0, n_frames, 500)]
        )
        tick("encoding", n_frames / 500)
        vae_mse = float(
            np.mean(
                [
                    ((vae.decode(torch.from_numpy(z[b : b + 500])).numpy() - flat[b : b + 500] / 255.0) ** 2).mean()
                    for b in range(0, n_frames, 2000)
                ]
            )
        )
    z = z.reshape(config.rollouts, config.rollout_steps, Z)
    timings["encode_s"] = time.perf_counter() - s

    # MDN-RNN on (z_t, a_t) -> z_{t+1}
    s = time.perf_counter()
    rnn = MDNRNN()
    opt = torch.optim.Adam(rnn.parameters(), lr=config.rnn_lr)
    zt, at = torch.from_numpy(z), torch.from_numpy(data.actions)
    L = min(config.rnn_seq, config.rollout_steps - 1)
    for _ in range(config.rnn_iterations):
        ep = rng.integers(0, config.rollouts, size=config.rnn_batch)
        st = rng.integers(0, config.rollout_steps - L, size=config.rnn_batch)
        idx = st[:, None] + np.arange(L + 1)[None]
        zs, acts = zt[ep[:, None], idx], at[ep[:, None], idx]
        h, _ = rnn.rnn(torch.cat([zs[:, :-1], acts[:, :-1]], dim=-1))
        loss = rnn.nll(h, zs[:, 1:])
        opt.zero_grad()
        loss.backward()
        nn.utils.clip_grad_norm_(rnn.parameters(), 1.0)
        opt.step()
        tick(f"MDN-RNN nll {float(loss.detach()):.2f}", 0.5)
    rnn.eval()
    timings["rnn_s"] = time.perf_counter() - s

    # the driver: (z_t, h_t) -> the expert's key, h_t the RNN state before step t (teacher-forced)
    s = time.perf_counter()
    with torch.no_grad():
        hs, _ = rnn.rnn(torch.cat([zt, at], dim=-1))
        h_before = torch.cat([torch.zeros(config.rollouts, 1, H), hs[:, :-1]], dim=1)
        feats = torch.cat([zt, h_before], dim=-1).reshape(-1, Z + H)
        # the mixture mode's one-step error, against a frame that stands still
        logpi, mu, _ = rnn.mixture(hs[:, :-1])
        mode = torch.gather(mu, -1, logpi.argmax(-1, keepdim=True)).squeeze(-1)
        one_step = float(((mode - zt[:, 1:]) ** 2).sum(-1).sqrt().mean())
        still = float(((zt[:, :-1] - zt[:, 1:]) ** 2).sum(-1).sqrt().mean())
    labels = torch.from_numpy(data.labels.reshape(-1))
    ctl = Controller(config.policy_hidden)
    opt = torch.optim.Adam(ctl.parameters(), lr=config.policy_lr)
    ce = nn.CrossEntropyLoss()
    for _ in range(config.policy_iterations):
        b = torch.from_numpy(rng.integers(0, len(labels), size=256))
        loss = ce(ctl(feats[b]), labels[b])
        opt.zero_grad()
        loss.backward()
        opt.step()
        tick("driver", 0.1)
    ctl.eval()
    with torch.no_grad():
        agree = float((ctl(feats).argmax(-1) == labels).float().mean())
    timings["policy_s"] = time.perf_counter() - s
    bar.close()
    metrics = {
        "vae_mse": round(vae_mse, 5),
        "rnn_one_step_error": round(one_step, 4),
        "still_frame_error": round(still, 4),
        "driver_agreement": round(agree, 4),
        "expert_offroad": round(data.offroad, 4),
        **{k: round(v, 2) for k, v in timings.items()},
        "train_s": round(time.perf_counter() - t0, 2),
    }
    return WorldModel(vae, rnn, ctl, config, metrics)


# -- the cache ---------------------------------------------------------------------------
def cache_path(config: TrainConfig, cache_dir: Path | str | None = None) -> Path:
    d = Path(cache_dir).expanduser() if cache_dir else cache_dir_of("carracing")
    return d / f"carracing-v{WEIGHTS_VERSION}-{config.key()}.pt"


def save(model: WorldModel, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
    torch.save(model.state_dict(), tmp)
    tmp.replace(path)  # atomic: a concurrent reader never sees half a file
    model.path = path
    return path


def load_weights(path: Path | str) -> WorldModel:
    path = Path(path).expanduser()
    if not path.is_file():
        raise FileNotFoundError(f"no weights file {path}")
    sd = torch.load(path, map_location="cpu", weights_only=True)
    if sd.get("version") != WEIGHTS_VERSION:
        raise ValueError(f"{path}: weights version {sd.get('version')!r}, this code reads version {WEIGHTS_VERSION}")
    return WorldModel.from_state_dict(sd, path)


def load_or_train(
    config: TrainConfig,
    cache_dir: Path | str | None = None,
    *,
    retrain: bool = False,
    progress: Progress | None = None,
    show_bar: bool | None = None,
) -> WorldModel:
    """The cached world model of ``config``, trained (and cached) on first use."""
    path = cache_path(config, cache_dir)
    if not retrain and path.is_file():
        model = load_weights(path)
        if model.config == config:
            if progress:
                progress(1.0, "world model loaded from cache")
            return model
    model = train_world_model(config, progress=progress, show_bar=show_bar)
    save(model, path)
    return model


_lock = threading.Lock()  # one load (or first-use training) at a time; sessions run in threads
_loaded: dict[tuple, WorldModel] = {}


def world_model_for(
    preset: str = "default", cache_dir: str | None = None, weights: str | None = None, progress: Progress | None = None
) -> WorldModel:
    """The world model a study's options name (a weights file, or a preset's cached
    networks, trained on first use), loaded once per process."""
    key = (
        ("file", str(Path(weights).expanduser().resolve()))
        if weights
        else ("cache", preset, str(Path(cache_dir).expanduser().resolve()) if cache_dir else None)
    )
    with _lock:
        if key not in _loaded:
            _loaded[key] = load_weights(weights) if weights else load_or_train(TrainConfig.preset(preset), cache_dir, progress=progress)
        elif progress:
            progress(1.0, "world model loaded")
        return _loaded[key]


def world_model_of(options) -> WorldModel:
    """The world model of a domain's options (`domains.carracing.plugin.CarRacingOptions`)."""
    return world_model_for(options.preset, options.cache_dir, options.weights)
