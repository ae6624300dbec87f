//! The time step (Eq. 8) and the stiffness guard's load stiffness.

/// The stiffness of the Eq. 5 parabola at the depth where it balances a force `force` (N):
/// F = f_p d^2 gives k = 2 f_p d = 2 sqrt(f_p F), N/m. The law's tangent stiffness nearly
/// vanishes around the equilibrium distance while the parabola stiffens at once below it, so a
/// particle pushed by `force` meets this stiffness within a few steps; Eq. 8 with the current
/// tangent stiffness alone would let it overshoot deep into the parabola.
#[inline]
pub fn load_stiffness(f_p: f64, force: f64) -> f64 {
    2.0 * (f_p * force).sqrt()
}

/// Eq. 8: dt = 2 beta sqrt(m_min / k_max), s.
#[inline]
pub fn time_step_eq8(beta: f64, mass_min: f64, stiffness_max: f64) -> f64 {
    2.0 * beta * (mass_min / stiffness_max).sqrt()
}

/// The per-particle rule: dt = 2 beta sqrt(min_i m_i / sum_j k_ij), s. For a particle with one
/// neighbour of equal mass the undamped stability limit is sqrt(2) sqrt(m/k), i.e. beta = 0.707.
#[inline]
pub fn time_step_per_particle(beta: f64, mass_per_stiffness_min: f64) -> f64 {
    2.0 * beta * mass_per_stiffness_min.sqrt()
}
