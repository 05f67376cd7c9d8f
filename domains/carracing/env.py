"""`ase/CarRacingDelay-v0`: gymnasium's CarRacing-v3 as in the paper's driving study, with observation delay.

- `CarRacingTask`: CarRacing-v3 (Box2D) with the study's controls (`domains.carracing.actions`:
  three keys, steering +-0.25 while held, gas pulsed automatically), the first second of
  gym's zoom-in animation skipped at reset (the car stands still through it), and an
  episode cut off after ``max_steps`` steps (1,000, 50 s at 20 steps/s, for people). The
  observation is the 96x96 frame with the step it was rendered at (``frame_t``) and a delay
  flag (always 0 here). ``info`` holds what no participant or assistant may read: the live
  ``frame``, the step's ``reward``, ``offroad`` (no wheel on a road tile), ``centre_distance`` (to the nearest
  track-centre point), the car's ``speed``.
- `ObservationDelay`: the delay, a gymnasium wrapper. With ``delay=d``, d live steps
  alternate with d delayed steps that repeat the last live frame (step t is delayed when
  (t // d) % 2 == 1), and the observation's ``delayed`` flag says so; ``delay=0`` is none.

Frames for the world model are the top 84 rows (above gym's dashboard) resized to 64x64
(`model_frame`); the participant sees the whole 96x96 frame, enlarged (`render`).
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.envs.box2d.car_racing import TRACK_WIDTH, CarRacing
from gymnasium.utils import EzPickle

from domains.carracing.actions import N_ACTIONS, continuous_action

EPISODE_STEPS = 1000
STEPS_PER_SECOND = 20
ZOOM_STEPS = 50  # gym's camera zooms in over its first second (50 physics steps)
FRAME = 96
MAX_T = 2**31 - 1
ROAD_HALF_WIDTH = TRACK_WIDTH


def observation_space() -> spaces.Dict:
    return spaces.Dict(
        {
            "frame": spaces.Box(0, 255, (FRAME, FRAME, 3), dtype=np.uint8),
            "frame_t": spaces.Box(0, MAX_T, (1,), dtype=np.int64),
            "delayed": spaces.Discrete(2),
        }
    )


def observation(frame: np.ndarray, frame_t: int, delayed: bool) -> dict:
    """Every value an array or a NumPy integer, as gymnasium's and Stable-Baselines3's checkers want."""
    return {"frame": frame, "frame_t": np.array([frame_t], dtype=np.int64), "delayed": np.int64(bool(delayed))}


def frame_step(obs: dict) -> int:
    """The step a shown frame was rendered at (``frame_t`` as the env gives it, or a plain int)."""
    return int(np.asarray(obs["frame_t"]).reshape(-1)[0])


class CarRacingTask(CarRacing):
    """The true world (see the module docstring); actions are keys: 0 none, 1 left, 2 right."""

    # gym renders its own frames through these modes; ours is rgb_array (the 96x96 frame)
    # (gym's CarRacing draws its observation through "state_pixels"; ours renders that same
    # 96x96 frame in either mode)
    metadata = {"render_modes": ["rgb_array", "state_pixels"], "render_fps": STEPS_PER_SECOND}

    def __init__(self, render_mode: str | None = None, max_steps: int = EPISODE_STEPS):
        super().__init__(render_mode=None, continuous=True)
        EzPickle.__init__(self, render_mode=render_mode, max_steps=max_steps)
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(f"render_mode must be None, 'rgb_array' or 'state_pixels', got {render_mode!r}")
        self.render_mode = render_mode
        self.max_steps = int(max_steps)
        self.action_space = spaces.Discrete(N_ACTIONS)
        self.observation_space = observation_space()
        self.steps = 0
        self._resetting = False
        self._centre: np.ndarray | None = None

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        self._resetting = True
        try:
            super().reset(seed=seed)  # gym's reset takes its first physics step through self.step(None)
        finally:
            self._resetting = False
        idle = np.zeros(3, dtype=np.float32)
        for _ in range(ZOOM_STEPS):
            super().step(idle)
        self.reward = self.prev_reward = 0.0
        self.steps = 0
        self._centre = np.asarray([(x, y) for _, _, x, y in self.track], dtype=np.float64)
        return observation(self.state, 0, False), self._info(0.0)

    def step(self, action):
        if self._resetting:
            return super().step(action)
        if not self.action_space.contains(action):
            raise ValueError(f"invalid action {action!r}; expected 0 (none), 1 (left) or 2 (right)")
        _, reward, terminated, _, _ = super().step(continuous_action(int(action), self.steps))
        self.steps += 1
        truncated = (not terminated) and self.steps >= self.max_steps
        return observation(self.state, self.steps, False), float(reward), bool(terminated), truncated, self._info(float(reward))

    def _render_road(self, zoom, translation, angle):
        """gym's road drawing, vectorised to the same pixels (`domains.carracing.drawing`)."""
        from domains.carracing.drawing import draw_road

        draw_road(self, zoom, translation, angle, super()._render_road)

    def render(self):
        if self.render_mode is None:
            return None
        return np.array(self.state, copy=True)

    # -- the true state ----------------------------------------------------------------
    @property
    def offroad(self) -> bool:
        return not any(w.tiles for w in self.car.wheels)

    def centre_distance(self) -> float:
        p = np.asarray(self.car.hull.position, dtype=np.float64)
        return float(np.sqrt(((self._centre - p) ** 2).sum(axis=1).min()))

    def _info(self, reward: float) -> dict:
        v = self.car.hull.linearVelocity
        return {
            "t": self.steps,
            "reward": reward,
            "frame": self.state,
            "offroad": self.offroad,
            "centre_distance": self.centre_distance(),
            "speed": float(math.hypot(v[0], v[1])),
        }


class ObservationDelay(gym.Wrapper):
    """d live steps, then d steps that repeat the last live frame, flagged (see the module docstring)."""

    def __init__(self, env: gym.Env, delay: int):
        super().__init__(env)
        if int(delay) < 0:
            raise ValueError(f"delay must be >= 0, got {delay}")
        self.delay = int(delay)
        self._last: dict | None = None

    def is_delayed(self, t: int) -> bool:
        return self.delay > 0 and (int(t) // self.delay) % 2 == 1

    def _delayed(self, obs: dict) -> dict:
        t = frame_step(obs)
        if self.is_delayed(t) and self._last is not None:
            return observation(self._last["frame"].copy(), frame_step(self._last), True)
        self._last = obs
        return obs

    def reset(self, **kwargs):
        self._last = None
        obs, info = self.env.reset(**kwargs)
        return self._delayed(obs), info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        return self._delayed(obs), reward, terminated, truncated, info


def make_delay_env(delay: int = 5, max_steps: int = EPISODE_STEPS, render_mode: str | None = None) -> ObservationDelay:
    """The registered ``ase/CarRacingDelay-v0``."""
    return ObservationDelay(CarRacingTask(render_mode=render_mode, max_steps=max_steps), delay)


def model_frame(frame: np.ndarray) -> np.ndarray:
    """The world model's view of a frame: the top 84 rows resized to 64x64, float32 [3, 64, 64] in [0, 1]."""
    from PIL import Image

    img = Image.fromarray(np.asarray(frame, dtype=np.uint8)[:84]).resize((64, 64), Image.BILINEAR)
    return np.ascontiguousarray(np.asarray(img, dtype=np.float32).transpose(2, 0, 1) / 255.0)
