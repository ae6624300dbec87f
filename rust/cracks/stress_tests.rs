//! The skeleton stress on cases with known answers.

use super::*;
use crate::forces::gravity::buoyant_weight;
use crate::material::Material;
use crate::solver::scenes::random_packing;

fn law() -> (InterparticleLaw, Material) {
    let m = Material::fly_ash();
    (InterparticleLaw::new(&m).unwrap(), m)
}

/// Every interaction on: pairs and faces.
fn full<'a>(
    positions: &'a [V2],
    radii: &'a [f64],
    width: f64,
    law: &'a InterparticleLaw,
) -> Skeleton<'a> {
    Skeleton { positions, radii, width, law, interparticle: true, faces: true }
}

/// The gap (m) at which the law pushes with `push` N (F = -push), by bisection on the
/// repulsive branch below the equilibrium distance.
fn gap_for_push(f: impl Fn(f64) -> f64, push: f64, a_eq: f64) -> f64 {
    let (mut lo, mut hi) = (-0.5e-6, a_eq);
    assert!(f(lo) < -push && f(hi) > -push * (1.0 + 1e-12) - 1e-30);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) < -push {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// A column of equal disks resting on the bottom in exact equilibrium with gravity: each gap
/// carries the buoyant weight above it. The mean vertical stress of a layer is the weight above
/// each height, averaged over the layer, per unit width.
#[test]
fn a_column_under_gravity_carries_the_weight_above_each_height() {
    let (law, m) = law();
    let (radius, count, width) = (8e-6, 12usize, 200e-6);
    let weight = buoyant_weight(&m, radius);
    let a_eq = law.equilibrium_distance_2d();
    let mut y = radius + gap_for_push(|a| law.face(a, radius).0, count as f64 * weight, a_eq);
    let mut positions = vec![V2::new(0.5 * width, y)];
    for k in 1..count {
        let above = (count - k) as f64 * weight;
        y += 2.0 * radius + gap_for_push(|a| law.pair(a, radius, radius).0, above, a_eq);
        positions.push(V2::new(0.5 * width, y));
    }
    let radii = vec![radius; count];
    let skeleton = full(&positions, &radii, width, &law);
    let top = y + radius;
    let edges: Vec<f64> = (0..=7).map(|k| top * k as f64 / 7.0).collect();
    // Integral over [a, b] of the weight of the disks whose centre is above each height.
    let weight_above = |a: f64, b: f64| -> f64 {
        positions.iter().map(|p| weight * (p.y.min(b) - a).max(0.0)).sum()
    };
    for layer in skeleton.layers(&edges) {
        let expected = weight_above(layer.bottom, layer.top) / (width * (layer.top - layer.bottom));
        assert!(
            (layer.yy - expected).abs() <= 1e-9 * expected,
            "layer {:e}-{:e}: {:e} against {expected:e}",
            layer.bottom,
            layer.top,
            layer.yy
        );
        // The column is far from the side faces and straight: no horizontal stress.
        assert_eq!(layer.xx, 0.0);
        assert_eq!(layer.xy, 0.0);
        assert!(layer.yy > 0.0, "compression is positive");
    }
}

/// A rectangular lattice pressed harder along x than along y (gaps a_x < a_y, diagonals out
/// of range, far from the faces): sigma_xx = F(a_x) / s_y, sigma_yy = F(a_y) / s_x per unit
/// area, K0 = their ratio.
#[test]
fn a_rectangular_lattice_under_biaxial_load() {
    let (law, _) = law();
    let radius = 10e-6;
    let (ax, ay) = (0.2 * law.equilibrium_distance_2d(), 0.6 * law.equilibrium_distance_2d());
    let (sx, sy) = (2.0 * radius + ax, 2.0 * radius + ay);
    assert!((sx * sx + sy * sy).sqrt() - 2.0 * radius > law.cutoff(), "diagonals in range");
    let (nx, ny) = (10, 8);
    let margin = radius + 2.0 * law.cutoff();
    let width = 2.0 * margin + (nx - 1) as f64 * sx;
    let mut positions = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            positions.push(V2::new(margin + i as f64 * sx, margin + j as f64 * sy));
        }
    }
    let radii = vec![radius; positions.len()];
    let skeleton = full(&positions, &radii, width, &law);
    // One layer from the lowest to the highest centre row: every horizontal bond inside, every
    // vertical one wholly inside.
    let (y0, y1) = (margin - 1e-12, margin + (ny - 1) as f64 * sy + 1e-12);
    let layer = skeleton.layers(&[y0, y1])[0];
    let push_x = -law.pair(ax, radius, radius).0;
    let push_y = -law.pair(ay, radius, radius).0;
    assert!(push_x > push_y && push_y > 0.0);
    let area = width * (y1 - y0);
    let xx = (ny * (nx - 1)) as f64 * push_x * sx / area;
    let yy = (nx * (ny - 1)) as f64 * push_y * sy / area;
    assert!((layer.xx - xx).abs() <= 1e-12 * xx, "{:e} against {xx:e}", layer.xx);
    assert!((layer.yy - yy).abs() <= 1e-12 * yy, "{:e} against {yy:e}", layer.yy);
    assert!(layer.xy.abs() <= 1e-12 * xx);
    assert!((layer.ratio() - xx / yy).abs() <= 1e-12 * xx / yy);
}

