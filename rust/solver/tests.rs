//! Engine tests: analytic single-particle cases, energy balance, Eq. 8, determinism, costs.

use nalgebra::Vector2;

use crate::error::Error;
use crate::forces::InterparticleLaw;
use crate::material::Material;
use crate::solver::explicit::{time_step_eq8, Effects, Engine, EngineOptions, TimeStepRule};
use crate::solver::relax::{relax, RelaxOptions, RelaxOutcome};
use crate::solver::scenes::random_packing;

type V2 = Vector2<f64>;

fn options(effects: &[&str]) -> EngineOptions {
    EngineOptions { effects: Effects::from_names(effects).unwrap(), ..Default::default() }
}

fn small_packing(seed: u64) -> (Vec<V2>, Vec<f64>, f64) {
    let p = random_packing(0.3e-3, 0.1e-3, 0.0, 4e-6, 32e-6, 0.5, 0.5e-6, seed).unwrap();
    (p.positions, p.radii, p.width)
}

/// Gap where the Eq. 5 parabola of a face (R = 2 r) balances a load `load` (N) pressing the
/// particle onto it: -f_p (a - a_pS)^2 + F_pS = -load, on the repulsive side a < a_pS.
fn balance_gap(law: &InterparticleLaw, r: f64, load: f64) -> f64 {
    let (a_ps, f_ps) = law.parabola_vertex(2.0 * r);
    a_ps - ((f_ps + load) / law.f_p()).sqrt()
}

#[test]
fn particle_pressed_on_the_bottom_settles_where_the_parabola_balances_the_load() {
    let m = Material::fly_ash();
    let law = InterparticleLaw::new(&m).unwrap();
    let (r, load) = (5e-6, 1e-7);
    let a_star = balance_gap(&law, r, load);
    assert!(a_star < law.transition());
    let mut e =
        Engine::new(&[V2::new(0.5e-3, r + 1.0e-6)], &[r], 1e-3, &m, options(&["faces", "damping"]))
            .unwrap();
    e.set_external_forces(&[V2::new(0.0, -load)]).unwrap();
    for _ in 0..20_000 {
        e.step().unwrap();
    }
    let gap = e.particles().position[0].y - r;
    assert!((gap - a_star).abs() < 1e-9 * a_star, "gap {gap} vs analytic {a_star}");
    assert_eq!(e.particles().position[0].x, 0.5e-3);
}

#[test]
fn small_oscillations_on_a_face_have_the_analytic_frequency_and_decay() {
    let m = Material::fly_ash();
    let law = InterparticleLaw::new(&m).unwrap();
    let (r, load, alpha) = (5e-6, 1e-7, 1e5);
    let a_star = balance_gap(&law, r, load);
    let k = law.face(a_star, r).1; // dF/da: restoring stiffness
    let mass = m.particle_mass(r);
    let omega0 = (k / mass).sqrt();
    let omega_d = (omega0 * omega0 - alpha * alpha / 4.0).sqrt();
    let amplitude = 1e-10;
    let opts = EngineOptions { beta: 0.02, damping: alpha, ..options(&["faces", "damping"]) };
    let mut e =
        Engine::new(&[V2::new(0.5e-3, r + a_star + amplitude)], &[r], 1e-3, &m, opts).unwrap();
    e.set_external_forces(&[V2::new(0.0, -load)]).unwrap();
    let y_star = r + a_star;
    // Upward zero crossings (time interpolated) and the peaks of the displacement.
    let (mut crossings, mut peaks) = (Vec::new(), Vec::new());
    let (mut prev_u, mut prev_t) = (amplitude, 0.0);
    let (mut before, mut here) = (f64::NEG_INFINITY, amplitude);
    while crossings.len() < 6 {
        e.step().unwrap();
        let u = e.particles().position[0].y - y_star;
        let t = e.time();
        if prev_u < 0.0 && u >= 0.0 {
            crossings.push(prev_t + (t - prev_t) * (-prev_u) / (u - prev_u));
        }
        if here > before && here >= u && here > 0.0 {
            peaks.push((prev_t, here));
        }
        before = here;
        here = u;
        prev_u = u;
        prev_t = t;
    }
    let period = (crossings[5] - crossings[0]) / 5.0;
    let expected = 2.0 * std::f64::consts::PI / omega_d;
    assert!(
        (period / expected - 1.0).abs() < 2e-3,
        "period {period:e} s vs analytic {expected:e} s"
    );
    let (t0, u0) = peaks[0];
    let (t1, u1) = *peaks.last().unwrap();
    let decay = (u0 / u1).ln() / (t1 - t0);
    assert!(
        (decay / (alpha / 2.0) - 1.0).abs() < 2e-2,
        "decay rate {decay} 1/s vs alpha/2 = {}",
        alpha / 2.0
    );
}

