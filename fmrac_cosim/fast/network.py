"""The flat tables of :mod:`.nodes` built from the initialised slaves, and kept in sync.

``Network(config, system, nodes)`` lays out the bus (``System.values`` flattened, slaves in
system order), the input gathers (``System.ports`` bindings) and each node's workspace.
Kernel nodes work on their slave's own ``u``, ``y``, ``s``, ``p`` (its compiled form) through
their addresses, so they need no syncing. :meth:`Network.push` writes the ME FMUs' compiled
state back into the slaves and :meth:`Network.pull` reads it again, around scenario events
applied in Python.
"""

from __future__ import annotations

import numpy as np

from ..config.model import RunConfig
from ..errors import SimulationError
from ..master.system import System
from . import nodes as nd_
from .ffi import FUNCTIONS, N_FUNCTIONS, fmu_table
from .me import (
    FMI_ERROR,
    GET_REAL,
    KERNEL_ERROR,
    RS_SIZE,
    S_EVENTS,
    S_TE,
    SET_REAL,
    event_scratch,
    new_state,
)
from .plan import KERNEL, ME, Node, compiled_form


def _address(a: np.ndarray) -> int:
    assert a.flags.c_contiguous
    return int(a.ctypes.data)


class Network:
    """The compiled loop's ``net``, ``busv``, ``gat`` and ``cols`` for a system."""

    def __init__(self, config: RunConfig, system: System, nodes: list[Node]) -> None:
        self.system, self.nodes = system, nodes
        n = len(nodes)
        self.nd = np.zeros((n, nd_.N_COLUMNS), dtype=np.int64)
        self.nd[:, [nd_.N_FMU, nd_.N_ME, nd_.N_PY]] = -1  # none
        self.forms = [
            compiled_form(node.name, node.slave, port) if node.kind == KERNEL else None
            for node, port in zip(nodes, system.ports)
        ]
        self._bus(system)
        self._gathers(system)
        self._fmus()
        self._kernels()
        order = list(config.algorithm.order) or list(config.components)
        self.order = np.array([system.names.index(name) for name in order], dtype=np.int64)
        jacobi = config.algorithm.type == "jacobi"
        self.ev = event_scratch()
        self.net = (
            self.nd, self.order, jacobi, self.ftab, self.rs, self.mex, self.wflat, self.zflat,
            self.ev, self.py,
        )  # fmt: skip
        self.err = np.zeros(4)
        self.pull()

    # -- layout ---------------------------------------------------------------------------------
    def _bus(self, system: System) -> None:
        sizes = [len(p.output_handles) for p in system.ports]
        self.offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
        size = int(self.offsets[-1])
        self.bus = np.concatenate([*system.values, np.zeros(0)]).astype(float)
        pos, vr = np.zeros(size, dtype=np.int64), np.zeros(size, dtype=np.uint32)
        scale, offset = np.ones(size), np.zeros(size)
        for i, (node, port) in enumerate(zip(self.nodes, system.ports)):
            o, handles = int(self.offsets[i]), port.output_handles
            self.nd[i, nd_.N_OUT], self.nd[i, nd_.N_NOUT] = o, len(handles)
            segment = slice(o, o + len(handles))
            form = self.forms[i]
            if form is not None:
                pos[segment] = form.y_index
                continue
            vr[segment] = [node.fmu._md_vars[h].valueReference for h in handles.tolist()]
            t = node.mapped._transform(handles) if node.mapped and len(handles) else None
            if t is not None:
                scale[segment], offset[segment] = t
                self.nd[i, nd_.N_OUT_TF] = 1
        self.busv = (self.bus, pos, vr, scale, offset)
        self.cols = np.array(
            [self.offsets[i] + p for i, p in system.column_positions()], dtype=np.int64
        )

    def _gathers(self, system: System) -> None:
        src, dst, vr, scale, offset, tf = [], [], [], [], [], []
        for i, (node, port) in enumerate(zip(self.nodes, system.ports)):
            self.nd[i, nd_.N_IN] = len(src)
            for b in port.bindings:
                t = node.mapped._transform(b.target_handles) if node.mapped else None
                for j, (p, h) in enumerate(zip(b.source_positions, b.target_handles)):
                    src.append(int(self.offsets[b.source] + p))
                    dst.append(int(h))
                    fmu = node.fmu
                    vr.append(fmu._md_vars[int(h)].valueReference if fmu is not None else 0)
                    scale.append(1.0 if t is None else float(t[0][j]))
                    offset.append(0.0 if t is None else float(t[1][j]))
                    tf.append(0.0 if t is None else 1.0)
            self.nd[i, nd_.N_NIN] = len(src) - self.nd[i, nd_.N_IN]
            form = self.forms[i]
            if form is not None:  # positions in the slave's u, for the handles in this order
                dst[self.nd[i, nd_.N_IN] :] = form.u_index.tolist()
        self.gat = (
            np.array(src, dtype=np.int64), np.array(dst, dtype=np.int64),
            np.array(vr, dtype=np.uint32), np.array(scale, dtype=float),
            np.array(offset, dtype=float), np.array(tf, dtype=float), np.zeros(len(src)),
        )  # fmt: skip

    def _fmus(self) -> None:
        fmus = [node for node in self.nodes if node.fmu is not None]
        mes = [node for node in fmus if node.kind == ME]
        self.ftab = np.zeros((len(fmus), 1 + N_FUNCTIONS), dtype=np.int64)
        self.rs = np.zeros((len(mes), RS_SIZE))
        self.mex = np.zeros((len(mes), 4), dtype=np.int64)
        w_size = z_size = 0
        for i, node in enumerate(self.nodes):
            if node.fmu is None:
                continue
            f = fmus.index(node)
            self.nd[i, nd_.N_KIND], self.nd[i, nd_.N_VER], self.nd[i, nd_.N_FMU] = (
                node.kind, node.version, f,
            )  # fmt: skip
            self.ftab[f] = fmu_table(node.fmu.instance)
            if node.kind != ME:
                continue
            m, model, solver = mes.index(node), node.fmu.model, node.fmu.solver
            self.nd[i, nd_.N_ME] = m
            self.mex[m] = (w_size, model.nx, z_size, model.nz)
            w_size, z_size = w_size + 9 * model.nx, z_size + 3 * model.nz
            self.rs[m] = new_state(
                solver.event_tolerance, solver.substeps, model.needs_completed_step
            )
        self.wflat, self.zflat = np.zeros(w_size), np.zeros(z_size)

    def _kernels(self) -> None:
        kernels = [i for i, node in enumerate(self.nodes) if node.kind == KERNEL]
        self.py = np.zeros((len(kernels), nd_.P_COLUMNS), dtype=np.int64)
        for r, i in enumerate(kernels):
            form = self.forms[i]
            assert form is not None
            self.nd[i, nd_.N_KIND], self.nd[i, nd_.N_PY] = KERNEL, r
            for j, a in enumerate((form.u, form.y, form.s, form.p)):
                self.py[r, 2 * j], self.py[r, 2 * j + 1] = _address(a), a.size
            self.py[r, nd_.P_KERNEL] = form.kernel

    # -- sync with the slaves -------------------------------------------------------------------
    def _me_rows(self, i: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        m = int(self.nd[i, nd_.N_ME])
        wo, nx, zo, nz = (int(v) for v in self.mex[m])
        return self.rs[m], self.wflat[wo : wo + nx], self.zflat[zo : zo + nz]

    def push(self, t: float) -> None:
        """Write the compiled states into the slaves (before Python touches them)."""
        for i, node in enumerate(self.nodes):
            if node.fmu is not None:
                node.fmu.instance.time = t
            if node.kind == ME:
                rs, x, z = self._me_rows(i)
                model = node.fmu.model
                model.x[:], model.z[:] = x, z
                model.next_time_event = None if np.isnan(rs[S_TE]) else float(rs[S_TE])
            elif node.kind == KERNEL:
                node.slave.compiled_advanced(t)

    def pull(self) -> None:
        """Read the ME FMUs' states from the slaves (after Python changed them)."""
        for i, node in enumerate(self.nodes):
            if node.kind == ME:
                rs, x, z = self._me_rows(i)
                model = node.fmu.model
                x[:], z[:] = model.x, model.z
                rs[S_TE] = np.nan if model.next_time_event is None else model.next_time_event

    # -- outcomes -------------------------------------------------------------------------------
    @property
    def n_events(self) -> int:
        """Event iterations the ME FMUs' integrators ran (time, state and step events)."""
        return int(np.sum(self.rs[:, S_EVENTS]))

    def raise_error(self, code: int, h: float) -> None:
        """Raise what the generic path raises for a failed step (``err``, ``code``)."""
        i, fn, status, t = int(self.err[0]), int(self.err[1]), int(self.err[2]), self.err[3]
        node = self.nodes[i]
        if code == KERNEL_ERROR:
            node.slave.compiled_failure(status, t, h)
        assert node.fmu is not None and node.fmu.instance is not None
        if code == FMI_ERROR:  # the FMU's time as the generic path has it at that call
            after = fn == GET_REAL or (node.kind == ME and fn != SET_REAL)
            node.fmu.instance.time = t + h if after else t
            node.fmu.instance.check(status, FUNCTIONS[node.version][fn - 1])
        stop = t + h
        message = f"FMU {node.name!r} asked to terminate the simulation at t = {stop:.9g} s"
        raise SimulationError(message, time=stop)
