"""The cost of restart files (docs/restart.md): wall time of a run with the default interval
(every 10 wall seconds), with a short one and with none, alternating, and the restart file's size.

    python benches/restart_overhead.py --quick --repeats 3      # the quick run, ~7 s each
    python benches/restart_overhead.py --repeats 3              # the standard run, ~60 s each

Each repeat runs every setting once, in turn, as ``drysusp run --out DIR --no-plots
--no-progress --checkpoint-every-s S`` in a fresh process; the wall time is the run's own
(``metadata.json``: relaxation and drying, without the interpreter's start). Medians over the
repeats; the machine's other load is not controlled, so compare the spread too.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import statistics
import subprocess
import sys
import tempfile


def one(out: pathlib.Path, every_s: float, quick: bool) -> dict:
    argv = [sys.executable, "-m", "drysusp", "run", "--out", str(out), "--no-plots"]
    argv += ["--no-progress", "--checkpoint-every-s", repr(every_s)]
    subprocess.run(argv + (["--quick"] if quick else []), check=True, capture_output=True)
    meta = json.loads((out / "metadata.json").read_text())
    ck = meta.get("checkpoints") or {"written": 0, "wall_time_s": 0.0, "largest_bytes": 0}
    return {"wall_s": meta["wall_time_s"], **ck, "particles": meta["specimen"]["particles"]}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--quick", action="store_true", help="the quick scene")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument(
        "--intervals",
        default="0,10,1",
        help="checkpoint_every_s values in wall s, comma separated (0 = off; default 0,10,1)",
    )
    args = parser.parse_args(argv)
    intervals = [float(v) for v in args.intervals.split(",")]
    results: dict[float, list[dict]] = {s: [] for s in intervals}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.repeats):
            for s in intervals:
                res = one(pathlib.Path(tmp) / f"run-{r}-{s}", s, args.quick)
                results[s].append(res)
                print(f"repeat {r + 1}, every {s:g} s: {res}", file=sys.stderr, flush=True)
    base = statistics.median(x["wall_s"] for x in results[intervals[0]])
    print(
        f"scene: {'quick' if args.quick else 'standard'}, particles {results[intervals[0]][0]['particles']}"
    )
    for s in intervals:
        walls = [x["wall_s"] for x in results[s]]
        med = statistics.median(walls)
        written = statistics.median(x["written"] for x in results[s])
        spent = statistics.median(x["wall_time_s"] for x in results[s])
        size = max(x["largest_bytes"] for x in results[s])
        label = "off" if s == 0 else f"every {s:g} s"
        print(
            f"{label:>14}: median wall {med:.2f} s (runs {', '.join(f'{w:.2f}' for w in walls)} s), "
            f"{100 * (med - base) / base:+.1f} % against {intervals[0]:g}; restart files {written:g}, "
            f"{spent:.3f} s writing them, largest {size / 1024:.0f} KiB"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
