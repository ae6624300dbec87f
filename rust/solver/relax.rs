//! Relaxation before drying (paper 3.2): the generated packing is geometric, not in equilibrium,
//! so the engine runs at zero capillary pressure until the largest displacement per step and the
//! largest unbalanced force (relative to the largest pair force) both fall below tolerances, or
//! a step limit is reached.
//!
//! The paper relates the *sum* of the unbalanced forces to the largest member force; the sum grows
//! with the particle count, so a tolerance would not carry over between specimen sizes. We use the
//! largest unbalanced force per particle instead (see docs/engine.md).

use crate::error::{require_positive, Error, Result};
use crate::solver::explicit::Engine;
use crate::solver::fire::{Fire, FireOptions};

/// How the relaxation moves the particles.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum RelaxMethod {
    /// The engine's damped dynamics (paper 3.2), with the relaxation's damping.
    #[default]
    Damped,
    /// FIRE (`solver::fire`): undamped steps with velocity mixing and an adaptive time step.
    Fire(FireOptions),
    /// The damped dynamics for `after` steps, then FIRE if not converged by then: a packing that
    /// relaxes in the damped dynamics keeps its path bit for bit, one whose damped relaxation
    /// stalls (a tall specimen's slowly drifting flocs) finishes with FIRE.
    DampedThenFire { after: u64, fire: FireOptions },
}

/// Damped steps before `DampedThenFire` turns to FIRE: 1.65x the 30 278 steps the standard
/// scene's damped relaxation takes, so that scene never reaches it.
pub const DAMPED_STEPS_BEFORE_FIRE: u64 = 50_000;

impl RelaxMethod {
    /// "damped" or "fire" (FIRE with its default time-step bounds).
    pub fn parse(name: &str) -> Result<Self> {
        match name {
            "damped" => Ok(RelaxMethod::Damped),
            "fire" => Ok(RelaxMethod::Fire(FireOptions::default())),
            "damped_then_fire" => Ok(RelaxMethod::DampedThenFire {
                after: DAMPED_STEPS_BEFORE_FIRE,
                fire: FireOptions::default(),
            }),
            other => Err(Error::invalid(
                "relax_method",
                format!("must be \"damped\", \"fire\" or \"damped_then_fire\", got {other:?}"),
            )),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            RelaxMethod::Damped => "damped",
            RelaxMethod::Fire(_) => "fire",
            RelaxMethod::DampedThenFire { .. } => "damped_then_fire",
        }
    }
}

/// What the unbalanced force is related to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ForceReference {
    /// The largest pair force now (the paper's "maximum member force").
    #[default]
    Current,
    /// The largest pair force when the relaxation started: how much of the generator's initial
    /// imbalance is left. Useful where the attraction keeps a flocculating packing drifting, so
    /// the current ratio stays near 1 (docs/engine.md).
    Initial,
}

impl ForceReference {
    pub fn parse(name: &str) -> Result<Self> {
        match name {
            "current" => Ok(ForceReference::Current),
            "initial" => Ok(ForceReference::Initial),
            other => Err(Error::invalid(
                "force_reference",
                format!("must be \"current\" or \"initial\", got {other:?}"),
            )),
        }
    }

