"""`drysusp reproduce TARGET --out DIR [--seeds N] [--quick] [--vary KEY=VALUE]`."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from .. import scenefile
from .common import ReproduceError
from .report import table
from .runner import run
from .targets import TARGETS


def add_cli(subparsers: Any) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "reproduce",
        help="run a figure or table of the paper and set it beside the published values",
        description=(
            "Runs the paper's settings for TARGET through the ensemble runner and writes "
            "DIR/<target>/{data.csv,figure.png,verdict.json} and DIR/report.md "
            "(docs/reproduction.md)."
        ),
    )
    p.add_argument("target", choices=[*TARGETS, "all"])
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument(
        "--seeds",
        type=int,
        default=None,
        help="members per case (default: the paper's count; 1-2 with --quick)",
    )
    p.add_argument(
        "--quick",
        action="store_true",
        help="small specimens: checks the machinery, not the physics",
    )
    g = p.add_mutually_exclusive_group()
    g.add_argument("--workers", type=int, default=None, help="local worker processes")
    g.add_argument("--scheduler", default=None, help="address of an existing Dask scheduler")
    p.add_argument(
        "--vary",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="a scene-file value every case takes instead of the paper's, e.g. "
        "material.friction=0.3 or front.capillary_forces=full (repeatable)",
    )
    p.add_argument("--no-progress", action="store_true")
    return p


def cli(args: argparse.Namespace) -> int:
    try:
        verdicts = run(
            args.target,
            args.out,
            seeds=args.seeds,
            quick=args.quick,
            workers=args.workers,
            scheduler=args.scheduler,
            progress=not args.no_progress,
            vary=args.vary,
        )
    except (ReproduceError, scenefile.SceneError) as exc:
        print(f"drysusp reproduce: {exc}", file=sys.stderr)
        return 2
    for name, v in verdicts.items():
        print(f"## {name}: {v['caption']}\n\n{table(v)}\n")
    return 0
