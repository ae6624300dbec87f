//! Stage 5, measures: areas in closed form by Green's theorem with the form -(y - H) dx, which
//! vanishes on the rim line and so clips the air region to the mold below the rim for free;
//! the drainage marks the next evaluation keeps air at.

use std::f64::consts::{PI, TAU};

use super::geometry::V2;
use super::{DryArc, FrontInput};

/// The air area, summed term by term in the order the stages find them, in total and by loop.
pub(super) struct Tally {
    air_area: f64,
    loop_part: Vec<f64>,
}

impl Tally {
    pub fn new(n_loops: usize) -> Self {
        Tally { air_area: 0.0, loop_part: vec![0.0; n_loops] }
    }

    /// Adds an area term of loop `l` (m^2 per m).
    pub fn add(&mut self, l: usize, part: f64) {
        self.air_area += part;
        self.loop_part[l] += part;
    }

    /// The air area below the rim (clamped at 0 against round-off).
    pub fn air_area(&self) -> f64 {
        self.air_area.max(0.0)
    }

    /// The area enclosed by loop `l` (negative for a positive loop).
    pub fn loop_part(&self, l: usize) -> f64 {
        self.loop_part[l]
    }
}

/// The particle area below the rim: by particle, and in total (m^2 per m).
pub(super) fn solid_areas(input: &FrontInput) -> (Vec<f64>, f64) {
    let whole = WholeCircle::new();
    let h = input.height;
    let parts: Vec<f64> = (0..input.positions.len())
        .map(|i| whole.clipped_area_form(input.positions[i], input.radii[i], h))
        .collect();
    let total: f64 = parts.iter().sum();
    (parts, total)
}

/// Drainage markers: (particle, angle) samples along each dry arc. Several per arc: a throat
/// that closes later covers the arc's middle.
pub(super) fn dry_marks(dry_arcs: &[DryArc]) -> Vec<(usize, f64)> {
    let mut marks = Vec::with_capacity(dry_arcs.len());
    for a in dry_arcs {
        for k in [1.0, 3.0, 5.0, 7.0] {
            marks.push((a.particle, a.start_angle + k / 8.0 * (a.end_angle - a.start_angle)));
        }
    }
    marks
}

/// `clipped_omega` over a whole circle, with the trig that is the same for every circle
/// evaluated once: the same operations on the same values, so the same bits.
pub(super) struct WholeCircle {
    k_cos: f64,
    k_len: f64,
}

impl WholeCircle {
    pub(super) fn new() -> Self {
        let (a, b) = (0.0f64, TAU);
        WholeCircle {
            k_cos: a.cos() - b.cos(),
            k_len: 0.5 * (b - a) - 0.25 * ((2.0 * b).sin() - (2.0 * a).sin()),
        }
    }

    /// `clipped_omega(c, rho, 0, 2 pi, h)`.
    pub(super) fn clipped_area_form(&self, c: V2, rho: f64, h: f64) -> f64 {
        if (h - c.y) / rho >= 1.0 {
            rho * (c.y - h) * self.k_cos + rho * rho * self.k_len
        } else {
            clipped_omega(c, rho, 0.0, TAU, h)
        }
    }
}

/// Integral of -(y - H) dx along the circle (c, rho) from angle a to b (counter-clockwise),
/// restricted to the part below the rim y <= H.
pub(super) fn clipped_omega(c: V2, rho: f64, a: f64, b: f64, h: f64) -> f64 {
    let k = (h - c.y) / rho;
    if k >= 1.0 {
        return omega(c, rho, a, b, h);
    }
    if k <= -1.0 {
        return 0.0;
    }
    // Below the rim: sin(theta) <= k, i.e. theta in [pi - asin k, 2 pi + asin k].
    let s = PI - k.asin();
    let len = PI + 2.0 * k.asin();
    let mut total = 0.0;
    let a0 = a.rem_euclid(TAU);
    let a1 = a0 + (b - a);
    let b0 = s.rem_euclid(TAU);
    for shift in [-TAU, 0.0, TAU] {
        let lo = a0.max(b0 + shift);
        let hi = a1.min(b0 + shift + len);
        if hi > lo {
            total += omega(c, rho, lo, hi, h);
        }
    }
    total
}

/// Integral of -(y - H) dx along the circle (c, rho) from angle a to b (counter-clockwise).
fn omega(c: V2, rho: f64, a: f64, b: f64, h: f64) -> f64 {
    rho * (c.y - h) * (a.cos() - b.cos())
        + rho * rho * (0.5 * (b - a) - 0.25 * ((2.0 * b).sin() - (2.0 * a).sin()))
}
