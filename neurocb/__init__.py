"""neurocb: a spiking cellular-level cerebellar controller for a camera-guided robot arm."""
__version__ = "0.1.0"
