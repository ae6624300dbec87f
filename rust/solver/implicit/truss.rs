//! The imaginary truss of paper 2.3: joints at the particle centres, members between the pairs
//! within the force cutoff and the particle-face contacts, its residual, stiffness and potential
//! energy, and the iteration that moves it to equilibrium at one capillary pressure.

use nalgebra::Vector2;
use nalgebra_sparse::{CooMatrix, CsrMatrix};

use super::linear::solve_linear;
use super::listed::Listed;
use super::options::{ImplicitOptions, Stiffness};
use crate::error::Result;
use crate::forces::capillary::CapillaryModel;
use crate::forces::faces::{face_gaps, face_potential};
use crate::forces::InterparticleLaw;
use crate::front::{self, EntryEvent, Front, FrontInput, NearPairs};
use crate::neighbors::NeighborList;

type V2 = Vector2<f64>;

/// Largest trust radius, as a fraction of the smallest particle radius (as the explicit engine's
/// step limit, `MAX_STEP_FRACTION_OF_RADIUS`): no particle passes through another.
pub const TRUST_FRACTION_OF_RADIUS: f64 = 0.25;
/// Halvings of the line search before the smallest step is taken anyway.
const LINE_SEARCH_HALVINGS: u32 = 8;
/// The force criterion's resolution in force steps of the hard cutoff: with a hard cutoff a joint
/// whose members cross it has no equilibrium closer than the step (a few members can cross at one
/// joint), so a tolerance below that is met by no iteration (docs/implicit.md).
pub const CUTOFF_STEPS: f64 = 4.0;
/// Armijo's share of the first-order decrease of Pi.
const ARMIJO: f64 = 1e-4;
/// Bounds of the line search's step fraction.
const MIN_FRACTION: f64 = 1.0 / 64.0;
const MAX_FRACTION: f64 = 4.0;

/// The truss of one specimen: everything an equilibrium search needs besides the positions.
#[derive(Debug, Clone)]
pub struct Truss {
    pub law: InterparticleLaw,
    /// Radii in input order, m.
    pub radii: Vec<f64>,
    /// Mold width, m.
    pub width: f64,
    /// Rim height H, m.
    pub height: f64,
    /// Surface tension, N/m.
    pub gamma: f64,
    pub capillary: CapillaryModel,
    /// Buoyant weight per particle, N (empty: no gravity).
    pub weights: Vec<f64>,
    /// The capillary loads off (a truss under `extra` loads only, for tests).
    pub capillary_on: bool,
    /// Zero a_z of the force law, m.
    zero_gap: f64,
    /// Stiffness scale of the regularisation, N/m.
    pub(super) reference_stiffness: f64,
    /// The resolution of the force criterion, N: `CUTOFF_STEPS` x the force step of the hard
    /// cutoff for the largest pair (0 with a tapered cutoff).
    pub force_resolution: f64,
}

/// The state a converged step leaves.
#[derive(Debug, Clone)]
pub struct Equilibrium {
    /// Positions, input order, m.
    pub positions: Vec<V2>,
    /// The front at these positions (`None` without capillary loads).
    pub front: Option<Front>,
    /// The air entries of all the step's fronts.
    pub entries: Vec<EntryEvent>,
    pub iterations: u32,
    /// Largest |R_i| / largest member force at the end.
    pub force_ratio: f64,
    /// Last displacement / first displacement.
    pub displacement_ratio: f64,
    /// Steps of the FIRE fallback that found it (0: the truss iteration did).
    pub fire_steps: u32,
}

/// An attempt that did not converge: the residual it reached.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NotConverged {
    pub iterations: u32,
    /// Largest |R_i|, N.
    pub residual: f64,
    pub force_ratio: f64,
    pub displacement_ratio: f64,
}

/// Forces of the truss at one configuration.
pub(super) struct Evaluation {
    pub(super) residual: Vec<V2>,
    /// Largest member force, N.
    pub(super) member_max: f64,
    /// Per joint, the sum of |dF/da| of its members and faces, N/m: a bound on the joint's
    /// stiffness (Gershgorin) for the stable time step of the FIRE fallback.
    pub(super) stiffness_bound: Vec<f64>,
}

