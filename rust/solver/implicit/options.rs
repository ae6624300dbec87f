//! The implicit scheme's options: member stiffness, linear solver, increments and the paper's two
//! convergence criteria with their tolerances.

use crate::error::{require_positive, Error, Result};
use crate::solver::relax::ForceReference;

/// Member stiffness of the truss.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Stiffness {
    /// The paper's: the secant slope F(a) / (a - a_z) of the force-distance curve through its
    /// zero a_z (always >= 0 for the model law).
    #[default]
    Secant,
    /// The tangent dF/da where it is positive, the secant elsewhere (beyond the attraction
    /// maximum, where the tangent would make K indefinite).
    Tangent,
}

impl Stiffness {
    /// The name `parse` reads.
    pub fn name(self) -> &'static str {
        match self {
            Stiffness::Secant => "secant",
            Stiffness::Tangent => "tangent",
        }
    }

    pub fn parse(name: &str) -> Result<Self> {
        match name {
            "secant" => Ok(Stiffness::Secant),
            "tangent" => Ok(Stiffness::Tangent),
            other => Err(Error::invalid(
                "implicit.stiffness",
                format!("must be \"secant\" or \"tangent\", got {other:?}"),
            )),
        }
    }
}

/// The sparse linear solver of one iteration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LinearSolver {
    /// Jacobi-preconditioned conjugate gradient (the default, docs/implicit.md says why).
    #[default]
    Cg,
    /// Sparse Cholesky factorisation (nalgebra-sparse).
    Cholesky,
}

impl LinearSolver {
    /// The name `parse` reads.
    pub fn name(self) -> &'static str {
        match self {
            LinearSolver::Cg => "cg",
            LinearSolver::Cholesky => "cholesky",
        }
    }

    pub fn parse(name: &str) -> Result<Self> {
        match name {
            "cg" => Ok(LinearSolver::Cg),
            "cholesky" => Ok(LinearSolver::Cholesky),
            other => Err(Error::invalid(
                "implicit.linear_solver",
                format!("must be \"cg\" or \"cholesky\", got {other:?}"),
            )),
        }
    }
}

/// What a pressure step does when the truss iteration has not converged in `max_iterations`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Fallback {
    /// FIRE on the truss from the last equilibrium at the same pressure (`implicit::fallback`),
    /// then, if that fails too, the smaller increment.
    #[default]
    Fire,
    /// The paper's: only the smaller increment.
    None,
}

impl Fallback {
    pub fn parse(name: &str) -> Result<Self> {
        match name {
            "fire" => Ok(Fallback::Fire),
            "none" => Ok(Fallback::None),
            other => Err(Error::invalid(
                "implicit.fallback",
                format!("must be \"fire\" or \"none\", got {other:?}"),
            )),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Fallback::Fire => "fire",
            Fallback::None => "none",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImplicitOptions {
    /// Pressure increment of a step, Pa (the first one when adaptive).
    pub increment: f64,
    /// Grow the increment after easy steps (up to `max_increment`), shrink it after hard ones.
    pub adaptive: bool,
    /// Largest increment when adaptive, Pa.
    pub max_increment: f64,
    /// Smallest increment the fallback halves down to before the run fails, Pa.
    pub min_increment: f64,
    /// Last iteration's largest displacement / the first iteration's.
    pub displacement_tolerance: f64,
    /// A last displacement below this (m) also meets the displacement criterion: a flocculating
    /// packing creeps along its soft modes by about (unbalanced force) / k_ref per iteration
    /// however small the load step was (docs/implicit.md); the relaxation's tolerance per step.
    pub displacement_floor: f64,
    /// Largest unbalanced force / largest member force.
    pub force_tolerance: f64,
    /// The largest member force now (the paper's), or at least the one when drying began: the
    /// relaxed packing's pair forces are pN, of the order of the force step at the hard cutoff,
    /// so relative to them alone the first steps rarely converge (docs/implicit.md).
    pub force_reference: ForceReference,
    /// Iterations per attempt at a step.
    pub max_iterations: u32,
    pub stiffness: Stiffness,
    /// Backtracking line search on |R| (off: every clipped step is taken whole).
    pub line_search: bool,
    pub linear_solver: LinearSolver,
    pub fallback: Fallback,
    /// Steps of the FIRE fallback per attempt at a step.
    pub fallback_steps: u32,
}

impl Default for ImplicitOptions {
    fn default() -> Self {
        ImplicitOptions {
            increment: 500.0,
            adaptive: true,
            max_increment: 2000.0,
            min_increment: 7.8125,
            displacement_tolerance: 1e-3,
            displacement_floor: 1e-8,
            force_tolerance: 1e-3,
            force_reference: ForceReference::Initial,
            max_iterations: 200,
            stiffness: Stiffness::Secant,
            line_search: true,
            linear_solver: LinearSolver::Cg,
            fallback: Fallback::Fire,
            fallback_steps: 100_000,
        }
    }
}

impl ImplicitOptions {
    pub fn validate(&self) -> Result<()> {
        require_positive("implicit.increment", self.increment, "Pa")?;
        require_positive("implicit.max_increment", self.max_increment, "Pa")?;
        require_positive("implicit.min_increment", self.min_increment, "Pa")?;
        if self.min_increment > self.increment {
            return Err(Error::invalid(
                "implicit.min_increment",
                format!(
                    "must not exceed implicit.increment = {} Pa, got {} Pa",
                    self.increment, self.min_increment
                ),
            ));
        }
        require_positive(
            "implicit.displacement_tolerance",
            self.displacement_tolerance,
            "(ratio)",
        )?;
        require_positive("implicit.force_tolerance", self.force_tolerance, "(ratio)")?;
        crate::error::require_non_negative(
            "implicit.displacement_floor",
            self.displacement_floor,
            "m",
        )?;
        if self.fallback == Fallback::Fire && self.fallback_steps == 0 {
            return Err(Error::invalid("implicit.fallback_steps", "must be at least 1"));
        }
        if self.max_iterations == 0 {
            return Err(Error::invalid("implicit.max_iterations", "must be at least 1"));
        }
        Ok(())
    }
}
