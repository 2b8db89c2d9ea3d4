# The deformable-object experiment (docs/model.md §10): the hanging cord's centroid, seen by the
# camera, servoed to 10 targets drawn from its own reachable set, one after another; DM alone vs
# DM + cerebellum, with the radial test's controls (the cerebellum lesioned, an ideal model).
# Networks and cerebellum are the radial experiment's (experiments/radial.yaml); the control law is
# its previous design (integral alone, v* from the seen centroid), which did better here than the
# radial one (docs/cerebellum.md, "Control laws").
kind: experiment
name: deformable
task: deformable
seed: 0
robot: !include ../configs/robot/ur3_deformable.yaml
dm: !include ../configs/network/dm.yaml
cerebellum: !include ../configs/network/cerebellum_efference.yaml
cb:
  dcn_max_hz: 100
  v_max: 1.2
  learn_in_test: false
  smoothing_cycles: 2
  gated: [GC_PC, IO_DCN, MF_DCN]
  control_law: smith
  integral_gain: 0.11
  error_filter_cycles: 1
babble:
  # The paper's 300 targets: small joint moves shift the centroid a lot, DM needs more data.
  n_targets: 300
  # Slowly enough that the hanging cord follows the arm: at 30 deg/s its centroid lags by up to
  # 4 mm and swings after every stop, so the camera's velocity is not the arm's doing and DM
  # learns a map 55-71 deg off (seeds 0-2, MuJoCo 4.2), against 29-31 deg at 10 deg/s, where the
  # loop no longer runs away (docs/dm.md, "The deformable object's map").
  joint_speed_deg_s: 10
  tolerance_deg: 0.5
  max_cycles_per_target: 200
reach:
  # success: the centroid the camera sees within 4 mm of the target before the timeout
  tolerance_m: 0.004
  timeout_s: 10
deformable:
  targets: 10
  # Not the paper's 5 cm: over these joint ranges the cord's centroid reaches a narrow curved
  # strip about 15 cm long, which holds 10 targets ≈ 18 mm apart at best (never 37 mm; 4 fit at
  # 5 cm; measured from the babbling, docs/model.md §10); with 0.05 the draw fails and says so.
  min_spacing_m: 0.015
  margin_m: 0.005
  train_passes: 3
optimise:
  mf: !include ../configs/optimise/mf.yaml
  gc: !include ../configs/optimise/gc.yaml
  pc: !include ../configs/optimise/pc.yaml
  dcn: !include ../configs/optimise/dcn.yaml
