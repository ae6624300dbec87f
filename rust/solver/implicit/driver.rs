//! The implicit scheme's pressure programme: pressure steps, each solved to equilibrium by the
//! truss, recorded by the drying run; the adaptive increment and the fallback.

use nalgebra::Vector2;

use super::options::{Fallback, ImplicitOptions};
use super::truss::{Equilibrium, NotConverged, Truss};
use crate::error::{Error, Result};
use crate::front::{EntryEvent, Front};
use crate::solver::relax::ForceReference;

type V2 = Vector2<f64>;

/// The run the driver steps (the drying run implements it): the state each pressure step starts
/// from, the programme's limits, and where each equilibrium is recorded. The driver sees only
/// this, so the scheme does not depend on the drying run above it.
pub(crate) trait SteppedRun {
    /// The run has ended (air at the mold bottom, or p_max).
    fn ended(&self) -> bool;
    /// Pressure of the current state, Pa.
    fn pressure(&self) -> f64;
    /// Particle centres in input order, m.
    fn current_positions(&self) -> Vec<V2>;
    /// The front of the current state, if one was built.
    fn front(&self) -> Option<&Front>;
    /// Pressure at which the run stops, Pa.
    fn p_max(&self) -> f64;
    /// The next requested snapshot pressure not yet reached, Pa.
    fn next_record_pressure(&self) -> Option<f64>;
    /// Steps taken since drying began.
    fn steps(&self) -> u64;
    /// Records the equilibrium at `pressure` (Pa): the particles at rest at `positions` (input
    /// order, m), the front there and the air entries seen on the way, `steps` counted as steps
    /// and `fronts` as front evaluations.
    fn settle(
        &mut self,
        pressure: f64,
        positions: &[V2],
        front: Option<Front>,
        entries: &[EntryEvent],
        steps: u64,
        fronts: u64,
    ) -> Result<()>;
}

/// The pressure programme of the implicit scheme: steps of the increment (landing on the
/// snapshot pressures and p_max), each solved by [`Truss::equilibrium`] and recorded by the
/// drying run as the explicit ramp records its steps.
#[derive(Debug, Clone)]
pub struct ImplicitDriver {
    truss: Truss,
    options: ImplicitOptions,
    increment: f64,
    /// The force criterion's floor, N (set at the first step).
    reference_floor: Option<f64>,
    /// Iterations of each converged step, for the report.
    step_iterations: Vec<u32>,
    /// Steps of the FIRE fallback of each converged step (0: the truss converged).
    step_fire_steps: Vec<u32>,
}

/// Iterations below which an adaptive step grows the increment by `GROWTH`.
const EASY_ITERATIONS: u32 = 10;
const GROWTH: f64 = 1.5;
/// After a step that needed the FIRE fallback, the truss iteration of the next step gets this
/// share of `max_iterations` (at least `SHORT_BUDGET_MIN`): in the consolidation stage the truss
/// rarely converges, and its failed attempts cost far more than the FIRE steps that follow them
/// (docs/implicit.md). The full budget returns after a step the truss solves by itself.
const SHORT_BUDGET_FRACTION: u32 = 10;
const SHORT_BUDGET_MIN: u32 = 10;

impl ImplicitDriver {
    pub fn new(truss: Truss, options: ImplicitOptions) -> Result<Self> {
        options.validate()?;
        Ok(ImplicitDriver {
            truss,
            increment: options.increment,
            options,
            reference_floor: None,
            step_iterations: Vec::new(),
            step_fire_steps: Vec::new(),
        })
    }

    pub fn truss(&self) -> &Truss {
        &self.truss
    }

    /// Iterations of each converged pressure step so far.
    pub fn step_iterations(&self) -> &[u32] {
        &self.step_iterations
    }

    /// Steps of the FIRE fallback of each converged pressure step so far (0 where the truss
    /// iteration converged by itself).
    pub fn step_fire_steps(&self) -> &[u32] {
        &self.step_fire_steps
    }

