"""The ``drysusp`` command line: ``run`` a drying scene, ``show`` its figures, ``study`` accuracy
against cost; ``ensemble`` and ``reproduce`` register their own subcommands."""

from __future__ import annotations

import argparse
import pathlib
import sys
from typing import Any

import numpy as np

from . import __version__
from .observables import LOSS_PRESSURE
from .options import stored_option
from .study import add_cli as add_study_cli


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="drysusp",
        description="Discrete-element simulation of drying suspensions (plastic cement paste, fly ash).",
    )
    parser.add_argument("--version", action="version", version=f"drysusp {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND")

    run = commands.add_parser(
        "run",
        help="run a drying scene (default: the paper's Fig. 4 case) and write its results",
        description="Relax the specimen, raise the capillary pressure until air reaches the mold "
        "bottom (or p_max), and write curve.csv, snapshots, events, metadata and VTK files to --out.",
    )
    run.add_argument(
        "scene", nargs="?", help="scene file (TOML); default: the embedded Fig. 4 scene"
    )
    run.add_argument("--out", default="results", help="results directory (default: results)")
    run.add_argument(
        "--quick", action="store_true", help="a small version of the scene that runs in seconds"
    )
    run.add_argument("--no-progress", action="store_true", help="no progress line on stderr")
    run.add_argument("--no-plots", action="store_true", help="do not write the figures at the end")
    run.add_argument(
        "--resume",
        metavar="DIR",
        default=None,
        help="continue the stopped run in DIR from its restart file (scene and settings from DIR)",
    )
    run.add_argument(
        "--checkpoint-every-s",
        type=float,
        default=None,
        metavar="S",
        help="wall seconds between restart files (default: the scene's [output], 10 s; 0 = off)",
    )
    run.add_argument(
        "--checkpoint-every-steps",
        type=int,
        default=None,
        metavar="N",
        help="steps between restart files (default: the scene's [output], off; 0 = off)",
    )
    run.add_argument(
        "--movie-every-pa",
        type=float,
        default=None,
        metavar="PA",
        help="record a movie frame every PA Pa of pressure rise (default: the scene's [output], off)",
    )

    show = commands.add_parser("show", help="write the figures of a results directory")
    show.add_argument(
        "directory", help="results directory written by 'drysusp run' (or an ensemble directory)"
    )
    show.add_argument(
        "--out", default=None, help="where to write the PNGs (default: the results directory)"
    )
    show.add_argument(
        "--movie",
        action="store_true",
        help="write movie.gif (movie.mp4 with --format mp4) from the run's movie frames",
    )
    show.add_argument(
        "--format",
        choices=("gif", "mp4"),
        default="gif",
        help="movie format (mp4 needs ffmpeg)",
    )
    show.add_argument("--fps", type=int, default=10, help="movie frames per second (default 10)")

    add_study_cli(commands)
    from . import ensemble, reproduce

    ensemble.add_cli(commands)
    reproduce.add_cli(commands).set_defaults(func=reproduce.cli)
    return parser


#: How a drying run can end, in the words of the summary's first line.
END_REASONS = {
    "air_reached_bottom": "air reached the mold bottom",
    "p_max": "reached p_max",
    "time_max": "reached time_max (real time)",
}


def ending(run: Any) -> str:
    """The summary's first line: how the run ended (end event, interruption or error)."""
    status = run.metadata.get("status")
    c, end = run.curve, run.events.end
    reached = (
        f" at {c.pressure[-1] / 1e3:.2f} kPa after {int(c.steps[-1])} drying steps"
        if len(c)
        else ""
    )
    if status == "interrupted":
        return (
            f"ended: interrupted{reached}; the results so far are saved (drysusp run --resume DIR)"
        )
    if status == "failed":
        return f"ended: error{reached}; the results up to it are saved"
    if end:
        reason = END_REASONS.get(end["reason"], end["reason"])
        return f"ended: {reason} at {end['pressure'] / 1e3:.2f} kPa after {end['step']} steps"
    return f"ended: {status}{reached}"


def summary(run: Any) -> str:
    """The event summary printed at the end of a run (pressures in kPa): how it ended first, a
    relaxation that did not converge next."""
    from .scene import unrelaxed_message

    lines = [ending(run)]
    relax = run.metadata.get("relaxation") or {}
    if relax.get("outcome") not in (None, "converged"):
        lines.append("WARNING " + unrelaxed_message(relax))
    c = run.curve
    if len(c):
        lines.append(
            f"curve: {len(c)} rows, up to {c.pressure[-1] / 1e3:.2f} kPa, water loss {c.water_loss[-1]:.4f} kg/m^2"
        )
        if c.pressure[0] <= LOSS_PRESSURE <= c.pressure.max():
            lines.append(
                f"water loss at {LOSS_PRESSURE / 1e3:g} kPa: {c.water_loss_at(LOSS_PRESSURE):.4f} kg/m^2"
            )
    ev = run.events
    for name, label in (("air_entry", "air entry"), ("crack", "crack initiation")):
        e = getattr(ev, name)
        if e:
            lines.append(
                f"{label}: {e['pressure'] / 1e3:.2f} kPa between solids {tuple(e['throat'])} at "
                f"x = {e['position'][0] * 1e3:.3f} mm, y = {e['position'][1] * 1e3:.3f} mm"
            )
        else:
            lines.append(f"{label}: none")
    for name, label in (("first_gap", "first gap"), ("first_deep_gap", "first deep gap")):
        e = getattr(ev, name)
        lines.append(
            f"{label}: {e['pressure'] / 1e3:.2f} kPa at x = {e['x'] * 1e3:.3f} mm, opening {e['opening'] * 1e6:.2f} um"
            if e
            else f"{label}: none"
        )
    faces = [side for side, f in ev.face_separations.items() if f]
    lines.append(
        f"sites (docs/drying.md): {len(ev.sites)} air-entry, {len(ev.gap_sites)} gap, "
        f"{len(ev.deep_gap_sites)} deep-gap; separated from a side face: {', '.join(faces) or 'none'}"
    )
    if len(c) and np.isfinite(c.crack_opening[-1]):
        lines.append(
            f"crack opening: largest {np.nanmax(c.crack_opening) * 1e6:.2f} um; at the end {c.crack_opening[-1] * 1e6:.2f} um, "
            f"K0 of the top band {c.stress_ratio[-1]:.3f}, widest throat {c.widest_throat[-1] * 1e6:.2f} um "
            f"(air enters where it reaches 2r = 4 gamma / p)"
        )
    lines.append(
        f"particles that left the mold: {len(ev.left_mold)}; largest speed {ev.max_speed:.3g} m/s; "
        f"refills: {len(ev.refills)}"
    )
    if ev.rewets:
        lines.append(f"rewettings: {len(ev.rewets)} (controlled curing)")
    lines.append(
        f"status: {run.metadata.get('status')}, wall time {run.metadata.get('wall_time_s', float('nan')):.1f} s"
    )
    return "\n".join(lines)


