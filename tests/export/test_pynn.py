"""`neurocb export NETWORK.yaml --to pynn`: a PyNN script that runs the network on NEST.

Without NEST: the script is Python, and its synapse lists, neuron parameters and input currents
are those of a `Network` built independently from the same config and seed (its projections'
arrays; the currents its drives deliver, read from `Network.input_current` as it runs).

With pyNN and NEST installed (the `[nest]` extra): the script run on NEST gives
`configs/network/nest_check.yaml` the same per-population rates as neurocb over 2 s (the mean
within 2 %, the busiest neuron's within 3 %), the same spikes for the first 60 ms, and — for the mossy
fibres, which have no synapses in — exactly the spikes of an independent emulation of NEST's C++
expression order fed neurocb's currents: the proof that where the two differ it is the order of
floating-point operations, amplified by the 2003 scheme (docs/simulator.md, "The network on NEST").
"""

from __future__ import annotations

import ast
import importlib.util
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from neurocb.config import NetworkConfig, load_config
from neurocb.export.pynn import pynn_script, write_pynn_script
from neurocb.snn import Network, SpikeMonitor

ROOT = Path(__file__).resolve().parents[2]
CHECK = ROOT / "configs" / "network" / "nest_check.yaml"
HAVE_NEST = importlib.util.find_spec("pyNN") is not None and importlib.util.find_spec("nest") is not None
needs_nest = pytest.mark.skipif(not HAVE_NEST, reason="needs pyNN and NEST (pip install 'neurocb[nest]')")


def _literals(text: str) -> dict:
    """The script's upper-case module constants, read with `ast.literal_eval` (nothing executed)."""
    out = {}
    for node in ast.parse(text).body:
        if isinstance(node, ast.Assign) and len(node.targets) == 1 and isinstance(node.targets[0], ast.Name):
            name = node.targets[0].id
            if name.isupper():
                out[name] = ast.literal_eval(node.value)
    return out


def _check(overrides=()) -> NetworkConfig:
    return load_config(CHECK, list(overrides), expect=NetworkConfig)


@pytest.mark.parametrize("config", ["nest_check.yaml", "cerebellum.yaml", "cerebellum_efference.yaml"])
def test_script_is_python_and_holds_every_synapse(config, tmp_path):
    cfg = load_config(ROOT / "configs" / "network" / config, expect=NetworkConfig)
    done = write_pynn_script(cfg, tmp_path / "net.py", duration_ms=300, source=config)
    text = done.path.read_text(encoding="utf-8")
    compile(text, str(done.path), "exec")
    assert "import pyNN.nest as sim" in text and config in text
    lits = _literals(text)
    net = Network(cfg, backend="numpy")
    assert set(lits["PROJECTIONS"]) == set(net.projections) == set(done.synapses)
    for name, view in net.projections.items():
        p = lits["PROJECTIONS"][name]
        assert len(p["pre_index"]) == len(p["post_index"]) == view.pre_local.size == done.synapses[name]
        np.testing.assert_array_equal(p["pre_index"], view.pre_local)
        np.testing.assert_array_equal(p["post_index"], view.post_local)
        assert (p["pre"], p["post"], p["delay_ms"]) == (view.pre, view.post, view.delay)
        weight = np.broadcast_to(np.asarray(p["weight"], float), view.pre_local.shape)
        if view.tau_syn == 0:
            np.testing.assert_array_equal(weight, net.weights(name))
        assert p["receptor"] == ("inhibitory" if net.weights(name)[0] < 0 else "excitatory")
    for name, view in net.pops.items():
        pop = cfg.populations[name]
        assert lits["POPULATIONS"][name]["N"] == view.N
        assert [lits["POPULATIONS"][name][k] for k in "abcd"] == [pop.a, pop.b, pop.c, pop.d]


def _scripted_current(lits: dict, pop: str, n: int, steps: int) -> np.ndarray:
    """The input current the script gives population `pop` at each step: i_offset from t = 0, plus
    each step source's change from its times on."""
    out = np.zeros((steps, n)) + np.asarray(lits["CURRENT_AT_START"].get(pop, 0.0))
    for s in lits["CURRENT_CHANGES"].get(pop, []):
        for k, t in enumerate(s["times_ms"]):
            out[t:, s["neurons"]] = np.asarray(lits["CURRENT_AT_START"][pop])[s["neurons"]] + s["changes"][k]
    return out


