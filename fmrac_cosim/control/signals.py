"""Reference inputs ``r(t) = (r1(t), r2(t))``, vectorised: ``signal(times) -> (2, len(times))``.

Frequencies are angular (rad/s), as in the paper's ``sin(t/2)``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .params import Pair, as_number, as_pair


@dataclass(frozen=True)
class TrackingSignal:
    """The paper's tracking inputs: ``r1 = π(sin(t/2) + 0.1 sin 2t)``,
    ``r2 = π(0.5 sin t + 0.1 sin 3t)``."""

    def __call__(self, t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        r1 = math.pi * (np.sin(t / 2) + 0.1 * np.sin(2 * t))
        r2 = math.pi * (0.5 * np.sin(t) + 0.1 * np.sin(3 * t))
        return np.vstack([r1, r2])


@dataclass(frozen=True)
class StepSignal:
    """``r_i = amplitude_i`` for ``t >= step_time``, else 0 (the paper: π/2 from ``t = 0``)."""

    amplitude: Pair = (math.pi / 2, math.pi / 2)
    step_time: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "amplitude", as_pair("amplitude", self.amplitude))
        object.__setattr__(self, "step_time", as_number("step_time", self.step_time))

    def __call__(self, t: np.ndarray) -> np.ndarray:
        on = (np.asarray(t, dtype=float) >= self.step_time).astype(float)
        return np.vstack([self.amplitude[0] * on, self.amplitude[1] * on])


@dataclass(frozen=True)
class SumOfSines:
    """``r_i(t) = Σ_k amplitudes[i][k] sin(frequencies[i][k] t + phases[i][k])``."""

    amplitudes: tuple[tuple[float, ...], tuple[float, ...]]
    frequencies: tuple[tuple[float, ...], tuple[float, ...]]
    phases: tuple[tuple[float, ...], tuple[float, ...]] | None = None

    def __post_init__(self) -> None:
        amplitudes = _per_link("amplitudes", self.amplitudes)
        frequencies = _per_link("frequencies", self.frequencies)
        if self.phases is None:
            phases = tuple(tuple(0.0 for _ in link) for link in amplitudes)
        else:
            phases = _per_link("phases", self.phases)
        for name, other in (("frequencies", frequencies), ("phases", phases)):
            if [len(x) for x in other] != [len(x) for x in amplitudes]:
                raise ValueError(
                    f"parameter {name!r}: expected as many entries per link as 'amplitudes' "
                    f"({[len(x) for x in amplitudes]}), got {[len(x) for x in other]}"
                )
        object.__setattr__(self, "amplitudes", amplitudes)
        object.__setattr__(self, "frequencies", frequencies)
        object.__setattr__(self, "phases", phases)

    def __call__(self, t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        rows = []
        for amps, freqs, phases in zip(self.amplitudes, self.frequencies, self.phases or ()):
            row = np.zeros_like(t)
            for a, w, p in zip(amps, freqs, phases):
                row = row + a * np.sin(w * t + p)
            rows.append(row)
        return np.vstack(rows)


class TableSignal:
    """Linear interpolation in a table ``times`` (increasing) x ``values`` (2 rows).

    Before the first and after the last time the end values are held.
    """

    def __init__(self, times: Sequence[float], values: Sequence[Sequence[float]]) -> None:
        self.times = np.asarray(times, dtype=float)
        self.values = np.asarray(values, dtype=float)
        if self.times.ndim != 1 or self.times.size < 1:
            raise ValueError("parameter 'file': expected a table with at least one row")
        if self.values.shape != (2, self.times.size):
            raise ValueError(
                f"parameter 'file': expected values of shape (2, {self.times.size}), "
                f"got {self.values.shape}"
            )
        if not (np.all(np.isfinite(self.times)) and np.all(np.isfinite(self.values))):
            raise ValueError("parameter 'file': expected finite numbers in the table")
        if np.any(np.diff(self.times) <= 0):
            raise ValueError("parameter 'file': expected strictly increasing times")

    def __call__(self, t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        return np.vstack([np.interp(t, self.times, row) for row in self.values])


def _per_link(name: str, value: object) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Two lists of numbers (a number stands for a one-element list)."""
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise ValueError(
            f"parameter {name!r}: expected a list of 2 lists (per link), got {value!r}"
        )
    links = []
    for link in value:
        items = list(link) if isinstance(link, (list, tuple)) else [link]
        try:
            links.append(tuple(as_number(name, v) for v in items))
        except ValueError:
            raise ValueError(
                f"parameter {name!r}: expected a list of 2 lists of numbers, got {value!r}"
            ) from None
    return (links[0], links[1])
