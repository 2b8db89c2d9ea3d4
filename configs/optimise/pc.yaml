# Stage 3 (docs/model.md §8): f3, Purkinje simple spikes (GC → PC, shaped by BC inhibition), complex
# spikes (IO → PC climbing fibres) and alternating +/− groups. MF and GC are frozen.
kind: optimise-pc
space:
  cerebellum.projections.BC_PC.w_init: [uniform, -60, -5]
  cerebellum.projections.GC_BC.w_init: [loguniform, 0.3, 10]
  cerebellum.projections.PC_BC.w_init: [loguniform, 0.3, 10]
  cerebellum.projections.IO_PC.w_init: [uniform, 10, 60]
  cerebellum.inputs.olive.i_max:       [uniform, 2, 20]
ss_desired_hz: 70          # docs/model.md §10: simple spikes ≈ 70 Hz
cs_desired_hz: 160         # docs/model.md §10: complex spikes ≈ 160 Hz
error_magnitude: [0.5, 1.0]  # |e_j| of the IO-driven windows (above the olive threshold Υ = 0.3)
weights: [0.2, 0.2, 0.6]
n_trials: 60
n_test: 12
settle_ms: 50
window_ms: 200
algorithm: atpe
