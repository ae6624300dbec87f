//! Analytic and degenerate cases of the exact front, built with exact numbers.

use std::f64::consts::PI;

use super::*;
use proptest::prelude::*;

const GAMMA: f64 = 0.07275;

fn v(x: f64, y: f64) -> V2 {
    V2::new(x, y)
}

fn front(pos: &[V2], radii: &[f64], w: f64, h: f64, p: f64) -> Front {
    evaluate(pos, radii, w, h, p, None)
}

fn front_after(pos: &[V2], radii: &[f64], w: f64, h: f64, p: f64, prev: &Front) -> Front {
    evaluate(pos, radii, w, h, p, Some(prev))
}

/// The front, checked bit for bit against the reference construction (every circle and loop
/// built, no cull): the degenerate cases of these tests (tangency, triple points, coincident
/// circles, crossing menisci) must not make the walk on demand differ from it.
fn evaluate(pos: &[V2], radii: &[f64], w: f64, h: f64, p: f64, prev: Option<&Front>) -> Front {
    let input = FrontInput { positions: pos, radii, width: w, height: h, near_pairs: None };
    let f = compute(&input, p, GAMMA, CapillaryModel::Full, prev).expect("valid input");
    let reference =
        compute_with(&input, p, GAMMA, CapillaryModel::Full, prev, Cull::Off, Walk::All)
            .expect("valid input");
    assert_eq!(
        format!("{f:?}"),
        format!("{reference:?}"),
        "walk on demand against the reference at {p} Pa"
    );
    f
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()).max(f64::MIN_POSITIVE)
}

fn disk_area(radii: &[f64]) -> f64 {
    radii.iter().map(|r| PI * r * r).sum()
}

/// Water the probe cannot reach in the two bottom corners of the mold.
fn corner_water(r: f64) -> f64 {
    2.0 * (1.0 - PI / 4.0) * r * r
}

#[test]
fn rim_limit_is_one_arc_through_both_rim_corners_with_the_exact_sag() {
    let (w, h) = (2.0e-3, 0.2e-3);
    let r = 5.0e-3; // r > W/2, sag below H
    let p = 2.0 * GAMMA / r;
    let f = front(&[], &[], w, h, p);
    assert_eq!(f.menisci.len(), 1);
    let m = f.menisci[0];
    let mut solids = m.solids;
    solids.sort();
    assert_eq!(solids, [Solid::LeftRim, Solid::RightRim]);
    let sag = r - (r * r - w * w / 4.0).sqrt();
    // Lowest point of the arc.
    assert!(close(m.centre.y - m.radius, h - sag, 1e-12));
    assert!(close(m.centre.x, w / 2.0, 1e-12));
    let alpha = (w / (2.0 * r)).asin();
    let segment = r * r * (alpha - alpha.sin() * alpha.cos());
    assert!(close(f.air_area, segment, 1e-10), "{} vs {segment}", f.air_area);
    assert!(close(f.water_area, w * h - segment, 1e-12));
    assert!(!f.reached_bottom);
    assert!(close(f.water_loss(1000.0), 1000.0 * segment / w, 1e-10));
}

#[test]
fn film_drains_continuously_from_zero_pressure() {
    let (w, h) = (1.0e-3, 0.5e-3);
    let mut last = 0.0;
    for k in 1..40 {
        let p = 1.0 * k as f64; // Pa: r from 0.15 m to 3.6 mm, all > W/2
        let f = front(&[], &[], w, h, p);
        assert!(f.air_area > last);
        assert!(f.air_area < 1e-3 * w * h + 2e-3 * w * h * k as f64);
        last = f.air_area;
    }
}

#[test]
fn empty_mold_below_half_width_drains_to_the_bottom_corners() {
    let (w, h) = (1.0e-3, 0.4e-3);
    let r = 0.1e-3;
    let f = front(&[], &[], w, h, 2.0 * GAMMA / r);
    assert!(f.reached_bottom);
    assert!(close(f.water_area, corner_water(r), 1e-9), "{} vs {}", f.water_area, corner_water(r));
    let mut kinds: Vec<[Solid; 2]> = f
        .menisci
        .iter()
        .map(|m| {
            let mut s = m.solids;
            s.sort();
            s
        })
        .collect();
    kinds.sort();
    assert_eq!(kinds, vec![[Solid::LeftFace, Solid::Bottom], [Solid::RightFace, Solid::Bottom]]);
}

