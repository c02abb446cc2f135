"""A Model Exchange FMU as a slave: our integrator advances it between communication points."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ..config.model import SolverConfig
from ..errors import SimulationError
from .fmu_common import FmuSlave
from .integrators import Integrator, make_integrator
from .me_model import MeModel


class ModelExchangeSlave(FmuSlave):
    """Integrates an ME FMU with inputs held over each step (zero-order hold)."""

    kind = "model_exchange"

    def __init__(
        self,
        name: str,
        path: Path,
        start_values: Mapping[str, Any] | None = None,
        solver: SolverConfig | None = None,
    ) -> None:
        super().__init__(name, path, start_values)
        self.solver = solver or SolverConfig()
        self.model: MeModel | None = None
        self.integrator: Integrator | None = None

    def setup(self, start_time: float, stop_time: float) -> None:
        self.start_time, self.stop_time = start_time, stop_time
        assert self.instance is not None
        self.instance.instantiate()
        self._apply_start_values()
        self._bind_real_access()

    def start_simulation(self) -> None:
        inst = self.instance
        assert inst is not None
        tolerance = self.solver.rtol if self.solver.method != "rk4" else None
        inst.enter_initialization(self.start_time, self.stop_time, tolerance)
        inst.exit_initialization()
        self.model = MeModel(inst)
        # leaving initialisation mode puts an ME FMU (FMI 2 and 3) into event mode
        if self.model.event_iteration(enter_event_mode=False):
            raise SimulationError(f"FMU {self.name!r} asked to terminate during initialisation")
        self.model.set_point(self.start_time, self.model.x_c)
        self.integrator = make_integrator(self.model, self.solver)

    def do_step(self, t: float, dt: float) -> None:
        assert self.integrator is not None
        if self.integrator.advance(t, t + dt):
            t_stop = self.instance.time
            message = f"FMU {self.name!r} asked to terminate the simulation at t = {t_stop:.9g} s"
            raise SimulationError(message, time=t_stop)

    @property
    def description(self) -> dict[str, object]:
        info = super().description
        info["solver"] = (
            self.integrator.description if self.integrator else {"method": self.solver.method}
        )
        return info
