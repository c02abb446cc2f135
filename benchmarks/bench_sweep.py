"""Sweep throughput on dask.distributed: 2 workers against 1, and the per-run cost of dask.

A payload-mass sweep of FMRAC + reference model + the two-link robot at 20 kHz (the robot FMU,
or with ``--plant python`` a numpy RK4 model of the same equations), each run ~1-2 s of CPU.
Prints medians over ``--repeats`` of
- runs per second with a LocalCluster of 1 and of 2 single-threaded worker processes (started
  and warmed up before timing), and their ratio (target >= 1.7 on 2 cores);
- the per-run overhead of the dask path: (dask with 1 worker - the same tasks in a plain
  loop in this process) / runs, for these runs and for tiny runs (10 steps) that show the
  fixed cost.
Run: ``python benchmarks/bench_sweep.py`` (``--quick`` for a short check).
"""

from __future__ import annotations

import argparse
import logging
import os
import statistics
import tempfile
import time
from collections import Counter
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from fmrac_cosim.slaves.python_slave import PythonSlave
from fmrac_cosim.sweep.campaign import prepare
from fmrac_cosim.sweep.execute import execute
from fmrac_cosim.sweep.worker import RunTask, run_point

LINKS = [
    *(f"robot.{v} -> ctrl.{v}" for v in ("q1", "dq1", "q2", "dq2")),
    *(f"reference.{v} -> ctrl.{v}" for v in ("qm1", "dqm1", "qm2", "dqm2", "r1", "r2")),
    "ctrl.tau1 -> robot.tau1",
    "ctrl.tau2 -> robot.tau2",
]


class PyRobot(PythonSlave):
    """The two-link robot (paper eq. 49, viscous friction, payload on link 2), RK4 per step."""

    INPUTS = {"tau1": 0.0, "tau2": 0.0}
    OUTPUTS = {"q1": 0.0, "dq1": 0.0, "q2": 0.0, "dq2": 0.0}
    PARAMETERS = {"payload_mass": 0.0, "payload_time": 50.0}

    def initialize(self, t0):  # noqa: ANN001, ANN201
        self.x = np.zeros(4)

    def rhs(self, t: float, x: np.ndarray, tau: np.ndarray) -> np.ndarray:
        m2 = 1.0 + (self.p["payload_mass"] if t >= self.p["payload_time"] else 0.0)
        q1, dq1, q2, dq2 = x
        c2, s2 = np.cos(q2), np.sin(q2)
        d11, d12, d22 = 1 / 3 + 4 * m2 / 3 + m2 * c2, m2 / 3 + m2 * c2 / 2, m2 / 3
        h = np.array([-m2 * s2 * (dq1 * dq2 + dq2**2 / 2), m2 * s2 * dq1**2 / 2])
        grav = 9.41 * np.array(
            [(0.5 + m2) * np.cos(q1) + m2 * np.cos(q1 + q2) / 2, m2 * np.cos(q1 + q2) / 2]
        )
        rhs = tau - h - grav - np.array([0.3 * dq1, 0.5 * dq2])
        det = d11 * d22 - d12 * d12
        ddq = np.array([d22 * rhs[0] - d12 * rhs[1], d11 * rhs[1] - d12 * rhs[0]]) / det
        return np.array([dq1, ddq[0], dq2, ddq[1]])

    def step(self, t, dt, u):  # noqa: ANN001, ANN201
        x, f = self.x, self.rhs
        k1 = f(t, x, u)
        k2 = f(t + dt / 2, x + dt / 2 * k1, u)
        k3 = f(t + dt / 2, x + dt / 2 * k2, u)
        k4 = f(t + dt, x + dt * k3, u)
        self.x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        return self.x


def write_config(folder: Path, plant: str, stop_time: float, masses: Sequence[float]) -> Path:
    """A payload-mass sweep config (20 kHz, the paper's gains A, delta 0.1) in ``folder``."""
    if plant == "fmu":
        from fmrac_cosim.build import ensure_fmu

        robot: dict[str, Any] = {"fmu": str(ensure_fmu()), "start_values": {"coulomb": 0}}
        robot["solver"] = {"method": "rk4", "substeps": 1}
    else:
        robot = {"type": "bench_sweep:PyRobot"}
    document = {
        "name": "bench",
        "stop_time": stop_time,
        "step_size": 5e-5,  # 1e-4 diverges after ~3.6 s (configs/sweeps/stability_fmrac.yaml)
        "output_interval": 1e-3,
        "divergence_bound": 1e6,
        "algorithm": {"type": "gauss_seidel", "order": ["ctrl", "robot", "reference"]},
        "components": {
            "robot": robot,
            "reference": {"type": "reference_model", "parameters": {"substeps": 1}},
            "ctrl": {"type": "fmrac", "parameters": {"gains": "A", "delta": 0.1}},
        },
        "connections": [dict(zip(("from", "to"), link.split(" -> "))) for link in LINKS],
        "output": {"variables": ["robot.q1", "robot.q2", "reference.qm1", "ctrl.tau1"]},
        "sweep": {
            "parameters": {"robot.payload_mass": list(masses), "robot.payload_time": [0.2]},
            "metrics": [
                {"name": "rms_e1", "kind": "rms", "signal": "reference.qm1 - robot.q1"},
                {"name": "max_tau1", "kind": "max_abs", "signal": "ctrl.tau1"},
            ],
        },
    }
    path = folder / f"bench_{plant}_{stop_time:g}.yaml"
    path.write_text(yaml.safe_dump(document, sort_keys=False))
    return path


