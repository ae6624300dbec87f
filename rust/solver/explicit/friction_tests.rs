//! Friction in the engine: the analytic cases of a disk on a face and a pressed pair, the energy
//! balance, the time step, determinism over threads and restarts, and nothing when mu = 0.

use super::*;
use crate::forces::friction::TANGENTIAL_MODE_FACTOR;
use crate::restart::{Reader, Writer};
use crate::solver::scenes::random_packing;

fn options(effects: &[&str]) -> EngineOptions {
    EngineOptions { effects: Effects::from_names(effects).unwrap(), ..Default::default() }
}

fn frictional(mu: f64) -> Material {
    Material { friction: mu, ..Material::fly_ash() }
}

/// The gap (m) where the law at effective radius `r_eff` repels with `load` (N): bisection on
/// the parabola, where the force falls monotonically with the overlap.
fn gap_repelling(law: &InterparticleLaw, r_eff: f64, load: f64) -> f64 {
    let (mut lo, mut hi) = (law.transition() - 1e-6, law.transition());
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if -law.force(mid, r_eff).0 > load {
            lo = mid
        } else {
            hi = mid
        }
    }
    0.5 * (lo + hi)
}

/// A disk of radius `r` pressed onto the bottom face by `load` (N), at rest at the depth where
/// the face carries it, with no damping.
fn disk_on_the_bottom(mu: f64, r: f64, load: f64) -> Engine {
    let m = frictional(mu);
    let law = InterparticleLaw::new(&m).unwrap();
    let y = r + gap_repelling(&law, 2.0 * r, load);
    let mut e = Engine::new(&[V2::new(0.5e-3, y)], &[r], 1e-3, &m, options(&["faces"])).unwrap();
    e.set_external_forces(&[V2::new(0.0, -load)]).unwrap();
    e
}

#[test]
fn a_disk_launched_sliding_ends_rolling_at_five_sevenths_of_its_speed() {
    // A light load and a fast launch: the disk slides over several periods of its tangential
    // spring, and far beyond the spring's elastic slip mu F / k_t.
    let (r, load, v0) = (5e-6, 1e-9, 0.1);
    let mut e = disk_on_the_bottom(0.3, r, load);
    e.set_velocities(&[V2::new(v0, 0.0)]).unwrap();
    // Sliding decelerates at mu F / m until v = w R; rolling then needs no friction.
    let mass = e.particles().mass[0];
    let sliding_time = (2.0 / 7.0) * v0 / (0.3 * load / mass);
    while e.time() < 3.0 * sliding_time {
        e.step().unwrap();
    }
    let (mut v_mean, mut rolling_mean, mut samples) = (0.0, 0.0, 0.0);
    let end = e.time() + 3.0 * sliding_time;
    while e.time() < end {
        e.step().unwrap();
        v_mean += e.particles().velocity[0].x;
        // Counter-clockwise spin is positive: rolling to +x turns clockwise, w R = -v.
        rolling_mean += -e.spins().unwrap()[0] * r;
        samples += 1.0;
    }
    let (v, w_r) = (v_mean / samples, rolling_mean / samples);
    // Sliding turned 2/7 of the launch energy into heat (the spring's residue aside).
    let lost = e.energy().dissipated / (0.5 * mass * v0 * v0);
    assert!((lost - 2.0 / 7.0).abs() < 5e-3, "dissipated {lost} of the launch energy");
    eprintln!("rolling: v/v0 = {}, wR/v = {}", v / v0, w_r / v);
    assert!((v / v0 - 5.0 / 7.0).abs() < 5e-3, "v / v0 = {}", v / v0);
    assert!((w_r / v - 1.0).abs() < 5e-3, "w R / v = {}", w_r / v);
    // Without friction it keeps sliding at v0 and never turns.
    let mut e = disk_on_the_bottom(0.0, r, load);
    e.set_velocities(&[V2::new(v0, 0.0)]).unwrap();
    e.step_n(1000).unwrap();
    assert_eq!(e.particles().velocity[0].x, v0);
    assert!(e.spins().is_none());
}

