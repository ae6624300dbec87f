//! drysusp: a 2D Distinct Element model of drying suspensions (plastic cement paste, fly-ash
//! slurry), after "Discrete modeling of plastic cement paste subjected to drying".
//!
//! One module per concern; the Python bindings live behind the `python` feature and hold no
//! physics.

pub mod error;
pub mod material;
pub mod forces;
pub mod specimen;
pub mod front;
pub mod solver;
pub mod drying;
pub mod evaporation;
pub mod particles;
pub mod neighbors;

#[cfg(feature = "python")]
mod python;

pub use error::{Error, Result};
pub use material::{Mapping, Material};
