"""Mock slaves built from lambdas, so master tests run in milliseconds with no FMU."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from fmrac_cosim.slaves.base import Variable
from fmrac_cosim.slaves.python_slave import PythonSlave

StepFn = Callable[[float, float, np.ndarray], Sequence[float]]


class MockSlave(PythonSlave):
    """A slave whose outputs after each step are ``step(t, dt, inputs)``; it logs its calls."""

    def __init__(
        self,
        name: str,
        inputs: Sequence[str] = (),
        outputs: Sequence[str] = ("y",),
        step: StepFn | None = None,
        initial: Sequence[float] | None = None,
        parameters: dict | None = None,
    ) -> None:
        self.INPUTS = {n: 0.0 for n in inputs}
        self.OUTPUTS = dict(zip(outputs, initial or [0.0] * len(outputs)))
        self.PARAMETERS = dict(parameters or {})
        self._step_fn = step or (lambda t, dt, u: [0.0] * len(outputs))
        self.calls: list[tuple[str, float, tuple[float, ...]]] = []
        super().__init__(name)

    def step(self, t: float, dt: float, u: np.ndarray) -> Sequence[float]:
        self.calls.append(("do_step", t, tuple(u)))
        return self._step_fn(t, dt, u)

    def end_simulation(self) -> None:
        self.calls.append(("end", 0.0, ()))

    @property
    def variables(self) -> Sequence[Variable]:
        return super().variables
