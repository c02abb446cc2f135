"""What the fast path supports, checked on a RunConfig and its built system, as flat arrays.

Supported: three components, an FMI 2 Model Exchange FMU with our RK4 (the plant), a
``reference_model`` slave (``tracking`` or ``step`` signal) and an ``fmrac`` (triangular
memberships) or ``rac`` controller, wired the standard way (plant states -> controller,
reference outputs -> controller by the same names, tau1/tau2 -> two plant Real inputs),
Gauss-Seidel in the order controller, plant, reference, no scenario events, no variable
maps. Anything else raises :class:`FastPathUnsupported` saying why.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..config.model import RunConfig
from ..control.fmrac import FMRAC_OUTPUTS, Fmrac
from ..control.rac import RAC_OUTPUTS
from ..errors import FmracError
from ..master.system import System
from . import control as k

REFERENCE_OUTPUTS = ("qm1", "dqm1", "qm2", "dqm2", "r1", "r2", "ddqm1", "ddqm2")
PLANT_TO_CTRL = ("q1", "dq1", "q2", "dq2")
REF_TO_CTRL = {
    "fmrac": ("qm1", "dqm1", "qm2", "dqm2", "r1", "r2"),
    "rac": ("qm1", "dqm1", "qm2", "dqm2", "ddqm1", "ddqm2"),
}


class FastPathUnsupported(FmracError, NotImplementedError):
    """The config is outside what the fast path runs; use the generic path.

    A usage error when the fast path is required (``--path fast``): exit code 2."""

    exit_code = 2


@dataclass
class LoopPlan:
    """Names, value references and parameter vectors of a supported closed loop."""

    robot: str
    reference: str
    ctrl: str
    kind: str  # "fmrac" or "rac"
    vr_in: np.ndarray  # plant outputs the controller samples (q1, dq1, q2, dq2 order)
    vr_tau: np.ndarray  # plant inputs of tau1, tau2
    vr_rec: np.ndarray  # recorded plant variables
    colsrc: np.ndarray  # per recorded column: (0 plant | 1 reference | 2 ctrl, index)
    cp: np.ndarray
    rp: np.ndarray
    check_ref: np.ndarray  # reference outputs the generic path holds (connected or recorded)
    check_ctrl: np.ndarray  # controller outputs it holds


def _require(condition: bool, reason: str) -> None:
    if not condition:
        raise FastPathUnsupported(f"fast path: {reason}")


def _roles(config: RunConfig) -> tuple[str, str, str, str]:
    comps = config.components
    _require(len(comps) == 3, "needs exactly three components (plant, reference, controller)")
    fmus = [n for n, c in comps.items() if c.fmu is not None]
    refs = [n for n, c in comps.items() if c.type == "reference_model"]
    ctrls = [n for n, c in comps.items() if c.type in ("fmrac", "rac")]
    _require(len(fmus) == len(refs) == len(ctrls) == 1, "needs one FMU, reference, controller")
    robot, reference, ctrl = fmus[0], refs[0], ctrls[0]
    rc = comps[robot]
    _require(rc.solver.method == "rk4" and rc.interface != "co_simulation", "needs ME + rk4")
    _require(not rc.map, "variable maps are not supported")
    _require(not config.events, "scenario events are not supported")
    alg = config.algorithm
    order = list(alg.order) or list(comps)
    _require(alg.type == "gauss_seidel", "needs Gauss-Seidel coupling")
    _require(order == [ctrl, robot, reference], "needs the order controller, plant, reference")
    return robot, reference, ctrl, comps[ctrl].type or ""


def _wiring(config: RunConfig, robot: str, reference: str, ctrl: str, kind: str) -> dict:
    """Plant variable names: ``in`` (sampled, q1..dq2 order) and ``tau`` (tau1, tau2)."""
    links = {(str(c.source), str(c.target)) for c in config.connections}
    plant_in = {}
    plant_tau = {}
    for c in config.connections:
        if c.source.component == robot and c.target.component == ctrl:
            plant_in[c.target.variable] = c.source.variable
        elif c.source.component == ctrl and c.target.component == robot:
            plant_tau[c.source.variable] = c.target.variable
    expected = len(PLANT_TO_CTRL) + len(REF_TO_CTRL[kind]) + 2
    _require(len(links) == len(config.connections) == expected, "non-standard connections")
    _require(sorted(plant_in) == sorted(PLANT_TO_CTRL), "plant -> controller must be q1..dq2")
    _require(sorted(plant_tau) == ["tau1", "tau2"], "controller -> plant must be tau1, tau2")
    for name in REF_TO_CTRL[kind]:
        _require((f"{reference}.{name}", f"{ctrl}.{name}") in links, f"missing {name} link")
    return {
        "in": [plant_in[n] for n in PLANT_TO_CTRL],
        "tau": [plant_tau["tau1"], plant_tau["tau2"]],
    }


def check_config(config: RunConfig) -> None:
    """The checks that need no built system (cheap: no FMU is loaded)."""
    robot, reference, ctrl, kind = _roles(config)
    _wiring(config, robot, reference, ctrl, kind)


def make_plan(config: RunConfig, system: System) -> LoopPlan:
    """The plan for ``config`` (already built into ``system``); FastPathUnsupported if not."""
    robot, reference, ctrl, kind = _roles(config)
    wiring = _wiring(config, robot, reference, ctrl, kind)
    plant = system.slaves[robot]
    _require(getattr(plant, "kind", "") == "model_exchange", "the plant must run as ME")
    _require(plant.archive.fmi_version == 2, "only FMI 2 FMUs for now")
    md_vars = {v.name: v for v in plant.archive.model_description.modelVariables}

    def vrs(names: list[str]) -> np.ndarray:
        for n in names:
            _require(md_vars[n].type == "Real", f"plant variable {n} is not Real")
        return np.array([md_vars[n].valueReference for n in names], dtype=np.uint32)

    rec_names, colsrc = [], []
    ctrl_outputs = FMRAC_OUTPUTS if kind == "fmrac" else RAC_OUTPUTS
    outputs = {reference: REFERENCE_OUTPUTS, ctrl: ctrl_outputs}
    for ref in system.recorded:
        if ref.component == robot:
            colsrc.append((0, len(rec_names)))
            rec_names.append(ref.variable)
        else:
            source = 1 if ref.component == reference else 2
            colsrc.append((source, outputs[ref.component].index(ref.variable)))
    return LoopPlan(
        robot, reference, ctrl, kind,
        vrs(wiring["in"]), vrs(wiring["tau"]), vrs(rec_names),
        np.array(colsrc, dtype=np.int64).reshape(-1, 2),
        controller_vector(system.slaves[ctrl], kind),
        reference_vector(system.slaves[reference]),
        _held(config, system, reference, REFERENCE_OUTPUTS),
        _held(config, system, ctrl, ctrl_outputs),
    )  # fmt: skip


def _held(config: RunConfig, system: System, name: str, outputs: tuple[str, ...]) -> np.ndarray:
    """Indices of ``name``'s outputs that are connected or recorded (what is checked)."""
    used = {c.source.variable for c in config.connections if c.source.component == name}
    used |= {r.variable for r in system.recorded if r.component == name}
    return np.array(sorted(outputs.index(v) for v in used), dtype=np.int64)


