"""Post-processing of simulation results: comparison with reference traces."""

from fmrac_cosim.analysis.compare import (
    Comparison,
    SignalReport,
    compare_traces,
    load_trace,
)

__all__ = ["Comparison", "SignalReport", "compare_traces", "load_trace"]
