//! The opening measure on constructed displacement fields with known gaps.

use super::*;
use crate::rng::Rng;

const R: f64 = 10e-6;
const S: f64 = 21e-6;
const COLUMNS: usize = 40;
const ROWS: usize = 6;
const BASE: f64 = 50e-6;
const CUTOFF: f64 = 5e-6;

/// Rows of disks of radius R in aligned columns S apart (so every window holds whole columns:
/// a field that depends on depth alone opens nothing), the top row the highest; below the
/// lattice a large disk (d_max = 30 um: a window of d_max always holds a column) and a small
/// one (d_min = 2 um). The band is the top three rows, the deep band the third.
fn lattice() -> (Vec<V2>, Vec<f64>, f64) {
    let width = COLUMNS as f64 * S;
    let (mut p, mut r) = (Vec::new(), Vec::new());
    for row in 0..ROWS {
        for column in 0..COLUMNS {
            p.push(V2::new((column as f64 + 0.5) * S, BASE + row as f64 * S));
            r.push(R);
        }
    }
    p.push(V2::new(100e-6, 16e-6));
    r.push(15e-6);
    p.push(V2::new(2e-6, 1.5e-6));
    r.push(1e-6);
    (p, r, width)
}

fn top_y() -> f64 {
    BASE + (ROWS - 1) as f64 * S
}

/// Moves every particle (of the rows at or above `from_y`) by `u(x_ref)` horizontally.
fn displaced(p: &[V2], from_y: f64, u: impl Fn(f64) -> f64) -> Vec<V2> {
    p.iter().map(|q| if q.y >= from_y { V2::new(q.x + u(q.x), q.y) } else { *q }).collect()
}

