"""`Cerebellum.freeze` (the adaptation experiment's "frozen at onset", docs/adaptation.md): from the
call on, a frozen projection's weights stay bit for bit what they were while learning goes on
everywhere else, under each kind of rule a network has (climbing-fibre, gated STDP, ungated
STDP); an unfrozen twin fed the same cycles shows that the frozen weights would have moved."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from neurocb.config import load_config
from neurocb.protocols.pipeline import build_cerebellum

EXPERIMENTS = Path(__file__).resolve().parents[2] / "experiments"
ADAPT = EXPERIMENTS / "adapt.yaml"  # GC_PC climbing rule, IO_DCN and MF_DCN gated, GgC_GC ungated
RADIAL = EXPERIMENTS / "radial.yaml"  # GC_PC, IO_DCN and MF_DCN gated STDP, GgC_GC ungated


def _twins(path):
    """Two copies of an experiment's cerebellum, built and coded alike."""
    exp = load_config(path)
    rng = np.random.default_rng(0)
    q = np.column_stack((rng.uniform(-2.9, -2.4, 30), rng.uniform(-1.0, -0.1, 30)))
    angle = rng.uniform(0, 2 * np.pi, 30)
    v = np.column_stack((np.cos(angle), np.sin(angle)))
    twins = []
    for _ in range(2):
        cb = build_cerebellum(exp)
        cb.fit_mossy(q, v, np.random.default_rng(1), iterations=200)
        twins.append(cb)
    return twins


def _cycles(n, start=0):
    """Cycles of inputs and a large error that flips sign every few cycles."""
    out = []
    for t in range(start, start + n):
        a = 0.6 * t
        signals = {"q": np.array([-2.65 + 0.2 * np.sin(a), -0.55 + 0.3 * np.cos(a)]),
                   "v_hat": 1.5 * np.array([np.cos(a), np.sin(a)]), "v_star": np.array([np.cos(a), np.sin(a)])}
        error = (1.0 if (t // 3) % 2 == 0 else -1.0) * np.array([0.9, -0.9])
        out.append((signals, error))
    return out


def _weights(cb):
    return {name: cb.net.weights(name).copy() for name in cb.cfg.projections
            if cb.cfg.projections[name].plasticity is not None}


@pytest.mark.parametrize(("path", "site", "other"), [
    (ADAPT, "GC_PC", "MF_DCN"),   # a climbing-fibre projection frozen, a gated one learning
    (ADAPT, "MF_DCN", "GC_PC"),   # a gated one frozen, the climbing-fibre one learning
    (RADIAL, "GC_PC", "MF_DCN"),  # gated STDP both
    (RADIAL, "GgC_GC", "GC_PC"),  # an ungated STDP projection frozen
], ids=["adapt-pf", "adapt-mf-dcn", "radial-pf", "radial-golgi"])
def test_a_frozen_projection_keeps_its_weights_while_the_rest_learn(path, site, other):
    frozen, twin = _twins(path)
    for signals, error in _cycles(6):
        frozen.step(signals, error)
        twin.step(signals, error)
    at_onset = _weights(frozen)
    for name, w in _weights(twin).items():
        np.testing.assert_array_equal(w, at_onset[name], err_msg=f"{name}: the twins must start alike")
    frozen.freeze(site)
    assert frozen.frozen == {site}
    for signals, error in _cycles(12, start=6):
        frozen.step(signals, error)
        twin.step(signals, error)
    after, unfrozen = _weights(frozen), _weights(twin)
    np.testing.assert_array_equal(after[site], at_onset[site])
    assert np.any(unfrozen[site] != at_onset[site]), f"{site} must learn in these cycles when not frozen"
    assert np.any(after[other] != at_onset[other]), f"{other} must go on learning beside the frozen {site}"


def test_freezing_adds_to_what_is_frozen_and_learn_false_still_freezes_everything():
    frozen, _ = _twins(ADAPT)
    frozen.freeze("GC_PC")
    frozen.freeze("MF_DCN", "IO_DCN")
    assert frozen.frozen == {"GC_PC", "MF_DCN", "IO_DCN"}
    before = _weights(frozen)
    for signals, error in _cycles(4):
        frozen.step(signals, error, learn=False)
    for name, w in _weights(frozen).items():
        np.testing.assert_array_equal(w, before[name], err_msg=name)


@pytest.mark.parametrize("name", ["GC_PCX", "PC_DCN"])
def test_an_unknown_or_fixed_projection_is_refused_by_name(name):
    cb, _ = _twins(ADAPT)
    with pytest.raises(ValueError, match=f"cannot freeze {name}: not a plastic projection") as err:
        cb.freeze("GC_PC", name)
    assert "GC_PC" in str(err.value) and "MF_DCN" in str(err.value)  # the plastic ones are listed
    assert cb.frozen == frozenset(), "a refused call freezes nothing"
