"""The metrics table of the paper's experiments and a verdict on each of the paper's claims."""

from __future__ import annotations

import csv
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..analysis.metrics import reduce

WINDOWS: dict[str, dict[str, tuple[float, float]]] = {
    "tracking": {"transient 0-5 s": (0.0, 5.0), "steady 5-20 s": (5.0, 20.0)},
    "payload": {
        "before 40-50 s": (40.0, 50.0),
        "after 50-60 s": (50.0, 60.0),
        "late 60-100 s": (60.0, 100.0),
    },
    "step": {"transient 0-20 s": (0.0, 20.0), "steady 20-40 s": (20.0, 40.0)},
}
ERRORS = {
    "e_q1": ("reference.qm1", "robot.q1"),
    "e_q2": ("reference.qm2", "robot.q2"),
    "e_dq1": ("reference.dqm1", "robot.dq1"),
    "e_dq2": ("reference.dqm2", "robot.dq2"),
}


@dataclass(frozen=True)
class MetricRow:
    setting: str
    experiment: str
    controller: str
    window: str
    signal: str
    rms: float
    max_abs: float


def window_rows(setting: str, experiment: str, controller: str, res: Any) -> list[MetricRow]:
    """RMS and max |error| per link over the experiment's windows, and peak torques."""
    t = np.asarray(res["time"])
    rows = []
    for window, (t0, t1) in WINDOWS[experiment].items():
        mask = (t >= t0) & (t <= t1)
        for name, (ref, plant) in ERRORS.items():
            err = np.asarray(res[ref])[mask] - np.asarray(res[plant])[mask]
            rms, peak = _rms_max(err)
            rows.append(MetricRow(setting, experiment, controller, window, name, rms, peak))
    for i in (1, 2):
        rms, peak = _rms_max(np.asarray(res[f"ctrl.tau{i}"]))
        rows.append(MetricRow(setting, experiment, controller, "whole run", f"tau{i}", rms, peak))
    return rows


def _rms_max(values: np.ndarray) -> tuple[float, float]:
    return reduce(values, "rms"), reduce(values, "max_abs")


def lookup(rows: list[MetricRow], **match: str) -> MetricRow | None:
    for row in rows:
        if all(getattr(row, k) == v for k, v in match.items()):
            return row
    return None


@dataclass(frozen=True)
class Verdict:
    claim: str
    holds: bool | None  # None: could not be judged (a run failed)
    evidence: str


def verdicts(rows: list[MetricRow], setting: str, status: Mapping[str, str]) -> list[Verdict]:
    """Judge the paper's claims from one setting's metrics."""
    judge = _Judge(rows, setting, status)
    return [judge.tracking(), judge.efforts(), judge.payload(), judge.step()]


class _Judge:
    """Reads one setting's metrics; each method judges one claim of the paper."""

    def __init__(self, rows: list[MetricRow], setting: str, status: Mapping[str, str]) -> None:
        self.rows, self.setting, self.status = rows, setting, status

    def get(self, exp: str, ctrl: str, window: str, signal: str, field: str = "rms") -> float:
        row = lookup(
            self.rows,
            setting=self.setting,
            experiment=exp,
            controller=ctrl,
            window=window,
            signal=signal,
        )
        return float("nan") if row is None else getattr(row, field)

    def failed(self, *runs: str) -> str | None:
        bad = [
            f"{r}: {self.status.get(r, 'missing')}"
            for r in runs
            if self.status.get(r) != "completed"
        ]
        return "; ".join(bad) if bad else None

    def links(self, exp: str, ctrl: str, window: str, field: str = "rms") -> list[float]:
        return [self.get(exp, ctrl, window, f"e_q{i}", field) for i in (1, 2)]

    def tracking(self) -> Verdict:
        claim = (
            "FMRAC tracks with no prior knowledge about as well as the RAC "
            "(steady 5-20 s RMS position error within 2x the RAC's, both links)"
        )
        if why := self.failed("tracking_fmrac", "tracking_rac"):
            return Verdict(claim, None, why)
        f, r = (self.links("tracking", c, "steady 5-20 s") for c in ("fmrac", "rac"))
        holds = all(f[i] <= 2 * r[i] for i in (0, 1))
        return Verdict(claim, holds, f"RMS e_q1, e_q2: FMRAC {_pair(f)}; RAC {_pair(r)} rad")

    def efforts(self) -> Verdict:
        claim = "Both controllers develop practically similar torques (peaks within a factor of 2)"
        if why := self.failed("tracking_fmrac", "tracking_rac"):
            return Verdict(claim, None, why)
        ratio = [
            self.get("tracking", "fmrac", "whole run", f"tau{i}", "max_abs")
            / self.get("tracking", "rac", "whole run", f"tau{i}", "max_abs")
            for i in (1, 2)
        ]
        holds = all(0.5 <= q <= 2.0 for q in ratio)
        return Verdict(
            claim, holds, f"peak torque FMRAC/RAC: link 1 {ratio[0]:.2f}, link 2 {ratio[1]:.2f}"
        )

    def payload(self) -> Verdict:
        claim = (
            "After the 3 kg payload at 50 s the FMRAC's errors grow much less than the "
            "RAC's, whose link 2 suffers most (max abs e_q over 50-60 s against 40-50 s)"
        )
        if why := self.failed("payload_fmrac", "payload_rac"):
            return Verdict(claim, None, why)
        after = {c: self.links("payload", c, "after 50-60 s", "max_abs") for c in ("fmrac", "rac")}
        before = {
            c: self.links("payload", c, "before 40-50 s", "max_abs") for c in ("fmrac", "rac")
        }
        grow = {c: [a / b for a, b in zip(after[c], before[c])] for c in after}
        holds = (
            all(grow["fmrac"][i] < grow["rac"][i] for i in (0, 1))
            and after["rac"][1] > after["fmrac"][1]
            and after["rac"][1] > after["rac"][0]
        )
        return Verdict(
            claim,
            holds,
            f"max abs e_q1, e_q2 after: FMRAC {_pair(after['fmrac'])} "
            f"(x{_pair(grow['fmrac'], '.1f')}), RAC {_pair(after['rac'])} "
            f"(x{_pair(grow['rac'], '.1f')}) rad",
        )

    def step(self) -> Verdict:
        claim = "FMRAC has the better steady-state step error (RMS e_q over 20-40 s, both links)"
        if why := self.failed("step_fmrac", "step_rac"):
            return Verdict(claim, None, why)
        f, r = (self.links("step", c, "steady 20-40 s") for c in ("fmrac", "rac"))
        holds = all(f[i] < r[i] for i in (0, 1))
        return Verdict(claim, holds, f"RMS e_q1, e_q2: FMRAC {_pair(f)}; RAC {_pair(r)} rad")


