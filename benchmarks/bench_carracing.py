"""Speed figures for Car Racing with observation delay (prints numbers; not a test).

- the assistant's step during a delay, what a 20 steps/s frame (50 ms) must leave room
  for: one RNN step, the mixture mode and the VAE decoding of the predicted frame up to the
  participant's 96x96 frame (`WorldModelASE.step` + `CarRacingScreen.small_frame`);
  median and p99 over the delayed steps of driven episodes; the live step (encode + RNN
  step) beside it;
- the world model's training time for both presets: the figure stored in the cached
  weights' metrics when they were trained (``ase-study train carracing --preset P``), or
  measured now with ``--train tiny`` / ``--train default``;
- headless simulation throughput: steps/s of one ASE episode with the simulated driver.

    .venv/bin/python benchmarks/bench_carracing.py [--preset default] [--episodes 3] [--train tiny]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from assistant.loop import run_episode  # noqa: E402
from domains.carracing.conditions import WorldModelASE  # noqa: E402
from domains.carracing.networks import PRESETS, TrainConfig, cache_path, load_or_train, load_weights, world_model_for  # noqa: E402
from domains.carracing.plugin import PLUGIN  # noqa: E402
from domains.carracing.render import CarRacingScreen  # noqa: E402
from domains.carracing.users import Driver  # noqa: E402


def assistant_steps(wm, options, episodes: int, steps: int) -> tuple[list[float], list[float]]:
    """Milliseconds per assistant step (delayed: RNN step + mode + decode; live: encode + RNN step)."""
    screen = CarRacingScreen(options, practice=False)
    driver = Driver(wm, np.random.default_rng(0))
    delayed, live = [], []
    for e in range(episodes):
        env = PLUGIN.make_env(options)
        obs, info = env.reset(seed=100 + e)
        ase = WorldModelASE(wm)
        driver.reset(None)
        shown = ase.reset(obs, info)
        for _ in range(steps):
            key = driver.act(shown)
            obs, _, term, trunc, info = env.step(key)
            t0 = time.perf_counter()
            shown = ase.step(key, obs, info)
            screen.small_frame(shown)
            ms = 1000 * (time.perf_counter() - t0)
            (delayed if obs["delayed"] else live).append(ms)
            if term or trunc:
                break
        env.close()
    return delayed, live


def stats(ms: list[float]) -> str:
    a = np.asarray(ms)
    return f"median {np.median(a):.2f} ms, p99 {np.percentile(a, 99):.2f} ms, max {a.max():.2f} ms ({len(a)} steps)"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--preset", choices=PRESETS, default="default", help="the world model to time (default: default)")
    p.add_argument("--weights", default=None, help="a weights file instead of the preset's cache")
    p.add_argument("--episodes", type=int, default=3)
    p.add_argument("--steps", type=int, default=200)
    p.add_argument("--train", choices=PRESETS, action="append", default=[], help="train this preset now and time it")
    args = p.parse_args()

    for preset in args.train:
        t0 = time.perf_counter()
        m = load_or_train(TrainConfig.preset(preset), retrain=True, show_bar=True)
        print(f"train {preset}: {time.perf_counter() - t0:.1f} s now ({m.metrics})")
    for preset in PRESETS:
        path = cache_path(TrainConfig.preset(preset))
        if path.is_file():
            m = load_weights(path).metrics
            parts = ", ".join(f"{k[:-2]} {m[k]:.0f} s" for k in ("rollouts_s", "vae_s", "rnn_s", "policy_s") if k in m)
            print(f"training time, preset {preset}: {m['train_s']:.1f} s ({parts}), as measured when trained")
        else:
            print(f"training time, preset {preset}: not cached (ase-study train carracing --preset {preset})")

    wm = load_weights(args.weights) if args.weights else world_model_for(args.preset)
    options = PLUGIN.options(
        {"delay": 5, "max_steps": args.steps, "preset": args.preset, **({"weights": args.weights} if args.weights else {})}
    )
    delayed, live = assistant_steps(wm, options, args.episodes, args.steps)
    print(f"assistant step during a delay (RNN step + mode + decode to the frame): {stats(delayed)}")
    print(f"assistant step on a live frame (encode + RNN step): {stats(live)}")
    print("  target: p99 < 10 ms of the 50 ms frame at 20 steps/s")

    ase = PLUGIN.conditions()["ase"]
    from domains.base import AssistantContext

    env = PLUGIN.make_env(options)
    t0 = time.perf_counter()
    ep = run_episode(
        env,
        ase.make(AssistantContext(options, np.random.default_rng(0), wm)),
        Driver(wm, np.random.default_rng(0)),
        seed=7,
        measure=PLUGIN.measures,
    )
    dt = time.perf_counter() - t0
    env.close()
    print(f"headless ASE episode with the simulated driver: {len(ep.steps)} steps in {dt:.2f} s ({len(ep.steps) / dt:.0f} steps/s)")


if __name__ == "__main__":
    main()
