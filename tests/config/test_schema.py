"""Schema helpers that change how a network is embedded in a controller."""

from __future__ import annotations

from pathlib import Path

from neurocb.config import load_config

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
