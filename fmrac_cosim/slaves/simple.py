"""Small Python slaves for tests and examples: a PD controller and a signal source."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, ClassVar

import numpy as np

from ..control.params import as_choice, as_number, as_pair
from .controllers import ConfiguredSlave


class PDController(ConfiguredSlave):
    """``tau_i = kp_i (qd_i - q_i) + kd_i (dqd_i - dq_i)``, sampled at ``t`` and held.

    The references ``qd*, dqd*`` are inputs with start value 0 (regulation to 0 if unconnected).
    """

    TYPE_NAME = "pd"
    INPUTS: ClassVar[Mapping[str, float]] = dict.fromkeys(
        ("q1", "dq1", "q2", "dq2", "qd1", "dqd1", "qd2", "dqd2"), 0.0
    )
    OUTPUTS: ClassVar[Mapping[str, float]] = {"tau1": 0.0, "tau2": 0.0}
    PARAMETERS: ClassVar[Mapping[str, Any]] = {"kp": 100.0, "kd": 20.0}

    def configure(self) -> None:
        self.kp = as_pair("kp", self.p["kp"])
        self.kd = as_pair("kd", self.p["kd"])

    def step(self, t: float, dt: float, u: np.ndarray) -> list[float]:
        q1, dq1, q2, dq2, qd1, dqd1, qd2, dqd2 = u.tolist()
        return [
            self.kp[0] * (qd1 - q1) + self.kd[0] * (dqd1 - dq1),
            self.kp[1] * (qd2 - q2) + self.kd[1] * (dqd2 - dq2),
        ]


SIGNAL_SOURCE_KINDS = ("constant", "step", "sine")


class SignalSource(ConfiguredSlave):
    """One output ``y(t) = offset + shape(t)``, valid at ``t0`` and at ``t + dt`` after a step.

    ``shape``: ``constant`` = amplitude; ``step`` = amplitude for ``t >= step_time``, else 0;
    ``sine`` = amplitude sin(frequency t), ``frequency`` angular (rad/s).
    """

    TYPE_NAME = "signal"
    OUTPUTS: ClassVar[Mapping[str, float]] = {"y": 0.0}
    PARAMETERS: ClassVar[Mapping[str, Any]] = {
        "kind": "constant",
        "amplitude": 1.0,
        "frequency": 1.0,
        "offset": 0.0,
        "step_time": 0.0,
    }

    def configure(self) -> None:
        self.kind = as_choice("kind", self.p["kind"], SIGNAL_SOURCE_KINDS)
        self.amplitude, self.frequency, self.offset, self.step_time = (
            as_number(key, self.p[key]) for key in ("amplitude", "frequency", "offset", "step_time")
        )

    def value(self, t: float) -> float:
        """``y(t)``."""
        if self.kind == "constant":
            shape = self.amplitude
        elif self.kind == "step":
            shape = self.amplitude if t >= self.step_time else 0.0
        else:
            shape = self.amplitude * math.sin(self.frequency * t)
        return self.offset + shape

    def initialize(self, t0: float) -> None:
        self.y[0] = self.value(t0)

    def step(self, t: float, dt: float, u: np.ndarray) -> list[float]:
        return [self.value(t + dt)]
