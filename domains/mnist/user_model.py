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

import numpy as np

from domains.kinds.latent import RNNFamily, SingletonFamily
from domains.mnist.data import N_CLASSES, OBS_DIM, RowCodec

N_ACTIONS = N_CLASSES + 1  # 0-9 and "not sure"
USER_MODEL_HIDDEN = 32
ENCODER_VERSION = {"kind": "encoder"}


def as_observations(shown) -> np.ndarray:
    """[T, 56] float32 from a demo's shown observations (arrays, JSON lists or the codec's stored form)."""
    codec = RowCodec()
    return np.stack([np.asarray(codec.decode(o), dtype=np.float32) for o in shown]) if len(shown) else np.zeros((0, OBS_DIM), np.float32)


class EncoderFamily(SingletonFamily):
    """The singleton {f}: the user is the assistant's own encoder."""

    nothing_to_fit = "the user model is the encoder f: nothing to fit"

    def params(self, options) -> dict:
        return dict(ENCODER_VERSION)

    def model(self, options):
        from domains.mnist.networks import networks_of

        return networks_of(options).np_encoder


class MNISTFamily(RNNFamily):
    """f (``user_model: encoder``, `EncoderFamily`) or f_theta (``user_model: rnn``,
    `domains.kinds.latent.RNNFamily` over row observations); see the module docstring."""

    obs_dim = OBS_DIM
    n_actions = N_ACTIONS
    hidden = USER_MODEL_HIDDEN
    encoder = EncoderFamily()

    def observations(self, shown) -> np.ndarray:
        return as_observations(shown)

    def initial(self, options):
        return self.encoder.initial(options) if options.user_model == "encoder" else super().initial(options)

    def fit(self, demos, options, seed: int, progress=None):
        return (
            self.encoder.fit(demos, options, seed, progress)
            if options.user_model == "encoder"
            else super().fit(demos, options, seed, progress)
        )

    def load(self, version, options):
        """The latent model an assistant uses: f, or f_theta read out through the options' ``readout``."""
        kind = version.params.get("kind")
        if kind == "encoder":
            return self.encoder.load(version, options)
        if kind != "rnn":
            raise ValueError(f"unknown mnist user-model kind {kind!r}; expected 'encoder' or 'rnn'")
        return super().load(version, options)
