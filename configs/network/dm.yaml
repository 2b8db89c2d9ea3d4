# The differential-mapping SNN (DM) of docs/model.md §6: input assemblies for the joint angles q and the
# unit Cartesian direction v, output assemblies for the joint velocities q̇, all-to-all plastic
# excitatory and inhibitory synapses input → output (symmetric STDP), lateral inhibition in the
# output layer. Neurons are Izhikevich fast-spiking cells (a = 0.1, d = 2: near-linear f–I curve,
# ~250 Hz at I = 20), so a 33 ms window carries several spikes per neuron; the paper gives no DM
# parameters.
#
# Learning (docs/dm.md): contrastive STDP, a delta rule made of two NeMo-style apply_stdp calls per
# babbling sample. Taught window: the teacher bump plus a uniform negative surround on the output
# layer, so only the taught q̇'s neurons fire; applied with reward +1. Free window: teacher off,
# the network's own answer; applied with reward −1. Net Δw ∝ r_in·(r_taught − r_free): excitation
# grows (inhibition is relieved) where the network fires too little, and the reverse where it fires
# too much. Values below from a hyperopt TPE search on 100-target babbling (docs/dm.md).
kind: dm
reference_speed_m_s: 0.05
window_ms: null
sigma_spacings: 1.6          # input tuning width, in centre spacings
teacher_sigma_spacings: 0.85 # teacher (output) tuning width: a narrower bump than the inputs'
decode_threshold: 0.2        # central-neuron decoding: rates − 0.2·peak, clipped, then centre of mass
training:
  contrastive: true          # taught window applied with +reward, free window with −reward
  teacher_surround: 11.0     # taught windows: −11 on every output neuron, so only the teacher's bump fires
  qdot_percentile: 2.3       # q̇ code spans the data's 2.3–97.7 % range (+ qdot_margin)
network:
  kind: network
  name: dm
  seed: 0
  numerics: nemo
  populations:
    q:    {a: 0.1, b: 0.2, c: -65, d: 2, N: 50, assemblies: {q1: 25, q2: 25}}
    v:    {a: 0.1, b: 0.2, c: -65, d: 2, N: 50, assemblies: {vx: 25, vy: 25}}
    qdot: {a: 0.1, b: 0.2, c: -65, d: 2, N: 80, assemblies: {qd1: 40, qd2: 40}}
  projections:
    q_qdot_exc:   {pre: q, post: qdot, kind: a2a, w_init: 0.05, w_max: 30.0, plasticity: associate}
    v_qdot_exc:   {pre: v, post: qdot, kind: a2a, w_init: 0.05, w_max: 30.0, plasticity: associate}
    q_qdot_inh:   {pre: q, post: qdot, kind: a2a, w_init: -1.0, w_max: -7.5, plasticity: relieve}
    v_qdot_inh:   {pre: v, post: qdot, kind: a2a, w_init: -1.0, w_max: -7.5, plasticity: relieve}
    lateral:      {pre: qdot, post: qdot, kind: a2a, w_init: -5.0, lateral_sigma_neurons: 5.0}
  plasticity:
    associate: {rule: symmetric, S: 0.02, tau1_ms: 30, tau2_ms: 10}
    relieve:   {rule: symmetric, S: 0.02, tau1_ms: 30, tau2_ms: 10}
  inputs:
    joint_angles:
      kind: gaussian
      target: q
      i_max: 16.5
      variables: {q1: {range: [-3.0, -2.3]}, q2: {range: [-1.1, 0.0]}}
    velocity:
      kind: gaussian
      target: v
      i_max: 16.5
      variables: {vx: {range: [-1.0, 1.0]}, vy: {range: [-1.0, 1.0]}}
    teacher:
      kind: gaussian
      target: qdot
      i_max: 40.0
      variables: {qd1: {range: [-0.5, 0.5]}, qd2: {range: [-0.5, 0.5]}}
  monitor: {rate_window_ms: 33}