/// The zero of the force law between the repulsion and the attraction, m: bisection on F(a)
/// between the parabola's vertex side (F < 0) and the attraction maximum side (F > 0).
fn force_zero(law: &InterparticleLaw) -> f64 {
    let f = |a: f64| law.force(a, 1.0).0;
    let a0 = law.equilibrium_distance_2d();
    let (mut lo, mut hi) = (a0, a0);
    // Widen until the signs bracket the zero (the law is < 0 below it, > 0 above it).
    let mut step = 0.01 * a0.max(1e-9);
    for _ in 0..200 {
        if f(lo) < 0.0 {
            break;
        }
        lo -= step;
        step *= 2.0;
    }
    let mut step = 0.01 * a0.max(1e-9);
    for _ in 0..200 {
        if f(hi) > 0.0 || hi >= law.cutoff() {
            break;
        }
        hi = (hi + step).min(law.cutoff());
        step *= 2.0;
    }
    if !(f(lo) < 0.0 && f(hi) > 0.0) {
        return a0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if f(mid) < 0.0 {
            lo = mid
        } else {
            hi = mid
        }
    }
    0.5 * (lo + hi)
}

/// A listed pair as a truss member at positions `x` (m): (i, j, surface gap m, unit vector from
/// i to j, centre distance m), or `None` beyond the force cutoff (coincident centres: along x).
fn member(
    p: &crate::neighbors::Pair,
    x: &[V2],
    cutoff: f64,
) -> Option<(usize, usize, f64, V2, f64)> {
    let (i, j) = (p.i as usize, p.j as usize);
    let d = x[j] - x[i];
    let dist = d.norm();
    let a = dist - p.radius_sum;
    if a >= cutoff {
        return None;
    }
    let n = if dist > 0.0 { d / dist } else { V2::new(1.0, 0.0) };
    Some((i, j, a, n, dist))
}

/// Member stiffness (N/m) of a member at gap `a` (m) carrying force `f` (N, > 0 attraction) with
/// tangent `df` (N/m): the secant through the zero a_z of the law, F / (a - a_z) (Eq. 6's member
/// stiffness, paper 2.3), or the positive tangent.
#[inline]
pub fn member_stiffness(kind: Stiffness, a: f64, zero_gap: f64, f: f64, df: f64) -> f64 {
    let secant = if (a - zero_gap).abs() > 1e-6 * zero_gap.abs().max(1e-12) {
        f / (a - zero_gap)
    } else {
        df
    };
    let k = match kind {
        Stiffness::Tangent if df > 0.0 => df,
        _ => secant,
    };
    if k.is_finite() {
        k.max(0.0)
    } else {
        0.0
    }
}

impl Truss {
    pub fn new(
        law: InterparticleLaw,
        radii: Vec<f64>,
        width: f64,
        height: f64,
        gamma: f64,
        capillary: CapillaryModel,
        weights: Vec<f64>,
    ) -> Self {
        let zero_gap = force_zero(&law);
        let r_min = radii.iter().copied().fold(f64::INFINITY, f64::min);
        let k = law.force(zero_gap, r_min.max(1e-12)).1.abs();
        let reference_stiffness =
            if k > 0.0 && k.is_finite() { k } else { law.f_p() * law.transition() };
        let r_max = radii.iter().copied().fold(0.0, f64::max);
        let below_cutoff = law.cutoff() * (1.0 - 1e-12);
        let step = law.force(below_cutoff, r_max).0.abs();
        let force_resolution = if step.is_finite() { CUTOFF_STEPS * step } else { 0.0 };
        Truss {
            law,
            radii,
            width,
            height,
            gamma,
            capillary,
            weights,
            capillary_on: true,
            zero_gap,
            reference_stiffness,
            force_resolution,
        }
    }