def _pair(values: list[float], fmt: str = ".3g") -> str:
    return ", ".join(format(v, fmt) for v in values)


def write_tables(
    rows: list[MetricRow],
    judged: Mapping[str, list[Verdict]],
    runs: Mapping[str, Mapping[str, Any]],
    outdir: Path,
) -> tuple[Path, Path]:
    """``metrics.csv`` (every row) and ``metrics.md`` (runs, verdicts, the main errors)."""
    csv_path, md_path = outdir / "metrics.csv", outdir / "metrics.md"
    with open(csv_path, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(
            ["setting", "experiment", "controller", "window", "signal", "rms", "max_abs"]
        )
        for r in rows:
            writer.writerow(
                [
                    r.setting,
                    r.experiment,
                    r.controller,
                    r.window,
                    r.signal,
                    repr(r.rms),
                    repr(r.max_abs),
                ]
            )
    md_path.write_text(_markdown(rows, judged, runs), encoding="utf-8")
    return csv_path, md_path


def _markdown(
    rows: list[MetricRow],
    judged: Mapping[str, list[Verdict]],
    runs: Mapping[str, Mapping[str, Any]],
) -> str:
    out = ["# Reproduction of Golea et al., Section V", ""]
    for setting, verdict_list in judged.items():
        out += [
            f"## Setting `{setting}`",
            "",
            "| run | status | control period | wall time |",
            "|---|---|---|---|",
        ]
        for name, info in runs[setting].items():
            out.append(f"| {name} | {info.status} | {info.step_size:g} s | {info.wall:.1f} s |")
        out += ["", "| claim | holds | evidence |", "|---|---|---|"]
        for v in verdict_list:
            mark = {True: "yes", False: "**no**", None: "not judged"}[v.holds]
            out.append(f"| {v.claim} | {mark} | {v.evidence} |")
        out += [
            "",
            "| experiment | controller | window | RMS e_q1 | max e_q1 | RMS e_q2 | max e_q2 |"
            " RMS e_dq1 | RMS e_dq2 |",
            "|---|---|---|---|---|---|---|---|---|",
        ]
        out += _error_lines([r for r in rows if r.setting == setting])
        out.append("")
    return "\n".join(out) + "\n"


def _error_lines(rows: list[MetricRow]) -> list[str]:
    keys = sorted(
        {(r.experiment, r.controller, r.window) for r in rows if r.signal == "e_q1"},
        key=lambda k: (k[0], k[1], list(WINDOWS[k[0]]).index(k[2])),
    )
    lines = []
    for exp, ctrl, window in keys:
        get = {
            r.signal: r
            for r in rows
            if (r.experiment, r.controller, r.window) == (exp, ctrl, window)
        }
        lines.append(
            f"| {exp} | {ctrl} | {window} | {get['e_q1'].rms:.3g} | {get['e_q1'].max_abs:.3g} | "
            f"{get['e_q2'].rms:.3g} | {get['e_q2'].max_abs:.3g} | {get['e_dq1'].rms:.3g} | "
            f"{get['e_dq2'].rms:.3g} |"
        )
    return lines
