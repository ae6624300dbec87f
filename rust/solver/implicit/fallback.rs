//! The fallback of a pressure step that the secant iteration cannot bring to equilibrium: FIRE
//! (Bitzek et al. 2006, the constants of `solver::fire`) on the truss itself, with the water front
//! rebuilt at every step (its touching pairs from the truss's neighbour list where that holds
//! them all, `listed.rs`) and the same two convergence criteria as the truss iteration.
//!
//! Why: in the consolidation stage, chains of surface particles pulled by the menisci have no
//! equilibrium near where they are; every iteration's front follows them, and the secant
//! iteration's steps (Newton-like on a truss with floppy modes and stiff contacts) wander instead
//! of converging (docs/implicit.md). FIRE follows a damped inertial path down the same energy, as
//! the explicit scheme does, and stops where both criteria hold: the state it hands on is an
//! equilibrium by the same test as the truss's.
//!
//! The pseudo-dynamics: joint masses m_i = k_ref (r_i / r_min)^2 (N/m times the square of a
//! dimensionless time), so R_i / m_i is a length and the time step is dimensionless; the stable
//! step follows the stiffest joint, dt_crit = min_i sqrt(2 m_i / S_i) with S_i the sum of |dF/da|
//! of the joint's members (a Gershgorin bound, so dt_crit <= 2 / omega_max); FIRE's step stays
//! within [`DT_MIN`, `DT_MAX`] times it. No joint moves more than the truss's trust radius in a step.
//!
//! Determinism: one thread, sums in input order.

use nalgebra::Vector2;

use super::listed::Listed;
use super::options::ImplicitOptions;
use super::truss::{ratio, Equilibrium, NotConverged, Truss, TRUST_FRACTION_OF_RADIUS};
use crate::error::Result;
use crate::front::Front;
use crate::solver::fire::{ALPHA_START, F_ALPHA, F_DEC, F_INC, N_MIN};

type V2 = Vector2<f64>;

/// Largest FIRE step, in units of dt_crit: dt_crit itself, since the Gershgorin bound makes it at
/// most 2 / omega_max, the stability limit of the semi-implicit Euler step (measured: 1.0 takes
/// the quick specimen to 100 kPa in 27 200 FIRE steps against 42 629 with 0.5; 2.0 fails at
/// 1 kPa).
pub const DT_MAX: f64 = 1.0;
/// Smallest FIRE step, in units of dt_crit.
pub const DT_MIN: f64 = 0.005;
/// First FIRE step, in units of dt_crit.
const DT_START: f64 = 0.1;

impl Truss {
    /// FIRE from `start` (input order, m) to equilibrium at `pressure` (Pa), with `extra` loads
    /// (N) besides the capillary ones and gravity, at most `max_steps` steps; `previous` is the
    /// last equilibrium's front, `reference_floor` (N) the force
    /// criterion's floor as in [`Truss::equilibrium`]. The displacement criterion is the
    /// displacement floor: the largest displacement of the last step at most
    /// `displacement_floor` (m), so the joints have come to rest.
    #[allow(clippy::too_many_arguments)]
    pub fn fire_equilibrium(
        &self,
        start: &[V2],
        pressure: f64,
        extra: Option<&[V2]>,
        previous: Option<&Front>,
        options: &ImplicitOptions,
        reference_floor: f64,
        max_steps: u32,
    ) -> Result<std::result::Result<Equilibrium, NotConverged>> {
        let n = start.len();
        let r_min = self.r_min();
        let reach = TRUST_FRACTION_OF_RADIUS * r_min;
        let skin = 2.0 * reach;
        let mass: Vec<f64> =
            self.radii.iter().map(|r| self.reference_stiffness * (r / r_min).powi(2)).collect();
        let mut x = start.to_vec();
        let mut v = vec![V2::zeros(); n];
        let mut listed = Listed::new(self.neighbors(&x, skin));
        let mut front: Option<Front> = None;
        let mut entries = Vec::new();
        let mut control = FireControl::new();
        let mut last_displacement = f64::INFINITY;
        let mut report = NotConverged {
            iterations: 0,
            residual: f64::INFINITY,
            force_ratio: f64::INFINITY,
            displacement_ratio: f64::INFINITY,
        };
        for step in 0..=max_steps {
            // The list first, so that the front can take its touching pairs from it.
            if listed.drift(&x) > 0.5 * skin {
                listed = Listed::new(self.neighbors(&x, skin));
            }
            let near = Some(listed.near_pairs(&x));
            let loads =
                self.loads_at(&x, pressure, near, &mut front, previous, extra, &mut entries)?;
            let eval = self.evaluate(&x, &listed.list, &loads);
            let unbalanced = eval.residual.iter().map(|r| r.norm()).fold(0.0, f64::max);
            let force_ratio = ratio(unbalanced, eval.member_max.max(reference_floor));
            report = NotConverged {
                iterations: step,
                residual: unbalanced,
                force_ratio,
                displacement_ratio: ratio(last_displacement, reach),
            };
            let balanced =
                force_ratio <= options.force_tolerance || unbalanced <= self.force_resolution;
            if balanced && last_displacement <= options.displacement_floor {
                return Ok(Ok(Equilibrium {
                    positions: x,
                    front,
                    entries,
                    iterations: step,
                    force_ratio,
                    displacement_ratio: 0.0,
                    fire_steps: step,
                }));
            }
            if !unbalanced.is_finite() || step == max_steps {
                break;
            }
            // FIRE's mixing and time-step control with the forces at the current positions.
            control.mix(&mut v, &eval.residual, &mass);
            let dt = control.scale * critical_step(&eval.stiffness_bound, &mass);
            last_displacement = euler_step(&mut x, &mut v, &eval.residual, &mass, dt, reach);
        }
        Ok(Err(report))
    }
}

