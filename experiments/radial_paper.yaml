# The radial experiment as the paper wires its cerebellum: mossy fibres encode q and the desired
# direction v* (cerebellum_tuned.yaml: instantaneous synapses, MF→DCN fixed), the cerebellum
# learns during the test too, and DM is fed v̂ = 2·v* − v̌ (`control_law: paper`) with the error
# filter that law's linearised loop chooses (docs/cerebellum.md, "The paper's law"). Robot, DM
# and protocols are those of experiments/radial.yaml.
#   neurocb eval radial experiments/radial_paper.yaml
kind: experiment
name: radial_paper
seed: 0
robot: !include ../configs/robot/ur3_reach.yaml
dm: !include ../configs/network/dm.yaml
cerebellum: !include ../configs/network/cerebellum_tuned.yaml
cb:
  dcn_max_hz: 100
  v_max: 1.2
  learn_in_test: true
  smoothing_cycles: 2
  control_law: paper
  error_filter_cycles: null
babble: {n_targets: 100, joint_speed_deg_s: 30, tolerance_deg: 0.5, max_cycles_per_target: 200}
reach: {tolerance_m: 0.003, timeout_s: 10}
radial: {radius_m: 0.07, directions: 8, test_repetitions: 10, train_repetitions: 6}
