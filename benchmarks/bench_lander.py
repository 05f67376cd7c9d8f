"""Speed figures for the tilt lander (prints numbers; not a test).

- fitting theta on 15 unassisted episodes of the half-angle user: the first fit in the
  process (includes torch's one-off warm-up) and warm fits (median) of `LanderFamily.fit`
  (what the retrainer runs, from scratch each time), with this repo's settings and with the
  original code's (Adam lr 1e-3, mini-batches of 32, 5000 iterations);
- headless throughput: physics steps/s and whole episodes/s through `run_episode`
  (VirtualClock) with a simulated user;
- the participant's frame: milliseconds per `render_screen` at full and half scale;
- real time: 45 ticks of RealTimeClock(15) through `run_episode`, achieved rate and the
  worst lateness against the 1/15 s schedule;
- the whole pipeline: one `ase-study simulate lander` (10 + 5 + 10 episodes, 6 fits)
  through the session runner and store, where `sessions.run.simulate.run_simulation` exists.

    .venv/bin/python benchmarks/bench_lander.py [--repeats 5]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from assistant.loop import RealTimeClock, VirtualClock, run_episode  # noqa: E402
from assistant.perception import fit_perception_model  # noqa: E402
from domains.base import AssistantContext, Demo  # noqa: E402
from domains.lander.env import NOOP, TiltLanderEnv  # noqa: E402
from domains.lander.plugin import PLUGIN  # noqa: E402
from domains.lander.render import render_screen  # noqa: E402
from domains.lander.user_model import N_ACTIONS, ThrusterPolicy, user_model  # noqa: E402
from domains.lander.users import simulated_user  # noqa: E402

OPTIONS = PLUGIN.options({})
FIT = OPTIONS.fit.model_dump()


def unassisted():
    return PLUGIN.conditions()["unassisted"].make(AssistantContext(OPTIONS, np.random.default_rng(0)))


def collect(episodes: int, seed: int = 0):
    env, user, una = TiltLanderEnv(), simulated_user("half", np.random.default_rng(seed)), unassisted()
    demos, steps = [], 0
    t0 = time.perf_counter()
    for i in range(episodes):
        ep = run_episode(env, una, user, seed=seed * 1000 + i, clock=VirtualClock(), measure=PLUGIN.measures)
        demos.append(Demo(ep.shown, ep.actions, None))
        steps += len(ep.steps)
    return demos, steps, time.perf_counter() - t0


def time_family_fit(demos):
    t0 = time.perf_counter()
    version = PLUGIN.user_model.fit(demos, OPTIONS, seed=0)
    return time.perf_counter() - t0, version


def time_fit(shown, actions, **kwargs):
    model, policy = user_model(), ThrusterPolicy()
    t0 = time.perf_counter()
    fit = fit_perception_model(model, policy, shown, actions, n_actions=N_ACTIONS, **kwargs)
    return time.perf_counter() - t0, fit, model.parameters_dict()["theta"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()

    demos, steps, sim_s = collect(15)
    shown = np.concatenate([np.asarray(d.shown) for d in demos])
    actions = np.concatenate([np.asarray(d.actions) for d in demos])
    print(
        f"data: 15 unassisted episodes of the half-angle user, {steps} steps "
        f"(actions none/left/right = {np.bincount(actions, minlength=3).tolist()})"
    )
    print(f"headless run_episode with a simulated user: {15 / sim_s:.1f} episodes/s, {steps / sim_s:.0f} steps/s")

    first, version = time_family_fit(demos)
    warm = [time_family_fit(demos) for _ in range(args.repeats)]
    med = statistics.median(w[0] for w in warm)
    theta = version.params["theta"]
    print(
        f"LanderFamily.fit on 15 episodes (full-batch Adam, lr {FIT['lr']}): first call {first:.3f} s "
        f"(includes torch.optim's one-off import of torch._dynamo), "
        f"warm median {med:.3f} s over {args.repeats} (min {min(w[0] for w in warm):.3f}, max {max(w[0] for w in warm):.3f}), "
        f"{len(version.losses)} iterations, theta = [{theta[0]:.4f}, {theta[1]:.4f}] (true user: [0, {1 / np.pi:.4f}])"
    )
    orig_s, orig_fit, orig_theta = time_fit(shown, actions, lr=1e-3, iterations=5000, batch_size=32)
    print(
        f"fit with the original settings (lr 1e-3, batch 32, 5000 iterations): {orig_s:.3f} s, "
        f"theta = [{orig_theta[0]:.4f}, {orig_theta[1]:.4f}]"
    )

    env = TiltLanderEnv()
    env.reset(seed=0)
    n, t0 = 0, time.perf_counter()
    for seed in range(20):
        env.reset(seed=seed)
        while True:
            n += 1
            _, _, term, trunc, _ = env.step(NOOP)
            if term or trunc:
                break
    print(f"env.step (Box2D): {n / (time.perf_counter() - t0):.0f} steps/s")

    env.reset(seed=1)
    for _ in range(40):
        env.step(NOOP)
    for scale in (1.0, 0.5):
        render_screen(env, 0.2, scale=scale)
        reps, t0 = 200, time.perf_counter()
        for k in range(reps):
            render_screen(env, 0.01 * k, scale=scale)
        frame = render_screen(env, 0.2, scale=scale)
        print(f"render_screen at scale {scale} ({frame.shape[1]}x{frame.shape[0]}): {(time.perf_counter() - t0) / reps * 1e3:.2f} ms/frame")

    class Ticks:
        def __init__(self):
            self.times = []

        def reset(self, task):
            pass

        def act(self, shown):
            self.times.append(time.monotonic())
            return NOOP

    ticks = Ticks()
    run_episode(TiltLanderEnv(max_steps=45), unassisted(), ticks, seed=0, clock=RealTimeClock(15))
    t = np.array(ticks.times)
    late = (t - t[0]) - np.arange(len(t)) / 15
    print(
        f"RealTimeClock(15) through run_episode: {(len(t) - 1) / (t[-1] - t[0]):.2f} steps/s over {len(t)} ticks, "
        f"worst lateness {late.max() * 1e3:.1f} ms"
    )

    try:
        from sessions.run.simulate import run_simulation
    except ImportError as exc:
        print(f"simulate lander through the session pipeline: not available ({exc})")
        return
    t0 = time.perf_counter()
    result = run_simulation("lander", ["--episodes", "10", "--seed", "0"])
    print(
        f"simulate lander (10 + 5 + 10 episodes, half-angle user) through runner and store: {time.perf_counter() - t0:.2f} s, "
        f"exaggeration {result['exaggeration']:.3f}, mean tilt unassisted {result['conditions']['unassisted']['tilt_mean']:.4f} "
        f"vs ASE {result['conditions']['ase']['tilt_mean']:.4f}"
    )


if __name__ == "__main__":
    main()
