"""Pydantic schemas of a spiking network: populations, projections, plasticity, inputs.

A network config says *what* the network is (docs/model.md §2–§5); `neurocb.snn.build` turns it into
arrays and `neurocb.snn.Network` runs it. Nothing here knows how it is simulated. Every model
forbids unknown fields so that a typo is an error with a file and line (see `config.load`), and
units live in field names (`delay_ms`, `tau_ms`, `hold_ms`).

Cross-references (a projection naming a population, an input naming an assembly) are checked by
`NetworkConfig.reference_issues`, which reports each problem at the field that holds it.
"""

from __future__ import annotations

from typing import Annotated, Iterator, Literal, Union

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, StringConstraints, field_validator, model_validator

from ..names import ELEMENT_NAME, RUN_NAME

Loc = tuple[Union[str, int], ...]
RunName = Annotated[str, StringConstraints(pattern=f"^{RUN_NAME.pattern}$")]
"""An experiment's or network's name: one path component (`neurocb.names`)."""
ElementName = Annotated[str, StringConstraints(pattern=f"^{ELEMENT_NAME.pattern}$")]
"""A population's, assembly's, projection's, rule's or input's name (`neurocb.names`)."""


class Strict(BaseModel):
    """Base of every config model: unknown fields are errors, values are validated on assignment,
    and every number is finite (no quantity of the model is infinite or NaN; `.inf` in a YAML
    file is a mistake, not a wish)."""

    model_config = ConfigDict(extra="forbid", validate_assignment=True, allow_inf_nan=False)


class Population(Strict):
    """An Izhikevich (2003) population (docs/model.md §2).

    `assemblies` names consecutive blocks of neurons (e.g. MF: q1, q2, vx, vy × 10); their sizes
    must add up to `N`. `noise_sigma` is NeMo's per-neuron current noise σ·N(0, 1) added to I
    every step: one value for all neurons or one per neuron.
    """

    a: float
    b: float
    c: float
    d: float
    N: int = Field(gt=0, description="number of neurons")
    assemblies: dict[ElementName, Annotated[int, Field(gt=0)]] = Field(default_factory=dict)
    noise_sigma: Union[Annotated[float, Field(ge=0)], list[Annotated[float, Field(ge=0)]]] = 0.0
    v_init: float = Field(-65.0, description="initial membrane potential (mV); u starts at b·v")

    @model_validator(mode="after")
    def _sizes_add_up(self) -> "Population":
        if self.assemblies and sum(self.assemblies.values()) != self.N:
            sizes = " + ".join(str(n) for n in self.assemblies.values())
            raise ValueError(f"assembly sizes {sizes} = {sum(self.assemblies.values())} must add up to N = {self.N}")
        if isinstance(self.noise_sigma, list) and len(self.noise_sigma) != self.N:
            raise ValueError(f"noise_sigma has {len(self.noise_sigma)} values, expected one or N = {self.N}")
        return self

    def restricted_to(self, names: list[str]) -> "Population":
        """The same neurons' parameters as a population of only the named assemblies, in that
        order (what a projection with `pre_assemblies` connects from)."""
        sizes = {n: self.assemblies[n] for n in names}
        return self.model_copy(update={"N": sum(sizes.values()), "assemblies": sizes})

    def local_indices(self, names: list[str]) -> np.ndarray:
        """Local indices of the neurons of the named assemblies, in that order."""
        slices = self.assembly_slices()
        return np.concatenate([np.arange(slices[n].start, slices[n].stop) for n in names])

    def assembly_slices(self) -> dict[str, slice]:
        """Local index range of each named assembly, in declaration order."""
        out, start = {}, 0
        for name, size in self.assemblies.items():
            out[name] = slice(start, start + size)
            start += size
        return out


