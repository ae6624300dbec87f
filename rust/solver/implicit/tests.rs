//! Tests of the implicit scheme (solver::implicit): analytic chains, agreement with the relaxed
//! explicit engine, and a step that cannot converge.

use nalgebra::Vector2;

use super::{Fallback, ImplicitOptions, LinearSolver, Stiffness, Truss};
use crate::drying::{DryingOptions, DryingRun, FrontUpdate};
use crate::error::Error;
use crate::forces::capillary::CapillaryModel;
use crate::forces::InterparticleLaw;
use crate::material::Material;
use crate::solver::explicit::{Effects, Engine, EngineOptions};
use crate::solver::relax::{relax, ForceReference, RelaxOptions, RelaxOutcome};

type V2 = Vector2<f64>;

fn tight() -> ImplicitOptions {
    ImplicitOptions {
        displacement_tolerance: 1e-9,
        force_tolerance: 1e-12,
        max_iterations: 200,
        ..Default::default()
    }
}

fn truss(m: &Material, radii: &[f64], width: f64) -> Truss {
    let law = InterparticleLaw::new(m).unwrap();
    let mut t = Truss::new(
        law,
        radii.to_vec(),
        width,
        1e-3,
        m.surface_tension,
        CapillaryModel::Full,
        Vec::new(),
    );
    t.capillary_on = false;
    t.force_resolution = 0.0; // the analytic cases resolve far below the cutoff step
    t
}

/// The gap (m) where the Eq. 5 parabola of effective radius `r_eff` (m) carries the compressive
/// load `load` (N): -f_p (a - a_pS)^2 + F_pS = -load on the repulsive side.
fn analytic_gap(law: &InterparticleLaw, r_eff: f64, load: f64) -> f64 {
    let (a_ps, f_ps) = law.parabola_vertex(r_eff);
    a_ps - ((f_ps + load) / law.f_p()).sqrt()
}

/// A vertical chain of `radii` standing on the mold bottom, the top one pressed down by `load`
/// (N), solved by `solve(truss, start, loads)` (the positions it returns): the gaps from the
/// bottom up (m), and the force law.
fn chain_gaps(
    radii: &[f64],
    load: f64,
    solve: impl Fn(&Truss, &[V2], &[V2]) -> Vec<V2>,
) -> (Vec<f64>, InterparticleLaw) {
    let m = Material::fly_ash();
    let t = truss(&m, radii, 0.2e-3);
    let mut y = radii[0] + 1.0e-6;
    let mut x0 = vec![V2::new(0.1e-3, y)];
    for k in 1..radii.len() {
        y += radii[k - 1] + radii[k] + 1.0e-6;
        x0.push(V2::new(0.1e-3, y));
    }
    let mut extra = vec![V2::zeros(); radii.len()];
    *extra.last_mut().unwrap() = V2::new(0.0, -load);
    let x = solve(&t, &x0, &extra);
    let mut gaps = vec![x[0].y - radii[0]];
    for k in 1..radii.len() {
        gaps.push((x[k] - x[k - 1]).norm() - radii[k] - radii[k - 1]);
    }
    (gaps, t.law.clone())
}

/// The analytic gaps of that chain: the bottom face acts with R = 2 r, each pair with its
/// effective radius.
fn analytic_chain_gaps(law: &InterparticleLaw, radii: &[f64], load: f64) -> Vec<f64> {
    let mut expected = vec![analytic_gap(law, 2.0 * radii[0], load)];
    for k in 1..radii.len() {
        expected.push(analytic_gap(
            law,
            crate::forces::interparticle::effective_radius(radii[k - 1], radii[k]),
            load,
        ));
    }
    expected
}

