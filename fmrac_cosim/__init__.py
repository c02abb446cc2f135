"""fmrac-cosim: FMI co-simulation of fuzzy model reference adaptive control."""

__version__ = "0.1.0"
