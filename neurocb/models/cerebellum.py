"""The forward cerebellar model (CB): ṽ = g̃(q, v*, v̂, u), learnt from the inferior olive (docs/model.md §7).

Mossy fibres encode, assembly by assembly, the signals their config names (`MOSSY_SIGNALS`): the
joint angles q and the desired direction v* (the paper's layout, centres from the SOA on babbling
data), and the efference copy of the command, v̂ (what DM is fed) and/or u (DM's joint-velocity
output), centred evenly over the range the config gives (they exist only in closed loop, so
babbling cannot place them). The inferior olive fires on the signed per-DOF error
e_j = v_j − ṽ_j beyond the threshold Υ; the deep nuclei are decoded as
ṽ_j = (Σ Θ_DCN+,j − Σ Θ_DCN−,j) / (Θ_DCN,max · n_DCN) · v_max,j.

Velocities are in units of DM's reference speed (v / s_ref), so that a perfect DM makes the
sensed velocity equal v* and the Smith predictor's v̂ = 2v* − v̌ mixes like with like.

The sign chain (the paper leaves it open; docs/model.md §4, docs/cerebellum.md):
  e_j > Υ ─► IO+_j fires ─► climbing fibre ─► PC+_j complex spikes, which open PC+_j's parallel
  fibres to STDP (a per-cell reward: PF are modulated only when the cell's IO is active) ─►
  potentiation of the PF of the granule cells active in this state ─► PC+_j fires more here ─►
  PC+_j inhibits DCN−_j (one-to-one, crossed by the DCN's assembly order) ─► DCN−_j quieter ─►
  ṽ_j rises. The opponent PC−_j's PF are depressed in the same cycle (push-pull), so a weight
  can come back down when the error changes sign. Mirror-wise for e_j < −Υ. The IO→DCN synapses
  are gated the same way (IO±_j teaches DCN±_j), the fast, state-independent part of the correction.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..config.schema import ClimbingFibreRule, ErrorInput, GaussianInput, NetworkConfig
from ..snn import Network, SpikeCounter, rate_statistics
from ..snn import coding
from .climbing import ClimbingFibre

MOSSY_SIGNALS = {"q1": ("q", 0), "q2": ("q", 1), "vx": ("v_star", 0), "vy": ("v_star", 1),
                 "v_hat_x": ("v_hat", 0), "v_hat_y": ("v_hat", 1), "u1": ("u", 0), "u2": ("u", 1)}
"""Mossy-fibre variable name → (signal, component) it carries (signals: `models.smith.SIGNALS`)."""
DOFS = ("x", "y")


@dataclass
class Activity:
    """What a cerebellum did over some control cycles: every neuron's spike count, the steps they
    span, and per cycle the spike counts of each Purkinje assembly and of the nucleus it inhibits
    (a (2, 4) array, `Cerebellum._partner_counts`). Tallies of consecutive cycles add up, in
    order (`+`), so that statistics over a test do not depend on how its reaches were spread
    over worker processes."""

    counts: np.ndarray
    steps: int = 0
    pairs: list[np.ndarray] = field(default_factory=list)

    def __add__(self, later: Activity) -> Activity:
        return Activity(self.counts + later.counts, self.steps + later.steps, self.pairs + later.pairs)

    @property
    def seconds(self) -> float:
        """The network time tallied (s)."""
        return self.steps / 1000.0

    def mean_rates(self, pops) -> dict[str, dict[str, float]]:
        """Per population (`Network.pops`), `snn.rate_statistics` over the tallied steps (Hz), with
        the spike count and the network time (s) they come from."""
        r = self.counts * (1000.0 / max(self.steps, 1))
        return {p: {**rate_statistics(r[v.slice]), "spikes": int(self.counts[v.slice].sum()),
                    "duration_s": self.seconds} for p, v in pops.items()}

    def pc_dcn_correlation(self) -> dict:
        """Per-cycle spike-count correlation of each Purkinje assembly with the nucleus it inhibits
        (negative: the PC steer their nuclei; ≈ 0: the DCN follow something else). The mean over
        the four pairs, and each pair's; None with fewer than 3 cycles."""
        if len(self.pairs) < 3:
            return {"mean": None, "pairs": {}}
        c = np.asarray(self.pairs, float)
        pairs = {}
        for k, n in enumerate(f"{d}{s}" for d in DOFS for s in "+-"):
            a, b = c[:, 0, k], c[:, 1, k]
            pairs[n] = float(np.corrcoef(a, b)[0, 1]) if a.std() > 0 and b.std() > 0 else None
        known = [v for v in pairs.values() if v is not None]
        return {"mean": float(np.mean(known)) if known else None, "pairs": pairs}