    /// The force criterion's resolution, N (see `CUTOFF_STEPS`).
    pub fn force_resolution(&self) -> f64 {
        self.force_resolution
    }

    /// The zero of the force law used by the secant, m.
    pub fn zero_gap(&self) -> f64 {
        self.zero_gap
    }

    pub(super) fn r_min(&self) -> f64 {
        self.radii.iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// The front at `x` (m) and `pressure` (Pa), its touching pairs taken from `near` where they
    /// hold them all (the same front with them or without).
    pub(super) fn front_at(
        &self,
        x: &[V2],
        pressure: f64,
        previous: Option<&Front>,
        near: Option<NearPairs>,
    ) -> Result<Option<Front>> {
        if !self.capillary_on || pressure <= 0.0 {
            return Ok(None);
        }
        let input = FrontInput {
            positions: x,
            radii: &self.radii,
            width: self.width,
            height: self.height,
            near_pairs: near,
        };
        front::compute(&input, pressure, self.gamma, self.capillary, previous).map(Some)
    }

    /// The joint loads at `x` (m) and `pressure` (Pa): the capillary forces of a front rebuilt
    /// there (replacing `front`, with it, or else `previous`, as the air it keeps; its air
    /// entries appended to `entries`) plus the `extra` loads (N); `near`: the front's near pairs.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn loads_at(
        &self,
        x: &[V2],
        pressure: f64,
        near: Option<NearPairs>,
        front: &mut Option<Front>,
        previous: Option<&Front>,
        extra: Option<&[V2]>,
        entries: &mut Vec<EntryEvent>,
    ) -> Result<Vec<V2>> {
        let new_front = self.front_at(x, pressure, front.as_ref().or(previous), near)?;
        if let Some(f) = &new_front {
            entries.extend(f.entry_events.iter().copied());
        }
        *front = new_front;
        let mut loads = match front {
            Some(f) => f.forces.clone(),
            None => vec![V2::zeros(); x.len()],
        };
        if let Some(extra) = extra {
            for (l, e) in loads.iter_mut().zip(extra) {
                *l += e;
            }
        }
        Ok(loads)
    }

    pub(super) fn neighbors(&self, x: &[V2], skin: f64) -> NeighborList {
        let mut list = NeighborList::new(self.law.cutoff(), skin);
        list.build(x, &self.radii, false);
        list
    }

    /// Residual forces at `x` with the loads `loads` (N per particle) and the gravity loads.
    pub(super) fn evaluate(&self, x: &[V2], list: &NeighborList, loads: &[V2]) -> Evaluation {
        let mut r: Vec<V2> = loads.to_vec();
        let mut member_max = 0.0_f64;
        let mut bound = vec![0.0_f64; x.len()];
        let cutoff = self.law.cutoff();
        for p in &list.pairs {
            let Some((i, j, a, n, _)) = member(p, x, cutoff) else { continue };
            let (f, df) = self.law.force(a, p.effective_radius);
            r[i] += n * f;
            r[j] -= n * f;
            member_max = member_max.max(f.abs());
            bound[i] += df.abs();
            bound[j] += df.abs();
        }
        for (i, xi) in x.iter().enumerate() {
            for (a, towards) in face_gaps(*xi, self.radii[i], self.width) {
                if a < cutoff {
                    let (f, df) = self.law.face(a, self.radii[i]);
                    r[i] += towards * f;
                    member_max = member_max.max(f.abs());
                    bound[i] += df.abs();
                }
            }
            if let Some(w) = self.weights.get(i) {
                r[i].y -= w;
            }
        }
        Evaluation { residual: r, member_max, stiffness_bound: bound }
    }

