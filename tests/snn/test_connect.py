"""Connectivity rules of docs/model.md §3 and seeding (docs/architecture.md, "Randomness": one SeedSequence tree).

References: binomial statistics for `prob`; exact set properties for `rnd`, `a2a`, `o2o`;
connectivity probed *behaviourally* (force one pre neuron, see which post neurons fire on
arrival through a huge weight), so the tests do not depend on how synapses are stored.
"""

from __future__ import annotations

import tracemalloc
from pathlib import Path

import numpy as np
import pytest
import yaml

from neurocb.config.schema import NetworkConfig
from neurocb.snn import Network, SpikeMonitor, connect

from snndrive import edges, gidx, probe_adjacency
from snnref import RS, pop, spec

CEREBELLUM_YAML = Path(__file__).resolve().parents[2] / "configs" / "network" / "cerebellum.yaml"
QUIET = RS  # rests at ≈ −70 mV with no input


def _two_pops(n_pre, n_post, proj, seed=0):
    return Network(spec({"A": pop(QUIET, N=n_pre), "B": pop(QUIET, N=n_post)},
                        projections={"AB": {"pre": "A", "post": "B", "w_init": 0.1, **proj}}, seed=seed))


def _adjacency_from_edges(net, proj, n_pre, n_post):
    pre, post = edges(net, proj)
    adj = np.zeros((n_pre, n_post), dtype=int)
    np.add.at(adj, (pre, post), 1)
    return adj


def test_edges_are_what_delivers(seed, rng):
    """The helper `edges` (used by the STDP tests) lists exactly the synapses that carry spikes,
    in the order of `weights()`: setting one synapse's weight huge makes exactly its post fire."""
    net = _two_pops(30, 40, {"kind": "prob", "value": 0.2}, seed)
    adj = probe_adjacency(net, "AB", "A", "B")
    assert np.array_equal(adj, _adjacency_from_edges(net, "AB", 30, 40) > 0)
    pre, post = edges(net, "AB")
    w = net.weights("AB")
    for k in rng.choice(w.size, size=10, replace=False):
        w[:] = 0.0
        w[k] = 1000.0
        net.step(force=gidx(net, "A", [pre[k]]))
        assert net.local("B", net.step()).tolist() == [post[k]]


@pytest.mark.parametrize("n_pre, n_post, p", [(50, 80, 0.01), (200, 150, 0.1), (100, 100, 0.5), (300, 40, 0.8), (120, 90, 0.97)])
def test_prob_edge_count_binomial(n_pre, n_post, p, seed):
    pairs = n_pre * n_post
    mean, sd = pairs * p, np.sqrt(pairs * p * (1 - p))
    counts = []
    for s in range(5):
        net = _two_pops(n_pre, n_post, {"kind": "prob", "value": p}, seed + s)
        n = net.weights("AB").size
        assert abs(n - mean) <= 4 * sd, f"{n} synapses, expected {mean:.0f} ± 4·{sd:.1f}"
        counts.append(n)
        adj = _adjacency_from_edges(net, "AB", n_pre, n_post)
        assert adj.max() <= 1, "no duplicate pairs"
    # five draws of the same distribution are not all equal (seeded, but random)
    assert len(set(counts)) > 1
    # the mean over 5 nets is tighter: within 4σ/√5
    assert abs(np.mean(counts) - mean) <= 4 * sd / np.sqrt(5)


def test_prob_pairs_independent(seed):
    """Per-pre and per-post degrees of a prob projection have binomial mean and variance
    (a rule that gave every pre the same fan-out would have zero variance)."""
    n_pre, n_post, p = 400, 300, 0.3
    adj = _adjacency_from_edges(_two_pops(n_pre, n_post, {"kind": "prob", "value": p}, seed), "AB", n_pre, n_post)
    out_deg, in_deg = adj.sum(1), adj.sum(0)
    assert out_deg.mean() == pytest.approx(n_post * p, rel=0.02)
    assert out_deg.var() == pytest.approx(n_post * p * (1 - p), rel=0.25)
    assert in_deg.var() == pytest.approx(n_pre * p * (1 - p), rel=0.25)


