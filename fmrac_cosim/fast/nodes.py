"""Compiled kernels of one node: gather its inputs from the bus, step it, read its outputs.

The tables (built by :mod:`fmrac_cosim.fast.network`) are flat arrays with per-node offsets,
so one compiled loop serves any number of nodes of any kinds:

- ``net = (nd, order, jacobi, ftab, rs, mex, wflat, zflat, ev, py, ws, pv)``: ``nd`` one row
  per node (``N_*`` columns), ``ftab`` the FMUs' address tables, ``rs``/``mex`` per ME FMU its
  state vector and its (offset, nx, offset, nz) into ``wflat``/``zflat``, ``ev`` the shared
  FMI scratch, ``py`` per Python node the addresses and sizes of its ``u``, ``y``, ``s``,
  ``pv`` arrays and its kernel (``P_*`` columns), ``ws``/``pv`` controller states/parameters;
- ``busv = (bus, bus_pos, vr_out, out_scale, out_offset)``: ``bus`` every node's held outputs
  (``System.values`` flattened), per entry its position in a Python node's ``y``, the value
  reference of an FMU output and the map's transform;
- ``gat = (src, dst, vr_in, in_scale, in_offset, in_tf, values)``: per connected input its
  bus index, its position in a Python node's ``u`` or the FMU's value reference, the map's
  inverse transform and a buffer for the values set.

``err = [node, function, status, time]`` describes a failure.
"""

from __future__ import annotations

from numba import njit

from ..fmi.native import (
    DO_STEP,
    FMI_ERROR,
    GET_REAL,
    OK,
    SET_REAL,
    ccall,
    do_step,
    f64_view,
    get_reals,
    set_reals,
)
from ..slaves.rk4 import S_FN, S_STATUS, me_advance
from .control import (
    C_SIZE,
    F_SIZE,
    FMRAC_AUX,
    fmrac_step,
    pd_step,
    rac_step,
    reference_advance,
    reference_outputs,
    signal_source_value,
)
from .plan import CS, FMRAC, KERNEL, ME, PD, RAC, REF, SIGNAL

# the loop's own return codes, after the FMU steps' OK, TERMINATE (1) and FMI_ERROR
DIVERGED, KERNEL_ERROR = 3, 4

N_KIND, N_VER, N_FMU, N_ME, N_OUT, N_NOUT, N_IN, N_NIN, N_WS, N_PV, N_PY, N_OUT_TF = range(12)
N_COLUMNS = 12
P_U, P_NU, P_Y, P_NY, P_S, P_NS, P_P, P_NP, P_KERNEL = range(9)
P_COLUMNS = 9
# controller workspaces (ws: xm, r | phi, xz, aux | theta) and parameter vectors (pv), per kind
REF_WS, FMRAC_WS, RAC_WS, PD_WS, SIGNAL_WS = 6, 60 + FMRAC_AUX, 2, 0, 0
REF_PV, FMRAC_PV, RAC_PV, PD_PV, SIGNAL_PV = 8, F_SIZE, C_SIZE, 4, 5


@njit(cache=True, inline="always")
def _failed(err, i, fn, status) -> bool:  # noqa: ANN001
    if status > 1:
        err[0], err[1], err[2] = i, fn, status
        return True
    return False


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
        status = set_reals(f, nd[i, N_VER], vrs, values[o : o + n])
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
    nd = net[0]
    status = do_step(net[3][nd[i, N_FMU]], nd[i, N_VER], t, h, net[8][0])
    return FMI_ERROR if _failed(err, i, DO_STEP, status) else OK


@njit(cache=True, inline="always")
def _step_python(i, net, t, h, err) -> int:  # noqa: ANN001
    nd, py, ws, pv = net[0], net[9], net[10], net[11]
    kind, r = nd[i, N_KIND], nd[i, N_PY]
    if kind == KERNEL:
        status = ccall(py[r, P_KERNEL], (t, h, py[r, P_U], py[r, P_Y], py[r, P_S], py[r, P_P]))
        if status != 0:
            err[0], err[1], err[2] = i, 0, status
            return KERNEL_ERROR
        return OK
    u, y = f64_view(py[r, P_U], py[r, P_NU]), f64_view(py[r, P_Y], py[r, P_NY])
    w, p = nd[i, N_WS], nd[i, N_PV]
    if kind == REF:
        xm, r = ws[w : w + 4], ws[w + 4 : w + 6]
        rp = pv[p : p + REF_PV]
        reference_advance(rp, xm, t, h, r)
        reference_outputs(rp, xm, r, y)
    elif kind == FMRAC:
        phi, xz, aux = ws[w : w + 30], ws[w + 30 : w + 60], ws[w + 60 : w + FMRAC_WS]
        fmrac_step(pv[p : p + FMRAC_PV], phi, xz, aux, u[0:4], u[4:8], u[8:10], h, y)
    elif kind == RAC:
        rac_step(pv[p : p + RAC_PV], ws[w : w + 2], u[0:4], u[4:8], u[8:10], h, y)
    elif kind == PD:
        pd_step(pv[p : p + PD_PV], u, y)
    elif kind == SIGNAL:
        y[0] = signal_source_value(pv[p : p + SIGNAL_PV], t + h)
    return OK


@njit(cache=True, inline="always")
def step(i, net, t, h, err) -> int:  # noqa: ANN001
    """Advance node i from t to t + h with its inputs held."""
    kind = net[0][i, N_KIND]
    if kind == ME:
        return _step_me(i, net, t, h, err)
    if kind == CS:
        return _step_cs(i, net, t, h, err)
    return _step_python(i, net, t, h, err)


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
        status = get_reals(f, nd[i, N_VER], vrs, bus[o : o + n])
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
