"""The standard case dried by both schemes on one plot (docs/img/implicit_standard.png).

drysusp run --out EXPLICIT
drysusp run benches/implicit_standard.toml --out IMPLICIT --no-plots
python scripts/figure_implicit_standard.py EXPLICIT IMPLICIT docs/img/implicit_standard.png
"""

from __future__ import annotations

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import drysusp as ds  # noqa: E402


def main(explicit: str, implicit: str, out: str) -> None:
    fig, ax = plt.subplots(figsize=(5, 4))
    for path, label, style in (
        (explicit, "explicit, alpha 1e5 1/s", dict(color="black")),
        (implicit, "implicit, FIRE fallback", dict(color="tab:red", ls="--")),
    ):
        c = ds.load(path).curve
        ax.plot(c.water_loss, c.pressure / 1e3, lw=1.0, label=label, **style)
    ax.set_xlabel("water loss [kg/m$^2$]")
    ax.set_ylabel("capillary pressure [kPa]")
    ax.set_xlim(left=0.0)
    ax.set_ylim(bottom=0.0)
    ax.set_title("standard case, 2 mm x 0.2 mm, seed 1")
    ax.legend(frameon=False, fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=120)


if __name__ == "__main__":
    main(*sys.argv[1:4])
