"""Build and run the C floor (closed_loop.c) for a RunConfig.

``build_floor(workdir)`` compiles ``closed_loop.c`` with the robot's own ``model.c`` (no FMI
glue) by ``gcc -O2``; ``floor_params(config)`` writes the parameter file the program reads;
``run_floor(config, workdir)`` does both, runs it and returns the CSV path and the wall time.
Run as a script: ``python benchmarks/floor/floor.py CONFIG.yaml [--set k=v ...] [-o OUT]``.
"""

from __future__ import annotations

import argparse
import math
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from fmrac_cosim.build import build_stale
from fmrac_cosim.config.loader import load_config
from fmrac_cosim.config.model import RunConfig
from fmrac_cosim.fast.plan import make_plan
from fmrac_cosim.runner import build_system

HERE = Path(__file__).resolve().parent
MODEL = HERE.parents[1] / "plant_models"
ROBOT_KEYS = ("coulomb", "coulomb_eps", "payload_mass", "payload_time")
FMRAC_KEYS = ("gamma_p", "gamma_i", "delta", "P0", "P1", "b_lower", "b_coupling", "d_bar", "beta")
RAC_KEYS = ("lambda", "kd", "gamma", "d0", "rac_delta", "sigma0", "M0")


def build_floor(workdir: Path) -> Path:
    """Compile the floor into ``workdir``; return the executable."""
    exe = Path(workdir) / "closed_loop"
    cc = shutil.which("gcc") or shutil.which("cc") or "gcc"
    command = [
        cc, "-O2", "-std=gnu11", f"-I{MODEL / 'common'}", f"-I{MODEL / 'TwoLinkRobot'}",
        str(HERE / "closed_loop.c"), str(MODEL / "TwoLinkRobot" / "model.c"), "-lm", "-o", str(exe),
    ]  # fmt: skip
    subprocess.run(command, check=True)
    return exe


def floor_params(config: RunConfig) -> str:
    """The parameter file of ``config`` (raises if the floor cannot run it)."""
    system = build_system(config)
    try:
        plan = make_plan(config, system)
        robot = config.components[plan.robot]
        ctrl = system.slaves[plan.ctrl]
        ref = system.slaves[plan.reference]
    finally:
        for slave in system.slaves.values():
            slave.end_simulation()
    extra = set(robot.start_values) - set(ROBOT_KEYS)
    if extra:
        raise ValueError(f"the floor sets only {ROBOT_KEYS}, not {sorted(extra)}")
    lines = {
        "stop_time": config.stop_time,
        "step": config.step_size,
        "n_steps": config.n_steps,
        "output_every": config.output_every,
        "substeps": robot.solver.substeps,
        "event_tol": robot.solver.event_tolerance,
        "ref_substeps": ref.model.substeps,
        "step_signal": int(ref.p["signal"] == "step"),
        "amplitude": " ".join(repr(v) for v in plan.rp[5:7]),
        "rac": int(plan.kind == "rac"),
    }
    lines.update({k: robot.start_values[k] for k in ROBOT_KEYS if k in robot.start_values})
    cp = plan.cp.tolist()
    if plan.kind == "fmrac" and cp[18:] != [math.pi / 2, 0.0, 0.0, 1.0]:
        raise ValueError("the floor has span pi/2, no dead zone and the coupling bound on")
    if plan.kind == "rac" and cp[12:] != [1.0, 9.41, 0.3, 0.5]:
        raise ValueError("the floor's RAC knows l = 1, g = 9.41, kv = (0.3, 0.5) only")
    keys = FMRAC_KEYS if plan.kind == "fmrac" else RAC_KEYS
    for n, key in enumerate(keys):
        lines[key] = f"{cp[2 * n]!r} {cp[2 * n + 1]!r}" if key not in ("sigma0", "M0") else ""
    if plan.kind == "rac":
        lines["sigma0"], lines["M0"] = cp[10], cp[11]
        lines["theta0"] = " ".join(repr(float(v)) for v in ctrl.params.theta0)
    return "".join(f"{k} {v}\n" for k, v in lines.items() if v != "")


def run_floor(config: RunConfig, workdir: Path, exe: Path | None = None) -> tuple[Path, float]:
    """Run the floor on ``config`` in ``workdir``; (CSV path, wall time of the program)."""
    workdir = Path(workdir)
    exe = exe or build_floor(workdir)
    params, csv = workdir / f"{config.name}.floor.txt", workdir / f"{config.name}.floor.csv"
    params.write_text(floor_params(config))
    t0 = time.perf_counter()
    subprocess.run([str(exe), str(params), str(csv)], check=True)
    return csv, time.perf_counter() - t0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("config")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument("-o", "--outdir", default=None)
    args = parser.parse_args()
    config = load_config(args.config, args.set)
    build_stale(config)
    outdir = Path(args.outdir or tempfile.mkdtemp(prefix="floor-"))
    outdir.mkdir(parents=True, exist_ok=True)
    csv, wall = run_floor(config, outdir)
    print(f"{csv}: {config.n_steps} steps in {wall:.3f} s")


if __name__ == "__main__":
    sys.exit(main())
