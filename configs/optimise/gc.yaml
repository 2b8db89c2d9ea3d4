# Stage 2 (docs/model.md §8): f2, sparse and unique granule-cell codes, shaped by Golgi inhibition.
# H2 = the weights of the MF–GC–GgC loop and the GC reset/recovery parameters; MF is frozen
# at the winners of stage 1.
kind: optimise-gc
space:
  cerebellum.projections.MF_GC.w_init:  [uniform, 1, 12]
  cerebellum.projections.MF_GgC.w_init: [loguniform, 0.1, 5]
  cerebellum.projections.GC_GgC.w_init: [loguniform, 0.05, 3]
  cerebellum.projections.GgC_GC.w_init: [uniform, -15, -0.5]
  cerebellum.populations.GC.c:          [uniform, -65, -50]
  cerebellum.populations.GC.d:          [uniform, 2, 10]
gc_desired_hz: 86          # docs/model.md §10: GC maximum ≈ 86 Hz
# The paper gives no GgC target. Its own GgC parameters (b = 1.15) fire tonically at ≈ 227 Hz
# with no input under NeMo numerics (docs/model.md §2), so no rate below that is reachable here; the
# target asks GgC to stay near its tonic rate rather than be driven far above it.
ggc_desired_hz: 230
active_fraction: 0.33      # active GC: rate > 0.33 · gc_desired_hz
phi: 1500                  # Λ_n when no GC is active: as bad as every one of the 1500 GC active
weights: [0.1, 0.1, 0.2, 0.6]
n_trials: 60
n_test: 20
settle_ms: 50
window_ms: 250
algorithm: atpe
