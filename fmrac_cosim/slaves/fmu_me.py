"""A Model Exchange FMU as a slave: our integrator advances it between communication points."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..config.model import SolverConfig
from ..errors import SimulationError
from ..fmi.me_model import MeModel
from ..fmi.native import SET_REAL
from ..fmi.typed import TypedAccess
from .base import TERMINATE
from .fmu_common import FmuSlave, KernelParts
from .integrators import Integrator, make_integrator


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
        self._last_typed: dict[bytes, np.ndarray] = {}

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

    def set_parameter(self, name: str, value: object) -> None:
        """Between steps, all but continuous Real inputs change in event mode (as FMI asks)."""
        variable = self._md_vars[self._index[name]] if name in self._index else None
        continuous_input = (
            variable is not None
            and variable.causality == "input"
            and (variable.type in ("Real", "Float64") and variable.variability == "continuous")
        )
        if self.model is None or continuous_input:
            super().set_parameter(name, value)
            return
        self._in_event_mode(lambda: super(ModelExchangeSlave, self).set_parameter(name, value))

    def _in_event_mode(self, action: Callable[[], None]) -> None:
        assert self.instance is not None and self.model is not None
        self.instance.enter_event_mode()
        action()
        if self.model.event_iteration(enter_event_mode=False):
            raise SimulationError(
                f"FMU {self.name!r} asked to terminate at t = {self.instance.time:.9g} s",
                time=self.instance.time,
            )

    def set_inputs(self, handles: np.ndarray, values: np.ndarray) -> None:
        """Real inputs directly; a changed discrete (Integer/Boolean) input in event mode."""
        if self.model is None or not isinstance(self._hot_call(handles), TypedAccess):
            super().set_inputs(handles, values)
            return
        key = handles.tobytes()
        last = self._last_typed.get(key)
        if last is not None and np.array_equal(last, values):
            return
        self._last_typed[key] = np.array(values, dtype=float)
        self._in_event_mode(lambda: super(ModelExchangeSlave, self).set_inputs(handles, values))

    def do_step(self, t: float, dt: float) -> None:
        assert self.integrator is not None
        if self.integrator.advance(t, t + dt):
            self._raise_terminated()

    def _raise_terminated(self) -> None:
        assert self.instance is not None
        t_stop = self.instance.time
        message = f"FMU {self.name!r} asked to terminate the simulation at t = {t_stop:.9g} s"
        raise SimulationError(message, time=t_stop)

    # -- compiled form --------------------------------------------------------------------------
    def _kernel(self, inputs: list[int], outputs: list[int]) -> KernelParts | str:
        """:data:`~.rk4.me_kernel` on the rk4 integrator's arrays."""
        if self.solver.method != "rk4":
            return f"solver {self.solver.method!r} has no compiled form (only rk4 is compiled)"
        from .rk4 import Rk4, me_kernel

        rk4 = self.integrator
        assert isinstance(rk4, Rk4), "compiled_form before start_simulation"
        return me_kernel.address, rk4.rs, rk4.context(inputs, outputs)

    def compiled_failure(self, status: int, t: float, dt: float) -> None:
        if status == TERMINATE:
            assert self.instance is not None
            self.instance.time = t + dt
            self._raise_terminated()
        super().compiled_failure(status, t, dt)

    def _failed_after_advancing(self, fn: int) -> bool:
        """Every call but setting the inputs happens while integrating towards ``t + dt``."""
        return fn != SET_REAL

    @property
    def events_handled(self) -> int:
        return int(getattr(self.integrator, "n_events", 0))

    @property
    def description(self) -> dict[str, object]:
        info = super().description
        info["solver"] = (
            self.integrator.description if self.integrator else {"method": self.solver.method}
        )
        return info
