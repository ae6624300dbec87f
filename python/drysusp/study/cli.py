"""``drysusp study accuracy``: the subcommand's parser and its handler (docs/accuracy.md)."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from .plan import KNOBS
from .runner import accuracy


def add_cli(subparsers: Any) -> argparse.ArgumentParser:
    """Registers ``study accuracy [--quick] --out DIR [--seeds ...] [--width M] [--knobs ...]`` on ``subparsers``.

    The parser sets ``func``: call ``args.func(args)``, which runs the study and returns the exit
    status (0 done, 130 stopped by Ctrl-C). ``drysusp.cli.add_study_cli`` is this function.
    """
    study = subparsers.add_parser("study", help="numerical studies (accuracy versus cost)")
    kinds = study.add_subparsers(dest="study", metavar="STUDY", required=True)
    acc = kinds.add_parser(
        "accuracy",
        help="vary one numerical knob at a time against a reference; table + Pareto plot",
        description="Runs the accuracy-versus-cost study and writes accuracy.csv, accuracy.md, "
        "accuracy.json and accuracy.png to --out (see docs/accuracy.md).",
    )
    acc.add_argument(
        "--quick",
        action="store_true",
        help="the small quick scene (minutes) instead of the 2 mm standard scene",
    )
    acc.add_argument("--out", required=True, help="output directory")
    acc.add_argument(
        "--seeds", type=int, nargs="+", default=None, help="specimen seeds (default 1 2 3)"
    )
    acc.add_argument(
        "--width",
        type=float,
        default=None,
        help="specimen width in m (default: the scene's; 2e-3 standard)",
    )
    acc.add_argument("--knobs", default=None, help=f"comma-separated subset of: {','.join(KNOBS)}")
    acc.add_argument("--no-progress", action="store_true", help="no line per run on stderr")
    where = acc.add_mutually_exclusive_group()
    where.add_argument(
        "--workers",
        type=int,
        default=None,
        help="run the cases on a local Dask cluster of N worker processes",
    )
    where.add_argument(
        "--scheduler",
        default=None,
        help="run the cases on the Dask cluster at this address (tcp://host:8786)",
    )
    acc.set_defaults(func=_study_accuracy)
    return acc


def _study_accuracy(args: argparse.Namespace) -> int:
    knobs = None if args.knobs is None else [k.strip() for k in args.knobs.split(",") if k.strip()]
    table = accuracy(
        quick=args.quick,
        out=args.out,
        seeds=args.seeds,
        knobs=knobs,
        progress=not args.no_progress,
        width=args.width,
        workers=args.workers,
        scheduler=args.scheduler,
    )
    print(f"{len(table)} runs written to {args.out}", file=sys.stderr)
    return 130 if table.metadata.get("status") == "interrupted" else 0
