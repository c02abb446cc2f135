"""Adaptive integration with fmpy's CVode wrapper (BDF), re-initialised at every step start.

The inputs jump at communication points (zero-order hold), so CVode is reset there; it also
restarts after every event. Roots of the event indicators are CVode's own root finding.
"""

from __future__ import annotations

from ..config.model import SolverConfig
from .me_model import MeModel


class _HeldInputs:
    """fmpy's solver asks the input object to apply itself; our inputs are already set."""

    def apply(self, t: float) -> None:
        return None


class CvodeIntegrator:
    def __init__(self, model: MeModel, solver: SolverConfig) -> None:
        from fmpy.sundials import CVodeSolver

        self.m, self.solver = model, solver
        c, inst = model._c, model.instance
        self._solver = CVodeSolver(
            nx=model.nx,
            nz=model.nz,
            get_x=lambda px, nx: inst.check(model._get_x(c, px, nx), "GetContinuousStates"),
            set_x=lambda px, nx: inst.check(model._set_x(c, px, nx), "SetContinuousStates"),
            get_dx=lambda px, nx: inst.check(model._get_dx(c, px, nx), "GetDerivatives"),
            get_z=lambda pz, nz: inst.check(model._get_z(c, pz, nz), "GetEventIndicators"),
            get_nominals=lambda px, nx: inst.check(
                model._get_nominal(c, px, nx), "GetNominalsOfContinuousStates"
            ),
            set_time=lambda t: inst.check(model._set_time(c, t), "SetTime"),
            input=_HeldInputs(),
            startTime=model.instance.time,
            relativeTolerance=solver.rtol,
            maxNumSteps=100_000,
        )
        self.n_events = 0

    @property
    def description(self) -> dict[str, object]:
        return {"method": "cvode", "rtol": self.solver.rtol}

    def advance(self, t0: float, t1: float) -> bool:
        m, t = self.m, t0
        self._solver.reset(t0)
        while t < t1:
            te = m.next_time_event
            target = te if te is not None and t < te < t1 else t1
            state_event, _roots, t_ret = self._solver.step(t, target)
            t = target if not state_event else t_ret
            m.read_states()
            m.set_point(t, m.x_c)
            step_event, terminate = m.completed_step()
            if terminate:
                return True
            time_event = te is not None and t >= te
            if state_event or time_event or step_event:
                self.n_events += 1
                if m.event_iteration():
                    return True
                self._solver.reset(t)
        return False
