"""The time grid of a run and the scenario actions placed on it."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class TimeGrid:
    """``t_k = start + k step`` for ``k = 0 .. n_steps`` (the last one exactly ``stop``)."""

    start: float
    stop: float
    step: float
    n_steps: int
    output_every: int

    def time_at(self, k: int) -> float:
        return self.stop if k == self.n_steps else self.start + k * self.step


@dataclass(frozen=True)
class Action:
    """At step ``k``, set ``variable`` of ``component`` to ``value``."""

    k: int
    component: str
    variable: str
    value: Any
