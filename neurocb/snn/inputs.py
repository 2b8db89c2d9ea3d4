"""External currents into a network (docs/model.md §5, §7): Gaussian population codes, tonic, IO error.

A drive owns a slice of the network's neurons and a current vector for it that changes only
when its encoded value changes (`set`), so adding it every step costs one vector add. A
`schedule` makes a drive change value on its own, for networks run standalone; a protocol
instead calls `set` every control cycle. An input stream known in advance (a recorded stimulus,
an optimiser's protocol) can instead be given to `Network.run` as a block of values, one row per
step, which the drive turns into a block of currents in one vectorised pass (`encode`) with the
same arithmetic as `set`, so the currents are the same bits.
"""

from __future__ import annotations

import numpy as np

from ..config.schema import ErrorInput, GaussianInput, ListSchedule, Population, TonicInput
from . import coding, compiled


class Schedule:
    """Piecewise-constant values: redrawn uniformly in [lo, hi] (random) or read from a list,
    switching every `hold` steps."""

    def __init__(self, spec, lo: np.ndarray, hi: np.ndarray, rng: np.random.Generator):
        self.hold = spec.hold_ms
        self.rows = np.asarray(spec.values, dtype=float) if isinstance(spec, ListSchedule) else None
        self.lo, self.hi, self.rng = lo, hi, rng

    def value(self, block: int) -> np.ndarray:
        if self.rows is not None:
            return self.rows[block % len(self.rows)]
        return self.rng.uniform(self.lo, self.hi)


