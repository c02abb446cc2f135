"""One sweep run, as a dask task: build the config, run it in its folder, compute the metrics.

:func:`run_point` is a top-level function of plain, picklable data, so any dask worker can
run it; it builds its own RunConfig (and so extracts its own FMUs) and shares nothing. The run
folder holds the run's CSV and ``.meta.yaml`` and, written last, ``result.yaml`` (the
:class:`RunRecord`): a folder with a ``result.yaml`` holds a finished run.
"""

from __future__ import annotations

import math
import os
import shutil
import socket
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import yaml

from ..analysis.metrics import MetricSpec, compute_metrics
from ..errors import FmracError
from ..observers import RunOutcome, RunResult

RECORD_FILE = "result.yaml"
FINISHED = ("completed", "diverged", "failed")  # outcomes a re-run keeps


@dataclass(frozen=True)
class RunTask:
    """Everything a worker needs for one run (no open files, no live objects)."""

    run_id: str
    parameters: dict[str, Any]
    document: dict[str, Any]
    source: str | None
    overrides: tuple[str, ...]
    run_dir: str
    metrics: tuple[MetricSpec, ...] = ()
    digest: str = ""
    metrics_digest: str = ""


@dataclass
class RunRecord:
    """How one run ended: a summary row, saved as the run folder's ``result.yaml``."""

    run_id: str
    parameters: dict[str, Any]
    status: str
    error: str = ""
    end_time: float = math.nan
    wall_time: float = math.nan
    metrics: dict[str, float] = field(default_factory=dict)
    metrics_error: str = ""
    csv: str | None = None
    worker: str = ""  # host:pid that ran it
    digest: str = ""
    metrics_digest: str = ""

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> RunRecord:
        known = {name: data[name] for name in cls.__dataclass_fields__ if name in data}
        return cls(**known)


def run_point(task: RunTask) -> RunRecord:
    """Run one point in ``task.run_dir`` (emptied first); never raises for a failed run."""
    from ..config.loader import config_from_dict
    from ..runner import run_config

    started = time.perf_counter()
    run_dir = Path(task.run_dir)
    shutil.rmtree(run_dir, ignore_errors=True)
    run_dir.mkdir(parents=True)
    record = RunRecord(
        task.run_id,
        task.parameters,
        "failed",
        metrics=dict.fromkeys((m.name for m in task.metrics), math.nan),
        worker=f"{socket.gethostname()}:{os.getpid()}",
        digest=task.digest,
        metrics_digest=task.metrics_digest,
    )
    try:
        config = config_from_dict(task.document, task.source, task.overrides)
        report = run_config(config, run_dir, progress=False)
    except FmracError as exc:  # a config or FMU error found before the run started
        record.error = str(exc)
    except Exception as exc:  # a bug in a slave's constructor: report it, go on
        record.error = f"{type(exc).__name__}: {exc}"
    else:
        outcome = report.outcome
        record.status, record.error = outcome.status, outcome.message
        record.end_time, record.csv = outcome.end_time, report.csv.name if report.csv else None
        record.metrics, record.metrics_error = safe_metrics(report.result, task.metrics, outcome)
    record.wall_time = time.perf_counter() - started
    write_record(run_dir, record)
    return record


def safe_metrics(
    result: RunResult, specs: tuple[MetricSpec, ...], outcome: RunOutcome | None
) -> tuple[dict[str, float], str]:
    """The metrics, or NaN for all and the reason if one of them cannot be computed."""
    try:
        return compute_metrics(result, specs, outcome), ""
    except ValueError as exc:
        return dict.fromkeys((m.name for m in specs), math.nan), str(exc)


def recompute_metrics(
    run_dir: Path, record: RunRecord, specs: tuple[MetricSpec, ...], digest: str
) -> RunRecord:
    """``record`` with its metrics computed again from the run's CSV (the spec changed)."""
    from ..analysis.compare import load_trace

    metrics, problem = dict.fromkeys((m.name for m in specs), math.nan), ""
    if record.csv:  # else the run failed before it wrote any data
        try:
            data = load_trace(run_dir / record.csv)
        except (OSError, ValueError) as exc:
            problem = f"metrics: cannot read {record.csv} ({exc})"
        else:
            outputs = {name: data[name] for name in data.dtype.names if name != "time"}
            outcome = RunOutcome(record.status, record.end_time)
            metrics, problem = safe_metrics(RunResult(data["time"], outputs), specs, outcome)
    updated = replace(record, metrics=metrics, metrics_digest=digest, metrics_error=problem)
    write_record(run_dir, updated)
    return updated


def write_record(run_dir: Path, record: RunRecord) -> None:
    """Write ``result.yaml`` atomically (a half-written marker would look finished)."""
    path = run_dir / RECORD_FILE
    tmp = path.with_suffix(".tmp")
    doc = asdict(record)
    tmp.write_text(yaml.safe_dump(doc, sort_keys=False, allow_unicode=True), encoding="utf-8")
    os.replace(tmp, path)


def read_record(run_dir: Path) -> RunRecord | None:
    """The run folder's record, or None if it has none (not run, or cut off) or is unreadable."""
    try:
        data = yaml.safe_load((run_dir / RECORD_FILE).read_text(encoding="utf-8"))
        return RunRecord.from_dict(data) if isinstance(data, dict) else None
    except (OSError, yaml.YAMLError, TypeError):
        return None
