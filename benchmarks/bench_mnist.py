"""Speed figures for MNIST under a bandwidth limit.

Prints the time `ase-study train mnist` takes (full config, per stage; the result is not
saved, the cache is not touched), the assistant's per-step row-choice latency (median,
p99; the first step includes encoding the full image for the target) for every condition,
simulated episodes per second, and the time to refit the Q4 user model f_theta.
Run: .venv/bin/python benchmarks/bench_mnist.py [--episodes 100] [--skip-train]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from assistant.loop import run_episode
from assistant.timing import TimedAssistant
from domains.mnist.assist import learned_ase, make_assistant
from domains.mnist.data import load_digits
from domains.mnist.env import MNISTBandwidthEnv
from domains.mnist.models import load_or_train, train_models
from domains.mnist.users import bandwidth_user, q4_user


def _ms(values) -> str:
    v = np.asarray(values) * 1e3
    return f"{np.median(v):>8.3f} ms {np.percentile(v, 99):>8.3f} ms"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=100)
    ap.add_argument("--skip-train", action="store_true", help="do not time a full training run")
    args = ap.parse_args()
    digits = load_digits()
    if not args.skip_train:
        t0 = time.perf_counter()
        m = train_models(digits, show_bar=False)
        total = time.perf_counter() - t0
        print(f"train mnist (full config, CPU): {total:.1f} s  "
              f"(encoder {m.metrics['encoder_s']:.1f} s, latent classifier {m.metrics['classifier_s']:.1f} s, "
              f"Q4 user {m.metrics['q4_user_s']:.1f} s)")
    models = load_or_train(digits, show_bar=False)
    env = MNISTBandwidthEnv()
    indices = np.random.default_rng(0).choice(len(env.labels), args.episodes, replace=False)

    q4 = learned_ase(models, np.random.default_rng(0), fit_kwargs={"iterations": 1000})
    rng = np.random.default_rng(1)
    train_env = MNISTBandwidthEnv(split="train")
    for cond in ("random", "naive_ase"):
        a = make_assistant(cond, models, rng)
        for i in range(500):
            ep = run_episode(train_env, a, q4_user(models), options={"index": i})
            q4.record(ep.shown, ep.actions)
    t0 = time.perf_counter()
    q4.refit()
    refit_s = time.perf_counter() - t0

    print(f"{'assistant':<26} {'first step median / p99':>24} {'later steps median / p99':>25} {'episodes/s':>11}")
    rows = [
        ("unassisted", make_assistant("unassisted", models, rng), bandwidth_user),
        ("random", make_assistant("random", models, rng), bandwidth_user),
        ("ase (encoder f)", make_assistant("ase", models, rng), bandwidth_user),
        ("ase (learned f_theta, Q4)", q4, q4_user),
    ]
    for name, assistant, user_fn in rows:
        timed = TimedAssistant(assistant)
        user = user_fn(models)
        t0 = time.perf_counter()
        for i in indices:
            run_episode(env, timed, user, options={"index": int(i)})
        eps = len(indices) / (time.perf_counter() - t0)
        print(f"{name:<26} {_ms(timed.first):>24} {_ms(timed.later):>25} {eps:>11.1f}")
    print(f"refit f_theta on {len(q4.dataset)} episodes: {refit_s:.2f} s (1000 Adam iterations, batch 32)")


if __name__ == "__main__":
    main()