    /// One attempt at the pressure `p` (Pa) from `start`: the truss iteration, then, if it has not
    /// converged and the fallback is on, FIRE from `start` at the same pressure. A failed attempt
    /// reports the truss iteration's residual when the fallback is off, else FIRE's, and the
    /// iterations of both.
    fn solve_step(
        &self,
        start: &[V2],
        p: f64,
        previous: Option<&Front>,
        floor: f64,
    ) -> Result<std::result::Result<Equilibrium, NotConverged>> {
        let mut options = self.options;
        // The last converged step needed the fallback: a short truss attempt.
        let after_fallback = self.step_fire_steps.last().is_some_and(|&s| s > 0);
        if after_fallback && options.fallback == Fallback::Fire {
            options.max_iterations = (options.max_iterations / SHORT_BUDGET_FRACTION)
                .max(SHORT_BUDGET_MIN)
                .min(self.options.max_iterations);
        }
        let truss = match self.truss.equilibrium(start, p, None, previous, &options, floor)? {
            Ok(eq) => return Ok(Ok(eq)),
            Err(nc) => nc,
        };
        if self.options.fallback == Fallback::None {
            return Ok(Err(truss));
        }
        let steps = self.options.fallback_steps;
        Ok(
            match self.truss.fire_equilibrium(
                start,
                p,
                None,
                previous,
                &self.options,
                floor,
                steps,
            )? {
                Ok(eq) => Ok(Equilibrium { iterations: truss.iterations, ..eq }),
                Err(fire) => {
                    Err(NotConverged { iterations: truss.iterations + fire.iterations, ..fire })
                }
            },
        )
    }

    /// Pressure steps until at least `budget` iterations are spent or the run ends; true when it
    /// has ended. A step that fails at the smallest increment is an error; the run keeps what it
    /// recorded before.
    pub(crate) fn advance(&mut self, run: &mut impl SteppedRun, budget: u64) -> Result<bool> {
        let mut used = 0u64;
        while !run.ended() && used < budget {
            let p0 = run.pressure();
            let start = run.current_positions();
            let previous = run.front().cloned();
            let floor =
                *self.reference_floor.get_or_insert_with(|| match self.options.force_reference {
                    ForceReference::Initial => self.truss.largest_member_force(&start),
                    ForceReference::Current => 0.0,
                });
            let mut dp = self.increment;
            loop {
                let mut p = (p0 + dp).min(run.p_max());
                if let Some(r) = run.next_record_pressure() {
                    if r > p0 && r < p {
                        p = r;
                    }
                }
                match self.solve_step(&start, p, previous.as_ref(), floor)? {
                    Ok(eq) => {
                        let evaluations = eq.iterations as u64 + 1 + eq.fire_steps as u64;
                        used += evaluations;
                        self.step_iterations.push(eq.iterations);
                        self.step_fire_steps.push(eq.fire_steps);
                        let fronts = if eq.front.is_some() { evaluations } else { 0 };
                        let easy = eq.fire_steps == 0 && eq.iterations < EASY_ITERATIONS;
                        run.settle(p, &eq.positions, eq.front, &eq.entries, evaluations, fronts)?;
                        if self.options.adaptive {
                            self.increment = if easy {
                                (dp * GROWTH).min(self.options.max_increment)
                            } else {
                                dp
                            };
                        }
                        break;
                    }
                    Err(nc) => {
                        used += nc.iterations as u64;
                        if dp * 0.5 < self.options.min_increment {
                            return Err(Error::simulation(
                                "implicit equilibrium",
                                None,
                                Some(run.steps()),
                                format!(
                                    "no equilibrium at the capillary pressure {p} Pa (from {p0} Pa, increment {dp} Pa, \
                                     the smallest allowed is {} Pa) after {} iterations: largest unbalanced force \
                                     {:e} N = {:e} of the largest member force, displacement ratio {:e}; the results \
                                     up to {p0} Pa are kept",
                                    self.options.min_increment, nc.iterations, nc.residual, nc.force_ratio, nc.displacement_ratio
                                ),
                            ));
                        }
                        dp *= 0.5;
                        if self.options.adaptive {
                            self.increment = dp;
                        }
                    }
                }
            }
        }
        Ok(run.ended())
    }
}
