//! Independent cross-check of the front's closed-form circle geometry against parry2d-f64's
//! general shape queries (glam types, kept inside the `front` module), on random packings.
//!
//! What parry confirms, without sharing any formula with the construction:
//! * every pair decision (`pair_relation`: disjoint / crossing / contained) agrees with
//!   `query::distance` between the grown balls (and containment with `PointQuery`),
//! * both crossing points of a crossing pair lie on both grown circles (`project_point`),
//! * every meniscus is a probe ball of radius r that touches its two solids
//!   (`query::distance` = 0 to a particle ball or face segment, the rim corner on the probe circle)
//!   and overlaps no solid (`intersection_test` of a slightly shrunk probe),
//! * both ends of a meniscus lie on its solids' surfaces (tangency points),
//! * the probe that touches a dry arc in its middle overlaps no other solid (the arc is exposed).

use super::geometry::PairRelation;
use super::*;
use parry2d_f64::math::{Pose, Vector};
use parry2d_f64::query::{self, PointQuery};
use parry2d_f64::shape::{Ball, Segment, Shape};
use proptest::prelude::*;

const GAMMA: f64 = 0.07275;

fn gv(p: V2) -> Vector {
    Vector::new(p.x, p.y)
}

fn at(p: V2) -> Pose {
    Pose::translation(p.x, p.y)
}

/// The solids as parry shapes: particles as balls, side faces and bottom as segments of the
/// mold (faces end at the rim), rim corners as zero-length segments.
fn shape_of(s: Solid, pos: &[V2], radii: &[f64], w: f64, h: f64) -> (Pose, Box<dyn Shape>) {
    let seg = |a: V2, b: V2| -> (Pose, Box<dyn Shape>) {
        (Pose::identity(), Box::new(Segment::new(gv(a), gv(b))))
    };
    match s {
        Solid::Particle(i) => (at(pos[i]), Box::new(Ball::new(radii[i]))),
        Solid::LeftFace => seg(V2::new(0.0, 0.0), V2::new(0.0, h)),
        Solid::RightFace => seg(V2::new(w, 0.0), V2::new(w, h)),
        Solid::Bottom => seg(V2::new(0.0, 0.0), V2::new(w, 0.0)),
        Solid::LeftRim => seg(V2::new(0.0, h), V2::new(0.0, h)),
        Solid::RightRim => seg(V2::new(w, h), V2::new(w, h)),
    }
}

fn all_solids(n: usize) -> Vec<Solid> {
    let mut v: Vec<Solid> = (0..n).map(Solid::Particle).collect();
    v.extend([Solid::LeftFace, Solid::RightFace, Solid::Bottom]);
    v
}

