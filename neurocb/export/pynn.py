"""A network config as a runnable PyNN script for NEST (`neurocb export NETWORK.yaml --to pynn`).

The script is the network as `neurocb simulate` runs it (docs/model.md §2–§5): the network is
built here exactly as `neurocb.snn.Network` builds it from the same seed, and the script carries
the result, not the recipe — every projection's synapse list (pre, post, weight, delay), the
input currents the seed's schedules give, neuron parameters and initial state — so NEST sees the
same wiring and the same stimulus. What maps how (docs/simulator.md, "The network on NEST"):

- Neurons: PyNN's `Izhikevich` is NEST's `izhikevich`, with a, b, c, d as here; v starts at
  `v_init`, u at b·v. `numerics: izhikevich2003` is NEST's `consistent_integration: False` at a
  1 ms resolution: the same published scheme (v in two 0.5 ms half steps, then u from the new v),
  the input held through the step. `nemo` has no NEST counterpart; it is approximated by NEST's
  forward Euler at 0.25 ms (u from the old v, and no stop at 30 mV within a millisecond).
- Units: neurocb's current I enters v' directly (mV/ms), which is NEST's `izhikevich` current in
  pA; PyNN gives currents in nA, so a current I is `i_offset` = I/1000 and a `StepCurrentSource`
  amplitude I/1000. PyNN's Izhikevich synapses are delta synapses whose weight is in mV and,
  under the 2003 scheme, is added to the input of the one step the spike arrives — neurocb's kick
  of w exactly. Delays are the same whole milliseconds.
- Inputs: each neuron's current at t = 0 is its `i_offset`; a `StepCurrentSource` adds the later
  changes (NEST's generators reach a neuron from the third step on, so changes at t = 1 ms cannot
  be given). Noise is NEST's own `noise_generator` of the same σ per 1 ms: the same distribution,
  other draws.
- Plasticity: the antisymmetric rule (pair-based, exponential windows, hard bounds) is PyNN's
  `STDPMechanism(SpikePairRule, AdditiveWeightDependence)` for excitatory synapses and NEST's
  native `stdp_synapse` with a negative Wmax for inhibitory ones (PyNN 0.13 cannot give a
  current-based inhibitory STDP synapse one). NEST counts a synapse's whole delay d as dendritic
  (its Δt is neurocb's + 2d), so A± are scaled by exp(±2d/τ): pairs outside −d ≤ t_post − t_pre < d
  change the weight exactly as here, those inside cannot. Changes apply at once in NEST, not
  accumulated and applied every `apply_every_ms`; a rule with no schedule never applies in `neurocb simulate`,
  so its synapses are static here. The symmetric rule has no PyNN or NEST standard model.
- Not expressible, and said so in the script's header: decaying synaptic currents (PyNN's
  Izhikevich has delta synapses only; such a projection is given the same total charge in one
  kick), the cerebellar model's olive-gated, per-cell application of STDP (a protocol's
  `apply(reward)`, docs/model.md §4, not part of a network config).
"""

from __future__ import annotations

import math
import pprint
import textwrap
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import __version__
from ..config.schema import AntisymmetricSTDP, NetworkConfig
from ..runs.atomic import atomic_write_text
from ..snn.network import Network

UNBOUNDED_W_MAX = 1.0e6
"""|Wmax| given to NEST for a plastic projection without `w_max` (NEST's STDP needs a bound)."""


@dataclass
class PynnExport:
    """What `write_pynn_script` wrote: the file, each projection's synapse count, and the notes
    (also in the script's header) on what NEST cannot run as neurocb does."""

    path: Path
    synapses: dict[str, int]
    notes: list[str] = field(default_factory=list)


def write_pynn_script(cfg: NetworkConfig, path: str | Path, *, duration_ms: int, seed: int | None = None,
                      source: str | None = None) -> PynnExport:
    """Write `cfg`, built with `seed` (default: the config's), as a PyNN script that runs it on NEST
    for `duration_ms` and prints its per-population rates. `source` names the config file in the
    script's header."""
    text, synapses, notes = pynn_script(cfg, duration_ms=duration_ms, seed=seed, source=source)
    path = Path(path)
    atomic_write_text(path, text)
    return PynnExport(path, synapses, notes)