#[test]
fn settling_reaches_the_analytic_terminal_velocity() {
    let m = Material::fly_ash();
    let alpha = 1e5;
    let mut e = Engine::new(
        &[V2::new(0.5e-3, 0.5e-3)],
        &[4e-6],
        1e-3,
        &m,
        options(&["gravity", "damping"]),
    )
    .unwrap();
    e.step_n(5000).unwrap();
    let v = e.particles().velocity[0];
    let terminal = -m.gravity * (1.0 - m.density_water / m.density_solid) / alpha;
    assert!((v.y / terminal - 1.0).abs() < 1e-12, "v {} vs terminal {terminal}", v.y);
    assert_eq!(v.x, 0.0);
    assert_eq!(e.stats().gravity_evaluations, e.stats().force_computations);
}

fn total(e: &Engine) -> f64 {
    let en = e.energy();
    en.kinetic + en.potential + en.dissipated - en.external_work
}

/// Largest |E(t) - E(0)| relative to the largest kinetic energy over a run of fixed duration.
fn closed_system_energy_error(beta: f64, travel_limit: f64) -> f64 {
    let m = Material::fly_ash();
    // Two particles pushed into the repulsive range and one near the bottom: they oscillate.
    let (r1, r2) = (5e-6, 3e-6);
    let positions = [
        V2::new(0.2e-3, 0.1e-3),
        V2::new(0.2e-3 + r1 + r2 + 0.6e-6, 0.1e-3 + 0.3e-6),
        V2::new(0.1e-3, 4e-6 + 0.8e-6),
    ];
    let opts = EngineOptions { beta, travel_limit, ..options(&["interparticle", "faces"]) };
    let mut e = Engine::new(&positions, &[r1, r2, 4e-6], 0.4e-3, &m, opts).unwrap();
    let e0 = total(&e);
    let mut kinetic_max: f64 = 0.0;
    let mut drift_max: f64 = 0.0;
    while e.time() < 2e-4 {
        e.step().unwrap();
        kinetic_max = kinetic_max.max(e.energy().kinetic);
        drift_max = drift_max.max((total(&e) - e0).abs());
    }
    assert!(kinetic_max > 0.0);
    drift_max / kinetic_max
}

#[test]
fn energy_is_conserved_in_a_closed_undamped_system() {
    // Central differences conserve a shadow energy: the error stays bounded and shrinks as dt^2.
    let coarse = closed_system_energy_error(0.1, 0.1);
    let fine = closed_system_energy_error(0.025, 0.025);
    eprintln!("energy error / max kinetic: beta 0.1 -> {coarse:e}, beta 0.025 -> {fine:e}");
    assert!(coarse < 1e-2, "beta 0.1: {coarse:e}");
    assert!(fine < coarse / 8.0, "beta 0.025: {fine:e} vs {coarse:e}");
}

