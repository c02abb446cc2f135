"""The execution: owns time and the lifecycle; steps the algorithm and informs observers.

Time is an integer step count, ``t_k = start + k h``, so a 100 s run ends at exactly 100.0.
Scenario events are applied before the step that starts at (or first after) their time.
A run always ends with every slave's ``end_simulation`` and every observer's ``finished``,
whether it completed, failed, diverged or was interrupted (SIGINT/SIGTERM).
"""

from __future__ import annotations

import math
import signal
import threading
import time as wallclock
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import DivergenceError, FmracError
from ..observers import Observer, RunInfo, RunOutcome
from .algorithm import Algorithm
from .system import System, group_pairs


@dataclass(frozen=True)
class TimeGrid:
    start: float
    stop: float
    step: float
    n_steps: int
    output_every: int

    def time_at(self, k: int) -> float:
        return self.stop if k == self.n_steps else self.start + k * self.step


@dataclass(frozen=True)
class Action:
    """At step ``k``, set ``variable`` of ``component`` to ``value``."""

    k: int
    component: str
    variable: str
    value: Any


class Execution:
    """Runs a system over a time grid with an algorithm, observers and scenario actions."""

    _recorded_time: float | None = None

    def __init__(
        self,
        system: System,
        algorithm: Algorithm,
        grid: TimeGrid,
        observers: Sequence[Observer] = (),
        actions: Sequence[Action] = (),
        divergence_bound: float = math.inf,
        info: RunInfo | None = None,
    ) -> None:
        self.system, self.algorithm, self.grid = system, algorithm, grid
        self.observers = list(observers)
        self.actions: dict[int, list[Action]] = {}
        for a in actions:
            self.actions.setdefault(a.k, []).append(a)
        self.bound = divergence_bound
        self.info = info
        self._stop_reason: str | None = None
        self._columns = system.column_positions()
        self._row = np.zeros(len(self._columns))
        self._scatter = _scatter_plan(self._columns)

    def run(self) -> RunOutcome:
        """Run to the stop time (or the first failure); never raises a FmracError."""
        started, t = wallclock.perf_counter(), self.grid.start
        with signals_handled(self._request_stop):
            try:
                self._initialize()
                t = self._loop()
                status, message = self._status_after_loop(t)
                self._record_final(t)
            except DivergenceError as exc:  # the point is complete: keep the row that shows it
                status, message, t = "diverged", str(exc), self._last_time
                self._record_final(t)
            except FmracError as exc:
                status, message, t = "failed", str(exc), self._last_time
            except Exception as exc:  # a slave's own bug: report where, keep the data
                status, t = "failed", self._last_time
                message = (
                    f"{self._current_name()} raised {type(exc).__name__}: {exc} at t = {t:.9g} s"
                )
            finally:
                self.system.end_all()
        outcome = RunOutcome(
            status,
            t,
            message,
            wallclock.perf_counter() - started,
            self._steps_done,
            self._recorded_time,
        )
        for obs in self.observers:
            obs.finished(outcome)
        return outcome

    # -- phases -----------------------------------------------------------------------------------
    def _initialize(self) -> None:
        self._last_time, self._steps_done = self.grid.start, 0
        self._recorded_time: float | None = None
        for slave in self.system.slaves.values():
            slave.setup(self.grid.start, self.grid.stop)
        for slave in self.system.slaves.values():
            slave.start_simulation()
        self.system.read_all_outputs()
        self._check(self.grid.start)
        info = self.info or RunInfo(
            "run",
            self.system.column_names(),
            self.grid.start,
            self.grid.stop,
            self.grid.step,
            self.grid.step * self.grid.output_every,
            self.grid.n_steps,
        )
        for obs in self.observers:
            obs.started(info)
        self._record(self.grid.start)

    def _loop(self) -> float:
        """Step to the stop time, or until a stop is requested; return the time reached."""
        grid, step, actions = self.grid, self.algorithm.do_step, self.actions
        every, h, t = grid.output_every, grid.step, grid.start
        for k in range(grid.n_steps):
            if actions and k in actions:
                self._apply(actions[k])
            step(t, h)
            t = grid.time_at(k + 1)
            self._last_time, self._steps_done = t, k + 1
            self._check(t)
            if (k + 1) % every == 0 or k + 1 == grid.n_steps:
                self._record(t)
            if self._stop_reason is not None:
                break
        return t

    def _status_after_loop(self, t: float) -> tuple[str, str]:
        if self._stop_reason is None:
            return "completed", ""
        return "interrupted", f"interrupted by {self._stop_reason} at t = {t:.9g} s"

    # -- per step ---------------------------------------------------------------------------------
    def _apply(self, actions: list[Action]) -> None:
        for a in actions:
            self.system.slaves[a.component].set_parameter(a.variable, a.value)

    def _check(self, t: float) -> None:
        bound = self.bound
        for values in self.system.values:
            if len(values):
                # plain floats are cheaper than numpy for a few values; a NaN or an infinity
                # makes the sum NaN or infinite, so one comparison catches both
                v = values.tolist()
                total = sum(v)
                if total != total or abs(total) == math.inf or max(map(abs, v)) > bound:
                    message = f"diverged at t = {t:.9g} s: {self._offender(bound)}"
                    raise DivergenceError(message, time=t)

    def _offender(self, bound: float) -> str:
        for i, name in enumerate(self.system.names):
            for j, v in enumerate(self.system.values[i]):
                if not abs(v) <= bound:
                    what = (
                        "is not finite" if not math.isfinite(v) else f"exceeds the bound {bound:g}"
                    )
                    return f"{name}.{self.system.ports[i].output_names[j]} = {float(v)!r} {what}"
        return "a signal left its bound"

    def _record_final(self, t: float) -> None:
        if self._recorded_time is not None and self._recorded_time != t:
            self._record(t)

    def _record(self, t: float) -> None:
        """Hand the recorded columns at ``t`` to the observers (one reused row buffer)."""
        self._recorded_time = t
        row, values = self._row, self.system.values
        for i, columns, positions in self._scatter:
            row[columns] = values[i][positions]
        for obs in self.observers:
            obs.record(t, row)

    def _current_name(self) -> str:
        i = getattr(self.algorithm, "current", None)
        return f"component {self.system.names[i]!r}" if i is not None else "a component"

    def _request_stop(self, reason: str) -> None:
        self._stop_reason = reason


def _scatter_plan(columns: list[tuple[int, int]]) -> list[tuple[int, np.ndarray, np.ndarray]]:
    """Per slave: (slave, row columns, positions in its value vector) of the recorded columns."""
    return group_pairs((i, j, p) for j, (i, p) in enumerate(columns))


class signals_handled:
    """Turn SIGINT/SIGTERM into a stop request for the duration of a run (main thread only)."""

    def __init__(self, request_stop: Callable[[str], None]) -> None:
        self.request_stop = request_stop
        self._previous: dict[int, Any] = {}

    def __enter__(self) -> None:
        if threading.current_thread() is not threading.main_thread():
            return
        for sig, label in ((signal.SIGINT, "SIGINT"), (signal.SIGTERM, "SIGTERM")):
            self._previous[sig] = signal.signal(sig, lambda *_a, _l=label: self.request_stop(_l))

    def __exit__(self, *exc: object) -> None:
        for sig, handler in self._previous.items():
            signal.signal(sig, handler)