def test_script_currents_are_the_inputs_the_network_receives():
    cfg = _check()
    steps = 1200
    text, _, _ = pynn_script(cfg, duration_ms=steps)
    lits = _literals(text)
    net = Network(cfg, backend="numpy")
    seen = np.zeros((steps, net.N))
    for t in range(steps):
        net.step()
        seen[t] = net.input_current
    for pop in ("MF", "IO"):  # no synapses into them: their input is the drives' alone
        sl = net.pops[pop].slice
        scripted = _scripted_current(lits, pop, net.pops[pop].N, steps)
        np.testing.assert_allclose(scripted, seen[:, sl], rtol=0, atol=1e-12)
        assert np.ptp(seen[:, sl], axis=0).max() > 1.0  # the schedules do change the inputs
    assert lits["CURRENT_AT_START"]["DCN"] == [11.0] * 12 and "DCN" not in lits["CURRENT_CHANGES"]
    assert lits["INPUT_VALUES"]["mossy"]["times_ms"] == list(range(0, steps, 100))


def test_what_nest_cannot_express_is_said():
    cfg = NetworkConfig.model_validate({
        "populations": {"A": {"a": 0.1, "b": 0.2, "c": -65, "d": 2, "N": 4, "noise_sigma": 2.0},
                        "B": {"a": 0.1, "b": 0.2, "c": -65, "d": 2, "N": 4}},
        "projections": {"hat": {"pre": "A", "post": "B", "kind": "a2a", "w_init": 1.0, "plasticity": "mexican"},
                        "slow": {"pre": "A", "post": "B", "kind": "o2o", "w_init": 2.0, "tau_syn_ms": 10},
                        "inh": {"pre": "B", "post": "A", "kind": "o2o", "w_init": -1.0, "w_max": -3.0, "delay_ms": 2,
                                "plasticity": "anti"}},
        "plasticity": {"mexican": {"rule": "symmetric", "S": 0.1, "tau1_ms": 30, "tau2_ms": 10, "apply_every_ms": 10},
                       "anti": {"rule": "antisymmetric", "S_a": 0.02, "S_b": 0.01, "tau_a_ms": 20, "tau_b_ms": 10,
                                "apply_every_ms": 10}},
    })
    text, counts, notes = pynn_script(cfg, duration_ms=50)
    compile(text, "net.py", "exec")
    said = "\n".join(notes)
    assert "hat: rule 'mexican' (symmetric" in said and "static synapses" in said
    assert "slow: currents decaying with τ = 10 ms" in said and "STDP of inh (d = 2 ms)" in said
    assert "noise_generator" in said and "nemo" in said and "climbing-fibre" in said
    lits = _literals(text)
    charge = 1.0 / (1.0 - np.exp(-0.1))
    assert lits["PROJECTIONS"]["slow"]["weight"] == pytest.approx(2.0 * charge)
    rule = lits["PROJECTIONS"]["inh"]["plasticity"]
    assert rule["w_max"] == -3.0  # an inhibitory bound stays negative
    # NEST pairs t_post + d with the emission, neurocb t_post with the arrival t_pre + d: amplitudes
    # scaled by exp(±2d/τ) so that pairs ≥ d apart weigh the same.
    assert rule["A_plus"] == pytest.approx(0.01 / 3.0 * np.exp(4 / 10))
    assert rule["A_minus"] == pytest.approx(0.02 / 3.0 * np.exp(-4 / 20))
    assert lits["NOISE"] == {"A": [[2.0, [0, 1, 2, 3]]]}
    assert counts == {"hat": 16, "slow": 4, "inh": 4}


# -- on NEST ---------------------------------------------------------------------------------

def _run_script(tmp_path: Path, cfg: NetworkConfig, duration_ms: int) -> dict[str, np.ndarray]:
    script = write_pynn_script(cfg, tmp_path / "net_pynn.py", duration_ms=duration_ms).path
    spikes = tmp_path / "spikes.npz"
    done = subprocess.run([sys.executable, str(script), "--spikes", str(spikes)], capture_output=True, text=True,
                          timeout=300, cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-3000:]
    assert "population" in done.stdout
    with np.load(spikes) as f:
        return {k: f[k] for k in f.files}


def _neurocb_spikes(cfg: NetworkConfig, duration_ms: int) -> tuple[Network, SpikeMonitor]:
    net = Network(cfg)
    mon = SpikeMonitor(net)
    net.run(duration_ms, (mon,))
    return net, mon


def _nest_pairs(nest: dict, pop: str) -> set[tuple[int, int]]:
    """NEST's spikes of `pop` as neurocb's (step, neuron): NEST stamps step t's spike at t + 1 ms."""
    steps = np.rint(nest[f"{pop}/time_ms"]).astype(int) - 1
    return set(zip(steps.tolist(), nest[f"{pop}/neuron"].astype(int).tolist()))