class MossyReader:
    """Reads the value of each mossy variable, in order, from a mapping signal name → vector."""

    def __init__(self, variables):
        unknown = [v for v in variables if v not in MOSSY_SIGNALS]
        if unknown:
            raise ValueError(f"mossy variables {', '.join(unknown)}: each must name a signal, one of "
                             f"{', '.join(MOSSY_SIGNALS)}")
        self.reads = [MOSSY_SIGNALS[v] for v in variables]
        self.signals = frozenset(sig for sig, _ in self.reads)

    def __call__(self, signals) -> np.ndarray:
        missing = sorted(self.signals - set(signals))
        if missing:
            raise ValueError(f"the mossy fibres read {', '.join(missing)}, which this control law does not provide")
        return np.array([float(np.asarray(signals[sig])[j]) for sig, j in self.reads])


class Cerebellum:
    """The cerebellar network, its codes, one prediction per control cycle, and its teaching.

    The network config's standalone input schedules are removed (the protocol sets MF and IO
    every cycle) and so are the rules' own apply schedules: every change is applied by `step`,
    so `learn=False` freezes all weights.

    Parameters
    ----------
    cfg : NetworkConfig
        Populations MF (assemblies q1, q2, vx, vy), GC, GgC, PC, BC, IO, DCN (assemblies x+, x−,
        y+, y− in any order), a gaussian input `mossy` into MF and an error input `olive` into IO.
    window_ms : int
        SNN steps per control cycle; rates are read over this window.
    dcn_max_hz, v_max : float
        Θ_DCN,max and v_max,j of the decoding (docs/model.md §7), v_max in units of s_ref.
    gated : list of str
        Plastic projections whose changes are applied per postsynaptic cell, gated by that cell's
        olivary partner (PC: IO of the same assembly name; DCN: IO of the same name). A projection
        under the climbing-fibre rule (`models.climbing`) is taught by that rule instead, each
        cycle, whether listed here or not.
    eligibility_cycles : int
        How many cycles a gated synapse's pairings wait for their teaching signal (an eligibility
        trace): the error that reaches the olive now is that of the prediction made this many
        cycles ago, so the pairings of that cycle are the ones it credits. 0: the present cycle's.
    """

    def __init__(self, cfg: NetworkConfig, window_ms: int, *, dcn_max_hz: float, v_max: float,
                 smoothing_cycles: float = 1.0, gated: tuple[str, ...] = ("GC_PC", "IO_DCN"),
                 eligibility_cycles: int = 0, seed: int | None = None, backend: str = "auto"):
        self._check(cfg)
        cfg = cfg.without_schedules(plasticity=True)
        self.cfg, self.window, self.gated = cfg, int(window_ms), list(gated)
        self.dcn_max_hz, self.v_max = dcn_max_hz, v_max
        self.smoothing_cycles = float(smoothing_cycles)
        self._keep = 1.0 - 1.0 / max(smoothing_cycles, 1.0)
        self._dcn_hz: np.ndarray | None = None
        self.net = Network(cfg, seed=seed, backend=backend)
        self.counter = SpikeCounter(self.net)
        self._monitors: tuple = ()
        self.activity = Activity(np.zeros(self.net.N, dtype=np.int64))
        """Every cycle since `clear_rates` (rates, PC–DCN correlation)."""
        self.mossy, self.olive = self.net.drives["mossy"], self.net.drives["olive"]
        self.encode = MossyReader(self.mossy.names)
        self.signals = self.encode.signals
        self._pair_order, self._pair_starts = self._pair_layout()
        self.climbing = {n: self._climbing_fibre(n) for n, p in cfg.projections.items()
                         if p.plasticity is not None and isinstance(cfg.plasticity[p.plasticity], ClimbingFibreRule)}
        """The projections under the climbing-fibre rule (`models.climbing`), applied each cycle."""
        self.gated = [n for n in self.gated if n not in self.climbing]
        self._ungated = [n for n, p in cfg.projections.items()
                         if p.plasticity is not None and n not in gated and n not in self.climbing]
        self.eligibility_cycles = int(eligibility_cycles)
        self._eligible = {n: deque(np.zeros_like(self.net.plasticity_accumulator(n)) for _ in range(self.eligibility_cycles))
                          for n in self.gated}
        posts = {cfg.projections[n].post for n in gated} | ({"PC"} if self.climbing else set())
        self._partner = {pop: self._partners(pop) for pop in posts}
        self.frozen: frozenset[str] = frozenset()
        """Plastic projections whose weights `freeze` has fixed (each learns nothing from then on)."""

    @staticmethod
    def _check(cfg: NetworkConfig) -> None:
        mossy, olive = cfg.inputs.get("mossy"), cfg.inputs.get("olive")
        if not isinstance(mossy, GaussianInput):
            raise ValueError("the cerebellum needs a gaussian input 'mossy' into MF")
        MossyReader(mossy.variables)
        if not isinstance(olive, ErrorInput) or len(olive.dofs) != 2:
            raise ValueError("the cerebellum needs an error input 'olive' with two DOFs")
        for pop in ("PC", "IO", "DCN"):
            names = set(cfg.populations[pop].assemblies) if pop in cfg.populations else set()
            if names != {f"{d}{s}" for d in DOFS for s in "+-"}:
                raise ValueError(f"population {pop} needs assemblies x+, x-, y+, y-")
        cross = {"+": "-", "-": "+"}
        for proj, pre, post, partner in (("IO_PC", "IO", "PC", lambda n: n), ("PC_DCN", "PC", "DCN", lambda n: n[:-1] + cross[n[-1]])):
            p = cfg.projections.get(proj)
            if p is None or p.kind != "o2o" or (p.pre, p.post) != (pre, post):
                raise ValueError(f"the sign chain needs an o2o projection {proj} from {pre} to {post}")
            order_pre, order_post = list(cfg.populations[pre].assemblies), list(cfg.populations[post].assemblies)
            if [partner(n) for n in order_pre] != order_post:
                raise ValueError(f"{proj} must send each {pre} assembly to {post} "
                                 f"{', '.join(partner(n) for n in order_pre)} (docs/cerebellum.md); "
                                 f"{post} lists {', '.join(order_post)}")

    def _climbing_fibre(self, name: str) -> ClimbingFibre:
        proj = self.cfg.projections[name]
        if (proj.pre, proj.post) != ("GC", "PC"):
            raise ValueError(f"projection {name}: the climbing-fibre rule teaches parallel fibres (GC→PC), "
                             f"not {proj.pre}→{proj.post}")
        if proj.sign < 0:
            raise ValueError(f"projection {name}: the climbing-fibre rule needs excitatory parallel fibres "
                             f"(w_init > 0), not {proj.w_init}")
        view = self.net.projections[name]
        return ClimbingFibre(self.cfg.plasticity[proj.plasticity], view.pre_local, view.post_local,
                             self.net.pops["GC"].N, self.window, proj.w_max)

    def _climbing_signal(self) -> np.ndarray:
        """Each Purkinje cell's climbing-fibre signal this cycle: the share of the cells of the
        olive assembly that teaches it (the opponent of its olivary partner, `_partners`; the
        sign chain in `models.climbing`) that fired in the cycle. A complex spike is one event
        however many spikes the olive's burst holds, so the signal counts cells that fired, not
        spikes."""
        cum = np.concatenate(([0], np.cumsum(self.counter.counts > 0)))
        lo, hi = self._partner["PC"][:, 2:].T
        return (cum[hi] - cum[lo]) / np.maximum(hi - lo, 1)

    def _partners(self, pop: str) -> np.ndarray:
        """For each neuron of `pop`, the global index ranges of its olivary partner assembly (same
        name) and of the partner's opponent (same DOF, other sign): columns lo, hi, lo', hi'."""
        io = self.net.pops["IO"].assemblies
        out = np.zeros((self.net.pops[pop].N, 4), dtype=np.int64)
        start = self.net.pops[pop].start
        for name, sl in self.net.pops[pop].assemblies.items():
            opponent = name[:-1] + ("-" if name.endswith("+") else "+")
            out[sl.start - start: sl.stop - start] = (io[name].start, io[name].stop, io[opponent].start, io[opponent].stop)
        return out

    # -- coding -------------------------------------------------------------------------------

    def fit_mossy(self, q: np.ndarray, v_dir: np.ndarray, rng: np.random.Generator, *, iterations: int = 3000) -> None:
        """MF centres of the q and v* assemblies from the SOA on babbling data (docs/model.md §5, §7): q (rad)
        and directions v (unit). Efference-copy assemblies keep their even centres over the range."""
        data = {"q": np.asarray(q, float), "v_star": np.asarray(v_dir, float)}
        for k, (name, (signal, j)) in enumerate(zip(self.mossy.names, self.encode.reads)):
            if signal not in data:
                continue
            column = data[signal][:, j]
            n = len(self.mossy.centres[k])
            lo, hi = (-1.0, 1.0) if signal == "v_star" else (float(column.min()), float(column.max()))
            theta = coding.soa(column, n, rng, iterations=iterations, lo=lo, hi=hi)
            self.mossy.set_coding(name, theta, coding.spacing_sigma(theta))

    # -- one control cycle --------------------------------------------------------------------

    def step(self, signals, error: np.ndarray | None = None, *, learn: bool = True) -> np.ndarray:
        """Run one control cycle with MF encoding `signals` (`MOSSY_SIGNALS`) and IO driven by
        `error` (per DOF, units of s_ref; None: no teaching signal); apply plasticity; return ṽ."""
        self.mossy.set(self.encode(signals))
        self.olive.set(np.zeros(2) if error is None else error)
        self.counter.reset()
        self.net.run(self.window, (self.counter, *self._monitors))
        self.activity.counts += self.counter.counts
        self.activity.steps += self.window
        self.activity.pairs.append(self._partner_counts())
        for cf in self.climbing.values():
            cf.observe(self.counter.counts[self.net.pops["GC"].slice])
        if learn:
            self._learn()
        else:
            self.net.apply_plasticity(0.0)
        return self.decode()

    def freeze(self, *projections: str) -> None:
        """Fix the weights of these plastic projections from now on, the rest learning as before:
        a lesion of one site of plasticity made mid-experiment (the adaptation experiment's "PF
        frozen at onset"), where `models.lesions` freezes it from the start."""
        plastic = set(self.gated) | set(self._ungated) | set(self.climbing)
        unknown = [n for n in projections if n not in plastic]
        if unknown:
            raise ValueError(f"cannot freeze {', '.join(unknown)}: not a plastic projection of this cerebellum "
                             f"(plastic: {', '.join(sorted(plastic)) or 'none'})")
        self.frozen = self.frozen | frozenset(projections)

    def _learn(self) -> None:
        """Apply the cycle's STDP: each gated cell's changes × +1 if its climbing fibre (IO partner)
        fired this cycle, × −1 if its opponent's did (push-pull: the opponent's PF depress), else
        discarded; ungated plastic projections with no schedule of their own × 1. A frozen
        projection's pairings are discarded (× 0)."""
        cum = np.concatenate(([0], np.cumsum(self.counter.counts)))
        if self.frozen:
            self.net.apply_plasticity(0.0, sorted(self.frozen))
        for name in self.gated:
            if name in self.frozen:
                continue
            lo, hi, olo, ohi = self._partner[self.cfg.projections[name].post].T
            reward = (cum[hi] - cum[lo] > 0).astype(float) - (cum[ohi] - cum[olo] > 0).astype(float)
            if self.eligibility_cycles:
                acc, waiting = self.net.plasticity_accumulator(name), self._eligible[name]
                waiting.append(acc.copy())
                acc[:] = waiting.popleft()
            self.net.apply_plasticity(reward, [name])
        ungated = [n for n in self._ungated if n not in self.frozen]
        if ungated:
            self.net.apply_plasticity(1.0, ungated)
        if self.climbing:
            signal = self._climbing_signal()
            for name, cf in self.climbing.items():
                if name not in self.frozen:
                    cf.apply(self.net.weights(name), signal)

    def decode(self) -> np.ndarray:
        """ṽ_j = (Σ Θ_DCN+,j − Σ Θ_DCN−,j) / (Θ_max · n_DCN) · v_max (docs/model.md §7).

        Θ is the DCN rate over the last cycle, or with `smoothing_cycles` > 1 an exponential
        average over about that many cycles: three DCN per assembly fire only a few spikes in one
        33 ms cycle, so a single cycle's rate is coarse.
        """
        dcn = self.net.pops["DCN"]
        now = self.counter.counts[dcn.slice] * (1000.0 / max(self.counter.steps, 1))
        self._dcn_hz = now if self._dcn_hz is None else self._keep * self._dcn_hz + (1.0 - self._keep) * now
        out = np.empty(2)
        for j, d in enumerate(DOFS):
            plus, minus = (slice(s.start - dcn.start, s.stop - dcn.start) for s in (dcn.assemblies[f"{d}+"], dcn.assemblies[f"{d}-"]))
            n = plus.stop - plus.start
            out[j] = (self._dcn_hz[plus].sum() - self._dcn_hz[minus].sum()) / (self.dcn_max_hz * n) * self.v_max
        return out

    def reset_state(self) -> None:
        """Back to rest between reaches: network state, the smoothed DCN rates and the pairings
        waiting for their teaching signal; weights are kept."""
        self.net.reset_state()
        self._dcn_hz = None
        for cf in self.climbing.values():
            cf.reset()
        for waiting in self._eligible.values():
            for acc in waiting:
                acc[:] = 0.0

    def record_with(self, *monitors) -> None:
        """Hand every cycle's spikes also to these monitors (e.g. an MCAP recorder)."""
        self._monitors = monitors

    def rates_hz(self, pop: str) -> np.ndarray:
        """Rates of a population over the last cycle (Hz)."""
        return self.counter.rates_hz(pop)

    def mean_rates(self) -> dict[str, dict[str, float]]:
        """Per population, mean and max neuron rate and active share (Hz) over every cycle since
        `clear_rates` (`activity.seconds` of network time)."""
        return self.activity.mean_rates(self.net.pops)

    def clear_rates(self) -> None:
        """Start a new tally (`activity`)."""
        self.activity = Activity(np.zeros(self.net.N, dtype=np.int64))

    def _partner_counts(self) -> np.ndarray:
        """This cycle's spike counts of each PC assembly and of the DCN assembly it inhibits
        (PC→DCN is one-to-one in crossed order: PC x+ → DCN x−), as a (2, 4) array."""
        return np.add.reduceat(self.counter.counts[self._pair_order], self._pair_starts).reshape(2, 4)

    def _pair_layout(self) -> tuple[np.ndarray, np.ndarray]:
        """Neuron indices of the PC assemblies x+, x−, y+, y− and then of the DCN assemblies they
        inhibit (crossed), with where each group starts: one `reduceat` per cycle sums them."""
        pc, dcn = self.net.pops["PC"], self.net.pops["DCN"]
        cross = {"+": "-", "-": "+"}
        names = [f"{d}{s}" for d in DOFS for s in "+-"]
        groups = [np.arange(pc.assemblies[n].start, pc.assemblies[n].stop) for n in names]
        groups += [np.arange(dcn.assemblies[n[:-1] + cross[n[-1]]].start, dcn.assemblies[n[:-1] + cross[n[-1]]].stop)
                   for n in names]
        starts = np.cumsum([0] + [len(g) for g in groups[:-1]])
        return np.concatenate(groups), starts

    def pc_dcn_correlation(self) -> dict:
        """`Activity.pc_dcn_correlation` over every cycle since `clear_rates`."""
        return self.activity.pc_dcn_correlation()

    # -- state --------------------------------------------------------------------------------

    def save(self, path: str | Path) -> None:
        arrays = {"w": self.net.w}
        for k, name in enumerate(self.mossy.names):
            arrays[f"mossy/{name}/centres"] = self.mossy.centres[k]
            arrays[f"mossy/{name}/sigma"] = self.mossy.sigmas[k]
        np.savez(path, **arrays)

    def load(self, path: str | Path) -> None:
        with np.load(path) as data:
            if data["w"].shape != self.net.w.shape:
                raise ValueError(f"{path}: {data['w'].size} weights, this cerebellum has {self.net.w.size}")
            self.net.w[:] = data["w"]
        self.load_coding(path)

    def load_coding(self, path: str | Path) -> None:
        """The mossy fibres' coding (each assembly's centres and widths) of a saved cerebellum, its
        weights left as they are."""
        with np.load(path) as data:
            for name in self.mossy.names:
                self.mossy.set_coding(name, data[f"mossy/{name}/centres"], data[f"mossy/{name}/sigma"])


class LesionedCerebellum:
    """The cerebellum with its output cut, as after a lesion of the deep nuclei: ṽ ≡ 0 and
    nothing is learnt. In a Smith predictor it leaves the error path alone, v̂ = 2v* − F(e) with
    e = v: the control that shows what the cerebellum's own prediction adds."""

    signals = frozenset()

    def step(self, signals, error: np.ndarray | None = None, *, learn: bool = True) -> np.ndarray:
        return np.zeros(2)

    def reset_state(self) -> None:
        pass
