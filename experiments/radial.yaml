# Radial (8-target star) reaching with the UR3 (SPEC §10): DM alone vs DM + cerebellum.
kind: experiment
name: radial
seed: 0
robot: !include ../configs/robot/ur3_reach.yaml
dm: !include ../configs/network/dm.yaml
cerebellum: !include ../configs/network/cerebellum_tuned.yaml
cb:
  dcn_max_hz: 100
  v_max: 1.2
  learn_in_test: true
  smoothing_cycles: 2
  # The filtered Smith predictor (models/smith.py): the error enters v̌ through a first-order
  # filter over 10 cycles, near where the linearised loop (latency 5 cycles) settles fastest over
  # DM's range of gains; unfiltered it is marginally stable and DM + CB zig-zags (docs/cerebellum.md).
  error_filter_cycles: 10
babble:
  n_targets: 100
  joint_speed_deg_s: 30
  tolerance_deg: 0.5
  max_cycles_per_target: 200
reach:
  tolerance_m: 0.003
  timeout_s: 10
radial:
  radius_m: 0.07
  directions: 8
  test_repetitions: 10
  train_repetitions: 6
optimise:
  mf: !include ../configs/optimise/mf.yaml
  gc: !include ../configs/optimise/gc.yaml
  pc: !include ../configs/optimise/pc.yaml
  dcn: !include ../configs/optimise/dcn.yaml