#[test]
fn energy_balance_holds_with_damping_and_external_work() {
    let m = Material::fly_ash();
    let (positions, radii, width) = small_packing(3);
    let mut e = Engine::new(
        &positions,
        &radii,
        width,
        &m,
        options(&["interparticle", "faces", "damping", "gravity"]),
    )
    .unwrap();
    let load: Vec<V2> =
        (0..positions.len()).map(|i| V2::new(0.0, -1e-9 * (1 + i % 3) as f64)).collect();
    e.set_external_forces(&load).unwrap();
    let e0 = total(&e);
    e.step_n(3000).unwrap();
    let en = e.energy();
    assert!(en.dissipated > 0.0 && en.external_work != 0.0, "{en:?}");
    let scale = en.dissipated + en.external_work.abs();
    let error = (total(&e) - e0).abs();
    eprintln!("damped balance error {error:e} J, dissipated {:e} J", en.dissipated);
    assert!(error < 1e-2 * scale, "balance error {error:e} J vs scale {scale:e} J ({en:?})");
}

/// Eq. 8 by brute force over every pair and face, with the engine's two guards when they are on.
fn eq8_by_brute_force(e: &Engine, beta: f64) -> f64 {
    let p = e.particles();
    let law = e.law();
    let mut k_max: f64 = 0.0;
    for i in 0..p.len() {
        for j in i + 1..p.len() {
            let a = (p.position[j] - p.position[i]).norm() - p.radius[i] - p.radius[j];
            if a < law.cutoff() {
                k_max = k_max.max(law.pair(a, p.radius[i], p.radius[j]).1.abs());
            }
        }
        for gap in [
            p.position[i].x - p.radius[i],
            e.width() - p.position[i].x - p.radius[i],
            p.position[i].y - p.radius[i],
        ] {
            if gap < law.cutoff() {
                k_max = k_max.max(law.face(gap, p.radius[i]).1.abs());
            }
        }
    }
    let o = e.options();
    if o.stiffness_guard {
        for f in &p.force {
            k_max = k_max.max(2.0 * (law.f_p() * f.norm()).sqrt());
        }
    }
    let mut dt = time_step_eq8(beta, p.min_mass(), k_max);
    let speed = p.velocity.iter().map(|v| v.norm()).fold(0.0, f64::max);
    if o.travel_limit > 0.0 && speed > 0.0 {
        let travel = (o.travel_limit * law.transition()).min(0.25 * e.neighbors().skin);
        dt = dt.min(travel / speed);
    }
    dt
}

#[test]
fn dt_follows_eq8_at_every_step() {
    let m = Material::fly_ash();
    let (positions, radii, width) = small_packing(5);
    for guards in [false, true] {
        let opts = EngineOptions {
            stiffness_guard: guards,
            travel_limit: if guards { 0.1 } else { 0.0 },
            ..options(&["interparticle", "faces", "damping"])
        };
        let mut e = Engine::new(&positions, &radii, width, &m, opts).unwrap();
        let mut distinct = std::collections::BTreeSet::new();
        for _ in 0..300 {
            let expected = eq8_by_brute_force(&e, 0.1);
            assert!(
                (e.dt() / expected - 1.0).abs() < 1e-12,
                "guards {guards}: dt {} vs Eq. 8 {expected}",
                e.dt()
            );
            distinct.insert(e.dt().to_bits());
            e.step().unwrap();
        }
        assert!(distinct.len() > 10, "dt should change with the configuration");
    }
}

#[test]
fn a_stiffening_configuration_shrinks_dt() {
    let m = Material::fly_ash();
    let r = 5e-6;
    let positions = [V2::new(0.1e-3, 0.1e-3), V2::new(0.1e-3 + 2.0 * r + 1.5e-6, 0.1e-3)];
    let mut e =
        Engine::new(&positions, &[r, r], 0.3e-3, &m, options(&["interparticle", "damping"]))
            .unwrap();
    let mut previous = e.dt();
    for load in [1e-8, 1e-7, 1e-6, 1e-5] {
        e.set_external_forces(&[V2::new(load, 0.0), V2::new(-load, 0.0)]).unwrap();
        e.step_n(20_000).unwrap();
        assert!(e.dt() < previous, "load {load} N: dt {} not below {previous}", e.dt());
        assert!((e.dt() / eq8_by_brute_force(&e, 0.1) - 1.0).abs() < 1e-12);
        previous = e.dt();
    }
}