def pynn_script(cfg: NetworkConfig, *, duration_ms: int, seed: int | None = None,
                source: str | None = None) -> tuple[str, dict[str, int], list[str]]:
    """The script's text, each projection's synapse count and the notes (see `write_pynn_script`)."""
    if duration_ms < 1 or duration_ms != int(duration_ms):
        raise ValueError(f"duration_ms must be a whole number of milliseconds ≥ 1, got {duration_ms!r}")
    net = Network(cfg, seed=seed, backend="numpy")
    notes: list[str] = [
        "The network runs as `neurocb simulate` runs it: on its own inputs. The cerebellar model's "
        "climbing-fibre gating (STDP applied cell by cell with the olive's reward, docs/model.md §4) is "
        "done by neurocb's protocol, not by the network, and is not part of this script."
    ]
    if net.numerics == "nemo":
        notes.append("numerics 'nemo' (4 × 0.25 ms Euler sub-steps, u from the new v, no integration past "
                     "30 mV) has no NEST counterpart: NEST integrates forward Euler at 0.25 ms (u from the old "
                     "v, threshold checked every 0.25 ms). Expect rates near neurocb's, not equal; "
                     "numerics 'izhikevich2003' is the scheme both simulators share.")
    populations = _populations(net)
    start, changes, values, input_notes = _input_currents(net, duration_ms)
    notes += input_notes
    noise = _noise(net)
    if noise:
        notes.append("noise: NEST's noise_generator draws its own numbers (same σ, one value per 1 ms per neuron), "
                     "so spikes match neurocb's in distribution only.")
    projections, synapses, proj_notes = _projections(net)
    notes += proj_notes
    text = _render(cfg, net, duration_ms, source, notes, populations, start, changes, values, noise, projections)
    return text, synapses, notes


def _populations(net: Network) -> dict:
    out = {}
    for name, view in net.pops.items():
        pop = net.spec.populations[name]
        out[name] = {"N": view.N, "a": pop.a, "b": pop.b, "c": pop.c, "d": pop.d, "v_init": pop.v_init,
                     "assemblies": {a: [s.start, s.stop] for a, s in pop.assembly_slices().items()}}
    return out


def _input_currents(net: Network, duration_ms: int) -> tuple[dict, dict, dict, list[str]]:
    """Each population's drive currents over the run, from the seed's own schedules.

    Returns the current of every driven neuron at t = 0 (its `i_offset`), the later changes as
    step sources (each: the neurons it drives, its times and the change from t = 0, neurons with
    the same course sharing one source) and, for the reader, the values each scheduled input
    encodes, block by block. The drives advance in the order and at the steps `Network.step`
    advances them, so their random schedules draw the same numbers."""
    drives = net.drives
    change_steps = {0}
    for d in drives.values():
        if d.schedule is not None:
            change_steps.update(range(0, duration_ms, d.schedule.hold))
    rows: dict[str, list[tuple[int, np.ndarray]]] = {}
    values: dict[str, dict] = {}
    for name, d in drives.items():
        if d.schedule is not None:
            values[name] = {"hold_ms": d.schedule.hold, "times_ms": [], "values": []}
    targeting = {pop: [d for d in drives.values() if view.start <= d.sl.start < view.start + view.N]
                 for pop, view in net.pops.items()}
    for t in sorted(change_steps):
        for name, d in drives.items():
            before = d.value
            d.advance(t)
            if name in values and (t == 0 or d.value is not before):
                values[name]["times_ms"].append(t)
                values[name]["values"].append([float(x) for x in np.atleast_1d(d.value)])
        for pop, view in net.pops.items():
            if not targeting[pop]:
                continue
            cur = np.zeros(view.N)
            for d in targeting[pop]:
                cur[d.sl.start - view.start:d.sl.stop - view.start] += d.current
            if not rows.get(pop) or not np.array_equal(rows[pop][-1][1], cur):
                rows.setdefault(pop, []).append((t, cur))
    notes = []
    start, changes = {}, {}
    for pop, course in rows.items():
        i0 = course[0][1]
        if np.any(i0 != 0):
            start[pop] = i0.tolist()
        late = [(t, cur) for t, cur in course if t >= 2]
        if any(t == 1 for t, _ in course):
            notes.append(f"inputs into {pop} change at t = 1 ms, which NEST's current generators cannot give "
                         "(they act from t = 2 ms): that step keeps the t = 0 current.")
        if not late:
            continue
        times = [t for t, _ in late]
        table = np.array([cur for _, cur in late]) - i0
        sources: dict[bytes, dict] = {}
        for n in range(table.shape[1]):
            column = table[:, n]
            if not column.any():
                continue
            key = column.tobytes()
            if key not in sources:
                sources[key] = {"neurons": [], "times_ms": times, "changes": column.tolist()}
            sources[key]["neurons"].append(n)
        if sources:
            changes[pop] = list(sources.values())
    for name, v in values.items():
        v["variables"] = getattr(drives[name], "names", None) or [f"dof{j}" for j in range(len(v["values"][0]))]
    return start, changes, values, notes


