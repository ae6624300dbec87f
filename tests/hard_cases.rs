//! Hard cases of issue 8 in the Rust core: overlapping starts, the stiff law, damping from zero
//! to alpha dt >> 2, a long run without energy drift, determinism of a drying run over thread
//! counts, and property tests of the water front. See docs/stability.md.

use nalgebra::Vector2;
use proptest::prelude::*;

use drysusp::drying::{DryingOptions, FrontUpdate};
use drysusp::forces::capillary::CapillaryModel;
use drysusp::forces::InterparticleLaw;
use drysusp::front::{self, FrontInput};
use drysusp::scene::{RelaxationOptions, SceneOptions, SceneRun};
use drysusp::solver::scenes::random_packing;
use drysusp::solver::{Effects, Engine, EngineOptions, RelaxOptions};
use drysusp::{Error, Material};

type V2 = Vector2<f64>;

/// One thread: these systems are tiny, and the pool's dispatch per step costs more than the step
/// (measured 58 us per step for 3 particles on the default pool, 0.4 us on one thread).
fn options(effects: &[&str]) -> EngineOptions {
    EngineOptions {
        effects: Effects::from_names(effects).unwrap(),
        threads: Some(1),
        ..Default::default()
    }
}

/// kinetic + potential + dissipated - external work, J.
fn balance(e: &Engine) -> f64 {
    let en = e.energy();
    en.kinetic + en.potential + en.dissipated - en.external_work
}

fn all_finite(e: &Engine) -> bool {
    let p = e.particles();
    p.position.iter().chain(&p.velocity).chain(&p.force).all(|v| v.x.is_finite() && v.y.is_finite())
        && e.dt().is_finite()
        && e.dt() > 0.0
}

/// Steps `n` times; returns the largest one-step displacement seen, m.
fn run_and_track(e: &mut Engine, n: usize) -> f64 {
    let mut largest: f64 = 0.0;
    for _ in 0..n {
        e.step().unwrap();
        largest = largest.max(e.last_step_displacement());
    }
    largest
}

fn gap(e: &Engine, i: usize, j: usize) -> f64 {
    let p = e.in_input_order(&e.particles().position);
    let r = e.in_input_order(&e.particles().radius);
    (p[i] - p[j]).norm() - r[i] - r[j]
}

/// Case 1: two particles overlapping by half the smaller radius separate; the released parabola
/// energy is dissipated (balance within 1 %), no step moves farther than twice the travel
/// limit (the guard bounds dt by the previous speed, the new kick can add to it: 2 x 0.1 x the
/// transition gap a_t = 0.3 um, measured 0.198 um), and the state stays finite.
#[test]
fn overlap_of_half_the_smaller_radius_separates_with_the_energy_accounted_for() {
    let m = Material::fly_ash();
    let (r1, r2) = (10e-6, 5e-6);
    let overlap = 0.5 * r2;
    let positions = [V2::new(50e-6, 30e-6), V2::new(50e-6 + r1 + r2 - overlap, 30e-6)];
    let mut e = Engine::new(
        &positions,
        &[r1, r2],
        100e-6,
        &m,
        options(&["interparticle", "faces", "damping"]),
    )
    .unwrap();
    let initial = balance(&e);
    assert!(initial > 0.0, "the overlap stores repulsive energy");
    let largest_step = run_and_track(&mut e, 20_000);
    assert!(all_finite(&e));
    assert!(gap(&e, 0, 1) > 0.0, "overlap resolved: gap {}", gap(&e, 0, 1));
    let drift = (balance(&e) - initial).abs() / initial;
    assert!(drift < 1e-2, "energy balance off by {drift}");
    assert!(e.energy().dissipated > 0.9 * initial, "the released energy is dissipated");
    assert!(
        largest_step <= 2.0 * e.max_travel(),
        "one step moved {largest_step} m > 2 x {} m",
        e.max_travel()
    );
}

