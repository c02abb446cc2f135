"""The one protocol every participant of a co-simulation implements.

Lifecycle, called by the master in this order::

    slave.setup(start_time, stop_time)        # once; parameters/start values already applied
    slave.start_simulation()                  # initialisation; outputs now valid at start_time
    for each communication step k:            # t_k = start_time + k * step_size
        slave.set_inputs(handles, values)     # only connected inputs are ever set
        slave.do_step(t_k, step_size)         # advance to t_k + step_size, inputs held (ZOH)
        slave.get_outputs(handles)            # outputs at t_k + step_size
    slave.end_simulation()                    # always called, also after a failure

A sampled-data controller samples its inputs at ``t_k`` inside ``do_step`` and holds its
outputs over ``[t_k, t_k + h)``; after ``do_step`` its outputs are the values it held, so a
result row at ``t_{k+1}`` shows the torque that acted just before ``t_{k+1}``.

``set_parameter`` may be called before ``setup`` (configured values) and between steps
(scenario events on tunable parameters or inputs). Variables are addressed by name once, at
build time, through ``input_handle``/``output_handle``; the hot loop uses the integer handles.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

Causality = Literal["input", "output", "parameter", "local", "independent"]
VariableType = Literal["Real", "Integer", "Boolean", "String"]


@dataclass(frozen=True)
class Variable:
    """A variable a slave exposes, as the configuration and the observers see it."""

    name: str
    causality: Causality
    type: VariableType = "Real"
    unit: str | None = None
    start: float | int | bool | str | None = None
    variability: str = "continuous"
    description: str = ""


class Slave(ABC):
    """A participant of the co-simulation (see the module docstring for the lifecycle)."""

    name: str

    @property
    @abstractmethod
    def variables(self) -> Sequence[Variable]:
        """Every variable the slave exposes (inputs, outputs, parameters)."""

    @abstractmethod
    def input_handle(self, name: str) -> int:
        """An integer handle for input ``name``; raise ``KeyError`` if there is none."""

    @abstractmethod
    def output_handle(self, name: str) -> int:
        """An integer handle for output ``name``; raise ``KeyError`` if there is none."""

    @abstractmethod
    def set_parameter(self, name: str, value: object) -> None:
        """Set a parameter, a start value or (between steps) an input or tunable parameter."""

    @abstractmethod
    def setup(self, start_time: float, stop_time: float) -> None:
        """Prepare for a run over ``[start_time, stop_time]``."""

    @abstractmethod
    def start_simulation(self) -> None:
        """Initialise; afterwards the outputs are valid at ``start_time``."""

    @abstractmethod
    def set_inputs(self, handles: np.ndarray, values: np.ndarray) -> None:
        """Set the inputs ``handles`` to ``values`` (held over the next step)."""

    @abstractmethod
    def do_step(self, t: float, dt: float) -> None:
        """Advance from ``t`` to ``t + dt`` with the inputs held."""

    @abstractmethod
    def get_outputs(self, handles: np.ndarray) -> np.ndarray:
        """The current values of the outputs ``handles`` (float array)."""

    @abstractmethod
    def end_simulation(self) -> None:
        """Release every resource; safe to call more than once and after a failure."""

    @property
    def description(self) -> dict[str, object]:
        """What the metadata sidecar records about this slave (kind, file, solver...)."""
        return {"kind": type(self).__name__}
