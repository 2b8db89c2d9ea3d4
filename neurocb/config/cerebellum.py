"""How the cerebellar network is used as a forward model (docs/model.md §7): decoding and teaching."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from .schema import Strict


class CBConfig(Strict):
    """Decoding of the deep nuclei and the teaching of the cerebellum (docs/model.md §7).

    Velocities are in units of DM's reference speed, so v_max = 1.2 allows predictions up to 1.2 times
    the speed DM asks for.
    """

    dcn_max_hz: float = Field(100.0, gt=0, description="Θ_DCN,max of the decoding")
    v_max: float = Field(1.2, gt=0, description="v_max,j of the decoding, units of s_ref")
    smoothing_cycles: float = Field(2.0, ge=1, description="DCN rates averaged over about this many cycles")
    soa_iterations: int = Field(3000, gt=0, description="SOA iterations for the MF centres")
    gated: list[str] = Field(default_factory=lambda: ["GC_PC", "IO_DCN"],
                             description="plastic projections taught cell by cell by their climbing fibres")
    eligibility_cycles: int | None = Field(
        None, ge=0, description="cycles a gated synapse's pairings wait for the olive's verdict (an "
        "eligibility trace, models/cerebellum.py): the error that arrives now is that of the prediction made "
        "that long ago; null: the prediction delay for 'smith', 0 (the present cycle) for 'paper'")
    control_law: Literal["smith", "paper"] = Field(
        "smith", description="how the prediction corrects what DM is fed (models/smith.py): 'smith', a "
        "classical Smith predictor with feed-forward and integral action whose forward model sees the "
        "command in flight; 'paper', the paper's v̂ = 2·v* − v̌ with ṽ = CB(q, v*)")
    integral_gain: float | None = Field(
        None, gt=0, description="k of the 'smith' law's integral action; null: chosen from the linearised "
        "loop at the experiment's latency (models.smith.choose_classical_gains)")
    proportional_gain: float | None = Field(
        None, ge=0, description="K_p of the 'smith' law's proportional action on v* − v̌; null: chosen with k "
        "where integral_gain is null, else 0; the 'paper' law has no gains")
    prediction_delay_cycles: int | None = Field(
        None, ge=1, description="cycles a prediction waits before it is compared with the sensed velocity; "
        "null: the whole loop latency for 'smith' (`protocols.pipeline.loop_latency_cycles`: the velocity "
        "the command causes), the camera's dead time for 'paper' (its ṽ(t+τ))")
    error_filter_cycles: float | None = Field(
        None, ge=1, description="time constant (control cycles) of the first-order filter on the error's "
        "way into v̌ (the filtered Smith predictor, models/smith.py); 1: none. The olive is taught with the "
        "raw error either way. null: chosen from the law's linearised loop at the experiment's latency")
    predict_position: bool = Field(
        False, description="'smith' law only: v* points from the present point the predictor infers, the "
        "seen point plus the motion the camera has not shown yet (its predictions of the velocity over the "
        "dead time and the command delay), not from the seen, delayed point (models.smith.ClassicalLaw)")
    learn_in_test: bool = Field(True, description="keep the cerebellum learning during test reaches, as NeMo's STDP runs on")

    @model_validator(mode="after")
    def _check(self) -> CBConfig:
        if self.control_law == "paper" and self.predict_position:
            raise ValueError("predict_position needs control_law 'smith': the 'paper' law's prediction is made "
                             "before the command, of the velocity a dead time on, not of the motion in flight; "
                             "set cb.predict_position=false")
        return self
