"""How the cerebellar network is used as a forward model (SPEC §7): decoding and teaching."""

from __future__ import annotations

from pydantic import Field

from .schema import Strict


class CBConfig(Strict):
    """Decoding of the deep nuclei and the teaching of the cerebellum (SPEC §7).

    Velocities are in units of DM's reference speed, so v_max = 1.2 allows predictions up to 1.2 times
    the speed DM asks for.
    """

    dcn_max_hz: float = Field(100.0, gt=0, description="Θ_DCN,max of the decoding")
    v_max: float = Field(1.2, gt=0, description="v_max,j of the decoding, units of s_ref")
    smoothing_cycles: float = Field(2.0, ge=1, description="DCN rates averaged over about this many cycles")
    soa_iterations: int = Field(3000, gt=0, description="SOA iterations for the MF centres")
    gated: list[str] = Field(default_factory=lambda: ["GC_PC", "IO_DCN"],
                             description="plastic projections taught cell by cell by their climbing fibres")
    prediction_delay_cycles: int | None = Field(
        None, ge=0, description="cycles from a command to the sensed velocity it causes, which the Smith "
        "predictor's predictions wait before they are compared; null: dead time + command delay + 1 "
        "(the servo integrates over the cycle) + (velocity_frames − 1) // 2 (the camera's smoothing)")
    learn_in_test: bool = Field(True, description="keep the cerebellum learning during test reaches, as NeMo's STDP runs on")