    /// The regularised stiffness matrix (2N x 2N, CSR) at `x`: the members' stiffness K plus, on
    /// each joint's diagonal, lambda (K_ii + k_ref) (Levenberg-Marquardt), k_ref and |R_i| / `reach`,
    /// which keeps the step of a joint without members (pushed by the front alone) near `reach`
    /// and fades as R vanishes (so the equilibrium is that of K d = R).
    fn stiffness(
        &self,
        x: &[V2],
        list: &NeighborList,
        kind: Stiffness,
        lambda: f64,
        residual: &[V2],
        reach: f64,
    ) -> CsrMatrix<f64> {
        let n = x.len();
        let mut coo = CooMatrix::new(2 * n, 2 * n);
        let mut diagonal = vec![[0.0_f64; 3]; n]; // xx, xy, yy of each joint's block
        let cutoff = self.law.cutoff();
        let push_block = |coo: &mut CooMatrix<f64>, r: usize, c: usize, b: [f64; 3], sign: f64| {
            coo.push(2 * r, 2 * c, sign * b[0]);
            coo.push(2 * r, 2 * c + 1, sign * b[1]);
            coo.push(2 * r + 1, 2 * c, sign * b[1]);
            coo.push(2 * r + 1, 2 * c + 1, sign * b[2]);
        };
        for p in &list.pairs {
            let Some((i, j, a, n, dist)) = member(p, x, cutoff) else { continue };
            let (f, df) = self.law.force(a, p.effective_radius);
            let k = member_stiffness(kind, a, self.zero_gap, f, df);
            // Geometric stiffness of a member in tension: F / d across the member.
            let g = if f > 0.0 && dist > 0.0 { f / dist } else { 0.0 };
            let b =
                [k * n.x * n.x + g * n.y * n.y, (k - g) * n.x * n.y, k * n.y * n.y + g * n.x * n.x];
            for (slot, v) in diagonal[i].iter_mut().zip(b) {
                *slot += v;
            }
            for (slot, v) in diagonal[j].iter_mut().zip(b) {
                *slot += v;
            }
            push_block(&mut coo, i, j, b, -1.0);
            push_block(&mut coo, j, i, b, -1.0);
        }
        for (i, xi) in x.iter().enumerate() {
            for (a, t) in face_gaps(*xi, self.radii[i], self.width) {
                if a < cutoff {
                    let (f, df) = self.law.face(a, self.radii[i]);
                    let k = member_stiffness(kind, a, self.zero_gap, f, df);
                    diagonal[i][0] += k * t.x * t.x;
                    diagonal[i][1] += k * t.x * t.y;
                    diagonal[i][2] += k * t.y * t.y;
                }
            }
        }
        let floor = self.reference_stiffness;
        for (i, b) in diagonal.iter().enumerate() {
            let free = residual[i].norm() / reach;
            // k_ref itself on every diagonal: the soft modes (mechanisms of the truss) move by
            // about R / k_ref instead of the trust radius.
            let soft = floor + free;
            let b = [
                b[0] + lambda * (b[0] + floor) + soft,
                b[1],
                b[2] + lambda * (b[2] + floor) + soft,
            ];
            push_block(&mut coo, i, i, b, 1.0);
        }
        CsrMatrix::from(&coo)
    }

    /// Potential energy of the truss with the loads held, J: the members' and faces' potentials
    /// and the weights' minus the work of `loads` (N) from the origin (Eq. 6's Pi = W_int - W_ext;
    /// its gradient is -R).
    fn potential(&self, x: &[V2], list: &NeighborList, loads: &[V2]) -> f64 {
        let cutoff = self.law.cutoff();
        let mut pi = 0.0;
        for p in &list.pairs {
            let a = (x[p.j as usize] - x[p.i as usize]).norm() - p.radius_sum;
            if a < cutoff {
                pi += self.law.potential(a, p.effective_radius);
            }
        }
        for (i, xi) in x.iter().enumerate() {
            pi += face_potential(&self.law, *xi, self.radii[i], self.width);
            if let Some(w) = self.weights.get(i) {
                pi += w * xi.y;
            }
            pi -= loads[i].dot(xi);
        }
        pi
    }

