"""Simulated MNIST episodes stepped together (`MNISTPlugin.run_batch`).

Each job is one episode of `assistant.loop.run_episode` with a `MNISTBandwidthEnv`, one of
the domain's conditions and a `users.LatentLabelUser`; here all of them advance one row at
a time together. Per step, every episode's simulated user (its LSTM and labelling head)
and every ASE episode's candidate search (Eq. 3: each unshown row fed to the predicted
user's LSTM, the one landing nearest the target latent shown) are a few array calls over
all the jobs that share a network, not a Python loop of tiny ones. ASE episodes with the
same model on the same digit (a block's ``tasks`` give every participant the same digits)
make the same search, so it is made once for all of them, until a tie, broken by each
episode's own generator, parts them.

The same numbers, not merely close ones: the networks are `NumpyLSTM` / `NumpyMLP`
copies in float64, and each job keeps its own leading axis, so every product is the
matrix product its one-at-a-time step makes (`np.matmul` over a stack calls the same
BLAS kernel per job: [1, H] @ [H, 4H] for a state, [K, 56] @ [56, 4H] for K candidates),
and the elementwise functions and the reductions over the last axis are the same per
element. A row's input product ``x @ w_ih`` is made once per episode for all 28 rows when
it is exact whatever the order of its sum (`_exact_inputs`), and gathered per step.
Every random draw still comes from the episode's own generators, in the order the
one-at-a-time path makes them, so a batched episode is the same episode, bit for bit
(`tests/test_mnist_batch.py` compares the stores row by row and replays the batched one).

Observations come back in the codec's stored form (``[row, "0110..."]``, what
`RowCodec.encode` gives for a row and passes through unchanged; ``decode`` makes the
exact float32 row of it), made once per digit: encoding 56 floats per step would cost
more than the step.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from gymnasium.utils import seeding

from assistant.latent import LatentSynthesisAssistant, NumpyLSTM
from assistant.loop import Episode, Step
from domains.base import AssistantContext, BatchedEpisode, EpisodeJob
from domains.mnist.conditions import CONDITIONS, RandomRows
from domains.mnist.data import N_ROWS, OBS_DIM, SIDE, RowCodec, load_digits, row_observation
from domains.mnist.env import NOT_SURE, score
from domains.mnist.users import SIMULATED_USERS, LatentLabelUser

CHUNK = 512  # jobs stepped as one array: large enough to amortise a call, small enough for the cache
_CODEC = RowCodec()


def supports(jobs: list[EpisodeJob]) -> bool:
    """Jobs this module can step: the domain's own conditions and simulated users."""
    return all(j.condition in CONDITIONS and any(j.user is u for u in SIMULATED_USERS.values()) for j in jobs)


def run_batch(jobs: list[EpisodeJob], measures) -> list[BatchedEpisode]:
    """Every job's episode, as `run_episode` would have run it alone (see the module doc);
    ``measures``: the plugin's step measures."""
    # episodes on the same digit (the same env seed: a block's ``tasks``) side by side, so that
    # ASE episodes with the same model on it search once (`_run_chunk`)
    order = sorted(range(len(jobs)), key=lambda i: (jobs[i].condition, str(jobs[i].seeds["env"])))
    out: list[BatchedEpisode | None] = [None] * len(jobs)
    for start in range(0, len(jobs), CHUNK):
        part = order[start : start + CHUNK]
        for i, result in zip(part, _run_chunk([jobs[i] for i in part], measures)):
            out[i] = result
    return out  # type: ignore[return-value]


