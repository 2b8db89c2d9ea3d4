"""Connection rules of SPEC §3 (`rnd`, `prob`, `a2a`, `o2o`), built reproducibly from a seed.

Each builder returns the (pre, post) local indices of one projection's synapses, sorted by pre
then post, so the same generator state always gives the same synapse order.
"""

from __future__ import annotations

import numpy as np


def random_fan_in(n_pre: int, n_post: int, fan_in: int, rng: np.random.Generator,
                  groups: list[slice] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """`rnd`: every post neuron receives exactly `fan_in` distinct pre neurons.

    With `groups` (pre assemblies), `fan_in / len(groups)` are drawn from each group, so a GC
    sees every variable the MF encode (SPEC §3).
    """
    groups = groups or [slice(0, n_pre)]
    per_group = fan_in // len(groups)
    pre_parts = []
    for g in groups:
        size = g.stop - g.start
        picks = np.argsort(rng.random((n_post, size)), axis=1)[:, :per_group]
        pre_parts.append(picks + g.start)
    pre = np.concatenate(pre_parts, axis=1).ravel()
    post = np.repeat(np.arange(n_post), per_group * len(groups))
    return _sorted(pre, post)


def bernoulli(n_pre: int, n_post: int, p: float, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """`prob`: each (pre, post) pair exists independently with probability p."""
    pre, post = np.nonzero(rng.random((n_pre, n_post)) < p)
    return pre, post


def all_to_all(n_pre: int, n_post: int) -> tuple[np.ndarray, np.ndarray]:
    """`a2a`: every pre neuron to every post neuron."""
    return np.repeat(np.arange(n_pre), n_post), np.tile(np.arange(n_post), n_pre)


def one_to_one(n: int) -> tuple[np.ndarray, np.ndarray]:
    """`o2o`: neuron i → neuron i."""
    idx = np.arange(n)
    return idx, idx.copy()


def build(kind: str, value: float | None, n_pre: int, n_post: int, rng: np.random.Generator,
          groups: list[slice] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Synapses of one projection by its config `kind` and `value`."""
    if kind == "rnd":
        return random_fan_in(n_pre, n_post, int(value), rng, groups)
    if kind == "prob":
        return bernoulli(n_pre, n_post, float(value), rng)
    if kind == "a2a":
        return all_to_all(n_pre, n_post)
    if kind == "o2o":
        if n_pre != n_post:
            raise ValueError(f"o2o needs equal sizes, got {n_pre} and {n_post}")
        return one_to_one(n_pre)
    raise ValueError(f"unknown connection kind {kind!r}")


def _sorted(pre: np.ndarray, post: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    order = np.lexsort((post, pre))
    return pre[order], post[order]


class CSR:
    """Compressed rows: for row r, `items[ptr[r]:ptr[r+1]]`. Used to find, in one vectorised
    gather, every synapse leaving a set of spiking neurons (or reaching a set of firing ones)."""

    def __init__(self, rows: np.ndarray, n_rows: int, items: np.ndarray | None = None):
        order = np.argsort(rows, kind="stable")
        self.items = (np.arange(rows.size) if items is None else items)[order]
        self.ptr = np.zeros(n_rows + 1, dtype=np.int64)
        np.cumsum(np.bincount(rows, minlength=n_rows), out=self.ptr[1:])

    def gather(self, rows: np.ndarray) -> np.ndarray:
        """Items of all given rows, concatenated (rows may repeat)."""
        starts = self.ptr[rows]
        counts = self.ptr[rows + 1] - starts
        total = int(counts.sum())
        if total == 0:
            return self.items[:0]
        shift = np.repeat(starts - (np.cumsum(counts) - counts), counts)
        return self.items[shift + np.arange(total)]


def lateral(assemblies: list[slice], w_far: float, sigma: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Lateral inhibition within each assembly (SPEC §6): every ordered pair i ≠ j of one
    assembly, weight w_far·(1 − exp(−d²/(2σ²))) with d = |i − j| neurons — weak between
    neighbours, strong between distant neurons. Returns (pre, post, weights)."""
    pres, posts = [], []
    for a in assemblies:
        idx = np.arange(a.start, a.stop)
        pre, post = np.repeat(idx, idx.size), np.tile(idx, idx.size)
        keep = pre != post
        pres.append(pre[keep])
        posts.append(post[keep])
    pre, post = np.concatenate(pres), np.concatenate(posts)
    d = (pre - post).astype(float)
    return pre, post, w_far * (1.0 - np.exp(-(d * d) / (2.0 * sigma * sigma)))