def timed(action: Callable[[], Any], repeats: int) -> tuple[float, Any]:
    """Median wall time of ``action`` over ``repeats`` calls, and its last return value."""
    times, value = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        value = action()
        times.append(time.perf_counter() - start)
    return statistics.median(times), value


def on_cluster(tasks: list[RunTask], address: str) -> list[Any]:
    records = list(execute(tasks, scheduler=address, progress=False))
    assert len(records) == len(tasks)
    return records


def in_loop(tasks: list[RunTask]) -> list[Any]:
    return [run_point(task) for task in tasks]


def on_local_clusters(heavy: list[RunTask], tiny: list[RunTask], repeats: int) -> dict[str, float]:
    """Median times of the heavy tasks on 1 and 2 workers, and of the tiny ones on 1."""
    from dask.distributed import LocalCluster

    figures = {}
    for n in (1, 2):
        started = time.perf_counter()
        with LocalCluster(
            n_workers=n,
            threads_per_worker=1,
            processes=True,
            dashboard_address=":0",
            silence_logs=logging.ERROR,
        ) as cluster:
            address = cluster.scheduler_address
            figures[f"startup{n}"] = time.perf_counter() - started
            on_cluster(tiny[: 2 * n], address)  # each worker imports everything once
            figures[f"dask{n}"], records = timed(lambda a=address: on_cluster(heavy, a), repeats)
            assert all(r.worker for r in records)
            figures[f"inside{n}"] = statistics.median(r.wall_time for r in records)
            if n == 1:
                figures["tiny_dask"], _ = timed(lambda a=address: on_cluster(tiny, a), repeats)
    return figures


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--plant", choices=["auto", "fmu", "python"], default="auto")
    parser.add_argument("--runs", type=int, default=16, help="runs per campaign (default 16)")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--quick", action="store_true", help="short runs, 1 repeat")
    parser.add_argument(
        "--stop",
        type=float,
        default=30.0,
        help="simulated seconds per run (default 30: about 1 s of work per run on the fast path)",
    )
    args = parser.parse_args(argv)
    plant = args.plant
    if plant == "auto":
        plant = "fmu" if _fmu_available() else "python"
    stop, repeats = (0.25, 1) if args.quick else (args.stop, args.repeats)
    load = os.getloadavg()[0]  # other processes on the machine skew the ratio
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        masses = np.linspace(0, 6, args.runs).round(6).tolist()
        heavy = prepare(write_config(folder, plant, stop, masses), folder / "heavy").tasks
        many = np.linspace(0, 6, 5 * args.runs).round(6).tolist()
        tiny = prepare(write_config(folder, plant, 0.001, many), folder / "tiny").tasks
        figures = {"runs": len(heavy), "tiny_runs": len(tiny)}
        figures["loop"], records = timed(lambda: in_loop(heavy), repeats)
        figures["inside0"] = statistics.median(r.wall_time for r in records)
        figures["tiny_loop"], _ = timed(lambda: in_loop(tiny), repeats)
        figures |= on_local_clusters(heavy, tiny, repeats)
    statuses = Counter(r.status for r in records)
    report(plant, stop, figures, dict(statuses))
    print(f"load average (1 min) before / after: {load:.2f} / {os.getloadavg()[0]:.2f}")


def report(plant: str, stop: float, f: dict[str, float], statuses: dict[str, int]) -> None:
    n, n_tiny = f["runs"], f["tiny_runs"]
    print(f"plant: {plant}; {n} runs of {stop:g} s at 20 kHz, ~{f['loop'] / n:.2f} s each")
    print(f"outcomes: {statuses}; medians of the repeats")
    print(f"LocalCluster startup: {f['startup1']:.2f} s (1 worker), {f['startup2']:.2f} s (2)")
    print(f"plain loop, this process: {n / f['loop']:.3f} runs/s ({f['loop']:.2f} s)")
    for workers in (1, 2):
        seconds = f[f"dask{workers}"]
        print(f"dask, {workers} worker(s):       {n / seconds:.3f} runs/s ({seconds:.2f} s)")
    print(f"throughput 2 workers / 1 worker: {f['dask1'] / f['dask2']:.2f}x (target >= 1.7x)")
    print(f"dask (1 worker) / plain loop: {f['loop'] / f['dask1']:.3f}x throughput")
    per_run = (f["dask1"] - f["loop"]) / n * 1e3
    print(f"dask overhead per run ({stop:g} s runs): {per_run:+.1f} ms")
    inside = ", ".join(f"{f[f'inside{k}']:.3f} s" for k in (0, 1, 2))
    print(f"  median time inside run_point (loop, 1 worker, 2 workers): {inside}")
    tiny_loop, tiny_dask = f["tiny_loop"] / n_tiny * 1e3, f["tiny_dask"] / n_tiny * 1e3
    print(
        f"dask overhead per run (10-step runs, {n_tiny} of them): {tiny_dask - tiny_loop:+.1f} ms"
        f" (loop {tiny_loop:.1f} ms/run, dask {tiny_dask:.1f} ms/run)"
    )


def _fmu_available() -> bool:
    try:
        from fmrac_cosim.build import ensure_fmu

        return ensure_fmu().is_file()
    except Exception:  # no compiler, no sources: fall back to the Python plant
        return False


if __name__ == "__main__":
    main()
