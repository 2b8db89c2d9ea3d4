"""A complete experiment: the robot, the networks, and the protocols that use them (docs/model.md §1, §10).

An experiment file composes building blocks with `!include` (`configs/robot/*.yaml`,
`configs/network/*.yaml`, `configs/optimise/*.yaml`) and adds what is specific to it. Its
`seed` is the root of every random stream of every stage.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from .cerebellum import CBConfig
from .dm import DMConfig
from .optimise import OptimiseConfig
from .robot import RobotConfig
from .schema import NetworkConfig, RunName, Strict


class BabbleProtocol(Strict):
    """Motor babbling (docs/model.md §6): random joint targets reached by straight joint-space moves."""

    n_targets: int = Field(100, gt=0, description="100 for the reaching task, 300 for the deformable one")
    joint_speed_deg_s: float = Field(30.0, gt=0)
    tolerance_deg: float = Field(0.5, gt=0)
    max_cycles_per_target: int = Field(200, gt=0)


class ReachProtocol(Strict):
    """One reach: servo the tracked point to a target until `tolerance_m` or `timeout_s`."""

    tolerance_m: float = Field(0.003, gt=0)
    timeout_s: float = Field(10.0, gt=0)


class Controls(Strict):
    """Which controls a task's test runs beside DM alone and DM + CB (protocols.conditions)."""

    lesion_control: bool = Field(True, description="also test DM + CB with the cerebellum lesioned (ṽ ≡ 0, "
                                 "models.cerebellum.LesionedCerebellum): the Smith predictor's error path alone")
    ideal_control: bool = Field(True, description="also test the same Smith predictor with an ideal forward "
                                "model (models.ideal: least squares or a nearest-neighbour lookup, whichever "
                                "predicts held-out training reaches better, on the same inputs and training "
                                "data), the reference for share_of_ideal")
    cell_lesions: list[Literal["golgi", "basket", "pf_plasticity", "io_dcn_plasticity", "mf_dcn_plasticity"]] = Field(
        default_factory=list, description="lesions by cell type (models.lesions), each trained and tested "
                                          "like the intact cerebellum")


class RadialProtocol(Controls):
    """The radial (8-target star) experiment of docs/model.md §10 (Fortier 2002)."""

    radius_m: float = Field(0.07, gt=0)
    directions: int = Field(8, gt=0)
    test_repetitions: int = Field(10, gt=0, description="reaches per direction in each test")
    train_repetitions: int = Field(6, gt=0, description="CB training reaches per direction, direction by direction")


class DeformableProtocol(Controls):
    """The deformable-object experiment of docs/model.md §10: the cord's centroid servoed to
    `targets` points of its reachable set, visited one after another."""

    targets: int = Field(10, gt=1, description="test targets per seed, visited one after another")
    min_spacing_m: float = Field(0.05, gt=0, description="each target at least this far from every other "
                                 "(the paper's 5 cm; the generator fails, naming the largest spacing the "
                                 "reachable set allows, rather than shrink it)")
    margin_m: float = Field(0.005, gt=0, description="a target is a centroid seen in babbling with other "
                            "seen centroids within this distance in each of 8 directions around it (inside "
                            "the reachable set, not on its edge; protocols.deformable.reachable_points)")
    train_passes: int = Field(3, gt=0, description="CB training: this many sets of `targets` targets (drawn "
                              "like the test's, each its own), each visited one after another")


class Perturbation(Strict):
    """What the adaptation experiment changes at the perturbation's onset (`robot.perturbation`):
    the motion the camera reports rotated, by `degrees` everywhere (`rotation`, the prism
    experiment) or by an angle that runs from −`degrees` to +`degrees` over the elbow's range on
    the star (`pose_rotation`), or nothing (`none`: the control in which nothing should
    change)."""

    kind: Literal["none", "rotation", "pose_rotation"] = "pose_rotation"
    degrees: float = Field(40.0, ge=-90, le=90, description="the rotation (counter-clockwise positive), or "
                           "its value at the elbow range's upper end for pose_rotation")


