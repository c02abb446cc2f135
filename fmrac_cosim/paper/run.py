"""``fmrac-cosim paper``: run the Section V experiments under each setting, then report.

A setting is a folder of configs (``configs/paper``, ``configs/1khz``) plus overrides for the
FMRAC or the RAC runs (friction law, gain reading). Runs go to ``OUTDIR/<setting>/``; figures,
``metrics.csv`` and ``metrics.md`` to ``OUTDIR``.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path

from ..build import build_stale
from ..config.loader import load_config
from ..observers import RunResult
from ..runner import run_config, warm_up
from . import figures
from .report import MetricRow, verdicts, window_rows, write_tables

CONFIG_ROOT = Path(__file__).resolve().parents[2] / "configs"
EXPERIMENTS = ("tracking", "payload", "step")
CONTROLLERS = ("fmrac", "rac")


@dataclass(frozen=True)
class Setting:
    name: str
    folder: str
    description: str
    fmrac_overrides: tuple[str, ...] = ()
    rac_overrides: tuple[str, ...] = ()

    def overrides(self, controller: str) -> tuple[str, ...]:
        return self.fmrac_overrides if controller == "fmrac" else self.rac_overrides


SETTINGS: dict[str, Setting] = {
    s.name: s
    for s in (
        Setting("paper", "paper", "gains A, sign friction, the stable paper period, delta 0.1"),
        Setting("1khz", "1khz", "gains B at 1 kHz with the wider boundary layer (delta 0.5)"),
        Setting("gains-B", "paper", "as 'paper' with gain reading B", ("ctrl.gains=B",)),
        Setting(
            "friction-sin",
            "paper",
            "as 'paper' with Coulomb k_c sin(dq) as printed",
            ("robot.coulomb=1",),
            ("robot.coulomb=1",),
        ),
        Setting(
            "friction-tanh",
            "paper",
            "as 'paper' with Coulomb k_c tanh(dq/0.01)",
            ("robot.coulomb=2",),
            ("robot.coulomb=2",),
        ),
    )
}
DEFAULT_SETTINGS = ("paper", "1khz")


@dataclass(frozen=True)
class PaperRun:
    """One finished experiment run: how it ended and its in-memory result."""

    name: str
    status: str
    message: str
    wall: float
    step_size: float
    result: RunResult


def _run_one(config_path: str, overrides: tuple[str, ...], outdir: str) -> PaperRun:
    """Worker: run one config (its CSV and metadata go to ``outdir``)."""
    config = load_config(config_path, overrides)
    report = run_config(config, Path(outdir), progress=False)
    o = report.outcome
    return PaperRun(config.name, o.status, o.message, o.wall_time, config.step_size, report.result)


def run_setting_jobs(settings: Sequence[Setting], outdir: Path, workers: int) -> dict[str, dict]:
    """Run every (setting, experiment, controller) config, ``workers`` at a time.

    The configs are loaded here first (a config error stops everything before any run) and
    the bundled FMUs they need built (:func:`fmrac_cosim.build.build_stale`, one line each on
    stderr) before any worker starts; the workers only load and run.
    """
    runs = [
        (s, f"{exp}_{ctrl}", str(CONFIG_ROOT / s.folder / f"{exp}_{ctrl}.yaml"), s.overrides(ctrl))
        for s in settings
        for exp in EXPERIMENTS
        for ctrl in CONTROLLERS
    ]
    configs = [load_config(path, overrides) for _, _, path, overrides in runs]
    build_stale(configs)
    seconds = warm_up(configs)
    print(f"  compiled kernels (or loaded them from numba's cache) in {seconds:.1f} s", flush=True)
    jobs = {}
    with ProcessPoolExecutor(max_workers=workers) as pool:
        for s, run, path, overrides in runs:
            future = pool.submit(_run_one, path, overrides, str(outdir / s.name))
            jobs[future] = (s.name, run)
        done: dict[str, dict[str, PaperRun]] = {s.name: {} for s in settings}
        for future in as_completed(jobs):
            setting, run = jobs[future]
            out = done[setting][run] = future.result()
            note = f"  ({out.message})" if out.message else ""
            print(
                f"  {setting:>14s} {run:<15s} {out.status:<10s} {out.wall:7.1f} s{note}", flush=True
            )
    return done


def run_paper(
    outdir: Path, setting_names: Sequence[str] = DEFAULT_SETTINGS, workers: int = 2
) -> Path:
    """Run, plot and tabulate; returns the path of ``metrics.md``."""
    started = time.perf_counter()
    settings = [SETTINGS[n] for n in setting_names]
    results = run_setting_jobs(settings, outdir, workers)
    rows: list[MetricRow] = []
    judged, run_info = {}, {}
    for s in settings:
        res = results[s.name]
        for run, r in res.items():
            if len(r.result.time):
                exp, ctrl = run.split("_")
                rows += window_rows(s.name, exp, ctrl, r.result)
        _figures(s, res, outdir)
        status = {run: r.status for run, r in res.items()}
        judged[s.name] = verdicts(rows, s.name, status)
        run_info[s.name] = {run: res[run] for run in sorted(res)}
    _, md = write_tables(rows, judged, run_info, outdir)
    print(f"paper: {len(settings)} settings in {time.perf_counter() - started:.0f} s -> {md}")
    return md


def _figures(s: Setting, res: dict[str, PaperRun], outdir: Path) -> None:
    base = outdir / "figures" / s.name
    ok = {run: r.result for run, r in res.items() if len(r.result.time) > 1}
    if "tracking_fmrac" in ok:
        figures.response(
            ok["tracking_fmrac"],
            f"FMRAC tracking ({s.name}; cf. Fig. 2)",
            base / "fig2_tracking_fmrac.png",
        )
    if "tracking_rac" in ok:
        figures.response(
            ok["tracking_rac"],
            f"RAC tracking ({s.name}; cf. Fig. 3)",
            base / "fig3_tracking_rac.png",
        )
    pay = {c.upper(): ok[f"payload_{c}"] for c in CONTROLLERS if f"payload_{c}" in ok}
    if pay:
        figures.errors_compared(
            pay,
            f"Tracking errors, payload at t = 50 s ({s.name}; cf. Fig. 4)",
            base / "fig4_payload_errors.png",
            window=(40.0, 70.0),
        )
    step = {c.upper(): ok[f"step_{c}"] for c in CONTROLLERS if f"step_{c}" in ok}
    if step:
        figures.step_errors(step, base / "fig5_step_errors.png")
