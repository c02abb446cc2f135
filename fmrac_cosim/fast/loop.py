"""The compiled inner loop: an ME FMU integrated through its C functions, plus the controllers.

:func:`robot_advance` is :class:`fmrac_cosim.slaves.integrators.Rk4` call for call (RK4
substeps, time events cut the step, state events bisected to the tolerance taking the right
end point, ``completedIntegratorStep`` after each accepted step, the event iteration).
:func:`run_chunk` runs master steps (Gauss-Seidel: ctrl, robot, reference) until ``k_end``
or until the row buffer is full, so a whole batch of output intervals runs without Python.

Return codes: ``OK``, ``TERMINATE`` (the FMU asked to stop), ``FMI_ERROR`` (``err``: the
function's index in ``FMI2_FUNCTIONS`` and the status), ``DIVERGED``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .control import fmrac_step, rac_step, reference_advance, reference_outputs, signal
from .ffi import ccall

OK, TERMINATE, FMI_ERROR, DIVERGED = 0, 1, 2, 3
SET_TIME, SET_X, GET_DX, GET_Z, GET_X, COMPLETED, SET_REAL, GET_REAL = 1, 2, 3, 4, 5, 6, 7, 8
ENTER_EVENT, NEW_DISCRETE, ENTER_CONTINUOUS = 9, 10, 11
# robot state vector ``rs``: time event (nan: none), tolerance, substeps, needs completed step,
# "FMU at the start point" flag, failed function, its status, event count
S_TE, S_TOL, S_SUBSTEPS, S_COMPLETED, S_AT_X0, S_FN, S_STATUS, S_EVENTS = range(8)


@njit(cache=True)
def _fail(rs, fn, status) -> bool:  # noqa: ANN001
    if status > 1:
        rs[S_FN], rs[S_STATUS] = fn, status
        return True
    return False


@njit(cache=True)
def _deriv(f, rs, t, x, dx) -> bool:  # noqa: ANN001
    c, n = f[0], x.size
    if _fail(rs, SET_TIME, ccall(f[SET_TIME], (c, t))):
        return True
    if _fail(rs, SET_X, ccall(f[SET_X], (c, x.ctypes.data, n))):
        return True
    return _fail(rs, GET_DX, ccall(f[GET_DX], (c, dx.ctypes.data, n)))


@njit(cache=True)
def _set_point(f, rs, t, xs, x) -> bool:  # noqa: ANN001
    x[:] = xs
    if _fail(rs, SET_TIME, ccall(f[SET_TIME], (f[0], t))):
        return True
    return _fail(rs, SET_X, ccall(f[SET_X], (f[0], x.ctypes.data, x.size)))


@njit(cache=True)
def _rk4(f, rs, w, t, h) -> bool:  # noqa: ANN001
    """RK4 from (t, x0 = w[0]) over h into xs = w[1]; w[2:6] are k1..k4."""
    x0, xs, k1, k2, k3, k4 = w[0], w[1], w[2], w[3], w[4], w[5]
    if h <= 0.0:
        xs[:] = x0
        return False
    if rs[S_AT_X0] != 0.0:
        if _fail(rs, GET_DX, ccall(f[GET_DX], (f[0], k1.ctypes.data, k1.size))):
            return True
    elif _deriv(f, rs, t, x0, k1):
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
    return z.size > 0 and _fail(rs, GET_Z, ccall(f[GET_Z], (f[0], z.ctypes.data, z.size)))


@njit(cache=True)
def _locate(f, rs, w, zw, t, t_right) -> tuple[float, bool]:  # noqa: ANN001
    """Bisect [t, t_right] for the first crossing; the FMU is left at the right end point."""
    x, xs, x_old, x_right = w[0], w[1], w[6], w[7]
    z, z_old, z_trial = zw[0], zw[1], zw[2]
    left, right = t, t_right
    x_right[:] = xs
    rs[S_AT_X0] = 0.0
    tol = rs[S_TOL]
    while right - left > tol * max(1.0, abs(right)):
        mid = 0.5 * (left + right)
        x[:] = x_old
        if _rk4(f, rs, w, t, mid - t) or _set_point(f, rs, mid, xs, w[8]):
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
def event_iteration(f, rs, w, zw, info, info_t, enter) -> int:  # noqa: ANN001
    """Event mode at the current time; ``info``/``info_t``: fmi2EventInfo as int32/float64."""
    c = f[0]
    if enter and _fail(rs, ENTER_EVENT, ccall(f[ENTER_EVENT], (c,))):
        return FMI_ERROR
    terminate = False
    while True:
        if _fail(rs, NEW_DISCRETE, ccall(f[NEW_DISCRETE], (c, info.ctypes.data))):
            return FMI_ERROR
        terminate = terminate or info[1] != 0
        if info[0] == 0 or info[1] != 0:
            break
    rs[S_TE] = info_t[3] if info[4] != 0 else np.nan
    if _fail(rs, ENTER_CONTINUOUS, ccall(f[ENTER_CONTINUOUS], (c,))):
        return FMI_ERROR
    x = w[0]
    if x.size and _fail(rs, GET_X, ccall(f[GET_X], (c, x.ctypes.data, x.size))):
        return FMI_ERROR
    if _indicators(f, rs, zw[0]):
        return FMI_ERROR
    return TERMINATE if terminate else OK


@njit(cache=True)
def _substep(f, rs, w, zw, ev, t, t_end) -> tuple[float, int]:  # noqa: ANN001
    """One accepted step from t towards t_end (Rk4._substep); (time reached, code)."""
    x, xs, z, z_old, x_old = w[0], w[1], zw[0], zw[1], w[6]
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
        status = ccall(f[COMPLETED], (f[0], np.int32(1), flags.ctypes.data, flags[1:].ctypes.data))
        if _fail(rs, COMPLETED, status):
            return t_next, FMI_ERROR
        if flags[1] != 0:
            return t_next, TERMINATE
        step_event = flags[0] != 0
    rs[S_AT_X0] = 1.0
    if time_event or state_event or step_event:
        rs[S_EVENTS] += 1.0
        rs[S_AT_X0] = 0.0
        return t_next, event_iteration(f, rs, w, zw, ev[0], ev[1], True)
    return t_next, OK


@njit(cache=True)
def robot_advance(f, rs, w, zw, ev, t0, t1) -> int:  # noqa: ANN001
    """Integrate the FMU from t0 to t1 with the inputs held (Rk4.advance)."""
    n, t = int(rs[S_SUBSTEPS]), t0
    for i in range(1, n + 1):
        t_end = t1 if i == n else t0 + (t1 - t0) * i / n
        while t < t_end:
            t, code = _substep(f, rs, w, zw, ev, t, t_end)
            if code != OK:
                return code
    return OK


@njit(cache=True)
def _within(v, index, bound) -> bool:  # noqa: ANN001
    """Whether ``v[index]`` are all in [-bound, bound] (NaN is not)."""
    for i in index:  # noqa: SIM110 - numba compiles plain loops, not generators
        if not (-bound <= v[i] <= bound):
            return False
    return True


@njit(cache=True)
def read_recorded(f, rs, vr_rec, rec) -> bool:  # noqa: ANN001
    """The recorded plant variables into ``rec``; True if the call failed."""
    if vr_rec.size == 0:
        return False
    status = ccall(f[GET_REAL], (f[0], vr_rec.ctypes.data, vr_rec.size, rec.ctypes.data))
    return _fail(rs, GET_REAL, status)


@njit(cache=True)
def record(rec, colsrc, yref, u, row) -> None:  # noqa: ANN001
    """The recorded columns (after ``row[0]``, the time) from plant, reference and controller."""
    for j in range(colsrc.shape[0]):
        src, i = colsrc[j, 0], colsrc[j, 1]
        row[1 + j] = rec[i] if src == 0 else (yref[i] if src == 1 else u[i])


@njit(cache=True)
def start_row(f, rs, ctl, io, t0, row) -> bool:  # noqa: ANN001
    """Reference outputs at ``t0`` into ``ctl``, then the row at ``t0``; True if a call failed."""
    rp, xm, r, yref, u = ctl[6], ctl[7], ctl[8], ctl[9], ctl[10]
    signal(rp, t0, r)
    reference_outputs(rp, xm, r, yref)
    if read_recorded(f, rs, io[2], io[3]):
        return True
    record(io[3], io[4], yref, u, row)
    row[0] = t0
    return False


@njit(cache=True)
def run_chunk(f, rs, w, zw, ev, ctl, io, grid, rows, k, k_end):  # noqa: ANN001, ANN201
    """Master steps k .. k_end - 1 (or until ``rows`` is full); returns (code, k, rows filled).

    ``ctl = (kind, cp, phi, xz, aux, theta, rp, xm, r, yref, u, xin)``, ``io = (vr_in, vr_tau,
    vr_rec, rec, colsrc, chk)``, ``grid = (start, step, stop, n_steps, every, bound)``; the
    divergence check covers the values the generic path holds (``chk``: all of ``xin`` and
    ``rec``, the reference and controller outputs that are connected or recorded).
    """
    kind, cp, phi, xz, aux, theta, rp, xm, r, yref, u, xin = ctl
    vr_in, vr_tau, vr_rec, rec, colsrc, chk = io
    start, step, stop, n_steps, every, bound = grid
    c, n_rows = f[0], 0
    while k < k_end and n_rows < rows.shape[0]:
        t = start + k * step
        if kind == 0:
            fmrac_step(cp, phi, xz, aux, xin, yref[0:4], yref[4:6], step, u)
        else:
            rac_step(cp, theta, xin, yref, step, u)
        status = ccall(f[SET_REAL], (c, vr_tau.ctypes.data, vr_tau.size, u.ctypes.data))
        if _fail(rs, SET_REAL, status):
            return FMI_ERROR, k, n_rows
        code = robot_advance(f, rs, w, zw, ev, t, t + step)
        if code != OK:
            return code, k, n_rows
        reference_advance(rp, xm, t, step, r)
        reference_outputs(rp, xm, r, yref)
        status = ccall(f[GET_REAL], (c, vr_in.ctypes.data, vr_in.size, xin.ctypes.data))
        if _fail(rs, GET_REAL, status) or read_recorded(f, rs, vr_rec, rec):
            return FMI_ERROR, k + 1, n_rows
        k += 1
        diverged = not (
            _within(xin, chk[0], bound)
            and _within(rec, chk[1], bound)
            and _within(yref, chk[2], bound)
            and _within(u, chk[3], bound)
        )
        if k % every == 0 or k == n_steps or diverged:
            row = rows[n_rows]
            row[0] = stop if k == n_steps else start + k * step
            record(rec, colsrc, yref, u, row)
            n_rows += 1
        if diverged:
            return DIVERGED, k, n_rows
    return OK, k, n_rows
