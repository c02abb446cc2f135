"""Adaptive integration with scipy's ``solve_ivp`` (DOP853), events as terminal roots."""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from ..config.model import SolverConfig
from ..fmi.instance import real_buffer
from ..fmi.me_model import MeModel


class ScipyIntegrator:
    def __init__(self, model: MeModel, solver: SolverConfig) -> None:
        self.m, self.solver = model, solver
        self._xc, self._x = real_buffer(model.nx)
        self._dxc, self._dx = real_buffer(model.nx)
        self._zc, self._z = real_buffer(model.nz)
        self._events = [self._indicator(i) for i in range(model.nz)]
        self.n_events = 0

    @property
    def description(self) -> dict[str, object]:
        return {
            "method": "scipy",
            "integrator": "DOP853",
            "rtol": self.solver.rtol,
            "atol": self.solver.atol,
        }

    def _rhs(self, t: float, x: np.ndarray) -> np.ndarray:
        self._x[:] = x
        self.m.derivatives(t, self._xc, self._dxc)
        return self._dx.copy()

    def _indicator(self, i: int):  # noqa: ANN202
        def z(t: float, x: np.ndarray) -> float:
            self._x[:] = x
            self.m.indicators_at(t, self._xc, self._zc)
            return float(self._z[i])

        z.terminal = True  # type: ignore[attr-defined]
        return z

    def advance(self, t0: float, t1: float) -> bool:
        m, t, skip = self.m, t0, set()
        x_now = m.x.copy()
        while t < t1:
            te = m.next_time_event
            target = te if te is not None and t < te < t1 else t1
            active = [i for i in range(m.nz) if i not in skip]
            sol = solve_ivp(
                self._rhs,
                (t, target),
                x_now,
                method="DOP853",
                rtol=self.solver.rtol,
                atol=self.solver.atol,
                events=[self._events[i] for i in active] or None,
                dense_output=bool(active),
            )
            hit = _first_event(sol, active)
            if hit is not None and hit[1] - t <= self.solver.event_tolerance:
                skip.add(hit[0])  # an indicator resting at zero: not a new crossing
                continue
            if hit is not None:  # just past the root, so the FMU sees the indicator crossed
                t = min(hit[1] + self.solver.event_tolerance * max(1.0, abs(hit[1])), target)
                x_now = sol.sol(t)
            else:
                t, x_now = target, sol.y[:, -1]
            self._x[:] = x_now
            m.set_point(t, self._xc)
            m.indicators()
            step_event, terminate = m.completed_step()
            if terminate:
                return True
            if hit is not None or (te is not None and t >= te) or step_event:
                self.n_events, skip = self.n_events + 1, set()
                if m.event_iteration():
                    return True
                x_now = m.x.copy()
        return False


def _first_event(sol, active: list[int]) -> tuple[int, float, np.ndarray] | None:  # noqa: ANN001
    """(indicator, time, state) of the event that stopped ``solve_ivp``, if any."""
    if sol.status != 1:
        return None
    for j, times in enumerate(sol.t_events):
        if len(times):
            return active[j], float(times[0]), sol.y_events[j][0]
    return None