#[test]
fn per_particle_rule_picks_the_most_restrictive_particle() {
    let m = Material::fly_ash();
    // A light particle with one stiff contact, a heavy one squeezed by four: which limits dt
    // depends on m_i / sum_j k_ij, not on the lightest mass or the stiffest pair alone.
    let (big, small) = (10e-6, 3e-6);
    let c = V2::new(0.2e-3, 0.1e-3);
    let g = 0.6e-6;
    let mut positions = vec![c];
    let mut radii = vec![big];
    for k in 0..4 {
        let phi = k as f64 * std::f64::consts::FRAC_PI_2;
        positions.push(c + V2::new(phi.cos(), phi.sin()) * (2.0 * big + g));
        radii.push(big);
    }
    positions.push(V2::new(0.05e-3, 0.1e-3));
    positions.push(V2::new(0.05e-3 + 2.0 * small + 1.0e-6, 0.1e-3));
    radii.push(small);
    radii.push(small);
    let opts = EngineOptions {
        time_step_rule: TimeStepRule::PerParticle,
        stiffness_guard: false,
        travel_limit: 0.0,
        ..options(&["interparticle"])
    };
    let e = Engine::new(&positions, &radii, 0.4e-3, &m, opts.clone()).unwrap();
    let p = e.particles();
    let law = e.law();
    let mut ratios = vec![f64::INFINITY; p.len()];
    for i in 0..p.len() {
        let mut k_sum = 0.0;
        for j in 0..p.len() {
            if i != j {
                let a = (p.position[j] - p.position[i]).norm() - p.radius[i] - p.radius[j];
                if a < law.cutoff() {
                    k_sum += law.pair(a, p.radius[i], p.radius[j]).1.abs();
                }
            }
        }
        if k_sum > 0.0 {
            ratios[i] = p.mass[i] / k_sum;
        }
    }
    let (argmin, &min) = ratios.iter().enumerate().min_by(|a, b| a.1.total_cmp(b.1)).unwrap();
    let expected = 2.0 * 0.1 * min.sqrt();
    assert!((e.dt() / expected - 1.0).abs() < 1e-12, "dt {} vs {expected}", e.dt());
    // The rule must not have picked any less restrictive particle.
    for (i, &q) in ratios.iter().enumerate() {
        if i != argmin && q.is_finite() {
            assert!(e.dt() <= 2.0 * 0.1 * q.sqrt());
        }
    }
    // Eq. 8 on the same configuration differs (uses m_min and the single stiffest pair).
    let eq8 = Engine::new(
        &positions,
        &radii,
        0.4e-3,
        &m,
        EngineOptions { time_step_rule: TimeStepRule::Eq8, ..opts },
    )
    .unwrap();
    assert!((eq8.dt() - e.dt()).abs() > 1e-3 * e.dt());
}

fn run_with_threads(threads: usize, steps: u64) -> (Vec<V2>, Vec<V2>, f64) {
    run_with_threads_of(&Material::fly_ash(), threads, steps)
}

fn run_with_threads_of(m: &Material, threads: usize, steps: u64) -> (Vec<V2>, Vec<V2>, f64) {
    let p = random_packing(0.6e-3, 0.2e-3, 0.0, 4e-6, 32e-6, 0.5, 0.5e-6, 11).unwrap();
    let opts = EngineOptions {
        threads: Some(threads),
        ..options(&["interparticle", "faces", "damping", "gravity"])
    };
    let mut e = Engine::new(&p.positions, &p.radii, p.width, m, opts).unwrap();
    assert_eq!(
        e.pool().is_some(),
        threads > 1,
        "{} particles run in parallel on {threads} threads",
        p.positions.len()
    );
    e.step_n(steps).unwrap();
    (e.particles().position.clone(), e.particles().velocity.clone(), e.time())
}

#[test]
fn one_and_two_threads_give_bitwise_equal_results() {
    let one = run_with_threads(1, 300);
    let two = run_with_threads(2, 300);
    let three = run_with_threads(3, 300);
    assert!(one.0.len() > 2 * 256, "enough particles for several chunks");
    assert_eq!(one.0, two.0);
    assert_eq!(one.1, two.1);
    assert_eq!(one.2.to_bits(), two.2.to_bits());
    assert_eq!(one.0, three.0);
}

