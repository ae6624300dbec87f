"""The accuracy-versus-cost study as a benchmark script (see docs/accuracy.md).

    python benches/accuracy_study.py --quick --out target/accuracy-quick
    python benches/accuracy_study.py --out target/accuracy-standard      # the 2 mm scene: long

Same options as ``drysusp study accuracy``; this script only parses them and calls
``drysusp.study.accuracy``.
"""

from __future__ import annotations

import argparse
import sys

from drysusp import study


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="accuracy_study",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    subparsers = parser.add_subparsers(dest="command", required=True)
    study.add_cli(subparsers)
    args = parser.parse_args(["study", "accuracy", *(sys.argv[1:] if argv is None else argv)])
    return int(args.func(args))


if __name__ == "__main__":
    sys.exit(main())