/// FIRE's mixing and time-step control (Bitzek et al. 2006): the step in units of dt_crit, the
/// mixing weight and the count of steps with positive power.
struct FireControl {
    scale: f64,
    alpha: f64,
    positive: u32,
}

impl FireControl {
    fn new() -> Self {
        FireControl { scale: DT_START, alpha: ALPHA_START, positive: 0 }
    }

    /// With positive power, turns the velocities `v` towards the forces `residual` and, after
    /// `N_MIN` such steps, lengthens the step; otherwise stops the joints and shortens it.
    fn mix(&mut self, v: &mut [V2], residual: &[V2], mass: &[f64]) {
        let (mut power, mut v2, mut f2) = (0.0, 0.0, 0.0);
        for ((vi, ri), m) in v.iter().zip(residual).zip(mass) {
            power += ri.dot(vi);
            v2 += vi.norm_squared() * m;
            f2 += ri.norm_squared() / m;
        }
        if power > 0.0 {
            if f2 > 0.0 {
                let mix = self.alpha * (v2 / f2).sqrt();
                for ((vi, ri), m) in v.iter_mut().zip(residual).zip(mass) {
                    *vi = *vi * (1.0 - self.alpha) + ri * (mix / m);
                }
            }
            self.positive += 1;
            if self.positive > N_MIN {
                self.scale = (self.scale * F_INC).min(DT_MAX);
                self.alpha *= F_ALPHA;
            }
        } else {
            v.iter_mut().for_each(|vi| *vi = V2::zeros());
            self.positive = 0;
            self.scale = (self.scale * F_DEC).max(DT_MIN);
            self.alpha = ALPHA_START;
        }
    }
}

/// The stable step dt_crit = min_i sqrt(2 m_i / S_i) over the joints with members (the
/// Gershgorin bound of the module doc); 1 where no joint has one.
fn critical_step(stiffness_bound: &[f64], mass: &[f64]) -> f64 {
    let dt_crit = stiffness_bound
        .iter()
        .zip(mass)
        .filter(|(s, _)| **s > 0.0)
        .map(|(s, m)| (2.0 * m / s).sqrt())
        .fold(f64::INFINITY, f64::min);
    if dt_crit.is_finite() {
        dt_crit
    } else {
        1.0
    }
}

/// Semi-implicit Euler: the velocities first, then the positions with them, no joint moving
/// more than `reach` (m); returns the largest displacement, m.
fn euler_step(
    x: &mut [V2],
    v: &mut [V2],
    residual: &[V2],
    mass: &[f64],
    dt: f64,
    reach: f64,
) -> f64 {
    for ((vi, ri), m) in v.iter_mut().zip(residual).zip(mass) {
        *vi += ri * (dt / m);
    }
    let longest = v.iter().map(|vi| vi.norm()).fold(0.0, f64::max) * dt;
    if longest > reach {
        let shrink = reach / longest;
        v.iter_mut().for_each(|vi| *vi *= shrink);
    }
    for (xi, vi) in x.iter_mut().zip(v.iter()) {
        *xi += vi * dt;
    }
    longest.min(reach)
}
