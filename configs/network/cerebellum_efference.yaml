# The tuned cerebellum (cerebellum_tuned.yaml) fed the efference copy of the command: the mossy
# fibres encode the joint angles q and the command fed to DM, v̂, in place of the desired
# direction v*. A forward model of the command in flight is what a Smith predictor needs
# (docs/cerebellum.md, "Control laws"); the paper's own forward-model equation lets the cerebellum
# see u(t − τ). v̂ = v* + I stays within about ±1.4 (DM's gain ≈ 0.9, its direction errors ≲ 20°).
extends: cerebellum_tuned.yaml
name: cerebellum_efference
populations:
  MF: {assemblies: !replace {q1: 10, q2: 10, v_hat_x: 10, v_hat_y: 10}}
inputs:
  mossy:
    variables: !replace
      q1: {range: [-170, -135]}
      q2: {range: [-60, 0]}
      v_hat_x: {range: [-1.4, 1.4]}
      v_hat_y: {range: [-1.4, 1.4]}
