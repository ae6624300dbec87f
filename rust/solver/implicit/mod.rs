//! The implicit quasi-static scheme (paper 2.3, Eq. 6): the capillary pressure rises in steps,
//! and at each step the particles are moved to equilibrium by an iterative matrix stiffness
//! method on an imaginary truss. The joints are the particle centres (2N unknowns), the members
//! the pairs within the force cutoff and the particle-face contacts; the member stiffness is the
//! secant slope of the force-distance curve (or, as an option, its tangent dF/da); the capillary
//! forces of the water front at the current positions and, if enabled, the buoyant weights are the
//! joint loads. In every iteration the connectivity and the water front are rebuilt.
//!
//! One iteration (docs/implicit.md):
//! 1. the front at the current positions (air stays where the previous iteration's front had it);
//! 2. the residual R = internal + face + capillary + gravity forces on each joint;
//! 3. convergence: the largest |R_i| below `force_tolerance` x the largest member force (with
//!    `ForceReference::Initial`, at least the largest member force when drying began), and the
//!    largest displacement of the last iteration below `displacement_tolerance` x that of the
//!    first iteration (the paper's two criteria);
//! 4. the stiffness K (member stiffnesses, plus the geometric stiffness F / d of members in
//!    tension), regularised by lambda (diag K + k_ref) (Levenberg-Marquardt), solved K d = R by a
//!    Jacobi-preconditioned conjugate gradient or a sparse Cholesky factorisation;
//! 5. each particle's displacement clipped to the trust radius, then a backtracking line search
//!    on |R| (front held): the first of d, d/2, d/4, ... that does not raise |R|.
//!
//! A step that does not converge in `max_iterations` is retried from the last equilibrium with
//! half the pressure increment; below `min_increment` the run ends with a `SimulationError` that
//! names the pressure and the residual, and the results so far are kept.
//!
//! Determinism: everything runs on one thread in the fixed input order of the particles.

mod driver;
mod fallback;
mod linear;
mod listed;
mod options;
mod truss;

#[cfg(test)]
mod tests;

pub use driver::ImplicitDriver;
pub(crate) use driver::SteppedRun;
pub use linear::conjugate_gradient;
pub use options::{Fallback, ImplicitOptions, LinearSolver, Stiffness};
pub use truss::{
    member_stiffness, Equilibrium, NotConverged, Truss, CUTOFF_STEPS, TRUST_FRACTION_OF_RADIUS,
};
