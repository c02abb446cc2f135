"""Figures corresponding to the paper's Figs 2-5, drawn with matplotlib from result arrays.

Each function takes results as ``{name: RunResult-like}`` (anything indexable by column name,
with ``time``) and writes one PNG.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..analysis.plots import save_figure  # noqa: E402

Result = Any  # indexable by column name, "time" included
_LINKS = (1, 2)
_STYLES = ("-", "--", ":", "-.")  # one per compared run


def response(res: Result, title: str, path: Path) -> Path:
    """Positions and velocities against the reference, and the torques (Figs 2 and 3)."""
    t = res["time"]
    fig, axes = plt.subplots(3, 2, sharex=True, figsize=(10, 7.5))
    for col, i in enumerate(_LINKS):
        for row, (plant, ref, label) in enumerate(
            [
                (f"robot.q{i}", f"reference.qm{i}", f"q{i} [rad]"),
                (f"robot.dq{i}", f"reference.dqm{i}", f"dq{i} [rad/s]"),
            ]
        ):
            ax = axes[row, col]
            ax.plot(t, res[plant], "-", lw=1.0, label="plant")
            ax.plot(t, res[ref], ":", lw=1.4, label="reference")
            ax.set_ylabel(label)
        axes[2, col].plot(t, res[f"ctrl.tau{i}"], lw=0.8)
        axes[2, col].set_ylabel(f"tau{i} [N m]")
        axes[2, col].set_xlabel("time [s]")
    axes[0, 0].legend(loc="upper right", fontsize=8)
    for ax in axes.flat:
        ax.grid(alpha=0.3)
    fig.suptitle(title)
    return save_figure(fig, path)


def errors_compared(
    runs: Mapping[str, Result],
    title: str,
    path: Path,
    window: tuple[float, float] | None = None,
    velocities: bool = True,
) -> Path:
    """Tracking errors of several runs on one set of axes per signal (Figs 4 and 5)."""
    signals = [("q", "position error {} [rad]")]
    if velocities:
        signals.append(("dq", "velocity error {} [rad/s]"))
    fig, axes = plt.subplots(
        len(signals), 2, sharex=True, figsize=(10, 3.2 * len(signals)), squeeze=False
    )
    for (label, res), style in zip(runs.items(), _STYLES):
        t = res["time"]
        mask = (
            np.ones_like(t, dtype=bool) if window is None else (t >= window[0]) & (t <= window[1])
        )
        for row, (kind, ylabel) in enumerate(signals):
            for col, i in enumerate(_LINKS):
                err = res[f"reference.{kind}m{i}"] - res[f"robot.{kind}{i}"]
                ax = axes[row, col]
                ax.plot(t[mask], err[mask], style, lw=1.0, label=label)
                ax.set_ylabel(ylabel.format(i))
                ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle(title)
    return save_figure(fig, path)


def step_errors(
    runs: Mapping[str, Result], path: Path, zoom: tuple[float, float] = (20, 40)
) -> Path:
    """Step-response position errors, whole run on top, the steady-state zoom below (Fig. 5)."""
    fig, axes = plt.subplots(2, 2, figsize=(10, 6.5))
    for (label, res), style in zip(runs.items(), _STYLES):
        t = res["time"]
        zoomed = (t >= zoom[0]) & (t <= zoom[1])
        for col, i in enumerate(_LINKS):
            err = res[f"reference.qm{i}"] - res[f"robot.q{i}"]
            axes[0, col].plot(t, err, style, lw=1.0, label=label)
            axes[1, col].plot(t[zoomed], err[zoomed], style, lw=1.0, label=label)
            axes[0, col].set_title(f"link {i}")
            axes[1, col].set_xlabel("time [s]")
    axes[0, 0].set_ylabel("position error [rad]")
    axes[1, 0].set_ylabel(f"zoom {zoom[0]:g}-{zoom[1]:g} s [rad]")
    axes[0, 0].legend(fontsize=8)
    for ax in axes.flat:
        ax.grid(alpha=0.3)
    fig.suptitle("Step response position errors (cf. paper Fig. 5)")
    return save_figure(fig, path)
