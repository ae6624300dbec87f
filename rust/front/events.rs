//! Stage 6, events: the throats air passed since the previous evaluation (a one-sided meniscus
//! there before, none now), and the pressure at which the next closed throat on the front
//! opens (p = 4 gamma / gap, as long as no third solid blocks its middle).

use super::fasthash::FastSet;
use super::geometry::V2;
use super::{EntryEvent, Front, FrontInput, Solid};
use crate::spatial::CellGrid;

/// The solids of one evaluation as shapes, and the meniscus radius.
pub(super) struct Geom<'a, 'b> {
    pub input: &'a FrontInput<'b>,
    pub r: f64,
}

enum Shape {
    Disk(V2, f64),
    VLine(f64),
    HLine(f64),
}

impl Geom<'_, '_> {
    fn shape(&self, s: Solid) -> Shape {
        match s {
            Solid::Particle(i) => Shape::Disk(self.input.positions[i], self.input.radii[i]),
            Solid::LeftRim => Shape::Disk(V2::new(0.0, self.input.height), 0.0),
            Solid::RightRim => Shape::Disk(V2::new(self.input.width, self.input.height), 0.0),
            Solid::LeftFace => Shape::VLine(0.0),
            Solid::RightFace => Shape::VLine(self.input.width),
            Solid::Bottom => Shape::HLine(0.0),
        }
    }

    /// Surface gap between two solids (m) and the middle of it.
    fn gap(&self, a: Solid, b: Solid) -> (f64, V2) {
        let h = self.input.height;
        match (self.shape(a), self.shape(b)) {
            (Shape::Disk(c1, r1), Shape::Disk(c2, r2)) => {
                let d = c2 - c1;
                let len = d.norm();
                let u = if len > 0.0 { d / len } else { V2::new(1.0, 0.0) };
                let g = len - r1 - r2;
                (g, c1 + u * (r1 + 0.5 * g))
            }
            (Shape::Disk(c, rad), Shape::VLine(x)) | (Shape::VLine(x), Shape::Disk(c, rad)) => {
                let g = (c.x - x).abs() - rad;
                let s = if c.x >= x { 1.0 } else { -1.0 };
                (g, V2::new(x + s * 0.5 * g, c.y))
            }
            (Shape::Disk(c, rad), Shape::HLine(y)) | (Shape::HLine(y), Shape::Disk(c, rad)) => {
                let g = (c.y - y).abs() - rad;
                (g, V2::new(c.x, y + 0.5 * g))
            }
            (Shape::VLine(x1), Shape::VLine(x2)) => ((x2 - x1).abs(), V2::new(0.5 * (x1 + x2), h)),
            _ => (0.0, V2::new(0.0, 0.0)),
        }
    }
}

fn pair_key(a: Solid, b: Solid) -> (Solid, Solid) {
    if a <= b {
        (a, b)
    } else {
        (b, a)
    }
}

/// Throats with a one-sided meniscus in `prev` (air on one side only) that are open now.
pub(super) fn entry_events(
    geom: &Geom,
    prev: &Front,
    pressure: f64,
    gamma: f64,
    now: &FastSet<(Solid, Solid)>,
) -> Vec<EntryEvent> {
    let mut seen = FastSet::default();
    let mut keys: Vec<&(Solid, Solid)> = prev.air_keys.iter().collect();
    keys.sort();
    let n = geom.input.positions.len();
    let (lo, hi) = (prev.pressure.min(pressure), prev.pressure.max(pressure));
    let mut out = Vec::new();
    for &&(a, b) in &keys {
        if prev.air_keys.contains(&(b, a)) || now.contains(&(a, b)) || now.contains(&(b, a)) {
            continue;
        }
        if matches!(a, Solid::Particle(i) if i >= n) || matches!(b, Solid::Particle(i) if i >= n) {
            continue;
        }
        if !seen.insert(pair_key(a, b)) {
            continue;
        }
        let (g, position) = geom.gap(a, b);
        if g <= 2.0 * geom.r {
            continue;
        }
        let p_entry = (4.0 * gamma / g).clamp(lo, hi);
        let (a, b) = pair_key(a, b);
        out.push(EntryEvent { throat: [a, b], position, pressure: p_entry });
    }
    out
}

/// The smallest p > pressure at which a closed throat on the front (air on one side) opens,
/// p = 4 gamma / gap, provided the middle of the throat is not blocked by a third solid then.
pub(super) fn next_entry(
    geom: &Geom,
    grid: &CellGrid,
    now: &FastSet<(Solid, Solid)>,
    pressure: f64,
    gamma: f64,
) -> Option<f64> {
    let (w, h) = (geom.input.width, geom.input.height);
    let mut best: Option<f64> = None;
    for &(a, b) in now {
        if now.contains(&(b, a)) {
            continue;
        }
        let (g, m) = geom.gap(a, b);
        if g <= 0.0 || g >= 2.0 * geom.r {
            continue;
        }
        let p_open = 4.0 * gamma / g;
        if p_open <= pressure || best.is_some_and(|bp| p_open >= bp) {
            continue;
        }
        let half = 0.5 * g;
        let involved = |s: Solid| a == s || b == s;
        let mut blocked = (!involved(Solid::LeftFace) && m.x < half)
            || (!involved(Solid::RightFace) && w - m.x < half)
            || (!involved(Solid::Bottom) && m.y < half)
            || (!involved(Solid::LeftRim) && (m - V2::new(0.0, h)).norm() < half)
            || (!involved(Solid::RightRim) && (m - V2::new(w, h)).norm() < half);
        if !blocked {
            grid.for_each_near(m, |k| {
                if !involved(Solid::Particle(k))
                    && (m - geom.input.positions[k]).norm() < geom.input.radii[k] + half
                {
                    blocked = true;
                }
            });
        }
        if !blocked {
            best = Some(p_open);
        }
    }
    best
}
