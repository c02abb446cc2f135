"""What the fast path supports: a RunConfig and its built system, checked node by node.

A node is one component: an FMU (FMI 2 or 3) as Model Exchange with our ``rk4`` or as
Co-Simulation, optionally under a linear ``map`` (:class:`~fmrac_cosim.slaves.mapped.MappedSlave`);
the built-in ``reference_model`` (``tracking`` or ``step`` signal), ``fmrac`` (triangular
memberships), ``rac``, ``pd`` and ``signal`` slaves; a
:class:`~fmrac_cosim.slaves.kernel.KernelSlave`. Any wiring,
Gauss-Seidel in any order or Jacobi, scenario events. FMU signals (connected or recorded) must
be Real/Float64 scalars. Anything else raises :class:`FastPathUnsupported` saying why.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..config.model import RunConfig
from ..control.fmrac import Fmrac
from ..errors import FmracError
from ..master.execution import Action
from ..master.system import System
from ..slaves.base import Slave
from ..slaves.controllers import FmracSlave, RacSlave, ReferenceModelSlave
from ..slaves.fmu_common import FmuSlave
from ..slaves.fmu_cs import CoSimulationSlave
from ..slaves.fmu_me import ModelExchangeSlave
from ..slaves.kernel import KernelSlave
from ..slaves.mapped import MappedSlave
from ..slaves.registry import BUILTIN_SLAVES
from ..slaves.simple import SIGNAL_SOURCE_KINDS, PDController, SignalSource
from . import control as k

ME, CS, REF, FMRAC, RAC, KERNEL, PD, SIGNAL = range(8)
PYTHON_KINDS = {"reference_model": REF, "fmrac": FMRAC, "rac": RAC, "pd": PD, "signal": SIGNAL}
_PYTHON_CLASSES = {
    ReferenceModelSlave: REF,
    FmracSlave: FMRAC,
    RacSlave: RAC,
    PDController: PD,
    SignalSource: SIGNAL,
}
_SIGNALS = ("tracking", "step")
_REAL = ("Real", "Float64")


class FastPathUnsupported(FmracError, NotImplementedError):
    """The config is outside what the fast path runs; use the generic path.

    A usage error when the fast path is required (``--path fast``): exit code 2."""

    exit_code = 2


@dataclass
class Node:
    """One component as the compiled loop sees it."""

    name: str
    kind: int  # ME, CS, REF, FMRAC, RAC, KERNEL, PD or SIGNAL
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
        if c.fmu is None:
            kind = c.type or ""
            require(
                kind in PYTHON_KINDS or kind not in BUILTIN_SLAVES,
                f"component {name!r}: the built-in {kind!r} slave has no compiled kernel "
                f"(supported: {', '.join(PYTHON_KINDS)} and KernelSlave subclasses)",
            )
        elif c.interface != "co_simulation" and c.solver_given:
            require(
                c.solver.method == "rk4",
                f"component {name!r}: solver {c.solver.method!r} (only rk4 is compiled)",
            )


def make_nodes(config: RunConfig, system: System, actions: list[Action]) -> list[Node]:
    """The nodes of ``system`` in its slave order; FastPathUnsupported if one is not supported."""
    nodes = [_node(name, system.slaves[name]) for name in system.names]
    for i, node in enumerate(nodes):
        if node.fmu is not None:
            _check_fmu_signals(node, system, i)
    for a in actions:
        _check_action(nodes[system.names.index(a.component)], a)
    return nodes


def _node(name: str, slave: Slave) -> Node:
    """The node of an FMU slave (mapped or not) or of a Python slave."""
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
    return _python_node(name, slave)


def _python_node(name: str, slave: Slave) -> Node:
    """A built-in controller or reference model, or a kernel slave."""
    kind = _PYTHON_CLASSES.get(type(slave))
    if kind is None and isinstance(slave, KernelSlave):
        plain = all(getattr(type(slave), m) is getattr(KernelSlave, m) for m in ("do_step", "step"))
        require(plain, f"component {name!r}: a KernelSlave that overrides do_step or step")
        kind = KERNEL
    require(
        kind is not None,
        f"component {name!r}: {type(slave).__name__} is a Python slave without a compiled "
        f"kernel (supported: {', '.join(PYTHON_KINDS)} and KernelSlave subclasses)",
    )
    if kind == REF:
        signal = slave.p["signal"]  # type: ignore[attr-defined]
        require(signal in _SIGNALS, f"component {name!r}: reference signal {signal!r}")
    if kind == FMRAC:
        membership = slave.params.membership  # type: ignore[attr-defined]
        require(membership == "triangular", f"component {name!r}: {membership!r} memberships")
    return Node(name, kind, slave)


def _check_fmu_signals(node: Node, system: System, i: int) -> None:
    """Connected and recorded variables of an FMU node must be Real/Float64 scalars."""
    port = system.ports[i]
    assert node.fmu is not None
    md_vars = node.fmu._md_vars
    for h in [*port.output_handles.tolist(), *port.input_handles.tolist()]:
        v = md_vars[h]
        scalar = not hasattr(v, "element")
        require(v.type in _REAL and scalar, f"{node.name}.{v.name} is {v.type}, not a Real scalar")


def _check_action(node: Node, action: Action) -> None:
    """Scenario events must keep the node within what the fast path runs."""
    what = f"event at step {action.k} sets {node.name}.{action.variable} = {action.value!r}"
    if node.kind == REF and action.variable == "signal":
        require(action.value in _SIGNALS, what)
    if node.kind == FMRAC and action.variable == "membership":
        require(action.value == "triangular", what)


def controller_vector(slave: object, kind: int) -> np.ndarray:
    """The flat parameter vector of an FmracSlave/RacSlave (see fast.control)."""
    p = slave.params  # type: ignore[attr-defined]
    if kind == RAC:
        v = [*p.lam, *p.kd, *p.gamma, *p.d0, *p.delta, p.sigma0, p.M0]
        return np.array([*v, p.plant.l, p.plant.g, p.plant.kv1, p.plant.kv2], dtype=float)
    require(p.membership == "triangular", "only triangular memberships")
    b = p.bounds
    pm = Fmrac(p).P  # P as the generic path computes it (scipy's Lyapunov solve)
    v = [*p.gamma_p, *p.gamma_i, *p.delta, *np.ravel(pm).tolist(), *b.b_lower, *b.b_coupling]
    v += [*b.d_bar, *b.beta, p.span, *p.dead_zone, 1.0 if p.coupling_bound else 0.0]
    assert len(v) == k.F_SIZE
    return np.array(v, dtype=float)


def reference_vector(slave: object) -> np.ndarray:
    """The flat parameter vector of a ReferenceModelSlave (tracking or step signal)."""
    p = slave.p  # type: ignore[attr-defined]
    require(p["signal"] in _SIGNALS, "only tracking and step reference signals")
    model = slave.model  # type: ignore[attr-defined]
    a0, a1 = model.params.a_m
    sig = slave.signal  # type: ignore[attr-defined]
    amp = getattr(sig, "amplitude", (0.0, 0.0))
    kind = k.SIGNAL_STEP if p["signal"] == "step" else k.SIGNAL_TRACKING
    step_time = getattr(sig, "step_time", 0.0)
    return np.array(
        [a0, a1, model.params.b_m, model.substeps, kind, amp[0], amp[1], step_time], dtype=float
    )


@dataclass
class StandardLoop:
    """The paper's closed loop by role, with its compiled parameter vectors (for the C floor
    of benchmarks/floor, which runs exactly this loop)."""

    robot: str
    reference: str
    ctrl: str
    kind: str  # "fmrac" or "rac"
    cp: np.ndarray  # the controller's parameter vector
    rp: np.ndarray  # the reference model's


def make_plan(config: RunConfig, system: System) -> StandardLoop:
    """The roles of a plant FMU, a reference_model and an fmrac/rac controller in ``system``."""
    by_type = {c.type: n for n, c in config.components.items() if c.fmu is None}
    fmus = [n for n, c in config.components.items() if c.fmu is not None]
    ctrl = by_type.get("fmrac") or by_type.get("rac")
    require(len(config.components) == 3 and len(fmus) == 1, "not the three-component loop")
    require(ctrl is not None and "reference_model" in by_type, "not the three-component loop")
    kind = config.components[ctrl].type or ""
    slave, reference = system.slaves[ctrl], by_type["reference_model"]
    cp = controller_vector(slave, FMRAC if kind == "fmrac" else RAC)
    rp = reference_vector(system.slaves[reference])
    return StandardLoop(fmus[0], reference, ctrl, kind, cp, rp)


def signal_source_vector(slave: SignalSource) -> np.ndarray:
    """The flat parameter vector of a SignalSource (see fast.control.signal_source_value)."""
    kind = float(SIGNAL_SOURCE_KINDS.index(slave.kind))
    values = (slave.amplitude, slave.frequency, slave.offset, slave.step_time)
    return np.array([kind, *values], dtype=float)