/// Random non-overlapping disks in a mold of width w, height h (m).
fn packing(seed: u64, n: usize, w: f64, h: f64) -> (Vec<V2>, Vec<f64>) {
    let mut state = seed ^ 0x9e37_79b9_7f4a_7c15;
    let mut next = move || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((state >> 11) as f64) / ((1u64 << 53) as f64)
    };
    let (mut pos, mut radii): (Vec<V2>, Vec<f64>) = (Vec::new(), Vec::new());
    for _ in 0..20_000 {
        if pos.len() >= n {
            break;
        }
        let rad = (0.02 + 0.08 * next()) * h;
        let c = V2::new(rad + next() * (w - 2.0 * rad), rad + next() * (0.9 * h - 2.0 * rad));
        if pos.iter().zip(&radii).all(|(q, &rq)| (q - c).norm() >= rq + rad) {
            pos.push(c);
            radii.push(rad);
        }
    }
    (pos, radii)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn pair_decisions_and_crossing_points_agree_with_parry(seed in 0u64..100_000, n in 2usize..40, logp in 3.0f64..4.7) {
        let (w, h) = (6.0e-4, 3.0e-4);
        let (pos, radii) = packing(seed, n, w, h);
        let r = 2.0 * GAMMA / 10f64.powf(logp);
        let scale = r + h;
        for i in 0..pos.len() {
            for j in i + 1..pos.len() {
                let (ri, rj) = (radii[i] + r, radii[j] + r);
                let (bi, bj) = (Ball::new(ri), Ball::new(rj));
                let dist = query::distance(&at(pos[i]), &bi, &at(pos[j]), &bj).unwrap().distance;
                let gap = (pos[j] - pos[i]).norm() - ri - rj;
                let rel = geometry::pair_relation(pos[i], ri, i as u32, pos[j], rj, j as u32);
                // Exact ties are the construction's own convention (tangent = closed); skip them.
                if gap.abs() < 1e-12 * scale {
                    continue;
                }
                prop_assert_eq!(rel == PairRelation::Disjoint, dist > 0.0, "pair {} {}: parry distance {}", i, j, dist);
                match rel {
                    PairRelation::IInsideJ | PairRelation::JInsideI => {
                        // The smaller ball's far point lies inside the larger one.
                        let (small, big, rs, rb) = if rel == PairRelation::IInsideJ { (i, j, ri, rj) } else { (j, i, rj, ri) };
                        let u = pos[small] - pos[big];
                        let u = if u.norm() > 0.0 { u / u.norm() } else { V2::new(1.0, 0.0) };
                        let far = pos[small] + u * rs * (1.0 - 1e-9);
                        prop_assert!(Ball::new(rb).contains_point(&at(pos[big]), gv(far)));
                    }
                    PairRelation::Crossing { theta_ij, alpha_i, .. } => {
                        for a in [theta_ij - alpha_i, theta_ij + alpha_i] {
                            let x = pos[i] + ri * V2::new(a.cos(), a.sin());
                            for (c, b) in [(pos[i], &bi), (pos[j], &bj)] {
                                let proj = b.project_point(&at(c), gv(x), false);
                                prop_assert!((proj.point - gv(x)).length() <= 1e-9 * scale, "crossing point off a circle by {}", (proj.point - gv(x)).length());
                            }
                        }
                    }
                    PairRelation::Disjoint => {}
                }
            }
        }
    }

    #[test]
    fn menisci_and_dry_arcs_agree_with_parry(seed in 0u64..100_000, n in 1usize..40, logp in 3.0f64..4.7) {
        let (w, h) = (6.0e-4, 3.0e-4);
        let (pos, radii) = packing(seed, n, w, h);
        let p = 10f64.powf(logp);
        let input = FrontInput { positions: &pos, radii: &radii, width: w, height: h, near_pairs: None };
        let f = compute(&input, p, GAMMA, CapillaryModel::Full, None).unwrap();
        let r = f.meniscus_radius;
        let tol = 1e-9 * (r + h);
        let solids = all_solids(pos.len());
        let shrunk = Ball::new(r * (1.0 - 1e-7));
        let free = |centre: V2, skip: &[Solid]| -> bool {
            solids.iter().filter(|s| !skip.contains(s)).all(|&s| {
                let (pose, shape) = shape_of(s, &pos, &radii, w, h);
                !query::intersection_test(&at(centre), &shrunk, &pose, shape.as_ref()).unwrap().intersecting
            })
        };
        for m in &f.menisci {
            prop_assert!((m.radius - r).abs() <= 1e-15 * r);
            let probe = Ball::new(r);
            for &s in &m.solids {
                let (pose, shape) = shape_of(s, &pos, &radii, w, h);
                let d = query::distance(&at(m.centre), &probe, &pose, shape.as_ref()).unwrap().distance;
                prop_assert!(d <= tol, "meniscus does not touch {:?}: distance {}", s, d);
            }
            prop_assert!(free(m.centre, &[]), "a meniscus probe overlaps a solid");
            // Each end is a tangency point on one of its solids, or (crossing menisci) lies on
            // another meniscus' probe circle where it was trimmed.
            for ang in [m.start_angle, m.end_angle] {
                let x = gv(m.centre + r * V2::new(ang.cos(), ang.sin()));
                let on_solid = m.solids.iter().any(|&s| {
                    let (pose, shape) = shape_of(s, &pos, &radii, w, h);
                    (shape.project_point(&pose, x, false).point - x).length() <= 1e-7 * (r + h)
                });
                let on_probe = f.menisci.iter().any(|o| {
                    let c = gv(o.centre);
                    (Ball::new(r).project_point(&Pose::translation(c.x, c.y), x, false).point - x).length() <= 1e-7 * (r + h)
                        && (o.centre - m.centre).norm() > 0.0
                });
                prop_assert!(on_solid || on_probe, "meniscus end at {} rad is neither a tangency point nor a trim point", ang);
            }
        }
        for a in &f.dry_arcs {
            let mid = 0.5 * (a.start_angle + a.end_angle);
            let probe_centre = pos[a.particle] + (radii[a.particle] + r) * V2::new(mid.cos(), mid.sin());
            prop_assert!(free(probe_centre, &[Solid::Particle(a.particle)]), "dry arc of {} is not exposed", a.particle);
        }
    }
}
