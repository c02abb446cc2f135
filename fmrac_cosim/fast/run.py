"""``run_fast``: a supported config through the compiled loop, same observers and report.

The slaves are built and initialised by the generic code (so start values, initialisation
and the first event iteration are the generic path's); then :func:`loop.run_chunk` drives
the nodes in batches of output rows, and Python only hands the rows to the observers (CSV,
metadata, recorder, progress bar). A chunk ends at the step of a scenario event, which is
applied in Python through the slave's ``set_parameter`` (as the generic path does) between
:meth:`Network.push` and :meth:`Network.pull`; SIGINT/SIGTERM are honoured between chunks.
"""

from __future__ import annotations

import time as wallclock
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..config.model import RunConfig
from ..errors import FmracError
from ..master.execution import Action, signals_handled
from ..master.system import System
from ..observers import MetadataWriter, Observer, ProgressBar, RunInfo, RunOutcome, RunResult
from ..runner import RunReport, build_system, run_info, scenario_actions
from . import loop
from .crashsafe import crash_guard
from .csvfmt import SINK, ChunkCsv
from .network import Network
from .plan import Node, check_config, make_nodes

ROWS_PER_CHUNK = 4096


@dataclass
class FastRunReport(RunReport):
    """A RunReport that says which path produced it (``"fast"``)."""

    path: str = "fast"
    n_events: int = 0  # event iterations the ME FMUs' integrators ran (time and state events)


def run_fast(
    config: RunConfig,
    outdir: Path | None = None,
    *,
    progress: bool | None = None,
    extra_observers: Sequence[Observer] = (),
) -> FastRunReport:
    """Run ``config`` on the fast path; :class:`FastPathUnsupported` if it is not supported.

    Same contract as :func:`fmrac_cosim.runner.run_config` (files, outcome, in-memory result),
    but the CSV's numbers are ``%.17g`` and it is written (and flushed) a chunk of up to
    ``ROWS_PER_CHUNK`` rows at a time (every row recorded reaches it, even if an FMU crashes
    the process: :mod:`.crashsafe`); ``extra_observers`` see every row and the progress bar
    the last row of each chunk.
    """
    check_config(config)
    system = build_system(config)
    try:
        actions = scenario_actions(config, system)
        nodes = make_nodes(system)
    except BaseException:
        system.end_all()
        raise
    sinks = _Sinks(config, system, outdir, progress, extra_observers)
    with crash_guard():
        outcome = _execute(config, system, nodes, actions, sinks)
    result = sinks.result(outcome)
    return FastRunReport(outcome, result, sinks.csv_path, sinks.meta_path, "fast", sinks.n_events)


class _Sinks:
    """Where rows go: chunked CSV, in-memory chunks, and the row-by-row observers."""

    def __init__(self, config, system, outdir, progress, extra) -> None:  # noqa: ANN001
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

    @property
    def csv_sink(self) -> tuple[np.ndarray, np.ndarray]:
        """What the compiled loop appends rows with: (sink, byte buffer)."""
        return SINK, self.csv.out if self.csv is not None else np.zeros(1, dtype=np.uint8)

    def first_row(self, row: np.ndarray) -> None:
        """The row at the start time (written to the CSV here; the loop writes the others)."""
        if self.csv is not None:
            self.csv.write(row)
        self.rows(row[None, :])

    def rows(self, rows: np.ndarray) -> None:
        """Rows of a chunk (formatted by the loop): to the CSV, the result and the observers."""
        if self.csv is not None:
            self.csv.flush()
        if not len(rows):
            return
        self.chunks.append(rows.copy())
        self.last_time = float(rows[-1, 0])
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


def _info(config: RunConfig, system: System) -> RunInfo:
    order = list(config.algorithm.order) or list(config.components)
    return run_info(config, system, {"path": "fast", "type": config.algorithm.type, "order": order})


@dataclass
class _Progress:
    """Where the run is: steps done and the time reached (for the outcome of a failure)."""

    k: int
    t: float