    /// The line search along `step` from `x` (front held) on the residual projected on the step,
    /// g(s) = R(x + s d) . d, the slope of -Pi along the step: its secant zero
    /// s* = g(0) / (g(0) - g(1)) (exact where R is linear along the step; it undoes the over- or
    /// undershoot of the secant stiffness), kept if Pi falls by the Armijo amount; else the full
    /// step, else halvings. `d` is a descent direction of Pi whenever K is positive definite
    /// (g(0) = R^T K^-1 R > 0). Returns the step fraction.
    fn line_search(
        &self,
        x: &[V2],
        step: &[V2],
        list: &NeighborList,
        loads: &[V2],
        r0: &[V2],
    ) -> f64 {
        let moved = |s: f64| -> Vec<V2> { x.iter().zip(step).map(|(p, d)| p + d * s).collect() };
        let slope = |r: &[V2]| r.iter().zip(step).map(|(r, d)| r.dot(d)).sum::<f64>();
        let g0 = slope(r0);
        if !(g0 > 0.0) {
            return 1.0;
        }
        let pi0 = self.potential(x, list, loads);
        // Armijo: Pi falls by at least a small share of the first-order decrease; the tolerance
        // covers rounding in Pi, which sums terms far larger than its change near equilibrium.
        let slack = 1e-12 * (pi0.abs() + 1e-30);
        let accepts =
            |s: f64| self.potential(&moved(s), list, loads) <= pi0 - ARMIJO * s * g0 + slack;
        let g1 = slope(&self.evaluate(&moved(1.0), list, loads).residual);
        if g0 - g1 > 0.0 {
            let best = (g0 / (g0 - g1)).clamp(MIN_FRACTION, MAX_FRACTION);
            if (best - 1.0).abs() > 1e-3 && accepts(best) {
                return best;
            }
        }
        if accepts(1.0) {
            return 1.0;
        }
        let mut s = 0.5;
        for _ in 0..LINE_SEARCH_HALVINGS {
            if accepts(s) {
                return s;
            }
            s *= 0.5;
        }
        s
    }

    /// Largest member force at `x` (input order, m), N.
    pub fn largest_member_force(&self, x: &[V2]) -> f64 {
        let list = self.neighbors(x, 0.0);
        self.evaluate(x, &list, &vec![V2::zeros(); x.len()]).member_max
    }

