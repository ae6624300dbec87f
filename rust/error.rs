//! Errors are values: every failure a user can cause says which parameter or quantity is at fault.

use std::fmt;

#[derive(Debug, Clone, PartialEq)]
pub enum Error {
    /// Bad user input, detected before any work starts. Becomes `ValueError` in Python.
    InvalidInput { parameter: String, message: String },
    /// A numerical failure during a run. Becomes `drysusp.SimulationError` in Python.
    Simulation { quantity: String, particle: Option<usize>, step: Option<u64>, message: String },
    /// The run was stopped from outside (Ctrl-C); the state of the last finished step is kept.
    Interrupted { step: u64 },
    /// A call made in the wrong stage of a run (e.g. relaxing once drying has begun). Becomes
    /// `RuntimeError` in Python.
    Order { call: String, message: String },
}

pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    pub fn invalid(parameter: impl Into<String>, message: impl Into<String>) -> Self {
        Error::InvalidInput { parameter: parameter.into(), message: message.into() }
    }

    pub fn order(call: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Order { call: call.into(), message: message.into() }
    }

    pub fn simulation(
        quantity: impl Into<String>,
        particle: Option<usize>,
        step: Option<u64>,
        message: impl Into<String>,
    ) -> Self {
        Error::Simulation { quantity: quantity.into(), particle, step, message: message.into() }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::InvalidInput { parameter, message } => write!(f, "{parameter}: {message}"),
            Error::Simulation { quantity, particle, step, message } => {
                write!(f, "{quantity} failed")?;
                if let Some(p) = particle {
                    write!(f, " at particle {p}")?;
                }
                if let Some(s) = step {
                    write!(f, " in step {s}")?;
                }
                write!(f, ": {message}")
            }
            Error::Interrupted { step } => write!(f, "interrupted after step {step}"),
            Error::Order { call, message } => write!(f, "{call}: {message}"),
        }
    }
}

impl std::error::Error for Error {}

/// Checks that `value` is finite and strictly positive.
pub fn require_positive(parameter: &str, value: f64, unit: &str) -> Result<()> {
    if !value.is_finite() || value <= 0.0 {
        return Err(Error::invalid(
            parameter,
            format!("must be a finite value > 0 {unit}, got {value}"),
        ));
    }
    Ok(())
}

/// Checks that `value` is finite and not negative.
pub fn require_non_negative(parameter: &str, value: f64, unit: &str) -> Result<()> {
    if !value.is_finite() || value < 0.0 {
        return Err(Error::invalid(
            parameter,
            format!("must be a finite value >= 0 {unit}, got {value}"),
        ));
    }
    Ok(())
}
