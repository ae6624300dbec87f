//! FIRE, the fast inertial relaxation engine (Bitzek, Koskinen, Gähler, Moseler, Gumbsch,
//! Phys. Rev. Lett. 97, 170201, 2006), as a relaxation option beside the damped dynamics of
//! paper 3.2 (`relax_method = "fire"`).
//!
//! The engine's own central-difference step moves the particles without damping; after each step
//! FIRE steers the velocities towards the forces and adapts the time step:
//!
//! - P = sum_i F_i . v_i (the power of the forces);
//! - v <- (1 - a) v + a |v| F / |F| (norms over all degrees of freedom);
//! - P > 0 for more than `N_MIN` steps in a row: dt <- min(dt f_inc, dt_max), a <- a f_a;
//! - P <= 0: dt <- dt f_dec, v <- 0, a <- a_start.
//!
//! The time step is a multiple of the engine's Eq. 8 step at the current positions (with the
//! stiffness guard and the travel limit of the engine), between `dt_min` and `dt_max` times it, so
//! it follows the stiffness as the damped relaxation's does. The convergence criteria are those of
//! the damped relaxation (`solver::relax`).
//!
//! Determinism: P, |v| and |F| are summed over the stored particles in their fixed order on one
//! thread, so the numbers do not depend on the thread count.

use nalgebra::Vector2;

use crate::error::{Error, Result};
use crate::solver::explicit::Engine;

type V2 = Vector2<f64>;

/// Steps with P > 0 before the time step may grow (Bitzek et al.: 5).
pub const N_MIN: u32 = 5;
/// Growth of the time step (Bitzek et al.: 1.1).
pub const F_INC: f64 = 1.1;
/// Cut of the time step after an uphill step (Bitzek et al.: 0.5).
pub const F_DEC: f64 = 0.5;
/// Initial mixing a (Bitzek et al.: 0.1).
pub const ALPHA_START: f64 = 0.1;
/// Decay of the mixing (Bitzek et al.: 0.99).
pub const F_ALPHA: f64 = 0.99;

/// FIRE's time-step bounds, in units of the engine's Eq. 8 step at the current positions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FireOptions {
    /// Largest time step / Eq. 8 step. With the relaxation's beta 0.2 the Eq. 8 step is
    /// 0.4 sqrt(m_min / k_max); 2.5 takes FIRE to the undamped stability limit sqrt(m / k) ...
    /// 2 sqrt(m / k) of a pair, which the velocity restart keeps safe.
    pub dt_max: f64,
    /// Smallest time step / Eq. 8 step.
    pub dt_min: f64,
}

impl Default for FireOptions {
    fn default() -> Self {
        FireOptions { dt_max: 2.5, dt_min: 0.02 }
    }
}

impl FireOptions {
    pub fn validate(&self) -> Result<()> {
        if !(self.dt_min > 0.0
            && self.dt_min.is_finite()
            && self.dt_max >= self.dt_min
            && self.dt_max.is_finite())
        {
            return Err(Error::invalid(
                "fire_dt_max",
                format!(
                    "FIRE's time-step bounds (in units of the Eq. 8 step) need 0 < dt_min <= dt_max, got dt_min = {}, dt_max = {}",
                    self.dt_min, self.dt_max
                ),
            ));
        }
        Ok(())
    }
}

/// The state FIRE carries from step to step.
#[derive(Debug, Clone)]
pub struct Fire {
    options: FireOptions,
    /// Time step in units of the Eq. 8 step.
    scale: f64,
    alpha: f64,
    positive_steps: u32,
    /// Velocity restarts (P <= 0) so far.
    restarts: u64,
}

impl Fire {
    pub fn new(options: FireOptions) -> Result<Self> {
        options.validate()?;
        Ok(Fire {
            options,
            scale: 1.0f64.clamp(options.dt_min, options.dt_max),
            alpha: ALPHA_START,
            positive_steps: 0,
            restarts: 0,
        })
    }

    /// Velocity restarts so far.
    pub fn restarts(&self) -> u64 {
        self.restarts
    }

    /// FIRE's state for a restart file (`crate::restart`).
    pub fn write_state(&self, w: &mut crate::restart::Writer) {
        w.f64(self.scale);
        w.f64(self.alpha);
        w.u64(self.positive_steps as u64);
        w.u64(self.restarts);
    }

