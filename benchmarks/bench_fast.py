"""Issue 6's table: the C floor, the fast path, the generic path and a plain fmpy-API loop.

For the paper-rate payload experiment (configs/paper/payload_fmrac.yaml: FMRAC, 5e-5 s,
100 s, 1 ms logging, CSV on) and the 1 kHz one (configs/1khz/payload_fmrac.yaml), each path
runs in this process (the floor as a subprocess) on the same config; the table shows wall
times (medians of repeats), the ratio to the floor of the same run and the largest
difference from the generic path over all recorded columns.

    python benchmarks/bench_fast.py                   # full horizon (generic: minutes)
    python benchmarks/bench_fast.py --stop 10         # a quick look at a 10 s horizon
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
from fmpy.util import read_csv

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "floor"))
sys.path.insert(0, str(HERE))

from floor import build_floor, run_floor  # noqa: E402
from fmpy_loop import run_fmpy_loop  # noqa: E402

from fmrac_cosim.build import build_stale  # noqa: E402
from fmrac_cosim.config.loader import load_config  # noqa: E402
from fmrac_cosim.config.model import RunConfig  # noqa: E402
from fmrac_cosim.runner import run_config  # noqa: E402

EXPERIMENTS = {
    "paper": HERE.parent / "configs" / "paper" / "payload_fmrac.yaml",
    "1khz": HERE.parent / "configs" / "1khz" / "payload_fmrac.yaml",
}


def _timed(run: Callable[[Path], Path], outdir: Path, repeats: int) -> tuple[float, Path]:
    """Median wall time of ``repeats`` runs of ``run(outdir)`` and the CSV of the last one."""
    times, csv = [], outdir
    for i in range(repeats):
        out = outdir / f"r{i}"
        t0 = time.perf_counter()
        csv = run(out)
        times.append(time.perf_counter() - t0)
    return statistics.median(times), csv


def _difference(csv: Path, generic: dict[str, np.ndarray]) -> float:
    data = read_csv(str(csv))
    return max(float(np.max(np.abs(data[n] - generic[n]))) for n in generic)


def measure(config: RunConfig, tmp: Path, repeats: int, slow_repeats: int) -> list[tuple]:
    """Rows (path, seconds, ratio to the floor, max |difference| from the generic path)."""
    exe = build_floor(tmp)

    def floor(out: Path) -> Path:
        out.mkdir(parents=True, exist_ok=True)
        return run_floor(config, out, exe)[0]

    def fast(out: Path) -> Path:
        report = run_config(config, out, progress=False, path="fast")
        assert report.outcome.ok, report.outcome.message
        return Path(report.csv)

    def generic(out: Path) -> Path:
        report = run_config(config, out, progress=False, path="generic")
        assert report.outcome.ok, report.outcome.message
        return Path(report.csv)

    fast(tmp / "warm-up")  # compiles the kernels (or loads them from numba's cache)
    results = {
        "C floor": _timed(floor, tmp / "floor", repeats),
        "fast path": _timed(fast, tmp / "fast", repeats),
        "generic path": _timed(generic, tmp / "generic", slow_repeats),
        "fmpy-API loop": _timed(lambda o: run_fmpy_loop(config, o), tmp / "fmpy", slow_repeats),
    }
    reference = read_csv(str(results["generic path"][1]))
    generic_columns = {n: reference[n] for n in reference.dtype.names}
    t_floor = results["C floor"][0]
    return [
        (name, sec, sec / t_floor, _difference(csv, generic_columns))
        for name, (sec, csv) in results.items()
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stop", type=float, default=None, help="horizon (default: 100 s)")
    parser.add_argument("--repeats", type=int, default=3, help="floor and fast path")
    parser.add_argument("--slow-repeats", type=int, default=1, help="generic and fmpy loop")
    parser.add_argument("--only", choices=sorted(EXPERIMENTS), action="append")
    args = parser.parse_args()
    for name in args.only or list(EXPERIMENTS):
        overrides = [] if args.stop is None else [f"stop_time={args.stop}"]
        config = load_config(EXPERIMENTS[name], overrides)
        build_stale(config)
        with tempfile.TemporaryDirectory() as tmp:
            rows = measure(config, Path(tmp), args.repeats, args.slow_repeats)
        load = " ".join(f"{v:.2f}" for v in os.getloadavg())
        print(f"\n{name}: {config.name}, h = {config.step_size:g} s, {config.stop_time:g} s, ")
        print(f"{config.n_steps} steps, CSV every {config.output_every} (load average {load})")
        print("| path | wall time [s] | x floor | max abs diff vs generic |")
        print("|---|---:|---:|---:|")
        for path, sec, ratio, diff in rows:
            print(f"| {path} | {sec:.3f} | {ratio:.2f} | {diff:.1e} |")


if __name__ == "__main__":
    main()