/// Case 1b: coincident centres. The law picks a deterministic direction; the particles separate
/// along it, with the energy balance within 1 % and the state finite. The first kick starts from
/// rest, where the travel guard has no speed to act on, so a step may reach 0.5 a_t (measured
/// 0.43 um = 0.29 a_t); beyond the engine's hard limit min(R/4, skin/2) it would stop instead.
#[test]
fn coincident_centres_separate_deterministically() {
    let m = Material::fly_ash();
    let positions = [V2::new(50e-6, 30e-6), V2::new(50e-6, 30e-6)];
    let radii = [10e-6, 5e-6];
    let run = || {
        let mut e = Engine::new(
            &positions,
            &radii,
            100e-6,
            &m,
            options(&["interparticle", "faces", "damping"]),
        )
        .unwrap();
        let initial = balance(&e);
        let largest_step = run_and_track(&mut e, 20_000);
        (e, initial, largest_step)
    };
    let (e, initial, largest_step) = run();
    assert!(all_finite(&e));
    assert!(gap(&e, 0, 1) > 0.0, "overlap resolved: gap {}", gap(&e, 0, 1));
    assert!((balance(&e) - initial).abs() < 1e-2 * initial);
    assert!(largest_step <= 0.5 * e.law().transition(), "one step moved {largest_step} m");
    let (again, _, _) = run();
    assert_eq!(e.particles().position, again.particles().position, "bitwise repeatable");
}

/// Gap at which the Eq. 5 parabola of a face (R = 2 r) balances `load` (N) pressing on it.
fn balance_gap(law: &InterparticleLaw, r: f64, load: f64) -> f64 {
    let (a_ps, f_ps) = law.parabola_vertex(2.0 * r);
    a_ps - ((f_ps + load) / law.f_p()).sqrt()
}

/// Pressed onto the bottom face by `load`: returns the engine after `steps` steps and the dt
/// seen in contact.
fn pressed_particle(m: &Material, r: f64, load: f64, steps: usize, opts: EngineOptions) -> Engine {
    let mut e = Engine::new(&[V2::new(50e-6, r + 1.0e-6)], &[r], 100e-6, m, opts).unwrap();
    e.set_external_forces(&[V2::new(0.0, -load)]).unwrap();
    for _ in 0..steps {
        e.step().unwrap();
    }
    e
}

/// Case 3: the implicit runs' stiff law f_p = 1e9 N/m^2 in the explicit solver. At rest on the
/// face dt shrinks like 1/sqrt(k) (k = 2 sqrt(f_p F) at the balance depth, so dt ~ f_p^-1/4:
/// 100x stiffer -> ~3.2x shorter), and the particle settles at the analytic balance gap.
#[test]
fn stiff_law_shrinks_dt_and_settles_at_the_analytic_gap() {
    let (r, load) = (5e-6, 1e-7);
    let soft = Material::fly_ash();
    let stiff = Material { f_p: 1e9, ..Material::fly_ash() };
    let opts = options(&["faces", "damping"]);
    let e_soft = pressed_particle(&soft, r, load, 20_000, opts.clone());
    let e_stiff = pressed_particle(&stiff, r, load, 60_000, opts);
    assert!(all_finite(&e_stiff));
    let law = InterparticleLaw::new(&stiff).unwrap();
    let a_star = balance_gap(&law, r, load);
    let gap = e_stiff.particles().position[0].y - r;
    assert!((gap - a_star).abs() < 1e-8 * a_star, "gap {gap} vs analytic {a_star}");
    let k_soft = e_soft.max_stiffness();
    let k_stiff = e_stiff.max_stiffness();
    let ratio = e_soft.dt() / e_stiff.dt();
    assert!((ratio - (k_stiff / k_soft).sqrt()).abs() < 1e-6 * ratio, "dt follows Eq. 8: {ratio}");
    assert!(ratio > 2.5 && ratio < 4.0, "dt ratio {ratio} for 100x f_p");
}

