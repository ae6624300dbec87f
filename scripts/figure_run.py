"""README figures of a drying run: the Fig. 7-style curve and Fig. 4-style panels.

    drysusp run --out results && python scripts/figure_run.py results

Writes docs/img/run_curve.png and docs/img/run_panels.png from the results directory.
"""

from __future__ import annotations

import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import drysusp as ds  # noqa: E402

PANELS_KPA = (0.0, 10.0, 35.0, 56.0)


def main(directory: str) -> None:
    run = ds.load(directory)
    out = pathlib.Path(__file__).resolve().parent.parent / "docs" / "img"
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
    main(sys.argv[1] if len(sys.argv) > 1 else "results")
