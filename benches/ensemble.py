"""Benchmark: eight --quick members as an ensemble on 1 and 2 workers, against plain runs.

Three commands, each timed as a whole process (wall clock, what a user waits):

- ``ens1``: ``drysusp ensemble --quick --seeds 1-8 --workers 1 --no-plots`` (one member at a
  time, on all cores: the same threads as a plain run);
- ``ens2``: the same with ``--workers 2``;
- ``plain``: ``drysusp run SEED.toml --quick --no-plots`` for the same eight seeds, one process
  after the other.

The per-member overhead of the ensemble is (ens1 - plain) / 8, given relative to plain / 8. The
machine is shared, so the three are interleaved round by round and the medians are reported.
Both sides write the members' results directories; neither draws figures.

    python benches/ensemble.py [--rounds 3] [--members 8] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time


def drysusp_command() -> list[str]:
    exe = pathlib.Path(sys.executable).with_name("drysusp")
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "drysusp"]


CPU: dict[str, list[float]] = {}


def timed(command: list[str], name: str) -> float:
    """Wall time of the command, s; its CPU time (user + system, its children included) goes to CPU[name]."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    started = time.perf_counter()
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wall = time.perf_counter() - started
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    CPU.setdefault(name, []).append(
        after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime
    )
    return wall


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--rounds", type=int, default=3, help="interleaved rounds (default 3)")
    parser.add_argument("--members", type=int, default=8, help="members = seeds 1..N (default 8)")
    parser.add_argument("--json", default=None, help="write the times (s) to this JSON file")
    args = parser.parse_args()
    drysusp = drysusp_command()
    work = pathlib.Path(tempfile.mkdtemp(prefix="drysusp-bench-ensemble-"))
    seeds = list(range(1, args.members + 1))
    for seed in seeds:
        (work / f"seed{seed}.toml").write_text(f"[specimen]\nseed = {seed}\n")
    times: dict[str, list[float]] = {"ens1": [], "ens2": [], "plain": []}

    def ensemble(workers: int) -> float:
        out = work / f"ens{workers}"
        shutil.rmtree(out, ignore_errors=True)
        return timed(
            drysusp
            + [
                "ensemble",
                "--quick",
                "--seeds",
                f"1-{args.members}",
                "--workers",
                str(workers),
                "--out",
                str(out),
                "--no-plots",
                "--no-progress",
            ],
            f"ens{workers}",
        )

    def plain() -> float:
        total = 0.0
        for seed in seeds:
            out = work / "plain" / str(seed)
            shutil.rmtree(out, ignore_errors=True)
            total += timed(
                drysusp
                + [
                    "run",
                    str(work / f"seed{seed}.toml"),
                    "--quick",
                    "--out",
                    str(out),
                    "--no-plots",
                    "--no-progress",
                ],
                "plain-member",
            )
        return total

    try:
        for round_ in range(args.rounds):
            for name, job in (
                ("ens1", lambda: ensemble(1)),
                ("plain", plain),
                ("ens2", lambda: ensemble(2)),
            ):
                times[name].append(job())
                if name == "plain":
                    CPU.setdefault("plain", []).append(sum(CPU.pop("plain-member")))
                print(
                    f"round {round_ + 1}: {name} {times[name][-1]:.2f} s wall, {CPU[name][-1]:.2f} s CPU",
                    file=sys.stderr,
                    flush=True,
                )
    finally:
        shutil.rmtree(work, ignore_errors=True)
    med = {name: statistics.median(values) for name, values in times.items()}
    n = args.members
    overhead = (med["ens1"] - med["plain"]) / n
    report = {
        "members": n,
        "rounds": args.rounds,
        "cores": os.cpu_count(),
        "times_s": times,
        "median_s": med,
        "cpu_s": CPU,
        "median_cpu_s": {name: statistics.median(values) for name, values in CPU.items()},
        "overhead_per_member_s": overhead,
        "overhead_per_member_percent": 100 * overhead / (med["plain"] / n),
        "speed_up_2_workers": med["ens1"] / med["ens2"],
    }
    print(f"{n} quick members, {args.rounds} interleaved rounds, medians:")
    print(
        f"  ensemble, 1 worker:  {med['ens1']:.2f} s  ({', '.join(f'{t:.2f}' for t in times['ens1'])})"
    )
    print(
        f"  ensemble, 2 workers: {med['ens2']:.2f} s  ({', '.join(f'{t:.2f}' for t in times['ens2'])})"
    )
    print(
        f"  plain runs in a row: {med['plain']:.2f} s  ({', '.join(f'{t:.2f}' for t in times['plain'])})"
    )
    print(
        f"  ensemble overhead per member: {overhead:+.3f} s = {report['overhead_per_member_percent']:+.1f} % of a plain run"
    )
    cpu = report["median_cpu_s"]
    print(
        f"  CPU time (user + system, medians): ensemble 1 worker {cpu['ens1']:.2f} s, 2 workers {cpu['ens2']:.2f} s, "
        f"plain {cpu['plain']:.2f} s"
    )
    if args.json:
        pathlib.Path(args.json).write_text(json.dumps(report, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
