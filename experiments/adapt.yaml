# The adaptation experiment (docs/adaptation.md): the radial experiment's babbling, DM and CB
# training, then the star in blocks, baseline, perturbation, washout and re-exposure, with the
# camera's report rotated by an angle that follows the elbow (−40° at one end of its range over
# the star, +40° at the other) in the perturbed blocks, learning on throughout. Beside the intact
# cerebellum: the same network with its parallel fibres, its MF→DCN synapses, or all its
# plasticity frozen at the perturbation's onset, the cerebellum lesioned, and the ideal model
# refitted online.
extends: radial.yaml
name: adapt
task: adapt
cerebellum: !include ../configs/network/cerebellum_climbing.yaml
adapt:
  baseline_passes: 1
  perturbation_passes: 3
  washout_passes: 1
  reexposure_passes: 1
  perturbation: {kind: pose_rotation, degrees: 40}
  ideal_forgetting: 0.99
