# The differential-mapping SNN (DM) of SPEC §6: input assemblies for the joint angles q and the
# unit Cartesian direction v, output assemblies for the joint velocities q̇, all-to-all plastic
# excitatory and inhibitory synapses input → output (symmetric STDP), lateral inhibition in the
# output layer. Neurons are Izhikevich regular-spiking cells (the paper gives no DM parameters).
#
# Learning (docs/dm.md): the excitatory rule's Mexican hat has a positive integral (τ1 > √2·τ2),
# so co-activity of an input and an output neuron strengthens their excitation; the inhibitory
# rule's has a negative integral (τ1 < √2·τ2), so co-activity *relieves* their inhibition, which
# starts uniform. Together: each input excites the outputs it was paired with and inhibits the rest.
kind: dm
reference_speed_m_s: 0.05
window_ms: null
network:
  kind: network
  name: dm
  seed: 0
  numerics: nemo
  populations:
    q:    {a: 0.02, b: 0.2, c: -65, d: 8, N: 50, assemblies: {q1: 25, q2: 25}}
    v:    {a: 0.02, b: 0.2, c: -65, d: 8, N: 50, assemblies: {vx: 25, vy: 25}}
    qdot: {a: 0.02, b: 0.2, c: -65, d: 8, N: 80, assemblies: {qd1: 40, qd2: 40}}
  projections:
    q_qdot_exc:   {pre: q, post: qdot, kind: a2a, w_init: 0.05, w_max: 6.0,  plasticity: associate}
    v_qdot_exc:   {pre: v, post: qdot, kind: a2a, w_init: 0.05, w_max: 6.0,  plasticity: associate}
    q_qdot_inh:   {pre: q, post: qdot, kind: a2a, w_init: -1.0, w_max: -1.0, plasticity: relieve}
    v_qdot_inh:   {pre: v, post: qdot, kind: a2a, w_init: -1.0, w_max: -1.0, plasticity: relieve}
    lateral:      {pre: qdot, post: qdot, kind: a2a, w_init: -3.0, lateral_sigma_neurons: 3.0}
  plasticity:
    associate: {rule: symmetric, S: 0.004, tau1_ms: 30, tau2_ms: 10}
    relieve:   {rule: symmetric, S: 0.004, tau1_ms: 30, tau2_ms: 10}
  inputs:
    joint_angles:
      kind: gaussian
      target: q
      i_max: 14.0
      variables: {q1: {range: [-3.0, -2.3]}, q2: {range: [-1.1, 0.0]}}
    velocity:
      kind: gaussian
      target: v
      i_max: 14.0
      variables: {vx: {range: [-1.0, 1.0]}, vy: {range: [-1.0, 1.0]}}
    teacher:
      kind: gaussian
      target: qdot
      i_max: 14.0
      variables: {qd1: {range: [-0.5, 0.5]}, qd2: {range: [-0.5, 0.5]}}
  monitor: {rate_window_ms: 33}
