"""Compiled kernels of one node: gather its inputs from the bus, step it, read its outputs.

The tables (built by :mod:`fmrac_cosim.fast.network`) are flat arrays with per-node offsets,
so one compiled loop serves any number of nodes of any kinds:

- ``net = (nd, order, jacobi, ftab, rs, mex, wflat, zflat, ev, py)``: ``nd`` one row per
  node (``N_*`` columns), ``ftab`` the FMUs' address tables, ``rs``/``mex`` per ME FMU its
  state vector and its (offset, nx, offset, nz) into ``wflat``/``zflat``, ``ev`` the shared
  FMI scratch, ``py`` per kernel node (a Python slave's compiled form) the addresses and sizes
  of its ``u``, ``y``, ``s``, ``p`` arrays and its kernel (``P_*`` columns);
- ``busv = (bus, bus_pos, vr_out, out_scale, out_offset)``: ``bus`` every node's held outputs
  (``System.values`` flattened), per entry its position in a kernel node's ``y``, the value
  reference of an FMU output and the map's transform;
- ``gat = (src, dst, vr_in, in_scale, in_offset, in_tf, values)``: per connected input its
  bus index, its position in a kernel node's ``u`` or the FMU's value reference, the map's
  inverse transform and a buffer for the values set.

``err = [node, function, status, time]`` describes a failure.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .ffi import ccall, f64_view
from .me import DO_STEP, FMI_ERROR, GET_REAL, KERNEL_ERROR, OK, S_FN, S_STATUS, SET_REAL, me_advance
from .plan import CS, ME

N_KIND, N_VER, N_FMU, N_ME, N_OUT, N_NOUT, N_IN, N_NIN, N_PY, N_OUT_TF = range(10)
N_COLUMNS = 10
P_U, P_NU, P_Y, P_NY, P_S, P_NS, P_P, P_NP, P_KERNEL = range(9)
P_COLUMNS = 9


@njit(cache=True, inline="always")
def _failed(err, i, fn, status) -> bool:  # noqa: ANN001
    if status > 1:
        err[0], err[1], err[2] = i, fn, status
        return True
    return False


@njit(cache=True, inline="always")
def _reals(f, fn, version, vrs, values) -> int:  # noqa: ANN001
    """fmi2SetReal/GetReal or fmi3SetFloat64/GetFloat64 (``fn``) of ``values`` at ``vrs``."""
    n = vrs.size
    if version == 2:
        return ccall(f[fn], (f[0], vrs.ctypes.data, n, values.ctypes.data))
    return ccall(f[fn], (f[0], vrs.ctypes.data, n, values.ctypes.data, n))


@njit(cache=True, inline="always")
def gather(i, net, bus, gat, err) -> int:  # noqa: ANN001
    """Node i's connected inputs from ``bus`` (set in the FMU, or written into the slave's u)."""
    nd = net[0]
    o, n = nd[i, N_IN], nd[i, N_NIN]
    if n == 0:
        return OK
    src = gat[0]
    if nd[i, N_KIND] <= CS:  # an FMU (ME or CS)
        scale, offset, tf, values = gat[3], gat[4], gat[5], gat[6]
        for j in range(o, o + n):
            v = bus[src[j]]
            values[j] = (v - offset[j]) / scale[j] if tf[j] != 0.0 else v
        f, vrs = net[3][nd[i, N_FMU]], gat[2][o : o + n]
        status = _reals(f, SET_REAL, nd[i, N_VER], vrs, values[o : o + n])
        return FMI_ERROR if _failed(err, i, SET_REAL, status) else OK
    dst, r = gat[1], nd[i, N_PY]
    u = f64_view(net[9][r, P_U], net[9][r, P_NU])
    for j in range(o, o + n):
        u[dst[j]] = bus[src[j]]
    return OK


@njit(cache=True, inline="always")
def _step_me(i, net, t, h, err) -> int:  # noqa: ANN001
    nd, rs, mex, wflat, zflat = net[0], net[4], net[5], net[6], net[7]
    m = nd[i, N_ME]
    wo, nx, zo, nz = mex[m, 0], mex[m, 1], mex[m, 2], mex[m, 3]
    w, zw = wflat[wo : wo + 9 * nx], zflat[zo : zo + 3 * nz]
    f = net[3][nd[i, N_FMU]]
    code = me_advance(f, rs[m], w, zw, net[8], t, t + h, nd[i, N_VER])
    if code != OK:
        err[0], err[1], err[2] = i, rs[m, S_FN], rs[m, S_STATUS]
    return code


@njit(cache=True, inline="always")
def _step_cs(i, net, t, h, err) -> int:  # noqa: ANN001
    """doStep(t, h, noSetFMUStatePriorToCurrentPoint = true); FMI 3's flags are ignored, as
    the generic Co-Simulation slave ignores them."""
    nd, info, info_t = net[0], net[8][0], net[8][1]
    f = net[3][nd[i, N_FMU]]
    one = np.int32(1)
    if nd[i, N_VER] == 2:
        status = ccall(f[DO_STEP], (f[0], t, h, one))
    else:
        info[:] = 0
        flags = (info.ctypes.data, info[1:].ctypes.data, info[2:].ctypes.data)
        last = info_t[3:].ctypes.data
        status = ccall(f[DO_STEP], (f[0], t, h, one, flags[0], flags[1], flags[2], last))
    return FMI_ERROR if _failed(err, i, DO_STEP, status) else OK


@njit(cache=True, inline="always")
def _step_kernel(i, net, t, h, err) -> int:  # noqa: ANN001
    py, r = net[9], net[0][i, N_PY]
    status = ccall(py[r, P_KERNEL], (t, h, py[r, P_U], py[r, P_Y], py[r, P_S], py[r, P_P]))
    if status != 0:
        err[0], err[1], err[2] = i, 0, status
        return KERNEL_ERROR
    return OK


@njit(cache=True, inline="always")
def step(i, net, t, h, err) -> int:  # noqa: ANN001
    """Advance node i from t to t + h with its inputs held."""
    kind = net[0][i, N_KIND]
    if kind == ME:
        return _step_me(i, net, t, h, err)
    if kind == CS:
        return _step_cs(i, net, t, h, err)
    return _step_kernel(i, net, t, h, err)


@njit(cache=True, inline="always")
def read(i, net, busv, err) -> int:  # noqa: ANN001
    """Node i's held outputs into its segment of the bus (FMU outputs mapped as MappedSlave)."""
    nd = net[0]
    o, n = nd[i, N_OUT], nd[i, N_NOUT]
    if n == 0:
        return OK
    bus = busv[0]
    if nd[i, N_KIND] <= CS:  # an FMU (ME or CS)
        f, vrs = net[3][nd[i, N_FMU]], busv[2][o : o + n]
        status = _reals(f, GET_REAL, nd[i, N_VER], vrs, bus[o : o + n])
        if _failed(err, i, GET_REAL, status):
            return FMI_ERROR
        if nd[i, N_OUT_TF] != 0:
            scale, offset = busv[3], busv[4]
            for j in range(o, o + n):
                bus[j] = bus[j] * scale[j] + offset[j]
        return OK
    pos, r = busv[1], nd[i, N_PY]
    y = f64_view(net[9][r, P_Y], net[9][r, P_NY])
    for j in range(o, o + n):
        bus[j] = y[pos[j]]
    return OK