/// Two particles each touching a face with one throat of width `gap` between them.
fn pair_throat(gap: f64) -> (Vec<V2>, Vec<f64>, f64, f64) {
    let rad = 1.0e-4;
    let w = 4.0 * rad + gap;
    let y = 1.5e-4;
    (vec![v(rad, y), v(w - rad, y)], vec![rad, rad], w, 4.0e-4)
}

#[test]
fn a_pair_throat_opens_exactly_at_four_gamma_over_gap() {
    let gap = 2.0e-5;
    let (pos, radii, w, h) = pair_throat(gap);
    let p_entry = 4.0 * GAMMA / gap;
    let below = front(&pos, &radii, w, h, p_entry * (1.0 - 1e-9));
    let above = front(&pos, &radii, w, h, p_entry * (1.0 + 1e-9));
    assert!(!below.reached_bottom);
    assert!(above.reached_bottom);
    assert!(above.air_area > below.air_area + 0.5 * (w * 1.0e-4));
    assert!(close(below.next_entry_pressure().unwrap(), p_entry, 1e-12));
    let events = front_after(&pos, &radii, w, h, p_entry * (1.0 + 1e-9), &below).entry_events;
    assert_eq!(events.len(), 1, "{events:?}");
    assert_eq!(events[0].throat, [Solid::Particle(0), Solid::Particle(1)]);
    assert!(close(events[0].pressure, p_entry, 1e-8));
    assert!(close(events[0].position.x, w / 2.0, 1e-12));
}

#[test]
fn exact_tangency_keeps_the_throat_closed() {
    // Dyadic numbers: gap = 0.5, r = 2 gamma / p = 0.25 exactly, d = rho_1 + rho_2 = 1 exactly.
    let pos = vec![v(0.25, 0.5), v(1.25, 0.5)];
    let radii = vec![0.25, 0.25];
    let input =
        FrontInput { positions: &pos, radii: &radii, width: 1.5, height: 2.0, near_pairs: None };
    let at = compute(&input, 1.0, 0.125, CapillaryModel::Full, None).unwrap();
    let past = compute(&input, 1.0 + 1e-12, 0.125, CapillaryModel::Full, None).unwrap();
    for (f, p) in [(&at, 1.0), (&past, 1.0 + 1e-12)] {
        let reference =
            compute_with(&input, p, 0.125, CapillaryModel::Full, None, Cull::Off, Walk::All)
                .unwrap();
        assert_eq!(
            format!("{f:?}"),
            format!("{reference:?}"),
            "walk on demand against the reference at {p} Pa"
        );
    }
    assert!(!at.reached_bottom);
    assert!(past.reached_bottom);
    assert!(at.air_area.is_finite() && at.water_area > 0.5);
}

#[test]
fn a_particle_face_throat_opens_exactly_at_four_gamma_over_gap() {
    let rad = 1.0e-4;
    let gap = 3.0e-5;
    let w = 2.0 * rad + gap;
    let pos = vec![v(rad, 1.5e-4)];
    let radii = vec![rad];
    let p_entry = 4.0 * GAMMA / gap;
    let below = front(&pos, &radii, w, 4.0e-4, p_entry * (1.0 - 1e-9));
    let above = front(&pos, &radii, w, 4.0e-4, p_entry * (1.0 + 1e-9));
    assert!(!below.reached_bottom && above.reached_bottom);
    assert!(close(below.next_entry_pressure().unwrap(), p_entry, 1e-12));
    let events = front_after(&pos, &radii, w, 4.0e-4, p_entry * (1.0 + 1e-9), &below).entry_events;
    assert_eq!(events.len(), 1);
    assert_eq!(events[0].throat, [Solid::Particle(0), Solid::RightFace]);
}