/// Case 3b: a random packing under the stiff law stays finite with the balance within 1 % of the
/// dissipated energy.
#[test]
fn stiff_law_on_a_packing_stays_stable() {
    let p = random_packing(0.15e-3, 0.08e-3, 0.0, 4e-6, 32e-6, 0.45, 0.5e-6, 3).unwrap();
    let m = Material { f_p: 1e9, ..Material::fly_ash() };
    let mut e = Engine::new(
        &p.positions,
        &p.radii,
        p.width,
        &m,
        options(&["interparticle", "faces", "damping"]),
    )
    .unwrap();
    let initial = balance(&e);
    let soft = Engine::new(
        &p.positions,
        &p.radii,
        p.width,
        &Material::fly_ash(),
        options(&["interparticle", "faces", "damping"]),
    )
    .unwrap();
    let largest_step = run_and_track(&mut e, 3000);
    assert!(all_finite(&e));
    assert!(e.dt() < soft.dt(), "the stiff law takes shorter steps");
    let scale = e.energy().dissipated.max(initial.abs());
    assert!((balance(&e) - initial).abs() < 1e-2 * scale);
    assert!(largest_step <= 2.0 * e.max_travel(), "one step moved {largest_step} m");
}

/// Largest |balance - initial| over `steps` undamped steps of a pair released inside the
/// transition gap, and the largest kinetic energy, J.
fn undamped_pair_error(beta: f64, steps: usize) -> (f64, f64) {
    let m = Material::fly_ash();
    let law = InterparticleLaw::new(&m).unwrap();
    let r = 8e-6;
    // Start inside the transition gap: a bounded oscillation about the force zero.
    let a0 = 0.9 * law.transition();
    let positions = [V2::new(40e-6, 30e-6), V2::new(40e-6 + 2.0 * r + a0, 30e-6)];
    let opts = EngineOptions { beta, ..options(&["interparticle"]) };
    let mut e = Engine::new(&positions, &[r, r], 100e-6, &m, opts).unwrap();
    let initial = balance(&e);
    let (mut worst, mut kinetic_max) = (0.0f64, 0.0f64);
    for _ in 0..steps {
        e.step().unwrap();
        worst = worst.max((balance(&e) - initial).abs());
        kinetic_max = kinetic_max.max(e.energy().kinetic);
    }
    assert_eq!(e.energy().dissipated, 0.0);
    assert!(all_finite(&e));
    (worst, kinetic_max)
}

/// Case 4a: no damping. The energy is conserved to 2 % of the largest kinetic energy at the
/// standard beta = 0.1 (measured 1.2 %), and the error is that of the scheme: it falls like
/// dt^2 (beta / 2 -> about 1/4).
#[test]
fn without_damping_energy_is_conserved() {
    let (coarse, kinetic) = undamped_pair_error(0.1, 20_000);
    let (fine, kinetic_fine) = undamped_pair_error(0.05, 40_000);
    assert!(kinetic > 0.0);
    assert!(coarse < 2e-2 * kinetic, "energy error {coarse} J vs largest kinetic {kinetic} J");
    let ratio = (coarse / kinetic) / (fine / kinetic_fine);
    println!(
        "undamped: error {:.3e} (beta 0.1), {:.3e} (beta 0.05) of the largest kinetic energy",
        coarse / kinetic,
        fine / kinetic_fine
    );
    assert!(ratio > 2.5 && ratio < 6.0, "error ratio for beta 0.1 / 0.05: {ratio} (dt^2 gives 4)");
}

/// Case 4b: alpha dt far above 2 (alpha = 1e10 1/s gives alpha dt ~ 1e2-1e3): the update stays
/// stable; the particle, started deep in the parabola (gap 1 um, below the balance gap), creeps
/// monotonically up to the balance gap without overshoot, and the balance holds (dissipation
/// takes the released energy).
#[test]
fn overdamped_far_beyond_alpha_dt_2_is_stable_and_monotone() {
    let m = Material::fly_ash();
    let law = InterparticleLaw::new(&m).unwrap();
    let (r, load) = (5e-6, 1e-7);
    let opts = EngineOptions { damping: 1e10, ..options(&["faces", "damping"]) };
    let mut e = Engine::new(&[V2::new(50e-6, r + 1.0e-6)], &[r], 100e-6, &m, opts).unwrap();
    e.set_external_forces(&[V2::new(0.0, -load)]).unwrap();
    let a_star = balance_gap(&law, r, load);
    let initial = balance(&e);
    let mut previous = e.particles().position[0].y;
    let mut alpha_dt_max: f64 = 0.0;
    for _ in 0..5000 {
        alpha_dt_max = alpha_dt_max.max(1e10 * e.dt());
        e.step().unwrap();
        let y = e.particles().position[0].y;
        assert!(y >= previous, "monotone approach");
        assert!(y - r <= a_star * (1.0 + 1e-12), "no overshoot past the balance gap");
        previous = y;
    }
    assert!(all_finite(&e));
    assert!(alpha_dt_max > 100.0, "alpha dt reached {alpha_dt_max}");
    let gap = e.particles().position[0].y - r;
    assert!(gap > 1.0e-6 && gap <= a_star * (1.0 + 1e-12), "gap {gap} on its way to {a_star}");
    let scale = e.energy().dissipated.max(initial.abs());
    assert!((balance(&e) - initial).abs() < 1e-2 * scale, "balance {} vs {initial}", balance(&e));
}