    /// Moves `start` (input order, m) to equilibrium at `pressure` (Pa), with `extra` loads (N)
    /// besides the capillary ones and gravity; `previous` is the front of the last equilibrium;
    /// the force criterion takes at least `reference_floor` (N) as the largest member force.
    #[allow(clippy::too_many_arguments)]
    pub fn equilibrium(
        &self,
        start: &[V2],
        pressure: f64,
        extra: Option<&[V2]>,
        previous: Option<&Front>,
        options: &ImplicitOptions,
        reference_floor: f64,
    ) -> Result<std::result::Result<Equilibrium, NotConverged>> {
        let n = start.len();
        let mut x = start.to_vec();
        let trust_max = TRUST_FRACTION_OF_RADIUS * self.r_min();
        let mut region = TrustRegion { trust: trust_max, trust_max, lambda: 1e-6 };
        let skin = 2.0 * trust_max;
        let mut front: Option<Front> = None;
        let mut entries = Vec::new();
        let mut first_displacement = None;
        let mut last_displacement = f64::INFINITY;
        let mut report = NotConverged {
            iterations: 0,
            residual: f64::INFINITY,
            force_ratio: f64::INFINITY,
            displacement_ratio: f64::INFINITY,
        };
        for iteration in 1..=options.max_iterations {
            let listed = Listed::new(self.neighbors(&x, skin));
            let near = Some(listed.near_pairs(&x));
            let loads =
                self.loads_at(&x, pressure, near, &mut front, previous, extra, &mut entries)?;
            let list = &listed.list;
            let eval = self.evaluate(&x, list, &loads);
            let unbalanced = eval.residual.iter().map(|r| r.norm()).fold(0.0, f64::max);
            let force_ratio = ratio(unbalanced, eval.member_max.max(reference_floor));
            let displacement_ratio = match first_displacement {
                Some(d0) => ratio(last_displacement, d0),
                None => f64::INFINITY,
            };
            report = NotConverged {
                iterations: iteration - 1,
                residual: unbalanced,
                force_ratio,
                displacement_ratio,
            };
            let displaced_enough = first_displacement.is_none()
                || displacement_ratio <= options.displacement_tolerance
                || last_displacement <= options.displacement_floor;
            let balanced =
                force_ratio <= options.force_tolerance || unbalanced <= self.force_resolution;
            if balanced && displaced_enough {
                return Ok(Ok(Equilibrium {
                    positions: x,
                    front,
                    entries,
                    iterations: iteration - 1,
                    force_ratio,
                    displacement_ratio: if first_displacement.is_some() {
                        displacement_ratio
                    } else {
                        0.0
                    },
                    fire_steps: 0,
                }));
            }
            if !unbalanced.is_finite() {
                break;
            }
            let k = self.stiffness(
                &x,
                list,
                options.stiffness,
                region.lambda,
                &eval.residual,
                trust_max,
            );
            let rhs: Vec<f64> = eval.residual.iter().flat_map(|r| [r.x, r.y]).collect();
            let Some(d) = solve_linear(&k, &rhs, options.linear_solver) else {
                region.singular();
                continue;
            };
            let (step, clipped) = trust_step(&d, n, region.trust);
            let scale = if options.line_search {
                self.line_search(&x, &step, list, &loads, &eval.residual)
            } else {
                1.0
            };
            let trial: Vec<V2> = x.iter().zip(&step).map(|(p, s)| p + s * scale).collect();
            region.follow(scale, clipped);
            let moved = step.iter().map(|s| s.norm()).fold(0.0, f64::max) * scale;
            if first_displacement.is_none() {
                first_displacement = Some(moved);
            }
            last_displacement = moved;
            x = trial;
        }
        report.iterations = options.max_iterations;
        Ok(Err(report))
    }
}

/// The trust radius (m) and the Levenberg-Marquardt weight lambda of the secant iteration.
struct TrustRegion {
    trust: f64,
    trust_max: f64,
    lambda: f64,
}

impl TrustRegion {
    /// No solution of K d = R: more regularisation.
    fn singular(&mut self) {
        self.lambda = (self.lambda * 10.0).min(1e6);
    }

    /// Trust region and regularisation follow the line search, which took `scale` of the step
    /// (`clipped`: the step was held to the trust radius).
    fn follow(&mut self, scale: f64, clipped: bool) {
        if scale >= 0.5 {
            self.lambda = (self.lambda / 3.0).max(1e-9);
            if clipped {
                self.trust = (self.trust * 2.0).min(self.trust_max);
            }
        } else if scale >= 0.25 {
            // A shortened step: keep the trust radius.
        } else {
            self.lambda = (self.lambda * 4.0).min(1e6);
            self.trust = (self.trust * 0.5).max(1e-4 * self.trust_max);
        }
    }
}

/// The displacements of the `n` joints from the solution `d` of K d = R, the largest held to
/// `trust` (m; the step keeps its direction, and a step that is not finite is none), and
/// whether it was held.
fn trust_step(d: &[f64], n: usize, trust: f64) -> (Vec<V2>, bool) {
    let mut step: Vec<V2> = (0..n).map(|i| V2::new(d[2 * i], d[2 * i + 1])).collect();
    let longest = step.iter().map(|s| s.norm()).fold(0.0, f64::max);
    if !longest.is_finite() {
        step.iter_mut().for_each(|s| *s = V2::zeros());
    }
    let clipped = longest > trust;
    if clipped && longest.is_finite() {
        let shrink = trust / longest;
        step.iter_mut().for_each(|s| *s *= shrink);
    }
    (step, clipped)
}

pub(super) fn ratio(a: f64, b: f64) -> f64 {
    if a == 0.0 {
        0.0
    } else if b > 0.0 {
        a / b
    } else {
        f64::INFINITY
    }
}
