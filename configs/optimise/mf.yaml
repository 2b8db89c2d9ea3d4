# Stage 1 of the layer-by-layer optimisation (docs/model.md §8): f1, uniform firing in the mossy fibres.
# H1 = the MF neuron parameters and the amplitude of the Gaussian input current (the paper:
# "the neuron parameters and the amplitude of the input current"). Ranges bracket the
# paper's table values (a 0.2, b 0.17, c −59, d 14).
kind: optimise-mf
space:
  cerebellum.populations.MF.a:   [loguniform, 0.02, 0.5]
  cerebellum.populations.MF.b:   [uniform, 0.1, 0.3]
  cerebellum.populations.MF.c:   [uniform, -70, -45]
  cerebellum.populations.MF.d:   [uniform, 2, 20]
  cerebellum.inputs.mossy.i_max: [loguniform, 4, 60]
desired_max_hz: 62        # docs/model.md §10: the paper's MF reach a maximum of 62 Hz
weights: [0.5, 0.5]
n_trials: 60
n_test: 20
settle_ms: 50
window_ms: 250
algorithm: atpe
