# The efference-copy cerebellum (cerebellum_efference.yaml) with its cortex moved to an operating
# point where it can matter (docs/cerebellum.md, "What the cortex can carry": in the shipped network
# the granule cells are nearly silent, the Purkinje cells' rate is set by the basket volleys and the
# olive, not by their input, and the Purkinje cells hardly move the nuclei).
#
# Measured with neurocb.analysis.layer_checks on this network untrained, with the seed-0 radial
# run's seed, mossy coding (SOA centres) and first 8 training reaches (454 cycles; the olive on the
# network's own error, τ = 6 cycles). Efference (shipped) network → this config:
#   gc_active_fraction     0.0047 → 0.089   (target 0.05–0.20)
#   pc_gain_hz_per_mv_ms   −13.0  → 11.6    (target ≥ 5); residual 23.8 → 1.1 Hz (target < 3)
#   pc_rate_monotonic      false  → true
#   dcn_modulation_by_pc   0.10   → 0.66    (target ≥ 0.5)
#   io_rate_hz             29.7   → 30.7
#   mean rates, olive silent (Hz): MF 11.7 → 37.0, GC 0.15 → 3.2, BC 166.7 (tonic) → 62,
#   PC 69 → 68, DCN 127 → 71.
# Plasticity rules are the efference config's, unchanged (what they would need next: docs and the
# report that came with this file).
extends: cerebellum_efference.yaml
name: cerebellum_cortex

populations:
  # Purkinje cells: Izhikevich fast-spiking parameters, a smooth class-1 f–I curve (the table's
  # a 1.74, b 1.24 is a tonic oscillator whose rate is nearly binary in its input). With the bias
  # below, the PC rate under a current injected into all of them goes 34 → 105 Hz for −3 … +3 mV/ms,
  # monotonic, 11.6 Hz per mV/ms, 1.1 Hz RMS off the line; under a uniform parallel-fibre weight
  # w it rises monotonically too: 68, 72, 76, 85, 107, 146 Hz at w 0, .1, .2, .4, .8, 1.6 (shipped:
  # 69, 70, 70, 74, 72, 71 Hz).
  PC: {a: 0.1, b: 0.2, c: -65, d: 2}
  # Basket cells: the same fast-spiking parameters, so that they rest without input and fire only
  # when the parallel fibres drive them: feed-forward inhibition. The table's a 0.95, b 0.4 has no
  # resting state (b > 0.27): they fired tonically at 166.7 Hz whatever the input, per-cycle
  # correlation with the GC count 0.12. Now ≈ 62 Hz, correlation with the GC count 0.92, and the PC
  # rate follows the GC count through them (r = −0.34 per cycle, untrained).
  BC: {a: 0.1, b: 0.2, c: -65, d: 2}

projections:
  # Mossy fibres at the paper's rates (inputs.mossy.i_max below) fire ≈ 3.1× as much (MF mean
  # 11.6 → 37 Hz), so MF→DCN is divided by ≈ 3.1 (4.0 → 1.3, w_max 10 → 3.3, the same ratio) to
  # keep the nuclei's mossy drive: with the PC cut from the DCN they fire at 143 Hz (efference: 137 Hz;
  # at i_max 25 with MF→DCN 4 they fired at 500 Hz).
  MF_DCN: {w_init: 1.3, w_max: 3.3}
  # The table's GC→BC (tuned: 0.3, when 3.2 drove the tonic BC, and through BC→PC −45.4 the PC,
  # into the Izhikevich runaway). With resting BC and BC→PC −0.5 it is what makes the BC fire
  # (GC→BC 1.0: BC 8.5 Hz; 2.0: 38 Hz; 3.2: 62 Hz) without pushing the PC out of its graded range.
  GC_BC: {w_init: 3.2}
  # Basket inhibition as a modulation, not the PC's pacemaker: at the table's −45.4 each BC volley
  # threw the PC over threshold (PC rate against injection 161, 149, 152, 69, 83, 143, 171 Hz, the
  # PC spike-triggered BC rate swinging 0.24–1.85× its mean with the 6 ms BC period). At −0.5 the
  # PC's own drive sets its rate (ISI CV 0.10, no 6 ms periodicity in the spike-triggered BC rate;
  # the BC still shape its timing, as feed-forward inhibition does: PC spikes follow BC lulls,
  # 0.3× the mean BC rate in the 5 ms before, 3× at 10–12 ms). With the tonic BC, −1 and −2 left
  # the PC at 2 and 0 Hz.
  BC_PC: {w_init: -0.5}
  # Purkinje authority over the nuclei: at −1.3 the PC's whole −3 … +3 range moved the DCN only
  # 140 → 128 Hz (dcn_modulation_by_pc 0.09). At −10 it moves them 105 → 10 Hz, 0.66 of the
  # 143 Hz they can be moved at all; at the basal PC rate (68 Hz) the DCN fire at 71 Hz, room to go
  # both ways. −8: 0.53–0.64; −12 with MF→DCN 1.45: 0.62; −10 with MF→DCN 1.45: 0.49.
  PC_DCN: {w_init: -10.0}

inputs:
  # The paper's mossy rates (its busiest MF ≈ 62 Hz; here max ≈ 66 Hz, mean 37 Hz): 8.9 % of the
  # granule cells fire in a 33 ms cycle (at i_max 10: 0.48 %; paper: 5–20 % is the expansion's
  # working range).
  mossy: {i_max: 25.0}
  # A tonic bias into every PC (mV/ms), standing in for the intrinsic pacemaking of real Purkinje
  # cells, so that they sit mid-range with no parallel-fibre input: PC 68 Hz (bias 7: 59 Hz, but
  # the −3 level then falls to 8 Hz, the f–I curve's foot, residual 4.3 Hz; 9: 79 Hz, 118 Hz at +3).
  PC_bias: {kind: tonic, target: PC, current: 8.0}
