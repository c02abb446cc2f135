"""Typed, frozen parameter sets with the paper's values as defaults (docs/controllers.md).

Pairs are per link ``(link 1, link 2)``. Every dataclass accepts a scalar where a pair is
expected (the same value for both links) and raises ``ValueError`` naming the field. The
compiled laws read them as numpy records (:func:`make_record`; each law module has its own).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

Pair = tuple[float, float]

MEMBERSHIP_KINDS = ("triangular", "gaussian", "trapezoidal")  # the shapes of .membership


def make_record(dtype: np.dtype, **fields: Any) -> np.ndarray:
    """A one-element structured array of ``dtype`` with ``fields`` set by name (others 0).

    numba reads it as a record (``p.gamma_p[0]``, ``p.P[1, 0]``); in Python pass ``record[0]``
    to a compiled law, or read it as ``record.view(np.recarray)[0]``.
    """
    unknown = set(fields) - set(dtype.names or ())
    if unknown:
        raise TypeError(f"record fields {sorted(unknown)}: expected names of {dtype.names}")
    record = np.zeros(1, dtype)
    for name, value in fields.items():
        record[name] = value
    return record


# -- coercion helpers (shared with the slaves, which map flat YAML values onto these) --------
def as_number(name: str, value: Any, *, positive: bool = False, nonnegative: bool = False) -> float:
    """``value`` as a finite float; ``ValueError`` naming ``name`` otherwise."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"parameter {name!r}: expected a finite number, got {value!r}")
    if positive and value <= 0:
        raise ValueError(f"parameter {name!r}: expected a positive number, got {value!r}")
    if nonnegative and value < 0:
        raise ValueError(f"parameter {name!r}: expected a number >= 0, got {value!r}")
    return float(value)


def as_pair(name: str, value: Any, *, positive: bool = False, nonnegative: bool = False) -> Pair:
    """A scalar (both links) or a 2-list of numbers as a pair of floats."""
    items = list(value) if isinstance(value, (list, tuple)) else [value, value]
    if len(items) != 2:
        raise ValueError(f"parameter {name!r}: expected a number or a list of 2, got {value!r}")
    try:
        first, second = (
            as_number(name, v, positive=positive, nonnegative=nonnegative) for v in items
        )
    except ValueError:
        kind = "positive " if positive else ("non-negative " if nonnegative else "")
        raise ValueError(
            f"parameter {name!r}: expected a {kind}number or a list of 2, got {value!r}"
        ) from None
    return (first, second)


def as_choice(name: str, value: Any, choices: Iterable[str]) -> str:
    """``value`` if it is one of the strings ``choices``; ``ValueError`` naming ``name``."""
    options = tuple(choices)
    if not isinstance(value, str) or value not in options:
        raise ValueError(f"parameter {name!r}: expected one of {', '.join(options)}, got {value!r}")
    return value


def _coerce_pairs(obj: object, *, positive: tuple[str, ...], nonnegative: tuple[str, ...] = ()):
    """Normalise the named pair fields of a frozen dataclass in ``__post_init__``."""
    for name in positive + nonnegative:
        value = as_pair(name, getattr(obj, name), positive=name in positive, nonnegative=True)
        object.__setattr__(obj, name, value)


def _coerce_numbers(obj: object, *, positive: tuple[str, ...]) -> None:
    for name in positive:
        object.__setattr__(obj, name, as_number(name, getattr(obj, name), positive=True))


# -- reference model ------------------------------------------------------------------------
@dataclass(frozen=True)
class ReferenceModelParams:
    """Reference model (2): ``ddqm = -a_m[0] qm - a_m[1] dqm + b_m r`` for each link."""

    a_m: Pair = (16.0, 8.0)
    b_m: float = 16.0

    def __post_init__(self) -> None:
        _coerce_pairs(self, positive=("a_m",))
        _coerce_numbers(self, positive=("b_m",))


# -- FMRAC ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class GainPreset:
    """Update gains of the PI law (37): proportional ``gamma_p``, integral ``gamma_i``."""

    gamma_p: Pair
    gamma_i: Pair


GAIN_PRESETS: dict[str, GainPreset] = {
    "A": GainPreset(gamma_p=(7.0, 300.0), gamma_i=(7.0, 300.0)),  # literal reading
    "B": GainPreset(gamma_p=(7.0, 7.0), gamma_i=(300.0, 300.0)),
}


