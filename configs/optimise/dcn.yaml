# Stage 4 (SPEC §8): f4, DCN output during 4 simulated repetitions of one reach. Needs the
# cerebellum reach loop (issue 5): `neurocb optimise --layer dcn` says so and stops.
kind: optimise-dcn
space:
  cerebellum.projections.MF_DCN.w_init: [uniform, 1, 15]
  cerebellum.projections.PC_DCN.w_init: [uniform, -30, -1]
  cerebellum.projections.IO_DCN.w_init: [loguniform, 0.05, 5]
desired_max_hz: 40         # SPEC §10: DCN maximum ≈ 40 Hz
repeats: 4
decrement: 0.33
weights: [0.3, 0.1, 0.1, 0.1, 0.2, 0.2]
n_trials: 40
n_test: 4
algorithm: atpe