/// Case 10: a long undamped run has no secular drift of the energy balance: the error band of
/// the last tenth equals that of the first tenth (within 2x), and stays below 2 % of the
/// largest kinetic energy. Full size (1e6 steps) in release; 1e5 in a debug build.
#[test]
fn long_run_has_no_energy_drift() {
    let steps: usize = if cfg!(debug_assertions) { 100_000 } else { 1_000_000 };
    let m = Material::fly_ash();
    let law = InterparticleLaw::new(&m).unwrap();
    let r = 8e-6;
    let a0 = 0.9 * law.transition();
    let positions = [
        V2::new(40e-6, 30e-6),
        V2::new(40e-6 + 2.0 * r + a0, 30e-6),
        V2::new(40e-6 + r + 0.5 * a0, 30e-6 + (3.0f64).sqrt() * (r + 0.5 * a0) + 0.2e-6),
    ];
    let mut e =
        Engine::new(&positions, &[r, r, r], 100e-6, &m, options(&["interparticle"])).unwrap();
    let initial = balance(&e);
    let tenth = steps / 10;
    let (mut first, mut last, mut kinetic_max) = (0.0f64, 0.0f64, 0.0f64);
    for k in 0..steps {
        e.step().unwrap();
        let err = (balance(&e) - initial).abs();
        kinetic_max = kinetic_max.max(e.energy().kinetic);
        if k < tenth {
            first = first.max(err);
        } else if k >= steps - tenth {
            last = last.max(err);
        }
    }
    assert!(all_finite(&e));
    println!("long run, {steps} steps: error band first tenth {:.3e}, last tenth {:.3e} of the largest kinetic energy", first / kinetic_max, last / kinetic_max);
    assert!(last < 2e-2 * kinetic_max, "error {last} J vs kinetic {kinetic_max} J");
    assert!(
        last <= 2.0 * first + 1e-6 * kinetic_max,
        "drift: first tenth {first} J, last tenth {last} J"
    );
}

/// A runaway step is refused with an error that names the quantity, the particle and the step,
/// and the last finished state is kept.
#[test]
fn runaway_stops_with_a_named_simulation_error() {
    let m = Material::fly_ash();
    let opts = EngineOptions {
        stiffness_guard: false,
        travel_limit: 0.0,
        ..options(&["interparticle", "faces"])
    };
    let positions = [V2::new(30e-6, 30e-6), V2::new(60e-6, 30e-6)];
    let mut e = Engine::new(&positions, &[5e-6, 5e-6], 100e-6, &m, opts).unwrap();
    e.set_external_forces(&[V2::zeros(), V2::new(1.0, 0.0)]).unwrap();
    let before = e.particles().position.clone();
    match e.step() {
        Err(Error::Simulation { quantity, particle, step, .. }) => {
            assert_eq!(quantity, "displacement");
            assert_eq!(particle, Some(1));
            assert_eq!(step, Some(1));
        }
        other => panic!("expected a simulation error, got {other:?}"),
    }
    assert_eq!(e.particles().position, before);
    assert!(all_finite(&e));
}

fn drying_curve(threads: usize) -> (Vec<[f64; 3]>, Vec<V2>) {
    drying_curve_of(threads, &Material::fly_ash())
}