#[test]
fn complete_drainage_when_the_probe_is_smaller_than_every_gap() {
    let pos = vec![v(2.0e-4, 1.0e-4), v(5.0e-4, 2.0e-4), v(8.0e-4, 1.2e-4)];
    let radii = vec![5.0e-5, 8.0e-5, 6.0e-5];
    let (w, h) = (1.0e-3, 4.0e-4);
    let r = 1.0e-5;
    let f = front(&pos, &radii, w, h, 2.0 * GAMMA / r);
    assert!(f.reached_bottom);
    assert_eq!(f.islands, vec![vec![0], vec![1], vec![2]]);
    assert!(f.pockets.is_empty());
    assert!(close(f.water_area, corner_water(r), 1e-6), "{} vs {}", f.water_area, corner_water(r));
    assert!(close(f.solid_area, disk_area(&radii), 1e-12));
    for force in &f.forces {
        assert!(force.norm() < 1e-18, "{force:?}");
    }
    assert_eq!(f.dry_arcs.len(), 3);
}

#[test]
fn force_on_a_particle_between_the_faces_matches_the_closed_form() {
    // The particle touches both faces (W = 2R); menisci join it to the faces below the rim.
    let rad = 1.0e-4;
    let w = 2.0 * rad;
    let pos = vec![v(rad, 1.0e-4)];
    let radii = vec![rad];
    let r = 2.0e-5;
    let p = 2.0 * GAMMA / r;
    // Balanced: the only loaded arc of its body sets the body's depth, so it gets the cap force.
    for (model, full) in [
        (CapillaryModel::Full, true),
        (CapillaryModel::PressureOnly, false),
        (CapillaryModel::Balanced, true),
    ] {
        let input = FrontInput {
            positions: &pos,
            radii: &radii,
            width: w,
            height: 4.0e-4,
            near_pairs: None,
        };
        let f = compute(&input, p, GAMMA, model, None).unwrap();
        assert_eq!(f.dry_arcs.len(), 1);
        let s = (rad - r) / (rad + r); // sin(psi)
        let expected = if full {
            PI * rad * s * s * (p * rad + 2.0 * GAMMA)
        } else {
            p * PI * rad * rad * s * s
        };
        assert!(close(f.forces[0].y, -expected, 1e-10), "{} vs {}", f.forces[0].y, -expected);
        assert!(f.forces[0].x.abs() < 1e-12 * expected);
        assert_eq!(f.menisci.len(), 2);
    }
}

#[test]
fn coincident_and_contained_particles_change_nothing() {
    let (w, h) = (1.0e-3, 4.0e-4);
    let base_pos = vec![v(3.0e-4, 2.0e-4), v(5.5e-4, 2.4e-4)];
    let base_r = vec![1.0e-4, 1.2e-4];
    let p = 2.0e3;
    let base = front(&base_pos, &base_r, w, h, p);
    let mut pos = base_pos.clone();
    let mut radii = base_r.clone();
    pos.push(base_pos[0]); // coincident twin
    radii.push(base_r[0]);
    pos.push(v(5.6e-4, 2.3e-4)); // contained in particle 1
    radii.push(0.5e-4);
    let f = front(&pos, &radii, w, h, p);
    assert!(close(f.air_area, base.air_area, 1e-12));
    assert_eq!(f.menisci.len(), base.menisci.len());
    assert!(close(f.forces[0].y + f.forces[2].y, base.forces[0].y, 1e-12));
    assert!(f.forces[3].norm() == 0.0);
}

#[test]
fn a_ruptured_bridge_counts_its_crossing_menisci_once() {
    // Two particles floating in air, bridged by water until their gap reaches 2r.
    let (w, h) = (1.0e-3, 5.0e-4);
    let rad = 8.0e-5;
    let r = 1.0e-5;
    let p = 2.0 * GAMMA / r;
    let mut pockets = Vec::new();
    for fraction in [0.9, 0.95, 0.99, 0.999, 0.999999, 1.000001, 1.01] {
        let gap = 2.0 * r * fraction;
        let pos = vec![v(5.0e-4 - rad - gap / 2.0, 2.5e-4), v(5.0e-4 + rad + gap / 2.0, 2.5e-4)];
        let f = front(&pos, &[rad, rad], w, h, p);
        assert_eq!(f.islands.len(), if fraction > 1.0 { 2 } else { 1 });
        let pocket: f64 = f.pockets.iter().map(|q| q.water_area).sum();
        assert!(
            close(f.water_area, corner_water(r) + pocket, 1e-6),
            "{} vs {}",
            f.water_area,
            corner_water(r) + pocket
        );
        pockets.push(pocket);
    }
    // The bridge water shrinks to nothing as the menisci cross (no jump at rupture).
    assert!(pockets.windows(2).all(|x| x[1] <= x[0]), "{pockets:?}");
    assert!(pockets[0] > 1e-3 * r * r);
    assert!(pockets[4] < 1e-4 * pockets[0], "{pockets:?}");
    assert_eq!(pockets[5], 0.0);
}

