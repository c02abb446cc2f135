"""Pure numpy control blocks: fuzzy sets, reference models, FMRAC, RAC (no FMI, no I/O)."""

from .fmrac import FMRAC_OUTPUTS, Fmrac, coupling_bounds
from .membership import MEMBERSHIP_FUNCTIONS, firing_strengths, normalised
from .params import (
    GAIN_PRESETS,
    FmracBounds,
    FmracParams,
    GainPreset,
    PlantKnowns,
    RacParams,
    ReferenceModelParams,
)
from .rac import RAC_OUTPUTS, Rac, regressor, switching_sigma
from .reference_model import ReferenceModel, companion_matrices, lyapunov_p, lyapunov_p_diag
from .signals import StepSignal, SumOfSines, TableSignal, TrackingSignal

__all__ = [
    "FMRAC_OUTPUTS",
    "GAIN_PRESETS",
    "MEMBERSHIP_FUNCTIONS",
    "RAC_OUTPUTS",
    "Fmrac",
    "FmracBounds",
    "FmracParams",
    "GainPreset",
    "PlantKnowns",
    "Rac",
    "RacParams",
    "ReferenceModel",
    "ReferenceModelParams",
    "StepSignal",
    "SumOfSines",
    "TableSignal",
    "TrackingSignal",
    "companion_matrices",
    "coupling_bounds",
    "firing_strengths",
    "lyapunov_p",
    "lyapunov_p_diag",
    "normalised",
    "regressor",
    "switching_sigma",
]