fn drying_curve_of(threads: usize, m: &Material) -> (Vec<[f64; 3]>, Vec<V2>) {
    let p = random_packing(0.12e-3, 0.08e-3, 20e-6, 4e-6, 24e-6, 0.4, 0.5e-6, 7).unwrap();
    let effects = Effects::from_names(&["interparticle", "faces", "damping", "capillary"]).unwrap();
    let relaxation = RelaxationOptions::default();
    let options = SceneOptions {
        engine: EngineOptions { effects, threads: Some(threads), ..Default::default() },
        relaxation: RelaxationOptions {
            stop: RelaxOptions { max_steps: 3000, ..relaxation.stop },
            ..relaxation
        },
        drying: DryingOptions {
            rate: 1e10,
            p_max: 60e3,
            front_update: FrontUpdate::EveryStep,
            capillary: CapillaryModel::Full,
            curve_every: 1e3,
            record_at: vec![],
            height: p.height,
            film: 20e-6,
            programme: Default::default(),
        },
        ..Default::default()
    };
    // The core's scene runner: relaxation, then drying, in chunks.
    let mut run = SceneRun::new(&p.positions, &p.radii, p.width, m, options).unwrap();
    let mut rows = Vec::new();
    run.run(200, |run| {
        let taken = run.drying_mut().map(|d| d.take_rows()).unwrap_or_default();
        rows.extend(taken.iter().map(|r| [r.pressure, r.water_loss, r.max_unbalanced_force]));
        Ok::<(), Error>(())
    })
    .unwrap();
    (rows, run.drying().unwrap().current_positions())
}

/// Determinism: a drying run is bitwise the same on 1 and 2 threads and when repeated.
#[test]
fn drying_run_is_bitwise_equal_on_one_and_two_threads() {
    let one = drying_curve(1);
    let two = drying_curve(2);
    let again = drying_curve(2);
    assert!(one.0.len() > 3);
    assert_eq!(one, two);
    assert_eq!(two, again);
}

/// Friction (stick-slip, a classic source of instability): a packing released from overlaps with
/// mu = 0.5 and tangential springs 3.5x stiffer than the default (as stiff as 3.5 normal
/// contacts: the time step must shrink for them), undamped, stays finite and never gains energy;
/// a frictional drying run finishes with the same numbers when repeated.
#[test]
fn friction_with_stiff_tangential_springs_stays_stable() {
    let p = random_packing(0.15e-3, 0.08e-3, 0.0, 4e-6, 32e-6, 0.45, 0.5e-6, 3).unwrap();
    let m = Material { friction: 0.5, tangential_stiffness_ratio: 1.0, ..Material::fly_ash() };
    let mut e =
        Engine::new(&p.positions, &p.radii, p.width, &m, options(&["interparticle", "faces"]))
            .unwrap();
    let start = e.energy().kinetic + e.energy().potential;
    let mut highest = start;
    for _ in 0..30 {
        run_and_track(&mut e, 100);
        assert!(all_finite(&e) && e.spins().unwrap().iter().all(|w| w.is_finite()));
        highest = highest.max(e.energy().kinetic + e.energy().potential);
    }
    assert!(highest <= start * (1.0 + 1e-6), "energy rose from {start:e} to {highest:e} J");
    assert!(e.energy().dissipated > 0.0);
    let m = Material { friction: 0.5, ..Material::fly_ash() };
    let once = drying_curve_of(1, &m);
    assert!(once.0.len() > 3);
    assert_eq!(once, drying_curve_of(1, &m));
    assert_ne!(once, drying_curve(1), "friction changes the run");
}

