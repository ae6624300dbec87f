//! Drying driven by evaporation (docs/drying.md, "Evaporation control"): the water that has left
//! is the control, and the capillary pressure is the one at which the exact front of the current
//! arrangement holds exactly the water that is left.
//!
//! For a fixed arrangement and fixed drainage marks the front's water deficit grows with the
//! pressure (a smaller probe reaches everywhere a larger one did), so the pressure is found by a
//! bracketing search (Illinois false position on ln p). Where the deficit jumps (a throat opens
//! and a pore drains: a Haines jump), no pressure holds the target: the pore is taken as invaded
//! (its drainage marks kept) and the search repeats at the same water, which lands at a lower
//! pressure: the menisci relax while the water redistributes.

use crate::error::{Error, Result};
use crate::front::{EntryEvent, Front};

/// Absolute tolerance of the volume match, kg/m^2 (0.1 nm of water over the top face).
pub const WATER_TOLERANCE_ABS: f64 = 1e-7;
/// Relative tolerance of the volume match.
pub const WATER_TOLERANCE_REL: f64 = 1e-6;
/// Relative width of a pressure bracket at which the deficit is taken to jump.
const JUMP_WIDTH: f64 = 1e-10;
/// Most jumps resolved in one search, and most evaluations per bracket.
const MAX_JUMPS: usize = 64;
const MAX_ITERATIONS: usize = 200;

/// The volume-match tolerance (kg/m^2) for a target deficit (kg/m^2).
pub fn water_tolerance(target: f64) -> f64 {
    WATER_TOLERANCE_ABS.max(WATER_TOLERANCE_REL * target.abs())
}

/// Rewetting of the surface when the pressure reaches a threshold (the paper's Fig. 3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Curing {
    /// Pressure at which the surface is rewetted, Pa; with `relative_to_entry`, the fraction of
    /// the current front's next entry pressure (0 < threshold <= 1).
    pub threshold: f64,
    /// Pressure the rewetting brings the water back to, Pa (below the threshold); with
    /// `relative_to_entry`, a fraction of the entry pressure as `threshold` is.
    pub rewet_to: f64,
    /// Water added at the surface while rewetting, kg/m^2 per real second (evaporation stops).
    pub rewet_rate: f64,
    /// Threshold and rewet_to relative to the pressure at which the front's widest throat would
    /// let air in (`Front::next_entry_pressure`), so that they follow the scene rather than a
    /// pressure measured on another one.
    pub relative_to_entry: bool,
}

impl Curing {
    /// The pressure at which rewetting starts for a front whose next entry pressure is
    /// `next_entry` (Pa; None: no throat can open, so no rewetting is needed), Pa.
    pub fn start_pressure(&self, next_entry: Option<f64>) -> f64 {
        match (self.relative_to_entry, next_entry) {
            (false, _) => self.threshold,
            (true, Some(entry)) => self.threshold * entry,
            (true, None) => f64::INFINITY,
        }
    }

    /// The pressure a rewetting that started at `started_at` (Pa) brings the water back to, Pa.
    /// Relative: rewet_to / threshold of the start pressure (rewet_to x the entry pressure when
    /// it started right at the threshold).
    pub fn end_pressure(&self, started_at: f64) -> f64 {
        if self.relative_to_entry {
            self.rewet_to / self.threshold * started_at
        } else {
            self.rewet_to
        }
    }
}

/// What drives the drying.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Control {
    /// The pressure rises at the scene's rate on the pseudo-time scale (the paper's scheme).
    Pressure,
    /// Water evaporates at `rate` kg/m^2 per second of real time; the pressure follows.
    Evaporation { rate: f64 },
}

/// The result of one search.
#[derive(Debug)]
pub struct Found {
    /// Pa.
    pub pressure: f64,
    pub front: Front,
    /// Air entries of the accepted front and of the jumps on the way, in order.
    pub entry_events: Vec<EntryEvent>,
    /// The pressures (Pa) of the deficit jumps resolved.
    pub jumps: Vec<f64>,
    pub evaluations: usize,
}

struct Probe {
    x: f64,
    miss: f64,
    front: Front,
}

/// The fronts of one search, counted.
struct Prober<'e> {
    evaluate: &'e mut dyn FnMut(f64, Option<&Front>) -> Result<Front>,
    deficit: &'e dyn Fn(&Front) -> f64,
    target: f64,
    evaluations: usize,
}

