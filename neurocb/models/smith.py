"""The Smith predictor around DM: the cerebellum's forward prediction corrects what DM is fed,
making up for the loop's dead time (docs/cerebellum.md, "Control laws").

Velocities are in units of DM's reference speed s_ref. Per control cycle t, both laws compare the
prediction that has just matured with what the camera senses, e(t) = v(t) − ṽ(t − τ), teach the
olive with the raw e, and let e into v̌ through an optional first-order filter F (the robustness
filter of the "filtered Smith predictor", Normey-Rico & Camacho). They differ in what the forward
model predicts and what DM is fed:

- `PaperLaw` (`control_law: paper`, the paper's equations literally): ṽ(t+τ) = CB(q, v*) is made
  before the command, v̌ = ṽ(t+τ) + F(e), v̂ = 2·v* − v̌. With ṽ a function of (q, v*) this has the
  lesion's fixed point, and what is left of the loop is a delayed feedback of the sensed velocity.
- `ClassicalLaw` (`control_law: smith`): a classical Smith predictor around a primary controller
  with feed-forward, integral and proportional action. The forward model sees the efference copy
  of the command (v̂, and/or DM's output u): ṽ(t) = CB(q, v*, v̂(t), u(t)) predicts the velocity
  the camera will sense τ cycles after the command. Then v̌(t) = ṽ(t−1) + F(e)(t) is the predicted
  present response with the model's mismatch added back, g = v* − v̌(t), and
      I(t) = I(t−1) + k·g,   v̂(t) = v* + I(t) + K_p·g.
  A perfect model takes the dead time out of the loop (the controller sees the undelayed
  response); with the model cut both gains act on the delayed sensed velocity, and the loop slows
  down or rings as the dead time grows (`classical_loop_pole_radius`). The same predictions in
  flight also give the present point (`ClassicalLaw.present_point`), from which v* is aimed.
"""

from __future__ import annotations

import functools
from collections import deque
from typing import Mapping, Protocol

import numpy as np

SIGNALS = ("q", "v_star", "v_hat", "u")
"""What a forward model may be fed each cycle: joint angles q (rad), the desired direction v*, the
command fed to DM v̂ (both units of s_ref) and DM's joint-velocity output u (rad/s)."""

BEFORE_COMMAND = frozenset({"q", "v_star"})
"""The signals that exist before the cycle's command is made (all the paper's law can use)."""


class ForwardModel(Protocol):
    """What the predictor needs of a cerebellum (`models.cerebellum.Cerebellum`, the
    `LesionedCerebellum` control, or an ideal model of `models.ideal`): one prediction per cycle
    from the signals it reads, taught by the error, and a reset."""

    signals: frozenset[str]

    def step(self, signals: Mapping[str, np.ndarray], error: np.ndarray | None = None, *,
             learn: bool = True) -> np.ndarray: ...

    def reset_state(self) -> None: ...


class LoopDesignError(ValueError):
    """No gain satisfies a control law's design rule at this latency (set the gains by hand)."""

    field: tuple[str, ...] = ("cb", "control_law")
    """The experiment field to change."""


MAX_LATENCY_CYCLES = 30
"""Longest loop latency the laws are designed for: 1 s at 30 fps, longer than any reach takes to
start moving. The design's companion matrices grow with the latency (L × L; 3 s to search at 30
cycles, hours at 1000), and no gain settles the lesioned loop beyond about 9 cycles anyway."""


class LatencyTooLong(LoopDesignError):
    """The loop latency is beyond `MAX_LATENCY_CYCLES`: a robot setting, not a gain, to change."""

    field = ("robot", "sensors", "dead_time_cycles")


def e_pred_deg(predicted: np.ndarray, sensed: np.ndarray) -> float:
    """e_pred = |arccos(ṽ·v / (‖ṽ‖‖v‖))| in degrees (docs/model.md §8); NaN if either is zero."""
    n = np.linalg.norm(predicted) * np.linalg.norm(sensed)
    if n == 0:
        return float("nan")
    return float(np.degrees(np.arccos(np.clip(predicted @ sensed / n, -1.0, 1.0))))