@pytest.mark.parametrize("p, expected", [(0.0, 0), (1.0, 1)])
def test_prob_extremes(p, expected, seed):
    net = _two_pops(20, 30, {"kind": "prob", "value": p}, seed)
    adj = probe_adjacency(net, "AB", "A", "B") if p else np.zeros((20, 30), bool)
    assert net.weights("AB").size == expected * 600
    assert np.all(adj == bool(expected))


def _no_duplicates_sorted(pre, post, n_post):
    key = pre.astype(np.int64) * n_post + post
    return bool(np.all(np.diff(key) > 0))


@pytest.mark.parametrize("n_pre, n_post, p", [(2000, 3000, 0.004), (300, 4000, 0.3), (50, 5000, 0.9)])
def test_prob_fan_in_and_fan_out_binomial(n_pre, n_post, p, seed):
    """`connect.bernoulli` against Binomial(n, p): mean and variance of every post neuron's
    fan-in and every pre neuron's fan-out (p = 0.9 exercises the rows drawn by complement),
    pairs distinct and sorted by (pre, post), the same seed giving the same synapses."""
    pre, post = connect.bernoulli(n_pre, n_post, p, np.random.default_rng(seed))
    assert _no_duplicates_sorted(pre, post, n_post)
    assert pre.min() >= 0 and pre.max() < n_pre and post.min() >= 0 and post.max() < n_post
    for deg, n, rows in ((np.bincount(post, minlength=n_post), n_pre, n_post),
                         (np.bincount(pre, minlength=n_pre), n_post, n_pre)):
        mean, var = n * p, n * p * (1 - p)
        assert abs(deg.mean() - mean) <= 4 * np.sqrt(var / rows)
        assert abs(deg.var(ddof=1) / var - 1) <= 4 * np.sqrt(2 / (rows - 1)) + 0.05
    again = connect.bernoulli(n_pre, n_post, p, np.random.default_rng(seed))
    assert np.array_equal(pre, again[0]) and np.array_equal(post, again[1])


def test_distinct_per_row_subsets_uniform(seed):
    """Each row's columns are a uniform subset of its size: with 3 of 8 columns, every column
    appears with probability 3/8 and every unordered pair with probability C(6,1)/C(8,3) = 3/28
    (χ² against those, 4σ), and rows are independent of each other."""
    rows = 20_000
    r, c = connect.distinct_per_row(np.full(rows, 3), 8, np.random.default_rng(seed))
    assert np.array_equal(np.bincount(r), np.full(rows, 3))
    sets = c.reshape(rows, 3)
    assert np.all(np.diff(sets, axis=1) > 0)
    col = np.bincount(c, minlength=8)
    chi2 = ((col - rows * 3 / 8) ** 2 / (rows * 3 / 8)).sum()
    assert chi2 < 7 + 4 * np.sqrt(14)
    pairs = np.zeros((8, 8))
    for a, b in ((0, 1), (0, 2), (1, 2)):
        np.add.at(pairs, (sets[:, a], sets[:, b]), 1)
    observed = pairs[np.triu_indices(8, 1)]
    expected = rows * 3 / 28
    assert np.all(np.abs(observed - expected) <= 4 * np.sqrt(expected))


def test_distinct_per_row_full_and_empty_rows(seed):
    r, c = connect.distinct_per_row(np.array([0, 5, 4, 0]), 5, np.random.default_rng(seed))
    assert r.tolist() == [1] * 5 + [2] * 4
    assert c[:5].tolist() == list(range(5)) and len(set(c[5:].tolist())) == 4
    with pytest.raises(ValueError):
        connect.distinct_per_row(np.array([6]), 5, np.random.default_rng(seed))


def test_prob_memory_scales_with_synapses_not_pairs(seed):
    """A sparse projection of 10⁵ × 5·10⁴ neurons (5·10⁹ pairs: 40 GB as one double per pair)
    with ≈ 10⁵ synapses: peak allocation stays within a few hundred bytes per synapse."""
    tracemalloc.start()
    try:
        pre, post = connect.bernoulli(100_000, 50_000, 2e-5, np.random.default_rng(seed))
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert abs(pre.size - 1e5) < 4 * np.sqrt(1e5)
    assert peak < 200 * pre.size + 16 * 50_000 + 1_000_000