#[test]
fn tangent_and_triple_points_do_not_break_the_front() {
    let (w, h) = (1.0e-3, 4.0e-4);
    let r = 2.0e-5;
    let p = 2.0 * GAMMA / r;
    // Three particles whose grown circles pass through one point (a probe tangent to all three).
    let centre = v(5.0e-4, 2.0e-4);
    let radii = vec![6.0e-5, 8.0e-5, 7.0e-5];
    let pos: Vec<V2> = radii
        .iter()
        .zip([0.3f64, 2.4, 4.3])
        .map(|(&rad, a)| centre + (rad + r) * V2::new(a.cos(), a.sin()))
        .collect();
    let f = front(&pos, &radii, w, h, p);
    let g = front(&pos, &radii, w, h, p * (1.0 + 1e-9));
    assert!(f.air_area.is_finite() && f.water_area >= 0.0);
    assert!((f.air_area - g.air_area).abs() < 1e-6 * w * h);
}

fn mirror(pos: &[V2], w: f64) -> Vec<V2> {
    pos.iter().map(|c| v(w - c.x, c.y)).collect()
}

fn packing(seed: u64, n: usize, w: f64, h: f64) -> (Vec<V2>, Vec<f64>) {
    let mut state = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    let mut next = move || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((state >> 11) as f64) / ((1u64 << 53) as f64)
    };
    let mut pos: Vec<V2> = Vec::new();
    let mut radii: Vec<f64> = Vec::new();
    let mut tries = 0;
    while pos.len() < n && tries < 100_000 {
        tries += 1;
        let rad = (0.02 + 0.06 * next()) * h;
        let c = v(rad + next() * (w - 2.0 * rad), rad + next() * (0.85 * h - 2.0 * rad));
        if pos.iter().zip(&radii).all(|(q, &rq)| (q - c).norm() >= rq + rad) {
            pos.push(c);
            radii.push(rad);
        }
    }
    (pos, radii)
}

#[test]
fn invariant_under_mirror_translation_and_permutation() {
    let (w, h) = (1.0e-3, 3.0e-4);
    let (pos, radii) = packing(7, 60, w, h);
    for p in [2.0e3, 5.0e3, 1.2e4] {
        let f = front(&pos, &radii, w, h, p);
        let m = front(&mirror(&pos, w), &radii, w, h, p);
        assert!(close(f.air_area, m.air_area, 1e-9), "mirror {} {}", f.air_area, m.air_area);
        assert_eq!(f.reached_bottom, m.reached_bottom);
        for i in 0..pos.len() {
            assert!((f.forces[i].x + m.forces[i].x).abs() <= 1e-9 * f.forces[i].norm().max(1e-30));
            assert!((f.forces[i].y - m.forces[i].y).abs() <= 1e-9 * f.forces[i].norm().max(1e-30));
        }
        let perm: Vec<usize> = (0..pos.len()).rev().collect();
        let pp: Vec<V2> = perm.iter().map(|&i| pos[i]).collect();
        let pr: Vec<f64> = perm.iter().map(|&i| radii[i]).collect();
        let q = front(&pp, &pr, w, h, p);
        assert!(close(f.air_area, q.air_area, 1e-12));
        for (k, &i) in perm.iter().enumerate() {
            assert!((q.forces[k] - f.forces[i]).norm() <= 1e-9 * f.forces[i].norm().max(1e-30));
        }
        // Raising particles and rim together adds a water strip below: the front is unchanged
        // while air has not reached the bottom.
        let shift = 3.0e-4;
        let tp: Vec<V2> = pos.iter().map(|c| v(c.x, c.y + shift)).collect();
        let t = front(&tp, &radii, w, h + shift, p);
        if !f.reached_bottom {
            assert!(close(t.air_area, f.air_area, 1e-9), "translate {} {}", t.air_area, f.air_area);
            assert_eq!(t.menisci.len(), f.menisci.len());
        }
    }
}