def error_loop_pole_radius(gain: float, latency_cycles: int, error_filter_cycles: float = 1.0) -> float:
    """Largest pole modulus of the paper's law's error path, linearised: how fast its transients die.

    With the prediction steady (or the cerebellum lesioned), the sensed velocity is DM's gain A
    times v̂ a latency L earlier, F moves 1/N of the way towards e each cycle, and v̂ = 2v* − F:
    F(t) = (1 − 1/N)·F(t−1) − (A/N)·F(t−L), whose characteristic polynomial is
    z^L − (1 − 1/N)·z^(L−1) + A/N. Modulus ≥ 1: the loop oscillates without decaying; without the
    filter (N = 1) the poles lie at |z| = A^(1/L), next to the unit circle (docs/cerebellum.md).
    The loop's real latency is smeared (servo, a 4-frame camera velocity), so L as a pure delay
    is an approximation: read the result to about two decimals.
    """
    if int(latency_cycles) < 1:
        raise ValueError(f"the loop latency must be at least 1 cycle, got {latency_cycles}")
    g = 1.0 / max(float(error_filter_cycles), 1.0)
    coeffs = np.zeros(int(latency_cycles) + 1)
    coeffs[0], coeffs[1] = 1.0, -(1.0 - g)
    coeffs[-1] += g * gain
    return float(np.abs(np.roots(coeffs)).max())


def _classical_polynomials(gain, model_gain, latency_cycles: int, integral_gain, proportional_gain, alpha):
    """Coefficients (highest power first, monic) of `ClassicalLaw`'s characteristic polynomial,
    broadcast over arrays of plant gains A, model gains Â and the two controller gains:
        (z − (1 − α))·z^(L−2)·[z² − (1 − (K_p + k)·Â)·z − K_p·Â] + α·(A − Â)·((K_p + k)·z − K_p)."""
    L = int(latency_cycles)
    if L < 2:
        raise LoopDesignError(f"the classical law's loop analysis needs a latency of at least 2 cycles, got "
                              f"{latency_cycles}: set cb.integral_gain and cb.error_filter_cycles")
    A, Ah, k, kp = np.broadcast_arrays(*(np.asarray(x, complex) for x in (gain, model_gain, integral_gain,
                                                                       proportional_gain)))
    b = 1.0 - alpha
    c1, c0 = (kp + k) * Ah - 1.0, -kp * Ah
    coeffs = np.zeros(A.shape + (L + 2,), complex)
    coeffs[..., 0] = 1.0
    coeffs[..., 1] = c1 - b
    coeffs[..., 2] = c0 - b * c1
    coeffs[..., 3] = -b * c0
    coeffs[..., L] += alpha * (A - Ah) * (kp + k)
    coeffs[..., L + 1] -= alpha * (A - Ah) * kp
    return coeffs


def _largest_root_moduli(coeffs: np.ndarray) -> np.ndarray:
    """The largest root modulus of each monic polynomial (last axis, highest power first), from the
    eigenvalues of its companion matrix (batched, unlike `np.roots`)."""
    n = coeffs.shape[-1] - 1
    companion = np.zeros(coeffs.shape[:-1] + (n, n), complex)
    companion[..., 0, :] = -coeffs[..., 1:]
    companion[..., np.arange(1, n), np.arange(n - 1)] = 1.0
    return np.abs(np.linalg.eigvals(companion)).max(axis=-1)


def classical_loop_pole_radius(gain: complex, latency_cycles: int, integral_gain: float, *,
                               model_gain: complex, error_filter_cycles: float = 1.0,
                               proportional_gain: float = 0.0) -> float:
    """Largest pole modulus of `ClassicalLaw`'s loop, linearised around a plant v(t) = A·v̂(t − L)
    and a model ṽ(t) = Â·v̂(t) that matures after L cycles (Â = A: a perfect model, Â = 0: the lesion).

    A 2-D map that scales by a and rotates by φ has eigenvalues a·e^(±iφ), so a complex `gain`
    covers DM's direction errors. With I the integral, α = 1/N the filter's step, k and K_p the
    integral and proportional gains and g = v* − v̌:
        e(t) = (A − Â)·v̂(t−L),   f(t) = (1−α)·f(t−1) + α·e(t),   v̌(t) = Â·v̂(t−1) + f(t),
        I(t) = I(t−1) + k·g(t),  v̂(t) = v* + I(t) + K_p·g(t),
    whose characteristic polynomial is (`_classical_polynomials`)
        (z − (1 − α))·z^(L−2)·[z² − (1 − (K_p + k)·Â)·z − K_p·Â] + α·(A − Â)·((K_p + k)·z − K_p).
    A perfect model leaves the delay-free roots of the bracket (1 − kA without K_p) and 1 − α;
    with the lesion both gains act on the L-cycle-old velocity, and the roots move out towards the
    unit circle as L grows.
    """
    alpha = 1.0 / max(float(error_filter_cycles), 1.0)
    coeffs = _classical_polynomials(gain, model_gain, latency_cycles, integral_gain, proportional_gain, alpha)
    return float(_largest_root_moduli(coeffs))