def _noise(net: Network) -> dict:
    out = {}
    for name, view in net.pops.items():
        sigma = np.broadcast_to(np.asarray(net.spec.populations[name].noise_sigma, float), (view.N,))
        groups: dict[float, list[int]] = {}
        for n, s in enumerate(sigma.tolist()):
            if s > 0:
                groups.setdefault(s, []).append(n)
        if groups:
            out[name] = [[s, idx] for s, idx in groups.items()]
    return out


def _projections(net: Network) -> tuple[dict, dict[str, int], list[str]]:
    out, counts, notes = {}, {}, []
    decaying: dict[float, list[str]] = {}
    plastic: dict[int, list[str]] = {}
    for name, view in net.projections.items():
        spec = net.spec.projections[name]
        w = net.w[view.block]
        counts[name] = int(w.size)
        entry = {"pre": view.pre, "post": view.post, "receptor": "inhibitory" if spec.sign < 0 else "excitatory",
                 "delay_ms": int(view.delay)}
        if view.tau_syn > 0:
            w = w * _charge(view.tau_syn)
            decaying.setdefault(view.tau_syn, []).append(name)
        entry["weight"] = float(w[0]) if w.size and np.all(w == w[0]) else w.tolist()
        entry["plasticity"] = _plasticity(net, name, spec, notes)
        if entry["plasticity"] is not None:
            plastic.setdefault(int(view.delay), []).append(name)
        entry["pre_index"] = view.pre_local.tolist()
        entry["post_index"] = view.post_local.tolist()
        out[name] = entry
    for tau, names in decaying.items():
        notes.append(f"{', '.join(names)}: currents decaying with τ = {tau:g} ms in neurocb; PyNN's Izhikevich has "
                     f"delta synapses only, so each spike here is one kick of the same total charge "
                     f"(w × {_charge(tau):.4g}).")
    if plastic:
        which = "; ".join(f"{', '.join(names)} (d = {d} ms)" for d, names in plastic.items())
        every = sorted({net.spec.plasticity[net.spec.projections[n].plasticity].apply_every_ms
                        for names in plastic.values() for n in names})
        notes.append(f"STDP of {which}: NEST counts a synapse's whole delay d as dendritic and pairs t_post + d with "
                     "the presynaptic emission, where neurocb pairs t_post with the arrival t_pre + d, so NEST's Δt "
                     "is neurocb's + 2d. A_plus and A_minus are scaled by exp(±2d/τ): every pair with "
                     "t_post − t_pre ≥ d or < −d changes the weight as in neurocb; in −d ≤ t_post − t_pre < d "
                     "neurocb depresses and NEST potentiates (nothing at −d). NEST applies each change at once, neurocb accumulates and applies "
                     f"them every {', '.join(map(str, every))} ms.")
    return out, counts, notes


def _charge(tau_ms: float) -> float:
    """A decaying current's total charge per unit peak, sampled at whole steps: 1/(1 − e^(−1/τ))."""
    return 1.0 / (1.0 - math.exp(-1.0 / tau_ms))