class Projection(Strict):
    """Synapses from population `pre` to `post` (docs/model.md §3).

    `kind` and `value`: `rnd` — each post neuron receives exactly `value` distinct pre neurons
    (with `per_pre_assembly`, `value / n_assemblies` from each pre assembly, as MF→GC takes one
    MF from each of the 4 assemblies); `prob` — each pair exists with probability `value`;
    `a2a` — all pairs; `o2o` — neuron i → neuron i. With `pre_assemblies` only the listed
    assemblies of `pre` project, and the rule treats them, in that order, as the whole pre
    population. Weights are current kicks (≈ mV); the sign
    of `w_init` makes the projection excitatory or inhibitory, and a plastic weight stays within
    [0, w_max] or [w_max, 0] (never changes sign).

    `tau_syn_ms` is the synaptic current's time constant τ. With 0 (the default, and the paper's
    model) a kick is instantaneous: w is added to the target's input current on the one step the
    spike arrives. With τ > 0 the current decays exponentially, as in NEST's `iaf_psc_exp` and
    EDLUT's current-based synapses: per 1 ms step, I_syn ← I_syn·exp(−1/τ) + Σ arriving w, so a
    kick enters at full weight on its arrival step and is w·exp(−k/τ) k steps later. w stays
    the peak current and is not normalised, so one kick delivers w / (1 − exp(−1/τ)) in all
    (≈ w·τ for τ ≫ 1 ms): a longer τ makes the same weight stronger, as in NEST.
    """

    pre: str
    post: str
    kind: Literal["rnd", "prob", "a2a", "o2o"]
    value: float | None = None
    w_init: float
    w_max: float | None = None
    delay_ms: int = Field(1, ge=1, description="axonal delay in whole ms (steps)")
    tau_syn_ms: float = Field(
        0.0, ge=0, allow_inf_nan=False,
        description="synaptic current time constant (ms): 0 — an instantaneous kick on the arrival step; "
        "τ > 0 — the kick w decays by exp(−1/τ) per step after it (peak w, not normalised)")
    plasticity: str | None = Field(None, description="name of a rule in the network's `plasticity`")
    per_pre_assembly: bool = False
    pre_assemblies: list[str] | None = Field(
        None, min_length=1, description="only these assemblies of `pre` project (e.g. MF→DCN from the efference-copy "
        "fibres alone); the connection `kind` then treats them, in the order listed, as the whole presynaptic population")
    lateral_sigma_neurons: float | None = Field(
        None, gt=0, description="lateral inhibition within each assembly (docs/model.md §6): pre = post, kind a2a; "
        "the weight between neurons d apart is w_init·(1 − exp(−d²/2σ²)), weak to near, strong to far; no self-synapse")

    @model_validator(mode="after")
    def _value_fits_kind(self) -> "Projection":
        if self.kind == "rnd":
            if self.value is None or self.value < 1 or self.value != int(self.value):
                raise ValueError("rnd needs `value`: the fan-in, a whole number ≥ 1")
        elif self.kind == "prob":
            if self.value is None or not 0.0 <= self.value <= 1.0:
                raise ValueError("prob needs `value`: a connection probability in [0, 1]")
        elif self.kind == "a2a" and self.value not in (None, 1.0):
            raise ValueError("a2a connects all pairs: `value` must be 1.0 or absent")
        elif self.kind == "o2o" and self.value is not None:
            raise ValueError("o2o takes no `value`")
        if self.per_pre_assembly and self.kind != "rnd":
            raise ValueError("per_pre_assembly applies to rnd projections only")
        if self.pre_assemblies is not None and self.lateral_sigma_neurons is not None:
            raise ValueError("pre_assemblies and lateral_sigma_neurons cannot be combined")
        if self.lateral_sigma_neurons is not None and (self.kind != "a2a" or self.pre != self.post):
            raise ValueError("lateral_sigma_neurons needs kind a2a from a population to itself")
        if self.w_max is not None:
            if self.w_init == 0.0 or (self.w_max > 0) != (self.w_init > 0):
                raise ValueError(f"w_max = {self.w_max} must have the sign of w_init = {self.w_init}")
            if abs(self.w_max) < abs(self.w_init):
                raise ValueError(f"|w_max| = {abs(self.w_max)} is below |w_init| = {abs(self.w_init)}")
        return self

    @property
    def sign(self) -> float:
        """+1 for excitatory, −1 for inhibitory synapses."""
        return -1.0 if self.w_init < 0 else 1.0