class Drive:
    """Base: a current vector added to neurons `sl` of the network at every step.

    `set` writes `current` in place: the compiled backend reads it through a view (see
    `bind`), so rebinding `current` to a new array would go unseen.
    """

    n_values: int
    """How many numbers one value has (what `set` takes, and a row of an input block)."""

    def __init__(self, sl: slice, schedule: Schedule | None = None):
        self.sl = sl
        self.current = np.zeros(sl.stop - sl.start)
        self.schedule = schedule
        self.value: np.ndarray | None = None
        self.bound = False
        """Whether `current` is a view into the compiled backend's input vector; a bound drive
        encodes with compiled code where it has any (same arithmetic, same bits)."""

    def bind(self, current: np.ndarray) -> None:
        """Write into `current` (a view of the compiled kernel's external-current vector, see
        `Network._bind_drives`) from now on, starting from the value held now."""
        current[:] = self.current
        self.current = current
        self.bound = True

    def advance(self, t: int) -> None:
        """Move to the schedule's value for step t (no-op without a schedule)."""
        if self.schedule is not None and t % self.schedule.hold == 0:
            self.set(self.schedule.value(t // self.schedule.hold))

    def set(self, value) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    def encode(self, values: np.ndarray) -> np.ndarray:  # pragma: no cover - abstract
        """The currents `set` would write for each row of `values` (steps × `n_values`), as a
        steps × `current.size` block, bit for bit; changes nothing."""
        raise NotImplementedError

    def check_block(self, name: str, values, steps: int) -> np.ndarray:
        """`values` as a float (steps, `n_values`) block of per-step values for this drive (one
        value per row, as `set` takes it; a 1-D array of `steps` values where a value is one
        number), or a ValueError saying what was expected. `name` is the drive's, for the message."""
        block = np.asarray(values, dtype=float)
        if block.ndim == 1 and self.n_values == 1:
            block = block[:, None]
        if block.shape != (steps, self.n_values):
            raise ValueError(f"inputs[{name!r}] has shape {np.shape(values)}; expected ({steps}, {self.n_values}): "
                             f"one row of {self.n_values} value{'s' if self.n_values > 1 else ''} per step of the run")
        if self.schedule is not None:
            raise ValueError(f"drive {name!r} has a schedule of its own; a run cannot also be given its values "
                             "(build the network from `spec.without_schedules()`)")
        return block


class GaussianDrive(Drive):
    """Gaussian population code of one variable per assembly (docs/model.md §5)."""

    def __init__(self, spec: GaussianInput, pop: Population, offset: int, rng: np.random.Generator):
        slices = pop.assembly_slices()
        self.names = list(spec.variables)
        self.local = [slices[a] for a in self.names]
        lo = np.array([spec.variables[a].range[0] for a in self.names])
        hi = np.array([spec.variables[a].range[1] for a in self.names])
        self.centres, self.sigmas = [], []
        for a, sl in zip(self.names, self.local):
            var = spec.variables[a]
            n = sl.stop - sl.start
            c = np.asarray(var.centres, dtype=float) if var.centres is not None else coding.even_centres(*var.range, n)
            self.centres.append(c)
            self.sigmas.append(np.full(n, var.sigma) if var.sigma is not None else coding.spacing_sigma(c))
        self.i_max, self.saturate = spec.i_max, spec.saturate
        self.n_values = len(self.names)
        schedule = Schedule(spec.schedule, lo, hi, rng) if spec.schedule is not None else None
        super().__init__(slice(offset, offset + pop.N), schedule)
        self._pack()

    def _pack(self) -> None:
        """All assemblies' tuning as flat per-neuron arrays, so `set` is a few vector operations
        whatever the number of variables (it runs every control cycle, or every step)."""
        self._where = np.concatenate([np.arange(sl.start, sl.stop) for sl in self.local])
        self._owner = np.concatenate([np.full(sl.stop - sl.start, k) for k, sl in enumerate(self.local)])
        self._c = np.concatenate(self.centres)
        self._den = np.concatenate([2.0 * np.asarray(s) ** 2 for s in self.sigmas])
        self._lo = np.array([c.min() for c in self.centres])
        self._hi = np.array([c.max() for c in self.centres])
        self._exponent = np.empty(self._c.size)
        start = int(self._where[0]) if self._where.size else 0
        contiguous = np.array_equal(self._where, np.arange(start, start + self._where.size))
        self._span = slice(start, start + self._where.size) if contiguous else None

    def set_coding(self, assembly: str, centres: np.ndarray, sigma: np.ndarray) -> None:
        """Replace one assembly's tuning (e.g. with SOA centres from babbling data)."""
        k = self.names.index(assembly)
        self.centres[k], self.sigmas[k] = np.asarray(centres, float), np.asarray(sigma, float)
        self._pack()
        if self.value is not None:
            self.set(self.value)

    def bind(self, current: np.ndarray) -> None:
        super().bind(current)
        # Load the compiled encoder now (from Numba's cache: milliseconds), not on the first `set`.
        compiled.gaussian_exponent(self._lo, self._lo, self._hi, self.saturate, self._owner, self._c, self._den,
                                   self._exponent)

    def set(self, value) -> None:
        """Encode one value per variable, in the order of `variables`.

        With `saturate`, a value beyond an assembly's outermost preferred value is encoded as
        that value, so the code saturates rather than falling silent: SOA centres contract
        inwards from the data's extremes (a self-organising map's border effect), and without it
        both ends of a range read as the same near-silence — the cerebellum's direction code
        could not tell v*x = +1 from −1. Off by default: a teacher, say, should fade past its
        code's range rather than teach the end value at full strength.
        """
        self.value = np.asarray(value, dtype=float).reshape(len(self.names))
        if self.bound:
            self._encode_compiled(self.value)
        else:
            self._encode(self.value)

    def _code(self, values: np.ndarray) -> np.ndarray:
        """The reference encoding, I = i_max·exp(−(ψ − ψ_c)² / (2σ²)) with ψ clipped if
        `saturate`, of one value (n_values,) or of a block (steps, n_values): the currents of the
        coded neurons (`_where`), elementwise the same float operations either way."""
        psi = np.clip(values, self._lo, self._hi) if self.saturate else values
        x = psi[..., self._owner] - self._c
        return self.i_max * np.exp(-(x * x) / self._den)

    def _encode(self, value: np.ndarray) -> None:
        self.current[self._where] = self._code(value)

    def encode(self, values: np.ndarray) -> np.ndarray:
        """`set`'s currents for each row of `values`, with one exp over the whole block. Neurons
        of the target no variable codes keep the current they hold (zero)."""
        block = np.repeat(self.current[None], len(values), axis=0)
        block[:, self._where] = self._code(values)
        return block

    def _encode_compiled(self, value: np.ndarray) -> None:
        """`_encode` in three calls instead of nine (a bound drive may be set every 1 ms step):
        the exponent compiled, then NumPy's exp and the scaling in place."""
        e = self._exponent
        compiled.gaussian_exponent(value, self._lo, self._hi, self.saturate, self._owner, self._c, self._den, e)
        np.exp(e, out=e)
        if self._span is not None:
            np.multiply(self.i_max, e, out=self.current[self._span])
        else:
            self.current[self._where] = np.multiply(self.i_max, e, out=e)


class TonicDrive(Drive):
    """Constant current into a population or one of its assemblies."""

    def __init__(self, spec: TonicInput, pop: Population, offset: int):
        sl = pop.assembly_slices()[spec.assembly] if spec.assembly else slice(0, pop.N)
        super().__init__(slice(offset + sl.start, offset + sl.stop))
        self.n_values = 1
        self.set(spec.current)

    def set(self, value) -> None:
        """Set the current (one number, or a one-element array such as a row of an input block)."""
        self.value = np.asarray(value, dtype=float).reshape(())
        self.current[:] = self.value

    def encode(self, values: np.ndarray) -> np.ndarray:
        """Each row's one value on every neuron of the drive."""
        return np.repeat(values[:, :1], self.current.size, axis=1)


class ErrorDrive(Drive):
    """Inferior-olive current from the signed per-DOF error e_j with threshold Υ (docs/model.md §7)."""

    def __init__(self, spec: ErrorInput, pop: Population, offset: int, rng: np.random.Generator):
        slices = pop.assembly_slices()
        self.positive = [slices[d.positive] for d in spec.dofs]
        self.negative = [slices[d.negative] for d in spec.dofs]
        self.threshold, self.i_max = spec.threshold, spec.i_max
        self.graded, self.rng = spec.graded, rng
        self._pos, self._neg = (np.array([(s.start, s.stop) for s in sides], dtype=np.int64).reshape(-1, 2)
                                for sides in (self.positive, self.negative))
        n = self.n_values = len(spec.dofs)
        schedule = None
        if spec.schedule is not None:
            schedule = Schedule(spec.schedule, np.full(n, spec.range[0]), np.full(n, spec.range[1]), rng)
        super().__init__(slice(offset, offset + pop.N), schedule)

    def bind(self, current: np.ndarray) -> None:
        super().bind(current)
        # Load the compiled encoder now (from Numba's cache: milliseconds), not on the first `set`.
        compiled.error_current(np.zeros(len(self.positive)), self.threshold, self.i_max, self._pos, self._neg,
                               np.empty_like(current))

    def set(self, value) -> None:
        """Set the signed error of every DOF."""
        self.value = np.asarray(value, dtype=float).reshape(len(self.positive))
        if self.graded is not None:
            self.current[:] = self._graded(self.value[None])[0]
            return
        if self.bound:  # the same rule, compiled: one call instead of a few per DOF
            compiled.error_current(self.value, self.threshold, self.i_max, self._pos, self._neg, self.current)
            return
        self.current[:] = self.encode(self.value[None])[0]

    def encode(self, values: np.ndarray) -> np.ndarray:
        """The docs/model.md §7 rule for each row of `values` (steps × DOFs): no current, then i_max into
        the positive assembly of every DOF whose error is above `threshold`, else into the
        negative one if it is below −`threshold` (a NaN error drives neither)."""
        if self.graded is not None:
            return self._graded(values)
        block = np.zeros((len(values), self.current.size))
        for e, pos, neg in zip(values.T, self.positive, self.negative):
            up = e > self.threshold
            block[up, pos] = self.i_max
            block[~up & (e < -self.threshold), neg] = self.i_max
        return block


    def _graded(self, values: np.ndarray) -> np.ndarray:
        """`GradedOlive`'s rule for each row of `values`: every neuron of DOF j's positive
        assembly gets i_max with probability clip(rest + gain·e_j, 0, max), of its negative one
        with clip(rest − gain·e_j, 0, max), drawn from the drive's own stream (a NaN error drives
        neither)."""
        g = self.graded
        block = np.zeros((len(values), self.current.size))
        draws = self.rng.random(block.shape)
        for e, pos, neg in zip(values.T, self.positive, self.negative):
            e = np.where(np.isfinite(e), e, np.nan)
            for sl, sign in ((pos, 1.0), (neg, -1.0)):
                p = np.nan_to_num(np.clip(g.rest + sign * g.gain * e, 0.0, g.max), nan=0.0)
                block[:, sl] = np.where(draws[:, sl] < p[:, None], self.i_max, 0.0)
        return block


def build_drive(spec, pop: Population, offset: int, rng: np.random.Generator) -> Drive:
    """The drive of one `inputs` entry of a network config."""
    if isinstance(spec, GaussianInput):
        return GaussianDrive(spec, pop, offset, rng)
    if isinstance(spec, TonicInput):
        return TonicDrive(spec, pop, offset)
    if isinstance(spec, ErrorInput):
        return ErrorDrive(spec, pop, offset, rng)
    raise TypeError(f"unknown input {type(spec).__name__}")
