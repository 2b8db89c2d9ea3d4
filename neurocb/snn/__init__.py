"""Spiking networks on NumPy: Izhikevich neurons, sparse projections with delays, trace STDP.

Knows nothing of robots, cerebella or files (docs/architecture.md). `Network(spec)` builds a
`config.schema.NetworkConfig` into arrays; monitors record what it does.
"""

from .monitors import RateMonitor, SpikeCounter, SpikeMonitor, rate_statistics
from .network import Network, SimulationError
from .size import NetworkTooLarge

__all__ = ["Network", "NetworkTooLarge", "SimulationError", "SpikeMonitor", "RateMonitor", "SpikeCounter", "rate_statistics"]