def test_rnd_large_pre_distinct_exact(seed):
    """`rnd` from 4 groups of 1000 (built without a post × pre matrix): exact fan-in per group,
    distinct pre, every pre used ≈ n_post·k/size times (binomial mean and variance)."""
    groups = [slice(i * 1000, (i + 1) * 1000) for i in range(4)]
    pre, post = connect.random_fan_in(4000, 20_000, 8, np.random.default_rng(seed), groups)
    assert _no_duplicates_sorted(pre, post, 20_000)
    for g in groups:
        inside = (pre >= g.start) & (pre < g.stop)
        assert np.array_equal(np.bincount(post[inside], minlength=20_000), np.full(20_000, 2))
    use = np.bincount(pre, minlength=4000)
    mean, var = 20_000 * 2 / 1000, 20_000 * (2 / 1000) * (1 - 2 / 1000)
    assert abs(use.mean() - mean) < 1e-9
    assert abs(use.var(ddof=1) / var - 1) <= 4 * np.sqrt(2 / 3999)


@pytest.mark.parametrize("n_pre, n_post, k", [(10, 50, 1), (10, 50, 4), (40, 200, 7), (5, 20, 5)])
def test_rnd_exact_fan_in_distinct(n_pre, n_post, k, seed):
    net = _two_pops(n_pre, n_post, {"kind": "rnd", "value": k}, seed)
    adj = probe_adjacency(net, "AB", "A", "B")
    assert np.array_equal(adj.sum(0), np.full(n_post, k)), "exact fan-in, distinct pre"
    assert np.array_equal(adj, _adjacency_from_edges(net, "AB", n_pre, n_post) > 0)
    assert net.weights("AB").size == n_post * k
    if k < n_pre:  # random choice: not every post gets the same set
        assert len({tuple(np.flatnonzero(c)) for c in adj.T}) > 1
        # every pre neuron is used about equally often: n_post·k/n_pre each
        if n_pre * (1 - k / n_pre) ** n_post < 1e-6:  # chance that some pre goes unused
            assert adj.sum(1).min() > 0


def _cerebellum_data():
    return yaml.safe_load(CEREBELLUM_YAML.read_text())


def test_mf_gc_one_pre_per_assembly():
    """MF→GC of cerebellum.yaml (rnd 4, per_pre_assembly): every GC gets exactly one MF from
    each of q1, q2, vx, vy. Probed behaviourally on the MF and GC of that file."""
    data = _cerebellum_data()
    data["projections"] = {"MF_GC": data["projections"]["MF_GC"]}
    data["inputs"] = {}
    net = Network(NetworkConfig.model_validate(data))
    adj = probe_adjacency(net, "MF_GC", "MF", "GC")
    assert adj.shape == (40, 1500)
    for a, sl in net.spec.populations["MF"].assembly_slices().items():
        assert np.array_equal(adj[sl].sum(0), np.ones(1500)), f"assembly {a}"
    # each MF neuron is used by ≈ 1500/10 = 150 GC (the pick within an assembly is uniform)
    use = adj.sum(1)
    assert use.sum() == 6000 and np.all(np.abs(use - 150) < 4 * np.sqrt(150 * 0.9))


def test_a2a_all_pairs(seed):
    net = _two_pops(7, 9, {"kind": "a2a"}, seed)
    assert np.all(probe_adjacency(net, "AB", "A", "B"))
    assert net.weights("AB").size == 63


def test_o2o_identity(seed):
    net = _two_pops(13, 13, {"kind": "o2o"}, seed)
    assert np.array_equal(probe_adjacency(net, "AB", "A", "B"), np.eye(13, dtype=bool))



def _from_assemblies(proj, seed=0):
    populations = {"A": pop(QUIET, N=9, assemblies={"a": 3, "b": 2, "c": 4}), "B": pop(QUIET, N=5)}
    return Network(spec(populations, projections={"AB": {"pre": "A", "post": "B", "w_init": 0.1, **proj}}, seed=seed))