def controller_vector(slave: object, kind: str) -> np.ndarray:
    """The flat parameter vector of an FmracSlave/RacSlave (see fast.control)."""
    p = slave.params  # type: ignore[attr-defined]
    if kind == "rac":
        v = [*p.lam, *p.kd, *p.gamma, *p.d0, *p.delta, p.sigma0, p.M0]
        return np.array([*v, p.plant.l, p.plant.g, p.plant.kv1, p.plant.kv2], dtype=float)
    _require(p.membership == "triangular", "only triangular memberships")
    b = p.bounds
    pm = Fmrac(p).P  # P as the generic path computes it (scipy's Lyapunov solve)
    v = [*p.gamma_p, *p.gamma_i, *p.delta, *np.ravel(pm).tolist(), *b.b_lower, *b.b_coupling]
    v += [*b.d_bar, *b.beta, p.span, *p.dead_zone, 1.0 if p.coupling_bound else 0.0]
    assert len(v) == k.F_SIZE
    return np.array(v, dtype=float)


def reference_vector(slave: object) -> np.ndarray:
    """The flat parameter vector of a ReferenceModelSlave (tracking or step signal)."""
    p = slave.p  # type: ignore[attr-defined]
    _require(p["signal"] in ("tracking", "step"), "only tracking and step reference signals")
    model = slave.model  # type: ignore[attr-defined]
    a0, a1 = model.params.a_m
    sig = slave.signal  # type: ignore[attr-defined]
    amp = getattr(sig, "amplitude", (0.0, 0.0))
    kind = k.SIGNAL_STEP if p["signal"] == "step" else k.SIGNAL_TRACKING
    step_time = getattr(sig, "step_time", 0.0)
    return np.array(
        [a0, a1, model.params.b_m, model.substeps, kind, amp[0], amp[1], step_time], dtype=float
    )
