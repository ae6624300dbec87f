//! One file per physical effect acting on the particles (paper 2.2).

pub mod capillary;
pub mod damping;
pub mod faces;
pub mod friction;
pub mod gravity;
pub mod interparticle;
pub mod law_table;

pub use interparticle::{InterparticleLaw, FORCE_BATCH};