def _plasticity(net: Network, name: str, spec, notes: list[str]) -> dict | None:
    if spec.plasticity is None:
        return None
    rule = net.spec.plasticity[spec.plasticity]
    if rule.apply_every_ms is None:
        notes.append(f"{name}: rule '{spec.plasticity}' has no apply_every_ms, so `neurocb simulate` never applies "
                     "its changes: static synapses here.")
        return None
    if not isinstance(rule, AntisymmetricSTDP):
        notes.append(f"{name}: rule '{spec.plasticity}' (symmetric, \"Mexican hat\" STDP, docs/model.md §4) has no "
                     "PyNN or NEST standard model: static synapses here.")
        return None
    if rule.S_b == 0:
        notes.append(f"{name}: rule '{spec.plasticity}' has S_b = 0, which NEST's stdp_synapse cannot express "
                     "(alpha = S_a/S_b): static synapses here.")
        return None
    w_max = spec.w_max if spec.w_max is not None else spec.sign * UNBOUNDED_W_MAX
    if spec.w_max is None:
        notes.append(f"{name}: no w_max in neurocb (unbounded); NEST's STDP needs a bound: |Wmax| = {UNBOUNDED_W_MAX:g}.")
    if rule.pairing != "all":
        notes.append(f"{name}: pairing '{rule.pairing}' has no PyNN standard rule; exported with all-pairs pairing.")
    d = spec.delay_ms
    return {"tau_plus_ms": rule.tau_b_ms, "tau_minus_ms": rule.tau_a_ms,
            "A_plus": rule.S_b / abs(w_max) * math.exp(2 * d / rule.tau_b_ms),
            "A_minus": rule.S_a / abs(w_max) * math.exp(-2 * d / rule.tau_a_ms), "w_max": w_max}


def _provenance() -> str:
    try:
        from ..runs.provenance import git_state
        git = git_state()
    except Exception:  # provenance must never stop an export
        git = {"commit": None, "dirty": None}
    if not git.get("commit"):
        return f"neurocb {__version__}"
    return f"neurocb {__version__} (git {git['commit'][:12]}{', with uncommitted changes' if git.get('dirty') else ''})"


def _literal(name: str, value, comment: str, width: int = 110) -> str:
    """`NAME = {...}` with one top-level entry per line, each value as `pprint` lays it out."""
    if not isinstance(value, dict) or not value:
        return f"# {comment}\n{name} = {pprint.pformat(value, width=width, compact=True, sort_dicts=False)}\n"
    lines = []
    for key, item in value.items():
        prefix = f"    {key!r}: "
        body = pprint.pformat(item, width=width - len(prefix), compact=True, sort_dicts=False)
        lines.append(prefix + body.replace("\n", "\n" + " " * len(prefix)) + ",")
    return f"# {comment}\n{name} = {{\n" + "\n".join(lines) + "\n}\n"