class _Rule(Strict):
    pairing: Literal["all", "nearest"] = Field(
        "all", description="all spike pairs (additive traces) or nearest neighbour (traces reset to 1)"
    )
    apply_every_ms: int | None = Field(
        None, ge=1, description="apply accumulated changes every this many ms; null: only when a protocol calls apply"
    )


class AntisymmetricSTDP(_Rule):
    """Antisymmetric STDP of the cerebellum (docs/model.md §4, corrected).

    Δt = t_post − t_arrival:  Δw = +S_b·exp(−Δt/τ_b) for Δt ≥ 0,  −S_a·exp(−|Δt|/τ_a) for Δt < 0.
    A spike arriving in the step its target fires counts as causal (Δt = 0 potentiates), as in NeMo.
    """

    rule: Literal["antisymmetric"]
    S_a: float = Field(ge=0)
    S_b: float = Field(ge=0)
    tau_a_ms: float = Field(gt=0)
    tau_b_ms: float = Field(gt=0)


class SymmetricSTDP(_Rule):
    """Symmetric ("Mexican hat") STDP of the DM (docs/model.md §4, corrected).

    Δw = S·(1 − (Δt/τ1)²)·exp(−|Δt|/τ2): potentiation for |Δt| < τ1, depression beyond.
    """

    rule: Literal["symmetric"]
    S: float
    tau1_ms: float = Field(gt=0)
    tau2_ms: float = Field(gt=0)


class ClimbingFibreRule(_Rule):
    """Parallel-fibre plasticity taught by the climbing fibre, per control cycle (docs/cerebellum.md,
    "The climbing-fibre rule"): the cerebellar learning rule of Marr, Albus and Ito as the
    strongest spiking cerebellar controllers use it (EDLUT, CerebNEST), on a GC→PC projection.

    With n_i the spikes of parallel fibre i in the cycle just run, c_j the climbing-fibre signal of
    Purkinje cell j (the share of the cells of the olive assembly that teaches it that fired in the
    cycle: a complex spike is one event however many spikes its burst holds), T the cycle and κ(s) =
    (s/s_peak)·exp(1 − s/s_peak) a kernel over the lag s = k·T (κ(0) = 0):

        Δw_ij = ltp·f(t)·n_i − ltd·c_j·Σ_{k=0..K} κ(k·T)·n_i(t − k)

    A fixed potentiation per PF spike, and depression at each climbing-fibre spike of the PFs that
    were active about `kernel_peak_ms` before it (the error the olive reports now is that of a
    prediction made a loop latency earlier). The PF history starts afresh with every reach, as the
    network's state does, so in a reach's first cycles a CF spike finds little recorded to depress;
    with `ltp_follows_history` the potentiation is scaled alike, by the share f(t) of Σκ that the
    recorded history covers (0 in a reach's first cycle, 1 once all K + 1 are recorded), and the rule
    is at its balance from the first cycle on (f ≡ 1 without it). The two balance where the teaching
    olive cells fire in a share ltp / (ltd·Σκ) of the cycles. Weights stay within [0, w_max].
    Applied by the cerebellum model each cycle, never by the network's own schedule
    (`apply_every_ms` must be unset).
    """

    rule: Literal["climbing"]
    pairing: Literal["all"] = Field("all", description="unused: the rule pairs spike counts per cycle, not spikes")
    ltp: float = Field(ge=0, description="weight added per parallel-fibre spike")
    ltd: float = Field(ge=0, description="weight removed per climbing-fibre spike, per unit of the kernel-weighted PF spikes")
    kernel_peak_ms: float = Field(150.0, gt=0, description="lag (ms) at which a PF spike is most depressed by a CF spike")
    kernel_cycles: int = Field(16, ge=1, description="how many past control cycles the kernel reaches")
    ltp_follows_history: bool = Field(False, description="scale the potentiation by the share of the kernel the "
                                      "PF history recorded since the reach began covers, as depression is "
                                      "limited to it (false: full potentiation from a reach's first cycle)")

    @model_validator(mode="after")
    def _applied_by_the_model(self):
        if self.apply_every_ms is not None:
            raise ValueError("the climbing-fibre rule is applied by the cerebellum each control cycle; "
                             "apply_every_ms must be unset")
        return self


