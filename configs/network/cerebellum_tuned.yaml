# The cerebellar network of cerebellum.yaml with the changes it needs to work under our
# numerics (docs/cerebellum.md): hand-set starting points that `neurocb optimise` tunes further.
#  - mossy.i_max 10: the MF's busiest neuron at ≈ 67 Hz (paper: 62 Hz).
#  - GgC→GC −0.5 (table −9.8): the Golgi cells fire tonically (≈ 227 Hz, docs/model.md §2); at −9.8 mV
#    × ~3.5 GgC per GC they silence every granule cell. At −0.5, ≈ 5 GC are active per input
#    (paper: 6 ± 3).
#  - GC→BC 0.3 (table 3.2): with ~450 GC per BC, 3.2 drives the PC into the quadratic runaway
#    of the Izhikevich model.
#  - MF→DCN 25 (table 9): DCN need I ≈ 12 to fire; at 9 they stay silent, at 25 their
#    basal rate is ≈ 100 Hz, room for the PC to modulate both ways (paper: max 40 Hz).
#  - STDP: potentiation-dominated rules (S_b·τ_b > S_a·τ_a), applied per cell only in cycles its
#    climbing fibre fired (models/cerebellum.py), as the sign chain of docs/cerebellum.md needs.
extends: cerebellum.yaml
name: cerebellum_tuned
inputs:
  mossy:
    i_max: 10.0
  olive:
    threshold: 0.1
    i_max: 20.0
projections:
  GgC_GC: {w_init: -0.5}
  GC_BC:  {w_init: 0.3}
  MF_DCN: {w_init: 25.0}
plasticity:
  parallel_fibre: {S_a: 0.2, S_b: 1.0, tau_a_ms: 20, tau_b_ms: 20}
  olive_nuclear:  {S_a: 0.004, S_b: 0.02, tau_a_ms: 20, tau_b_ms: 20}
