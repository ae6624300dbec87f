"""`drysusp ensemble` and `drysusp show` of an ensemble directory."""

from __future__ import annotations

import argparse
import math
import sys
from typing import Any

from .directory import load
from .runner import ensemble

# --- command line -------------------------------------------------------------------------------


def add_cli(subparsers: Any) -> argparse.ArgumentParser:
    """Registers ``ensemble [SCENE] --seeds ... [--grid key=v1,v2 ...] --out DIR ...`` on ``subparsers``."""
    cmd = subparsers.add_parser(
        "ensemble",
        help="run a scene over many seeds and a grid of scene-file values on Dask",
        description="Runs every member (the scene with one seed at one grid point) on a Dask cluster "
        "(default: a local one sized to this machine) and writes DIR/members/<id>/, summary.csv, "
        "summary.json, statistics.csv, curves.png and events.png (see docs/ensembles.md).",
    )
    cmd.add_argument(
        "scene", nargs="?", help="scene file (TOML); default: the embedded Fig. 4 scene"
    )
    cmd.add_argument(
        "--seeds",
        default=None,
        help="specimen seeds: 1-8, 1,3,5 or 1-4,10 (with --resume: default the stored ones)",
    )
    cmd.add_argument(
        "--grid",
        action="append",
        default=None,
        metavar="KEY=V1,V2",
        help="a scene-file key and its values, e.g. material.mapping=scale,shift (repeatable: every combination runs)",
    )
    cmd.add_argument("--out", required=True, metavar="DIR", help="ensemble directory")
    where = cmd.add_mutually_exclusive_group()
    where.add_argument(
        "--workers",
        type=int,
        default=None,
        metavar="N",
        help="worker processes of the local cluster (default: one per core, at most one per member)",
    )
    where.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="address of an existing Dask scheduler, e.g. tcp://host:8786",
    )
    cmd.add_argument(
        "--threads-per-member",
        type=int,
        default=None,
        metavar="N",
        help="engine threads of each member (default: cores // workers locally, 1 on a scheduler)",
    )
    cmd.add_argument(
        "--resume",
        action="store_true",
        help="continue the ensemble in --out: finished members are kept",
    )
    cmd.add_argument("--quick", action="store_true", help="the small quick version of the scene")
    cmd.add_argument("--no-progress", action="store_true", help="no line per member on stderr")
    cmd.add_argument(
        "--no-plots", action="store_true", help="do not write curves.png and events.png"
    )
    cmd.set_defaults(func=_ensemble_cli)
    return cmd


def _ensemble_cli(args: argparse.Namespace) -> int:
    try:
        result = ensemble(
            args.scene,
            seeds=args.seeds,
            grid=args.grid,
            out=args.out,
            workers=args.workers,
            scheduler=args.scheduler,
            threads_per_member=args.threads_per_member,
            resume=args.resume,
            quick=args.quick,
            progress=not args.no_progress,
            plots=not args.no_plots,
        )
    except (ValueError, TypeError, OSError) as exc:
        print(f"drysusp ensemble: {exc}", file=sys.stderr)
        return 2
    print(result.table())
    print(
        f"ensemble in {result.directory} ({result.summary.get('wall_time_s', math.nan):.1f} s wall time)"
    )
    return 130 if result.status == "interrupted" else 0


def show_cli(directory: str, out: str | None) -> int:
    """``drysusp show DIR`` for an ensemble directory: prints the statistics, redraws the figures."""
    try:
        result = load(directory)
    except (ValueError, OSError) as exc:
        print(f"drysusp show: {exc}", file=sys.stderr)
        return 2
    print(result.table())
    if any(r["status"] == "finished" for r in result.rows):
        for path in result.write_figures(out):
            print(f"wrote {path}")
    return 0
