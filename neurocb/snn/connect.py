"""Connection rules of docs/model.md §3 (`rnd`, `prob`, `a2a`, `o2o`), built reproducibly from a seed.

Each builder returns the (pre, post) local indices of one projection's synapses, sorted by pre
then post, so the same generator state always gives the same synapse order.
"""

from __future__ import annotations

import numpy as np


def distinct_per_row(counts: np.ndarray, n: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """For each row r, `counts[r]` distinct columns drawn uniformly from range(n), without
    replacement; returns (row, column) sorted by row then column. O(sum(counts)) time and memory.

    Rows asking for at most half of the columns draw columns with replacement and redraw the
    repeats until none is left; rows asking for more draw the columns they lack the same way
    and keep the rest. Both procedures treat every column alike (relabelling the columns
    relabels the result), and give exactly `counts[r]` columns, so each row's set is a uniform
    random subset of its size.
    """
    counts = np.asarray(counts, dtype=np.int64)
    if counts.size and (counts.min() < 0 or counts.max() > n):
        raise ValueError(f"cannot draw {counts.max()} distinct columns of {n}")
    dense = 2 * counts > n
    rows, cols = _rejection_rows(np.where(dense, n - counts, counts), n, rng)
    if not dense.any():
        return rows, cols
    dense_rows = np.flatnonzero(dense)
    keep = np.ones((dense_rows.size, n), dtype=bool)
    lacking = dense[rows]
    keep[np.searchsorted(dense_rows, rows[lacking]), cols[lacking]] = False
    r_dense, c_dense = np.nonzero(keep)
    rows = np.concatenate([rows[~lacking], dense_rows[r_dense]])
    cols = np.concatenate([cols[~lacking], c_dense])
    return _by_key(rows, cols, n)


def _rejection_rows(counts: np.ndarray, n: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """`distinct_per_row` for rows with counts[r] ≤ n/2: at most half the draws repeat, so the
    number of rounds grows like log(sum(counts)); each round revisits only rows that had one."""
    rows = np.repeat(np.arange(counts.size, dtype=np.int64), counts)
    cols = rng.integers(0, n, size=rows.size, dtype=np.int64) if n else np.zeros(0, np.int64)
    todo = np.arange(rows.size)
    while todo.size:
        key = rows[todo] * n + cols[todo]
        order = np.argsort(key)
        repeat = np.zeros(todo.size, dtype=bool)
        repeat[order[1:]] = key[order[1:]] == key[order[:-1]]
        if not repeat.any():
            break
        cols[todo[repeat]] = rng.integers(0, n, size=int(repeat.sum()), dtype=np.int64)
        todo = todo[np.isin(rows[todo], rows[todo[repeat]])]
    return _by_key(rows, cols, n)


def _by_key(rows: np.ndarray, cols: np.ndarray, n_cols: int) -> tuple[np.ndarray, np.ndarray]:
    """(rows, cols) sorted by row then column, via one sort of row·n_cols + col."""
    key = rows * n_cols + cols
    key.sort()
    return key // n_cols, key % n_cols


def random_fan_in(n_pre: int, n_post: int, fan_in: int, rng: np.random.Generator,
                  groups: list[slice] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """`rnd`: every post neuron receives exactly `fan_in` distinct pre neurons.

    With `groups` (pre assemblies), `fan_in / len(groups)` are drawn from each group, so a GC
    sees every variable the MF encode (docs/model.md §3).
    """
    groups = groups or [slice(0, n_pre)]
    per_group = fan_in // len(groups)
    pres, posts = [], []
    for g in groups:
        post, pre = distinct_per_row(np.full(n_post, per_group), g.stop - g.start, rng)
        pres.append(pre + g.start)
        posts.append(post)
    return _by_key(np.concatenate(pres), np.concatenate(posts), n_post)


def bernoulli(n_pre: int, n_post: int, p: float, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """`prob`: each (pre, post) pair exists independently with probability p.

    Drawn per post neuron: its fan-in ~ Binomial(n_pre, p), then that many distinct pre neurons
    uniformly, which is the same distribution as n_pre·n_post coin flips in O(synapses) time
    and memory (the earlier dense draw of a uniform per pair needed 8 bytes per *pair*).
    """
    fan_in = rng.binomial(n_pre, p, size=n_post)
    post, pre = distinct_per_row(fan_in, n_pre, rng)
    return _by_key(pre, post, n_post)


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
    """Lateral inhibition within each assembly (docs/model.md §6): every ordered pair i ≠ j of one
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