    /// The name `parse` reads.
    pub fn name(self) -> &'static str {
        match self {
            ForceReference::Current => "current",
            ForceReference::Initial => "initial",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RelaxOptions {
    /// Largest displacement of any particle in one step, m.
    pub displacement_tolerance: f64,
    /// Largest unbalanced force / largest pair force, dimensionless.
    pub force_tolerance: f64,
    /// Steps after which the relaxation stops unconverged.
    pub max_steps: u64,
    pub force_reference: ForceReference,
    pub method: RelaxMethod,
}

impl Default for RelaxOptions {
    fn default() -> Self {
        RelaxOptions {
            displacement_tolerance: 1e-12,
            force_tolerance: 1e-2,
            max_steps: 200_000,
            force_reference: ForceReference::Current,
            method: RelaxMethod::Damped,
        }
    }
}

impl RelaxOptions {
    pub fn validate(&self) -> Result<()> {
        require_positive("displacement_tolerance", self.displacement_tolerance, "m")?;
        require_positive("force_tolerance", self.force_tolerance, "(ratio)")?;
        if self.max_steps == 0 {
            return Err(Error::invalid("max_steps", "must be at least 1"));
        }
        match self.method {
            RelaxMethod::Fire(fire) | RelaxMethod::DampedThenFire { fire, .. } => {
                fire.validate()?
            }
            RelaxMethod::Damped => {}
        }
        Ok(())
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RelaxOutcome {
    /// Both criteria hold.
    Converged,
    /// `max_steps` reached first.
    StepLimit,
}

impl RelaxOutcome {
    pub fn name(self) -> &'static str {
        match self {
            RelaxOutcome::Converged => "converged",
            RelaxOutcome::StepLimit => "step_limit",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RelaxReport {
    pub outcome: RelaxOutcome,
    /// Steps taken by this relaxation.
    pub steps: u64,
    /// Largest displacement in the last step, m.
    pub displacement: f64,
    /// Largest unbalanced force / largest pair force at the end.
    pub force_ratio: f64,
}

/// Where a relaxation stands between two chunks: the two criteria against their tolerances.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RelaxProgress {
    /// Steps taken so far, and the limit.
    pub steps: u64,
    pub max_steps: u64,
    /// Largest displacement in the last step, m, and its tolerance.
    pub displacement: f64,
    pub displacement_tolerance: f64,
    /// Largest unbalanced force / reference pair force now, and its tolerance.
    pub force_ratio: f64,
    pub force_tolerance: f64,
}

/// The unbalanced-force criterion: largest resultant / `pair` (the reference pair force, N);
/// 0 when nothing acts, infinite when a force acts but the reference is zero.
pub fn force_ratio(engine: &Engine, pair: f64) -> f64 {
    let unbalanced = engine.max_unbalanced_force();
    if unbalanced == 0.0 {
        return 0.0;
    }
    if pair > 0.0 {
        unbalanced / pair
    } else {
        f64::INFINITY
    }
}

/// The force the unbalanced force is related to, N: the largest pair force, or where no two
/// particles interact (a lone particle, or a few far apart) the largest face force, so that a
/// particle at rest on the bottom meets the criterion too (its pair reference is 0).
fn reference_force(engine: &Engine) -> f64 {
    match engine.max_pair_force() {
        f if f > 0.0 => f,
        _ => engine.max_face_force(),
    }
}

/// A relaxation that can be advanced in pieces (so a caller can check for Ctrl-C in between).
#[derive(Debug, Clone)]
pub struct Relaxation {
    options: RelaxOptions,
    steps: u64,
    /// Largest pair force at the start, N (set on the first advance).
    initial_pair_force: Option<f64>,
    /// FIRE's state, when the method is FIRE.
    fire: Option<Fire>,
}

impl Relaxation {
    pub fn new(options: RelaxOptions) -> Result<Self> {
        options.validate()?;
        let fire = match options.method {
            RelaxMethod::Fire(f) => Some(Fire::new(f)?),
            RelaxMethod::Damped | RelaxMethod::DampedThenFire { .. } => None,
        };
        Ok(Relaxation { options, steps: 0, initial_pair_force: None, fire })
    }

    /// Steps taken so far.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The two criteria now, against their tolerances (reads the engine, changes nothing).
    pub fn progress(&self, engine: &Engine) -> RelaxProgress {
        RelaxProgress {
            steps: self.steps,
            max_steps: self.options.max_steps,
            displacement: engine.last_step_displacement(),
            displacement_tolerance: self.options.displacement_tolerance,
            force_ratio: self.ratio(engine),
            force_tolerance: self.options.force_tolerance,
        }
    }

    /// The progress so far for a restart file (`crate::restart`); the options are the caller's.
    pub fn write_state(&self, w: &mut crate::restart::Writer) {
        w.u64(self.steps);
        w.opt_f64(self.initial_pair_force);
        w.bool(self.fire.is_some());
        if let Some(fire) = &self.fire {
            fire.write_state(w);
        }
    }

    /// Continues the relaxation that [`Relaxation::write_state`] saved (same options).
    pub fn read_state(&mut self, r: &mut crate::restart::Reader<'_>) -> Result<()> {
        self.steps = r.u64()?;
        self.initial_pair_force = r.opt_f64()?;
        let fire = r.bool()?;
        if let (RelaxMethod::DampedThenFire { fire: options, .. }, true, None) =
            (self.options.method, fire, &self.fire)
        {
            self.fire = Some(Fire::new(options)?); // saved after the turn to FIRE
        }
        match (&mut self.fire, fire) {
            (Some(f), true) => f.read_state(r),
            (None, false) => Ok(()),
            _ => Err(Error::invalid(
                "restart",
                "the saved relaxation used another method (relax_method differs)",
            )),
        }
    }

    /// At most `budget` more steps; `Some(report)` once converged or at the step limit.
    pub fn advance(&mut self, engine: &mut Engine, budget: u64) -> Result<Option<RelaxReport>> {
        if self.initial_pair_force.is_none() {
            self.initial_pair_force = Some(reference_force(engine));
        }
        engine.in_pool(|engine| self.advance_here(engine, budget))
    }

    /// At most `budget` more steps in chunks of `chunk` steps, with `between(progress)` after
    /// each chunk that did not finish the relaxation (an error from it stops there, the progress
    /// kept); `Some(report)` once converged or at the step limit.
    pub fn advance_in_chunks<E: From<Error>>(
        &mut self,
        engine: &mut Engine,
        budget: u64,
        chunk: u64,
        mut between: impl FnMut(&RelaxProgress) -> std::result::Result<(), E>,
    ) -> std::result::Result<Option<RelaxReport>, E> {
        let chunk = chunk.max(1);
        let mut left = budget;
        loop {
            let now = chunk.min(left);
            let done = self.advance(engine, now)?;
            left -= now;
            if done.is_some() {
                return Ok(done);
            }
            between(&self.progress(engine))?;
            if left == 0 {
                return Ok(None);
            }
        }
    }

    fn advance_here(&mut self, engine: &mut Engine, budget: u64) -> Result<Option<RelaxReport>> {
        for _ in 0..budget {
            if self.steps >= self.options.max_steps {
                return Ok(Some(self.report(engine, RelaxOutcome::StepLimit)));
            }
            if let RelaxMethod::DampedThenFire { after, fire } = self.options.method {
                if self.fire.is_none() && self.steps >= after {
                    self.fire = Some(Fire::new(fire)?);
                }
            }
            match &mut self.fire {
                Some(fire) => fire.step(engine)?,
                None => engine.step()?,
            }
            self.steps += 1;
            // The cheap criterion first; the force ratio may evaluate every pair again.
            if engine.last_step_displacement() < self.options.displacement_tolerance
                && self.ratio(engine) < self.options.force_tolerance
            {
                return Ok(Some(self.report(engine, RelaxOutcome::Converged)));
            }
        }
        if self.steps >= self.options.max_steps {
            return Ok(Some(self.report(engine, RelaxOutcome::StepLimit)));
        }
        Ok(None)
    }

    fn report(&self, engine: &Engine, outcome: RelaxOutcome) -> RelaxReport {
        RelaxReport {
            outcome,
            steps: self.steps,
            displacement: engine.last_step_displacement(),
            force_ratio: self.ratio(engine),
        }
    }

    fn ratio(&self, engine: &Engine) -> f64 {
        let reference = match self.options.force_reference {
            ForceReference::Current => reference_force(engine),
            ForceReference::Initial => self.initial_pair_force.unwrap_or(0.0),
        };
        force_ratio(engine, reference)
    }
}

/// Relaxes in one call.
pub fn relax(engine: &mut Engine, options: RelaxOptions) -> Result<RelaxReport> {
    let mut r = Relaxation::new(options)?;
    loop {
        if let Some(report) = r.advance(engine, u64::MAX)? {
            return Ok(report);
        }
    }
}