def _emulate_nest_izhikevich(a, b, c, d, v0, i_e, i_steps) -> set[tuple[int, int]]:
    """NEST's `izhikevich` with `consistent_integration: False` at h = 1 ms, written from its C++
    update (the order of every operation kept): v += h·0.5·(0.04·v·v + 5·v + 140 − u + I + I_e + I_syn)
    twice, u += h·a·(b·v − u), then v ≥ V_th ⇒ v = c, u += d; I is the current the neuron received
    for this step. No synaptic input (I_syn = 0)."""
    n = i_steps.shape[1]
    v = np.full(n, float(v0))
    u = b * v
    out = set()
    for t, current in enumerate(i_steps):
        for _ in range(2):
            v = v + 1.0 * 0.5 * (0.04 * v * v + 5.0 * v + 140.0 - u + current + i_e + 0.0)
        u = u + 1.0 * a * (b * v - u)
        fired = np.flatnonzero(v >= 30.0)
        v[fired] = c
        u[fired] = u[fired] + d
        out.update((t, int(k)) for k in fired)
    return out


@needs_nest
def test_nest_gives_the_same_rates_and_spikes_until_rounding_takes_over(tmp_path):
    cfg, duration = _check(), 2000
    nest = _run_script(tmp_path, cfg, duration)
    net, mon = _neurocb_spikes(cfg, duration)
    for pop, view in net.pops.items():
        steps, neurons = mon.spikes(pop)
        ours = set(zip(steps.tolist(), neurons.tolist()))
        theirs = _nest_pairs(nest, pop)
        assert {s for s in ours if s[0] < 60} == {s for s in theirs if s[0] < 60}, pop
        r_ours = np.bincount(neurons, minlength=view.N) * 1000.0 / duration
        r_theirs = np.bincount(nest[f"{pop}/neuron"].astype(int), minlength=view.N) * 1000.0 / duration
        assert r_theirs.mean() == pytest.approx(r_ours.mean(), rel=0.02), pop
        assert r_theirs.max() == pytest.approx(r_ours.max(), rel=0.03), pop
        assert (r_theirs > 0).mean() == pytest.approx((r_ours > 0).mean(), abs=0.02), pop
    # Mossy fibres have no synapses in: an emulation of NEST's arithmetic fed neurocb's currents,
    # as PyNN hands them over (nA and back), gives NEST's spikes exactly, over the whole run.
    lits = _literals((tmp_path / "net_pynn.py").read_text(encoding="utf-8"))
    i0 = np.asarray(lits["CURRENT_AT_START"]["MF"])
    changes = _scripted_current(lits, "MF", 40, duration) - i0
    changes[:2] = 0.0  # the step sources act from t = 2 ms; their amplitudes go nA → pA
    mf = cfg.populations["MF"]
    emulated = _emulate_nest_izhikevich(mf.a, mf.b, mf.c, mf.d, mf.v_init, (i0 / 1000.0) * 1000.0,
                                        (changes / 1000.0) * 1000.0)
    assert emulated == _nest_pairs(nest, "MF")
    steps, neurons = mon.spikes("MF")
    assert emulated != set(zip(steps.tolist(), neurons.tolist()))  # ... and neurocb's order differs


@needs_nest
def test_nest_runs_the_plastic_network(tmp_path):
    cfg, duration = _check(["projections.GC_GgC.plasticity=granule_golgi"]), 2000
    nest = _run_script(tmp_path, cfg, duration)
    net, mon = _neurocb_spikes(cfg, duration)
    for pop, view in net.pops.items():
        _, neurons = mon.spikes(pop)
        assert len(nest[f"{pop}/neuron"]) == pytest.approx(len(neurons), rel=0.03), pop
    weight = nest["GC_GgC/weight"]
    assert weight.size == net.weights("GC_GgC").size
    assert np.all((weight >= 0) & (weight <= 2.0)) and np.ptp(weight) > 0  # learnt, within [0, w_max]
    assert net.weights("GC_GgC").mean() > 0.3 and weight.mean() > 0.3  # both potentiate here


def test_cli_export_writes_the_script_and_refuses_other_targets(tmp_path):
    from typer.testing import CliRunner

    from neurocb.cli import app

    runner = CliRunner()
    out = tmp_path / "net_pynn.py"
    done = runner.invoke(app, ["export", str(CHECK), "--to", "pynn", "--out", str(out), "--duration", "300ms",
                               "--set", "projections.GC_GgC.plasticity=granule_golgi"])
    assert done.exit_code == 0, done.output
    lits = _literals(out.read_text(encoding="utf-8"))
    assert lits["DURATION_MS"] == 300.0 and lits["PROJECTIONS"]["GC_GgC"]["plasticity"] is not None
    assert "STDP of GC_GgC (d = 2 ms): NEST counts a synapse's whole delay" in " ".join(done.output.split())
    bad = runner.invoke(app, ["export", str(CHECK), "--to", "brian2", "--out", str(out)])
    assert bad.exit_code == 2 and "--to 'brian2': expected one of nwb, pynn" in bad.output


