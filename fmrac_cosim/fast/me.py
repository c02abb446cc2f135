"""A Model Exchange FMU (FMI 2 or 3) integrated by RK4 through its C functions, compiled.

:func:`me_advance` is :class:`fmrac_cosim.slaves.integrators.Rk4` call for call (RK4
substeps, time events cut the step, state events bisected to the tolerance taking the right
end point, ``completedIntegratorStep`` after each accepted step, the event iteration), for
FMI 2 and FMI 3 alike: only completedIntegratorStep and the event update differ in their
arguments (FMI 3's ``bool*`` flags are written into zeroed int32 slots and read as such).

Arrays of one FMU: ``f`` its address table (:func:`~.native.fmu_table`), ``rs`` the state vector
(``S_*``), ``w`` 9 rows of nx (states and work rows) and ``zw`` 3 rows of nz (indicators),
both flat, and ``ev`` the shared scratch (event info as int32/float64, two int32 flags).
The bool slots rely on a little-endian machine (x86-64, AArch64). Return codes ``OK``,
``TERMINATE``, ``FMI_ERROR`` (``rs[S_FN]``: the function's table index, ``rs[S_STATUS]``: its
status).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..fmi.native import ccall, unmanaged

OK, TERMINATE, FMI_ERROR, DIVERGED, KERNEL_ERROR = 0, 1, 2, 3, 4
SET_TIME, SET_X, GET_DX, GET_Z, GET_X, COMPLETED, SET_REAL, GET_REAL = 1, 2, 3, 4, 5, 6, 7, 8
ENTER_EVENT, NEW_DISCRETE, ENTER_CONTINUOUS, DO_STEP = 9, 10, 11, 12
# ``rs``: time event (nan: none), tolerance, substeps, needs completed step,
# "FMU at the start point" flag, failed function, its status, event count
S_TE, S_TOL, S_SUBSTEPS, S_COMPLETED, S_AT_X0, S_FN, S_STATUS, S_EVENTS = range(8)
RS_SIZE = 8


def new_state(event_tolerance: float, substeps: int, needs_completed_step: bool) -> np.ndarray:
    """An ME FMU's ``rs`` before its first step: no time event, not at the start point."""
    rs = np.zeros(RS_SIZE)
    rs[:4] = (np.nan, event_tolerance, substeps, float(needs_completed_step))
    return rs