# -- the networks on stacked jobs ------------------------------------------------------------
def _lstm_step(model: NumpyLSTM, h: np.ndarray, c: np.ndarray, x_proj: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """`NumpyLSTM.step` for [J, K, .] arrays, given the input products ``x_proj = x @ w_ih``
    ([J, K, 4H]); ``h``, ``c`` are [J, 1, H] (broadcast over K, as the step broadcasts one
    state). The same operations on the same numbers, in place where the step makes temporaries
    (`assistant.latent._sigmoid` is ``0.5 * (tanh(0.5 x) + 1)``)."""
    gates = x_proj + (h @ model.w_hh + model.bias)
    H = model.hidden
    g = np.tanh(gates[..., 2 * H : 3 * H])
    for s in (gates[..., : 2 * H], gates[..., 3 * H :]):  # the sigmoid of i, f and o
        np.multiply(s, 0.5, out=s)
        np.tanh(s, out=s)
        s += 1.0
        s *= 0.5
    np.multiply(gates[..., :H], g, out=g)  # i * g
    c = gates[..., H : 2 * H] * c  # f * c
    c += g
    h = np.tanh(c)
    h *= gates[..., 3 * H :]  # o * tanh(c)
    return h, c


def _mean(model: NumpyLSTM, h: np.ndarray) -> np.ndarray:
    return h if model.readout is None else model.readout(h)


def _mlp(head, x: np.ndarray) -> np.ndarray:
    """`NumpyMLP` (or any callable head) on [J, 1, d] states, one product per job."""
    layers = getattr(head, "layers", None)
    if layers is None:
        return np.stack([head(row) for row in x])
    for kind, w, b in layers:
        x = x @ w + b if kind == "linear" else np.maximum(x, 0.0)
    return x


def _exact_inputs(w_ih: np.ndarray) -> bool:
    """Whether ``x @ w_ih`` is exact for every row observation x (a one-hot row index and 0/1
    pixels), so that it is the same number in any order of summation (BLAS sums in an order
    that depends on the shape): the weights are float32 numbers (as copied from torch), and
    every sum of a subset of a column's weights fits in float64's 53 bits above the finest
    weight's last bit."""
    nonzero = np.abs(w_ih[w_ih != 0])
    if nonzero.size == 0:
        return True
    if not np.array_equal(w_ih.astype(np.float32).astype(np.float64), w_ih):
        return False
    ulp = 2.0 ** (np.floor(np.log2(nonzero.min())) - 23)
    return float(np.abs(w_ih).sum(axis=0).max()) < 2.0**53 * ulp


@dataclass
class _Net:
    """One LSTM and the jobs that run it: their rows of the chunk and their state."""

    model: NumpyLSTM
    rows: np.ndarray
    h: np.ndarray
    c: np.ndarray
    proj: np.ndarray | None  # [J, 28, 4H]: each job's rows times w_ih, when exact (else None)

    @classmethod
    def of(cls, model: NumpyLSTM, rows: list[int], obs: np.ndarray) -> _Net:
        rows_ = np.asarray(rows, dtype=int)
        z = np.zeros((len(rows_), 1, model.hidden))
        proj = obs[rows_] @ model.w_ih if _exact_inputs(model.w_ih) else None
        return cls(model, rows_, z, z.copy(), proj)

    def inputs(self, keys: np.ndarray, obs: np.ndarray) -> np.ndarray:
        """``x @ w_ih`` of the rows ``keys`` [J, K] of each job's digit: [J, K, 4H]."""
        j = np.arange(len(self.rows))[:, None]
        if self.proj is not None:
            return self.proj[j, keys]
        return obs[self.rows[:, None], keys] @ self.model.w_ih


def _groups(nets: list[tuple | None]) -> list[list[int]]:
    """The jobs that run the same networks (the same objects), in job order."""
    out: dict[tuple, list[int]] = {}
    for i, net in enumerate(nets):
        if net is not None:
            out.setdefault(tuple(id(x) for x in net), []).append(i)
    return list(out.values())


@lru_cache(maxsize=4096)
def _stored_rows(data_dir: str | None, split: str, k: int) -> tuple:
    """The codec's stored form of digit k's 28 rows (`RowCodec.encode`)."""
    image = load_digits(data_dir).split(split)[0][k]
    return tuple(_CODEC.encode(row_observation(image, r)) for r in range(N_ROWS))


# -- one chunk of jobs ---------------------------------------------------------------------
def _run_chunk(jobs: list[EpisodeJob], measures) -> list[BatchedEpisode]:
    n = len(jobs)
    # the envs: one digit each, drawn as `MNISTBandwidthEnv.reset` draws it
    images = np.zeros((n, N_ROWS, SIDE), dtype=np.uint8)
    labels, index, stored = np.zeros(n, dtype=int), np.zeros(n, dtype=int), []
    for i, job in enumerate(jobs):
        split = job.options.split
        xs, ys = load_digits(job.options.data_dir).split(split)
        ro = job.reset_options or {}
        if "index" in ro:
            k = int(ro["index"])
            if not 0 <= k < len(ys):
                raise ValueError(f"index {k} out of range for the {split} split ({len(ys)} digits)")
        else:
            k = int(seeding.np_random(job.seeds["env"])[0].integers(0, len(ys)))
        images[i], labels[i], index[i] = xs[k], int(ys[k]), k
        stored.append(_stored_rows(job.options.data_dir, split, k))
    obs = np.zeros((n, N_ROWS, OBS_DIM))  # every job's 28 row observations, float64 as the networks take them
    obs[:, np.arange(N_ROWS), np.arange(N_ROWS)] = 1.0
    obs[:, :, SIDE:] = images

    # the assistants, built by the conditions themselves; what they are decides how they step
    assistants = [
        CONDITIONS[j.condition].make(AssistantContext(j.options, np.random.default_rng(j.seeds["assistant"]), j.user_model)) for j in jobs
    ]
    order = np.zeros((n, N_ROWS), dtype=int)
    order[:] = np.arange(N_ROWS)  # unassisted: top to bottom
    latent = [a.model if isinstance(a, LatentSynthesisAssistant) else None for a in assistants]
    for i, a in enumerate(assistants):
        if isinstance(a, RandomRows):
            order[i] = a.rng.permutation(N_ROWS)
        elif latent[i] is None and a.name != "unassisted":
            raise TypeError(f"mnist batch: cannot step the {type(a).__name__} assistant")
    searches = []  # (the search's net over one job per class, its members, the target [C, 1, d])
    digit = [(j.options.data_dir, j.options.split, int(index[i])) for i, j in enumerate(jobs)]
    for rows in _groups([None if m is None else (m,) for m in latent]):
        model = latent[rows[0]]
        classes: dict[tuple, list[int]] = {}  # the same model on the same digit searches alike until a tie
        for i in rows:
            classes.setdefault(digit[i], []).append(i)
        members = list(classes.values())
        net = _Net.of(model, [m[0] for m in members], obs)
        h, c = net.h, net.c
        for t in range(N_ROWS):  # the target: the model's state after all 28 rows, top to bottom
            h, c = _lstm_step(model, h, c, net.inputs(np.full((len(members), 1), t), obs))
        searches.append((net, members, _mean(model, h)))
    shown_mask = np.zeros((n, N_ROWS), dtype=bool)

    # the simulated users
    users = [j.user.make(j.options, j.user_options, np.random.default_rng(j.seeds["user"])) for j in jobs]
    for u in users:
        if type(u) is not LatentLabelUser:
            raise TypeError(f"mnist batch: cannot step the {type(u).__name__} user")
    labellers = []  # (the LSTM's jobs, the head, which of them sample their label)
    for rows in _groups([(u.encoder, u.head) for u in users]):
        net = _Net.of(users[rows[0]].encoder, rows, obs)
        labellers.append((net, users[rows[0]].head, [r for r, i in enumerate(rows) if users[i].temperature > 0]))
    not_sure_below = np.array([u.not_sure_below for u in users])

    infos = [{"label": int(labels[i]), "index": int(index[i])} for i in range(n)]
    episodes = [Episode(task=None, seed=j.seeds["env"]) for j in jobs]
    rows_all = np.arange(n)
    for t in range(N_ROWS):
        # the assistants choose what to show
        shown = order[:, t].copy()
        for s_i, (net, members, target) in enumerate(searches):
            keys = np.nonzero(~shown_mask[net.rows])[1].reshape(len(net.rows), N_ROWS - t)  # unshown rows, ascending
            nh, nc = _lstm_step(net.model, net.h, net.c, net.inputs(keys, obs))
            d2 = np.sum((_mean(net.model, nh) - target) ** 2, axis=-1)  # [C, K]: `nearest_latent`
            best = d2.min(axis=1, keepdims=True)
            tied = np.isclose(d2, best, rtol=1e-6, atol=1e-9) | (d2 == best)  # `argmin_random_tie`
            k = np.argmax(tied, axis=1)
            split = []  # (class, choice, its members) of the classes a tie parts
            for r in np.flatnonzero(tied.sum(axis=1) > 1):
                chosen: dict[int, list[int]] = {}
                for i in members[r]:  # each member breaks the tie with its own generator
                    chosen.setdefault(int(assistants[i].rng.choice(np.flatnonzero(tied[r]))), []).append(i)
                (k[r], members[r]), *rest = chosen.items()
                split += [(r, kk, mm) for kk, mm in rest]
            j = np.arange(len(net.rows))
            net.h, net.c = nh[j, k][:, None], nc[j, k][:, None]
            for r in range(len(members)):
                shown[members[r]] = keys[r, k[r]]
            if split:
                src = np.array([r for r, _, _ in split])
                kk = np.array([x for _, x, _ in split])
                net.rows = np.concatenate([net.rows, [mm[0] for _, _, mm in split]])
                net.h = np.concatenate([net.h, nh[src, kk][:, None]])
                net.c = np.concatenate([net.c, nc[src, kk][:, None]])
                if net.proj is not None:
                    net.proj = np.concatenate([net.proj, net.proj[src]])
                members += [mm for _, _, mm in split]
                for r, x, mm in split:
                    shown[mm] = keys[r, x]
                searches[s_i] = (net, members, np.concatenate([target, target[src]]))
        shown_mask[rows_all, shown] = True
        # the users label what they were shown
        action = np.zeros(n, dtype=int)
        probs = np.zeros((n, 10))
        for net, head, sampling in labellers:
            net.h, net.c = _lstm_step(net.model, net.h, net.c, net.inputs(shown[net.rows][:, None], obs))
            logits = _mlp(head, _mean(net.model, net.h))[:, 0]  # [J, 10]
            z = logits - logits.max(axis=1, keepdims=True)  # `users._softmax`
            e = np.exp(z)
            probs[net.rows] = e / e.sum(axis=1, keepdims=True)
            label = np.argmax(logits, axis=1)
            for r in sampling:
                u = users[net.rows[r]]
                label[r] = np.argmax(logits[r] / u.temperature + u.rng.gumbel(size=logits.shape[1:]))
            action[net.rows] = label
        action[probs.max(axis=1) < not_sure_below] = NOT_SURE
        # the envs score the answers
        p_true = probs[rows_all, labels].tolist()
        for i, a, row, p in zip(rows_all.tolist(), action.tolist(), shown.tolist(), p_true):
            m = measures(infos[i], a, None)
            m["p_true"] = p  # `LatentLabelUser.internal_measures`
            episodes[i].steps.append(Step(t, stored[i][t], stored[i][row], a, score(a, infos[i]["label"]), m))
    return [BatchedEpisode(ep, u.answer_task) for ep, u in zip(episodes, users)]