DESIGN_GAINS = (0.5, 0.7, 0.85, 1.0, 1.2)
"""DM's gains (sensed speed over asked speed) the loop analyses design over: DM's map check
measures ≈ 0.9 (docs/dm.md); the range allows for poses and directions it does worse in."""


def _design_plants(gains, rotation_deg: float) -> np.ndarray:
    """DM's design gains, each unrotated and rotated by `rotation_deg`: a rotation by −φ has the
    conjugate polynomial of +φ's, with the same root moduli, so it need not be counted twice."""
    return np.array([g * np.exp(1j * np.deg2rad(r)) for g in gains for r in (0.0, abs(rotation_deg))])


def _worst_over_plants(latency_cycles: int, integral_gain, proportional_gain, alpha: float, plants) -> dict:
    """Worst pole modulus over `plants` (last axis) for arrays of gains, model perfect and cut.
    With a perfect model the polynomial factors: the filter's root 1 − α, zeros and the bracket's
    quadratic, solved in closed form; the lesioned one is solved numerically."""
    k = np.asarray(integral_gain, float)[..., None]
    kp = np.asarray(proportional_gain, float)[..., None]
    b1, b0 = (kp + k) * plants - 1.0, -kp * plants
    disc = np.sqrt(b1 * b1 - 4.0 * b0 + 0j)
    quadratic = np.maximum(np.abs((-b1 + disc) / 2.0), np.abs((-b1 - disc) / 2.0))
    perfect = np.maximum(quadratic, abs(1.0 - alpha)).max(axis=-1)
    coeffs = _classical_polynomials(plants, 0.0, latency_cycles, k, kp, alpha)
    return {"perfect": perfect, "lesioned": _largest_root_moduli(coeffs).max(axis=-1)}


def classical_worst_poles(latency_cycles: int, integral_gain: float, error_filter_cycles: float = 1.0, *,
                          proportional_gain: float = 0.0, gains=DESIGN_GAINS, rotation_deg: float = 20.0) -> dict:
    """The worst pole modulus of `ClassicalLaw`'s loop over DM's gains, each also rotated by
    ±`rotation_deg`, with a perfect model (`perfect`) and with the model cut (`lesioned`)."""
    alpha = 1.0 / max(float(error_filter_cycles), 1.0)
    worst = _worst_over_plants(latency_cycles, integral_gain, proportional_gain, alpha,
                               _design_plants(gains, rotation_deg))
    return {name: float(value) for name, value in worst.items()}


INTEGRAL_GAINS = tuple(np.round(np.arange(0.01, 1.001, 0.01), 2))
PROPORTIONAL_GAINS = tuple(np.round(np.arange(0.0, 1.001, 0.05), 2))