def event_scratch() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``ev``: event info as int32 and as float64 (one buffer), and two int32 flags."""
    info = np.zeros(4)
    return info.view(np.int32), info, np.zeros(2, dtype=np.int32)


@njit(cache=True)
def fail(rs, fn, status) -> bool:  # noqa: ANN001
    """Record a Discard/Error/Fatal status of function ``fn``; True if it is one."""
    if status > 1:
        rs[S_FN], rs[S_STATUS] = fn, status
        return True
    return False


@njit(cache=True)
def _row(a, r, n):  # noqa: ANN001, ANN202
    """Row ``r`` of a flat array of rows of ``n``."""
    return a[r * n : (r + 1) * n]


@njit(cache=True)
def _set_tx(f, rs, t, x) -> bool:  # noqa: ANN001
    """setTime(t), setContinuousStates(x); True on a failure."""
    if fail(rs, SET_TIME, ccall(f[SET_TIME], (f[0], t))):
        return True
    return fail(rs, SET_X, ccall(f[SET_X], (f[0], x.ctypes.data, x.size)))


@njit(cache=True)
def _get_dx(f, rs, dx) -> bool:  # noqa: ANN001
    return fail(rs, GET_DX, ccall(f[GET_DX], (f[0], dx.ctypes.data, dx.size)))


@njit(cache=True)
def _deriv(f, rs, t, x, dx) -> bool:  # noqa: ANN001
    return _set_tx(f, rs, t, x) or _get_dx(f, rs, dx)


@njit(cache=True)
def _set_point(f, rs, t, xs, x) -> bool:  # noqa: ANN001
    x[:] = xs
    return _set_tx(f, rs, t, x)


@njit(cache=True)
def _rk4(f, rs, w, t, h) -> bool:  # noqa: ANN001
    """RK4 from (t, x0 = row 0 of w) over h into xs = row 1; rows 2..5 are k1..k4."""
    n = w.size // 9
    x0, xs, k1, k2 = _row(w, 0, n), _row(w, 1, n), _row(w, 2, n), _row(w, 3, n)
    k3, k4 = _row(w, 4, n), _row(w, 5, n)
    if h <= 0.0:
        xs[:] = x0
        return False
    # at the start point the FMU already holds (t, x0): only the derivatives are needed
    failed = _get_dx(f, rs, k1) if rs[S_AT_X0] != 0.0 else _deriv(f, rs, t, x0, k1)
    if failed:
        return True
    for i in range(x0.size):
        xs[i] = k1[i] * (0.5 * h) + x0[i]
    if _deriv(f, rs, t + 0.5 * h, xs, k2):
        return True
    for i in range(x0.size):
        xs[i] = k2[i] * (0.5 * h) + x0[i]
    if _deriv(f, rs, t + 0.5 * h, xs, k3):
        return True
    for i in range(x0.size):
        xs[i] = k3[i] * h + x0[i]
    if _deriv(f, rs, t + h, xs, k4):
        return True
    for i in range(x0.size):
        xs[i] = x0[i] + (((k2[i] + k3[i]) * 2.0 + k1[i]) + k4[i]) * (h / 6.0)
    return False


@njit(cache=True)
def _crossed(a, b) -> bool:  # noqa: ANN001
    # plain loops: numba compiles them (no generators)
    for i in range(a.size):  # noqa: SIM110
        if (a[i] > 0.0) != (b[i] > 0.0):
            return True
    return False


@njit(cache=True)
def _indicators(f, rs, z) -> bool:  # noqa: ANN001
    return z.size > 0 and fail(rs, GET_Z, ccall(f[GET_Z], (f[0], z.ctypes.data, z.size)))


@njit(cache=True)
def _locate(f, rs, w, zw, t, t_right) -> tuple[float, bool]:  # noqa: ANN001
    """Bisect [t, t_right] for the first crossing; the FMU is left at the right end point."""
    n, nz = w.size // 9, zw.size // 3
    x, xs, x_old, x_right = _row(w, 0, n), _row(w, 1, n), _row(w, 6, n), _row(w, 7, n)
    z, z_old, z_trial = _row(zw, 0, nz), _row(zw, 1, nz), _row(zw, 2, nz)
    left, right = t, t_right
    x_right[:] = xs
    rs[S_AT_X0] = 0.0
    tol = rs[S_TOL]
    while right - left > tol * max(1.0, abs(right)):
        mid = 0.5 * (left + right)
        x[:] = x_old
        if _rk4(f, rs, w, t, mid - t) or _set_point(f, rs, mid, xs, _row(w, 8, n)):
            return right, True
        if _indicators(f, rs, z_trial):
            return right, True
        if _crossed(z_old, z_trial):
            right = mid
            x_right[:] = xs
        else:
            left = mid
    x[:] = x_old
    if _set_point(f, rs, right, x_right, x):
        return right, True
    return right, _indicators(f, rs, z)


@njit(cache=True)
def _update_discrete(f, info, version) -> int:  # noqa: ANN001
    """fmi2NewDiscreteStates / fmi3UpdateDiscreteStates into ``info`` (zeroed first)."""
    info[:] = 0
    if version == 2:
        return ccall(f[NEW_DISCRETE], (f[0], info.ctypes.data))
    # FMI 3: five bool* (one int32 slot each), then the double* (bytes 24..31)
    needed, stop, nominals = info.ctypes.data, info[1:].ctypes.data, info[2:].ctypes.data
    values, defined, t_next = info[3:].ctypes.data, info[4:].ctypes.data, info[6:].ctypes.data
    return ccall(f[NEW_DISCRETE], (f[0], needed, stop, nominals, values, defined, t_next))


@njit(cache=True)
def event_iteration(f, rs, w, zw, ev, enter, version) -> int:  # noqa: ANN001
    """Event mode at the current time (MeModel.event_iteration); OK, TERMINATE or FMI_ERROR."""
    c, info, info_t = f[0], ev[0], ev[1]
    if enter and fail(rs, ENTER_EVENT, ccall(f[ENTER_EVENT], (c,))):
        return FMI_ERROR
    while True:
        if fail(rs, NEW_DISCRETE, _update_discrete(f, info, version)):
            return FMI_ERROR
        if info[0] == 0 or info[1] != 0:  # no new iteration needed, or terminate
            break
    terminate = info[1] != 0
    rs[S_TE] = info_t[3] if info[4] != 0 else np.nan
    if fail(rs, ENTER_CONTINUOUS, ccall(f[ENTER_CONTINUOUS], (c,))):
        return FMI_ERROR
    x = _row(w, 0, w.size // 9)
    if x.size and fail(rs, GET_X, ccall(f[GET_X], (c, x.ctypes.data, x.size))):
        return FMI_ERROR
    if _indicators(f, rs, _row(zw, 0, zw.size // 3)):
        return FMI_ERROR
    return TERMINATE if terminate else OK


@njit(cache=True)
def _completed(f, rs, flags) -> int:  # noqa: ANN001
    """completedIntegratorStep(noSetFMUStatePriorToCurrentPoint = true): (status) into flags."""
    flags[:] = 0
    return ccall(f[COMPLETED], (f[0], np.int32(1), flags.ctypes.data, flags[1:].ctypes.data))


@njit(cache=True)
def _substep(f, rs, w, zw, ev, t, t_end, version) -> tuple[float, int]:  # noqa: ANN001
    """One accepted step from t towards t_end (Rk4._substep); (time reached, code)."""
    n, nz = w.size // 9, zw.size // 3
    x, xs, x_old = _row(w, 0, n), _row(w, 1, n), _row(w, 6, n)
    z, z_old = _row(zw, 0, nz), _row(zw, 1, nz)
    te, tol = rs[S_TE], rs[S_TOL]
    slack = tol * max(1.0, abs(t_end))
    time_event = not np.isnan(te) and te <= t_end + slack
    t_next = t_end if (not time_event or te >= t_end - slack) else max(te, t)
    z_old[:] = z
    x_old[:] = x
    if _rk4(f, rs, w, t, t_next - t) or _set_point(f, rs, t_next, xs, x):
        return t_next, FMI_ERROR
    state_event = False
    if z.size:
        if _indicators(f, rs, z):
            return t_next, FMI_ERROR
        if _crossed(z_old, z):
            t_next, failed = _locate(f, rs, w, zw, t, t_next)
            if failed:
                return t_next, FMI_ERROR
            state_event = True
    step_event = False
    if rs[S_COMPLETED] != 0.0:
        flags = ev[2]
        if fail(rs, COMPLETED, _completed(f, rs, flags)):
            return t_next, FMI_ERROR
        if flags[1] != 0:
            return t_next, TERMINATE
        step_event = flags[0] != 0
    rs[S_AT_X0] = 1.0
    if time_event or state_event or step_event:
        rs[S_EVENTS] += 1.0
        rs[S_AT_X0] = 0.0
        return t_next, event_iteration(f, rs, w, zw, ev, True, version)
    return t_next, OK


@njit(cache=True)
def me_advance(f, rs, w, zw, ev, t0, t1, version) -> int:  # noqa: ANN001
    """Integrate the FMU from t0 to t1 with the inputs held (Rk4.advance)."""
    n, t = int(rs[S_SUBSTEPS]), t0
    for i in range(1, n + 1):
        t_end = t1 if i == n else t0 + (t1 - t0) * i / n
        while t < t_end:
            t, code = _substep(f, rs, w, zw, ev, t, t_end, version)
            if code != OK:
                return code
    return OK


@njit(cache=True)
def robot_advance(f, rs, w, zw, ev, t0, t1, version) -> int:  # noqa: ANN001
    """:func:`me_advance` with ``w`` (9, nx) and ``zw`` (3, nz): the compiled integrator of the
    generic path (slaves.compiled_rk4), FMI 2 or 3."""
    u = unmanaged
    w, zw, ev = u(w).reshape(w.size), u(zw).reshape(zw.size), (u(ev[0]), u(ev[1]), u(ev[2]))
    return me_advance(u(f), u(rs), w, zw, ev, t0, t1, version)
