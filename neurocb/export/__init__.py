"""Networks written out for other simulators: `pynn` turns a network config, built as neurocb
builds it, into a runnable PyNN script for NEST (docs/simulator.md, "The network on NEST")."""
