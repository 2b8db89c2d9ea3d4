# The cellular-level cerebellar network of docs/model.md §2–§3 (the paper's "CB Network Parameters").
# Neuron parameters a, b, c, d and sizes N; projections with the table's type, V, w_init, w_max.
# Weights are instantaneous current kicks (≈ mV) delivered 1 ms after the presynaptic spike.
# The STDP constants and input amplitudes are not given by the paper (docs/model.md §4): the values
# here are starting points, to be tuned by `neurocb optimise`.
kind: network
name: cerebellum
seed: 0
numerics: nemo

populations:
  MF:   {a: 0.2,  b: 0.17, c: -59, d: 14, N: 40,
         assemblies: {q1: 10, q2: 10, vx: 10, vy: 10}}
  GC:   {a: 0.22, b: 0.25, c: -55, d: 7,  N: 1500}
  GgC:  {a: 0.16, b: 1.15, c: -66, d: 16, N: 7}
  # The table's Purkinje cells rise as a staircase, not a graded curve: silent up to I ≈ −51.7,
  # 25–91 Hz over the next 0.7 mV/ms, then steps locked to 1000/k Hz by the 1 ms step (167, 200,
  # 250, 333 Hz); docs/cerebellum.md, "The Purkinje cells' f–I curve".
  PC:   {a: 1.74, b: 1.24, c: -59, d: 6,  N: 12,
         assemblies: {"x+": 3, "x-": 3, "y+": 3, "y-": 3}}
  BC:   {a: 0.95, b: 0.4,  c: -68, d: 16, N: 70}
  IO:   {a: 0.02, b: 0.25, c: -65, d: 6,  N: 12,
         assemblies: {"x+": 3, "x-": 3, "y+": 3, "y-": 3}}
  # DCN assemblies are listed in crossed order so that the one-to-one PC→DCN projection sends
  # PC x+ (taught by IO x+) to DCN x−: the sign chain of docs/cerebellum.md.
  DCN:  {a: 0.45, b: 0.08, c: -56, d: 17, N: 12,
         assemblies: {"x-": 3, "x+": 3, "y-": 3, "y+": 3}}

projections:
  MF_GC:   {pre: MF,  post: GC,  kind: rnd,  value: 4,    w_init: 3.6, per_pre_assembly: true}
  MF_GgC:  {pre: MF,  post: GgC, kind: rnd,  value: 1,    w_init: 0.6}
  MF_DCN:  {pre: MF,  post: DCN, kind: a2a,  value: 1.0,  w_init: 9.0}
  GC_GgC:  {pre: GC,  post: GgC, kind: prob, value: 0.01, w_init: 0.3}
  GgC_GC:  {pre: GgC, post: GC,  kind: prob, value: 0.5,  w_init: -9.8,  w_max: -15.0, plasticity: golgi}
  GC_PC:   {pre: GC,  post: PC,  kind: prob, value: 0.8,  w_init: 0.01,  w_max: 24.0,  plasticity: parallel_fibre}
  IO_PC:   {pre: IO,  post: PC,  kind: o2o,               w_init: 43.0}
  IO_DCN:  {pre: IO,  post: DCN, kind: a2a,  value: 1.0,  w_init: 0.47,  w_max: 10.0,  plasticity: olive_nuclear}
  PC_DCN:  {pre: PC,  post: DCN, kind: o2o,               w_init: -13.0}
  PC_BC:   {pre: PC,  post: BC,  kind: prob, value: 0.4,  w_init: 2.4}
  GC_BC:   {pre: GC,  post: BC,  kind: prob, value: 0.3,  w_init: 3.2}
  BC_PC:   {pre: BC,  post: PC,  kind: prob, value: 0.5,  w_init: -45.4}

plasticity:
  parallel_fibre: {rule: antisymmetric, S_a: 0.02, S_b: 0.01, tau_a_ms: 20, tau_b_ms: 20, apply_every_ms: 33}
  golgi:          {rule: antisymmetric, S_a: 0.01, S_b: 0.01, tau_a_ms: 20, tau_b_ms: 20, apply_every_ms: 33}
  olive_nuclear:  {rule: antisymmetric, S_a: 0.005, S_b: 0.005, tau_a_ms: 20, tau_b_ms: 20, apply_every_ms: 33}

inputs:
  # Mossy fibres: q1, q2 (joint angles, degrees, the reaching task's ranges) and the desired
  # Cartesian velocity (unit vector components), each held for 200 ms then redrawn. The codes
  # saturate at their ends: the SOA's centres stop short of the data's extremes, and v*x = ±1
  # would otherwise both drive no mossy fibre.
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
    schedule: {kind: random, hold_ms: 200}
  # Inferior olive: a signed per-DOF error, redrawn every 500 ms; IO±j receives i_max while
  # ±e_j exceeds the threshold Υ (docs/model.md §7).
  olive:
    kind: error
    target: IO
    dofs: [{positive: "x+", negative: "x-"}, {positive: "y+", negative: "y-"}]
    threshold: 0.3
    i_max: 8.0
    range: [-1, 1]
    schedule: {kind: random, hold_ms: 500}

monitor:
  rate_window_ms: 10
