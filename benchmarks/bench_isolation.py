"""The cost of ``isolation: process``: start-up and microseconds per communication step.

For tests/models/LagME and the robot (fmus/TwoLinkRobot.fmu, rk4, 1 substep), each at
h = 1 ms: the slave is driven directly through the Slave protocol as the master does
(set_inputs, do_step, get_outputs per step), in this process and isolated in a child.
Prints the median over repeats of the per-step time and the ratio, and the start-up time of
an isolated slave (a fresh interpreter importing fmrac_cosim, then loading the FMU).

    python benchmarks/bench_isolation.py [--steps 1000] [--repeats 7]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from fmrac_cosim.build import build_fmu, ensure_fmu
from fmrac_cosim.config.model import ComponentConfig
from fmrac_cosim.isolation import IsolatedSlave
from fmrac_cosim.slaves.base import Slave
from fmrac_cosim.slaves.fmu_factory import create_fmu_slave

ROOT = Path(__file__).resolve().parent.parent
H = 1e-3


def per_step_us(slave: Slave, inputs: list[str], outputs: list[str], steps: int) -> float:
    """Microseconds per (set_inputs, do_step, get_outputs) over ``steps`` steps."""
    slave.setup(0.0, steps * H)
    slave.start_simulation()
    ins = np.array([slave.input_handle(n) for n in inputs])
    outs = np.array([slave.output_handle(n) for n in outputs])
    values = np.full(len(ins), 0.5)
    started = time.perf_counter()
    for k in range(steps):
        slave.set_inputs(ins, values)
        slave.do_step(k * H, H)
        slave.get_outputs(outs)
    return (time.perf_counter() - started) / steps * 1e6


def measure(component: ComponentConfig, inputs: list[str], outputs: list[str], args) -> None:
    results: dict[str, list[float]] = {"in-process": [], "isolated": []}
    startup = []
    for _ in range(args.repeats):
        for label in results:
            begun = time.perf_counter()
            if label == "isolated":
                slave: Slave = IsolatedSlave(component, None)
                startup.append(time.perf_counter() - begun)
            else:
                slave = create_fmu_slave(component, None)
            try:
                results[label].append(per_step_us(slave, inputs, outputs, args.steps))
            finally:
                slave.end_simulation()
    plain, iso = (statistics.median(results[k]) for k in ("in-process", "isolated"))
    print(
        f"{component.name:6s} in-process {plain:8.1f} us/step   isolated {iso:8.1f} us/step   "
        f"ratio {iso / plain:5.1f}   (+{iso - plain:.1f} us/step; start-up "
        f"{statistics.median(startup) * 1e3:.0f} ms)"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    robot = ensure_fmu("TwoLinkRobot", 2)
    print(f"median of {args.repeats} repeats of {args.steps} steps at h = {H:g} s")
    with tempfile.TemporaryDirectory(prefix="bench_isolation_") as out:
        lag = build_fmu(ROOT / "tests" / "models" / "LagME", 2, Path(out))
        measure(ComponentConfig("lag", fmu=lag), ["u"], ["y"], args)
    measure(
        ComponentConfig("robot", fmu=robot),
        ["tau1", "tau2"],
        ["q1", "dq1", "q2", "dq2"],
        args,
    )


if __name__ == "__main__":
    main()
