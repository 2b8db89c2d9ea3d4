# The cortex at its operating point (cerebellum_cortex.yaml) taught by the climbing-fibre rule
# instead of the gated STDP, with an olive that fires rarely and more often with a larger error,
# and MF→DCN learning slowed so that the cortex is the fast learner (docs/cerebellum.md, "The
# climbing-fibre rule"; docs/adaptation.md). Set by hand from seed-0 runs of
# experiments/adapt.yaml, not by the optimiser.
extends: cerebellum_cortex.yaml
name: cerebellum_climbing
projections:
  # Mid-range parallel fibres, so that the rule can move them both ways: the Purkinje cells'
  # graded range spans PF weights of about 0-1.6 (cerebellum_cortex.yaml); at 0.01 (the table's)
  # the cortex starts silent and depression has nothing to take away.
  GC_PC: {w_init: 0.4, w_max: 2.0, plasticity: pf_climbing}
inputs:
  # A tonic bias of 7 (not 8) keeps the PC near 70 Hz with the PF at 0.4.
  PC_bias: {current: 7.0}
  # ≈ 0.7 Hz per IO cell at zero error (one complex spike per 33 ms pulse, p = 0.02 a cycle),
  # up to ≈ 3 Hz (p = 0.1) with a large error; measured 4–5 Hz in the network (a pulse can
  # hold two spikes).
  olive: {graded: {rest: 0.02, gain: 0.1, max: 0.1}}
plasticity:
  # Balance at ltp / (ltd·Σκ) = the resting climbing-fibre signal, 0.02 (Σκ = 10.8 for a 150 ms
  # peak over 16 cycles of 33 ms), so that the weights hold at zero error. The peak is shorter
  # than the loop latency the olive's error lags by (τ = 6 cycles, 198 ms), but the kernel is
  # broad: κ(6T) = 0.96. Seed 0 of experiments/adapt.yaml at the same balance: ltp 0.005 left the
  # prediction error under the perturbation where it started; 0.02 brings it down over the block
  # (1.37 → 1.01 s_ref RMS, PF frozen 1.30 → 1.20); 0.04, or the olive's gain 0.3, spoil the
  # baseline (9.4 and 11.6 mm against 5.8, the lesion 11.2).
  pf_climbing: {rule: climbing, ltp: 0.02, ltd: 0.092, kernel_peak_ms: 150, kernel_cycles: 16}
  # MF→DCN 150× slower than the efference network's (S_a 0.0025, S_b 0.012) so that it learns
  # ≥ 30× slower than the parallel fibres, measured as each projection's mean |Δw| over CB
  # training as a share of its weight range (docs/adaptation.md).
  mossy_nuclear: {S_a: 0.0000167, S_b: 0.00008}
