"""What ASE assumes about the MNIST participant: the user-model family b_theta.

Two families, chosen by the domain option ``user_model``:

- ``"encoder"`` (default; the paper's MNIST study, Q1): the singleton {f}: the user is
  modelled by the assistant's own encoder f, so nothing is learned. Every version is
  ``ModelVersion({"kind": "encoder"})`` and loads as f.
- ``"rnn"`` (paper Q4): f_theta, an LSTM(32) with a linear policy head over the 11 answers
  (`assistant.latent.RNNUserModel`). b_init is a fresh f_theta initialised from the seed
  ``rnn_seed``; a fit (Eq. 5, `fit_rnn_user_model`) starts from b_init on every call and
  trains on all the demonstrations given, so a version depends only on its data, options
  and seed. The weights travel as the version's artifact (a torch state dict written with
  ``torch.save``); its params say how to read them: ``{"kind": "rnn", "hidden": 32,
  "readout": "policy" | "hidden", ...}``.

``load`` gives what the conditions build an assistant from: a `NumpyLSTM` latent model
(f itself, or f_theta read out through ``readout``; see `RNNUserModel.latent_model`).
"""

from __future__ import annotations

import hashlib
import io
import threading
from collections import OrderedDict

import numpy as np
import torch

from assistant.latent import NumpyLSTM, RNNUserModel, SequenceDemo, fit_rnn_user_model
from domains.base import Demo, ModelVersion, Progress, UserModelFamily
from domains.mnist.data import N_CLASSES, OBS_DIM, RowCodec

N_ACTIONS = N_CLASSES + 1  # 0-9 and "not sure"
USER_MODEL_HIDDEN = 32
ENCODER_VERSION = {"kind": "encoder"}
_INIT_LOCK = threading.Lock()  # torch's global generator seeds the init: one at a time across threads


def new_user_model(seed: int, hidden: int = USER_MODEL_HIDDEN) -> RNNUserModel:
    """A fresh f_theta, the same for the same seed (torch's global generator is left as it was)."""
    with _INIT_LOCK, torch.random.fork_rng(devices=[]):
        torch.manual_seed(int(seed))
        net = RNNUserModel(OBS_DIM, N_ACTIONS, hidden=hidden)
    net.eval()
    return net


def to_artifact(net: RNNUserModel) -> bytes:
    buf = io.BytesIO()
    torch.save({k: v.detach().clone() for k, v in net.state_dict().items()}, buf)
    return buf.getvalue()


def from_artifact(artifact: bytes, hidden: int = USER_MODEL_HIDDEN) -> RNNUserModel:
    net = RNNUserModel(OBS_DIM, N_ACTIONS, hidden=hidden)
    net.load_state_dict(torch.load(io.BytesIO(artifact), map_location="cpu", weights_only=True))
    net.eval()
    return net


def as_observations(shown) -> np.ndarray:
    """[T, 56] float32 from a demo's shown observations (arrays, JSON lists or the codec's stored form)."""
    codec = RowCodec()
    return np.stack([np.asarray(codec.decode(o), dtype=np.float32) for o in shown]) if len(shown) else np.zeros((0, OBS_DIM), np.float32)


class MNISTFamily(UserModelFamily):
    """f (``user_model: encoder``) or f_theta (``user_model: rnn``); see the module docstring."""

    def __init__(self, cache_size: int = 8):
        self._cache: OrderedDict = OrderedDict()  # (sha256, readout) -> NumpyLSTM
        self._initial: dict[tuple, ModelVersion] = {}  # b_init per (seed, readout): built once
        self._cache_size = cache_size
        self._lock = threading.Lock()

    # -- versions -----------------------------------------------------------------
    def _rnn_params(self, options) -> dict:
        return {"kind": "rnn", "hidden": USER_MODEL_HIDDEN, "readout": options.readout, "init_seed": int(options.rnn_seed)}

    def initial(self, options) -> ModelVersion:
        if options.user_model == "encoder":
            return ModelVersion(dict(ENCODER_VERSION))
        key = (int(options.rnn_seed), options.readout)
        with self._lock:
            if key not in self._initial:
                self._initial[key] = ModelVersion(self._rnn_params(options), artifact=to_artifact(new_user_model(options.rnn_seed)))
            return self._initial[key]

    def fit(self, demos: list[Demo], options, seed: int, progress: Progress | None = None) -> ModelVersion:
        if options.user_model == "encoder":
            if progress:
                progress(1.0, "the user model is the encoder f: nothing to fit")
            return ModelVersion(dict(ENCODER_VERSION))
        net = new_user_model(options.rnn_seed)
        data = [SequenceDemo(as_observations(d.shown), np.asarray(d.actions, dtype=np.int64)) for d in demos]
        data = [d for d in data if len(d.actions)]
        fit = options.fit
        tick = None
        if progress:
            every = max(1, fit.iterations // 50)

            def tick(done: int, total: int) -> None:
                if done % every == 0 or done == total:
                    progress(done / total, f"fitting f_theta on {len(data)} episodes")

        result = fit_rnn_user_model(net, data, iterations=fit.iterations, lr=fit.lr, batch_size=fit.batch_size,
                                    seed=int(seed), lr_schedule=fit.lr_schedule, progress=tick)
        params = {**self._rnn_params(options), "episodes": len(data), "iterations": result.iterations,
                  "lr_schedule": fit.lr_schedule, "final_loss": float(np.mean(result.losses[-50:])) if result.losses else None}
        return ModelVersion(params, artifact=to_artifact(net), losses=tuple(result.losses))

    # -- loading ------------------------------------------------------------------
    def load(self, version: ModelVersion, options) -> NumpyLSTM:
        """The latent model an assistant uses: f, or f_theta read out through the version's ``readout``."""
        kind = version.params.get("kind")
        if kind == "encoder":
            from domains.mnist.networks import networks_of

            return networks_of(options).np_encoder
        if kind != "rnn":
            raise ValueError(f"unknown mnist user-model kind {kind!r}; expected 'encoder' or 'rnn'")
        if version.artifact is None:
            raise ValueError("an f_theta version needs its weights (the artifact) to load")
        readout = options.readout  # the fit ignores the readout: one version can be read out either way (Q4 reports both)
        key = (version.sha256, readout)
        with self._lock:
            if key in self._cache:
                self._cache.move_to_end(key)
                return self._cache[key]
        model = self.load_network(version).latent_model(readout)
        with self._lock:
            self._cache[key] = model
            while len(self._cache) > self._cache_size:
                self._cache.popitem(last=False)
        return model

    @staticmethod
    def load_network(version: ModelVersion, expected_sha256: str | None = None) -> RNNUserModel:
        """The torch f_theta of an rnn version (checked against ``expected_sha256`` when given)."""
        if expected_sha256 is not None and hashlib.sha256(version.artifact).hexdigest() != expected_sha256:
            raise ValueError("the f_theta artifact does not match its recorded sha256")
        return from_artifact(version.artifact, int(version.params.get("hidden", USER_MODEL_HIDDEN)))