def write_figures(run: Any, directory: pathlib.Path) -> list[pathlib.Path]:
    """The Fig. 7-style curve, the Fig. 4-style panels and, for a run under evaporation control,
    the Fig. 3-style pressure against real time, as PNGs."""
    import matplotlib.pyplot as plt

    directory.mkdir(parents=True, exist_ok=True)
    written = []
    if len(run.curve):
        ax = run.plot.curve()
        path = directory / "curve.png"
        ax.figure.savefig(path, dpi=150, bbox_inches="tight")
        plt.close(ax.figure)
        written.append(path)
    if (
        len(run.curve)
        and stored_option(run.metadata.get("scene", {}), "drying", "control") == "evaporation"
    ):
        span = float(run.curve.real_time[-1])
        ax = run.plot.pressure_time(unit="h" if span > 7200 else "min" if span > 120 else "s")
        path = directory / "pressure_time.png"
        ax.figure.savefig(path, dpi=150, bbox_inches="tight")
        plt.close(ax.figure)
        written.append(path)
    if len(run.snapshots):
        fig = run.plot.panels()
        path = directory / "arrangement.png"
        fig.savefig(path, dpi=110, bbox_inches="tight")
        plt.close(fig)
        written.append(path)
        fig = run.plot.cracks()
        path = directory / "cracks.png"
        fig.savefig(path, dpi=110, bbox_inches="tight")
        plt.close(fig)
        written.append(path)
    return written


def _output_overrides(args: argparse.Namespace, config: dict[str, Any]) -> None:
    output = config.setdefault("output", {})
    for flag, key in (
        ("checkpoint_every_s", "checkpoint_every_s"),
        ("checkpoint_every_steps", "checkpoint_every_steps"),
        ("movie_every_pa", "movie_every_Pa"),
    ):
        value = getattr(args, flag)
        if value is not None:
            output[key] = value


def _run(args: argparse.Namespace) -> int:
    from . import scenefile
    from .scene import Scene, resume_config

    try:
        if args.resume is not None:
            if args.scene or args.quick:
                raise ValueError(
                    "--resume: takes the scene from the results directory; give no scene or --quick"
                )
            config = resume_config(args.resume)
            args.out = args.resume
        else:
            config = scenefile.load(args.scene) if args.scene else scenefile.default()
            if args.quick:
                scenefile.make_quick(config)
        _output_overrides(args, config)
        config = scenefile.validate(config)
        from . import io

        out = io.check_writable_directory(args.out)
        scene = Scene.from_config(config)
    except (ValueError, TypeError, OSError) as exc:
        print(f"drysusp run: {exc}", file=sys.stderr)
        return 2
    try:
        run = scene.run(progress=not args.no_progress, out=str(out), resume=args.resume is not None)
    except (FileNotFoundError, ValueError) as exc:
        if args.resume is None:
            raise
        print(f"drysusp run: {exc}", file=sys.stderr)
        return 2
    print(summary(run))
    if not args.no_plots and run.metadata.get("status") == "finished":
        for path in write_figures(run, out):
            print(f"wrote {path}")
    print(f"results in {out}")
    return 130 if run.metadata.get("status") == "interrupted" else 0


def _show(args: argparse.Namespace) -> int:
    from . import ensemble
    from .results import load

    if ensemble.is_ensemble_directory(args.directory):
        return ensemble.show_cli(args.directory, args.out)

    try:
        run = load(args.directory)
        if args.movie:
            from . import movie

            path = movie.write(args.directory, args.out, fmt=args.format, fps=args.fps)
            print(f"wrote {path}")
            return 0
    except (ValueError, OSError, RuntimeError) as exc:
        print(f"drysusp show: {exc}", file=sys.stderr)
        return 2
    print(summary(run))
    for path in write_figures(run, pathlib.Path(args.out or args.directory)):
        print(f"wrote {path}")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    # The command line writes its figures to files and opens no window: the one place the package
    # picks the matplotlib backend (library code draws on whatever backend its caller has).
    import matplotlib

    matplotlib.use("Agg")
    if args.command == "run":
        return _run(args)
    if args.command == "show":
        return _show(args)
    func = getattr(args, "func", None)
    if func is not None:
        return int(func(args) or 0)
    parser.print_help()
    return 0


if __name__ == "__main__":
    sys.exit(main())