/// On any configuration, sigma_yy of a layer is the mean over its heights of the vertical
/// interaction force on the particles above each height (their internal pairs cancel): an
/// identity, checked against forces summed pair by pair.
#[test]
fn vertical_stress_is_the_force_carried_across_each_height() {
    let (law, _) = law();
    let (w, h) = (300e-6, 200e-6);
    let pack = random_packing(w, h, 20e-6, 4e-6, 32e-6, 0.5, 0.0, 3).unwrap();
    let (positions, radii) = (&pack.positions, &pack.radii);
    let n = positions.len();
    let mut force = vec![V2::zeros(); n];
    for i in 0..n {
        for j in i + 1..n {
            let l = positions[j] - positions[i];
            let a = l.norm() - radii[i] - radii[j];
            if a < law.cutoff() {
                let f = law.pair(a, radii[i], radii[j]).0 * l / l.norm();
                force[i] += f;
                force[j] -= f;
            }
        }
        for (gap, towards) in face_gaps(positions[i], radii[i], w) {
            if gap < law.cutoff() {
                force[i] += towards * law.face(gap, radii[i]).0;
            }
        }
    }
    let skeleton =
        Skeleton { positions, radii, width: w, law: &law, interparticle: true, faces: true };
    let edges: Vec<f64> = (0..=9).map(|k| h * k as f64 / 9.0).collect();
    let layers = skeleton.layers(&edges);
    let scale = layers.iter().map(|l| l.yy.abs()).fold(0.0, f64::max);
    assert!(scale > 0.0);
    for layer in layers {
        // Each particle's vertical force acts across every height below its centre.
        let carried: f64 = positions
            .iter()
            .zip(&force)
            .map(|(p, f)| f.y * (p.y.min(layer.top) - layer.bottom).max(0.0))
            .sum();
        let expected = carried / (w * (layer.top - layer.bottom));
        assert!(
            (layer.yy - expected).abs() <= 1e-9 * scale,
            "layer {:e}: {:e} against {expected:e}",
            layer.bottom,
            layer.yy
        );
    }
}

#[test]
fn effects_that_are_off_carry_nothing() {
    let (law, _) = law();
    let positions = vec![V2::new(10e-6, 5e-6), V2::new(20.1e-6, 5e-6)];
    let radii = vec![5e-6, 5e-6];
    let base = Skeleton {
        positions: &positions,
        radii: &radii,
        width: 30e-6,
        law: &law,
        interparticle: false,
        faces: false,
    };
    let layer = base.layers(&[0.0, 10e-6])[0];
    assert_eq!((layer.xx, layer.yy, layer.xy), (0.0, 0.0, 0.0));
    assert!(layer.ratio().is_nan());
    let with_pairs = Skeleton { interparticle: true, ..base }.layers(&[0.0, 10e-6])[0];
    assert!(with_pairs.xx != 0.0 && with_pairs.yy == 0.0);
}

#[test]
fn profile_edges_cover_the_specimen_from_the_bottom_to_the_top_band() {
    let e = profile_edges(100e-6, 110e-6, 20e-6, 15e-6);
    assert_eq!(e.first(), Some(&0.0));
    assert_eq!(e.last(), Some(&110e-6));
    assert!((e[e.len() - 2] - 80e-6).abs() < 1e-18);
    assert!(e.windows(2).all(|w| w[1] > w[0]));
    // The lowest layer is between half and one and a half thicknesses.
    assert!(e[1] >= 7.5e-6 && e[1] <= 22.5e-6, "{e:?}");
    assert_eq!(profile_edges(10e-6, 12e-6, 20e-6, 15e-6), vec![0.0, 12e-6]);
}
