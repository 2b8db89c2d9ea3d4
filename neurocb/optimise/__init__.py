"""Layer-by-layer hyperparameter optimisation of the cerebellum (docs/model.md §8).

`objectives` holds the terms of f1–f4 as pure functions of recorded spikes, `layers` the
harness that builds and drives a candidate network for one layer (`reach_layer`: the simulated
reaches of the DCN stage), `search` the seeded ATPE/TPE plumbing, `study` the persistent, resumable stage, and `overlay` the ``best.yaml``
files through which a stage's winners reach later stages and commands.
"""

from .layers import draw_tests, evaluate_layer
from .objectives import Objective, f1_mf, f2_gc, f3_pc, f4_dcn
from .overlay import load_experiment, overlay_overrides, read_overlay, write_overlay
from .study import StudyError, StudyResult, optimise_layer

__all__ = ["Objective", "StudyError", "StudyResult", "draw_tests", "evaluate_layer", "f1_mf",
           "f2_gc", "f3_pc", "f4_dcn", "load_experiment", "optimise_layer", "overlay_overrides", "read_overlay",
           "write_overlay"]
