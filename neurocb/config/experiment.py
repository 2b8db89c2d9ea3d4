"""A complete experiment: the robot, the networks, and the protocols that use them (SPEC §1, §10).

An experiment file composes building blocks with `!include` (`configs/robot/*.yaml`,
`configs/network/*.yaml`, `configs/optimise/*.yaml`) and adds what is specific to it. Its
`seed` is the root of every random stream of every stage.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from .optimise import OptimiseConfig
from .robot import RobotConfig
from .schema import NetworkConfig, Strict


class ExperimentConfig(Strict):
    """An experiment: `neurocb babble|train|optimise|eval EXPERIMENT` all read one of these."""

    kind: Literal["experiment"] = "experiment"
    name: str = Field(pattern=r"^[A-Za-z0-9._-]+$")
    seed: int = Field(0, ge=0)
    robot: RobotConfig
    cerebellum: NetworkConfig
    optimise: OptimiseConfig = Field(default_factory=OptimiseConfig)

    def reference_issues(self):
        """Cross-reference problems of the embedded networks, located under their section."""
        for loc, message in self.cerebellum.reference_issues():
            yield ("cerebellum", *loc), message