def _execute(
    config: RunConfig, system: System, nodes: list[Node], actions: list[Action], sinks: _Sinks
) -> RunOutcome:
    started = wallclock.perf_counter()
    at = _Progress(0, config.start_time)
    stop_reason: list[str] = []
    try:
        with signals_handled(stop_reason.append):
            status, message = _steps(config, system, nodes, actions, sinks, stop_reason, at)
    except FmracError as exc:
        status, message = "failed", str(exc)
    finally:
        system.end_all()
    wall = wallclock.perf_counter() - started
    outcome = RunOutcome(status, at.t, message, wall, at.k, sinks.last_time)
    sinks.finished(outcome)
    return outcome


def _offender(system: System, bus: np.ndarray, bound: float) -> str:
    """The first held value (system order) that is not finite or beyond the bound."""
    j = 0
    for name, port in zip(system.names, system.ports):
        for output in port.output_names:
            v = float(bus[j])
            j += 1
            if not abs(v) <= bound:
                what = "is not finite" if not np.isfinite(v) else f"exceeds the bound {bound:g}"
                return f"{name}.{output} = {v!r} {what}"
    return "a signal left its bound"


def _start(config: RunConfig, system: System, nodes: list[Node]) -> Network:
    """Initialise every slave (the generic path's code) and lay out the compiled tables."""
    for slave in system.slaves.values():
        slave.setup(config.start_time, config.stop_time)
    for slave in system.slaves.values():
        slave.start_simulation()
    system.read_all_outputs()
    return Network(config, system, nodes)


def _apply(system: System, net: Network, actions: list[Action], t: float) -> None:
    """Scenario actions through the slaves' set_parameter (Execution._apply), then re-sync."""
    net.push(t)
    for a in actions:
        try:
            system.slaves[a.component].set_parameter(a.variable, a.value)
        except FmracError:
            raise
        except Exception as exc:
            message = f"component {a.component!r} raised {type(exc).__name__}: {exc}"
            raise FmracError(f"{message} at t = {t:.9g} s") from exc
    net.pull()


def _steps(config, system, nodes, actions, sinks, stop_reason, at):  # noqa: ANN001, ANN202
    """Initialise, then run chunks (up to each scenario event) and hand rows to the observers."""
    net = _start(config, system, nodes)
    sinks.started(_info(config, system))
    bound, n, h = config.divergence_bound, config.n_steps, config.step_size
    if loop.diverged(net.nd, net.bus, bound):
        return "diverged", f"diverged at t = {at.t:.9g} s: {_offender(system, net.bus, bound)}"
    row = np.zeros(1 + net.cols.size)
    loop.record(net.bus, net.cols, config.start_time, row)
    sinks.first_row(row)
    grid = (config.start_time, h, config.stop_time, n, config.output_every, bound)
    rows, csv = np.zeros((ROWS_PER_CHUNK, 1 + net.cols.size)), sinks.csv_sink
    by_k: dict[int, list[Action]] = {}
    for a in actions:
        by_k.setdefault(a.k, []).append(a)
    while at.k < n and not stop_reason:
        if at.k in by_k:
            _apply(system, net, by_k[at.k], at.t)
        k_end = min([k for k in by_k if k > at.k] + [n])
        args = (net.net, net.busv, net.gat, grid, net.cols, csv, rows, net.err, at.k, k_end)
        code, at.k, n_rows = loop.run_chunk(*args)
        at.t = config.time_at(at.k)
        sinks.n_events = net.n_events
        sinks.rows(rows[:n_rows])
        if code == loop.DIVERGED:
            return "diverged", f"diverged at t = {at.t:.9g} s: {_offender(system, net.bus, bound)}"
        if code != loop.OK:
            net.raise_error(code, h)
    if stop_reason:
        return "interrupted", f"interrupted by {stop_reason[0]} at t = {at.t:.9g} s"
    return "completed", ""
