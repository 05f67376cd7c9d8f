"""The participant's screen: the whole 96x96 frame, enlarged without blur.

A frame of the env (live or stale) is shown as it is; a synthesized one (ASE's prediction,
the random baseline's latent) is the VAE's 64x64 decoding stretched back over the top 84
rows it stands for, above a blank dashboard. Every frame is then enlarged ``scale`` times
by pixel repetition (crisp edges, no smoothing).
"""

from __future__ import annotations

import numpy as np
from PIL import Image

from domains.base import Screen
from domains.carracing.env import FRAME


def synthesized_frame(decoded: np.ndarray) -> np.ndarray:
    """The VAE's [3, 64, 64] output in [0, 1] as a 96x96 uint8 frame (top 84 rows; black below)."""
    img = Image.fromarray(np.round(np.clip(decoded, 0.0, 1.0).transpose(1, 2, 0) * 255.0).astype(np.uint8))
    out = np.zeros((FRAME, FRAME, 3), dtype=np.uint8)
    out[:84] = np.asarray(img.resize((FRAME, 84), Image.BILINEAR))
    return out


def enlarge(frame: np.ndarray, scale: int) -> np.ndarray:
    """Each pixel repeated ``scale`` times both ways (PIL's nearest-neighbour resize by a whole
    factor: the same pixels as ``np.repeat`` twice, a third of its CPU, without the GIL)."""
    img = Image.fromarray(np.ascontiguousarray(frame, dtype=np.uint8))
    return np.array(img.resize((img.width * scale, img.height * scale), Image.NEAREST))


class CarRacingScreen(Screen):
    def __init__(self, options, practice: bool):
        self.options, self.practice, self.scale = options, bool(practice), int(options.scale)

    def small_frame(self, shown) -> np.ndarray:
        """The 96x96 frame for a shown observation (before enlarging)."""
        if "frame" in shown:
            return np.asarray(shown["frame"], dtype=np.uint8)
        from domains.carracing.networks import world_model_of

        return synthesized_frame(world_model_of(self.options).decode(shown["z"]))

    def frame(self, shown):
        return enlarge(self.small_frame(shown), self.scale)
