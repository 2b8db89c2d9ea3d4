"""Schema helpers that change how a network is embedded in a controller."""

from __future__ import annotations

from pathlib import Path

import pytest

from neurocb.config import load_config
from neurocb.config.schema import NetworkConfig

CEREBELLUM = Path(__file__).resolve().parents[2] / "configs" / "network" / "cerebellum.yaml"


def test_without_schedules_strips_a_copy_only():
    cfg = load_config(CEREBELLUM)
    assert cfg.inputs["mossy"].schedule is not None and cfg.plasticity["golgi"].apply_every_ms == 33
    inputs_only = cfg.without_schedules()
    assert inputs_only.inputs["mossy"].schedule is None and inputs_only.inputs["olive"].schedule is None
    assert inputs_only.plasticity["golgi"].apply_every_ms == 33
    both = cfg.without_schedules(plasticity=True)
    assert all(rule.apply_every_ms is None for rule in both.plasticity.values())
    assert cfg.inputs["mossy"].schedule is not None and cfg.plasticity["golgi"].apply_every_ms == 33
    assert both.model_dump(exclude={"inputs", "plasticity"}) == cfg.model_dump(exclude={"inputs", "plasticity"})


def _with_scale(scale):
    from neurocb.config.schema import NetworkConfig

    return NetworkConfig.model_validate({**load_config(CEREBELLUM).model_dump(), "scale": scale})


def test_scaled_multiplies_sizes_and_keeps_fan_in():
    """`scale` 10: every population and assembly × 10 with its name, prob p ÷ 10 (mean fan-in
    p·N_pre kept), rnd fan-in kept, a2a weights ÷ 10 (summed input kept), o2o as it is."""
    base, big = _with_scale(1.0), _with_scale(10.0).scaled()
    assert big.scale == 1.0 and _with_scale(1.0).scaled() == base
    for name, pop in base.populations.items():
        assert big.populations[name].N == 10 * pop.N
        assert big.populations[name].assemblies == {a: 10 * n for a, n in pop.assemblies.items()}
    for name, proj in base.projections.items():
        new = big.projections[name]
        n_pre, n_pre_big = base.populations[proj.pre].N, big.populations[proj.pre].N
        if proj.kind == "prob":
            assert new.value * n_pre_big == pytest.approx(proj.value * n_pre)
        elif proj.kind == "a2a":
            assert new.w_init * n_pre_big == pytest.approx(proj.w_init * n_pre)
            assert new.w_max is None or new.w_max * n_pre_big == pytest.approx(proj.w_max * n_pre)
        else:
            assert (new.value, new.w_init, new.w_max) == (proj.value, proj.w_init, proj.w_max)
    assert big.inputs == base.inputs and big.plasticity == base.plasticity


def test_scaled_stretches_per_neuron_lists():
    from neurocb.config.schema import NetworkConfig

    cfg = NetworkConfig.model_validate({
        "scale": 3,
        "populations": {"A": {"a": 0.02, "b": 0.2, "c": -65, "d": 8, "N": 4, "assemblies": {"x": 2, "y": 2},
                              "noise_sigma": [1.0, 2.0, 3.0, 4.0]}},
        "inputs": {"g": {"kind": "gaussian", "target": "A", "i_max": 5,
                         "variables": {"x": {"range": [0, 1], "centres": [0.0, 1.0]}}}},
    }).scaled()
    assert cfg.populations["A"].noise_sigma == [1.0] * 3 + [2.0] * 3 + [3.0] * 3 + [4.0] * 3
    assert cfg.inputs["g"].variables["x"].centres == pytest.approx([0.0, 0.2, 0.4, 0.6, 0.8, 1.0])


def test_scale_errors_name_the_field():
    from pydantic import ValidationError

    from neurocb.snn import Network

    with pytest.raises(ValidationError) as err:
        _with_scale(0.0)
    assert err.value.errors()[0]["loc"] == ("scale",)
    issues = list(_with_scale(0.01).reference_issues())
    assert issues and all(loc == ("scale",) for loc, _ in issues)
    assert any("leaves assembly q1 of MF (10 neurons) with none" in msg for _, msg in issues)
    with pytest.raises(ValueError, match=r"scale: scale 0.01 leaves"):
        Network(_with_scale(0.01))
    with pytest.raises(ValueError, match=r"scale: scale 0.5 would need probability 1.6 > 1 for projections.GC_PC"):
        Network(_with_scale(0.5))


@pytest.mark.parametrize("bad", [-1.0, float("inf"), float("nan"), "fast"])
def test_tau_syn_errors_name_the_field(bad):
    from pydantic import ValidationError

    with pytest.raises(ValidationError) as err:
        NetworkConfig.model_validate({
            "populations": {"A": {"a": 0.02, "b": 0.2, "c": -65, "d": 8, "N": 2}},
            "projections": {"AA": {"pre": "A", "post": "A", "kind": "o2o", "w_init": 1.0, "tau_syn_ms": bad}},
        })
    assert err.value.errors()[0]["loc"] == ("projections", "AA", "tau_syn_ms")
    assert "tau_syn_ms" in str(err.value)


def test_tau_syn_defaults_to_instantaneous():
    proj = NetworkConfig.model_validate({
        "populations": {"A": {"a": 0.02, "b": 0.2, "c": -65, "d": 8, "N": 2}},
        "projections": {"AA": {"pre": "A", "post": "A", "kind": "o2o", "w_init": 1.0}},
    }).projections["AA"]
    assert proj.tau_syn_ms == 0.0
    assert proj.model_copy(update={"tau_syn_ms": 5}).tau_syn_ms == 5
