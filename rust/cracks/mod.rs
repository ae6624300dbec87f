//! Crack observables of a drying run (docs/drying.md): the opening of the surface band along
//! the mold (`opening`) and the skeleton stress by depth (`stress`). Measures of a state; they
//! change no physics.

pub mod opening;
pub mod stress;

pub use opening::{surface_level, Gap, Opening, OpeningReference};
pub use stress::{profile_edges, LayerStress, Skeleton};
