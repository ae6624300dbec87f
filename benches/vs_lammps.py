"""The drysusp engine against LAMMPS GRANULAR `gran/hooke` on the same relaxed disks, one core.

The disks are the default scene's specimen (2 mm x 0.2 mm, seed 1, ~3200 disks) relaxed by FIRE
(a few hundred steps; the engine's rate does not depend on which relaxation made them). drysusp
steps them with effects interparticle + faces + damping (`drysusp.Simulation(...).step(n)`);
LAMMPS steps the same disks, 2D, with `pair_style gran/hooke`, `fix wall/gran` on the three mold
faces, `fix viscous` and `fix nve/sphere`, one MPI rank and one OpenMP thread. Both are timed in
alternating rounds in this one process (the VM's speed drifts), and the script prints the median
particle-steps per second of each, the ratio, and the two-thread figure of drysusp.

The disks of a relaxed packing rest ~1.5 um apart, so `gran/hooke` (a contact law) finds almost
no contacts on them, while drysusp's law reaches 6 um: LAMMPS does its neighbour list, its pair
loop over listed pairs and its integration (the comparison of issue 20). Disks grown so that
LAMMPS meets contacts gave non-finite coordinates from the first step in this wheel (gran/hooke
with OPENMP styles, 2025.7.22), so a same-pair-work comparison is not offered.

LAMMPS is not a dependency of drysusp and this script installs nothing. To get it:

    pip install lammps mpich      # the PyPI wheel links MPICH's libmpi.so.12

If `lammps` cannot be imported the script prints why and exits 0.

    python benches/vs_lammps.py [--steps 3000] [--rounds 3] [--cache disks.npz]
"""

from __future__ import annotations

import argparse
import ctypes
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np


def load_lammps():
    """The lammps module, or None with the reason printed. The PyPI wheel needs MPICH's
    libmpi.so.12 (the `mpich` wheel puts it in <prefix>/lib, which is not on the loader's path):
    it is loaded here first if present, so no LD_LIBRARY_PATH is needed."""
    for lib in (Path(sys.prefix) / "lib" / "libmpi.so.12",):
        if lib.exists():
            try:
                ctypes.CDLL(str(lib), mode=ctypes.RTLD_GLOBAL)
            except OSError:
                pass
    try:
        import lammps  # noqa: PLC0415
    except ImportError as e:
        print(
            f"LAMMPS is not importable ({e}): drysusp alone is measured; `pip install lammps mpich` to compare"
        )
        return None
    try:
        lmp = lammps.lammps(cmdargs=["-screen", "none", "-log", "none"])
    except OSError as e:
        print(
            f"LAMMPS does not load ({e}): drysusp alone is measured; `pip install mpich` provides libmpi.so.12"
        )
        return None
    if "GRANULAR" not in lmp.installed_packages:
        print("this LAMMPS build has no GRANULAR package: drysusp alone is measured")
        return None
    lmp.close()
    return lammps


def relaxed_disks(cache: Path | None) -> SimpleNamespace:
    if cache is not None and cache.exists():
        z = np.load(cache)
        return SimpleNamespace(
            positions=z["positions"], radii=z["radii"], width=float(z["width"]),
            height=float(z["height"]),
        )  # fmt: skip
    from drysusp.scene import Scene  # noqa: PLC0415

    base = Scene.default()
    o = base.options
    core = base._core_run()
    core.relax(
        o["relax_max_steps"],
        o["relax_displacement_tolerance"],
        o["relax_force_tolerance"],
        o["relax_force_reference"],
        "fire",
    )
    core.start_drying()
    positions = np.asarray(core.take_snapshots()[0]["positions"])
    s = base.specimen
    disks = SimpleNamespace(positions=positions, radii=np.asarray(s.radii), width=s.width,
                            height=s.height)  # fmt: skip
    if cache is not None:
        np.savez(cache, positions=positions, radii=disks.radii, width=s.width, height=s.height)
    return disks