@dataclass(frozen=True)
class FmracBounds:
    """Bounds of Section V: ``b_lower = (b_11, b_22)``, ``b_coupling = (b̄_12, b̄_21)``,
    ``d_bar = (d̄_1, d̄_2)``, ``beta``: ``β_ii(x) = beta[i] |x4|``."""

    b_lower: Pair = (1.7, 2.0)
    b_coupling: Pair = (1.3, 1.3)
    d_bar: Pair = (1.36, 2.46)
    beta: Pair = (0.8, 6.5)

    def __post_init__(self) -> None:
        _coerce_pairs(self, positive=("b_lower",), nonnegative=("b_coupling", "d_bar", "beta"))

    @property
    def coupling_determinant(self) -> float:
        """``b_11 b_22 - b̄_12 b̄_21``: (34) has a unique non-negative solution iff > 0."""
        return self.b_lower[0] * self.b_lower[1] - self.b_coupling[0] * self.b_coupling[1]


@dataclass(frozen=True)
class FmracParams:
    """The FMRAC of Sections III–IV; defaults are preset A and the paper's bounds."""

    gamma_p: Pair = GAIN_PRESETS["A"].gamma_p
    gamma_i: Pair = GAIN_PRESETS["A"].gamma_i
    delta: Pair = (0.1, 0.1)  # σ_i = β_i = δ_i of (42)
    membership: str = "triangular"
    span: float = math.pi / 2
    dead_zone: Pair = (0.0, 0.0)  # ε_i of (48); 0 = off
    coupling_bound: bool = True  # False: k_s = 0 in (30)
    bounds: FmracBounds = field(default_factory=FmracBounds)
    lyapunov_q: Pair = (15.0, 5.0)  # Q = diag(lyapunov_q) in (10)
    model: ReferenceModelParams = field(default_factory=ReferenceModelParams)

    def __post_init__(self) -> None:
        _coerce_pairs(
            self, positive=("gamma_p", "gamma_i", "delta", "lyapunov_q"), nonnegative=("dead_zone",)
        )
        _coerce_numbers(self, positive=("span",))
        as_choice("membership", self.membership, MEMBERSHIP_KINDS)
        if not isinstance(self.coupling_bound, bool):
            raise ValueError(
                f"parameter 'coupling_bound': expected true or false, got {self.coupling_bound!r}"
            )
        if self.coupling_bound and self.bounds.coupling_determinant <= 0:
            raise ValueError(
                "parameter 'b_lower': the coupling bound (34) needs b_11 b_22 > b̄_12 b̄_21, got "
                f"b_lower={self.bounds.b_lower}, b_coupling={self.bounds.b_coupling}"
            )

    @classmethod
    def from_preset(cls, name: str, **overrides: Any) -> FmracParams:
        """Parameters with the gains of ``GAIN_PRESETS[name]``, then ``overrides``."""
        preset = GAIN_PRESETS[as_choice("gains", name, GAIN_PRESETS)]
        gains = {"gamma_p": preset.gamma_p, "gamma_i": preset.gamma_i}
        return cls(**{**gains, **overrides})


# -- RAC ------------------------------------------------------------------------------------
@dataclass(frozen=True)
class PlantKnowns:
    """What the RAC knows of the plant (49): link length, gravity, viscous friction."""

    l: float = 1.0  # noqa: E741 - the paper's name
    g: float = 9.41
    kv1: float = 0.3
    kv2: float = 0.5

    def __post_init__(self) -> None:
        _coerce_numbers(self, positive=("l", "g"))
        for name in ("kv1", "kv2"):
            object.__setattr__(self, name, as_number(name, getattr(self, name), nonnegative=True))


@dataclass(frozen=True)
class RacParams:
    """The RAC of (52)–(53) with the Slotine–Li convention and Ioannou's switching σ."""

    lam: Pair = (20.0, 15.0)  # Λ = diag(lam)
    kd: Pair = (2.0, 2.0)  # K_d = diag(kd)
    gamma: Pair = (0.05, 0.05)  # Γ = diag(gamma)
    d0: Pair = (0.2, 0.5)
    delta: Pair = (0.1, 0.1)
    sigma0: float = 0.1
    M0: float = 5.0
    theta0: Pair = (0.8, 1.2)  # initial (m1_hat, m2_hat)
    plant: PlantKnowns = field(default_factory=PlantKnowns)

    def __post_init__(self) -> None:
        object.__setattr__(self, "lam", as_pair("lambda", self.lam, positive=True))
        _coerce_pairs(self, positive=("kd", "gamma", "delta"), nonnegative=("d0",))
        object.__setattr__(self, "theta0", as_pair("theta0", self.theta0))
        _coerce_numbers(self, positive=("M0",))
        object.__setattr__(self, "sigma0", as_number("sigma0", self.sigma0, nonnegative=True))
