//! The implicit scheme's pressure programme: pressure steps, each solved to equilibrium by the
//! truss, recorded by the drying run; the adaptive increment and the fallback.

use super::options::ImplicitOptions;
use super::truss::Truss;
use crate::error::{Error, Result};
use crate::solver::relax::ForceReference;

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
}

/// Iterations below which an adaptive step grows the increment by `GROWTH`.
const EASY_ITERATIONS: u32 = 10;
const GROWTH: f64 = 1.5;

impl ImplicitDriver {
    pub fn new(truss: Truss, options: ImplicitOptions) -> Result<Self> {
        options.validate()?;
        Ok(ImplicitDriver {
            truss,
            increment: options.increment,
            options,
            reference_floor: None,
            step_iterations: Vec::new(),
        })
    }

    pub fn truss(&self) -> &Truss {
        &self.truss
    }

    /// Iterations of each converged pressure step so far.
    pub fn step_iterations(&self) -> &[u32] {
        &self.step_iterations
    }

    /// Pressure steps until at least `budget` iterations are spent or the run ends; true when it
    /// has ended. A step that fails at the smallest increment is an error; the run keeps what it
    /// recorded before.
    pub fn advance(&mut self, run: &mut crate::drying::DryingRun, budget: u64) -> Result<bool> {
        let mut used = 0u64;
        while run.end().is_none() && used < budget {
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
                match self.truss.equilibrium(
                    &start,
                    p,
                    None,
                    previous.as_ref(),
                    &self.options,
                    floor,
                )? {
                    Ok(eq) => {
                        used += eq.iterations as u64 + 1;
                        self.step_iterations.push(eq.iterations);
                        let fronts = if eq.front.is_some() { eq.iterations as u64 + 1 } else { 0 };
                        run.settle(
                            p,
                            &eq.positions,
                            eq.front,
                            &eq.entries,
                            eq.iterations as u64 + 1,
                            fronts,
                        )?;
                        if self.options.adaptive {
                            self.increment = if eq.iterations < EASY_ITERATIONS {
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
        Ok(run.end().is_some())
    }
}
