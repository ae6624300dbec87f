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
    ends: [V2; ARCS],
    middles: [V2; ARCS],
    apex_factor: f64,
}

impl Certifier {
    pub fn new() -> Self {
        let mut ends = [V2::zeros(); ARCS];
        let mut middles = [V2::zeros(); ARCS];
        for k in 0..ARCS {
            let a = TAU * k as f64 / ARCS as f64;
            let m = a + PI / ARCS as f64;
            ends[k] = V2::new(a.cos(), a.sin());
            middles[k] = V2::new(m.cos(), m.sin());
        }
        Certifier { ends, middles, apex_factor: 1.0 / (PI / ARCS as f64).cos() }
    }

    /// Whether the circle (c, rho) is covered by the union of the disks `neighbours`
    /// (centre, radius). Sufficient test: false may still be covered.
    pub fn covered(&self, c: V2, rho: f64, neighbours: impl Iterator<Item = (V2, f64)> + Clone) -> bool {
        let inside = |p: V2, cj: V2, rj: f64| {
            let limit = rj * (1.0 - MARGIN);
            (p - cj).norm_squared() < limit * limit
        };
        let apex = rho * self.apex_factor;
        let mut last: Option<(V2, f64)> = None;
        for k in 0..ARCS {
            let a = c + rho * self.ends[k];
            let b = c + rho * self.ends[(k + 1) % ARCS];
            let t = c + apex * self.middles[k];
            let certifies = |(cj, rj): (V2, f64)| inside(a, cj, rj) && inside(b, cj, rj) && inside(t, cj, rj);
            // The disk that certified the previous arc often certifies this one too.
            if let Some(d) = last {
                if certifies(d) {
                    continue;
                }
            }
            match neighbours.clone().find(|&d| certifies(d)) {
                Some(d) => last = Some(d),
                None => return false,
            }
        }
        true
    }
}
