"""Draws specimen.png (the README's docs/img/specimen.png) with the package itself: the specimen of the paper's Fig. 4
(2 mm x 0.2 mm, sizes 4...32 µm of Table 2, 50 % particle area content, 50 µm bleeding film),
as generated, before the DEM relaxation.

Usage: python scripts/figure_specimen.py [output.png] [--seed N]   (default: ./specimen.png)
"""

from __future__ import annotations

import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import drysusp  # noqa: E402
from drysusp import mm, um  # noqa: E402

DEFAULT_OUTPUT = pathlib.Path("specimen.png")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("output", nargs="?", type=pathlib.Path, default=DEFAULT_OUTPUT)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()

    spec = drysusp.Specimen.generate(2 * mm, 0.2 * mm, "4-32", 0.5, 50 * um, seed=args.seed)
    fig, ax = plt.subplots(figsize=(10.0, 1.9))
    spec.plot(ax=ax)
    ax.set_title(
        f'drysusp.Specimen.generate(2*mm, 0.2*mm, "4-32", 0.5, 50*um, seed={args.seed}): '
        f"{len(spec)} particles, content {spec.content:.3f}",
        fontsize=9,
    )
    fig.tight_layout()
    args.output.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.output, dpi=150)
    print(f"wrote {args.output} ({args.output.stat().st_size / 1024:.0f} kB)")


if __name__ == "__main__":
    main()
