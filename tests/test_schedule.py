"""Schedules: balanced Latin squares, exact counterbalancing, reproducible interleaving, seeds."""

from collections import Counter
from pathlib import Path

import pytest

from sessions.protocol import load_protocol, parse_protocol
from sessions.protocol.schedule import balanced_latin_square, build_schedule, episode_seeds, orders_needed

ROOT = Path(__file__).resolve().parent.parent


@pytest.mark.parametrize("n", range(1, 8))
def test_latin_square_is_balanced(n):
    rows = balanced_latin_square(n)
    assert len(rows) == (n if n % 2 == 0 else 2 * n) or n == 1
    for row in rows:
        assert sorted(row) == list(range(n))
    for pos in range(n):  # every condition in every position equally often
        assert len(set(Counter(r[pos] for r in rows).values())) == 1
    if n > 1:  # every ordered pair of neighbours equally often
        pairs = Counter((r[i], r[i + 1]) for r in rows for i in range(n - 1))
        assert len(pairs) == n * (n - 1) and len(set(pairs.values())) == 1


def protocol_with(conditions, ordering, episodes):
    conds = ", ".join(conditions)
    return parse_protocol(f"""
name: t
domain: gridnav
instructions: go
blocks:
  - name: b
    conditions: [{conds}]
    ordering: {ordering}
    episodes: {episodes}
""")


def block_order(schedule):
    seen = []
    for it in schedule:
        if it.kind == "episode" and it.condition not in seen:
            seen.append(it.condition)
    return tuple(seen)


@pytest.mark.parametrize(
    "conditions", [["unassisted", "naive_ase"], ["unassisted", "random", "ase"], ["unassisted", "random", "naive_ase", "ase"]]
)
@pytest.mark.parametrize("cycles", [1, 3])
def test_counterbalancing_is_exact_over_multiples_of_the_orders(conditions, cycles):
    p = protocol_with(conditions, "counterbalanced", 2 * len(conditions))
    k = orders_needed(p)
    orders = Counter(block_order(build_schedule(p, i)) for i in range(k * cycles))
    assert len(orders) == k and set(orders.values()) == {cycles}
    for pos in range(len(conditions)):
        assert len(set(Counter(o[pos] for o in orders.elements()).values())) == 1


def test_gridnav_counterbalances_the_baseline_across_participants():
    p = load_protocol(ROOT / "protocols/gridnav.yaml")
    firsts = Counter(next(it.condition for it in build_schedule(p, i) if it.block == "baseline") for i in range(12))
    assert firsts == {"unassisted": 6, "naive_ase": 6}
    for i in range(12):  # practice first, ASE last, a questionnaire after each condition's run
        s = build_schedule(p, i)
        eps = [it for it in s if it.kind == "episode"]
        assert [it.block for it in eps] == ["practice"] * 3 + ["baseline"] * 10 + ["assisted"] * 5
        assert all(it.practice for it in eps[:3]) and eps[13].retrain_before is not None
        assert sum(it.kind == "questionnaire" for it in s) == 3


def test_interleaving_is_reproducible_differs_between_participants_and_is_balanced():
    p = load_protocol(ROOT / "protocols/mnist.yaml")
    seqs = [tuple(it.condition for it in build_schedule(p, i)) for i in range(6)]
    assert seqs == [tuple(it.condition for it in build_schedule(p, i)) for i in range(6)]
    assert len(set(seqs)) == 6
    for seq in seqs:
        assert len(seq) == 25 and sorted(Counter(seq).values()) == [8, 8, 9]
    other_seed = p.model_copy(update={"seed": p.seed + 1})
    assert tuple(it.condition for it in build_schedule(other_seed, 0)) != seqs[0]


def test_episode_seeds_are_stable_and_distinct():
    a = episode_seeds(1, 0, 3)
    assert a == episode_seeds(1, 0, 3)
    assert a != episode_seeds(1, 1, 3) and a != episode_seeds(1, 0, 4) and a != episode_seeds(2, 0, 3)
    assert a != episode_seeds(1, 0, 3, attempt=1)
    assert len(set(a.values())) == 3