def test_pre_assemblies_connect_only_those_assemblies(seed):
    """`pre_assemblies`: the kind's rule over the listed assemblies as if they were the whole
    pre population; nothing from the others (probed behaviourally)."""
    adj = probe_adjacency(_from_assemblies({"kind": "a2a", "pre_assemblies": ["c", "a"]}, seed), "AB", "A", "B")
    assert np.array_equal(adj.any(axis=1), [1, 1, 1, 0, 0, 1, 1, 1, 1]) and adj[[0, 1, 2, 5, 6, 7, 8]].all()
    rnd = probe_adjacency(_from_assemblies({"kind": "rnd", "value": 2, "per_pre_assembly": True,
                                            "pre_assemblies": ["a", "c"]}, seed), "AB", "A", "B")
    assert np.array_equal(rnd[0:3].sum(axis=0), np.ones(5)) and np.array_equal(rnd[5:9].sum(axis=0), np.ones(5))
    assert not rnd[3:5].any()
    o2o = probe_adjacency(_from_assemblies({"kind": "o2o", "pre_assemblies": ["b", "a"]}, seed), "AB", "A", "B")
    assert [int(np.flatnonzero(o2o[:, j])[0]) for j in range(5)] == [3, 4, 0, 1, 2]


def test_pre_assemblies_errors_name_the_field():
    with pytest.raises(ValueError, match=r"pre_assemblies.*unknown assemblies d; expected distinct names among A's: a, b, c"):
        _from_assemblies({"kind": "a2a", "pre_assemblies": ["a", "d"]})
    with pytest.raises(ValueError, match=r"o2o needs equal sizes, A has 3 and B 5"):
        _from_assemblies({"kind": "o2o", "pre_assemblies": ["a"]})


# -- seeding ------------------------------------------------------------------------------

def _cerebellum(seed=None, **changes):
    data = _cerebellum_data()
    for path, value in changes.items():
        node = data
        *head, last = path.split("__")
        for key in head:
            node = node[key]
        node[last] = value
    if seed is not None:
        data["seed"] = seed
    return NetworkConfig.model_validate(data)


def _run_cerebellum(cfg, steps=300, seed=None):
    net = Network(cfg, seed=seed)
    mon = SpikeMonitor(net)
    net.run(steps, (mon,))
    return net, {p: mon.spikes(p) for p in net.pops}


def test_same_seed_same_network_and_spikes(seed):
    cfg = _cerebellum(seed=seed)
    a, sa = _run_cerebellum(cfg)
    b, sb = _run_cerebellum(cfg)
    for name in cfg.projections:
        assert np.array_equal(a.weights(name), b.weights(name))  # plastic weights too
        for x, y in zip(edges(a, name), edges(b, name)):
            assert np.array_equal(x, y)
    for p in cfg.populations:
        for x, y in zip(sa[p], sb[p]):
            assert np.array_equal(x, y), p
    assert sum(sa[p][0].size for p in sa) > 1000  # the network was active
    assert sa["MF"][0].size > 0 and sa["GC"][0].size > 0 and sa["IO"][0].size > 0


def test_different_seed_different_connectivity(seed):
    cfg = _cerebellum(seed=seed)
    a = Network(cfg)
    b = Network(cfg, seed=seed + 1)
    c = Network(_cerebellum(seed=seed + 1))
    for name in ("MF_GC", "GC_PC", "GgC_GC", "BC_PC"):
        ea, eb = edges(a, name), edges(b, name)
        assert ea[0].size != eb[0].size or not np.array_equal(ea[0], eb[0]) or not np.array_equal(ea[1], eb[1]), name
        assert all(np.array_equal(x, y) for x, y in zip(edges(b, name), edges(c, name))), "seed= overrides spec.seed"


def test_noise_and_inputs_leave_connectivity_unchanged(seed):
    """Connectivity, noise and input schedules draw from separate child generators
    (Network docstring): changing the noise or the input schedule keeps the same synapses."""
    base = Network(_cerebellum(seed=seed))
    noisy = Network(_cerebellum(seed=seed, populations__GC__noise_sigma=2.0,
                                inputs__mossy__schedule={"kind": "random", "hold_ms": 50}))
    for name in base.spec.projections:
        assert all(np.array_equal(x, y) for x, y in zip(edges(base, name), edges(noisy, name))), name


