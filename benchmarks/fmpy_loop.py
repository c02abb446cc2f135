"""The straightforward loop a user writes on fmpy's public API, for the same closed loop.

fmpy's ``FMU2Model`` for the robot, the package's controller and reference-model slaves
called directly (their compiled laws), RK4 with one step per communication step, the payload's
time event taken at
the step that reaches it, a state event bisected to the solver's tolerance (right end point),
``completedIntegratorStep`` each step and the CSV written with ``repr`` row by row.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Model

from fmrac_cosim.config.model import RunConfig
from fmrac_cosim.control.fmrac import FMRAC_OUTPUTS
from fmrac_cosim.control.rac import RAC_OUTPUTS
from fmrac_cosim.runner import create_slave
from fmrac_cosim.slaves.base import Slave

REF = ("qm1", "dqm1", "qm2", "dqm2", "r1", "r2", "ddqm1", "ddqm2")


def _start(config: RunConfig) -> tuple[FMU2Model, dict[str, int], float]:
    robot = config.components["robot"]
    md = read_model_description(str(robot.fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Model(
        guid=md.guid,
        unzipDirectory=extract(str(robot.fmu)),
        modelIdentifier=md.modelExchange.modelIdentifier,
        instanceName="robot",
    )
    fmu.instantiate()
    for name, value in robot.start_values.items():
        (fmu.setInteger if name == "coulomb" else fmu.setReal)([vr[name]], [value])
    fmu.setupExperiment(startTime=config.start_time, stopTime=config.stop_time)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    te = _events(fmu, enter=False)
    return fmu, vr, te


def _events(fmu: FMU2Model, enter: bool = True) -> float:
    """The event iteration; returns the next time event (inf: none)."""
    if enter:
        fmu.enterEventMode()
    while True:
        info = fmu.newDiscreteStates()
        if not info[0] or info[1]:
            break
    fmu.enterContinuousTimeMode()
    return info[5] if info[4] else np.inf


def _rk4(fmu: FMU2Model, t: float, x: np.ndarray, h: float) -> np.ndarray:
    def f(t: float, xs: np.ndarray) -> np.ndarray:
        fmu.setTime(t)
        fmu.setContinuousStates(np.ctypeslib.as_ctypes(xs), xs.size)
        dx = np.zeros(xs.size)
        fmu.getDerivatives(np.ctypeslib.as_ctypes(dx), xs.size)
        return dx

    k1 = f(t, x)
    k2 = f(t + 0.5 * h, k1 * (0.5 * h) + x)
    k3 = f(t + 0.5 * h, k2 * (0.5 * h) + x)
    k4 = f(t + h, k3 * h + x)
    return x + ((k2 + k3) * 2.0 + k1 + k4) * (h / 6.0)


def _indicators(fmu: FMU2Model, t: float, x: np.ndarray, nz: int) -> np.ndarray:
    fmu.setTime(t)
    fmu.setContinuousStates(np.ctypeslib.as_ctypes(x), x.size)
    z = np.zeros(nz)
    fmu.getEventIndicators(np.ctypeslib.as_ctypes(z), nz)
    return z


def _step(fmu, t, x, z, h, tol) -> tuple[float, np.ndarray, np.ndarray, bool]:  # noqa: ANN001
    """One RK4 step with a state event located by bisection (the right end point)."""
    x1 = _rk4(fmu, t, x, h)
    z1 = _indicators(fmu, t + h, x1, z.size)
    if not np.any((z > 0) != (z1 > 0)):
        return t + h, x1, z1, False
    left, right, x_right = t, t + h, x1
    while right - left > tol * max(1.0, abs(right)):
        mid = 0.5 * (left + right)
        xm = _rk4(fmu, t, x, mid - t)
        if np.any((z > 0) != (_indicators(fmu, mid, xm, z.size) > 0)):
            right, x_right = mid, xm
        else:
            left = mid
    return right, x_right, _indicators(fmu, right, x_right, z.size), True


def _started(config: RunConfig, name: str) -> Slave:
    slave = create_slave(config.components[name], config.source)
    slave.setup(config.start_time, config.stop_time)
    slave.start_simulation()
    return slave


def run_fmpy_loop(config: RunConfig, outdir: Path) -> Path:
    """Run the closed loop of ``config`` (robot, reference, ctrl); return the CSV path."""
    fmu, vr, te = _start(config)
    ctrl, ref = (_started(config, name) for name in ("ctrl", "reference"))
    rac = config.components["ctrl"].type == "rac"
    names = RAC_OUTPUTS if rac else FMRAC_OUTPUTS
    columns = [str(c) for c in config.output_variables or ()]
    nx, nz = 4, 2
    x = np.zeros(nx)
    fmu.getContinuousStates(np.ctypeslib.as_ctypes(x), nx)
    z = _indicators(fmu, config.start_time, x, nz)
    states, tau_vr = [vr[n] for n in ("q1", "dq1", "q2", "dq2")], [vr["tau1"], vr["tau2"]]
    rec_robot = [vr[c.split(".", 1)[1]] for c in columns if c.startswith("robot.")]
    h, tol = config.step_size, config.components["robot"].solver.event_tolerance
    y_ref, u, inputs = ref.y, ctrl.y, np.arange(10)
    outdir.mkdir(parents=True, exist_ok=True)
    path = outdir / f"{config.name}.csv"
    with open(path, "w") as csv:
        csv.write(",".join(["time", *columns]) + "\n")

        def write(t: float) -> None:
            values = dict(
                zip([c for c in columns if c.startswith("robot.")], fmu.getReal(rec_robot))
            )
            values |= {f"reference.{n}": v for n, v in zip(REF, y_ref)}
            values |= {f"ctrl.{n}": v for n, v in zip(names, u)}
            csv.write(",".join(map(repr, [t, *(float(values[c]) for c in columns)])) + "\n")

        write(config.start_time)
        for k in range(config.n_steps):
            t = config.time_at(k)
            y = fmu.getReal(states)
            ctrl.set_inputs(
                inputs, np.concatenate([y, y_ref[0:4], y_ref[6:8] if rac else y_ref[4:6]])
            )
            ctrl.do_step(t, h)
            fmu.setReal(tau_vr, list(u[0:2]))
            t_end, t_now = t + h, t
            while t_now < t_end:
                t_now, x, z, event = _step(fmu, t_now, x, z, t_end - t_now, tol)
                fmu.completedIntegratorStep()
                if event or t_now >= te - tol * max(1.0, abs(te)):
                    te = _events(fmu)
                    fmu.getContinuousStates(np.ctypeslib.as_ctypes(x), nx)
                    z = _indicators(fmu, t_now, x, nz)
            ref.do_step(t, h)
            if (k + 1) % config.output_every == 0 or k + 1 == config.n_steps:
                write(config.time_at(k + 1))
    fmu.terminate()
    fmu.freeInstance()
    return path
