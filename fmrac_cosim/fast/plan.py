"""What the fast path supports: a RunConfig and its built system, checked node by node.

A node is one component: an FMU (FMI 2 or 3) as Model Exchange with our ``rk4`` or as
Co-Simulation, optionally under a linear ``map`` (:class:`~fmrac_cosim.slaves.mapped.MappedSlave`);
or a Python slave that offers its step as a compiled kernel (``Slave.compiled_form``: the
built-in ``reference_model``, ``fmrac``, ``rac``, ``pd`` and ``signal`` slaves, a
:class:`~fmrac_cosim.slaves.kernel.KernelSlave`). Any wiring, Gauss-Seidel in any order or
Jacobi, scenario events. FMU signals (connected or recorded) must be Real/Float64 scalars.
Anything else raises :class:`FastPathUnsupported` saying why.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..config.model import RunConfig
from ..errors import FmracError
from ..master.system import SlavePorts, System
from ..slaves.base import CompiledForm, Slave
from ..slaves.fmu_common import FmuSlave
from ..slaves.fmu_cs import CoSimulationSlave
from ..slaves.fmu_me import ModelExchangeSlave
from ..slaves.mapped import MappedSlave

ME, CS, KERNEL = range(3)
_REAL = ("Real", "Float64")


class FastPathUnsupported(FmracError, NotImplementedError):
    """The config is outside what the fast path runs; use the generic path.

    A usage error when the fast path is required (``--path fast``): exit code 2."""

    exit_code = 2


@dataclass
class Node:
    """One component as the compiled loop sees it."""

    name: str
    kind: int  # ME, CS or KERNEL
    slave: Slave  # as the system holds it (mapped or not)
    fmu: FmuSlave | None = None  # the FMU slave under a map, or the slave itself
    mapped: MappedSlave | None = None

    @property
    def version(self) -> int:
        return self.fmu.archive.fmi_version if self.fmu is not None else 0


def require(condition: bool, reason: str) -> None:
    """Raise FastPathUnsupported("fast path: <reason>") unless ``condition``."""
    if not condition:
        raise FastPathUnsupported(f"fast path: {reason}")


def check_config(config: RunConfig) -> None:
    """The checks that need no built system (cheap: no FMU is loaded)."""
    require(config.algorithm.type in ("gauss_seidel", "jacobi"), "unknown coupling algorithm")
    for name, c in config.components.items():
        isolation = getattr(c, "isolation", None)
        require(
            isolation in (None, "none"),
            f"component {name!r} has isolation {isolation!r} (the FMU runs in another process)",
        )
        if c.fmu is not None and c.interface != "co_simulation" and c.solver_given:
            require(
                c.solver.method == "rk4",
                f"component {name!r}: solver {c.solver.method!r} (only rk4 is compiled)",
            )


def make_nodes(system: System) -> list[Node]:
    """The nodes of ``system`` in its slave order; FastPathUnsupported if one is not supported.

    A Python slave's compiled form is asked for here, on the built system, to decide before
    the run starts (the built-in and kernel slaves allocate their arrays when built); the
    network takes it again after the slaves' initialisation."""
    slaves, ports = (system.slaves[name] for name in system.names), system.ports
    nodes = [_node(name, s, port) for name, s, port in zip(system.names, slaves, ports)]
    for i, node in enumerate(nodes):
        if node.fmu is not None:
            _check_fmu_signals(node, system, i)
    return nodes


def _node(name: str, slave: Slave, port: SlavePorts) -> Node:
    """The node of an FMU slave (mapped or not) or of a Python slave with a compiled form."""
    mapped = slave if isinstance(slave, MappedSlave) else None
    inner = mapped.inner if mapped is not None else slave
    require(mapped is None or type(mapped) is MappedSlave, f"{name!r}: unknown slave wrapper")
    if type(inner) is ModelExchangeSlave:
        method = inner.solver.method
        require(method == "rk4", f"component {name!r}: solver {method!r} (only rk4 is compiled)")
        return Node(name, ME, slave, inner, mapped)
    if type(inner) is CoSimulationSlave:
        return Node(name, CS, slave, inner, mapped)
    require(mapped is None, f"component {name!r}: a map on a slave that is not an FMU")
    compiled_form(name, slave, port)
    return Node(name, KERNEL, slave)


def compiled_form(name: str, slave: Slave, port: SlavePorts) -> CompiledForm:
    """The slave's compiled form for the inputs the loop sets (the connected ones, in binding
    order) and the outputs it reads; FastPathUnsupported with the slave's reason if none."""
    inputs = np.array([int(h) for b in port.bindings for h in b.target_handles], dtype=np.int64)
    form = slave.compiled_form(inputs, port.output_handles)
    require(not isinstance(form, str), f"component {name!r}: {form}")
    assert isinstance(form, CompiledForm)
    maps = (form.in_scale, form.in_offset, form.out_scale, form.out_offset)
    require(all(m is None for m in maps), f"component {name!r}: a compiled form with a map")
    return form


def _check_fmu_signals(node: Node, system: System, i: int) -> None:
    """Connected and recorded variables of an FMU node must be Real/Float64 scalars."""
    port = system.ports[i]
    assert node.fmu is not None
    md_vars = node.fmu._md_vars
    for h in [*port.output_handles.tolist(), *port.input_handles.tolist()]:
        v = md_vars[h]
        scalar = not hasattr(v, "element")
        require(v.type in _REAL and scalar, f"{node.name}.{v.name} is {v.type}, not a Real scalar")