def test_cerebellum_projection_sizes(seed):
    """Sizes of the cerebellum's projections against docs/model.md §3 (exact for rnd/a2a/o2o, 4σ for prob)."""
    net = Network(_cerebellum(seed=seed))
    N = {k: v.N for k, v in net.spec.populations.items()}
    exact = {"MF_GC": 4 * N["GC"], "MF_GgC": N["GgC"], "MF_DCN": N["MF"] * N["DCN"], "IO_PC": 12,
             "IO_DCN": 144, "PC_DCN": 12}
    for name, n in exact.items():
        assert net.weights(name).size == n, name
    for name, proj in net.spec.projections.items():
        if proj.kind == "prob":
            pairs = N[proj.pre] * N[proj.post]
            mean, sd = pairs * proj.value, np.sqrt(pairs * proj.value * (1 - proj.value))
            assert abs(net.weights(name).size - mean) <= 4 * sd, name
        assert np.all(net.weights(name) == proj.w_init), name


def test_lateral_inhibition_within_assemblies_grows_with_distance():
    """docs/model.md §6: weak to near neighbours, strong to far ones; none across assemblies, none to self."""
    spec = NetworkConfig.model_validate({
        "populations": {"O": {"a": 0.02, "b": 0.2, "c": -65, "d": 8, "N": 12, "assemblies": {"x": 7, "y": 5}}},
        "projections": {"lat": {"pre": "O", "post": "O", "kind": "a2a", "w_init": -4.0, "lateral_sigma_neurons": 2.0}},
    })
    net = Network(spec)
    view = net.projections["lat"]
    pre, post, w = view.pre_local, view.post_local, net.weights("lat")
    assert pre.size == 7 * 6 + 5 * 4
    assert not np.any(pre == post)
    assert np.all((pre < 7) == (post < 7))
    d = np.abs(pre - post)
    np.testing.assert_allclose(w, -4.0 * (1 - np.exp(-(d**2) / 8.0)))
    assert np.all(np.diff(w[(pre == 0)]) < 0)


def test_scale_keeps_mean_fan_in(seed):
    """The cerebellum at `scale` 10: each prob projection's mean fan-in per post neuron is
    p·N_pre of scale 1 within sampling error (4σ of the mean over post neurons, at both scales
    and between them); rnd and o2o fan-ins are exactly those of scale 1; a2a takes all of the
    10× larger pre population with its weights ÷ 10, keeping each post neuron's summed weight."""
    small = Network(_cerebellum(seed=seed))
    big = Network(_cerebellum(seed=seed, scale=10))
    assert big.N == 10 * small.N and big.scale == 10
    for name, proj in small.spec.projections.items():
        n_pre, n_post = small.pops[proj.pre].N, small.pops[proj.post].N
        fan_in = {s: net.weights(name).size / net.pops[proj.post].N for s, net in ((1, small), (10, big))}
        if proj.kind == "prob":
            p, mean = proj.value, proj.value * n_pre
            se = {1: np.sqrt(n_pre * p * (1 - p) / n_post), 10: np.sqrt(mean * (1 - p / 10) / (10 * n_post))}
            for s in (1, 10):
                assert abs(fan_in[s] - mean) <= 4 * se[s], (name, s)
            assert abs(fan_in[10] - fan_in[1]) <= 4 * np.hypot(se[1], se[10]), name
        elif proj.kind == "a2a":
            assert fan_in[10] == 10 * fan_in[1] == 10 * n_pre, name
            sums = [np.bincount(net.projections[name].post_local, net.weights(name)) for net in (small, big)]
            np.testing.assert_allclose(sums[1], sums[0][0], rtol=1e-12)
        else:
            assert fan_in[10] == fan_in[1], name


def test_the_size_estimate_counts_only_the_chosen_assemblies():
    from neurocb.snn.size import synapse_count

    net = _from_assemblies({"kind": "a2a", "pre_assemblies": ["c", "a"]})
    assert synapse_count(net.spec)["AB"] == 7 * 5 == net.weights("AB").size
