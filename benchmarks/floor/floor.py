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
from typing import Any

import numpy as np

from fmrac_cosim.build import build_stale
from fmrac_cosim.config.loader import load_config
from fmrac_cosim.config.model import RunConfig
from fmrac_cosim.control.membership import TRIANGULAR
from fmrac_cosim.control.signals import STEP, TRACKING
from fmrac_cosim.runner import build_system

HERE = Path(__file__).resolve().parent
MODEL = HERE.parents[1] / "plant_models"
ROBOT_KEYS = ("coulomb", "coulomb_eps", "payload_mass", "payload_time")
FMRAC_KEYS = ("gamma_p", "gamma_i", "delta", "b_lower", "b_coupling", "d_bar", "beta")
RAC_KEYS = {"lambda": "lam", "kd": "kd", "gamma": "gamma", "d0": "d0", "rac_delta": "delta"}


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


def roles(config: RunConfig) -> tuple[str, str, str]:
    """``(robot, reference, ctrl)``: the names of the paper's three-component loop."""
    by_type = {c.type: n for n, c in config.components.items() if c.fmu is None}
    fmus = [n for n, c in config.components.items() if c.fmu is not None]
    ctrl = by_type.get("fmrac") or by_type.get("rac")
    if (
        len(config.components) != 3
        or len(fmus) != 1
        or not ctrl
        or "reference_model" not in by_type
    ):
        raise ValueError("the floor runs an FMU, a reference_model and an fmrac or rac only")
    return fmus[0], by_type["reference_model"], ctrl


def _pair(values: np.ndarray) -> str:
    return " ".join(repr(float(v)) for v in values)


def _built(config: RunConfig, reference: str, ctrl: str) -> tuple[Any, Any, Any]:
    """The reference's and the controller's parameter records (fields by name) and the
    controller's typed parameters, as the run builds them."""
    system = build_system(config)
    try:
        ref_slave, ctrl_slave = system.slaves[reference], system.slaves[ctrl]
        records = (s.p_record.view(np.recarray)[0].copy() for s in (ref_slave, ctrl_slave))
        return (*records, ctrl_slave.params)
    finally:
        system.end_all()


def _reference_lines(ref: Any) -> dict[str, object]:
    if ref.signal not in (TRACKING, STEP) or ref.step_time != 0.0:
        raise ValueError("the floor's reference signal is tracking or a step at t = 0")
    if ref.a_m.tolist() != [16.0, 8.0] or ref.b_m != 16.0:
        raise ValueError("the floor's reference model is the paper's (a_m = 16, 8; b_m = 16)")
    step = int(ref.signal == STEP)
    return {"ref_substeps": ref.substeps, "step_signal": step, "amplitude": _pair(ref.amplitude)}


def _fmrac_lines(c: Any) -> dict[str, object]:
    paper = c.membership == TRIANGULAR and c.span == math.pi / 2 and c.coupling_bound
    if not paper or c.dead_zone.any():
        raise ValueError(
            "the floor has triangular sets, span pi/2, no dead zone, the coupling bound"
        )
    lines = {key: _pair(c[key]) for key in FMRAC_KEYS}
    return lines | {"P0": _pair(c.P[0]), "P1": _pair(c.P[1]), "rac": 0}


def _rac_lines(c: Any, theta0: tuple[float, float]) -> dict[str, object]:
    if (c.l, c.g, c.kv.tolist()) != (1.0, 9.41, [0.3, 0.5]):
        raise ValueError("the floor's RAC knows l = 1, g = 9.41, kv = (0.3, 0.5) only")
    lines: dict[str, object] = {key: _pair(c[field]) for key, field in RAC_KEYS.items()}
    return lines | {"sigma0": c.sigma0, "M0": c.M0, "theta0": _pair(np.array(theta0)), "rac": 1}


def floor_params(config: RunConfig) -> str:
    """The parameter file of ``config`` (raises if the floor cannot run it)."""
    robot_name, reference, ctrl = roles(config)
    robot = config.components[robot_name]
    extra = set(robot.start_values) - set(ROBOT_KEYS)
    if extra:
        raise ValueError(f"the floor sets only {ROBOT_KEYS}, not {sorted(extra)}")
    ref_record, ctrl_record, ctrl_params = _built(config, reference, ctrl)
    lines: dict[str, object] = {
        "stop_time": config.stop_time,
        "step": config.step_size,
        "n_steps": config.n_steps,
        "output_every": config.output_every,
        "substeps": robot.solver.substeps,
        "event_tol": robot.solver.event_tolerance,
    }
    lines |= {k: robot.start_values[k] for k in ROBOT_KEYS if k in robot.start_values}
    lines |= _reference_lines(ref_record)
    if config.components[ctrl].type == "fmrac":
        lines |= _fmrac_lines(ctrl_record)
    else:
        lines |= _rac_lines(ctrl_record, ctrl_params.theta0)
    return "".join(f"{k} {v}\n" for k, v in lines.items())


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
