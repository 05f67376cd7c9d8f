"""The latent kind: beliefs are an encoder's latent state (paper Eq. 2).

The paper's MNIST (an LSTM over shown rows, decoded into the whole digit) and Car Racing
(a VAE + MDN-RNN world model) keep beliefs as ``N(mu = f(o_0:t), sigma^2 I)``; in the
sigma -> 0 limit Eq. 3 picks the candidate observation whose predicted user latent lands
closest to the assistant's (`assistant.latent`). A domain of this kind derives its plugin
from `LatentPlugin` and gets:

- ``candidate_conditions``: for domains that choose among candidate observations (the
  domain says what they are and what its full observation is): ``unassisted``, ``random``
  (the domain's baseline), ``naive_ase`` (the domain's own encoder as the user model
  throughout) and ``ase`` (the newest user-model version), each with the greedy chooser
  `assistant.latent.LatentSynthesisAssistant`;
- two user-model families: `SingletonFamily` (the user is the assistant's own model,
  nothing to learn: MNIST's ``encoder``, Car Racing's world model) and `RNNFamily` (a
  learned f_theta, an LSTM with a policy head fitted on the user's actions, Eq. 5: MNIST Q4),
  its options `RNNFitOptions`;
- ``draw_beliefs``: the experimenter's live view, the shown observation beside the decoded
  reconstruction of the assistant's belief and of the predicted participant belief. The
  domain says how to decode a latent of its space (``decode_belief``) and how to picture
  what was shown (``shown_picture``).

Light on purpose: torch loads only inside the methods, so a plugin may import this at
module level.
"""

from __future__ import annotations

import hashlib
import io
import threading
from collections import OrderedDict
from collections.abc import Callable
from typing import Any, ClassVar, Literal

import numpy as np
from pydantic import Field

from domains.base import AssistantContext, Condition, Demo, DomainOptions, DomainPlugin, ModelVersion, Progress, UserModelFamily

CONDITIONS = ("unassisted", "random", "naive_ase", "ase")


# -- conditions ---------------------------------------------------------------------------
def candidate_conditions(
    candidates: Callable,
    full_observation: Callable,
    encoder: Callable[[DomainOptions], Any],
    random: Callable[[AssistantContext], Any],
    descriptions: dict[str, str] | None = None,
    names: tuple[str, ...] = CONDITIONS,
) -> dict[str, Condition]:
    """The kind's conditions for a domain that shows one of its candidate observations per step.

    ``candidates(obs, info, shown_keys) -> (observations [K, D], keys [K])``,
    ``full_observation(obs, info) -> [T, D]`` (`assistant.latent`), ``encoder(options)``:
    the assistant's own latent model (a `NumpyLSTM`), ``random(ctx)``: the random baseline.
    """

    def latent_ase(model, rng, name):
        from assistant.latent import LatentSynthesisAssistant

        return LatentSynthesisAssistant(model, candidates, full_observation, rng, name=name)

    def unassisted(ctx):
        from assistant.base import Unassisted

        return Unassisted()

    def ase(ctx):
        if ctx.user_model is None:
            raise ValueError("the ase condition needs a loaded user model (ctx.user_model)")
        return latent_ase(ctx.user_model, ctx.rng, "ase")

    text = {
        "unassisted": "the ambient observation, passed through",
        "random": "a random candidate each step",
        "naive_ase": "ASE with the assistant's own encoder as the user model throughout",
        "ase": "ASE with the newest user-model version",
        **(descriptions or {}),
    }
    every = {
        "unassisted": Condition(unassisted, description=text["unassisted"]),
        "random": Condition(random, description=text["random"]),
        "naive_ase": Condition(lambda ctx: latent_ase(encoder(ctx.options), ctx.rng, "naive_ase"), description=text["naive_ase"]),
        "ase": Condition(ase, learns=True, description=text["ase"]),
    }
    return {n: every[n] for n in names}


# -- user-model families ------------------------------------------------------------------
class SingletonFamily(UserModelFamily):
    """The user is modelled by the assistant's own model (b_H = b): nothing to learn.

    A version is ``params(options)`` (e.g. which network it stands for); ``load`` gives
    ``model(options)`` after ``check(version, model)`` (e.g. that the version stands for
    the network these options load). Subclasses implement ``params`` and ``model``."""

    nothing_to_fit: ClassVar[str] = "singleton hypothesis space: nothing to fit"

    def params(self, options) -> dict:
        raise NotImplementedError

    def model(self, options) -> Any:
        raise NotImplementedError

    def check(self, version: ModelVersion, model: Any) -> None:
        """Raise when ``version`` does not stand for ``model``."""

    def initial(self, options) -> ModelVersion:
        return ModelVersion(self.params(options))

    def fit(self, demos, options, seed, progress: Progress | None = None) -> ModelVersion:
        if progress:
            progress(1.0, self.nothing_to_fit)
        return self.initial(options)

    def load(self, version: ModelVersion, options):
        model = self.model(options)
        self.check(version, model)
        return model


