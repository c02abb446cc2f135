"""``run_fast``: a supported config through the compiled loop, same observers and report.

The slaves are built and initialised by the generic code (so start values, initialisation
and the first event iteration are the generic path's); then :func:`loop.run_chunk` drives the
FMU through its C functions in batches of output rows, and Python only hands the rows to the
observers (CSV, metadata, recorder, progress bar).
"""

from __future__ import annotations

import time as wallclock
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..config.model import RunConfig
from ..errors import FmracError
from ..master.execution import signals_handled
from ..master.system import System
from ..observers import MetadataWriter, Observer, ProgressBar, RunInfo, RunOutcome, RunResult
from ..runner import RunReport, build_system, run_info
from . import loop
from .csvfmt import ChunkCsv
from .ffi import FMI2_FUNCTIONS, function_table
from .plan import LoopPlan, check_config, make_plan

ROWS_PER_CHUNK = 4096


@dataclass
class FastRunReport(RunReport):
    """A RunReport that says which path produced it (``"fast"``)."""

    path: str = "fast"
    n_events: int = 0  # event iterations the plant's integrator ran (time and state events)


def run_fast(
    config: RunConfig,
    outdir: Path | None = None,
    *,
    progress: bool | None = None,
    extra_observers: Sequence[Observer] = (),
) -> FastRunReport:
    """Run ``config`` on the fast path; :class:`FastPathUnsupported` if it is not supported.

    Same contract as :func:`fmrac_cosim.runner.run_config` (files, outcome, in-memory result),
    but the CSV is written (and flushed) a chunk of rows at a time with ``%.17g`` numbers,
    ``extra_observers`` see every row and the progress bar the last row of each chunk.
    """
    check_config(config)
    system = build_system(config)
    try:
        plan = make_plan(config, system)
    except BaseException:
        system.end_all()
        raise
    sinks = _Sinks(config, system, plan, outdir, progress, extra_observers)
    outcome = _execute(config, system, plan, sinks)
    result = sinks.result(outcome)
    return FastRunReport(outcome, result, sinks.csv_path, sinks.meta_path, "fast", sinks.n_events)


class _Sinks:
    """Where rows go: chunked CSV, in-memory chunks, and the row-by-row observers."""

    def __init__(self, config, system, plan, outdir, progress, extra) -> None:  # noqa: ANN001
        self.columns = system.column_names()
        self.row_observers: list[Observer] = list(extra)
        self.progress = ProgressBar(progress)
        self.others: list[Observer] = [self.progress]
        self.csv: ChunkCsv | None = None
        self.csv_path = self.meta_path = None
        if outdir is not None:
            self.csv_path = Path(outdir) / f"{config.name}.csv"
            self.meta_path = Path(outdir) / f"{config.name}.meta.yaml"
            self.csv = ChunkCsv(self.csv_path, ROWS_PER_CHUNK, 1 + len(self.columns))
            self.others.append(MetadataWriter(self.meta_path))
        self.chunks: list[np.ndarray] = []
        self.n_events = 0
        self.last_time: float | None = None  # of the last row written

    def started(self, info: RunInfo) -> None:
        if self.csv is not None:
            self.csv.open(info.columns)
        for obs in self.row_observers + self.others:
            obs.started(info)

    def rows(self, rows: np.ndarray) -> None:
        if not len(rows):
            return
        self.chunks.append(rows.copy())
        self.last_time = float(rows[-1, 0])
        if self.csv is not None:
            self.csv.write(rows)
        for row in rows:
            for obs in self.row_observers:
                obs.record(float(row[0]), row[1:])
        self.progress.record(float(rows[-1, 0]), rows[-1, 1:])

    def finished(self, outcome: RunOutcome) -> None:
        if self.csv is not None:
            self.csv.close()
        for obs in self.row_observers + self.others:
            obs.finished(outcome)

    def result(self, outcome: RunOutcome) -> RunResult:
        data = np.concatenate(self.chunks) if self.chunks else np.zeros((0, 1 + len(self.columns)))
        outputs = {name: data[:, 1 + j] for j, name in enumerate(self.columns)}
        return RunResult(data[:, 0].copy(), outputs, outcome)


def _info(config: RunConfig, system: System, plan: LoopPlan) -> RunInfo:
    order = [plan.ctrl, plan.robot, plan.reference]
    return run_info(config, system, {"path": "fast", "type": "gauss_seidel", "order": order})


