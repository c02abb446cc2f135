"""Memory of a run against its horizon: max RSS of ``fmrac-cosim run`` (rows only in the CSV)
and of ``run_config`` keeping the rows in memory (the Python API's default), per horizon.

The 1 kHz payload experiment (robot FMU, reference model, FMRAC; a row every step), each run
in a fresh process, measured with ``wait4``'s ``ru_maxrss``. Prints a table; the CLI's
memory should not grow with the horizon.

Run: ``python benchmarks/bench_memory.py`` (``--horizons 10 100 1000``).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "configs" / "1khz" / "payload_fmrac.yaml"
API = """
import sys
from pathlib import Path
from fmrac_cosim.config.loader import load_config
from fmrac_cosim.runner import run_config
config = load_config(sys.argv[1], [f"stop_time={sys.argv[2]}", "robot.payload_time=5"])
report = run_config(config, Path(sys.argv[3]), progress=False)
assert report.outcome.ok, report.outcome.message
"""


def max_rss_mb(command: list[str]) -> float:
    """Run ``command``; its peak resident memory in MB (it must succeed)."""
    proc = subprocess.Popen(command, stdout=subprocess.DEVNULL)
    _pid, status, usage = os.wait4(proc.pid, 0)
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"failed: {' '.join(command)}")
    return usage.ru_maxrss / 1024


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--horizons", type=float, nargs="+", default=[10.0, 100.0, 1000.0])
    args = parser.parse_args()
    print(f"load average before: {os.getloadavg()[0]:.2f}")
    print("| horizon [s] | rows | CLI run, max RSS [MB] | run_config keeping rows [MB] |")
    print("|---:|---:|---:|---:|")
    with tempfile.TemporaryDirectory() as out:
        for horizon in args.horizons:
            sets = [f"stop_time={horizon:g}", "robot.payload_time=5"]
            cli = [sys.executable, "-m", "fmrac_cosim", "run", str(CONFIG), "-o", out, "--set"]
            api = [sys.executable, "-c", API, str(CONFIG), f"{horizon:g}", out]
            rows = round(horizon * 1000) + 1
            print(
                f"| {horizon:g} | {rows} | {max_rss_mb(cli + sets):.0f} | {max_rss_mb(api):.0f} |"
            )


if __name__ == "__main__":
    main()