impl Prober<'_> {
    /// The front at ln p = `x` with the drainage of `prev`, and how far it misses the target.
    fn probe(&mut self, x: f64, prev: Option<&Front>) -> Result<Probe> {
        self.evaluations += 1;
        let front = (self.evaluate)(x.exp(), prev)?;
        Ok(Probe { x, miss: (self.deficit)(&front) - self.target, front })
    }
}

/// How the bracketing from a guess ends.
// Returned once per bracket and taken apart at once: boxing the fronts would only allocate.
#[allow(clippy::large_enum_variant)]
enum Bracket {
    /// A probe within the tolerance.
    Hit(Probe),
    /// Even p_max leaves less deficit than the target.
    Short,
    /// Even p_min leaves more: the water an invaded pore displaces cannot be held.
    Floor(Probe),
    /// The first holds less deficit than the target, the second more.
    Pair(Probe, Probe),
}

/// How the false-position iteration in a bracket ends.
#[allow(clippy::large_enum_variant)]
enum Narrowed {
    /// A probe within the tolerance.
    Hit(Probe),
    /// The bracket shrank to `JUMP_WIDTH` around a jump of the deficit: its two sides.
    Jump(Probe, Probe),
}

/// The search's answer from an accepted probe: its front, the entries of the jumps on the way
/// followed by its own, the jumps and the evaluations.
fn found(p: Probe, entries: Vec<EntryEvent>, jumps: Vec<f64>, evaluations: usize) -> Option<Found> {
    let mut entry_events = entries;
    entry_events.extend(p.front.entry_events.iter().copied());
    Some(Found { pressure: p.x.exp(), front: p.front, entry_events, jumps, evaluations })
}

/// The pressure in [`p_min`, `p_max`] (Pa) at which `evaluate(p, previous)` holds the deficit
/// `target` (kg/m^2, `deficit(front)`), starting the bracket at `guess`. `None` if even `p_max`
/// leaves less deficit than the target. A target below the deficit at `p_min` gives `p_min`.
#[allow(clippy::too_many_arguments)]
pub fn pressure_for_deficit(
    evaluate: &mut dyn FnMut(f64, Option<&Front>) -> Result<Front>,
    deficit: &dyn Fn(&Front) -> f64,
    target: f64,
    guess: f64,
    previous: Option<&Front>,
    p_min: f64,
    p_max: f64,
) -> Result<Option<Found>> {
    if !(p_min > 0.0 && p_max > p_min && target.is_finite()) {
        return Err(Error::invalid(
            "target",
            format!("no search in [{p_min}, {p_max}] Pa for a deficit of {target} kg/m^2"),
        ));
    }
    let tol = water_tolerance(target);
    let mut prober = Prober { evaluate, deficit, target, evaluations: 0 };
    let mut entries: Vec<EntryEvent> = Vec::new();
    let mut jumps: Vec<f64> = Vec::new();
    let mut invaded: Option<Front> = None;
    // The lower side of the last jump: where the pore drains at constant pressure when its
    // invasion cannot be absorbed by the menisci.
    let mut held: Option<Probe> = None;
    let mut guess = guess.clamp(p_min, p_max);
    for _ in 0..=MAX_JUMPS {
        let prev = invaded.as_ref().or(previous);
        let x_range = (p_min.ln(), p_max.ln());
        let (lo, hi) = match bracket(&mut prober, prev, guess.ln(), x_range, tol)? {
            Bracket::Hit(p) => return Ok(found(p, entries, jumps, prober.evaluations)),
            Bracket::Short => return Ok(None),
            // The pore drains at its entry pressure (the jump's lower side) for now.
            Bracket::Floor(p) => {
                return Ok(match held {
                    Some(h) => found(h, Vec::new(), Vec::new(), prober.evaluations),
                    None => found(p, entries, jumps, prober.evaluations),
                })
            }
            Bracket::Pair(lo, hi) => (lo, hi),
        };
        let (lo, hi) = match false_position(&mut prober, prev, lo, hi, tol)? {
            Narrowed::Hit(p) => return Ok(found(p, entries, jumps, prober.evaluations)),
            Narrowed::Jump(lo, hi) => (lo, hi),
        };
        // A jump: the deficit passes the target without meeting it. Take the pore as invaded and
        // search again at the same water. A jump that the marks do not remove (the same pressure
        // twice) is held at its lower side: the pore drains there at constant pressure.
        let p_jump = hi.x.exp();
        if jumps.last().is_some_and(|&q| (q - p_jump).abs() <= 1e-9 * q) {
            return Ok(match held {
                Some(h) => found(h, Vec::new(), Vec::new(), prober.evaluations),
                None => found(lo, entries, jumps, prober.evaluations),
            });
        }
        if held.is_none() {
            held = Some(Probe { x: lo.x, miss: lo.miss, front: lo.front });
        }
        jumps.push(p_jump);
        entries.extend(hi.front.entry_events.iter().copied());
        guess = p_jump;
        invaded = Some(hi.front);
    }
    Err(Error::simulation(
        "pressure",
        None,
        None,
        format!("more than {MAX_JUMPS} deficit jumps in one search"),
    ))
}

