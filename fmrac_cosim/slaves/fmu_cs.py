"""A Co-Simulation FMU as a slave: the FMU's own solver advances it (doStep)."""

from __future__ import annotations

from .fmu_common import FmuSlave


class CoSimulationSlave(FmuSlave):
    """Calls doStep at each communication point with the inputs set before it."""

    kind = "co_simulation"
    solver_ignored = False  # the config gave a solver, but the FMU integrates itself

    def start_simulation(self) -> None:
        assert self.instance is not None
        self.instance.enter_initialization(self.start_time, self.stop_time, None)
        self.instance.exit_initialization()

    def do_step(self, t: float, dt: float) -> None:
        assert self.instance is not None
        self.instance.do_step(t, dt)

    @property
    def description(self) -> dict[str, object]:
        info = super().description
        if self.solver_ignored:
            info["solver"] = "ignored: a Co-Simulation FMU integrates itself"
        return info
