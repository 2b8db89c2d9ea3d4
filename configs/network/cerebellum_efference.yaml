# The tuned cerebellum (cerebellum_tuned.yaml) as a forward model of the command in flight
# (docs/cerebellum.md, "A cerebellum that models the command"):
#  - mossy fibres encode the joint angles q and the command fed to DM, v̂, in place of the
#    desired direction v* (the paper's own forward-model equation lets the cerebellum see the
#    command; a Smith predictor needs it). The v̂ code spans ±2.5: the 1st–99th percentile of
#    the commands the shipped law sends during CB training (±2.1–2.6; ±1.4 left 31 % of them at
#    the code's saturated ends, docs/cerebellum.md).
#  - the deep nuclei integrate their inputs: MF→DCN, PC→DCN and IO→DCN currents decay over
#    10 ms (tau_syn_ms; the paper's table has instantaneous kicks), so a DCN's rate follows its
#    summed drive instead of each mossy kick, and the Purkinje cells steer it. Weights are the
#    tuned ones divided by ≈ 10, the charge a 10 ms current carries per unit of peak (basal DCN
#    rate ≈ 100 Hz, as before).
#  - MF→DCN is plastic and taught like IO→DCN, cell by cell by the DCN's olivary partner: the
#    direct path learns the part of the prediction that follows the command linearly, the
#    Purkinje cells (PF plasticity) what depends on the state.
extends: cerebellum_tuned.yaml
name: cerebellum_efference
populations:
  MF: {assemblies: !replace {q1: 10, q2: 10, v_hat_x: 10, v_hat_y: 10}}
inputs:
  mossy:
    variables: !replace
      q1: {range: [-170, -135]}
      q2: {range: [-60, 0]}
      v_hat_x: {range: [-2.5, 2.5]}
      v_hat_y: {range: [-2.5, 2.5]}
projections:
  MF_DCN: {w_init: 4.0, w_max: 10.0, tau_syn_ms: 10, plasticity: mossy_nuclear}
  PC_DCN: {w_init: -1.3, tau_syn_ms: 10}
  IO_DCN: {w_init: 0.047, w_max: 1.0, tau_syn_ms: 10}
plasticity:
  mossy_nuclear: {rule: antisymmetric, S_a: 0.0025, S_b: 0.012, tau_a_ms: 20, tau_b_ms: 20}
  olive_nuclear: {S_a: 0.0006, S_b: 0.003}
