# Radial (8-target star) reaching with the UR3 (docs/model.md §10): DM alone vs DM + cerebellum, with the
# controls that say what the cerebellum itself adds (lesioned, ideal model, lesions by cell type).
# The cerebellum is a forward model of the command in flight (mossy fibres: q and v̂) inside a
# classical Smith predictor; experiments/radial_paper.yaml is the paper's layout and law.
kind: experiment
name: radial
seed: 0
robot: !include ../configs/robot/ur3_reach.yaml
dm: !include ../configs/network/dm.yaml
cerebellum: !include ../configs/network/cerebellum_efference.yaml
cb:
  dcn_max_hz: 100
  v_max: 1.2
  # Weights are frozen for the test: learning on during it made every reach noisier (the
  # prediction's own weights moving under it), 6.8 against 5.3 mm (docs/cerebellum.md).
  learn_in_test: false
  smoothing_cycles: 2
  gated: [GC_PC, IO_DCN, MF_DCN]
  # Classical Smith predictor (models/smith.py): v̂ = v* + I + K_p·(v* − v̌), I += k·(v* − v̌). k, K_p
  # and the error filter are what the linearised loop chooses at this latency (6 cycles: the
  # fastest design with a perfect model whose lesioned loop still settles, docs/cerebellum.md;
  # integral_gain and proportional_gain null would recompute them for whatever latency is set).
  # Written out so that a dead-time sweep keeps the design. v* points from the present point the predictor infers (the seen point plus the
  # predicted motion the camera has not shown yet); with the cerebellum lesioned, from the seen one.
  control_law: smith
  integral_gain: 0.16
  proportional_gain: 0.3
  error_filter_cycles: 1
  predict_position: true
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