class RNNFitOptions(DomainOptions):
    """Adam on Eq. 5 for f_theta (`assistant.latent.fit_rnn_user_model`), from b_init on every fit."""

    iterations: int = Field(6000, ge=1, strict=True)
    lr: float = Field(1e-2, gt=0)
    batch_size: int = Field(32, ge=1, strict=True)
    lr_schedule: Literal["constant", "cosine"] = Field("cosine", description="cosine: the step size annealed to 0 over the fit")


_INIT_LOCK = threading.Lock()  # torch's global generator seeds the init: one at a time across threads


class RNNFamily(UserModelFamily):
    """f_theta: an LSTM(``hidden``) over shown observations with a linear policy head over
    ``n_actions`` (`assistant.latent.RNNUserModel`, paper Q4).

    b_init is a fresh f_theta initialised from the options' ``rnn_seed``; a fit starts from
    b_init on every call and trains on all the demonstrations (``options.fit``, an
    `RNNFitOptions`), so a version depends only on its data, options and seed. The weights
    travel as the version's artifact (a torch state dict); its params say how to read them:
    ``{"kind": "rnn", "hidden", "readout", "init_seed", ...}``. ``load`` gives the `NumpyLSTM`
    read out through the options' ``readout`` (``policy`` | ``hidden``), cached by artifact.
    Subclasses set ``obs_dim`` and ``n_actions`` and implement ``observations(shown)``.
    """

    obs_dim: ClassVar[int]
    n_actions: ClassVar[int]
    hidden: ClassVar[int] = 32

    def __init__(self, cache_size: int = 8):
        self._cache: OrderedDict = OrderedDict()  # (sha256, readout) -> NumpyLSTM
        self._initial: dict[tuple, ModelVersion] = {}  # b_init per (seed, readout): built once
        self._cache_size = cache_size
        self._lock = threading.Lock()

    def observations(self, shown) -> np.ndarray:
        """[T, obs_dim] float32 from a demo's shown observations (as stored or as shown)."""
        raise NotImplementedError

    # -- networks -----------------------------------------------------------------
    @classmethod
    def new_network(cls, seed: int, hidden: int | None = None):
        """A fresh f_theta, the same for the same seed (torch's global generator is left as it was)."""
        import torch

        from assistant.latent import RNNUserModel

        with _INIT_LOCK, torch.random.fork_rng(devices=[]):
            torch.manual_seed(int(seed))
            net = RNNUserModel(cls.obs_dim, cls.n_actions, hidden=hidden or cls.hidden)
        net.eval()
        return net

    @staticmethod
    def to_artifact(net) -> bytes:
        import torch

        buf = io.BytesIO()
        torch.save({k: v.detach().clone() for k, v in net.state_dict().items()}, buf)
        return buf.getvalue()

    @classmethod
    def from_artifact(cls, artifact: bytes, hidden: int | None = None):
        import torch

        from assistant.latent import RNNUserModel

        net = RNNUserModel(cls.obs_dim, cls.n_actions, hidden=hidden or cls.hidden)
        net.load_state_dict(torch.load(io.BytesIO(artifact), map_location="cpu", weights_only=True))
        net.eval()
        return net

    @classmethod
    def load_network(cls, version: ModelVersion, expected_sha256: str | None = None):
        """The torch f_theta of a version (checked against ``expected_sha256`` when given)."""
        if expected_sha256 is not None and hashlib.sha256(version.artifact).hexdigest() != expected_sha256:
            raise ValueError("the f_theta artifact does not match its recorded sha256")
        return cls.from_artifact(version.artifact, int(version.params.get("hidden", cls.hidden)))

    # -- versions -----------------------------------------------------------------
    def _params(self, options) -> dict:
        return {"kind": "rnn", "hidden": self.hidden, "readout": options.readout, "init_seed": int(options.rnn_seed)}

    def initial(self, options) -> ModelVersion:
        key = (int(options.rnn_seed), options.readout)
        with self._lock:
            if key not in self._initial:
                self._initial[key] = ModelVersion(self._params(options), artifact=self.to_artifact(self.new_network(options.rnn_seed)))
            return self._initial[key]

    def fit(self, demos: list[Demo], options, seed: int, progress: Progress | None = None) -> ModelVersion:
        from assistant.latent import SequenceDemo, fit_rnn_user_model

        net = self.new_network(options.rnn_seed)
        data = [SequenceDemo(self.observations(d.shown), np.asarray(d.actions, dtype=np.int64)) for d in demos]
        data = [d for d in data if len(d.actions)]
        fit = options.fit
        tick = None
        if progress:
            every = max(1, fit.iterations // 50)

            def tick(done: int, total: int) -> None:
                if done % every == 0 or done == total:
                    progress(done / total, f"fitting f_theta on {len(data)} episodes")

        result = fit_rnn_user_model(
            net,
            data,
            iterations=fit.iterations,
            lr=fit.lr,
            batch_size=fit.batch_size,
            seed=int(seed),
            lr_schedule=fit.lr_schedule,
            progress=tick,
        )
        params = {
            **self._params(options),
            "episodes": len(data),
            "iterations": result.iterations,
            "lr_schedule": fit.lr_schedule,
            "final_loss": float(np.mean(result.losses[-50:])) if result.losses else None,
        }
        return ModelVersion(params, artifact=self.to_artifact(net), losses=tuple(result.losses))

    def load(self, version: ModelVersion, options):
        """f_theta read out through the options' ``readout`` (the fit ignores the readout: one
        version can be read out either way)."""
        if version.artifact is None:
            raise ValueError("an f_theta version needs its weights (the artifact) to load")
        key = (version.sha256, options.readout)
        with self._lock:
            if key in self._cache:
                self._cache.move_to_end(key)
                return self._cache[key]
        model = self.load_network(version).latent_model(options.readout)
        with self._lock:
            self._cache[key] = model
            while len(self._cache) > self._cache_size:
                self._cache.popitem(last=False)
        return model


# -- the belief view ----------------------------------------------------------------------
class LatentPlugin(DomainPlugin):
    """A domain of the latent kind: its ``draw_beliefs`` is the side-by-side view of what was
    shown and the decoded beliefs; the domain implements the two pictures."""

    def decode_belief(self, options: DomainOptions, belief) -> np.ndarray | None:
        """An RGB (or grey) image of what a `DiagonalGaussian` belief's mean stands for (its
        decoded reconstruction); None when this domain has no decoder for its ``space``."""
        return None

    def shown_picture(self, options: DomainOptions, seen) -> np.ndarray | None:
        """An image of what the participant was shown (``seen``: the belief's record of it)."""
        return None

    def draw_beliefs(self, options: DomainOptions, assistant: Any, user: Any, info: dict):
        if user is None or not hasattr(user, "mean"):
            return None
        own = self.decode_belief(options, assistant)
        same = user.space == assistant.space and np.array_equal(user.mean, assistant.mean)  # one decoding (the step waits)
        panels = [
            ("shown", self.shown_picture(options, user.seen)),
            ("assistant's belief (decoded)", own),
            ("predicted participant's belief (decoded)", own if same else self.decode_belief(options, user)),
        ]
        return side_by_side(panels, note=f"latent space: {user.space or 'the encoder'}")


def side_by_side(panels: list[tuple[str, np.ndarray | None]], height: int = 224, note: str = "") -> np.ndarray:
    """Titled images in a row, each scaled to ``height`` (pixels kept crisp); a panel
    without an image says so."""
    from PIL import Image, ImageDraw, ImageFont

    font = ImageFont.load_default()
    tiles = []
    for title, image in panels:
        if image is None:
            tile = Image.new("RGB", (height, height), (235, 235, 235))
            ImageDraw.Draw(tile).text((8, height // 2 - 6), "no decoder for this latent", fill=(90, 90, 90), font=font)
        else:
            arr = np.asarray(image)
            if arr.dtype != np.uint8:
                arr = np.round(np.clip(arr, 0.0, 1.0) * 255).astype(np.uint8)
            tile = Image.fromarray(arr).convert("RGB")
            tile = tile.resize((max(1, round(tile.width * height / tile.height)), height), Image.NEAREST)
        tiles.append((title, tile))
    gap, top, bottom = 12, 20, 18 if note else 0
    out = Image.new("RGB", (sum(t.width for _, t in tiles) + gap * (len(tiles) + 1), height + top + bottom + gap), "white")
    draw = ImageDraw.Draw(out)
    x = gap
    for title, tile in tiles:
        out.paste(tile, (x, top))
        draw.text((x, 4), title, fill="black", font=font)
        x += tile.width + gap
    if note:
        draw.text((gap, top + height + 6), note, fill=(80, 80, 80), font=font)
    return np.asarray(out)
