"""``drysusp study accuracy`` and ``drysusp study air-entry``: the subcommands' parsers and
handlers (docs/accuracy.md, docs/cracking.md)."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from .air_entry import air_entry
from .entry_plan import StudyError, load_plan
from .plan import KNOBS
from .runner import accuracy


def add_cli(subparsers: Any) -> argparse.ArgumentParser:
    """Registers ``study accuracy [--quick] --out DIR [--seeds ...] [--width M] [--knobs ...]`` on ``subparsers``.

    The parser sets ``func``: call ``args.func(args)``, which runs the study and returns the exit
    status (0 done, 130 stopped by Ctrl-C). ``drysusp.cli.add_study_cli`` is this function.
    """
    study = subparsers.add_parser(
        "study", help="studies over many runs (accuracy versus cost; the air entry value)"
    )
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
    _add_air_entry(kinds)
    return acc


def _add_air_entry(kinds: Any) -> None:
    entry = kinds.add_parser(
        "air-entry",
        help="the air entry value as a material property: widths x seeds x variants, censored "
        "statistics, weakest link, critical pressure",
        description="Runs a plan of material variants x specimen widths x seeds (each group an "
        "ensemble in OUT/<variant>/W<width>mm, resumed where it exists) and writes "
        "air_entry.json, air_entry.md and the figures to --out (see docs/cracking.md).",
    )
    entry.add_argument("--plan", default=None, help="plan file (TOML); default: the standard plan")
    entry.add_argument(
        "--quick", action="store_true", help="the quick plan (the small scene, four seeds)"
    )
    entry.add_argument("--out", required=True, help="study directory")
    entry.add_argument(
        "--analyse-only", action="store_true", help="analyse the finished runs in --out, run none"
    )
    entry.add_argument("--no-progress", action="store_true", help="no line per run on stderr")
    entry.add_argument("--no-figures", action="store_true", help="write no figures")
    entry.add_argument(
        "--threads-per-member", type=int, default=None, help="engine threads of each run"
    )
    where = entry.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=None, help="local Dask worker processes")
    where.add_argument("--scheduler", default=None, help="address of an existing Dask scheduler")
    entry.set_defaults(func=_study_air_entry)


def _study_air_entry(args: argparse.Namespace) -> int:
    try:
        plan = load_plan(args.plan, quick=args.quick) if args.plan else None
    except (StudyError, OSError, ValueError) as exc:
        print(f"drysusp study air-entry: {exc}", file=sys.stderr)
        return 2
    try:
        analysis = air_entry(
            plan,
            args.out,
            quick=args.quick,
            run=not args.analyse_only,
            workers=args.workers,
            scheduler=args.scheduler,
            threads_per_member=args.threads_per_member,
            progress=not args.no_progress,
            figures=not args.no_figures,
        )
    except StudyError as exc:
        print(f"drysusp study air-entry: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(
            f"drysusp study air-entry: stopped; the finished runs are kept in {args.out}, and "
            "the same command resumes the others",
            file=sys.stderr,
        )
        return 130
    runs = sum(g["runs"] for g in analysis["groups"])
    print(
        f"air-entry study: {runs} runs analysed, report in {args.out}/air_entry.md", file=sys.stderr
    )
    return 0


def _study_accuracy(args: argparse.Namespace) -> int:
    knobs = None if args.knobs is None else [k.strip() for k in args.knobs.split(",") if k.strip()]
    unknown = [k for k in knobs or [] if k not in KNOBS]
    if unknown:
        print(
            f"drysusp study accuracy: knobs: unknown {', '.join(unknown)}; known: {', '.join(KNOBS)}",
            file=sys.stderr,
        )
        return 2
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