@functools.lru_cache(maxsize=64)
def choose_classical_gains(latency_cycles: int, *, lesion_radius: float = 0.95, gains=DESIGN_GAINS,
                           rotation_deg: float = 20.0, integral_gains=INTEGRAL_GAINS,
                           proportional_gains=PROPORTIONAL_GAINS, filter_cycles=(1.0, 2.0, 4.0, 8.0)) -> dict:
    """The integral gain k, proportional gain K_p and error filter N of `ClassicalLaw` from its
    linearised loop: the fastest design with a perfect model (smallest worst pole modulus,
    `classical_worst_poles`) among those whose loop *with the model cut* still settles, its worst
    pole modulus ≤ `lesion_radius` (0.95: a transient falls to 1/e within 20 cycles, a third of a
    reach). The lesion bounds the gains; nothing here looks at the radial figures. Ties go to the
    smaller K_p, then the smaller k."""
    plants = _design_plants(gains, rotation_deg)
    kp, k = np.meshgrid(np.asarray(proportional_gains, float), np.asarray(integral_gains, float), indexing="ij")
    k, kp = k.ravel(), kp.ravel()
    boldest = plants[np.argmax(np.abs(plants) + np.abs(np.angle(plants)))][None]
    best = None
    for n in filter_cycles:
        alpha = 1.0 / max(float(n), 1.0)
        # A design one plant already unsettles cannot pass over all of them: screen with the
        # largest, most rotated gain first, then check the survivors over every plant.
        screened = _worst_over_plants(latency_cycles, k, kp, alpha, boldest)["lesioned"] <= lesion_radius
        if not screened.any():
            continue
        worst = _worst_over_plants(latency_cycles, k[screened], kp[screened], alpha, plants)
        allowed = worst["lesioned"] <= lesion_radius
        if not allowed.any():
            continue
        perfect = np.where(allowed, worst["perfect"], np.inf)
        i = int(np.argmin(perfect))
        if best is None or perfect[i] < best["perfect"] - 1e-9:
            best = {"integral_gain": float(k[screened][i]), "proportional_gain": float(kp[screened][i]),
                    "error_filter_cycles": float(n), "perfect": float(worst["perfect"][i]),
                    "lesioned": float(worst["lesioned"][i])}
    if best is None:
        raise LoopDesignError(f"no integral gain keeps the lesioned loop's poles within {lesion_radius} at a "
                              f"latency of {latency_cycles} cycles: set cb.integral_gain and cb.error_filter_cycles")
    return best


def choose_paper_filter(latency_cycles: int, gains=DESIGN_GAINS, longest: int = 40) -> int:
    """The paper's law's error filter N (cycles): the one whose worst pole modulus over DM's gains
    (`error_loop_pole_radius`) is smallest."""
    return min(range(1, longest + 1), key=lambda m: max(error_loop_pole_radius(a, latency_cycles, m) for a in gains))


class SmithPredictor:
    """What both laws share: the predictions in flight, the error and its filter, and records of
    each cycle (e_pred, the error, the prediction made and the velocity sensed).

    `tau` (≥ 1) is how many cycles a prediction waits before it is compared with the sensed velocity;
    `error_filter_cycles` is F's time constant in cycles (1: no filter).
    """

    def __init__(self, cerebellum: ForwardModel, tau: int, reference_speed_m_s: float,
                 learn: bool = True, error_filter_cycles: float = 1.0):
        if int(tau) < 1:
            raise ValueError(f"the prediction delay must be ≥ 1 cycle (a prediction is compared with a later "
                             f"sensed velocity), got {tau}")
        self.cb, self.tau, self.s_ref, self.learn = cerebellum, int(tau), reference_speed_m_s, learn
        self.alpha = 1.0 / max(float(error_filter_cycles), 1.0)
        self.reset()

    def reset(self) -> None:
        """A new reach from rest: no predictions in flight, nothing moving, new records."""
        self._in_flight = deque([np.zeros(2)] * self.tau, maxlen=self.tau + 1)
        self._filtered = np.zeros(2)
        self._error = np.zeros(2)
        self.cb.reset_state()
        self.go_on()

    def go_on(self) -> None:
        """A new reach that goes on from the last one with the arm still moving: new records and
        the law's per-target state (`ClassicalLaw.go_on`), while the predictions in flight, the
        error and the cerebellum's state carry on (resetting them would compare the motion already
        under way with no prediction, a false error for τ cycles)."""
        self.e_pred: list[float] = []
        self.errors: list[np.ndarray] = []
        self.predictions: list[np.ndarray] = []
        self.sensed: list[np.ndarray] = []
        self.inputs: list[dict[str, np.ndarray]] = []

    def _compare(self, obs) -> np.ndarray:
        """e(t) = v(t) − ṽ(t − τ): update the filter and the records; return the raw error."""
        sensed = np.asarray(obs.v, float) / self.s_ref
        due = self._in_flight[0]
        error = sensed - due
        self._filtered = self._filtered + self.alpha * (error - self._filtered)
        self.e_pred.append(e_pred_deg(due, sensed))
        self.errors.append(error)
        self.sensed.append(sensed)
        self._error = error
        return error

    def _predict(self, signals: Mapping[str, np.ndarray]) -> np.ndarray:
        self.inputs.append(signals)
        predicted = np.asarray(self.cb.step(signals, self._error, learn=self.learn), float)
        self._in_flight.append(predicted)
        if len(self._in_flight) > self.tau:
            self._in_flight.popleft()
        self.predictions.append(predicted)
        return predicted

    def present_point(self, obs) -> np.ndarray:
        """Where the controller takes the tracked point to be now: the seen point (this base)."""
        return np.asarray(obs.x, float)

    def correct(self, obs, v_star: np.ndarray) -> np.ndarray:
        """v̂ for this cycle from the observation (q, sensed v) and the desired direction v*."""
        raise NotImplementedError

    def efference(self, q: np.ndarray, v_star: np.ndarray, v_hat: np.ndarray, u: np.ndarray) -> None:
        """The cycle's command, once DM has made it (what a law that models the command reads)."""


