"""The tabular kind's sparse backend (domains/kinds/sparse_tabular.py): spec checks, the
filter against the dense one, the conditions, the fit, the user, and the belief map."""

import numpy as np
import pytest

from assistant.bayes import predict, smooth_log
from domains.base import AssistantContext, Demo, DomainOptions
from domains.kinds.sparse_tabular import (
    SparseFilterUser,
    SparseTabularFamily,
    SparseTabularModels,
    SparseTabularSpec,
    make_sparse_user,
    sparse_conditions,
)
from domains.kinds.tabular import FLOOR, BayesUserOptions, TemperatureUserOptions, draw_tabular_beliefs

N, NOTHING = 6, 6  # states 0..5; observations: a cell 0..5, or nothing


def _next_state() -> np.ndarray:
    s = np.arange(N)
    return np.stack([np.maximum(s - 1, 0), np.minimum(s + 1, N - 1), s])  # left, right, stay


def corridor_spec(**kw) -> SparseTabularSpec:
    """A corridor: a noisy cell report (0..5) or nothing (6); the assistant sees the cell."""
    near = np.full((N, N), 0.5 / (N - 1)) + np.eye(N) * (0.5 - 0.5 / (N - 1))

    def log_likelihood(obs, theta):
        if obs == NOTHING:
            return np.zeros(N)
        return np.log(near[:, obs] + FLOOR)

    def evidence(obs, info):
        return np.where(np.arange(N) == info["state"], 0.0, np.log(FLOOR))

    spec = dict(
        next_state=_next_state(),
        log_likelihood=log_likelihood,
        evidence=evidence,
        admissible=lambda info: [info["state"], (info["state"] + 1) % N, NOTHING],
        horizon=20,
        step_cost=2.0,
        xy=np.stack([np.arange(N), np.zeros(N, int)], axis=1),
    )
    spec.update(kw)
    return SparseTabularSpec(**spec)


def theta_spec() -> SparseTabularSpec:
    """Cell reports weighted by theta: theta * 1[s = o] + (1 - theta) * mean; nothing uninformative."""

    def log_likelihood(obs, theta):
        if obs == NOTHING:
            return np.zeros(N)
        match = (np.arange(N) == obs).astype(float)
        return np.log(theta * match + (1.0 - theta) * match.mean() + FLOOR)

    return corridor_spec(log_likelihood=log_likelihood)


def test_spec_refuses_bad_dynamics_naming_the_field():
    with pytest.raises(ValueError, match="SparseTabularSpec.next_state"):
        corridor_spec(next_state=_next_state() + 1)  # an index past the last state
    with pytest.raises(ValueError, match="SparseTabularSpec.next_state"):
        corridor_spec(next_state=_next_state().astype(float))
    with pytest.raises(ValueError, match="SparseTabularSpec.xy"):
        corridor_spec(xy=np.zeros((N - 1, 2), int))
    with pytest.raises(ValueError, match="SparseTabularSpec.horizon"):
        corridor_spec(horizon=0)


def test_sparse_prediction_matches_the_dense_filter():
    models = SparseTabularModels(corridor_spec(dyn_smoothing=0.2))
    dense = np.zeros((3, N, N))
    for a, nxt in enumerate(_next_state()):
        dense[a, np.arange(N), nxt] = 1.0
    b = np.log(np.random.default_rng(0).dirichlet(np.ones(N)))
    model = models.belief_model(1.0)
    for a in range(3):
        np.testing.assert_allclose(model.predict(b, a), predict(b, smooth_log(dense, 0.2)[a]), atol=1e-12)


def test_policy_walks_to_the_goal_and_is_cached():
    models = SparseTabularModels(corridor_spec())
    pol = models.log_policy(4)
    assert int(np.argmax(pol[1])) == 1 and int(np.argmax(pol[5])) == 0  # right from 1, left from 5
    assert models.log_policy(4) is pol


def test_conditions_show_admissible_observations_and_ase_tracks_the_true_state():
    models = SparseTabularModels(corridor_spec())
    conds = sparse_conditions(lambda options: models)
    info = {"state": 2}
    for name in ("random", "naive_ase", "ase"):
        ctx = AssistantContext(DomainOptions(), np.random.default_rng(1), user_model=models.belief_model(1.0))
        shown = conds[name].make(ctx).reset(0, info)
        assert shown in (2, 3, NOTHING), name
    ase = conds["ase"].make(AssistantContext(DomainOptions(), np.random.default_rng(1), user_model=models.belief_model(1.0)))
    assert ase.reset(0, info) == 2  # the true cell's report brings the user closest
    assert int(np.argmax(ase.belief)) == 2
    with pytest.raises(ValueError, match="user model"):
        conds["ase"].make(AssistantContext(DomainOptions(), np.random.default_rng(1)))


def _demos(models, theta: float, episodes: int = 30) -> list[Demo]:
    rng = np.random.default_rng(7)
    user = make_sparse_user(models, BayesUserOptions(theta=theta, dyn_smoothing=0.2), rng)
    demos = []
    for _ in range(episodes):
        goal, s = int(rng.integers(N)), int(rng.integers(N))
        user.reset(goal)
        shown, actions = [], []
        for _ in range(8):
            o = s if rng.random() < 0.7 else int(rng.integers(N))
            shown.append(o)
            actions.append(user.act(o))
            s = int(_next_state()[actions[-1], s])
        demos.append(Demo(shown, actions, goal))
    return demos


@pytest.mark.parametrize("true_theta", [0.0, 1.0])
def test_family_fit_prefers_the_theta_that_made_the_demonstrations(true_theta):
    models = SparseTabularModels(theta_spec())
    family = SparseTabularFamily(lambda options: models)
    assert family.initial(DomainOptions()).params == {"theta": 1.0}
    version = family.fit(_demos(models, true_theta), DomainOptions(), seed=0)
    assert abs(version.params["theta"] - true_theta) < 0.1
    assert min(version.losses) == pytest.approx(-models.action_log_likelihood(version.params["theta"], _demos(models, true_theta)))
    assert family.fit([], DomainOptions(), seed=0).params == {"theta": 1.0}
    assert family.load(version, DomainOptions()).params == {"theta": version.params["theta"]}


def test_user_temperature_and_forget_change_its_draws_only_when_set():
    models = SparseTabularModels(corridor_spec())

    def actions(user_options) -> list[int]:
        user = make_sparse_user(models, user_options, np.random.default_rng(3))
        user.reset(4)
        return [user.act(o) for o in (1, 2, NOTHING, 3, NOTHING, NOTHING, 4, 4) * 4]

    plain = actions(BayesUserOptions())
    assert actions(TemperatureUserOptions(temperature=1.0)) == plain
    assert actions(TemperatureUserOptions(temperature=50.0)) != plain
    forgetful = SparseFilterUser(models.belief_model(0.0), models.log_policy, np.random.default_rng(3), forget=1.0)
    forgetful.reset(4)
    forgetful.act(1)
    forgetful.act(NOTHING)  # forgets every step: back to the uniform prior, nothing learnt
    np.testing.assert_allclose(forgetful.log_belief, models.log_init)


def test_belief_map_takes_the_walkable_mask():
    walkable = np.ones((2, N), bool)
    walkable[1] = False
    spec = corridor_spec(walkable=walkable)
    b = np.full(N, -np.log(N))
    img = draw_tabular_beliefs(spec, b, b, 2)
    plain = draw_tabular_beliefs(corridor_spec(), b, b, 2)
    assert img.shape[0] > plain.shape[0]  # two rows of cells, not one
    assert (img == (60, 60, 60)).all(-1).any()  # closed cells greyed
