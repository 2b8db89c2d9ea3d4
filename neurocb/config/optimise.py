"""Layer-by-layer optimisation settings (docs/model.md §8): one stage per layer, in order MF, GC, PC, DCN.

Each stage declares its hyperparameter subset H_i as a search space whose keys are dotted paths
of the experiment (the same paths `--set` takes, e.g. ``cerebellum.inputs.mossy.i_max``), and
the targets, test inputs, budget and objective weights w_i of its objective f_i = O_i · w_i.
A search dimension is written ``[distribution, low, high]`` (``[quniform, low, high, q]``);
``loguniform`` bounds are the values themselves, not their logarithms. A stage file has
``kind: optimise-<layer>`` so that `neurocb validate` can check it on its own.
"""

from __future__ import annotations

import math
from typing import Any, Literal

from pydantic import Field, StrictFloat, StrictInt, model_validator

from .schema import Strict

LAYERS = ("mf", "gc", "pc", "dcn")
STAGE_KINDS: dict[str, type] = {}


class Dimension(Strict):
    """One hyperparameter's prior: uniform, log-uniform or quantised uniform over [low, high].

    Written in YAML as a list, ``[uniform, 0.02, 0.3]`` or ``[quniform, 2, 16, 1]``.
    """

    dist: Literal["uniform", "loguniform", "quniform"]
    low: float
    high: float
    q: float | None = Field(None, gt=0)

    @model_validator(mode="before")
    @classmethod
    def _from_list(cls, value: Any) -> Any:
        if isinstance(value, (list, tuple)):
            if not 3 <= len(value) <= 4:
                raise ValueError("expected [distribution, low, high] or [quniform, low, high, q]")
            return dict(zip(("dist", "low", "high", "q"), value))
        return value

    @model_validator(mode="after")
    def _bounds(self) -> "Dimension":
        if not (math.isfinite(self.low) and math.isfinite(self.high) and self.low < self.high):
            raise ValueError(f"bounds must be finite with low < high, got [{self.low}, {self.high}]")
        if self.dist == "loguniform" and self.low <= 0:
            raise ValueError(f"loguniform needs low > 0, got {self.low}")
        if (self.dist == "quniform") != (self.q is not None):
            raise ValueError("quniform takes a step q as 4th entry; the other distributions take none")
        return self


class Stage(Strict):
    """What every stage has: its search space, budget, test inputs and algorithm.

    Each of the `n_test` test inputs holds the mossy-fibre code of one random (q1, q2, v*) for
    `settle_ms` (not scored, the network settles) and then `window_ms` (spikes counted).
    `velocity` names the MF assemblies carrying v*, drawn as a random unit vector; the other
    variables are drawn uniformly in their ranges.

    `batch` suggestions are made together, each from the trials finished before the batch began,
    and evaluated together: in worker processes with `neurocb optimise --jobs N` (N > 1), in this
    process otherwise, with the same results either way. The study (its suggestions) depends on
    `batch`, never on `--jobs`; 1 suggests from every trial before it, as hyperopt does.
    """

    space: dict[str, Dimension] = Field(min_length=1)
    n_trials: int = Field(gt=0)
    batch: int = Field(1, ge=1, le=64)
    n_test: int = Field(20, gt=0)
    settle_ms: int = Field(50, ge=0)
    window_ms: int = Field(250, gt=0)
    algorithm: Literal["atpe", "tpe"] = "atpe"
    velocity: tuple[str, str] | None = ("vx", "vy")


class MFStage(Stage):
    """f1 (docs/model.md §8): MF maximum rate and Gaussian firing pattern; w = [0.5, 0.5]."""

    kind: Literal["optimise-mf"] = "optimise-mf"

    desired_max_hz: float = Field(62.0, gt=0)
    weights: tuple[float, float] = (0.5, 0.5)


class GCStage(Stage):
    """f2 (docs/model.md §8): GC/GgC maximum rates, GC sparsity and uniqueness; w = [0.1, 0.1, 0.2, 0.6].

    A GC is active for an input when its rate exceeds `active_fraction` · `gc_desired_hz`; `phi`
    is Λ_n when no GC is active.
    """

    kind: Literal["optimise-gc"] = "optimise-gc"

    gc_desired_hz: float = Field(86.0, gt=0)
    ggc_desired_hz: float = Field(gt=0)
    active_fraction: float = Field(0.33, gt=0, le=1)
    phi: float = Field(gt=0)
    weights: tuple[float, float, float, float] = (0.1, 0.1, 0.2, 0.6)