class PaperLaw(SmithPredictor):
    """v̂ = 2·v* − (ṽ(t+τ) + F(e)), ṽ(t+τ) = CB(q, v*) made before the command."""

    def __init__(self, cerebellum: ForwardModel, *args, **kw):
        extra = set(getattr(cerebellum, "signals", BEFORE_COMMAND)) - BEFORE_COMMAND
        if extra:
            raise ValueError(f"control_law 'paper' predicts before the command exists, so its forward model "
                             f"can read only q and v_star, not {', '.join(sorted(extra))}: use control_law 'smith'")
        super().__init__(cerebellum, *args, **kw)

    def correct(self, obs, v_star: np.ndarray) -> np.ndarray:
        self._compare(obs)
        v_star = np.asarray(v_star, float)
        predicted = self._predict({"q": np.asarray(obs.q, float), "v_star": v_star})
        return 2.0 * v_star - (predicted + self._filtered)


class ClassicalLaw(SmithPredictor):
    """v̂ = v* + I + K_p·g, I += k·g, g = v* − v̌, v̌ = ṽ(t−1) + F(e): the forward model predicts the
    response to the command in flight (module docstring; gains from `choose_classical_gains`);
    with a position lead it also gives the present point v* is aimed from."""

    def __init__(self, cerebellum: ForwardModel, tau: int, reference_speed_m_s: float, *,
                 integral_gain: float, proportional_gain: float = 0.0, position_lead_cycles: int = 0, cycle_s: float = 0.0, **kw):
        if integral_gain <= 0:
            raise ValueError(f"the integral gain must be > 0, got {integral_gain}")
        if not 0 <= int(position_lead_cycles) <= int(tau):
            raise ValueError(f"the position lead must lie within the prediction delay (0..{tau} cycles), "
                             f"got {position_lead_cycles}")
        if position_lead_cycles and cycle_s <= 0:
            raise ValueError(f"a position lead needs the control cycle's length in seconds, got cycle_s={cycle_s}")
        self.k, self.kp = float(integral_gain), float(proportional_gain)
        self.lead, self.cycle_s = int(position_lead_cycles), float(cycle_s)
        super().__init__(cerebellum, tau, reference_speed_m_s, **kw)

    def present_point(self, obs) -> np.ndarray:
        """The seen point plus the displacement the camera has not shown yet: the predictions of
        the velocity over the last `lead` cycles in flight (the newest ones), in metres. With the
        model cut this is the seen point itself."""
        x = np.asarray(obs.x, float)
        if not self.lead:
            return x
        unseen = np.sum(list(self._in_flight)[-self.lead:], axis=0)
        return x + unseen * self.s_ref * self.cycle_s

    def go_on(self) -> None:
        """`SmithPredictor.go_on`, and the integral, the primary controller's correction of the
        direction asked for, afresh for the new target's direction (carried over ten targets it
        winds up: docs/cerebellum.md, "Chained reaches")."""
        super().go_on()
        self._integral = np.zeros(2)

    def correct(self, obs, v_star: np.ndarray) -> np.ndarray:
        self._compare(obs)
        v_star = np.asarray(v_star, float)
        v_check = self._in_flight[-1] + self._filtered
        gap = v_star - v_check
        self._integral = self._integral + self.k * gap
        return v_star + self._integral + self.kp * gap

    def efference(self, q, v_star, v_hat, u) -> None:
        self._predict({"q": np.asarray(q, float), "v_star": np.asarray(v_star, float),
                       "v_hat": np.asarray(v_hat, float), "u": np.asarray(u, float)})
