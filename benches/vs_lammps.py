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

The fair peer (issue 39, `--table`): LAMMPS `pair_style table` with drysusp's own law (the
mapped Flatt law plus the Eq. 5 parabola, `drysusp.forces.interparticle` and `.potential`), one
table per pair of atom types, on disks whose radii are snapped to `--types` log-spaced values
(2-16 um; both peers step the same snapped disks, relaxed by drysusp first, so each table is
drysusp's law at the pair's exact radii and the only force error is the table's interpolation,
printed), the same cutoff (6 um gap) and the same skin (1.5 um), masses set to drysusp's and
mass-proportional damping (`fix viscous ... scale`). The mold faces stay `fix wall/gran` (a
contact law, next to no work) while drysusp evaluates its face law: drysusp does the more work.

LAMMPS is not a dependency of drysusp and this script installs nothing. To get it:

    bash benches/setup_lammps.sh  # = pip install lammps mpich; the wheel links MPICH's libmpi.so.12

If `lammps` cannot be imported the script prints why and exits 0.

    python benches/vs_lammps.py [--steps 3000] [--rounds 3] [--cache disks.npz] [--table]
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
    r = base.groups.relaxation
    core = base._core_run()
    core.relax(r.max_steps, r.displacement_tolerance, r.force_tolerance, r.force_reference, "fire")
    core.start_drying()
    positions = np.asarray(core.take_snapshots()[0]["positions"])
    s = base.specimen
    disks = SimpleNamespace(positions=positions, radii=np.asarray(s.radii), width=s.width,
                            height=s.height)  # fmt: skip
    if cache is not None:
        np.savez(cache, positions=positions, radii=disks.radii, width=s.width, height=s.height)
    return disks


def _setup_commands(data: Path, skin: float) -> list[str]:
    """Both peers' LAMMPS set-up: 2D SI disks read from ``data``, neighbour skin ``skin`` m."""
    return [
        "units si",
        "dimension 2",
        "atom_style sphere",
        "boundary f f p",
        "comm_modify vel yes",
        f"read_data {data}",
        f"neighbor {skin} bin",
        "neigh_modify delay 0 every 1 check yes",
    ]


def _integration_commands(
    kn: float, gamma_n: float, width: float, viscous: str, dt: float
) -> list[str]:
    """Both peers' integration: NVE disks in the plane, Hooke walls at x = 0, width and y = 0,
    ``fix viscous`` with ``viscous`` (its arguments), time step ``dt`` s, set up by a zero run."""
    hooke = f"hooke {kn} NULL {gamma_n} NULL 0.5 0"
    return [
        "fix integrate all nve/sphere disc",
        "fix plane all enforce2d",
        f"fix wx all wall/gran {hooke} xplane 0 {width}",
        f"fix wy all wall/gran {hooke} yplane 0 NULL",
        f"fix drag all viscous {viscous}",
        f"timestep {dt}",
        "thermo 0",
        "run 0",
    ]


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
                *_setup_commands(data, 0.25 * 6e-6),
                f"pair_style gran/hooke {kn} NULL {gamma_n} NULL 0.5 0",
                "pair_coeff * *",
                *_integration_commands(kn, gamma_n, disks.width, f"{damping}", dt),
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


def snapped_disks(disks: SimpleNamespace, types: int) -> tuple[SimpleNamespace, np.ndarray]:
    """The disks with every radius snapped to the nearest of `types` log-spaced radii over the
    specimen's range, relaxed by drysusp (FIRE-free damped relaxation, a few thousand steps),
    and the type (0-based) of each disk."""
    import drysusp  # noqa: PLC0415

    r = np.asarray(disks.radii)
    edges = np.geomspace(r.min(), r.max() * (1 + 1e-12), types + 1)
    values = np.sqrt(edges[:-1] * edges[1:])
    kind = np.clip(np.searchsorted(edges, r, side="right") - 1, 0, types - 1)
    snapped = SimpleNamespace(positions=np.asarray(disks.positions).copy(), radii=values[kind],
                              width=disks.width, height=disks.height)  # fmt: skip
    sim = drysusp.Simulation(snapped, drysusp.materials.fly_ash(), threads=1, damping=2e6,
                             beta=0.2, ejection_check="ignore")  # fmt: skip
    sim.relax(1e-10, 1e-2, 20_000, "initial")
    snapped.positions = np.asarray(sim.positions)
    return snapped, kind


