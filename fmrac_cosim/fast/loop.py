"""The compiled master: communication steps over the nodes, like the generic master.

:func:`run_chunk` runs master steps until ``k_end`` or until the row buffer is full, so a
whole batch of output intervals runs without Python. A step is
:class:`~fmrac_cosim.master.algorithm.GaussSeidel` (per node in ``order``: gather its inputs
from the bus, step it, read its outputs into the bus) or
:class:`~fmrac_cosim.master.algorithm.Jacobi` (all gather from the previous point's bus, then
all step, then all read); then the divergence check over the whole bus
(``Execution._check``) and the row of recorded columns (bus entries ``cols``).

Return codes (:mod:`.me`): ``OK``, ``TERMINATE`` (an FMU asked to stop), ``FMI_ERROR`` and
``KERNEL_ERROR`` (``err`` says which node, function and status), ``DIVERGED``. Each row is
formatted into the CSV's chunk buffer as it is recorded (:func:`.csvfmt.append_row`).
"""

from __future__ import annotations

import math

from numba import njit

from .csvfmt import C_ON, append_row
from .ffi import unmanaged
from .me import DIVERGED, OK
from .nodes import N_NOUT, N_OUT, gather, read, step


@njit(cache=True, inline="always")
def master_step(net, busv, gat, t, h, err) -> int:  # noqa: ANN001
    """One communication step from t over h (Gauss-Seidel or Jacobi); a return code.

    Gauss-Seidel: one pass, each node gathers, steps and reads. Jacobi: three passes, all
    gather (from the previous point's bus), then all step, then all read."""
    order, jacobi, bus = net[1], net[2], busv[0]
    for phase in range(3 if jacobi else 1):
        for i in order:
            code = OK
            if not jacobi or phase == 0:
                code = gather(i, net, bus, gat, err)
            if code == OK and (not jacobi or phase == 1):
                code = step(i, net, t, h, err)
            if code == OK and (not jacobi or phase == 2):
                code = read(i, net, busv, err)
            if code != OK:
                return code
    return OK


@njit(cache=True, inline="always")
def diverged(nd, bus, bound) -> bool:  # noqa: ANN001
    """Execution._check per node: a non-finite sum or a value beyond ``bound``."""
    for i in range(nd.shape[0]):
        o, n = nd[i, N_OUT], nd[i, N_NOUT]
        if n == 0:
            continue
        total, largest = 0.0, 0.0
        for j in range(o, o + n):
            total += bus[j]
            largest = max(largest, abs(bus[j]))
        if total != total or abs(total) == math.inf or largest > bound:
            return True
    return False


@njit(cache=True, inline="always")
def record(bus, cols, t, row) -> None:  # noqa: ANN001
    """The row at ``t``: the time, then the recorded bus entries."""
    row[0] = t
    for j in range(cols.size):
        row[1 + j] = bus[cols[j]]


@njit(cache=True, inline="always")
def _borrowed(net, busv, gat):  # noqa: ANN001, ANN202
    """The tables as :func:`.ffi.unmanaged` views (no reference counting in the loop)."""
    u = unmanaged
    ev = (u(net[8][0]), u(net[8][1]), u(net[8][2]))
    net = (
        u(net[0]), u(net[1]), net[2], u(net[3]), u(net[4]), u(net[5]), u(net[6]), u(net[7]),
        ev, u(net[9]),
    )  # fmt: skip
    busv = (u(busv[0]), u(busv[1]), u(busv[2]), u(busv[3]), u(busv[4]))
    gat = (u(gat[0]), u(gat[1]), u(gat[2]), u(gat[3]), u(gat[4]), u(gat[5]), u(gat[6]))
    return net, busv, gat


@njit(cache=True)
def run_chunk(net, busv, gat, grid, cols, csv, rows, err, k, k_end):  # noqa: ANN001, ANN201
    """Master steps k .. k_end - 1 (or until ``rows`` is full); returns (code, k, rows filled).

    ``grid = (start, step, stop, n_steps, every, bound)``, ``csv = (sink, byte buffer)`` of
    :class:`.csvfmt.ChunkCsv`; on a failure ``err[3]`` is the time of the step that failed and
    ``k`` its index.
    """
    start, h, stop, n_steps, every, bound = grid
    net, busv, gat = _borrowed(net, busv, gat)
    cols, rows, err = unmanaged(cols), unmanaged(rows), unmanaged(err)
    sink, line = unmanaged(csv[0]), unmanaged(csv[1])
    nd, bus, n_rows = net[0], busv[0], 0
    while k < k_end and n_rows < rows.shape[0]:
        t = start + k * h
        code = master_step(net, busv, gat, t, h, err)
        if code != OK:
            err[3] = t
            return code, k, n_rows
        k += 1
        out = diverged(nd, bus, bound)
        if k % every == 0 or k == n_steps or out:
            row = rows[n_rows]
            record(bus, cols, stop if k == n_steps else start + k * h, row)
            n_rows += 1
            if sink[C_ON] != 0:
                append_row(sink, row, line)
        if out:
            return DIVERGED, k, n_rows
    return OK, k, n_rows