class AdaptProtocol(Controls):
    """The adaptation experiment (docs/adaptation.md): after the usual babbling, DM and CB
    training, the radial star in blocks, each `passes` passes of the star's directions (each pass
    every direction once, in an order drawn per pass and shared by every condition): baseline,
    perturbation (the `perturbation` on), washout (off), re-exposure (on again). The cerebellum
    learns throughout; its conditions freeze parts of it at the perturbation's onset."""

    baseline_passes: int = Field(1, gt=0)
    perturbation_passes: int = Field(3, ge=2, description="the recovery is judged on the block's second pass")
    washout_passes: int = Field(1, gt=0)
    reexposure_passes: int = Field(1, gt=0)
    perturbation: Perturbation = Field(default_factory=Perturbation)
    ideal_forgetting: float = Field(0.99, gt=0, le=1, description="the ideal adaptive model's forgetting "
                                    "factor per cycle (recursive least squares; 1: it never forgets)")

    @property
    def blocks(self) -> list[tuple[str, int, bool]]:
        """(name, passes, perturbed) of each block, in order."""
        return [("baseline", self.baseline_passes, False), ("perturbation", self.perturbation_passes, True),
                ("washout", self.washout_passes, False), ("reexposure", self.reexposure_passes, True)]


class ExperimentConfig(Strict):
    """An experiment: `neurocb babble|train|optimise|eval EXPERIMENT` all read one of these."""

    kind: Literal["experiment"] = "experiment"
    name: RunName
    seed: int = Field(0, ge=0)
    robot: RobotConfig
    dm: DMConfig
    cerebellum: NetworkConfig
    cb: CBConfig = Field(default_factory=CBConfig)
    babble: BabbleProtocol = Field(default_factory=BabbleProtocol)
    reach: ReachProtocol = Field(default_factory=ReachProtocol)
    task: Literal["radial", "deformable", "adapt"] = Field(
        "radial", description="which task CB trains on and `neurocb eval` tests: the radial star, the deformable "
        "object, or adaptation to a perturbation of the radial star (trained like radial)")
    radial: RadialProtocol = Field(default_factory=RadialProtocol)
    deformable: DeformableProtocol = Field(default_factory=DeformableProtocol)
    adapt: AdaptProtocol = Field(default_factory=AdaptProtocol)
    optimise: OptimiseConfig = Field(default_factory=OptimiseConfig)

    def reference_issues(self):
        """Cross-reference problems of the embedded robot and networks, located under their section."""
        for loc, message in self.robot.reference_issues():
            yield ("robot", *loc), message
        for loc, message in self.cerebellum.reference_issues():
            yield ("cerebellum", *loc), message
        for loc, message in self.dm.reference_issues():
            yield ("dm", *loc), message
        for i, name in enumerate(self.cb.gated):
            if name not in self.cerebellum.projections:
                yield ("cb", "gated", i), f"unknown projection '{name}' of the cerebellum"
            elif self.cerebellum.projections[name].plasticity is None:
                yield ("cb", "gated", i), f"projection '{name}' of the cerebellum is not plastic: nothing to gate"
        for section in ("radial", "deformable", "adapt"):
            lesions = getattr(self, section).cell_lesions
            if len(set(lesions)) != len(lesions):
                yield (section, "cell_lesions"), "a lesion is listed twice"

    @property
    def test(self) -> Controls:
        """The section of the task `neurocb eval` tests (its conditions)."""
        return getattr(self, self.task)

    @property
    def n_targets(self) -> int:
        """How many targets the task reaches for: the star's directions, or the deformable ones."""
        return self.radial.directions if self.star else self.deformable.targets

    @property
    def star(self) -> bool:
        """Whether the task's reaches are the radial star's (radial, and adapt, which trains and
        reaches like it): the star's targets, centre start and training plan."""
        return self.task in ("radial", "adapt")