@needs_nest
def test_the_side_by_side_script_runs():
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "nest_rates.py"), str(CHECK), "--duration-ms", "300"],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    rows = [line for line in done.stdout.splitlines() if line.startswith("| ") and "population" not in line]
    assert [r.split("|")[1].strip() for r in rows] == ["MF", "GC", "GgC", "BC", "IO", "DCN"]


@needs_nest
def test_nest_draws_its_own_noise_of_the_same_size(tmp_path):
    cfg, duration = _check(["populations.GC.noise_sigma=3.0"]), 2000
    nest = _run_script(tmp_path, cfg, duration)
    net, mon = _neurocb_spikes(cfg, duration)
    _, quiet = _neurocb_spikes(_check(), duration)
    _, neurons = mon.spikes("GC")
    _, without = quiet.spikes("GC")
    assert len(neurons) > 3 * len(without)  # the noise matters: GC fires several times more
    assert len(nest["GC/neuron"]) == pytest.approx(len(neurons), rel=0.03)
    steps = np.rint(nest["GC/time_ms"]).astype(int) - 1
    theirs = set(zip(steps.tolist(), nest["GC/neuron"].astype(int).tolist()))
    ours = set(zip(mon.spikes("GC")[0].tolist(), neurons.tolist()))
    assert len(ours & theirs) < 0.2 * len(ours)  # other draws: other spikes


_NEST_PAIRS = r'''
import json, sys
import nest
nest.set_verbosity("M_ERROR")
rule, d, w0, offsets = json.loads(sys.argv[1])
out = {}
for x in offsets:
    nest.ResetKernel()
    nest.resolution = 1.0
    pre_times = nest.Create("spike_generator", params={"spike_times": [20.0, 1020.0]})
    post_times = nest.Create("spike_generator", params={"spike_times": [20.0 + x]})
    pre, post = nest.Create("parrot_neuron"), nest.Create("parrot_neuron")
    nest.Connect(pre_times, pre)
    nest.Connect(post_times, post)
    post.set(tau_minus=rule["tau_minus_ms"])
    nest.Connect(pre, post, syn_spec={  # receptor 1: the parrot records the spike for STDP, does not repeat it
        "synapse_model": "stdp_synapse", "receptor_type": 1, "weight": w0, "delay": float(d), "Wmax": rule["w_max"],
        "lambda": rule["A_plus"], "alpha": rule["A_minus"] / rule["A_plus"], "mu_plus": 0.0, "mu_minus": 0.0,
        "tau_plus": rule["tau_plus_ms"]})
    nest.Simulate(1100.0)
    out[x] = nest.GetConnections(pre, post).get("weight") - w0
print(json.dumps(out))
'''


@needs_nest
@pytest.mark.parametrize("sign, d", [(1.0, 1), (-1.0, 3)])
def test_exported_stdp_pairs_as_neurocb_outside_the_delay_band(sign, d):
    """One pre and one post spike t_post − t_pre = x apart: NEST, with the exported rule, changes
    the weight as neurocb's STDP does for x ≥ d and x < −d, and not in between (docs/simulator.md)."""
    import json

    w0 = sign * 1.0
    cfg = NetworkConfig.model_validate({
        "populations": {"A": {"a": 0.02, "b": 0.2, "c": -65, "d": 8, "N": 1},
                        "B": {"a": 0.02, "b": 0.2, "c": -65, "d": 8, "N": 1}},
        "projections": {"AB": {"pre": "A", "post": "B", "kind": "o2o", "w_init": w0, "w_max": sign * 2.0,
                               "delay_ms": d, "plasticity": "anti"}},
        "plasticity": {"anti": {"rule": "antisymmetric", "S_a": 0.03, "S_b": 0.02, "tau_a_ms": 25, "tau_b_ms": 15,
                                "apply_every_ms": 1000}},
    })
    rule = _literals(pynn_script(cfg, duration_ms=10)[0])["PROJECTIONS"]["AB"]["plasticity"]
    offsets = list(range(-8, 9))
    done = subprocess.run([sys.executable, "-c", _NEST_PAIRS, json.dumps([rule, d, w0, offsets])],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-3000:]
    theirs = {int(k): v for k, v in json.loads(done.stdout.strip().splitlines()[-1]).items()}
    for x in offsets:
        net = Network(cfg, backend="numpy")
        for t in range(60):
            net.step(force=[k for k, when in ((0, 20), (1, 20 + x)) if when == t])
        ours = sign * net.plasticity_accumulator("AB")[0]  # what apply(1) would add to w
        if x >= d or x < -d:
            assert theirs[x] == pytest.approx(ours, rel=1e-9, abs=1e-15), x
        else:
            assert np.sign(theirs[x]) != np.sign(ours), x  # neurocb depresses, NEST potentiates (0 at x = −d)