fn noisy(p: &[V2], sigma: f64, seed: u64) -> Vec<V2> {
    let mut rng = Rng::new(seed);
    p.iter()
        .map(|q| {
            // Box-Muller: one normal deviate per particle.
            let (a, b) = (rng.uniform().max(1e-300), rng.uniform());
            let z = (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos();
            V2::new(q.x + sigma * z, q.y)
        })
        .collect()
}

#[test]
fn the_reference_bands_and_cuts() {
    let (p, r, w) = lattice();
    let reference = OpeningReference::new(&p, &r, w, CUTOFF).unwrap();
    assert!((reference.surface() - (top_y() + R)).abs() < 1e-12);
    // The band: the top three rows (tops within 2 d_max = 60 um); the deep band the third
    // (tops 30-60 um below the surface).
    let rows_of = |members: &[usize]| {
        let mut ys: Vec<f64> = members.iter().map(|&k| p[k].y).collect();
        ys.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
        ys.sort_by(f64::total_cmp);
        ys.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
        ys
    };
    let band = rows_of(reference.band());
    assert_eq!(band.len(), 3);
    assert!((band[2] - top_y()).abs() < 1e-12 && (band[0] - (top_y() - 2.0 * S)).abs() < 1e-12);
    let deep = rows_of(reference.deep_band());
    assert_eq!(deep.len(), 1);
    assert!((deep[0] - (top_y() - 2.0 * S)).abs() < 1e-12);
    // Cuts from l = d_max to W - l, at most d_min / 2 = 1 um apart.
    let cuts = reference.cuts();
    assert!((cuts[0] - 30e-6).abs() < 1e-15 && (cuts.last().unwrap() - (w - 30e-6)).abs() < 1e-15);
    assert!(cuts.windows(2).all(|c| c[1] - c[0] <= 1e-6 + 1e-18));
    // Band bonds: neighbours in a row and in a column (gap 1 um); diagonals are out of range.
    assert!(!reference.bonds().is_empty());
    for &(i, j) in reference.bonds() {
        let gap = (p[j as usize] - p[i as usize]).norm() - 2.0 * R;
        assert!(gap < CUTOFF, "bond {i}-{j} has gap {gap}");
    }
    assert_eq!(reference.bonds().len(), 3 * (COLUMNS - 1) + 2 * COLUMNS);
}

#[test]
fn no_displacement_no_gap() {
    let (p, r, w) = lattice();
    let opening = OpeningReference::new(&p, &r, w, CUTOFF).unwrap().measure(&p);
    assert!(opening.delta.iter().all(|&d| d == 0.0));
    assert!(opening.gaps.is_empty());
    assert_eq!(opening.largest(), 0.0);
    assert_eq!((opening.left_face, opening.right_face), (0.0, 0.0));
}

#[test]
fn one_deep_gap_where_the_specimen_splits() {
    let (p, r, w) = lattice();
    let reference = OpeningReference::new(&p, &r, w, CUTOFF).unwrap();
    let (x0, g) = (420e-6, 20e-6);
    let now = displaced(&p, 0.0, |x| if x < x0 { -0.5 * g } else { 0.5 * g });
    let opening = reference.measure(&now);
    assert_eq!(opening.gaps.len(), 1, "{:?}", opening.gaps);
    let gap = opening.gaps[0];
    // The windows hold only one side each for cuts in (409.5, 430.5] um: a flat top of height
    // g centred on the split (to within a cut spacing).
    assert!((gap.x - x0).abs() <= 1e-6, "gap at {}", gap.x);
    assert!((gap.opening - g).abs() < 1e-12);
    assert!(gap.deep && (gap.deep_opening - g).abs() < 1e-12);
    assert_eq!(opening.deep_gaps(), 1);
    assert!((opening.largest() - g).abs() < 1e-12);
    assert_eq!(opening.threshold, 2e-6);
    // The left part moved away from the left face by -g/2 (towards it), the right likewise.
    assert!((opening.left_face + 0.5 * g).abs() < 1e-12);
    assert!((opening.right_face + 0.5 * g).abs() < 1e-12);
    // Every reference bond of the band across the cut is broken (the split exceeds the cutoff).
    let crossing = reference
        .bonds()
        .iter()
        .filter(|&&(i, j)| {
            let (a, b) = (p[i as usize].x, p[j as usize].x);
            a.min(b) < x0 && x0 <= a.max(b)
        })
        .count();
    assert_eq!(crossing, 3, "one bond per band row");
    assert_eq!(gap.broken_bonds as usize, crossing);
}

#[test]
fn a_gap_of_the_top_row_alone_is_shallow() {
    let (p, r, w) = lattice();
    let reference = OpeningReference::new(&p, &r, w, CUTOFF).unwrap();
    let (x0, g) = (420e-6, 20e-6);
    // The top two rows split; the third (the deep band) does not move.
    let now = displaced(&p, top_y() - S - 1e-9, |x| if x < x0 { -0.5 * g } else { 0.5 * g });
    let opening = reference.measure(&now);
    assert_eq!(opening.gaps.len(), 1, "{:?}", opening.gaps);
    let gap = opening.gaps[0];
    // A third of each window is the unmoved third row.
    assert!((gap.opening - 2.0 / 3.0 * g).abs() < 1e-12, "{}", gap.opening);
    assert!((gap.x - x0).abs() <= 1e-6);
    assert!(!gap.deep && gap.deep_opening.abs() < 1e-12);
    assert_eq!(opening.deep_gaps(), 0);
}

#[test]
fn two_gaps_far_apart_and_one_for_two_close_splits() {
    let (p, r, w) = lattice();
    let reference = OpeningReference::new(&p, &r, w, CUTOFF).unwrap();
    let g = 20e-6;
    let (x0, x1) = (420e-6, 630e-6);
    let now = displaced(&p, 0.0, |x| {
        if x < x0 {
            -0.5 * g
        } else if x < x1 {
            0.5 * g
        } else {
            1.5 * g
        }
    });
    let opening = reference.measure(&now);
    let xs: Vec<f64> = opening.gaps.iter().map(|g| g.x).collect();
    assert_eq!(xs.len(), 2, "{xs:?}");
    assert!((xs[0] - x0).abs() <= 1e-6 && (xs[1] - x1).abs() <= 1e-6, "{xs:?}");
    // Two splits one column apart (less than a window): one gap, at the larger.
    let x2 = x0 + S;
    let now = displaced(&p, 0.0, |x| {
        if x < x0 {
            0.0
        } else if x < x2 {
            g
        } else {
            2.5 * g
        }
    });
    let opening = reference.measure(&now);
    assert_eq!(opening.gaps.len(), 1, "{:?}", opening.gaps);
    assert!((opening.gaps[0].x - x2).abs() < 11e-6, "{:?}", opening.gaps);
}

#[test]
fn pure_noise_has_no_gap_and_its_noise_is_measured() {
    let (p, r, w) = lattice();
    let reference = OpeningReference::new(&p, &r, w, CUTOFF).unwrap();
    let sigma_u = 4e-6;
    for seed in 1..=5 {
        let now = noisy(&p, sigma_u, seed);
        let opening = reference.measure(&now);
        assert!(opening.gaps.is_empty(), "seed {seed}: {:?}", opening.gaps);
        let d: Vec<f64> = opening.delta.iter().copied().filter(|d| d.is_finite()).collect();
        let mean = d.iter().sum::<f64>() / d.len() as f64;
        let sd = (d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / d.len() as f64).sqrt();
        assert!(
            opening.noise > 0.6 * sd && opening.noise < 1.5 * sd,
            "seed {seed}: noise {} against sd {sd}",
            opening.noise
        );
        assert!(opening.threshold > 2e-6, "the noise sets the threshold: {}", opening.threshold);
    }
}

#[test]
fn a_gap_stands_out_of_noise() {
    let (p, r, w) = lattice();
    let reference = OpeningReference::new(&p, &r, w, CUTOFF).unwrap();
    let (x0, g) = (420e-6, 30e-6);
    let split = displaced(&p, 0.0, |x| if x < x0 { -0.5 * g } else { 0.5 * g });
    for seed in 1..=5 {
        let opening = reference.measure(&noisy(&split, 1e-6, seed));
        assert_eq!(opening.gaps.len(), 1, "seed {seed}: {:?}", opening.gaps);
        let gap = opening.gaps[0];
        assert!((gap.x - x0).abs() <= 2.0 * R, "seed {seed}: gap at {}", gap.x);
        assert!((gap.opening - g).abs() < 4e-6 && gap.deep, "seed {seed}: {gap:?}");
    }
}

#[test]
fn a_mold_narrower_than_two_windows_has_no_cut() {
    let p = vec![V2::new(5e-6, 10e-6), V2::new(14e-6, 10e-6)];
    let r = vec![4.5e-6, 5e-6];
    let reference = OpeningReference::new(&p, &r, 19e-6, CUTOFF).unwrap();
    assert!(reference.cuts().is_empty());
    let opening = reference.measure(&p);
    assert!(opening.gaps.is_empty() && opening.largest().is_nan());
}

#[test]
fn bad_input_names_the_parameter() {
    let p = vec![V2::new(10e-6, 10e-6)];
    let err = OpeningReference::new(&p, &[1e-6], -1.0, CUTOFF).unwrap_err().to_string();
    assert!(err.contains("width"), "{err}");
    let err = OpeningReference::new(&p, &[], 1e-3, CUTOFF).unwrap_err().to_string();
    assert!(err.contains("radii"), "{err}");
    let err = OpeningReference::new(&p, &[f64::NAN], 1e-3, CUTOFF).unwrap_err().to_string();
    assert!(err.contains("positions"), "{err}");
}