class Lammps:
    """The disks in LAMMPS: 2D, gran/hooke, mold faces, viscous damping, nve/sphere."""

    def __init__(self, lammps, disks: SimpleNamespace, dt: float) -> None:
        import drysusp  # noqa: PLC0415

        m = drysusp.materials.fly_ash()
        n = len(disks.radii)
        radii = disks.radii
        top = disks.positions[:, 1].max() + 4 * disks.radii.max()
        self.lmp = lmp = lammps.lammps(cmdargs=["-screen", "none", "-log", "none", "-nocite"])
        with tempfile.TemporaryDirectory() as tmp:
            data = Path(tmp) / "disks.data"
            pad = 2 * float(radii.max())
            lines = [
                "drysusp disks\n\n",
                f"{n} atoms\n1 atom types\n\n",
                f"{-pad} {disks.width + pad} xlo xhi\n{-pad} {top} ylo yhi\n-0.5 0.5 zlo zhi\n\n",
                "Atoms # sphere\n\n",
            ]
            lines += [
                f"{k + 1} 1 {2 * r} {m.density_solid} {x} {y} 0\n"
                for k, (r, (x, y)) in enumerate(zip(radii, disks.positions))
            ]
            data.write_text("".join(lines))
            # The stiffness for which drysusp's step is Eq. 8's with beta = 0.1 on the lightest
            # disk, dt = 0.2 sqrt(m_min / k_n): stable, as stiff as the step allows.
            m_min = m.density_solid * 4 / 3 * np.pi * float(disks.radii.min()) ** 3
            kn = m_min * (0.2 / dt) ** 2
            gamma_n = 0.0
            # fix viscous takes a force per velocity: alpha m for the mean sphere mass
            mass = m.density_solid * 4 / 3 * np.pi * float(np.mean(disks.radii**3))
            damping = 1e5 * mass
            for c in [
                "units si",
                "dimension 2",
                "atom_style sphere",
                "boundary f f p",
                "comm_modify vel yes",
                f"read_data {data}",
                f"neighbor {0.25 * 6e-6} bin",
                "neigh_modify delay 0 every 1 check yes",
                f"pair_style gran/hooke {kn} NULL {gamma_n} NULL 0.5 0",
                "pair_coeff * *",
                "fix integrate all nve/sphere disc",
                "fix plane all enforce2d",
                f"fix wx all wall/gran hooke {kn} NULL {gamma_n} NULL 0.5 0 xplane 0 {disks.width}",
                f"fix wy all wall/gran hooke {kn} NULL {gamma_n} NULL 0.5 0 yplane 0 NULL",
                f"fix drag all viscous {damping}",
                f"timestep {dt}",
                "thermo 0",
                "run 0",
            ]:
                lmp.command(c)
        self.n = n

    def step(self, steps: int) -> float:
        t = time.perf_counter()
        self.lmp.command(f"run {steps} pre no post no")
        return time.perf_counter() - t

    def contacts(self) -> int:
        self.lmp.command("compute c all contact/atom")
        self.lmp.command("run 0")
        per_atom = self.lmp.numpy.extract_compute("c", 1, 1)
        self.lmp.command("uncompute c")
        return int(np.asarray(per_atom).sum() / 2)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--steps", type=int, default=3000)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--cache", type=Path, default=None, help="npz of the relaxed disks")
    args = parser.parse_args()
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    lammps = load_lammps()
    import drysusp  # noqa: PLC0415

    disks = relaxed_disks(args.cache)
    n = len(disks.radii)
    print(f"{n} relaxed disks, drysusp {drysusp.__version__}, {args.steps} steps per timing")
    sims = {}
    for threads in args.threads:
        sim = drysusp.Simulation(disks, drysusp.materials.fly_ash(), threads=threads)
        sim.step(200)
        sims[threads] = sim
    dt = sims[args.threads[0]].dt
    variants = {}
    if lammps is not None:
        variants["lammps"] = Lammps(lammps, disks, dt)
        for name, lmp in variants.items():
            lmp.step(200)
            print(f"{name}: {lmp.contacts()} contacts")
    rates: dict[str, list[float]] = {f"drysusp_{t}": [] for t in args.threads}
    rates.update({name: [] for name in variants})
    for _ in range(args.rounds):
        for threads, sim in sims.items():
            t = time.perf_counter()
            sim.step(args.steps)
            rates[f"drysusp_{threads}"].append(n * args.steps / (time.perf_counter() - t))
        for name, lmp in variants.items():
            rates[name].append(n * args.steps / lmp.step(args.steps))
    med = {k: statistics.median(v) for k, v in rates.items()}
    for k, v in rates.items():
        print(f"{k:18s} median {med[k]:.3e} particle-steps/s  (rounds: "
              + ", ".join(f"{x:.3e}" for x in v) + ")")  # fmt: skip
    st = sims[args.threads[0]].stats
    print(
        f"drysusp pair evaluations per particle-step: {st['pair_evaluations'] / st['steps'] / n:.2f}"
    )
    one = med.get("drysusp_1")
    if one and "drysusp_2" in med:
        print(f"two threads / one thread: {med['drysusp_2'] / one:.2f}x")
    for name in variants:
        if one:
            print(f"drysusp one thread / {name}: {one / med[name]:.2f}x")


if __name__ == "__main__":
    main()
