//! Solvers (paper 2.3): explicit DEM with central differences and relaxation.

pub mod ejection;
pub mod explicit;
pub mod fire;
pub mod implicit;
pub mod relax;
// Test and benchmark fixtures, not library API: public only because the integration tests and
// the benchmarks (separate crates) build their scenes from it.
#[doc(hidden)]
pub mod scenes;

pub use explicit::{Effects, Energy, Engine, EngineOptions, Stats, TimeStepRule};
pub use relax::{
    relax, ForceReference, RelaxMethod, RelaxOptions, RelaxOutcome, RelaxProgress, RelaxReport,
    Relaxation,
};

#[cfg(test)]
mod tests;