STDPRule = Union[AntisymmetricSTDP, SymmetricSTDP]
"""The rules the network engine itself runs, spike by spike."""

PlasticityRule = Annotated[Union[AntisymmetricSTDP, SymmetricSTDP, ClimbingFibreRule], Field(discriminator="rule")]


class RandomSchedule(Strict):
    """A variable held for `hold_ms`, then redrawn uniformly in its range (seeded)."""

    kind: Literal["random"]
    hold_ms: int = Field(gt=0)


class ListSchedule(Strict):
    """Explicit values, each held for `hold_ms`, cycled: one row per step of the schedule."""

    kind: Literal["list"]
    hold_ms: int = Field(gt=0)
    values: list[list[float]] = Field(min_length=1)


Schedule = Annotated[Union[RandomSchedule, ListSchedule], Field(discriminator="kind")]


class EncodedVariable(Strict):
    """One population-coded variable: its range and, optionally, tuning centres and widths.

    Without `centres` they are equally spaced over `range`; without `sigma` each neuron's width is
    the spacing to its neighbour (docs/model.md §5, the SOA's convention).
    """

    range: tuple[float, float]
    centres: list[float] | None = None
    sigma: float | None = Field(None, gt=0)

    @field_validator("range")
    @classmethod
    def _ordered(cls, r: tuple[float, float]) -> tuple[float, float]:
        if not r[0] < r[1]:
            raise ValueError(f"range must be [min, max] with min < max, got {list(r)}")
        return r


class GaussianInput(Strict):
    """Gaussian population-coded current into named assemblies (docs/model.md §5).

    Neuron i of the assembly encoding ψ gets I_i = i_max·exp(−(ψ − ψ_c,i)² / (2σ_i²)) on every
    step. `variables` maps assembly name → variable; ψ follows `schedule`, or a protocol sets it.
    """

    kind: Literal["gaussian"]
    target: str
    i_max: float = Field(ge=0)
    variables: dict[ElementName, EncodedVariable] = Field(min_length=1)
    saturate: bool = Field(False, description="encode a value beyond an assembly's outermost centre as that "
                           "centre, so the two ends of a range stay distinguishable instead of both falling silent")
    schedule: Schedule | None = Field(None, description="standalone value changes; null: set by a protocol")


class TonicInput(Strict):
    """A constant current into a population (or one of its assemblies)."""

    kind: Literal["tonic"]
    target: str
    assembly: str | None = None
    current: float


class ErrorDOF(Strict):
    positive: str
    negative: str


class GradedOlive(Strict):
    """The olive as a rare, error-graded teacher (docs/cerebellum.md, "The climbing-fibre rule"): each
    time the error is set (once a control cycle), every IO neuron of DOF j's positive assembly
    receives `i_max` with probability p+ = clip(`rest` + `gain`·e_j, 0, `max`), each of its
    negative one with p− = clip(`rest` − `gain`·e_j, 0, `max`), independently: at zero error both
    fire at the resting rate, and the error moves them apart, as the olive's 1–5 Hz climbing
    fibres fire more often with a larger error."""

    rest: float = Field(0.03, ge=0, le=1, description="probability per setting at zero error (0.03 a 33 ms cycle "
                        "≈ 1 Hz with one spike per current pulse)")
    gain: float = Field(0.1, ge=0, description="change of the probability per unit error")
    max: float = Field(0.15, gt=0, le=1, description="the probability's ceiling (0.15 a 33 ms cycle ≈ 4.5 Hz)")


