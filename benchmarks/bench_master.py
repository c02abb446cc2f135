"""Cost of one master step: the robot FMU (RK4, 1 substep per 1 ms step) + a Python PD controller.

Prints microseconds per step (median of repeats) for
- the generic path: fmrac-cosim's master, GS coupling, CSV on, and
- a baseline loop written straight on fmpy's public API (FMU2Model) with the same scheme,
and the ratio between them, all in the same process. Run: ``python benchmarks/bench_master.py``.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Model

from fmrac_cosim.build import ensure_fmu
from fmrac_cosim.config.model import (
    ComponentConfig,
    Connection,
    RunConfig,
    SolverConfig,
    VariableRef,
)
from fmrac_cosim.runner import run_config
from fmrac_cosim.slaves.python_slave import PythonSlave

KP, KD, Q_REF = 100.0, 20.0, 0.5
COULOMB = 2  # tanh: smooth, so both loops integrate the same ODE with no events


class BenchPD(PythonSlave):
    """tau = kp (q_ref - q) - kd dq, per joint."""

    INPUTS = {"q1": 0.0, "dq1": 0.0, "q2": 0.0, "dq2": 0.0}
    OUTPUTS = {"tau1": 0.0, "tau2": 0.0}

    def step(self, t, dt, u):  # noqa: ANN001, ANN201
        return (KP * (Q_REF - u[0]) - KD * u[1], KP * (Q_REF - u[2]) - KD * u[3])


def master_config(stop: float, h: float) -> RunConfig:
    ref = VariableRef.parse
    components = {
        "ctrl": ComponentConfig("ctrl", type="__main__:BenchPD"),
        "robot": ComponentConfig(
            "robot",
            fmu=ensure_fmu(),
            start_values={"coulomb": COULOMB},
            solver=SolverConfig(method="rk4", substeps=1),
        ),
    }
    links = [
        ("robot.q1", "ctrl.q1"),
        ("robot.dq1", "ctrl.dq1"),
        ("robot.q2", "ctrl.q2"),
        ("robot.dq2", "ctrl.dq2"),
        ("ctrl.tau1", "robot.tau1"),
        ("ctrl.tau2", "robot.tau2"),
    ]
    return RunConfig(
        name="bench",
        source=None,
        start_time=0.0,
        stop_time=stop,
        step_size=h,
        output_interval=h,
        components=components,
        connections=tuple(Connection(ref(a), ref(b)) for a, b in links),
    )


def time_master(stop: float, h: float, outdir: Path) -> tuple[float, np.ndarray]:
    config = master_config(stop, h)
    t0 = time.perf_counter()
    report = run_config(config, outdir, progress=False)
    elapsed = time.perf_counter() - t0
    assert report.outcome.ok, report.outcome.message
    res = report.result
    return elapsed / config.n_steps, np.array([res["robot.q1"][-1], res["robot.q2"][-1]])


def time_fmpy_loop(stop: float, h: float, outdir: Path) -> tuple[float, np.ndarray]:
    """The straightforward loop on fmpy's public API: same RK4, same PD, same CSV."""
    path = ensure_fmu()
    md = read_model_description(str(path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzip = extract(str(path))
    fmu = FMU2Model(
        guid=md.guid,
        unzipDirectory=unzip,
        modelIdentifier=md.modelExchange.modelIdentifier,
        instanceName="robot",
    )
    t0 = time.perf_counter()
    fmu.instantiate()
    fmu.setInteger([vr["coulomb"]], [COULOMB])
    fmu.setupExperiment(startTime=0.0, stopTime=stop)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    while fmu.newDiscreteStates()[0]:
        pass
    fmu.enterContinuousTimeMode()
    n, nx = round(stop / h), md.numberOfContinuousStates
    states = [vr[n_] for n_ in ("q1", "dq1", "q2", "dq2")]
    x = np.zeros(nx)
    dx = np.zeros(nx)
    fmu.getContinuousStates(np.ctypeslib.as_ctypes(x), nx)

    def f(t: float, xs: np.ndarray) -> np.ndarray:
        fmu.setTime(t)
        fmu.setContinuousStates(np.ctypeslib.as_ctypes(xs), nx)
        fmu.getDerivatives(np.ctypeslib.as_ctypes(dx), nx)
        return dx.copy()

    with open(outdir / "baseline.csv", "w") as csv:
        csv.write("time,robot.q1,robot.dq1,robot.q2,robot.dq2,ctrl.tau1,ctrl.tau2\n")
        for k in range(n):
            t = k * h
            q1, dq1, q2, dq2 = fmu.getReal(states)
            tau = [KP * (Q_REF - q1) - KD * dq1, KP * (Q_REF - q2) - KD * dq2]
            fmu.setReal([vr["tau1"], vr["tau2"]], tau)
            k1 = f(t, x)
            k2 = f(t + h / 2, x + h / 2 * k1)
            k3 = f(t + h / 2, x + h / 2 * k2)
            k4 = f(t + h, x + h * k3)
            x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            fmu.setTime(t + h)
            fmu.setContinuousStates(np.ctypeslib.as_ctypes(x), nx)
            fmu.completedIntegratorStep()
            y = fmu.getReal(states)
            csv.write(",".join(map(repr, [t + h, *y, *tau])) + "\n")
    elapsed = time.perf_counter() - t0
    fmu.terminate()
    fmu.freeInstance()
    return elapsed / n, np.array([x[0], x[2]])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stop", type=float, default=100.0)
    parser.add_argument("--step", type=float, default=1e-3)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        generic, baseline = [], []
        for _ in range(args.repeats):
            us, end_master = time_master(args.stop, args.step, out)
            generic.append(us * 1e6)
            us, end_base = time_fmpy_loop(args.stop, args.step, out)
            baseline.append(us * 1e6)
    g, b = statistics.median(generic), statistics.median(baseline)
    print(f"robot FMU (RK4, 1 substep) + Python PD, {args.stop:g} s at h = {args.step:g} s, CSV on")
    print(f"  generic master path : {g:7.2f} us/step (median of {args.repeats})")
    print(f"  fmpy public-API loop: {b:7.2f} us/step (median of {args.repeats})")
    print(f"  speed-up            : {b / g:7.2f}x")
    print(f"  end states agree    : max |diff| = {np.max(np.abs(end_master - end_base)):.2e} rad")


if __name__ == "__main__":
    main()