def _render(cfg, net, duration_ms, source, notes, populations, start, changes, values, noise, projections) -> str:
    izh2003 = net.numerics == "izhikevich2003"
    header = [
        f'"""The neurocb network {cfg.name!r} (seed {net.seed}) as a PyNN script for NEST.',
        "",
        f"Written by {_provenance()}" + (f" from {source}" if source else "")
        + f": {len(populations)} populations, {sum(len(p['pre_index']) for p in projections.values())} synapses, "
        f"inputs for {duration_ms} ms.",
        "",
        "Run it on NEST (pip install pyNN nest-simulator, or neurocb's [nest] extra):",
        "",
        "    python THIS_FILE.py [--duration-ms N] [--spikes spikes.npz]",
        "",
        "It builds the network neurocb builds from the same config and seed (the same synapse lists, the",
        "same input currents), runs it and prints each population's mean rate, busiest neuron's rate and",
        "active share, as `neurocb simulate` does. Units: currents in neurocb are NEST's pA (PyNN's nA ×",
        "1000), weights mV, delays ms. NEST stamps a spike of the step [t, t + 1) ms at t + 1 ms; neurocb",
        "reports it at step t.",
        "",
        "Where this differs from neurocb:",
        "",
    ]
    header += [f"- {n}" for n in notes]
    header += ['"""', ""]
    parts = ["\n".join(_wrap(line) for line in header)]
    parts.append("import argparse\n\nimport nest\nimport numpy as np\nimport pyNN.nest as sim\n\n")
    parts.append(f"DURATION_MS = {float(duration_ms)!r}\n")
    parts.append(f"RESOLUTION_MS = {1.0 if izh2003 else 0.25!r}\n")
    parts.append(f"CONSISTENT_INTEGRATION = {not izh2003!r}  "
                 f"# False: Izhikevich (2003)'s own scheme, neurocb's 'izhikevich2003'\n\n")
    parts.append(_literal("POPULATIONS", populations,
                          "Izhikevich populations: a, b, c, d; v starts at v_init, u at b·v_init; assemblies as [start, stop)"))
    parts.append(_literal("CURRENT_AT_START", start, "each driven neuron's input current at t = 0 (neurocb units = NEST pA)"))
    parts.append(_literal("CURRENT_CHANGES", changes,
                          "later changes of the input current from its t = 0 value: one step source per group of "
                          "neurons with the same course"))
    parts.append(_literal("INPUT_VALUES", values,
                          "for the reader: what the scheduled inputs encode from each time on (the currents above come "
                          "from these)"))
    parts.append(_literal("NOISE", noise, "per population: [σ (neurocb units), neurons] of current noise σ·N(0, 1) per ms"))
    parts.append(_literal("PROJECTIONS", projections,
                          "the synapses neurocb built: weight (mV) and delay (ms); plasticity: additive pair STDP"))
    parts.append(_CODE)
    return "\n".join(parts)


def _wrap(line: str, width: int = 100) -> str:
    """A header line folded at `width`, a list item's continuation indented under its text."""
    return textwrap.fill(line, width, subsequent_indent="  " if line.startswith("- ") else "",
                         break_long_words=False, break_on_hyphens=False)