#[test]
fn two_and_three_particle_chains_settle_at_the_analytic_gaps() {
    let load = 1e-7;
    for (radii, stiffness, solver) in [
        (vec![5e-6, 7e-6], Stiffness::Secant, LinearSolver::Cg),
        (vec![5e-6, 7e-6, 4e-6], Stiffness::Secant, LinearSolver::Cg),
        (vec![5e-6, 7e-6, 4e-6], Stiffness::Tangent, LinearSolver::Cholesky),
    ] {
        let options = ImplicitOptions { stiffness, linear_solver: solver, ..tight() };
        let (gaps, law) = chain_gaps(&radii, load, |t, x0, extra| {
            t.equilibrium(x0, 0.0, Some(extra), None, &options, 0.0)
                .unwrap()
                .expect("converges")
                .positions
        });
        for (g, e) in gaps.iter().zip(&analytic_chain_gaps(&law, &radii, load)) {
            assert!(
                (g - e).abs() < 1e-13,
                "{radii:?} {stiffness:?}: gap {g:e} m vs analytic {e:e} m"
            );
        }
    }
}

#[test]
fn a_pressed_row_settles_where_the_relaxed_explicit_engine_does() {
    let m = Material::fly_ash();
    let radii = [5e-6, 6e-6, 4.5e-6, 5.5e-6];
    let width = 2.0 * radii.iter().sum::<f64>() + 5.0 * 1.4e-6;
    let mut x = radii[0] + 1.4e-6;
    let mut positions = Vec::new();
    for (k, &r) in radii.iter().enumerate() {
        if k > 0 {
            x += radii[k - 1] + r + 1.4e-6;
        }
        positions.push(V2::new(x, r + 1.2e-6));
    }
    let loads: Vec<V2> = radii.iter().map(|&r| V2::new(0.0, -0.02 * r)).collect(); // 1e-7 N scale
    let opts = EngineOptions {
        effects: Effects { interparticle: true, faces: true, damping: true, ..Default::default() },
        damping: 2e6,
        beta: 0.2,
        ..Default::default()
    };
    let mut e = Engine::new(&positions, &radii, width, &m, opts).unwrap();
    e.set_external_forces(&loads).unwrap();
    let report = relax(
        &mut e,
        RelaxOptions {
            displacement_tolerance: 1e-16,
            force_tolerance: 1e-9,
            max_steps: 400_000,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(report.outcome, RelaxOutcome::Converged, "{report:?}");
    let explicit = e.in_input_order(&e.particles().position);
    let t = truss(&m, &radii, width);
    let eq = t
        .equilibrium(&positions, 0.0, Some(&loads), None, &tight(), 0.0)
        .unwrap()
        .expect("converges");
    let apart = crate::particles::max_displacement(&explicit, &eq.positions);
    let moved = crate::particles::max_displacement(&explicit, &positions);
    assert!(moved > 1e-8, "the loads moved the row ({moved:e} m)");
    assert!(apart < 1e-9, "implicit and relaxed explicit states {apart:e} m apart");
}

/// A random packing of 4-32 um particles (`width` x `height` m, `seed`) in an engine with the
/// forces of a drying run without gravity, with its material, packing and options.
fn small_engine(
    width: f64,
    height: f64,
    seed: u64,
) -> (Engine, Material, crate::solver::scenes::Packing, EngineOptions) {
    let m = Material::fly_ash();
    let p =
        crate::solver::scenes::random_packing(width, height, 0.0, 4e-6, 32e-6, 0.5, 0.5e-6, seed)
            .unwrap();
    let options = EngineOptions {
        effects: Effects {
            interparticle: true,
            faces: true,
            damping: true,
            capillary: true,
            ..Default::default()
        },
        ..Default::default()
    };
    let engine = Engine::new(&p.positions, &p.radii, p.width, &m, options.clone()).unwrap();
    (engine, m, p, options)
}

/// A fast pressure ramp to `p_max` (Pa) on a specimen of `height` (m), rows every `curve_every` Pa.
fn small_drying(height: f64, p_max: f64, curve_every: f64) -> DryingOptions {
    DryingOptions {
        rate: 1e8,
        p_max,
        front_update: FrontUpdate::EveryKSteps(10),
        capillary: CapillaryModel::Full,
        curve_every,
        record_at: vec![0.0],
        height,
        film: 0.0,
        programme: Default::default(),
    }
}

#[test]
fn a_step_that_cannot_converge_names_the_pressure_and_keeps_the_results() {
    for fallback in [Fallback::None, Fallback::Fire] {
        a_step_that_cannot_converge(fallback);
    }
}

fn a_step_that_cannot_converge(fallback: Fallback) {
    let (engine, m, _, _) = small_engine(0.15e-3, 0.08e-3, 5);
    let drying = small_drying(0.08e-3, 100e3, 250.0);
    // One iteration per attempt (and one FIRE step where the fallback is on) and no room to
    // halve: the first step must fail.
    let implicit = ImplicitOptions {
        max_iterations: 1,
        min_increment: 500.0,
        force_tolerance: 1e-14,
        fallback,
        fallback_steps: 1,
        ..Default::default()
    };
    let mut run = DryingRun::new_implicit(engine, &m, drying, implicit).unwrap();
    let err = run.advance(1000).unwrap_err();
    let Error::Simulation { quantity, message, .. } = &err else { panic!("{err:?}") };
    assert_eq!(quantity, "implicit equilibrium");
    assert!(message.contains("500 Pa") && message.contains("unbalanced force"), "{message}");
    assert_eq!(run.take_rows().len(), 1, "the p = 0 row is kept");
    assert_eq!(run.take_snapshots().len(), 1, "the p = 0 snapshot is kept");
    assert!(run.end().is_none());
}

#[test]
fn the_fire_fallback_settles_chains_at_the_analytic_gaps() {
    let load = 1e-7;
    let options = ImplicitOptions { displacement_floor: 1e-16, ..tight() };
    for radii in [vec![5e-6, 7e-6], vec![5e-6, 7e-6, 4e-6]] {
        let (gaps, law) = chain_gaps(&radii, load, |t, x0, extra| {
            let eq = t
                .fire_equilibrium(x0, 0.0, Some(extra), None, &options, 0.0, 200_000)
                .unwrap()
                .expect("FIRE converges");
            assert!(eq.fire_steps > 0);
            eq.positions
        });
        for (g, e) in gaps.iter().zip(&analytic_chain_gaps(&law, &radii, load)) {
            assert!((g - e).abs() < 1e-12, "{radii:?}: gap {g:e} m vs analytic {e:e} m");
        }
    }
}

/// A small drying scene whose truss iteration is cut to a few iterations, so that the FIRE
/// fallback has to solve the steps.
fn fallback_scene(
    fallback: Fallback,
) -> (DryingRun, Material, crate::solver::scenes::Packing, EngineOptions) {
    let (engine, m, p, options) = small_engine(0.12e-3, 0.06e-3, 3);
    let drying = small_drying(0.06e-3, 8e3, 500.0);
    let implicit = ImplicitOptions {
        max_iterations: 3,
        increment: 1000.0,
        min_increment: 250.0,
        adaptive: false,
        fallback,
        // The paper's reference (the largest member force now), so the balance check below
        // needs no floor from the unrelaxed start.
        force_reference: ForceReference::Current,
        ..Default::default()
    };
    (DryingRun::new_implicit(engine, &m, drying, implicit).unwrap(), m, p, options)
}

#[test]
fn steps_the_truss_cannot_solve_are_solved_by_fire_and_balance_in_the_explicit_engine() {
    let (mut without, ..) = fallback_scene(Fallback::None);
    let err = without.advance(100_000).unwrap_err();
    assert!(matches!(err, Error::Simulation { .. }), "{err:?}");

    let (mut run, m, packing, options) = fallback_scene(Fallback::Fire);
    assert!(run.advance(10_000_000).unwrap(), "the run reaches its end");
    assert_eq!(run.pressure(), 8e3);
    let fire = run.implicit().unwrap().step_fire_steps().to_vec();
    assert_eq!(fire.len(), 8, "one converged step per kPa: {fire:?}");
    assert!(fire.iter().any(|&s| s > 0), "the fallback solved some steps: {fire:?}");
    // Independent of the truss's own residual: the explicit engine's forces at the recorded
    // state, with the front's capillary forces as external loads, balance to the criterion.
    let positions = run.current_positions();
    let forces = run.front().unwrap().forces.clone();
    let mut engine = Engine::new(&positions, &packing.radii, packing.width, &m, options).unwrap();
    engine.set_external_forces(&forces).unwrap();
    let truss = run.implicit().unwrap().truss();
    let reference = engine.max_pair_force().max(truss.largest_member_force(&positions));
    let unbalanced = engine.max_unbalanced_force();
    let tolerance = ImplicitOptions::default().force_tolerance;
    assert!(
        unbalanced <= 1.01 * tolerance * reference + truss.force_resolution(),
        "unbalanced {unbalanced:e} N, reference {reference:e} N"
    );
}

#[test]
fn the_front_from_the_truss_near_pairs_is_the_front_without_them_bit_for_bit() {
    // A packing drifted since its truss list was built, each particle up to the FIRE fallback's
    // rebuild limit (half the skin): every pair closer than the listed gap is listed, and where
    // the grown disks reach less far the front from the listed pairs is the cell scan's.
    let m = Material::fly_ash();
    let p = crate::solver::scenes::random_packing(0.3e-3, 0.2e-3, 0.0, 4e-6, 32e-6, 0.5, 0.5e-6, 9)
        .unwrap();
    let law = InterparticleLaw::new(&m).unwrap();
    let t = Truss::new(
        law,
        p.radii.clone(),
        p.width,
        p.height,
        m.surface_tension,
        CapillaryModel::Full,
        Vec::new(),
    );
    let reach = super::TRUST_FRACTION_OF_RADIUS * t.r_min();
    let listed = super::listed::Listed::new(t.neighbors(&p.positions, 2.0 * reach));
    let mut rng = crate::rng::Rng::new(17);
    let x: Vec<V2> = p
        .positions
        .iter()
        .map(|c| {
            let (angle, length) = (rng.uniform() * std::f64::consts::TAU, rng.uniform() * reach);
            c + V2::new(angle.cos(), angle.sin()) * length
        })
        .collect();
    let near = listed.near_pairs(&x);
    assert!(near.gap >= t.law.cutoff() * (1.0 - 1e-9), "gap {:e} m", near.gap);
    let pairs: std::collections::HashSet<(u32, u32)> = near.pairs.iter().copied().collect();
    let mut close = 0;
    for i in 0..x.len() {
        for j in i + 1..x.len() {
            if (x[j] - x[i]).norm() - p.radii[i] - p.radii[j] < near.gap {
                assert!(pairs.contains(&(i as u32, j as u32)), "pair {i}, {j} missing");
                close += 1;
            }
        }
    }
    assert!(close > x.len(), "{close} close pairs");
    // Half the pairs only: where the shortcut applies the front reads them (and differs). (The
    // listed gap here is about 6.0 um, the cutoff 6 um: used from 48.5 kPa, 4 gamma / p < gap.)
    let half = crate::front::NearPairs { pairs: &near.pairs[..near.pairs.len() / 2], ..near };
    let (mut used, mut read) = (0, 0);
    for kpa in [8.0, 20.0, 40.0, 60.0, 100.0, 200.0] {
        let pressure = kpa * 1e3;
        used += usize::from(crate::front::reaches_less_far(
            2.0 * m.surface_tension / pressure,
            near.gap,
        ));
        let a = format!("{:?}", t.front_at(&x, pressure, None, None).unwrap().unwrap());
        let b = format!("{:?}", t.front_at(&x, pressure, None, Some(near)).unwrap().unwrap());
        assert_eq!(a, b, "{kpa} kPa");
        let c = format!("{:?}", t.front_at(&x, pressure, None, Some(half)).unwrap().unwrap());
        read += usize::from(c != a);
    }
    assert!(used >= 2 && read == used, "the pairs were used at {used} pressures, read at {read}");
}
