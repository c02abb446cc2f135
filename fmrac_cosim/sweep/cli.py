"""``fmrac-cosim sweep`` and ``fmrac-cosim sweep-plot``, registered by :func:`add_sweep_parser`.

Exit codes of ``sweep``: 0 every run completed, 1 some runs diverged or failed (the summary
says which), 130 interrupted (re-run the same command to resume). Config errors raise a
ConfigError, which ``fmrac-cosim`` turns into exit code 2.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

_MAX_LISTED = 10


def add_sweep_parser(subparsers: Any) -> None:
    """Register the ``sweep`` and ``sweep-plot`` subcommands on an argparse subparsers object."""
    p = subparsers.add_parser("sweep", help="run a parameter sweep or Monte Carlo campaign")
    p.add_argument("config", help="a YAML config with a sweep: section")
    p.add_argument("-o", "--output", metavar="OUTDIR", help="default: results/<name>_sweep")
    where = p.add_mutually_exclusive_group()
    where.add_argument(
        "--workers",
        type=_count,
        metavar="N",
        help="local worker processes (default: one per core; 0: run here, one by one)",
    )
    where.add_argument(
        "--scheduler", metavar="ADDRESS", help="an existing dask scheduler, e.g. tcp://host:8786"
    )
    p.add_argument(
        "--set", action="extend", nargs="+", metavar="KEY=VALUE", help="override in every run"
    )
    p.add_argument("--retry-failed", action="store_true", help="re-run runs recorded as failed")
    p.add_argument("--no-plots", action="store_true", help="do not draw the default figures")
    p.set_defaults(func=cmd_sweep)

    p = subparsers.add_parser("sweep-plot", help="plot a metric from sweep summaries")
    p.add_argument("summaries", nargs="+", metavar="OUTDIR", help="sweep folders or summary.csv")
    p.add_argument("--metric", required=True, help="a metric column, or 'status' (heat map)")
    p.add_argument("--x", required=True, help="the parameter on the x axis")
    p.add_argument("--y", help="a second parameter: draw a heat map")
    p.add_argument("--label", action="append", help="legend label per summary, in order")
    p.add_argument("-o", "--output", help="PNG path (default: FIRST_OUTDIR/plots/...)")
    p.set_defaults(func=cmd_sweep_plot)


def _count(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = -1
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected an integer >= 0, got {text!r}")
    return value


def cmd_sweep(args: argparse.Namespace) -> int:
    """Run the campaign; print one summary line, and the runs that did not complete."""
    from .campaign import run_sweep

    report = run_sweep(
        args.config,
        args.output,
        workers=args.workers,
        scheduler=args.scheduler,
        sets=args.set or (),
        retry_failed=args.retry_failed,
        plots=not args.no_plots,
    )
    counts = ", ".join(f"{n} {status}" for status, n in sorted(report.counts.items()))
    total = len(report.records)
    print(
        f"sweep {report.campaign.name}: {total} runs ({len(report.ran)} run, "
        f"{len(report.skipped)} already done): {counts} -> {report.summary}"
    )
    if report.plots:
        print(f"plots: {', '.join(str(path) for path in report.plots)}")
    if report.interrupted:
        done = total - report.counts.get("pending", 0)
        print(
            f"error: interrupted with {done} of {total} runs done; re-run the same command "
            "to resume",
            file=sys.stderr,
        )
        return 130
    bad = report.not_completed
    if not bad:
        return 0
    print(
        f"error: {len(bad)} of {total} runs did not complete ({_counts(bad)}); "
        f"see {report.summary}",
        file=sys.stderr,
    )
    for record in bad[:_MAX_LISTED]:
        print(f"  {record.run_id}: {record.status}: {record.error}", file=sys.stderr)
    if len(bad) > _MAX_LISTED:
        print(f"  ... and {len(bad) - _MAX_LISTED} more", file=sys.stderr)
    return 1


def _counts(records: list[Any]) -> str:
    statuses = sorted({r.status for r in records})
    return ", ".join(f"{sum(r.status == s for r in records)} {s}" for s in statuses)


def cmd_sweep_plot(args: argparse.Namespace) -> int:
    """Draw a line plot (``--x``) or a heat map (``--x`` and ``--y``) from summaries."""
    from .plots import plot_heatmap, plot_metric
    from .summary import read_summary

    paths = [Path(p) / "summary.csv" if Path(p).is_dir() else Path(p) for p in args.summaries]
    labels = args.label or ([p.parent.name for p in paths] if len(paths) > 1 else [""])
    if len(labels) != len(paths):
        print(f"error: --label: expected {len(paths)} labels, got {len(labels)}", file=sys.stderr)
        return 2
    try:
        summaries = {label: read_summary(path) for label, path in zip(labels, paths)}
        name = (
            f"{args.metric}_{args.x}_{args.y}.png" if args.y else f"{args.metric}_vs_{args.x}.png"
        )
        target = Path(args.output) if args.output else paths[0].parent / "plots" / name
        if args.y:
            if len(paths) != 1:
                raise ValueError("a heat map takes one summary")
            print(plot_heatmap(summaries[labels[0]], args.metric, args.x, args.y, target))
        else:
            print(plot_metric(summaries, args.metric, args.x, target))
    except (OSError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


def main(argv: list[str] | None = None) -> int:
    """``python -m fmrac_cosim.sweep ...``: the two subcommands without the main CLI."""
    from ..errors import FmracError

    parser = argparse.ArgumentParser(prog="python -m fmrac_cosim.sweep")
    add_sweep_parser(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except FmracError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return exc.exit_code
