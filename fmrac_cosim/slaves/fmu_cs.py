"""A Co-Simulation FMU as a slave: the FMU's own solver advances it (doStep)."""

from __future__ import annotations

import numpy as np

from ..fmi.native import EVENT_WORDS, FAILED_STATUS
from .fmu_common import FmuSlave, KernelParts


class CoSimulationSlave(FmuSlave):
    """Calls doStep at each communication point with the inputs set before it."""

    kind = "co_simulation"
    solver_ignored = False  # the config gave a solver, but the FMU integrates itself

    def start_simulation(self) -> None:
        assert self.instance is not None
        self.instance.enter_initialization(self.start_time, self.stop_time, None)
        self.instance.exit_initialization()
        # the compiled forms' state (the failed call) and FMI 3 doStep's out-flags
        self._failed_call, self._scratch = np.zeros(FAILED_STATUS + 1), np.zeros(EVENT_WORDS)

    def do_step(self, t: float, dt: float) -> None:
        assert self.instance is not None
        self.instance.do_step(t, dt)

    def _kernel(self, inputs: list[int], outputs: list[int]) -> KernelParts | str:
        """:data:`~fmrac_cosim.fmi.compiled.cs_kernel`; its state records a failed call."""
        from ..fmi.compiled import context, cs_kernel

        assert self.instance is not None
        ctx = context(self.instance, inputs, outputs, self._scratch)
        return cs_kernel.address, self._failed_call, ctx

    @property
    def description(self) -> dict[str, object]:
        info = super().description
        if self.solver_ignored:
            info["solver"] = "ignored: a Co-Simulation FMU integrates itself"
        return info
