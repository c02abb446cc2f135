"""RK4 with events for ME FMUs, compiled: the fast path's integrator in the generic path.

:func:`fmrac_cosim.fast.me.robot_advance` is :class:`~.integrators.Rk4` call for call (the
same steps, event location and event iteration, so the same numbers), but it calls the FMU's
C functions by address from numba-compiled code: one call per communication step instead of
some twenty ctypes calls and a dozen numpy operations. Used for FMI 2 and FMI 3 FMUs unless
``solver: {compiled: false}``; without numba the Python :class:`~.integrators.Rk4` runs.
"""

from __future__ import annotations

import ctypes

import numpy as np

from ..fast import me
from ..fmi.native import FUNCTIONS, fmu_table
from .me_model import MeModel


class CompiledRk4:
    """``advance(t0, t1)`` like :class:`~.integrators.Rk4`, in compiled code."""

    def __init__(self, model: MeModel, substeps: int, event_tolerance: float) -> None:
        inst = model.instance
        self.m, self.substeps, self.tol = model, substeps, event_tolerance
        self._f, self._version = fmu_table(inst), inst.fmi_version
        self._rs = me.new_state(event_tolerance, substeps, model.needs_completed_step)
        self._w = np.zeros((9, model.nx))
        self._zw = np.zeros((3, model.nz))
        # the model's state and indicator buffers become rows 0 of the compiled work arrays,
        # so nothing is copied per step (the model's other calls keep working on them)
        self._w[0], self._zw[0] = model.x, model.z
        model.x_c, model.x = _alias(self._w[0])
        model.z_c, model.z = _alias(self._zw[0])
        self._ev = me.event_scratch()

    @property
    def n_events(self) -> int:
        return int(self._rs[me.S_EVENTS])

    @property
    def description(self) -> dict[str, object]:
        return {
            "method": "rk4",
            "substeps": self.substeps,
            "event_tolerance": self.tol,
            "compiled": True,
        }

    def advance(self, t0: float, t1: float) -> bool:
        m, rs = self.m, self._rs
        # the model may have had an event iteration of its own (discrete inputs)
        rs[me.S_TE] = np.nan if m.next_time_event is None else m.next_time_event
        f, v = self._f, self._version
        code = me.robot_advance(f, rs, self._w, self._zw, self._ev, t0, t1, v)
        m.next_time_event = None if np.isnan(rs[me.S_TE]) else float(rs[me.S_TE])
        m.instance.time = t1
        if code == me.FMI_ERROR:
            m.instance.check(int(rs[me.S_STATUS]), FUNCTIONS[v][int(rs[me.S_FN]) - 1])
        return code == me.TERMINATE


def _alias(row: np.ndarray) -> tuple[ctypes.Array, np.ndarray]:
    """A ctypes double array over ``row``'s memory, and ``row`` itself."""
    if not row.size:  # ctypes has no empty arrays (as fmi.instance.real_buffer)
        return (ctypes.c_double * 1)(), row
    return (ctypes.c_double * row.size).from_buffer(row), row
