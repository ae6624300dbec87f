//! Exact early cull: grown particle circles that the neighbours' grown disks cover completely.
//!
//! Such a circle has no exposed piece, so it adds nothing to the arrangement (no dry arc, no
//! meniscus, no loop); only its pair relations (clusters) and its mold contacts are still needed.
//! At low pressure (large r) most particles below the surface are covered, and skipping their
//! covers (trig, sorting) is most of the work.
//!
//! Certificate (sufficient, never a guess): the circle is cut into `ARCS` equal arcs; an arc of
//! half-angle h lies in the triangle of its two ends and the crossing of their tangents (at
//! distance rho / cos h from the centre). If the three points lie strictly inside one convex disk,
//! so does the arc. Every arc certified by some neighbour disk means the circle is covered. The
//! points must lie inside by a relative depth `MARGIN`, far above the rounding of the angle
//! intervals that the full construction would compute (acos near tangency errs by ~1e-8 rad), so
//! the full construction would find no exposed piece either: culling changes no output bit.

use super::geometry::V2;
use std::f64::consts::{PI, TAU};

/// Number of arcs per circle.
const ARCS: usize = 16;
/// Relative depth inside the certifying disk (points at distance < rho_j (1 - MARGIN)).
const MARGIN: f64 = 1.0e-6;

/// Unit directions of the arc ends and of the arc middles (precomputed once per evaluation).
pub struct Certifier {
    ends: Vec<V2>,
    middles: Vec<V2>,
    apex_factor: f64,
}

impl Certifier {
    pub fn new() -> Self {
        Self::with_arcs(ARCS)
    }

    /// A certificate with `arcs` (>= 3) equal arcs per circle.
    pub fn with_arcs(arcs: usize) -> Self {
        let arcs = arcs.max(3);
        let mut ends = Vec::with_capacity(arcs);
        let mut middles = Vec::with_capacity(arcs);
        for k in 0..arcs {
            let a = TAU * k as f64 / arcs as f64;
            let m = a + PI / arcs as f64;
            ends.push(V2::new(a.cos(), a.sin()));
            middles.push(V2::new(m.cos(), m.sin()));
        }
        Certifier { ends, middles, apex_factor: 1.0 / (PI / arcs as f64).cos() }
    }

    /// The number of arcs for circles up to radius `rho_max` whose apexes stand out by at most
    /// `detail` (m) beyond the circle (rho (1 / cos h - 1) ~ rho h^2 / 2 with h = pi / arcs):
    /// at least `ARCS`, at most 1024. A large circle (low pressure) needs finer arcs, or its
    /// apexes would reach beyond the neighbours that cover it.
    pub fn arcs_for(rho_max: f64, detail: f64) -> usize {
        let arcs = PI * (rho_max / (2.0 * detail)).sqrt();
        if arcs.is_finite() {
            (arcs.ceil() as usize).clamp(ARCS, 1024)
        } else {
            ARCS
        }
    }

    /// Whether the circle (c, rho) is covered by the union of the disks `neighbours`
    /// (centre, radius). Sufficient test: false may still be covered.
    pub fn covered(
        &self,
        c: V2,
        rho: f64,
        neighbours: impl Iterator<Item = (V2, f64)> + Clone,
    ) -> bool {
        // The disk that certified the previous arc often certifies this one too.
        let mut last: Option<(V2, f64)> = None;
        self.covered_by(c, rho, |a, b, t| {
            let certifies =
                |(cj, rj): (V2, f64)| inside(a, cj, rj) && inside(b, cj, rj) && inside(t, cj, rj);
            if let Some(d) = last {
                if certifies(d) {
                    return true;
                }
            }
            match neighbours.clone().find(|&d| certifies(d)) {
                Some(d) => {
                    last = Some(d);
                    true
                }
                None => false,
            }
        })
    }

    /// Whether every arc of the circle (c, rho) is certified: `certify(a, b, t)` says whether one
    /// convex set contains the arc's two ends a, b and its tangent apex t (strictly, by the
    /// margin: use [`inside`] and [`inside_half`]).
    pub fn covered_by(&self, c: V2, rho: f64, mut certify: impl FnMut(V2, V2, V2) -> bool) -> bool {
        let apex = rho * self.apex_factor;
        let arcs = self.ends.len();
        for k in 0..arcs {
            let a = c + rho * self.ends[k];
            let b = c + rho * self.ends[(k + 1) % arcs];
            let t = c + apex * self.middles[k];
            if !certify(a, b, t) {
                return false;
            }
        }
        true
    }
}

/// Whether p lies inside the disk (cj, rj) by the relative depth `MARGIN`.
#[inline]
pub fn inside(p: V2, cj: V2, rj: f64) -> bool {
    let limit = rj * (1.0 - MARGIN);
    (p - cj).norm_squared() < limit * limit
}

/// Whether p lies inside the half-plane n . x <= b by `MARGIN` x `scale` (m; the radius of the
/// certified circle: the cover's acos then errs far less than the margin's angle).
#[inline]
pub fn inside_half(p: V2, n: V2, b: f64, scale: f64) -> bool {
    n.dot(&p) < b - MARGIN * scale
}