/// Two equal disks pressed together along x by `load` and pushed apart along y by `push` (N,
/// opposite on each, at the centres); returns (the largest |tangential force| / Coulomb's limit
/// of the contact, the slip accumulated at it, m, and the elastic slip mu F / k_t, m).
fn pressed_pair(push_over_limit: f64) -> (f64, f64, f64) {
    // A light load: the window below spans several periods of the contact's tangential spring
    // while the couple of the pushes turns the pair by only a few mrad.
    let (mu, r, load) = (0.3, 5e-6, 1e-13);
    let m = frictional(mu);
    let law = InterparticleLaw::new(&m).unwrap();
    let r_eff = r; // 2 r r / (r + r)
    let gap = gap_repelling(&law, r_eff, load);
    let positions = [V2::new(0.2e-3, 0.1e-3), V2::new(0.2e-3 + 2.0 * r + gap, 0.1e-3)];
    let mut e = Engine::new(&positions, &[r, r], 0.4e-3, &m, options(&["interparticle"])).unwrap();
    // Rolling together needs the contact to carry push / 3.5 (see TANGENTIAL_MODE_FACTOR), so
    // the pair sticks below push = 3.5 mu F and slides above.
    let push = push_over_limit * TANGENTIAL_MODE_FACTOR * mu * load;
    e.set_external_forces(&[V2::new(load, -push), V2::new(-load, push)]).unwrap();
    let k_t = m.tangential_stiffness_ratio * law.force(gap, r_eff).1.abs();
    let elastic = mu * load / k_t;
    let period = 2.0
        * std::f64::consts::PI
        * (m.particle_mass(r) / (2.0 * TANGENTIAL_MODE_FACTOR * k_t)).sqrt();
    let (mut slip, mut largest) = (0.0, 0.0_f64);
    while e.time() < 5.0 * period {
        e.step().unwrap();
        let p = e.particles();
        let d = p.position[1] - p.position[0];
        let t = V2::new(-d.y, d.x) / d.norm();
        let w = e.spins().unwrap();
        let rate = (p.velocity[1] - p.velocity[0]).dot(&t) - w[0] * r - w[1] * r;
        slip += rate * e.dt_previous.unwrap();
        let limit = mu * -law.force(d.norm() - 2.0 * r, r_eff).0;
        largest = largest.max(e.friction.as_ref().unwrap().pair_history[0].abs() / limit);
    }
    (largest, slip, elastic)
}

#[test]
fn a_pressed_pair_sticks_below_coulombs_limit_and_slides_above_it() {
    // A load applied at once overshoots its static share by up to 2x, so 0.3 of the limit.
    let (ratio, slip, elastic) = pressed_pair(0.3);
    eprintln!("stick: |f_t| / limit = {ratio}, slip {slip:e} m, elastic {elastic:e} m");
    assert!(ratio < 0.7 && ratio > 0.2, "sticks: largest |f_t| / limit = {ratio}");
    assert!(slip.abs() <= 2.0 * elastic, "no slip beyond the spring: {slip:e} vs {elastic:e}");
    let (ratio, slip, elastic) = pressed_pair(2.0);
    eprintln!("slide: |f_t| / limit = {ratio}, slip {slip:e} m, elastic {elastic:e} m");
    assert!((ratio - 1.0).abs() < 1e-12, "slides at the limit: {ratio}");
    assert!(slip.abs() > 10.0 * elastic, "slides: {slip:e} vs elastic {elastic:e}");
}

fn packing_engine(mu: f64, effects: &[&str], threads: usize, seed: u64) -> Engine {
    let p = random_packing(0.6e-3, 0.2e-3, 0.0, 4e-6, 32e-6, 0.5, 0.5e-6, seed).unwrap();
    let opts = EngineOptions { threads: Some(threads), ..options(effects) };
    Engine::new(&p.positions, &p.radii, p.width, &frictional(mu), opts).unwrap()
}

fn mechanical(e: &Engine) -> f64 {
    let en = e.energy();
    en.kinetic + en.potential
}

