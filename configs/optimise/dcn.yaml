# Stage 4 (docs/model.md §8): f4, the DCN output during `repeats` simulated reaches of one direction of
# the radial star, learning on (neurocb/optimise/reach_layer.py). MF, GC and PC are frozen at the
# winners of stages 1–3. Each trial: a fresh cerebellum, the cached trained DM, `n_test`
# directions × `repeats` reaches (camera in `ideal` mode for speed), the terms averaged over
# the directions.
# H4 = what shapes the nuclear output: the mossy-fibre drive (DCN need I ≈ 15 to fire), the
# Purkinje inhibition, the olivo-nuclear synapses and their STDP constants, and the DCN
# decoding (Θ_DCN,max and the smoothing of the rates, docs/model.md §7). Ranges bracket the shipped
# starting points (cerebellum_efference.yaml, whose DCN synapses decay over 10 ms: MF→DCN 4
# (w_max 10), PC→DCN −1.3, IO→DCN 0.047 (w_max 1), S_a 0.0006, S_b 0.003; experiments/radial.yaml:
# dcn_max_hz 100, smoothing_cycles 2).
kind: optimise-dcn
space:
  cerebellum.projections.MF_DCN.w_init:         [uniform, 1.5, 8]
  cerebellum.projections.PC_DCN.w_init:         [uniform, -4, -0.2]
  cerebellum.projections.IO_DCN.w_init:         [loguniform, 0.005, 0.5]
  cerebellum.plasticity.olive_nuclear.S_a:      [loguniform, 0.0001, 0.005]
  cerebellum.plasticity.olive_nuclear.S_b:      [loguniform, 0.0005, 0.02]
  cb.dcn_max_hz:                                [uniform, 40, 200]
  cb.smoothing_cycles:                          [uniform, 1, 6]
desired_max_hz: 40         # docs/model.md §10: DCN maximum ≈ 40 Hz
relative_rate: true        # O4⁴ in units of desired_max_hz: in Hz (as the paper writes it, docs/model.md §8) it is ~90 % of f4
repeats: 4                 # docs/model.md §8: the simulated robot repeats one reach 4 times
decrement: 0.33
weights: [0.3, 0.1, 0.1, 0.1, 0.2, 0.2]
# Budget: ≈ 3 s per trial (2 directions × 4 reaches of ≈ 2 s simulated, ideal camera) plus
# ≈ 1 s per ATPE suggestion on a 2-core machine: a few minutes for the stage.
n_trials: 40
batch: 2                   # two suggestions at a time, evaluated in two worker processes (--jobs)
n_test: 4                  # directions of the star per trial (distinct; 4 of the 8)
settle_ms: 0               # every cycle of a reach is scored (the start matters most, docs/model.md §6)
window_ms: 100             # DCN/PC rates are read over ≈ 3 control cycles (3 DCN per assembly)
algorithm: atpe
