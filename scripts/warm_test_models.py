"""Train the tests' tiny models into the user cache before pytest starts (scripts/test.sh).

On a clean machine the first test that needs the tiny Car Racing world model (or the MNIST
networks) would train it inside its own call, against pytest-timeout's limit and while the
other xdist worker competes for the CPU; trained here first, every test finds it cached
(`domains.cache.load_or_build`, keyed by the code and configuration that make it). A model
already cached loads in a second. ``--only carracing|mnist`` trains one family (test.sh runs
the two side by side, one per core).
"""

from __future__ import annotations

import argparse
import time


def carracing() -> None:
    from domains.carracing.testing import tiny_world_model

    tiny_world_model()


def mnist() -> None:
    from domains.mnist.testing import micro_models, tiny_models

    micro_models()
    tiny_models(0)


FAMILIES = {"carracing": carracing, "mnist": mnist}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", choices=sorted(FAMILIES), action="append", help="train this family only (repeatable)")
    for name in parser.parse_args().only or sorted(FAMILIES):
        start = time.perf_counter()
        FAMILIES[name]()
        print(f"test models: {name} ready in {time.perf_counter() - start:.0f} s", flush=True)


if __name__ == "__main__":
    main()
