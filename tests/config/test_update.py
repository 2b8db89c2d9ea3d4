"""`with_values` (overrides on a parsed config) against the loader's own ``--set`` (the reference)."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from neurocb.config import ConfigError, ExperimentConfig, load_config
from neurocb.config.update import with_values

RADIAL = Path(__file__).resolve().parents[2] / "experiments" / "radial.yaml"

CASES = [
    ["cerebellum.populations.MF.d=9.5"],
    ["cerebellum.populations.MF.a=0.031", "cerebellum.populations.MF.b=0.2", "cerebellum.populations.MF.c=-61.25",
     "cerebellum.inputs.mossy.i_max=15.125"],
    ["cerebellum.projections.MF_GC.w_init=7.5", "cerebellum.projections.GgC_GC.w_init=-3.0",
     "cerebellum.populations.GC.c=-52.0"],
    ["cerebellum.projections.BC_PC.w_init=-20.0", "cerebellum.inputs.olive.i_max=4.5"],
    ["cerebellum.projections.MF_DCN.w_init=6.0", "cb.dcn_max_hz=150.0"],
    ["seed=4.0", "cerebellum.projections.GC_PC.delay_ms=2.0"],
    ["cerebellum.inputs.mossy.variables.q1.range.1=-140.0", "optimise.mf.weights.0=0.25"],
    ["cerebellum.populations.MF.d=3.0", "cerebellum.populations.MF.d=4.0"],
    ["cerebellum.populations.MF.noise_sigma=0.5"],
]


def _values(overrides: list[str]) -> dict:
    out = {}
    for text in overrides:
        path, _, value = text.partition("=")
        out[path] = yaml.safe_load(value)
    return out


@pytest.fixture(scope="module")
def base() -> ExperimentConfig:
    return load_config(RADIAL, expect=ExperimentConfig)


@pytest.mark.parametrize("overrides", CASES, ids=lambda o: o[0])
def test_equals_reparsing_the_yaml_with_the_overrides(base, overrides):
    reference = load_config(RADIAL, overrides, expect=ExperimentConfig)
    got = with_values(base, _values(overrides))
    assert got.model_dump() == reference.model_dump()
    assert got == reference
    assert type(got.cerebellum.inputs["mossy"]) is type(reference.cerebellum.inputs["mossy"])


def test_the_base_config_is_left_as_it_was(base):
    before = base.model_dump()
    with_values(base, {"cerebellum.populations.MF.d": 1.0, "optimise.mf.weights.1": 0.1})
    assert base.model_dump() == before


@pytest.mark.parametrize("path, value, field, message", [
    ("cerebellum.projections.GgC_GC.w_init", -20.0, "cerebellum.projections.GgC_GC", "w_max"),
    ("cerebellum.populations.MF.dd", 1.0, "cerebellum.populations.MF.dd", "did you mean 'd'"),
    ("cerebellum.inputs.mossy.i_max", -1.0, "cerebellum.inputs.mossy.i_max", ">= 0"),
    ("cerebellum.populations.MF.N", 41.0, "cerebellum.populations.MF", "must add up to N = 41"),
    ("cerebellum.inputs.mossy.variables.q1.range.2", 1.0, "cerebellum.inputs.mossy.variables.q1.range.2",
     "out of range"),
    ("seed", 1.5, "seed", "integer"),
])
def test_errors_name_the_field(base, path, value, field, message):
    with pytest.raises(ConfigError) as info:
        with_values(base, {path: value})
    (issue,) = info.value.issues
    assert issue.field == field and message in issue.message
    with pytest.raises(ConfigError):
        load_config(RADIAL, [f"{path}={value!r}"], expect=ExperimentConfig)


def test_cross_reference_problems_are_reported(base):
    with pytest.raises(ConfigError) as info:
        with_values(base, {"cerebellum.projections.MF_GC.pre": "XX"})
    assert any(i.field == "cerebellum.projections.MF_GC.pre" and "unknown population" in i.message
               for i in info.value.issues)
