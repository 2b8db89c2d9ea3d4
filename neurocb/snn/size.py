"""How big a network config is before it is built: neurons, synapses, and the memory they will
take, checked against what this machine can give (a typo of `N: 1000000000` must be a clear
error, not minutes of swapping and a `MemoryError`).
"""

from __future__ import annotations

import os

from ..config.schema import NetworkConfig

BYTES_PER_NEURON = 400
"""State, parameters, drive and monitor vectors of one neuron, with building's temporaries."""
BYTES_PER_SYNAPSE = 140
"""Weight, indices, delay, plasticity accumulator and CSR layout of one synapse, with building's
temporaries (measured: the ×100 network, 12 M synapses, peaks at ≈ 1.8 GB)."""
LIMIT_ENV = "NEUROCB_MEMORY_LIMIT_GB"
"""Environment variable overriding the default limit (80 % of this machine's memory), in GiB."""


class NetworkTooLarge(ValueError):
    """A network config whose estimated memory exceeds the limit (see :func:`check_size`).

    `field` is the data path, within the network config, of the value to change: the largest
    population's ``N`` (``()`` where the limit itself is at fault)."""

    def __init__(self, message: str, field: tuple[str | int, ...] = ()):
        super().__init__(message)
        self.field = field


def synapse_count(spec: NetworkConfig) -> dict[str, int]:
    """The expected number of synapses of each projection (the `prob` rule's mean) of `spec` as
    written (pass `spec.scaled()` for the network as built)."""
    counts = {}
    for name, proj in spec.projections.items():
        pre = spec.populations[proj.pre]
        n_pre = pre.restricted_to(proj.pre_assemblies).N if proj.pre_assemblies is not None else pre.N
        n_post = spec.populations[proj.post].N
        if proj.kind == "rnd":
            counts[name] = int(proj.value) * n_post
        elif proj.kind == "prob":
            counts[name] = round(float(proj.value) * n_pre * n_post)
        elif proj.kind == "a2a":
            counts[name] = n_pre * n_post
        else:
            counts[name] = n_post
    return counts


def spike_history_bytes(spec: NetworkConfig) -> int:
    """The spike history the longest delay keeps: (delay + 1) steps of every neuron's index
    (`snn.network.Network`'s ring), for `spec` as built."""
    neurons = sum(p.N for p in spec.populations.values())
    longest = max((proj.delay_ms for proj in spec.projections.values()), default=1)
    return (longest + 1) * neurons * 8


def memory_bytes(spec: NetworkConfig) -> int:
    """Estimated peak memory of building and running `spec` (as built: its `scale` applied)."""
    spec = spec.scaled()
    neurons = sum(p.N for p in spec.populations.values())
    return (neurons * BYTES_PER_NEURON + sum(synapse_count(spec).values()) * BYTES_PER_SYNAPSE
            + spike_history_bytes(spec))


def memory_limit_bytes() -> int:
    """`$NEUROCB_MEMORY_LIMIT_GB` GiB if set, else 80 % of the memory this process may use: the
    machine's physical memory, or its control group's limit (a container, a batch job) if lower."""
    text = os.environ.get(LIMIT_ENV)
    if text:
        try:
            return int(float(text) * 2 ** 30)
        except ValueError:
            raise NetworkTooLarge(f"${LIMIT_ENV} = {text!r}: expected a number of GiB") from None
    try:
        physical = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (AttributeError, ValueError, OSError):
        physical = 2 ** 62
    return int(0.8 * min(physical, _cgroup_limit() or physical))


def _cgroup_limit() -> int | None:
    """The memory limit of this process's control group (v2, or v1), None where there is none."""
    for path in ("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"):
        try:
            text = open(path).read().strip()
        except OSError:
            continue
        if text.isdigit() and int(text) < 2 ** 60:
            return int(text)
    return None


def size_problem(spec) -> "NetworkTooLarge | None":
    """`check_size`'s refusal of `spec` as a value (None where the network fits), for the checks
    that report every problem instead of stopping at the first (`neurocb validate`)."""
    try:
        check_size(spec)
    except NetworkTooLarge as exc:
        return exc
    return None


def check_size(spec: NetworkConfig) -> None:
    """Raise `NetworkTooLarge`, naming the largest parts, if `spec` (built at its `scale`) would
    not fit the limit. Its `field` is `scale` where the network as written would fit, else the
    largest population's N."""
    written, spec = spec, spec.scaled()
    need, limit = memory_bytes(spec), memory_limit_bytes()
    if need <= limit:
        return
    unscaled = written.model_copy(update={"scale": 1.0})
    field = ("scale",) if written.scale > 1 and memory_bytes(unscaled) <= limit else None
    pops = sorted(spec.populations.items(), key=lambda kv: -kv[1].N)[:2]
    projs = sorted(synapse_count(spec).items(), key=lambda kv: -kv[1])[:2]
    parts = ", ".join([f"{name}: N = {p.N:,}" for name, p in pops] + [f"{name}: {n:,} synapses" for name, n in projs])
    if (history := spike_history_bytes(spec)) > need / 2:
        slowest = max(spec.projections, key=lambda name: spec.projections[name].delay_ms)
        parts = (f"{slowest}: a delay of {spec.projections[slowest].delay_ms:,} ms keeps {_size(history)} "
                 "of spike history")
        field = field or ("projections", slowest, "delay_ms")
    source = f"${LIMIT_ENV}" if os.environ.get(LIMIT_ENV) else f"80 % of the memory this process may use; ${LIMIT_ENV} sets another"
    raise NetworkTooLarge(f"network {spec.name!r} would need ≈ {_size(need)} ({parts}), more than the "
                          f"{_size(limit)} allowed ({source})", field=field or ("populations", pops[0][0], "N"))


def _size(n: int) -> str:
    return f"{n / 2 ** 30:.1f} GiB" if n >= 2 ** 30 else f"{n / 2 ** 20:.1f} MiB"
