"""The differential-mapping SNN (DM, docs/model.md §6): its network and how values are coded.

The network must have populations `q` (assemblies q1, q2: joint angles), `v` (vx, vy: the unit
Cartesian direction) and `qdot` (qd1, qd2: joint velocities), and Gaussian inputs
`joint_angles` → q, `velocity` → v and `teacher` → qdot. Ranges of q come from the robot's joint
ranges (or the SOA on babbling data), of v from [−1, 1], of q̇ from the babbling data.
"""

from __future__ import annotations

from typing import Iterator, Literal

from pydantic import Field

from .schema import GaussianInput, Loc, NetworkConfig, Strict

POPULATIONS = {"q": ("q1", "q2"), "v": ("vx", "vy"), "qdot": ("qd1", "qd2")}
INPUTS = {"joint_angles": "q", "velocity": "v", "teacher": "qdot"}


class SOAConfig(Strict):
    """Self-organising centres of the input assemblies from babbling data (docs/model.md §5)."""

    enabled: bool = True
    iterations: int = Field(3000, gt=0)
    rho0: float = Field(0.3, gt=0, le=1)
    theta0: float | None = Field(None, gt=0, description="initial neighbourhood width (neurons); null: n/2")


class DMTraining(Strict):
    """Teacher-driven training on babbling samples (docs/model.md §6).

    Each sample (q, v, q̇) is held for `window_ms`: the input layer encodes q and v/‖v‖, the
    output layer is driven by the teacher encoding q̇ scaled to `reference_speed_m_s`, and STDP
    changes are applied after every sample. Samples slower than `min_speed_m_s` (the arm at
    rest, where the camera's direction is noise) are skipped.

    `contrastive`: after the teacher-driven window, the same inputs are presented for a second
    window with the teacher silent, and that window's STDP is applied with the opposite reward
    (NeMo's `apply_stdp(reward)`). The net change is ∝ r_in·(r_out,taught − r_out,free), a
    delta rule: learning stops where the network already produces the taught q̇ (docs/dm.md).
    It is a true delta rule only if the taught window's output is the teacher's pattern, not
    teacher + the network's own drive: `teacher_surround` (a negative current on every output
    neuron while teaching) silences the neurons the teacher does not drive, so the free window's
    wrong spikes are unlearnt. Without `contrastive`, training is the purely Hebbian
    association of docs/model.md §6.
    """

    epochs: int = Field(1, gt=0)
    contrastive: bool = True
    learning_rate: float = Field(1.0, gt=0, description="reward passed to apply_stdp for taught windows")
    teacher_surround: float = Field(0.0, ge=0, description="during taught windows every output neuron "
                                    "also gets this negative current (the teacher's surround), so neurons "
                                    "away from the taught q̇ are silenced whatever their input drive")
    final_learning_fraction: float = Field(1.0, gt=0, le=1, description="the reward falls linearly over "
                                           "training from `learning_rate` to this fraction of it (1: constant)")
    min_speed_m_s: float = Field(0.01, ge=0)
    shuffle: bool = True
    qdot_percentile: float = Field(0.5, ge=0, lt=50, description="q̇ range: the data's percentiles "
                                   "[p, 100 − p] (before `qdot_margin`); larger p ignores more of the heavy tails")
    qdot_margin: float = Field(0.15, ge=0, description="q̇ range = data range widened by this fraction on each side")


class DMConfig(Strict):
    """DM: network, coding and training settings; `configs/network/dm.yaml`."""

    kind: Literal["dm"] = "dm"
    network: NetworkConfig
    window_ms: int | None = Field(None, gt=0, description="SNN time per sample / command; null: one control cycle")
    reference_speed_m_s: float = Field(0.05, gt=0, description="Cartesian speed the decoded q̇ produces")
    sigma_spacings: float = Field(1.0, gt=0, description="tuning width σ_i of every code, in units of the "
                                  "spacing to the neighbouring centre (docs/model.md §5: 1)")
    teacher_sigma_spacings: float | None = Field(None, gt=0, description="tuning width of the teacher "
                                                 "(output) code in spacings; null: `sigma_spacings`")
    decode_threshold: float = Field(0.0, ge=0, lt=1, description="central-neuron decoding: before the "
                                    "centre of mass, each output assembly's rates are lowered by this fraction "
                                    "of its peak rate and clipped at 0 (0: plain centre of mass, docs/model.md §5)")
    soa: SOAConfig = Field(default_factory=SOAConfig)
    training: DMTraining = Field(default_factory=DMTraining)

    def reference_issues(self) -> Iterator[tuple[Loc, str]]:
        for loc, message in self.network.reference_issues():
            yield ("network", *loc), message
        pops = self.network.populations
        for pop, assemblies in POPULATIONS.items():
            if pop not in pops:
                yield ("network", "populations"), f"DM needs a population '{pop}' with assemblies {', '.join(assemblies)}"
            elif tuple(pops[pop].assemblies) != assemblies:
                yield ("network", "populations", pop, "assemblies"), f"expected assemblies {', '.join(assemblies)} in this order"
        for name, pop in INPUTS.items():
            inp = self.network.inputs.get(name)
            if not isinstance(inp, GaussianInput) or inp.target != pop:
                yield ("network", "inputs"), f"DM needs a gaussian input '{name}' into population '{pop}'"
            elif tuple(inp.variables) != POPULATIONS[pop]:
                yield ("network", "inputs", name, "variables"), f"expected variables {', '.join(POPULATIONS[pop])} in this order"