class ErrorInput(Strict):
    """Inferior-olive teaching current (docs/model.md §7): per DOF j, IO+_j receives `i_max` while the signed
    error e_j > `threshold` (Υ), IO−_j while e_j < −Υ, nothing otherwise; or, with `graded`, each
    IO neuron receives it with a probability that rises with the error (`GradedOlive`; the
    threshold is then unused). Standalone, e follows `schedule` over `range`; in the cerebellar
    model the protocol sets it every control cycle.
    """

    kind: Literal["error"]
    target: str
    dofs: list[ErrorDOF] = Field(min_length=1)
    threshold: float = Field(0.0, ge=0)
    i_max: float = Field(ge=0)
    range: tuple[float, float] = (-1.0, 1.0)
    schedule: Schedule | None = None
    graded: GradedOlive | None = None


Input = Annotated[Union[GaussianInput, TonicInput, ErrorInput], Field(discriminator="kind")]


class Monitor(Strict):
    """What is recorded: spikes of these populations (all if null) and the rate window."""

    spikes: list[str] | None = None
    rate_window_ms: int = Field(10, gt=0)


def scaled_size(n: int, scale: float) -> int:
    """A population's or assembly's size at `scale` (rounded to the nearest whole neuron)."""
    return int(round(n * scale))


class NetworkConfig(Strict):
    """A complete spiking network: `neurocb simulate` runs one of these on its own.

    `scale` builds a bigger (or smaller) version of the same network; see `scaled`.
    """

    kind: Literal["network"] = "network"
    name: RunName = "network"
    seed: int = Field(0, ge=0)
    scale: float = Field(1.0, gt=0, description="multiplies every population and assembly size, keeping each "
                         "neuron's fan-in (prob p ÷ the pre population's growth, rnd unchanged, a2a weights ÷ it)")
    numerics: Literal["nemo", "izhikevich2003"] = "nemo"
    populations: dict[ElementName, Population] = Field(min_length=1)
    projections: dict[ElementName, Projection] = Field(default_factory=dict)
    plasticity: dict[ElementName, PlasticityRule] = Field(default_factory=dict)
    inputs: dict[ElementName, Input] = Field(default_factory=dict)
    monitor: Monitor = Field(default_factory=Monitor)

    def without_schedules(self, *, plasticity: bool = False) -> "NetworkConfig":
        """A copy whose inputs change only when a protocol sets them (the network embedded in a
        controller, not run standalone); with `plasticity`, also no rule applies its changes on
        its own schedule, so only the protocol applies them."""
        cfg = self.model_copy(deep=True)
        for name, inp in cfg.inputs.items():
            if getattr(inp, "schedule", None) is not None:
                cfg.inputs[name] = inp.model_copy(update={"schedule": None})
        if plasticity:
            for name, rule in cfg.plasticity.items():
                cfg.plasticity[name] = rule.model_copy(update={"apply_every_ms": None})
        return cfg

    def _growth(self) -> dict[str, float]:
        """Per population, N at `scale` ÷ N (not exactly `scale`: sizes are whole neurons)."""
        out = {}
        for name, pop in self.populations.items():
            sizes = list(pop.assemblies.values()) or [pop.N]
            out[name] = sum(scaled_size(n, self.scale) for n in sizes) / pop.N
        return out

    def scaled(self) -> "NetworkConfig":
        """This network with every population `scale` times as large and each neuron's input kept.

        - Sizes: N and every assembly × `scale`, rounded per assembly (so N is their sum), names
          kept; per-neuron lists (`noise_sigma`, Gaussian `centres`) are stretched to the new size
          (`noise_sigma` by repetition, centres by linear interpolation).
        - `prob`: p ÷ g, where g = (new N ÷ old N) of the pre population, so the mean fan-in
          p·N_pre is unchanged; `rnd`: the fan-in is unchanged.
        - `a2a`: still all pairs, so its fan-in grows by g; its weights (`w_init`, `w_max`) are
          divided by g so the summed input of a synchronous pre population is kept.
          `lateral_sigma_neurons` is × g, so inhibition keeps its shape over an assembly.
        - `o2o`, delays and plasticity rules are as they are (an a2a plastic projection's STDP
          steps are not scaled with its weights).

        Returns a config with `scale` 1 (so it is not scaled twice); `self` if `scale` is 1.
        """
        if self.scale == 1:
            return self
        data = self.model_dump()
        growth = self._growth()
        for name, pop in data["populations"].items():
            old_n = pop["N"]
            if pop["assemblies"]:
                pop["assemblies"] = {a: scaled_size(n, self.scale) for a, n in pop["assemblies"].items()}
                pop["N"] = sum(pop["assemblies"].values())
            else:
                pop["N"] = scaled_size(old_n, self.scale)
            if isinstance(pop["noise_sigma"], list):
                pick = np.minimum((np.arange(pop["N"]) * old_n) // pop["N"], old_n - 1)
                pop["noise_sigma"] = [pop["noise_sigma"][i] for i in pick]
        for proj in data["projections"].values():
            g = growth[proj["pre"]]
            if proj["kind"] == "prob":
                proj["value"] = proj["value"] / g
            elif proj["kind"] == "a2a":
                proj["w_init"] /= g
                if proj["w_max"] is not None:
                    proj["w_max"] /= g
                if proj["lateral_sigma_neurons"] is not None:
                    proj["lateral_sigma_neurons"] *= g
        for inp in data["inputs"].values():
            if inp["kind"] != "gaussian":
                continue
            sizes = data["populations"][inp["target"]]["assemblies"]
            for a, var in inp["variables"].items():
                if var["centres"] is not None and a in sizes:
                    old = np.asarray(var["centres"], float)
                    var["centres"] = np.interp(np.linspace(0, old.size - 1, sizes[a]), np.arange(old.size), old).tolist()
        data["scale"] = 1.0
        return NetworkConfig.model_validate(data)

    def reference_issues(self) -> Iterator[tuple[Loc, str]]:
        """Yield (location, message) for every name that refers to nothing, or a size mismatch
        (at `scale`: a population or assembly left without neurons, p ÷ growth above 1)."""
        pops = self.populations
        known = ", ".join(pops)
        if self.scale != 1:
            for name, pop in pops.items():
                for a, n in (pop.assemblies or {"N": pop.N}).items():
                    if scaled_size(n, self.scale) < 1:
                        what = f"assembly {a} of {name}" if pop.assemblies else name
                        yield ("scale",), f"scale {self.scale:g} leaves {what} ({n} neurons) with none"
                        break
            growth = self._growth()
            for name, proj in self.projections.items():
                if proj.kind == "prob" and proj.pre in growth and growth[proj.pre] > 0 and proj.value / growth[proj.pre] > 1:
                    yield ("scale",), (f"scale {self.scale:g} would need probability {proj.value / growth[proj.pre]:.3g} > 1 "
                                       f"for projections.{name} to keep its fan-in")
        for name, proj in self.projections.items():
            for end in ("pre", "post"):
                pop = getattr(proj, end)
                if pop not in pops:
                    yield ("projections", name, end), f"unknown population '{pop}'; expected one of {known}"
            if proj.pre not in pops or proj.post not in pops:
                continue
            pre, post = pops[proj.pre], pops[proj.post]
            if proj.lateral_sigma_neurons is not None and not pre.assemblies:
                yield ("projections", name, "lateral_sigma_neurons"), f"{proj.pre} has no assemblies to inhibit within"
            if proj.pre_assemblies is not None:
                unknown = [a for a in proj.pre_assemblies if a not in pre.assemblies]
                if unknown or len(set(proj.pre_assemblies)) != len(proj.pre_assemblies):
                    what = f"unknown assemblies {', '.join(unknown)}" if unknown else "assemblies listed twice"
                    yield ("projections", name, "pre_assemblies"), (f"{what}; expected distinct names among {proj.pre}'s: "
                                                                    f"{', '.join(pre.assemblies) or 'none'}")
                    continue
                pre = pre.restricted_to(proj.pre_assemblies)
            if proj.kind == "o2o" and pre.N != post.N:
                yield ("projections", name, "kind"), f"o2o needs equal sizes, {proj.pre} has {pre.N} and {proj.post} {post.N}"
            if proj.kind == "rnd":
                groups = len(pre.assemblies) if proj.per_pre_assembly else 1
                if proj.per_pre_assembly and not pre.assemblies:
                    yield ("projections", name, "per_pre_assembly"), f"{proj.pre} has no assemblies"
                elif int(proj.value) % groups:
                    yield ("projections", name, "value"), f"fan-in {int(proj.value)} is not a multiple of {groups} assemblies"
                else:
                    smallest = min(pre.assemblies.values()) if proj.per_pre_assembly else pre.N
                    if int(proj.value) // groups > smallest:
                        yield ("projections", name, "value"), f"fan-in {int(proj.value)} exceeds the {smallest} available pre neurons"
            if proj.plasticity is not None and proj.plasticity not in self.plasticity:
                rules = ", ".join(self.plasticity) or "none defined"
                yield ("projections", name, "plasticity"), f"unknown plasticity rule '{proj.plasticity}'; expected one of {rules}"
        for name, inp in self.inputs.items():
            if inp.target not in pops:
                yield ("inputs", name, "target"), f"unknown population '{inp.target}'; expected one of {known}"
                continue
            asm = pops[inp.target].assemblies
            wanted: list[tuple[Loc, str]] = []
            if isinstance(inp, GaussianInput):
                wanted = [(("inputs", name, "variables", a), a) for a in inp.variables]
                if isinstance(inp.schedule, ListSchedule):
                    for i, row in enumerate(inp.schedule.values):
                        if len(row) != len(inp.variables):
                            yield ("inputs", name, "schedule", "values", i), f"{len(row)} values, expected one per variable ({len(inp.variables)})"
            elif isinstance(inp, TonicInput) and inp.assembly is not None:
                wanted = [(("inputs", name, "assembly"), inp.assembly)]
            elif isinstance(inp, ErrorInput):
                wanted = [(("inputs", name, "dofs", j, s), getattr(d, s)) for j, d in enumerate(inp.dofs) for s in ("positive", "negative")]
                if isinstance(inp.schedule, ListSchedule):
                    for i, row in enumerate(inp.schedule.values):
                        if len(row) != len(inp.dofs):
                            yield ("inputs", name, "schedule", "values", i), f"{len(row)} values, expected one per DOF ({len(inp.dofs)})"
            for loc, a in wanted:
                if a not in asm:
                    yield loc, f"unknown assembly '{a}' of {inp.target}; expected one of {', '.join(asm) or 'none defined'}"
            if isinstance(inp, GaussianInput):
                for a, var in inp.variables.items():
                    if a in asm and var.centres is not None and len(var.centres) != asm[a]:
                        yield ("inputs", name, "variables", a, "centres"), f"{len(var.centres)} centres for an assembly of {asm[a]} neurons"
        if self.monitor.spikes is not None:
            for i, pop in enumerate(self.monitor.spikes):
                if pop not in pops:
                    yield ("monitor", "spikes", i), f"unknown population '{pop}'; expected one of {known}"