#[test]
fn the_law_s_table_gives_the_same_bits_on_any_thread_count_and_differs_from_the_closed_form() {
    use crate::material::ForceEvaluation;
    let table = Material { force_evaluation: ForceEvaluation::Table, ..Material::fly_ash() };
    let one = run_with_threads_of(&table, 1, 300);
    let two = run_with_threads_of(&table, 2, 300);
    assert_eq!(one.0, two.0);
    assert_eq!(one.1, two.1);
    // It is a different evaluation, not the same code under another name ...
    let exact = run_with_threads(1, 300);
    assert_ne!(one.0, exact.0);
    // ... whose positions after 300 steps agree far below the particle size (m).
    let worst = one.0.iter().zip(&exact.0).map(|(a, b)| (a - b).norm()).fold(0.0, f64::max);
    assert!(worst < 1e-12, "largest position difference {worst:e} m");
}

#[test]
fn the_skin_changes_only_the_work_never_the_numbers() {
    // Pairs beyond the cutoff add exact zeros and the in-range pairs keep their order in every
    // list, so any skin for which the travel guard (a quarter of the skin) does not bind gives
    // bitwise the same run; only the rebuild and pair counts differ.
    let m = Material::fly_ash();
    let p = random_packing(0.6e-3, 0.2e-3, 0.0, 4e-6, 32e-6, 0.5, 0.5e-6, 11).unwrap();
    let run = |skin: f64| {
        let opts =
            EngineOptions { skin: Some(skin), ..options(&["interparticle", "faces", "damping"]) };
        let mut e = Engine::new(&p.positions, &p.radii, p.width, &m, opts).unwrap();
        e.step_n(400).unwrap();
        (e.particles().position.clone(), e.time().to_bits(), e.stats())
    };
    let (thin, thick, thicker) = (run(1.5e-6), run(3e-6), run(6e-6));
    assert_eq!(thin.0, thick.0);
    assert_eq!(thin.0, thicker.0);
    assert_eq!(thin.1, thicker.1);
    assert!(thin.2.neighbor_rebuilds > thick.2.neighbor_rebuilds, "{:?} vs {:?}", thin.2, thick.2);
    assert!(
        thicker.2.pair_evaluations / thicker.2.steps.max(1)
            > thin.2.pair_evaluations / thin.2.steps.max(1)
    );
}

#[test]
fn a_small_system_runs_on_the_calling_thread() {
    let m = Material::fly_ash();
    let (positions, radii, width) = small_packing(2);
    assert!(positions.len() < crate::solver::explicit::MIN_PARALLEL_PARTICLES);
    let opts =
        EngineOptions { threads: Some(2), ..options(&["interparticle", "faces", "damping"]) };
    let e = Engine::new(&positions, &radii, width, &m, opts).unwrap();
    assert!(e.pool().is_none());
}

#[test]
fn effects_that_are_off_cost_nothing() {
    let m = Material::fly_ash();
    let (positions, radii, width) = small_packing(2);
    let mut e =
        Engine::new(&positions, &radii, width, &m, options(&["interparticle", "faces", "damping"]))
            .unwrap();
    e.step_n(50).unwrap();
    let s = e.stats();
    assert_eq!(s.steps, 50);
    assert_eq!(s.gravity_evaluations, 0);
    assert_eq!(s.front_evaluations, 0);
    assert_eq!(s.external_force_applications, 0);
    assert!(s.pair_evaluations > 0 && s.face_evaluations > 0 && s.neighbor_rebuilds >= 1);

    let mut g = Engine::new(&positions, &radii, width, &m, options(&["gravity"])).unwrap();
    g.step_n(50).unwrap();
    let s = g.stats();
    assert_eq!((s.pair_evaluations, s.face_evaluations, s.neighbor_rebuilds), (0, 0, 0));
    assert_eq!(s.gravity_evaluations, 51 * positions.len() as u64);
    g.record_front_evaluation();
    assert_eq!(g.stats().front_evaluations, 1);
}