#[test]
fn water_area_never_increases_with_pressure_for_a_frozen_configuration() {
    let (w, h) = (1.0e-3, 3.0e-4);
    let (pos, radii) = packing(11, 80, w, h);
    let mut prev: Option<Front> = None;
    let mut last_water = f64::INFINITY;
    let mut p = 500.0;
    while p < 4.0e4 {
        let f = match &prev {
            Some(pf) => front_after(&pos, &radii, w, h, p, pf),
            None => front(&pos, &radii, w, h, p),
        };
        assert!(
            f.water_area <= last_water + 1e-15,
            "water grew at p = {p}: {} > {last_water}",
            f.water_area
        );
        last_water = f.water_area;
        prev = Some(f);
        p *= 1.05;
    }
}

#[test]
fn drainage_only_air_stays_in_a_pore_whose_throat_narrows() {
    let gap = 2.0e-5;
    let (pos, radii, w, h) = pair_throat(gap);
    let p_entry = 4.0 * GAMMA / gap;
    let open = front(&pos, &radii, w, h, p_entry * 1.01);
    assert!(open.reached_bottom);
    // The right particle moves left: the throat closes, but the pore below keeps its air.
    let rad = radii[1];
    let pos2 = vec![pos[0], v(pos[1].x - 0.5 * gap, pos[1].y)];
    let radii2 = vec![radii[0], rad];
    let w2 = w;
    let later = front_after(&pos2, &radii2, w2, h, p_entry * 1.01, &open);
    let fresh = front(&pos2, &radii2, w2, h, p_entry * 1.01);
    assert!(!fresh.reached_bottom);
    assert!(later.reached_bottom);
    assert!(later.air_area > fresh.air_area);
}

#[test]
fn invalid_input_names_the_parameter() {
    let pos = vec![v(1.0e-4, 1.0e-4)];
    let radii = vec![5.0e-5];
    let input = FrontInput {
        positions: &pos,
        radii: &radii,
        width: 1.0e-3,
        height: 3.0e-4,
        near_pairs: None,
    };
    for (p, g, name) in
        [(0.0, GAMMA, "pressure"), (f64::NAN, GAMMA, "pressure"), (1e3, -1.0, "gamma")]
    {
        let err = compute(&input, p, g, CapillaryModel::Full, None).unwrap_err().to_string();
        assert!(err.starts_with(name), "{err}");
    }
    let bad = vec![v(2.0e-3, 1.0e-4)];
    let input = FrontInput {
        positions: &bad,
        radii: &radii,
        width: 1.0e-3,
        height: 3.0e-4,
        near_pairs: None,
    };
    let err = compute(&input, 1e3, GAMMA, CapillaryModel::Full, None).unwrap_err().to_string();
    assert!(err.starts_with("positions"), "{err}");
    let input =
        FrontInput { positions: &pos, radii: &[], width: 1.0e-3, height: 3.0e-4, near_pairs: None };
    assert!(compute(&input, 1e3, GAMMA, CapillaryModel::Full, None).is_err());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn random_small_packings_give_consistent_finite_fronts(seed in 0u64..10_000, n in 0usize..40, logp in 2.5f64..5.0) {
        let (w, h) = (6.0e-4, 3.0e-4);
        let (pos, radii) = packing(seed, n, w, h);
        let p = 10f64.powf(logp);
        let f = front(&pos, &radii, w, h, p);
        prop_assert!(f.air_area >= 0.0 && f.water_area >= 0.0);
        prop_assert!((f.air_area + f.water_area + f.solid_area - w * h).abs() <= 1e-9 * w * h);
        prop_assert!(f.forces.iter().all(|x| x.x.is_finite() && x.y.is_finite()));
        prop_assert!(f.menisci.iter().all(|m| m.end_angle > m.start_angle && m.centre.x.is_finite()));
        let m = front(&mirror(&pos, w), &radii, w, h, p);
        prop_assert!((f.air_area - m.air_area).abs() <= 1e-9 * w * h);
    }
}
