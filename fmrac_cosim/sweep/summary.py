"""``summary.csv``: one row per run point (run_id, parameters, metrics, status, error, times).

Numbers are written at full precision (``repr``; NaN as ``nan``); list and mapping parameter
values as one-line YAML. A point not run yet has status ``pending``.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from .points import format_value
from .worker import RunRecord

TAIL = ("status", "error", "end_time", "wall_time")


@dataclass(frozen=True)
class Summary:
    """A summary table read back: columns, rows (numbers as floats), parameter and metric names."""

    columns: list[str]
    rows: list[dict[str, Any]]
    parameters: list[str] = field(default_factory=list)
    metrics: list[str] = field(default_factory=list)

    def column(self, name: str) -> list[Any]:
        if name not in self.columns:
            raise KeyError(name)
        return [row[name] for row in self.rows]


def write_summary(
    path: Path, records: Sequence[RunRecord], parameters: Sequence[str], metrics: Sequence[str]
) -> Path:
    """Write ``summary.csv`` (atomically) and return its path."""
    columns = ["run_id", *parameters, *metrics, *TAIL]
    tmp = path.with_suffix(".tmp")
    with open(tmp, "w", encoding="utf-8", newline="") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(columns)
        for record in records:
            writer.writerow(_row(record, parameters, metrics))
    tmp.replace(path)
    return path


def _row(record: RunRecord, parameters: Sequence[str], metrics: Sequence[str]) -> list[str]:
    error = "; ".join(text for text in (record.error, record.metrics_error) if text)
    return [
        record.run_id,
        *(_cell(record.parameters.get(key)) for key in parameters),
        *(_cell(record.metrics.get(name, math.nan)) for name in metrics),
        record.status,
        error,
        _cell(record.end_time),
        _cell(round(record.wall_time, 6) if math.isfinite(record.wall_time) else math.nan),
    ]


def _cell(value: Any) -> str:
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (bool, list, dict)) or value is None:
        return format_value(value)
    return str(value)


def read_summary(
    path: Path, parameters: Sequence[str] | None = None, metrics: Sequence[str] | None = None
) -> Summary:
    """Read a ``summary.csv``; cells that read as numbers become floats.

    Which columns are parameters and which metrics comes from the arguments, else from the
    ``sweep.yaml`` next to the file, else every middle column counts as a parameter.
    """
    path = Path(path)
    with open(path, encoding="utf-8", newline="") as handle:
        reader = csv.reader(handle)
        columns = next(reader, [])
        rows = [{n: _value(c, n) for c, n in zip(cells, columns)} for cells in reader]
    if parameters is None or metrics is None:
        meta = _campaign_meta(path.with_name("sweep.yaml"))
        middle = [c for c in columns if c != "run_id" and c not in TAIL]
        parameters = meta.get("parameters", middle) if parameters is None else parameters
        metrics = meta.get("metrics", []) if metrics is None else metrics
    return Summary(columns, rows, list(parameters), list(metrics))


def _campaign_meta(path: Path) -> dict[str, Any]:
    try:
        meta = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError):
        return {}
    return meta if isinstance(meta, dict) else {}


def _value(cell: str, column: str) -> Any:
    if column in ("run_id", "status", "error"):
        return cell
    try:
        return float(cell)
    except ValueError:
        return cell