class _Loop:
    """The arrays of one run of the compiled loop, set up from the initialised slaves."""

    def __init__(self, config: RunConfig, system: System, plan: LoopPlan) -> None:
        plant = system.slaves[plan.robot]
        model, inst = plant.model, plant.instance
        self.plant, self.plan = plant, plan
        self.f = function_table(inst.raw, inst.component)
        te = np.nan if model.next_time_event is None else model.next_time_event
        tol, substeps = plant.solver.event_tolerance, plant.solver.substeps
        self.rs = np.array([te, tol, substeps, float(model.needs_completed_step), 0, 0, 0, 0])
        self.w = np.zeros((9, model.nx))
        self.w[0] = model.x
        self.zw = np.zeros((3, model.nz))
        self.zw[0] = model.z
        info = np.zeros(4)
        self.ev = (info.view(np.int32), info, np.zeros(2, dtype=np.int32))
        fmrac = plan.kind == "fmrac"
        ctrl = system.slaves[plan.ctrl]
        theta = np.array(ctrl.params.theta0 if not fmrac else (0.0, 0.0), dtype=float)
        u = np.zeros(12) if fmrac else np.array([0.0, 0.0, 0.0, 0.0, *theta])
        r, yref, xm = np.zeros(2), np.zeros(8), np.zeros(4)  # set by first_row
        xin = np.array([inst.get_value("Real", int(v)) for v in plan.vr_in], dtype=float)
        aux, phi, xz = np.zeros(12), np.zeros((2, 3, 5)), np.zeros((2, 3, 5))
        self.ctl = (0 if fmrac else 1, plan.cp, phi, xz, aux, theta, plan.rp, xm, r, yref, u, xin)
        rec = np.zeros(plan.vr_rec.size)
        chk = (np.arange(4), np.arange(rec.size), plan.check_ref, plan.check_ctrl)
        self.io = (plan.vr_in, plan.vr_tau, plan.vr_rec, rec, plan.colsrc, chk)
        self.grid = (
            float(config.start_time), float(config.step_size), float(config.stop_time),
            int(config.n_steps), int(config.output_every), float(config.divergence_bound),
        )  # fmt: skip
        self.rows = np.zeros((ROWS_PER_CHUNK, 1 + plan.colsrc.shape[0]))

    def first_row(self, t0: float) -> np.ndarray:
        """The row at the start time (time, then the recorded columns)."""
        row = np.zeros(self.rows.shape[1])
        if loop.start_row(self.f, self.rs, self.ctl, self.io, t0, row):
            self.raise_fmi_error()
        return row

    def chunk(self, k: int, k_end: int) -> tuple[int, int, int]:
        return loop.run_chunk(
            self.f, self.rs, self.w, self.zw, self.ev, self.ctl, self.io, self.grid, self.rows,
            k, k_end,
        )  # fmt: skip

    def raise_fmi_error(self) -> None:
        name = FMI2_FUNCTIONS[int(self.rs[loop.S_FN]) - 1]
        self.plant.instance.check(int(self.rs[loop.S_STATUS]), name)


def _execute(config: RunConfig, system: System, plan: LoopPlan, sinks: _Sinks) -> RunOutcome:
    started, t, k = wallclock.perf_counter(), config.start_time, 0
    stop_reason: list[str] = []
    try:
        with signals_handled(stop_reason.append):
            status, message, t, k = _steps(config, system, plan, sinks, stop_reason)
    except FmracError as exc:
        status, message = "failed", str(exc)
    finally:
        system.end_all()
    wall = wallclock.perf_counter() - started
    outcome = RunOutcome(status, t, message, wall, k, sinks.last_time)
    sinks.finished(outcome)
    return outcome


def _offender(row: np.ndarray, names: list[str], bound: float) -> str:
    """The first recorded signal of the last row that is not finite or beyond the bound."""
    for name, value in zip(names, row.tolist()):
        if not -bound <= value <= bound:
            what = "is not finite" if not np.isfinite(value) else f"exceeds the bound {bound:g}"
            return f"{name} = {value!r} {what}"
    return "a signal the run does not record left its bound"


def _steps(config, system, plan, sinks, stop_reason):  # noqa: ANN001, ANN202
    """Initialise, then run chunks and hand their rows to the observers."""
    for slave in system.slaves.values():
        slave.setup(config.start_time, config.stop_time)
    for slave in system.slaves.values():
        slave.start_simulation()
    run = _Loop(config, system, plan)
    sinks.started(_info(config, system, plan))
    sinks.rows(run.first_row(config.start_time)[None, :])
    k, t, n = 0, config.start_time, config.n_steps
    while k < n and not stop_reason:
        code, k, n_rows = run.chunk(k, n)
        sinks.n_events = int(run.rs[loop.S_EVENTS])
        sinks.rows(run.rows[:n_rows])
        t = config.time_at(k)
        if code == loop.FMI_ERROR:
            run.raise_fmi_error()
        if code == loop.TERMINATE:
            return "failed", f"FMU {plan.robot!r} asked to terminate at t = {t:.9g} s", t, k
        if code == loop.DIVERGED:
            last = run.rows[n_rows - 1, 1:] if n_rows else np.zeros(0)
            culprit = _offender(last, system.column_names(), config.divergence_bound)
            return "diverged", f"diverged at t = {t:.9g} s: {culprit}", t, k
    if stop_reason:
        return "interrupted", f"interrupted by {stop_reason[0]} at t = {t:.9g} s", t, k
    return "completed", "", t, k