class LammpsTable:
    """The disks in LAMMPS with drysusp's law: `pair_style table linear`, one table per pair of
    radius types, drysusp's masses, mass-proportional viscous damping, nve/sphere."""

    # Table nodes above and below the transition: spacing (cutoff - transition) / ABOVE.
    ABOVE, BELOW = 3000, 1700
    POINTS = ABOVE + BELOW + 1

    def __init__(self, lammps, disks: SimpleNamespace, kind: np.ndarray, dt: float,
                 masses: np.ndarray, alpha: float) -> None:  # fmt: skip
        import drysusp  # noqa: PLC0415

        m = drysusp.materials.fly_ash()
        cutoff, skin = m.cutoff, 0.25 * m.cutoff
        n, types = len(disks.radii), int(kind.max()) + 1
        values = np.zeros(types)
        values[kind] = disks.radii
        a_t = m.transition_distance
        top = disks.positions[:, 1].max() + 4 * disks.radii.max()
        self.lmp = lmp = lammps.lammps(cmdargs=["-screen", "none", "-log", "none", "-nocite"])
        self.table_error = 0.0
        with tempfile.TemporaryDirectory() as tmp:
            data, tables = Path(tmp) / "disks.data", Path(tmp) / "law.table"
            pad = 2 * float(disks.radii.max())
            lines = [
                "drysusp disks\n\n",
                f"{n} atoms\n{types} atom types\n\n",
                f"{-pad} {disks.width + pad} xlo xhi\n{-pad} {top} ylo yhi\n-0.5 0.5 zlo zhi\n\n",
                "Atoms # sphere\n\n",
            ]
            lines += [
                f"{k + 1} {t + 1} {2 * r} {m.density_solid} {x} {y} 0\n"
                for k, (t, r, (x, y)) in enumerate(zip(kind, disks.radii, disks.positions))
            ]
            data.write_text("".join(lines))
            coeffs, text = [], []
            for a in range(types):
                for b in range(a, types):
                    r1, r2 = float(values[a]), float(values[b])
                    # Nodes at the transition (a kink of the law) and at the cutoff, where
                    # the last node takes the law's value just inside (hard cutoff beyond).
                    h = (cutoff - a_t) / self.ABOVE
                    gaps = a_t + h * np.arange(-self.BELOW, self.ABOVE + 1)
                    rr = r1 + r2 + gaps
                    lo, hi = float(rr[0]), float(rr[-1])
                    inside = np.minimum(gaps, cutoff * (1 - 1e-12))
                    f, _ = drysusp.forces.interparticle(inside, r1, r2, m)
                    e = drysusp.forces.potential(inside, r1, r2, m)
                    # Linear interpolation error at the midpoints, on the attractive range.
                    mid = 0.5 * (rr[1:] + rr[:-1])
                    fm, _ = drysusp.forces.interparticle(mid - r1 - r2, r1, r2, m)
                    near = mid - r1 - r2 > a_t
                    if near.any():
                        scale = np.abs(fm[near]).max()
                        err = np.abs(0.5 * (f[1:] + f[:-1]) - fm)[near].max() / scale
                        self.table_error = max(self.table_error, float(err))
                    key = f"T{a + 1}_{b + 1}"
                    text.append(f"{key}\nN {self.POINTS} R {lo:.17g} {hi:.17g}\n\n")
                    # LAMMPS: f = -dE/dr > 0 repulsive; drysusp's force > 0 attracts.
                    text += [
                        f"{k + 1} {x:.17g} {ee:.17g} {-ff:.17g}\n"
                        for k, (x, ee, ff) in enumerate(zip(rr, e, f))
                    ]
                    text.append("\n")
                    coeffs.append(f"pair_coeff {a + 1} {b + 1} {tables} {key} {hi:.17g}")
            tables.write_text("".join(text))
            mass_min = float(masses.min())
            kn = mass_min * (0.2 / dt) ** 2
            type_mass = np.zeros(types)
            type_mass[kind] = masses
            scale = " ".join(f"scale {t + 1} {alpha * type_mass[t]:.17g}" for t in range(types))
            for c in [
                *_setup_commands(data, skin),
                f"pair_style table linear {self.POINTS}",
                *coeffs,
                *_integration_commands(kn, 0.0, disks.width, f"1.0 {scale}", dt),
            ]:
                lmp.command(c)
        # drysusp's masses (LAMMPS made its own from the density), in LAMMPS's atom order.
        ids = np.asarray(lmp.numpy.extract_atom("id"))[: lmp.get_natoms()]
        rmass = lmp.numpy.extract_atom("rmass")
        rmass[: len(ids)] = masses[ids - 1]
        self.n = n
        self.force_error = self.compare_forces(disks)

    def compare_forces(self, disks: SimpleNamespace) -> float:
        """Largest |F_lammps - F_drysusp| over the disks' pair forces at the start, relative to
        the largest drysusp pair force (drysusp with the interparticle law alone; disks that the
        mold faces reach are left out, the faces' laws differ)."""
        import drysusp  # noqa: PLC0415

        lmp = self.lmp
        count = lmp.get_natoms()
        ids = np.asarray(lmp.numpy.extract_atom("id"))[:count]
        f = np.empty((count, 2))
        f[ids - 1] = np.asarray(lmp.numpy.extract_atom("f"))[:count, :2]
        only = drysusp.Simulation(disks, drysusp.materials.fly_ash(), effects=("interparticle",),
                                  threads=1, ejection_check="ignore")  # fmt: skip
        ref = np.empty((count, 2))
        ref[np.asarray(only.ids)] = np.asarray(only.forces)
        x, r = np.asarray(disks.positions), np.asarray(disks.radii)
        far = (x[:, 0] - r > 6.5e-6) & (disks.width - x[:, 0] - r > 6.5e-6) & (x[:, 1] - r > 6.5e-6)
        return float(np.abs(f - ref)[far].max() / np.abs(ref[far]).max())

    def step(self, steps: int) -> float:
        t = time.perf_counter()
        self.lmp.command(f"run {steps} pre no post no")
        return time.perf_counter() - t


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--steps", type=int, default=3000)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--cache", type=Path, default=None, help="npz of the relaxed disks")
    parser.add_argument("--table", action="store_true",
                        help="the fair peer: pair_style table with drysusp's law on radius-snapped disks")  # fmt: skip
    parser.add_argument("--types", type=int, default=24, help="radius types of --table")
    args = parser.parse_args()
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    lammps = load_lammps()
    import drysusp  # noqa: PLC0415

    disks = relaxed_disks(args.cache)
    kind = None
    if args.table:
        disks, kind = snapped_disks(disks, args.types)
        print(f"radii snapped to {args.types} log-spaced values over [{disks.radii.min():.3e}, "
              f"{disks.radii.max():.3e}] m, then relaxed by drysusp")  # fmt: skip
    n = len(disks.radii)
    print(f"{n} relaxed disks, drysusp {drysusp.__version__}, {args.steps} steps per timing")
    sims = {}
    for threads in args.threads:
        sim = drysusp.Simulation(disks, drysusp.materials.fly_ash(), threads=threads)
        sim.step(200)
        sims[threads] = sim
    dt = sims[args.threads[0]].dt
    variants = {}
    if lammps is not None and args.table:
        sim = sims[args.threads[0]]
        masses = np.empty(n)
        masses[np.asarray(sim.ids)] = np.asarray(sim.masses)
        table = LammpsTable(lammps, disks, kind, dt, masses, sim.damping)
        print(f"lammps_table: {kind.max() + 1} types, {table.POINTS} points per table, linear "
              f"interpolation error <= {table.table_error:.2e} of the largest attractive force; "
              f"pair forces at the start within {table.force_error:.2e} of drysusp's largest")  # fmt: skip
        table.step(200)
        variants["lammps_table"] = table
    elif lammps is not None:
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