    pub fn read_state(&mut self, r: &mut crate::restart::Reader<'_>) -> Result<()> {
        self.scale = r.f64()?;
        self.alpha = r.f64()?;
        self.positive_steps = r.u64()? as u32;
        self.restarts = r.u64()?;
        Ok(())
    }

    /// One undamped step of the engine at FIRE's time step, then FIRE's velocity mixing and
    /// time-step update with the forces at the new positions.
    pub fn step(&mut self, engine: &mut Engine) -> Result<()> {
        let dt = self.scale * engine.dt();
        engine.step_with(dt, 0.0)?;
        let forces: Vec<V2> = engine.particles().force.clone();
        // With friction the spin's power counts too (it is reset with the velocities).
        let spin_power = engine.spin_power();
        let velocities = engine.velocities_mut();
        let (mut power, mut v2, mut f2) = (spin_power, 0.0, 0.0);
        for (v, f) in velocities.iter().zip(&forces) {
            power += f.dot(v);
            v2 += v.norm_squared();
            f2 += f.norm_squared();
        }
        if power > 0.0 {
            if f2 > 0.0 {
                let mix = self.alpha * (v2 / f2).sqrt();
                for (v, f) in velocities.iter_mut().zip(&forces) {
                    *v = *v * (1.0 - self.alpha) + f * mix;
                }
            }
            self.positive_steps += 1;
            if self.positive_steps > N_MIN {
                self.scale = (self.scale * F_INC).min(self.options.dt_max);
                self.alpha *= F_ALPHA;
            }
        } else {
            velocities.iter_mut().for_each(|v| *v = V2::zeros());
            engine.stop_spin();
            self.positive_steps = 0;
            self.scale = (self.scale * F_DEC).max(self.options.dt_min);
            self.alpha = ALPHA_START;
            self.restarts += 1;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::drying::{relaxation_engine_options, DEFAULT_RELAX_BETA, DEFAULT_RELAX_DAMPING};
    use crate::material::Material;
    use crate::solver::explicit::{Effects, EngineOptions};
    use crate::solver::relax::{
        relax, ForceReference, RelaxMethod, RelaxOptions, RelaxOutcome, Relaxation,
    };
    use crate::solver::scenes::random_packing;

    fn relaxation_options() -> EngineOptions {
        let drying = EngineOptions { effects: Effects::relaxation(), ..Default::default() };
        relaxation_engine_options(&drying, DEFAULT_RELAX_DAMPING, DEFAULT_RELAX_BETA).unwrap()
    }

    fn criteria(method: RelaxMethod) -> RelaxOptions {
        RelaxOptions {
            displacement_tolerance: 1e-9,
            force_tolerance: 1e-3,
            max_steps: 200_000,
            force_reference: ForceReference::Initial,
            method,
        }
    }

    #[test]
    fn two_touching_particles_reach_the_equilibrium_gap() {
        let m = Material::fly_ash();
        let r = 6e-6;
        let positions = [V2::new(50e-6, 50e-6), V2::new(50e-6 + 2.0 * r, 50e-6)];
        let options = EngineOptions {
            effects: Effects { faces: false, ..Effects::relaxation() },
            ..relaxation_options()
        };
        let mut e = Engine::new(&positions, &[r; 2], 100e-6, &m, options).unwrap();
        let start = e.max_pair_force();
        let opts = RelaxOptions {
            displacement_tolerance: 1e-15,
            force_tolerance: 1e-9,
            ..criteria(RelaxMethod::Fire(FireOptions::default()))
        };
        let report = relax(&mut e, opts).unwrap();
        assert_eq!(report.outcome, RelaxOutcome::Converged, "{report:?}");
        let p = e.in_input_order(&e.particles().position);
        let gap = (p[1] - p[0]).norm() - 2.0 * r;
        let a0 = e.law().equilibrium_distance_2d();
        // F(gap) = 0 within the force tolerance: |gap - a0| <= 1e-9 F_start / k(a0).
        let k0 = e.law().force(a0, 0.5 * r).1;
        assert!((gap - a0).abs() <= 1e-9 * start / k0 + 1e-15, "gap {gap:e} m vs a0 {a0:e} m");
        assert!(report.steps < 2_000, "{report:?}");
    }

    #[test]
    fn fire_meets_the_damped_relaxations_criteria_with_fewer_force_passes() {
        let m = Material::fly_ash();
        let p = random_packing(0.2e-3, 0.1e-3, 0.0, 4e-6, 32e-6, 0.5, 0.5e-6, 2).unwrap();
        let run = |method| {
            let mut e =
                Engine::new(&p.positions, &p.radii, p.width, &m, relaxation_options()).unwrap();
            let report = relax(&mut e, criteria(method)).unwrap();
            assert_eq!(report.outcome, RelaxOutcome::Converged, "{method:?}: {report:?}");
            (
                e.in_input_order(&e.particles().position),
                report,
                e.stats().force_computations,
                e.energy().potential,
            )
        };
        let (damped, rd, fd, ud) = run(RelaxMethod::Damped);
        let (fire, rf, ff, uf) = run(RelaxMethod::Fire(FireOptions::default()));
        // Both states meet the same criteria (converged above). The flocculating packing has no
        // unique relaxed state within them: the two differ by about the relaxation's own
        // displacements (measured: 2.1 um apart, 3.6 um moved), and FIRE's is the more relaxed one
        // (lower potential energy, smaller unbalanced force).
        let moved = crate::particles::max_displacement(&damped, &p.positions);
        let apart = crate::particles::max_displacement(&damped, &fire);
        assert!(apart < moved, "{apart:e} m apart, {moved:e} m moved");
        assert!(uf <= ud, "potential energy FIRE {uf:e} J vs damped {ud:e} J");
        assert!(rf.force_ratio <= rd.force_ratio, "{rf:?} vs {rd:?}");
        assert!(ff * 3 < fd, "FIRE {ff} force passes vs damped {fd}");
    }

    #[test]
    fn damped_then_fire_keeps_a_damped_relaxation_and_finishes_a_stalled_one_with_fire() {
        let m = Material::fly_ash();
        let p = random_packing(0.2e-3, 0.1e-3, 0.0, 4e-6, 32e-6, 0.5, 0.5e-6, 2).unwrap();
        let engine =
            || Engine::new(&p.positions, &p.radii, p.width, &m, relaxation_options()).unwrap();
        let mut damped = engine();
        let rd = relax(&mut damped, criteria(RelaxMethod::Damped)).unwrap();
        assert_eq!(rd.outcome, RelaxOutcome::Converged);
        // Converged before the turn: the damped path, bit for bit.
        let late =
            RelaxMethod::DampedThenFire { after: rd.steps + 1, fire: FireOptions::default() };
        let mut e = engine();
        assert_eq!(relax(&mut e, criteria(late)).unwrap(), rd);
        assert_eq!(e.particles().position, damped.particles().position);
        // A step limit far below the damped relaxation's steps: damped alone stops unconverged,
        // the turn to FIRE at a quarter of it converges within it.
        let limit = rd.steps / 2;
        let mut alone = engine();
        let stalled = RelaxOptions { max_steps: limit, ..criteria(RelaxMethod::Damped) };
        assert_eq!(relax(&mut alone, stalled).unwrap().outcome, RelaxOutcome::StepLimit);
        let early = RelaxMethod::DampedThenFire { after: limit / 4, fire: FireOptions::default() };
        let mut e = engine();
        let r = relax(&mut e, RelaxOptions { max_steps: limit, ..criteria(early) }).unwrap();
        assert_eq!(r.outcome, RelaxOutcome::Converged, "{r:?} (damped alone took {})", rd.steps);
        // A restart taken after the turn continues the same FIRE.
        let mut a = engine();
        let mut relaxation =
            Relaxation::new(RelaxOptions { max_steps: limit, ..criteria(early) }).unwrap();
        assert!(relaxation.advance(&mut a, limit / 4 + 3).unwrap().is_none());
        let mut w = crate::restart::Writer::new();
        relaxation.write_state(&mut w);
        a.write_state(&mut w);
        let bytes = w.into_raw();
        let mut reader = crate::restart::Reader::raw(&bytes);
        let mut b = engine();
        let mut resumed =
            Relaxation::new(RelaxOptions { max_steps: limit, ..criteria(early) }).unwrap();
        resumed.read_state(&mut reader).unwrap();
        b.read_state(&mut reader).unwrap();
        let ra = relax_rest(&mut relaxation, &mut a);
        let rb = relax_rest(&mut resumed, &mut b);
        assert_eq!(ra, rb);
        assert_eq!(a.particles().position, b.particles().position);
    }

    fn relax_rest(r: &mut Relaxation, e: &mut Engine) -> crate::solver::relax::RelaxReport {
        loop {
            if let Some(report) = r.advance(e, u64::MAX).unwrap() {
                return report;
            }
        }
    }
}