class PCStage(Stage):
    """f3 (docs/model.md §8): PC simple- and complex-spike rates and alternating groups; w = [0.2, 0.2, 0.6].

    Each test input is scored twice: with the IO silent (simple spikes, from GC/BC input) and
    with a per-DOF error of random sign and magnitude in `error_magnitude` driving IO (complex
    spikes). A PC assembly is active above `active_threshold_hz` (default: `ss_desired_hz`, the
    paper's "maximum firing frequency of the simple spikes").
    """

    kind: Literal["optimise-pc"] = "optimise-pc"

    ss_desired_hz: float = Field(70.0, gt=0)
    cs_desired_hz: float = Field(160.0, gt=0)
    active_threshold_hz: float | None = Field(None, gt=0)
    error_magnitude: tuple[float, float] = (0.5, 1.0)
    weights: tuple[float, float, float] = (0.2, 0.2, 0.6)

    @property
    def threshold_hz(self) -> float:
        return self.ss_desired_hz if self.active_threshold_hz is None else self.active_threshold_hz


class DCNStage(Stage):
    """f4 (docs/model.md §8): DCN output during `repeats` simulated reaches; w = [0.3, 0.1, 0.1, 0.1, 0.2, 0.2].

    O4² and O4³ start at 1 and lose `decrement` for every reach in which mean e_pred
    (resp. execution time) fell.
    """

    kind: Literal["optimise-dcn"] = "optimise-dcn"

    desired_max_hz: float = Field(40.0, gt=0)
    relative_rate: bool = Field(False, description="O4⁴ in units of desired_max_hz instead of Hz: dimensionless "
                                "like O4¹–O4⁶; in Hz it is ~90 % of f4 and the search trades prediction for DCN rate")
    repeats: int = Field(4, ge=2)
    decrement: float = Field(0.33, gt=0)
    weights: tuple[float, float, float, float, float, float] = (0.3, 0.1, 0.1, 0.1, 0.2, 0.2)


class OptimiseConfig(Strict):
    """Stages of the layer-by-layer optimisation, in order MF, GC, PC, DCN (absent: not configured)."""

    mf: MFStage | None = None
    gc: GCStage | None = None
    pc: PCStage | None = None
    dcn: DCNStage | None = None


class Overlay(Strict):
    """A stage's winners, ``best.yaml`` of `neurocb optimise` (`neurocb.optimise.overlay`), or one
    written by hand: experiment paths → numbers, applied as ``--set path=value`` by ``--overlay``.
    Only `kind` and `set` are needed; the rest is what the optimiser records of the winner."""

    kind: Literal["overlay"] = "overlay"
    values: dict[str, StrictFloat | StrictInt] = Field(alias="set")
    note: str | None = None
    experiment: str | None = None
    layer: Literal["mf", "gc", "pc", "dcn"] | None = None
    loss: float | None = None
    trial: int | None = Field(None, ge=0)
    start_loss: float | None = None
    terms: dict[str, float] = Field(default_factory=dict)
    frozen: list[str] = Field(default_factory=list)


def lookup(values: Any, path: str) -> Any:
    """The value at dotted `path` (list items by index) of a config's `model_dump`; None where
    the path names nothing."""
    node: Any = values
    for part in path.split("."):
        node = node.get(part) if isinstance(node, dict) else (
            node[int(part)] if isinstance(node, list) and part.lstrip("-").isdigit()
            and -len(node) <= int(part) < len(node) else None)
        if node is None:
            return None
    return node


def space_problems(experiment, layer: str) -> list[tuple[tuple[str, ...], str]]:
    """The search-space paths of stage `layer` of `experiment` (an `ExperimentConfig`) that do not
    name a number of it, each as ``(loc, message)`` (`locate_issues` places them): `neurocb
    optimise` refuses them before any trial, `neurocb validate` reports them."""
    stage = getattr(experiment.optimise, layer)
    if stage is None:
        return []
    values = experiment.model_dump(mode="python")
    problems = []
    for path in stage.space:
        node = lookup(values, path)
        if isinstance(node, bool) or not isinstance(node, (int, float)):
            problems.append((("optimise", layer, "space", path), "does not name a number of the experiment"))
    return problems


STAGE_KINDS.update({"optimise-mf": MFStage, "optimise-gc": GCStage, "optimise-pc": PCStage, "optimise-dcn": DCNStage})