#[test]
fn engine_forces_equal_brute_force_forces_after_neighbour_rebuilds() {
    use crate::material::ForceEvaluation;
    for evaluation in ForceEvaluation::ALL {
        let m = Material { force_evaluation: evaluation, ..Material::fly_ash() };
        engine_forces_equal_brute_force_forces(&m);
    }
}

fn engine_forces_equal_brute_force_forces(m: &Material) {
    let (positions, radii, width) = small_packing(8);
    // A small skin forces rebuilds while the packing relaxes.
    let opts =
        EngineOptions { skin: Some(2e-7), ..options(&["interparticle", "faces", "damping"]) };
    let mut e = Engine::new(&positions, &radii, width, m, opts).unwrap();
    e.step_n(3000).unwrap();
    assert!(e.stats().neighbor_rebuilds > 2, "rebuilds: {}", e.stats().neighbor_rebuilds);
    let p = e.particles();
    let law = e.law();
    for i in 0..p.len() {
        let mut f = V2::zeros();
        for j in 0..p.len() {
            if i != j {
                let d = p.position[j] - p.position[i];
                let a = d.norm() - p.radius[i] - p.radius[j];
                f += d.normalize() * law.pair(a, p.radius[i], p.radius[j]).0;
            }
        }
        f += crate::forces::faces::face_action(law, p.position[i], p.radius[i], width).force;
        let scale = f.norm().max(1e-12);
        assert!(
            (f - p.force[i]).norm() <= 1e-9 * scale,
            "particle {i}: {:?} vs {:?}",
            p.force[i],
            f
        );
    }
}

#[test]
fn relaxation_converges_and_reports_the_step_limit_otherwise() {
    let m = Material::fly_ash();
    // A column of three particles on the bottom, loaded from above: the pair forces carry the
    // load, so the unbalanced force can vanish relative to them.
    let r = 5e-6;
    let positions: Vec<V2> =
        (0..3).map(|k| V2::new(0.1e-3, r + 1.4e-6 + k as f64 * (2.0 * r + 1.4e-6))).collect();
    let mut e = Engine::new(
        &positions,
        &[r; 3],
        0.2e-3,
        &m,
        options(&["interparticle", "faces", "damping"]),
    )
    .unwrap();
    e.set_external_forces(&[V2::zeros(), V2::zeros(), V2::new(0.0, -1e-7)]).unwrap();
    let opts = RelaxOptions {
        displacement_tolerance: 1e-14,
        force_tolerance: 1e-6,
        max_steps: 400_000,
        ..Default::default()
    };
    let short = relax(&mut e, RelaxOptions { max_steps: 10, ..opts }).unwrap();
    assert_eq!(short.outcome, RelaxOutcome::StepLimit);
    assert_eq!(short.steps, 10);
    let report = relax(&mut e, opts).unwrap();
    assert_eq!(report.outcome, RelaxOutcome::Converged, "{report:?}");
    assert!(report.displacement < 1e-14 && report.force_ratio < 1e-6);
    assert_eq!(report.displacement, e.last_step_displacement());
    // Converged means balanced: each gap is where the parabola carries the load.
    let law = e.law();
    let position = e.in_input_order(&e.particles().position);
    let gap = (position[2] - position[1]).norm() - 2.0 * r;
    let (a_ps, f_ps) = law.parabola_vertex(r);
    let expected = a_ps - ((f_ps + 1e-7) / law.f_p()).sqrt();
    assert!((gap / expected - 1.0).abs() < 1e-4, "gap {gap:e} vs {expected:e}");
}