_CODE = '''

def synapse_type(p):
    """A projection's PyNN synapse: static, or additive pair STDP."""
    rule = p["plasticity"]
    if rule is None:
        return sim.StaticSynapse()
    if p["receptor"] == "excitatory":
        return sim.STDPMechanism(
            timing_dependence=sim.SpikePairRule(tau_plus=rule["tau_plus_ms"], tau_minus=rule["tau_minus_ms"],
                                                A_plus=rule["A_plus"], A_minus=rule["A_minus"]),
            weight_dependence=sim.AdditiveWeightDependence(w_min=0.0, w_max=rule["w_max"]),
            dendritic_delay_fraction=1.0)
    # Inhibitory STDP with current-based synapses needs a negative Wmax, which PyNN's standard
    # weight dependences refuse: NEST's own stdp_synapse (the same additive pair rule; its default
    # weight must share Wmax's sign, the connections' own weights replace it).
    native = sim.native_synapse_type("stdp_synapse")
    return native(**{"weight": rule["w_max"], "Wmax": rule["w_max"], "lambda": rule["A_plus"],
                     "alpha": rule["A_minus"] / rule["A_plus"], "mu_plus": 0.0, "mu_minus": 0.0,
                     "tau_plus": rule["tau_plus_ms"]})


def set_nest_synapses(proj, p, populations):
    """Give NEST's connections of a projection exactly neurocb's weights and, if plastic, bound.

    PyNN 0.13 passes an Izhikevich cell's weights through nA → pA → mV (× 1000 × 1e-3), which can
    move a weight's last bit, scales a native synapse's weight by 1e-3 as though it were in pA,
    and does not scale Wmax at all; NEST's connections are therefore set here directly."""
    connections = nest.GetConnections(synapse_label=proj.nest_synapse_label)
    first_pre = populations[p["pre"]].node_collection[0].global_id
    first_post = populations[p["post"]].node_collection[0].global_id
    weight = np.broadcast_to(np.asarray(p["weight"], dtype=float), (len(p["pre_index"]),))
    by_pair = {(i, j): w for i, j, w in zip(p["pre_index"], p["post_index"], weight.tolist())}
    pairs = zip(np.atleast_1d(connections.get("source")), np.atleast_1d(connections.get("target")))
    values = {"weight": [by_pair[(int(s) - first_pre, int(t) - first_post)] for s, t in pairs]}
    rule = p["plasticity"]
    if rule is not None:
        values["Wmax"] = rule["w_max"]
        populations[p["post"]].node_collection.set(tau_minus=rule["tau_minus_ms"])
    connections.set(values)


def build():
    """The populations, their inputs and the projections, in NEST through PyNN."""
    sim.setup(timestep=RESOLUTION_MS, min_delay=1.0)
    populations = {}
    for name, p in POPULATIONS.items():
        i_offset = np.asarray(CURRENT_AT_START.get(name, 0.0)) / 1000.0  # nA
        pop = sim.Population(p["N"], sim.Izhikevich(a=p["a"], b=p["b"], c=p["c"], d=p["d"], i_offset=i_offset),
                             label=name)
        pop.node_collection.set(consistent_integration=CONSISTENT_INTEGRATION)
        pop.initialize(v=p["v_init"], u=p["b"] * p["v_init"])
        pop.record("spikes")
        populations[name] = pop
    for name, sources in CURRENT_CHANGES.items():
        for s in sources:
            source = sim.StepCurrentSource(times=s["times_ms"], amplitudes=np.asarray(s["changes"]) / 1000.0)
            source.inject_into(populations[name][s["neurons"]])
    for name, groups in NOISE.items():
        for sigma, neurons in groups:
            source = sim.NoisyCurrentSource(mean=0.0, stdev=sigma / 1000.0, dt=1.0)
            source.inject_into(populations[name][neurons])
    projections = {}
    for name, p in PROJECTIONS.items():
        n = len(p["pre_index"])
        if n == 0:
            continue
        weight = np.broadcast_to(np.asarray(p["weight"], dtype=float), (n,))
        connections = np.column_stack([p["pre_index"], p["post_index"], weight, np.full(n, float(p["delay_ms"]))])
        proj = sim.Projection(populations[p["pre"]], populations[p["post"]],
                              sim.FromListConnector(connections, column_names=["weight", "delay"]),
                              synapse_type(p), receptor_type=p["receptor"], label=name)
        set_nest_synapses(proj, p, populations)
        projections[name] = proj
    return populations, projections


def report(populations, projections, duration_ms, spikes_path=None):
    """Print each population's rates as `neurocb simulate` does, and each plastic projection's mean
    weight before and after; optionally save every spike (and the plastic weights)."""
    saved = {}
    print(f"{'population':<12}{'mean (Hz)':>10}{'max (Hz)':>10}{'active':>8}")
    for name, pop in populations.items():
        trains = pop.get_data("spikes", clear=False).segments[0].spiketrains
        counts = np.zeros(pop.size)
        neurons, times = [], []
        for train in trains:
            index = int(train.annotations["source_index"])
            counts[index] = len(train)
            neurons.append(np.full(len(train), index))
            times.append(np.asarray(train.rescale("ms").magnitude, dtype=float))
        rates = counts * 1000.0 / duration_ms
        print(f"{name:<12}{rates.mean():>10.2f}{rates.max():>10.2f}{100 * (rates > 0).mean():>7.0f}%")
        saved[f"{name}/neuron"] = np.concatenate(neurons) if neurons else np.zeros(0, int)
        saved[f"{name}/time_ms"] = np.concatenate(times) if times else np.zeros(0)
    for name, proj in projections.items():
        if PROJECTIONS[name]["plasticity"] is not None:
            weight = np.asarray(nest.GetConnections(synapse_label=proj.nest_synapse_label).get("weight"), dtype=float)
            print(f"{name}: mean weight {np.mean(PROJECTIONS[name]['weight']):.4f} -> {weight.mean():.4f} mV")
            saved[f"{name}/weight"] = weight
    if spikes_path:
        np.savez(spikes_path, **saved)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration-ms", type=float, default=DURATION_MS,
                        help="simulated time (ms); the inputs were exported for DURATION_MS and hold their last value after it")
    parser.add_argument("--spikes", help="save every spike here (.npz: <population>/neuron, <population>/time_ms)")
    args = parser.parse_args(argv)
    populations, projections = build()
    sim.run(args.duration_ms)
    report(populations, projections, args.duration_ms, args.spikes)
    sim.end()


if __name__ == "__main__":
    main()
'''
