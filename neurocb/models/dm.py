"""The differential-mapping SNN (DM): a motor-cortex-like map u = f(q, v) (docs/model.md §6).

Input assemblies encode the joint angles q and the unit Cartesian direction v; output assemblies
encode joint velocities q̇. During training a teacher current drives the output layer with the
q̇ the arm actually had, and symmetric STDP on the all-to-all input → output synapses associates
the two layers; nothing else (no least squares, no Jacobian) enters the model. In control the
teacher is silent, q and v* are encoded, and q̇ is decoded as the centre of mass of the output
rates over one window (docs/model.md §5), optionally after lowering each assembly's rates by a fraction of
its peak (`decode_threshold`, the "central neuron" reading).

Units: the map is learnt per unit Cartesian speed. A babbling sample with camera velocity v and
joint velocity q̇ is presented as direction v/‖v‖ with target q̇·s_ref/‖v‖, so the decoded q̇ is
the joint velocity that moves the tracked point at `reference_speed_m_s` (s_ref) along v.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from ..config.dm import DMConfig, POPULATIONS
from ..snn import Network, SpikeCounter
from ..snn import coding


@dataclass
class Samples:
    """Training samples for DM: joint angles (rad), unit directions, target q̇ (rad/s)."""

    q: np.ndarray
    v: np.ndarray
    qdot: np.ndarray

    def __len__(self) -> int:
        return len(self.q)


def samples_from_babbling(q: np.ndarray, qdot: np.ndarray, v: np.ndarray, *, dead_time_cycles: int,
                          reference_speed_m_s: float, min_speed_m_s: float) -> Samples:
    """Pair what the arm did with what the camera saw of it, per control cycle.

    The camera velocity observed at cycle t + τ was captured at the end of cycle t (the world's
    dead time τ), when the encoders read (q_t, q̇_t); the pairs are aligned by that known latency.
    Cycles slower than `min_speed_m_s` carry no usable direction and are dropped.
    """
    tau = int(dead_time_cycles)
    q, qdot = np.asarray(q, float)[: len(q) - tau], np.asarray(qdot, float)[: len(qdot) - tau]
    v = np.asarray(v, float)[tau:]
    speed = np.linalg.norm(v, axis=1)
    keep = speed > max(min_speed_m_s, 1e-12)
    scale = reference_speed_m_s / speed[keep]
    return Samples(q[keep], v[keep] / speed[keep, None], qdot[keep] * scale[:, None])


class DM:
    """The DM network with its population codes; trainable and usable as a controller."""

    def __init__(self, cfg: DMConfig, q_ranges_rad: np.ndarray, window_ms: int, *, seed: int | None = None,
                 backend: str = "auto"):
        self.cfg = cfg
        self.window = int(cfg.window_ms or window_ms)
        self.net = Network(cfg.network, seed=seed, backend=backend)
        self.net.plastic = False
        self.counter = SpikeCounter(self.net)
        self.drives = {name: self.net.drives[name] for name in ("joint_angles", "velocity", "teacher")}
        self.teacher_i_max = self.drives["teacher"].i_max
        plastic = [n for n, p in cfg.network.projections.items() if p.plasticity is not None]
        self._excitatory = [n for n in plastic if cfg.network.projections[n].w_init > 0]
        self._inhibitory = [n for n in plastic if cfg.network.projections[n].w_init < 0]
        for k, (lo, hi) in enumerate(np.asarray(q_ranges_rad, float)):
            self._code("joint_angles", k, coding.even_centres(lo, hi, self._size("q", k)))
        for k in range(2):
            self._code("velocity", k, coding.even_centres(-1.0, 1.0, self._size("v", k)))
            self._code("teacher", k, self.drives["teacher"].centres[k])

    def _size(self, pop: str, k: int) -> int:
        sl = self.net.pops[pop].assemblies[POPULATIONS[pop][k]]
        return sl.stop - sl.start

    def _code(self, drive: str, k: int, centres: np.ndarray) -> None:
        d = self.drives[drive]
        width = self.cfg.sigma_spacings
        if drive == "teacher" and self.cfg.teacher_sigma_spacings is not None:
            width = self.cfg.teacher_sigma_spacings
        d.set_coding(d.names[k], centres, width * coding.spacing_sigma(centres))

    def centres(self, drive: str) -> list[np.ndarray]:
        """Preferred values of each assembly of an input (`joint_angles`, `velocity`, `teacher`)."""
        return [c.copy() for c in self.drives[drive].centres]

    def fit_coding(self, samples: Samples, rng: np.random.Generator) -> None:
        """Place the q centres by the SOA on the data (if enabled) and span the q̇ code over the
        data's range, widened by `qdot_margin` so targets are not decoded at the biased ends."""
        soa = self.cfg.soa
        if soa.enabled:
            for k in range(samples.q.shape[1]):
                lo, hi = self.drives["joint_angles"].centres[k][[0, -1]]
                theta = coding.soa(samples.q[:, k], self._size("q", k), rng, iterations=soa.iterations,
                                   rho0=soa.rho0, theta0=soa.theta0, lo=lo, hi=hi)
                self._code("joint_angles", k, theta)
        margin = self.cfg.training.qdot_margin
        for k in range(samples.qdot.shape[1]):
            tail = self.cfg.training.qdot_percentile
            lo, hi = np.percentile(samples.qdot[:, k], [tail, 100.0 - tail])
            pad = margin * (hi - lo)
            self._code("teacher", k, coding.even_centres(lo - pad, hi + pad, self._size("qdot", k)))

    def train(self, samples: Samples, rng: np.random.Generator,
              progress: Callable[[int], None] | None = None) -> None:
        """Teacher-driven STDP over the samples, `epochs` times (docs/model.md §6), contrastive if configured.

        Rewards are signed per synapse type: a taught window strengthens excitation and weakens
        inhibition where input and output fire together; a free window does the reverse. During
        taught windows every output neuron also gets −`teacher_surround`, so the taught pattern is
        the teacher's bump alone and the pair of windows is a delta rule (docs/dm.md).
        """
        training = self.cfg.training
        total = training.epochs * len(samples)
        self.net.plastic = True
        try:
            self._train(samples, rng, progress, training, total)
        finally:
            self.net.plastic = False
        self._teach(None)

    def _train(self, samples, rng, progress, training, total) -> None:
        done = 0
        for _ in range(training.epochs):
            order = rng.permutation(len(samples)) if training.shuffle else np.arange(len(samples))
            for i in order:
                lr = training.learning_rate * (1.0 - (1.0 - training.final_learning_fraction) * done / max(total, 1))
                done += 1
                self.drives["joint_angles"].set(samples.q[i])
                self.drives["velocity"].set(samples.v[i])
                self._teach(samples.qdot[i])
                self.net.run(self.window)
                self._apply(lr)
                if training.contrastive:
                    self._teach(None)
                    self.net.run(self.window)
                    self._apply(-lr)
                if progress is not None:
                    progress(1)

    def _teach(self, qdot: np.ndarray | None) -> None:
        teacher = self.drives["teacher"]
        teacher.i_max = 0.0 if qdot is None else self.teacher_i_max
        teacher.set(np.zeros(2) if qdot is None else qdot)
        if qdot is not None and self.cfg.training.teacher_surround:
            teacher.current -= self.cfg.training.teacher_surround

    def _apply(self, reward: float) -> None:
        self.net.apply_plasticity(reward, self._excitatory)
        self.net.apply_plasticity(-reward, self._inhibitory)

    def command(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """u = f(q, v): run one window with q and the direction v encoded; decode q̇ (rad/s).

        Outside `train` the network does not pair spikes for STDP: a command changes nothing
        that is learnt.

        `v` need not be a unit vector: it is normalised, and the decoded q̇ scaled by ‖v‖, so the
        command asks for ‖v‖·s_ref m/s. A silent output assembly decodes to 0.
        """
        v = np.asarray(v, float)
        speed = float(np.linalg.norm(v))
        self._teach(None)
        self.drives["joint_angles"].set(q)
        self.drives["velocity"].set(v / speed if speed > 0 else v)
        self.counter.reset()
        self.net.run(self.window, (self.counter,))
        rates = self.counter.rates_hz("qdot")
        out = np.empty(2)
        for k, name in enumerate(POPULATIONS["qdot"]):
            sl = self.net.pops["qdot"].assemblies[name]
            local = slice(sl.start - self.net.pops["qdot"].start, sl.stop - self.net.pops["qdot"].start)
            r = rates[local]
            if self.cfg.decode_threshold > 0 and r.size:
                r = np.maximum(r - self.cfg.decode_threshold * r.max(), 0.0)
            out[k] = coding.decode(r, self.drives["teacher"].centres[k], default=0.0)
        return out * speed

    def output_rates_hz(self) -> np.ndarray:
        """Rates of the output layer over the last command window (Hz)."""
        return self.counter.rates_hz("qdot")

    def save(self, path: str | Path) -> None:
        """Trained state: weights and the centres/widths of every code."""
        arrays = {"w": self.net.w}
        for name, d in self.drives.items():
            for k in range(len(d.names)):
                arrays[f"{name}/{k}/centres"] = d.centres[k]
                arrays[f"{name}/{k}/sigma"] = d.sigmas[k]
        np.savez(path, **arrays)

    def load(self, path: str | Path) -> None:
        """Restore a state written by `save` into this (identically configured) DM."""
        with np.load(path) as data:
            if data["w"].shape != self.net.w.shape:
                raise ValueError(f"{path}: {data['w'].size} weights, this DM has {self.net.w.size}")
            self.net.w[:] = data["w"]
            for name, d in self.drives.items():
                for k in range(len(d.names)):
                    d.set_coding(d.names[k], data[f"{name}/{k}/centres"], data[f"{name}/{k}/sigma"])
        self._teach(None)