#[test]
fn relaxation_of_a_packing_stops_at_the_step_limit_and_says_so() {
    let m = Material::fly_ash();
    let (positions, radii, width) = small_packing(4);
    let mut e =
        Engine::new(&positions, &radii, width, &m, options(&["interparticle", "faces", "damping"]))
            .unwrap();
    let report = relax(&mut e, RelaxOptions { max_steps: 500, ..Default::default() }).unwrap();
    assert_eq!(report.outcome, RelaxOutcome::StepLimit);
    assert_eq!((report.steps, e.stats().steps), (500, 500));
    assert!(report.force_ratio.is_finite() && report.displacement > 0.0);
    // Relative to the initial repulsions of the generated gaps, the imbalance soon vanishes,
    // while relative to the current (attractive, pN) pair forces it stays of order one.
    let initial = RelaxOptions {
        displacement_tolerance: 1.0,
        force_tolerance: 1e-3,
        max_steps: 50_000,
        force_reference: crate::solver::relax::ForceReference::Initial,
        ..Default::default()
    };
    let mut fresh =
        Engine::new(&positions, &radii, width, &m, options(&["interparticle", "faces", "damping"]))
            .unwrap();
    let start = fresh.max_pair_force();
    let report = relax(&mut fresh, initial).unwrap();
    assert_eq!(report.outcome, RelaxOutcome::Converged, "{report:?}");
    assert!(
        (report.force_ratio - fresh.max_unbalanced_force() / start).abs()
            <= 1e-12 * report.force_ratio
    );
}

#[test]
fn a_runaway_particle_stops_the_run_and_keeps_the_last_state() {
    let m = Material::fly_ash();
    let (positions, radii, width) = small_packing(6);
    let mut e =
        Engine::new(&positions, &radii, width, &m, options(&["interparticle", "faces", "damping"]))
            .unwrap();
    e.step_n(5).unwrap();
    let mut load = vec![V2::zeros(); positions.len()];
    load[7] = V2::new(0.0, 1e3);
    e.set_external_forces(&load).unwrap();
    let before = e.particles().position.clone();
    let err = e.step().unwrap_err();
    match err {
        Error::Simulation { particle, step, ref quantity, .. } => {
            assert_eq!(particle, Some(7));
            assert_eq!(step, Some(6));
            assert_eq!(quantity, "displacement");
        }
        other => panic!("unexpected {other:?}"),
    }
    assert_eq!(e.particles().position, before);
    assert_eq!(e.stats().steps, 5);
}

#[test]
fn bad_options_are_rejected_with_the_parameter_name() {
    let m = Material::fly_ash();
    let p = [V2::new(1e-5, 1e-5)];
    let check = |opts: EngineOptions, name: &str| match Engine::new(&p, &[4e-6], 1e-3, &m, opts) {
        Err(Error::InvalidInput { parameter, .. }) => assert_eq!(parameter, name),
        _ => panic!("{name} accepted"),
    };
    check(EngineOptions { beta: 0.0, ..Default::default() }, "beta");
    check(EngineOptions { beta: 1.5, ..Default::default() }, "beta");
    check(EngineOptions { damping: -1.0, ..Default::default() }, "damping");
    check(EngineOptions { threads: Some(0), ..Default::default() }, "threads");
    check(EngineOptions { skin: Some(0.0), ..Default::default() }, "skin");
    assert!(matches!(Effects::from_names(&["wind"]), Err(Error::InvalidInput { .. })));
    assert!(matches!(
        Engine::new(&[], &[], 1e-3, &m, EngineOptions::default()),
        Err(Error::InvalidInput { .. })
    ));
    assert!(matches!(
        Engine::new(&p, &[4e-6], 0.0, &m, EngineOptions::default()),
        Err(Error::InvalidInput { .. })
    ));
}

#[test]
fn a_lone_particle_on_the_bottom_relaxes_against_its_face_force() {
    // No pair force to relate the unbalanced force to: the largest face force is the reference.
    let m = Material::fly_ash();
    let r = 5e-6;
    let opts = options(&["faces", "gravity", "damping"]);
    let mut e = Engine::new(&[V2::new(0.2e-3, r + 1.0e-6)], &[r], 0.4e-3, &m, opts).unwrap();
    let report = relax(
        &mut e,
        RelaxOptions {
            displacement_tolerance: 1e-12,
            force_tolerance: 1e-3,
            max_steps: 200_000,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(report.outcome, RelaxOutcome::Converged, "{report:?}");
    assert!(e.max_face_force() > 0.0 && report.force_ratio < 1e-3);
}
