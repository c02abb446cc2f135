"""Integrating a Model Exchange FMU over one communication step, events included.

Each integrator's ``advance(t0, t1)`` starts with the FMU at (t0, x) in continuous-time mode
and the inputs held, and leaves it at (t1, x(t1)). Time events cut the step so that it lands
on them exactly; a state event (an indicator changing sign) is located to within
``event_tolerance`` and the FMU's event iteration runs there. ``completedIntegratorStep`` is
called after every accepted step. ``advance`` returns True if the FMU asked to terminate.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from ..config.model import SolverConfig
from ..fmi.instance import real_buffer
from .me_model import MeModel


class Integrator(Protocol):
    def advance(self, t0: float, t1: float) -> bool: ...

    @property
    def description(self) -> dict[str, object]: ...


def make_integrator(model: MeModel, solver: SolverConfig) -> Integrator:
    """The integrator the solver configuration names."""
    if solver.method == "rk4":
        compiled = _compiled_rk4(model, solver)
        return compiled or Rk4(model, solver.substeps, solver.event_tolerance)
    if solver.method == "cvode":
        from .cvode import CvodeIntegrator

        return CvodeIntegrator(model, solver)
    from .scipy_integrator import ScipyIntegrator

    return ScipyIntegrator(model, solver)


def _compiled_rk4(model: MeModel, solver: SolverConfig) -> Integrator | None:
    """The compiled RK4 when numba is there (same results, much cheaper)."""
    if not solver.compiled:
        return None
    try:
        from .compiled_rk4 import CompiledRk4
    except ImportError:
        return None
    return CompiledRk4(model, solver.substeps, solver.event_tolerance)


def crossed(z_old: np.ndarray, z_new: np.ndarray) -> bool:
    """True if any indicator changed sign (the FMI convention: z > 0 vs z <= 0)."""
    return any((a > 0.0) != (b > 0.0) for a, b in zip(z_old.tolist(), z_new.tolist()))


class Rk4:
    """Classical fixed-step RK4 with ``substeps`` steps per communication step."""

    def __init__(self, model: MeModel, substeps: int, event_tolerance: float) -> None:
        self.m = model
        self.substeps = substeps
        self.tol = event_tolerance
        n = model.nx
        self._k = [real_buffer(n) for _ in range(4)]
        self._xs_c, self._xs = real_buffer(n)
        self._tmp = np.zeros(n)
        self._z_old = np.zeros(model.nz)
        self._z_trial_c, self._z_trial = real_buffer(model.nz)
        self._x_old = np.zeros(n)
        self._at_x0 = False  # the FMU is at the start point of the next step already
        self.n_events = 0

    @property
    def description(self) -> dict[str, object]:
        return {"method": "rk4", "substeps": self.substeps, "event_tolerance": self.tol}

    def advance(self, t0: float, t1: float) -> bool:
        m, t = self.m, t0
        for i in range(1, self.substeps + 1):
            t_end = t1 if i == self.substeps else t0 + (t1 - t0) * i / self.substeps
            while t < t_end:
                t, stop = self._substep(t, t_end)
                if stop:
                    return True
        m.instance.time = t1
        return False

    def _substep(self, t: float, t_end: float) -> tuple[float, bool]:
        """One accepted step from t towards t_end; returns the time reached and 'terminate'."""
        m = self.m
        te, slack = m.next_time_event, self.tol * max(1.0, abs(t_end))
        time_event = te is not None and te <= t_end + slack
        t_next = t_end if not time_event or te >= t_end - slack else max(te, t)  # type: ignore[operator]
        if m.nz:
            self._z_old[:] = m.z
            self._x_old[:] = m.x
        self._step(t, t_next - t)
        m.set_point(t_next, self._xs_c)
        state_event = False
        if m.nz:
            m.indicators()
            if crossed(self._z_old, m.z):
                t_next, state_event = self._locate(t, t_next), True
        step_event, terminate = m.completed_step()
        self._at_x0 = True
        if terminate:
            return t_next, True
        if time_event or state_event or step_event:
            self.n_events += 1
            self._at_x0 = False
            if m.event_iteration():
                return t_next, True
        return t_next, False

    def _step(self, t: float, h: float) -> None:
        """RK4 from (t, m.x) over h; the result is left in ``_xs``."""
        m, (k1c, k1), (k2c, k2), (k3c, k3), (k4c, k4) = self.m, *self._k
        xs_c, xs, x0 = self._xs_c, self._xs, m.x
        if h <= 0.0:
            xs[:] = x0
            return
        if self._at_x0:
            m.derivatives_here(k1c)
        else:
            m.derivatives(t, m.x_c, k1c)
        np.multiply(k1, 0.5 * h, out=xs)
        xs += x0
        m.derivatives(t + 0.5 * h, xs_c, k2c)
        np.multiply(k2, 0.5 * h, out=xs)
        xs += x0
        m.derivatives(t + 0.5 * h, xs_c, k3c)
        np.multiply(k3, h, out=xs)
        xs += x0
        m.derivatives(t + h, xs_c, k4c)
        tmp = self._tmp
        np.add(k2, k3, out=tmp)
        tmp *= 2.0
        tmp += k1
        tmp += k4
        tmp *= h / 6.0
        np.add(x0, tmp, out=xs)

    def _locate(self, t: float, t_right: float) -> float:
        """Bisect [t, t_right] for the first indicator crossing; FMU left just past it."""
        m = self.m
        left, right = t, t_right
        x_right = self._xs.copy()
        self._at_x0 = False
        while right - left > self.tol * max(1.0, abs(right)):
            mid = 0.5 * (left + right)
            m.x[:] = self._x_old
            self._step(t, mid - t)
            m.indicators_at(mid, self._xs_c, self._z_trial_c)
            if crossed(self._z_old, self._z_trial):
                right, x_right = mid, self._xs.copy()
            else:
                left = mid
        self._xs[:] = x_right
        m.x[:] = self._x_old
        m.set_point(right, self._xs_c)
        m.indicators()
        return right
