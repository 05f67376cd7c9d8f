"""The generic latent-synthesis pieces (assistant/latent.py) that the MNIST domain builds on.

Checked against brute force: torch's own LSTM, and scoring each candidate by re-running the
whole shown sequence from scratch.
"""

import numpy as np
import pytest
import torch
from torch import nn

from assistant.latent import (
    LatentSynthesisAssistant,
    NumpyLSTM,
    RNNUserModel,
    SequenceDemo,
    fit_rnn_user_model,
    nearest_latent,
)


def _lstm(seed=0, d=6, h=5):
    torch.manual_seed(seed)
    return nn.LSTM(d, h, batch_first=True)


def test_numpy_lstm_matches_torch():
    lstm = _lstm()
    x = np.random.default_rng(0).normal(size=(9, 6))
    with torch.no_grad():
        out, (h, c) = lstm(torch.as_tensor(x[None], dtype=torch.float32))
    npl = NumpyLSTM(lstm)
    hn, cn = npl.run(x)
    assert np.allclose(hn[0], h[0, 0].numpy(), atol=1e-5) and np.allclose(cn[0], c[0, 0].numpy(), atol=1e-5)
    # a batch of candidates from one state equals each candidate run alone
    state = npl.run(x[:4])
    batch = npl.step(state, x[4:9])
    for k in range(5):
        alone = npl.step(state, x[4 + k : 5 + k])
        assert np.allclose(batch[0][k], alone[0][0]) and np.allclose(batch[1][k], alone[1][0])


def test_nearest_latent_is_the_euclidean_argmin_with_random_ties():
    target = np.array([1.0, 0.0])
    means = np.array([[0.0, 0.0], [1.0, 0.5], [3.0, 0.0]])
    k, d2 = nearest_latent(target, means, np.random.default_rng(0))
    assert k == 1 and np.allclose(d2, [1.0, 0.25, 4.0])
    tied = np.array([[1.0, 1.0], [1.0, -1.0], [5.0, 5.0]])
    picks = {nearest_latent(target, tied, np.random.default_rng(s))[0] for s in range(30)}
    assert picks == {0, 1}


def _candidates(obs, info, shown_keys):
    keys = np.array([k for k in range(len(info["items"])) if k not in shown_keys])
    return info["items"][keys], keys


def test_greedy_choice_equals_brute_force_rerun_of_every_sequence():
    lstm = _lstm(1)
    items = np.random.default_rng(2).normal(size=(7, 6))
    info = {"items": items}
    a = LatentSynthesisAssistant(NumpyLSTM(lstm), _candidates, lambda o, i: i["items"], np.random.default_rng(0))
    shown = [a.reset(None, info)]
    for _ in range(6):
        shown.append(a.step(0, None, info))

    def latent(seq):
        with torch.no_grad():
            _, (h, _) = lstm(torch.as_tensor(np.asarray(seq)[None], dtype=torch.float32))
        return h[0, 0].numpy()

    target = latent(items)
    prefix, used = [], set()
    for t in range(7):
        best = min((k for k in range(7) if k not in used), key=lambda k: np.sum((latent(prefix + [items[k]]) - target) ** 2))
        assert a.keys[t] == best
        assert np.array_equal(shown[t], items[best])
        prefix.append(items[best])
        used.add(best)
    assert sorted(a.keys) == list(range(7))  # nothing shown twice


def test_policy_readout_is_the_heads_softmax():
    net = RNNUserModel(obs_dim=6, n_actions=4, hidden=5)
    x = np.random.default_rng(0).normal(size=(3, 6))
    m = net.latent_model("policy")
    p = m.mean(m.run(x))[0]
    with torch.no_grad():
        ref = torch.softmax(net(torch.as_tensor(x[None], dtype=torch.float32))[0, -1], -1).numpy()
    assert np.allclose(p, ref, atol=1e-5) and abs(p.sum() - 1) < 1e-9
    with pytest.raises(ValueError):
        net.latent_model("nonsense")


def _teacher_demos(n, seed, lengths=(8,)):
    """A user whose answer is the sign pattern of the running sum of the first input feature."""
    rng = np.random.default_rng(seed)
    demos = []
    for i in range(n):
        t = lengths[i % len(lengths)]
        obs = rng.normal(size=(t, 6)).astype(np.float32)
        actions = (np.cumsum(obs[:, 0]) > 0).astype(np.int64) + 2 * (obs[:, 1] > 0)
        demos.append(SequenceDemo(obs, actions))
    return demos


def test_fit_learns_a_users_answers_from_variable_length_episodes():
    torch.manual_seed(0)
    net = RNNUserModel(obs_dim=6, n_actions=4, hidden=16)
    train, held_out = _teacher_demos(300, 0, lengths=(5, 8, 11)), _teacher_demos(100, 1)

    def accuracy():
        with torch.no_grad():
            logits = net(torch.as_tensor(np.stack([d.observations for d in held_out])))
        return float((logits.argmax(-1).numpy() == np.stack([d.actions for d in held_out])).mean())

    before = accuracy()
    result = fit_rnn_user_model(net, train, iterations=400, lr=1e-2, batch_size=32, seed=0)
    after = accuracy()
    assert np.mean(result.losses[-20:]) < 0.5 * np.mean(result.losses[:20])
    assert before < 0.5 and after > 0.85


def test_fit_is_deterministic_given_its_data_and_seed():
    """What a user-model family relies on: the same start, data and seed give the same weights."""
    demos = _teacher_demos(20, 0)

    def fit(seed):
        torch.manual_seed(3)
        net = RNNUserModel(obs_dim=6, n_actions=4, hidden=5)
        result = fit_rnn_user_model(net, demos, iterations=15, seed=seed)
        return net, result

    (a, ra), (b, rb), (c, _) = fit(1), fit(1), fit(2)
    assert ra.losses == rb.losses and ra.iterations == 15 and ra.episodes == 20
    assert all(torch.equal(x, y) for x, y in zip(a.state_dict().values(), b.state_dict().values()))
    assert not all(torch.equal(x, y) for x, y in zip(a.state_dict().values(), c.state_dict().values()))
    assert fit_rnn_user_model(RNNUserModel(6, 4, 5), [], iterations=5).iterations == 0  # no data: nothing done


def test_cosine_schedule_starts_at_the_full_step_size_and_unknown_schedules_are_refused():
    demos = _teacher_demos(40, 0)
    torch.manual_seed(0)
    net = RNNUserModel(obs_dim=6, n_actions=4, hidden=5)
    fit_rnn_user_model(net, demos, iterations=30, seed=0, lr_schedule="cosine")
    before = [p.detach().clone() for p in net.parameters()]
    # a cosine fit takes its first step at the full lr: a one-step fit equals the constant one
    a, b = (RNNUserModel(6, 4, 5) for _ in range(2))
    for m in (a, b):
        m.load_state_dict(net.state_dict())
    fit_rnn_user_model(a, demos, iterations=1, seed=1, lr_schedule="cosine")
    fit_rnn_user_model(b, demos, iterations=1, seed=1, lr_schedule="constant")
    assert all(torch.equal(x, y) for x, y in zip(a.parameters(), b.parameters()))
    assert not all(torch.equal(x, y) for x, y in zip(a.parameters(), before))
    with pytest.raises(ValueError, match="lr_schedule"):
        fit_rnn_user_model(net, demos, iterations=1, lr_schedule="linear")