/// From the probe at ln p = `x0`, steps of ln 2 within `(x_min, x_max)` until the target lies
/// between two probes (or one meets it).
fn bracket(
    prober: &mut Prober,
    prev: Option<&Front>,
    x0: f64,
    (x_min, x_max): (f64, f64),
    tol: f64,
) -> Result<Bracket> {
    let first = prober.probe(x0, prev)?;
    if first.miss.abs() <= tol {
        return Ok(Bracket::Hit(first));
    }
    if first.miss < 0.0 {
        let mut lo = first;
        loop {
            let x = (lo.x + std::f64::consts::LN_2).min(x_max);
            let p = prober.probe(x, prev)?;
            if p.miss.abs() <= tol {
                return Ok(Bracket::Hit(p));
            }
            if p.miss > 0.0 {
                return Ok(Bracket::Pair(lo, p));
            }
            if x >= x_max {
                return Ok(Bracket::Short);
            }
            lo = p;
        }
    } else {
        let mut hi = first;
        loop {
            let x = (hi.x - std::f64::consts::LN_2).max(x_min);
            let p = prober.probe(x, prev)?;
            if p.miss.abs() <= tol {
                return Ok(Bracket::Hit(p));
            }
            if p.miss > 0.0 && x <= x_min {
                return Ok(Bracket::Floor(p));
            }
            if p.miss < 0.0 {
                return Ok(Bracket::Pair(p, hi));
            }
            hi = p;
        }
    }
}

