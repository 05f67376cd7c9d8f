"""Frames to the browser, and the per-step timing records the store keeps.

Frames go as data-URL ``<img>`` inside ``gui.add_html`` (the fastest path measured in
``../shared/notes/viser-findings.md``) and the browser scales them to fill the window
(``object-fit: contain``): with ``image-rendering: pixelated`` when scaled up by
``keys.PIXELATED_FROM`` or more, so small domain frames stay crisp without upscaling on the
server, and smoothly below that, where pixelated would give uneven pixels and jagged text.
viser sends at most one update per 1/60 s and a newer frame replaces an unsent one: frames
are dropped, never queued, so a slow link shows fewer frames rather than older ones.
"""

from __future__ import annotations

import base64
import io
import time
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from PIL import Image


def encode_frame(rgb: np.ndarray, fmt: str = "png", quality: int = 88) -> tuple[str, int, float]:
    """(data URL, encoded bytes, encode ms) of an [H, W, 3] (or [H, W]) uint8 frame."""
    t0 = time.perf_counter()
    arr = np.asarray(rgb)
    if arr.dtype != np.uint8:
        arr = np.clip(arr, 0, 255).astype(np.uint8)
    if arr.ndim == 3 and arr.shape[2] == 4:
        arr = arr[:, :, :3]
    buf = io.BytesIO()
    img = Image.fromarray(arr)
    if fmt == "jpeg":
        img.save(buf, "JPEG", quality=quality)
        mime = "image/jpeg"
    elif fmt == "png":
        img.save(buf, "PNG", compress_level=1)
        mime = "image/png"
    else:
        raise ValueError(f"unknown image format {fmt!r}; use 'png' or 'jpeg'")
    data = buf.getvalue()
    url = f"data:{mime};base64,{base64.b64encode(data).decode('ascii')}"
    return url, len(data), (time.perf_counter() - t0) * 1000.0


@dataclass
class StepTiming:
    """What the browser path knows about one step, for the store.

    - ``t``: step index in the episode; ``frame``: id of the frame shown for it (ids grow
      over the participant's whole session, so presses on an older episode's frame are
      told apart).
    - ``frame_sent``: wall-clock time (``time.time()``) the frame was handed to viser.
    - ``lag_steps``: how many steps late the action landed: this step minus the step whose
      frame was on screen when the key event that decided this action happened. None when
      no key event landed on this step (the action is the held state carried over).
      Turn-based: 0 is a press on the current frame. Real-time: the action of step t is read
      as frame t is sent, so a reaction to frame t lands at t + 1 at the earliest; 1 is the
      best possible, larger numbers are the participant's reaction time plus the link.
    - ``key_events``: key events that landed on this step; ``stale_presses``: turn-based
      presses made on an older frame, ignored (a double press is not two actions).
    - ``wait_ms``: how long ``act`` waited for the participant (turn-based response time);
      ``paused_s``: time this step was paused (tab hidden, connection lost, experimenter);
      ``action_at``: wall-clock time the action was handed to the loop.
    """

    t: int
    frame: int
    frame_sent: float
    encode_ms: float
    frame_bytes: int
    action: Any = None
    lag_steps: int | None = None
    key_events: int = 0
    stale_presses: int = 0
    wait_ms: float = 0.0
    paused_s: float = 0.0
    action_at: float | None = None  # wall-clock time act() returned the action

    def measures(self) -> dict:
        """Flat dict for ``Step.measures`` (names prefixed so they never clash with a domain's)."""
        d = asdict(self)
        d.pop("action")
        d.pop("t")
        return {f"browser_{k}": v for k, v in d.items()}


def probe_frame(i: int, size: tuple[int, int] = (360, 480)) -> str:
    """A screening frame (JPEG data URL) about as heavy as a task frame (~15 KB at 360 x 480):
    a moving gradient with grain, different every time (nothing is cached or deduplicated)."""
    h, w = size
    y, x = np.mgrid[0:h, 0:w]
    rng = np.random.default_rng(i)
    base = ((x + 7 * i) % 256).astype(np.uint8)
    grain = rng.integers(0, 24, (h, w), dtype=np.uint8)
    img = np.stack([base, ((y + 3 * i) % 256).astype(np.uint8), (base // 2 + grain).astype(np.uint8)], axis=2)
    url, _, _ = encode_frame(img, "jpeg", quality=70)
    return url
