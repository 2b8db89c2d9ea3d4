# A small cerebellar circuit on which neurocb and NEST integrate the same equations: the check
# network of `neurocb export --to pynn` (docs/simulator.md, "The network on NEST").
# The paper's cell types and parameters (docs/model.md §2) without the Purkinje cells, whose
# a = 1.74 is unstable under the Izhikevich (2003) scheme, so `numerics: izhikevich2003` runs it;
# smaller layers, and weights chosen so that every population fires (not the paper's table).
# No noise and no plasticity: both simulators then see the same deterministic network, and its
# spikes can be compared one by one. `plasticity.granule_golgi` is used by the STDP check only
# (`--set projections.GC_GgC.plasticity=granule_golgi`).
kind: network
name: nest_check
seed: 3
numerics: izhikevich2003

populations:
  MF:   {a: 0.2,  b: 0.17, c: -59, d: 14, N: 40, assemblies: {q1: 10, q2: 10, vx: 10, vy: 10}}
  GC:   {a: 0.22, b: 0.25, c: -55, d: 7,  N: 300}
  GgC:  {a: 0.16, b: 1.15, c: -66, d: 16, N: 7}
  BC:   {a: 0.95, b: 0.4,  c: -68, d: 16, N: 20}
  IO:   {a: 0.02, b: 0.25, c: -65, d: 6,  N: 12, assemblies: {"x+": 3, "x-": 3, "y+": 3, "y-": 3}}
  DCN:  {a: 0.45, b: 0.08, c: -56, d: 17, N: 12, assemblies: {"x-": 3, "x+": 3, "y-": 3, "y+": 3}}

projections:
  MF_GC:   {pre: MF,  post: GC,  kind: rnd,  value: 4,   w_init: 5.0, per_pre_assembly: true}
  MF_GgC:  {pre: MF,  post: GgC, kind: rnd,  value: 1,   w_init: 0.6}
  GC_GgC:  {pre: GC,  post: GgC, kind: prob, value: 0.05, w_init: 0.3, w_max: 2.0, delay_ms: 2}
  GgC_GC:  {pre: GgC, post: GC,  kind: prob, value: 0.5, w_init: -0.5, delay_ms: 2}
  GC_BC:   {pre: GC,  post: BC,  kind: prob, value: 0.3, w_init: 0.3, delay_ms: 2}
  MF_DCN:  {pre: MF,  post: DCN, kind: a2a,              w_init: 1.5}
  BC_DCN:  {pre: BC,  post: DCN, kind: prob, value: 0.3, w_init: -0.25, delay_ms: 3}
  IO_DCN:  {pre: IO,  post: DCN, kind: a2a,              w_init: 0.47, delay_ms: 3}

plasticity:
  granule_golgi: {rule: antisymmetric, S_a: 0.01, S_b: 0.01, tau_a_ms: 20, tau_b_ms: 20, apply_every_ms: 33}

inputs:
  mossy:
    kind: gaussian
    target: MF
    i_max: 12.0
    saturate: true
    variables:
      q1: {range: [-170, -135]}
      q2: {range: [-60, 0]}
      vx: {range: [-1, 1]}
      vy: {range: [-1, 1]}
    schedule: {kind: random, hold_ms: 100}
  olive:
    kind: error
    target: IO
    dofs: [{positive: "x+", negative: "x-"}, {positive: "y+", negative: "y-"}]
    threshold: 0.3
    i_max: 8.0
    schedule: {kind: random, hold_ms: 250}
  nuclei:
    kind: tonic
    target: DCN
    current: 11.0

monitor:
  rate_window_ms: 10
