//! drysusp: a 2D Distinct Element model of drying suspensions (plastic cement paste, fly-ash
//! slurry), after "Discrete modeling of plastic cement paste subjected to drying".
//!
//! One module per concern; the Python bindings live behind the `python` feature and hold no
//! physics.

// `!(x > 0.0)` is how this crate says "not positive, or NaN": a NaN must take the safe branch.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// Index loops over parallel per-particle arrays read like the equations they implement.
#![allow(clippy::needless_range_loop)]

pub mod cracks;
pub mod drying;
pub mod error;
pub mod evaporation;
pub mod forces;
pub mod front;
pub mod material;
pub mod neighbors;
pub mod particles;
pub mod restart;
pub mod rng;
pub mod scene;
pub mod solver;
pub mod spatial;
pub mod specimen;

#[cfg(feature = "python")]
mod python;

pub use error::{Error, Result};
pub use material::{Mapping, Material};
