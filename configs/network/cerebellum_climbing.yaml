# The cortex at its operating point (cerebellum_cortex.yaml) taught by the climbing-fibre rule
# instead of the gated STDP (docs/cerebellum.md, "The climbing-fibre rule"). Not shipped: with
# the olive still at ≈ 27 Hz (about one spike a cycle) depression dominates, the parallel-fibre
# weights sink to a mean of 0.015 (max 0.36), and the intact network is no better than with its
# parallel fibres frozen (experiments/radial_cortex.yaml, seed 0: 5.6 against 5.3 mm).
extends: cerebellum_cortex.yaml
name: cerebellum_climbing
projections:
  # the Purkinje cells' graded range spans PF weights of about 0-1.6 (cerebellum_cortex.yaml)
  GC_PC: {w_max: 2.0, plasticity: pf_climbing}
plasticity:
  # balance at ltp / (ltd·Σκ) ≈ 0.37 climbing-fibre spikes a cycle (Σκ = 10.8 for a 150 ms peak
  # over 16 cycles of 33 ms). The peak is shorter than the loop latency the olive's error lags by
  # (τ = 6 cycles, 198 ms), but the kernel is broad: κ(6T) = 0.96.
  pf_climbing: {rule: climbing, ltp: 0.004, ltd: 0.001, kernel_peak_ms: 150, kernel_cycles: 16}