#[test]
fn with_no_load_and_no_damping_friction_never_raises_the_energy() {
    // The packing's overlaps press its contacts and its disks spin; friction only takes energy out.
    let mut e = packing_engine(0.5, &["interparticle", "faces"], 1, 4);
    let n = e.particles().len();
    let spins: Vec<f64> = (0..n).map(|i| if i % 2 == 0 { 2e3 } else { -3e3 }).collect();
    e.set_spins(&spins).unwrap();
    let start = mechanical(&e);
    let mut previous = start;
    let mut rises: f64 = 0.0;
    for _ in 0..300 {
        e.step_n(10).unwrap();
        let now = mechanical(&e);
        rises = rises.max(now - previous);
        previous = now;
    }
    let en = e.energy();
    let lost = start - mechanical(&e);
    eprintln!(
        "friction: lost {lost:e} J of {start:e}, dissipated {:e}, largest rise {rises:e}",
        en.dissipated
    );
    assert!(en.dissipated > 0.01 * start, "friction dissipates: {:e} of {start:e}", en.dissipated);
    // Central differences carry a bounded shadow-energy wobble; it stays far below the losses.
    assert!(rises < 1e-3 * lost, "the energy rose by {rises:e} J between samples");
    // The springs follow their contacts' normal stiffness, so their stored energy is not a state
    // function and the budget closes only roughly here (to 8-10 %, the same at beta 0.1 and
    // 0.025); on a face at constant load it closes exactly (the rolling test).
    let ratio = en.dissipated / lost;
    assert!((ratio - 1.0).abs() < 0.15, "dissipated / lost = {ratio}");
}

#[test]
fn friction_gives_the_same_numbers_on_one_and_two_threads() {
    let run = |threads| {
        let mut e =
            packing_engine(0.3, &["interparticle", "faces", "damping", "gravity"], threads, 11);
        assert!(e.particles().len() >= MIN_PARALLEL_PARTICLES);
        e.step_n(300).unwrap();
        let f = e.friction.clone().unwrap();
        (e.particles().position.clone(), f.spin, f.pair_history, e.energy().dissipated)
    };
    let (one, two) = (run(1), run(2));
    assert!(one.2.iter().any(|&f| f != 0.0), "contacts carry tangential forces");
    assert_eq!(one.0, two.0);
    assert_eq!(one.1, two.1);
    assert_eq!(one.2, two.2);
    assert_eq!(one.3.to_bits(), two.3.to_bits());
}

#[test]
fn a_restart_carries_the_spin_and_the_tangential_history() {
    let effects = ["interparticle", "faces", "damping", "gravity"];
    let mut a = packing_engine(0.3, &effects, 1, 5);
    a.step_n(400).unwrap();
    let mut w = Writer::new();
    a.write_state(&mut w);
    let bytes = w.into_raw();
    let mut b = packing_engine(0.3, &effects, 1, 5);
    b.read_state(&mut Reader::raw(&bytes)).unwrap();
    assert!(b.friction.as_ref().unwrap().pair_history.iter().any(|&f| f != 0.0));
    a.step_n(200).unwrap();
    b.step_n(200).unwrap();
    assert_eq!(a.particles().position, b.particles().position);
    assert_eq!(a.spins(), b.spins());
    // A frictionless engine does not read a frictional state as its own.
    let mut c = packing_engine(0.0, &effects, 1, 5);
    assert!(c.read_state(&mut Reader::raw(&bytes)).is_err());
}

#[test]
fn the_time_step_sees_the_tangential_springs() {
    // A stiffer tangential spring than the normal contact must shorten Eq. 8's step.
    let (r, load) = (5e-6, 1e-7);
    let normal = disk_on_the_bottom(0.3, r, load);
    let m = Material { tangential_stiffness_ratio: 4.0, ..frictional(0.3) };
    let law = InterparticleLaw::new(&m).unwrap();
    let y = r + gap_repelling(&law, 2.0 * r, load);
    let mut stiff =
        Engine::new(&[V2::new(0.5e-3, y)], &[r], 1e-3, &m, options(&["faces"])).unwrap();
    stiff.set_external_forces(&[V2::new(0.0, -load)]).unwrap();
    let k_t = TANGENTIAL_MODE_FACTOR * 4.0 * law.face(y - r, r).1.abs();
    assert!(stiff.max_stiffness() >= k_t * (1.0 - 1e-12), "{} vs {k_t}", stiff.max_stiffness());
    assert!(stiff.dt() < 0.5 * normal.dt(), "{} vs {}", stiff.dt(), normal.dt());
    // and the step it takes keeps a launched disk stable.
    stiff.set_velocities(&[V2::new(1e-3, 0.0)]).unwrap();
    stiff.step_n(5000).unwrap();
    assert!(stiff.particles().velocity[0].x.abs() < 1e-3);
}

#[test]
fn without_friction_the_engine_keeps_no_rotation() {
    let e = packing_engine(0.0, &["interparticle", "faces"], 1, 4);
    assert!(e.friction.is_none() && e.spins().is_none());
    let mut e = packing_engine(0.0, &["interparticle", "faces"], 1, 4);
    assert!(e.set_spins(&vec![1.0; e.particles().len()]).is_err());
}