/// Random packings for the front properties: up to eight disks inside a mold.
fn packing() -> impl Strategy<Value = (Vec<V2>, Vec<f64>, f64, f64)> {
    (1usize..9, 60e-6..200e-6_f64, 40e-6..120e-6_f64).prop_flat_map(|(n, w, h)| {
        let disk = (0.05..0.95_f64, 0.05..0.95_f64, 2e-6..15e-6_f64);
        (proptest::collection::vec(disk, n), Just(w), Just(h)).prop_map(|(disks, w, h)| {
            // The model's domain (as Specimen accepts it): disks inside the mold, below the rim,
            // not overlapping each other (solid area is the sum of the disks). Touching is kept.
            let (mut positions, mut radii): (Vec<V2>, Vec<f64>) = (Vec::new(), Vec::new());
            for &(u, v, r) in &disks {
                let c = V2::new(r + u * (w - 2.0 * r), r + v * (h - 2.0 * r));
                if positions
                    .iter()
                    .zip(&radii)
                    .all(|(q, &rq): (&V2, &f64)| (c - q).norm() >= r + rq)
                {
                    positions.push(c);
                    radii.push(r);
                }
            }
            (positions, radii, w, h)
        })
    })
}

fn front_at(
    positions: &[V2],
    radii: &[f64],
    w: f64,
    h: f64,
    p: f64,
    previous: Option<&front::Front>,
) -> front::Front {
    let input = FrontInput { positions, radii, width: w, height: h, near_pairs: None };
    front::compute(&input, p, 0.07275, CapillaryModel::Full, previous).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Areas add up (air + water + solid = W H), all areas are within [0, W H], and the water
    /// never increases with p on a frozen configuration (drainage chain).
    #[test]
    fn front_areas_add_up_and_water_never_increases((positions, radii, w, h) in packing(),
                                                     pressures in proptest::collection::vec(500.0..200e3_f64, 1..6)) {
        let mut pressures = pressures;
        pressures.sort_by(f64::total_cmp);
        let mut previous: Option<front::Front> = None;
        let mut water_before = f64::INFINITY;
        for &p in &pressures {
            let f = front_at(&positions, &radii, w, h, p, previous.as_ref());
            let total = w * h;
            prop_assert!(f.air_area >= -1e-12 * total && f.air_area <= total * (1.0 + 1e-12));
            prop_assert!(f.water_area >= -1e-9 * total);
            prop_assert!((f.air_area + f.water_area + f.solid_area - total).abs() <= 1e-9 * total);
            prop_assert!(f.water_area <= water_before + 1e-9 * total, "water rose from {} to {} at {} Pa", water_before, f.water_area, p);
            prop_assert!(f.forces.iter().all(|v| v.x.is_finite() && v.y.is_finite()));
            water_before = f.water_area;
            previous = Some(f);
        }
    }

    /// Mirror x -> W - x and any permutation of the particles leave the areas unchanged.
    #[test]
    fn front_is_invariant_under_mirror_and_permutation((positions, radii, w, h) in packing(),
                                                        p in 500.0..200e3_f64, rotate in 0usize..8) {
        let f = front_at(&positions, &radii, w, h, p, None);
        let mirrored: Vec<V2> = positions.iter().map(|c| V2::new(w - c.x, c.y)).collect();
        let fm = front_at(&mirrored, &radii, w, h, p, None);
        let n = positions.len();
        let order: Vec<usize> = (0..n).map(|k| (k + rotate) % n).rev().collect();
        let permuted: Vec<V2> = order.iter().map(|&k| positions[k]).collect();
        let permuted_radii: Vec<f64> = order.iter().map(|&k| radii[k]).collect();
        let fp = front_at(&permuted, &permuted_radii, w, h, p, None);
        let tol = 1e-9 * w * h;
        prop_assert!((f.air_area - fm.air_area).abs() <= tol, "mirror: {} vs {}", f.air_area, fm.air_area);
        prop_assert!((f.air_area - fp.air_area).abs() <= tol, "permutation: {} vs {}", f.air_area, fp.air_area);
        prop_assert_eq!(f.reached_bottom, fm.reached_bottom);
        prop_assert_eq!(f.reached_bottom, fp.reached_bottom);
        // The force on each particle follows it under the permutation and mirrors with it.
        for (slot, &k) in order.iter().enumerate() {
            let a = f.forces[k];
            let b = fp.forces[slot];
            prop_assert!((a - b).norm() <= 1e-9 * a.norm().max(1e-12));
            let c = fm.forces[k];
            prop_assert!((a.x + c.x).abs() <= 1e-9 * a.norm().max(1e-12) && (a.y - c.y).abs() <= 1e-9 * a.norm().max(1e-12));
        }
    }
}
