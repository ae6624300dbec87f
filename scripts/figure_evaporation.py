"""The standard specimen dried under pressure control and under evaporation control on one plot.

    python scripts/figure_evaporation.py PRESSURE_RUN_DIR EVAPORATION_RUN_DIR [--out evaporation_curves.png]

The directories are written by `drysusp run --out DIR` and `drysusp run benches/evaporation.toml
--out DIR`.
"""

from __future__ import annotations

import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import drysusp as ds  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("pressure_run")
    parser.add_argument("evaporation_run")
    parser.add_argument("--out", default="evaporation_curves.png")
    args = parser.parse_args()
    fig, ax = plt.subplots(figsize=(5.5, 4.0))
    for path, label, style in (
        (args.pressure_run, "pressure control (1e5 kPa/s)", "-"),
        (args.evaporation_run, "evaporation control (0.5 kg/m²/h x 1e6)", "--"),
    ):
        run = ds.load(path)
        ax.plot(
            run.curve.water_loss,
            run.curve.pressure / 1e3,
            style,
            color="black",
            lw=1.0,
            label=label,
        )
    ax.set_xlabel("water loss [kg/m$^2$]")
    ax.set_ylabel("capillary pressure [kPa]")
    ax.set_xlim(left=0.0)
    ax.set_ylim(bottom=0.0)
    ax.legend(frameon=False)
    fig.savefig(args.out, dpi=150, bbox_inches="tight")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
