"""README figures of a drying run: the Fig. 7-style curve and Fig. 4-style panels.

    drysusp run --out results && python scripts/figure_run.py results [--out DIR]

Writes run_curve.png and run_panels.png from the results directory into DIR (default: the working
directory; the README's figures: --out docs/img).
"""

from __future__ import annotations

import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import drysusp as ds  # noqa: E402

PANELS_KPA = (0.0, 10.0, 35.0, 56.0)


def main(directory: str, out: pathlib.Path) -> None:
    run = ds.load(directory)
    out.mkdir(parents=True, exist_ok=True)
    ax = run.plot.curve()
    ax.set_title(
        f"{ds.__version__}: {run.metadata['specimen']['particles']} particles, seed "
        f"{run.metadata['specimen']['seed']}",
        fontsize="small",
    )
    ax.figure.savefig(out / "run_curve.png", dpi=110, bbox_inches="tight")
    plt.close(ax.figure)
    end = run.events.end["pressure"] if run.events.end else float(run.snapshots.pressures.max())
    pressures = [p * 1e3 for p in PANELS_KPA if p * 1e3 <= end] + [end]
    fig = run.plot.panels(pressures)
    fig.savefig(out / "run_panels.png", dpi=80, bbox_inches="tight")
    plt.close(fig)
    print(f"wrote {out / 'run_curve.png'} and {out / 'run_panels.png'}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("directory", nargs="?", default="results")
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("."))
    args = parser.parse_args()
    main(args.directory, args.out)