/// Illinois false position on ln p inside the bracket (`lo`, `hi`), until a probe meets the
/// target or the bracket shrinks to a jump.
fn false_position(
    prober: &mut Prober,
    prev: Option<&Front>,
    mut lo: Probe,
    mut hi: Probe,
    tol: f64,
) -> Result<Narrowed> {
    let (mut weight_lo, mut weight_hi) = (1.0, 1.0);
    let mut side = 0i8;
    for _ in 0..MAX_ITERATIONS {
        if hi.x - lo.x <= JUMP_WIDTH * hi.x.abs().max(1.0) {
            return Ok(Narrowed::Jump(lo, hi));
        }
        let (f_lo, f_hi) = (weight_lo * lo.miss, weight_hi * hi.miss);
        let mut x = (lo.x * f_hi - hi.x * f_lo) / (f_hi - f_lo);
        if !(x > lo.x && x < hi.x) {
            x = 0.5 * (lo.x + hi.x);
        }
        let p = prober.probe(x, prev)?;
        if p.miss.abs() <= tol {
            return Ok(Narrowed::Hit(p));
        }
        if p.miss < 0.0 {
            lo = p;
            weight_lo = 1.0;
            if side == -1 {
                weight_hi *= 0.5;
            }
            side = -1;
        } else {
            hi = p;
            weight_hi = 1.0;
            if side == 1 {
                weight_lo *= 0.5;
            }
            side = 1;
        }
    }
    Err(Error::simulation(
        "pressure",
        None,
        None,
        format!(
            "no pressure holds the deficit {} kg/m^2 after {MAX_ITERATIONS} steps (bracket {} - {} Pa)",
            prober.target,
            lo.x.exp(),
            hi.x.exp()
        ),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::forces::capillary::CapillaryModel;
    use crate::front::{compute, FrontInput};
    use nalgebra::Vector2;

    const GAMMA: f64 = 0.07275;

    /// Five 20 um disks on the bottom across the mold, gaps 1.5 um except one of `gap`.
    fn row(gap: f64) -> (Vec<Vector2<f64>>, Vec<f64>, f64, f64) {
        let (r, a0) = (20e-6, 1.5e-6);
        let mut gaps = [a0; 6];
        gaps[3] = gap;
        let (mut x, mut pos) = (gaps[0], Vec::new());
        for g in &gaps[1..] {
            pos.push(Vector2::new(x + r, r + a0));
            x += 2.0 * r + g;
        }
        (pos, vec![r; 5], x, 2.0 * r + a0 + 10e-6)
    }

    fn solve(
        pos: &[Vector2<f64>],
        radii: &[f64],
        w: f64,
        h: f64,
        target: f64,
        guess: f64,
    ) -> Option<Found> {
        let input = FrontInput { positions: pos, radii, width: w, height: h, near_pairs: None };
        // The previous front, at the guess (drainage marks and entry events are relative to it).
        let previous = compute(&input, guess, GAMMA, CapillaryModel::Balanced, None).unwrap();
        let mut evaluate = |p: f64, prev: Option<&Front>| {
            compute(&input, p, GAMMA, CapillaryModel::Balanced, prev)
        };
        let deficit = |f: &Front| f.water_loss(1000.0);
        pressure_for_deficit(&mut evaluate, &deficit, target, guess, Some(&previous), 1e-3, 1e6)
            .expect("search")
    }

    #[test]
    fn the_pressure_found_is_the_one_whose_front_holds_that_water() {
        let (pos, radii, w, h) = row(1.5e-6);
        let input =
            FrontInput { positions: &pos, radii: &radii, width: w, height: h, near_pairs: None };
        for p0 in [2e3, 2e4, 6e4] {
            let target = compute(&input, p0, GAMMA, CapillaryModel::Balanced, None)
                .unwrap()
                .water_loss(1000.0);
            for guess in [p0 / 7.0, p0 / 2.0] {
                let found =
                    solve(&pos, &radii, w, h, target, guess).expect("a pressure below 1 MPa");
                assert!((found.front.water_loss(1000.0) - target).abs() <= water_tolerance(target));
                assert!((found.pressure / p0 - 1.0).abs() < 1e-3, "{} vs {p0}", found.pressure);
                assert!(found.jumps.is_empty());
            }
        }
        // More water gone than the front at p_max can hold: no pressure.
        assert!(solve(&pos, &radii, w, h, 1.0, 1e4).is_none());
    }

    #[test]
    fn air_entering_a_throat_lowers_the_pressure_at_the_same_water() {
        // The wide throat opens at p_e = 4 gamma / gap; just past the deficit the front held
        // before it, the search meets the jump, lets the air in and lands below p_e.
        let gap = 6.5e-6;
        let (pos, radii, w, h) = row(gap);
        let input =
            FrontInput { positions: &pos, radii: &radii, width: w, height: h, near_pairs: None };
        let p_e = 4.0 * GAMMA / gap;
        let before = compute(&input, p_e * (1.0 - 1e-6), GAMMA, CapillaryModel::Balanced, None)
            .unwrap()
            .water_loss(1000.0);
        let after = compute(&input, p_e * (1.0 + 1e-6), GAMMA, CapillaryModel::Balanced, None)
            .unwrap()
            .water_loss(1000.0);
        assert!(after > before * 1.01, "a jump: {before} -> {after}");
        let target = before + 0.5 * (after - before);
        let found = solve(&pos, &radii, w, h, target, 0.5 * p_e).expect("found");
        assert_eq!(found.jumps.len(), 1);
        assert!((found.jumps[0] / p_e - 1.0).abs() < 1e-6, "{} vs {p_e}", found.jumps[0]);
        assert!(found.pressure < p_e * (1.0 - 1e-3), "{} not below {p_e}", found.pressure);
        assert!((found.front.water_loss(1000.0) - target).abs() <= water_tolerance(target));
        assert!(found
            .entry_events
            .iter()
            .any(|e| e.throat
                == [crate::front::Solid::Particle(2), crate::front::Solid::Particle(3)]));
    }
}
