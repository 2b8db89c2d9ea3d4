"""Figures of what the cerebellum did: rasters, rates, trajectories (docs/model.md §10).

Every function here is pure: arrays in, a :class:`matplotlib.figure.Figure` out. Nothing reads
or writes files, and nothing touches ``pyplot`` or selects a backend: figures are built from
:class:`~matplotlib.figure.Figure` directly, so they are not registered with pyplot's global
state (no memory held between calls) and ``fig.savefig`` works headless with any backend.
:mod:`neurocb.analysis.report` reads run directories and writes the PNGs.

One module per job: ``style`` (colours, line styles, the figure factory), ``activity``
(rasters, population rates, phase portraits), ``rates`` (our rates beside the paper's),
``reaching`` (radial star, trajectory, predictions), ``curves`` (series, sweeps), ``deformable``
(the centroid's distance to each target, its paths over the camera image).

Units: time in s, rates in Hz, positions given in m and drawn in cm, membrane values in mV.
"""

from ..reference import PAPER_RATES
from .activity import moving_average, phase_portrait, population_rates, raster, rasters_compared
from .curves import learning_curves, optimiser_progress, series, sweep
from .deformable import centroid_distances, centroid_paths
from .rates import RateRow, rate_table_vs_paper, rates_over_training, rates_vs_paper
from .reaching import direction_colour, distance_to_target, predictions, radial_star, radial_stars, trajectory
from .style import CONDITION_NAMES, POP_COLOURS, REACH_COLOURS, pop_colour

__all__ = [
    "CONDITION_NAMES",
    "PAPER_RATES",
    "POP_COLOURS",
    "REACH_COLOURS",
    "RateRow",
    "centroid_distances",
    "centroid_paths",
    "direction_colour",
    "distance_to_target",
    "learning_curves",
    "moving_average",
    "optimiser_progress",
    "phase_portrait",
    "pop_colour",
    "population_rates",
    "predictions",
    "radial_star",
    "radial_stars",
    "raster",
    "rasters_compared",
    "rate_table_vs_paper",
    "rates_over_training",
    "rates_vs_paper",
    "series",
    "sweep",
    "trajectory",
]
