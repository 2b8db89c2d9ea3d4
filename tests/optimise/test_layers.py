"""The harness simulates only what a layer's score can depend on, with bit-identical scores."""

from __future__ import annotations

import pytest

from neurocb.config.update import with_values
from neurocb.optimise import layers, load_experiment

from .conftest import write_experiment

CANDIDATES = {
    "mf": [{}, {"cerebellum.populations.MF.d": 4.0, "cerebellum.inputs.mossy.i_max": 30.0},
           {"cerebellum.populations.MF.a": 0.05, "cerebellum.populations.MF.c": -50.0}],
    "gc": [{}, {"cerebellum.projections.MF_GC.w_init": 9.0, "cerebellum.projections.GgC_GC.w_init": -2.0},
           {"cerebellum.populations.GC.d": 3.0}],
    "pc": [{}, {"cerebellum.projections.BC_PC.w_init": -10.0, "cerebellum.inputs.olive.i_max": 15.0}],
}


@pytest.fixture(scope="module")
def experiment(tmp_path_factory):
    return load_experiment(write_experiment(tmp_path_factory.mktemp("layers"), stages="mf,gc,pc"))


@pytest.mark.parametrize("layer", ["mf", "gc", "pc"])
def test_scores_equal_those_of_the_whole_network(experiment, layer, monkeypatch):
    tests = layers.draw_tests(experiment, layer)
    cands = [with_values(experiment, p) for p in CANDIDATES[layer]]
    pruned = [layers.evaluate_layer(c, layer, tests) for c in cands]
    monkeypatch.setattr(layers, "scored_network", lambda net_cfg, layer: net_cfg)
    whole = [layers.evaluate_layer(c, layer, tests) for c in cands]
    assert [(o.terms, o.stats) for o in pruned] == [(o.terms, o.stats) for o in whole]


def test_the_restricted_networks(experiment):
    net = experiment.cerebellum
    assert list(layers.scored_network(net, "mf").populations) == ["MF"]
    gc = layers.scored_network(net, "gc")
    assert set(gc.populations) == {"MF", "GC", "GgC"} and set(gc.projections) == {"MF_GC", "MF_GgC", "GC_GgC", "GgC_GC"}
    assert list(gc.inputs) == ["mossy"]
    assert set(layers.scored_network(net, "pc").populations) == set(net.populations) - {"DCN"}


def test_noise_in_a_dropped_population_leaves_the_scores_alone(experiment, monkeypatch):
    exp = with_values(experiment, {"cerebellum.populations.GC.noise_sigma": 2.0})
    tests = layers.draw_tests(exp, "mf")
    pruned = layers.evaluate_layer(exp, "mf", tests)
    monkeypatch.setattr(layers, "scored_network", lambda net_cfg, layer: net_cfg)
    whole = layers.evaluate_layer(exp, "mf", tests)
    assert (pruned.terms, pruned.stats) == (whole.terms, whole.stats)


def test_the_whole_network_is_kept_where_dropping_would_change_the_draws(experiment):
    net = experiment.cerebellum
    noisy = with_values(net, {"populations.GC.noise_sigma": 0.5, "populations.DCN.noise_sigma": 0.5})
    assert layers.scored_network(noisy, "gc") is noisy
    assert list(layers.scored_network(noisy, "mf").populations) == ["MF"]
    drawn_first = with_values(net, {"projections.MF_DCN.kind": "prob", "projections.MF_DCN.value": 0.5})
    assert layers.scored_network(drawn_first, "gc") is drawn_first
    assert list(layers.scored_network(drawn_first, "mf").populations) == ["MF"]
