//! Coulomb sliding friction with a tangential spring (Cundall and Strack): an option the paper's
//! model does not have (docs/forces.md, "Friction"). Off (mu = 0) by default, and then the engine
//! keeps no rotation and no tangential history at all.
//!
//! In 2D the tangential direction of a contact is t = perp(n) = (-n_y, n_x), n the unit vector
//! from particle i to particle j (or to the face). t turns with the contact, so one scalar per
//! contact holds its history: the tangential force on i along t, N (on j it is the opposite).
//! The spring's stiffness follows the contact's normal stiffness, k_t = ratio |dF/da| (stiffer
//! under a larger load, as in Mindlin's contact), and its force is built incrementally.

/// The moment of inertia of the sphere whose mass the disk carries (paper 2.2: masses are those
/// of spheres), I = 2/5 m R^2, kg m^2.
#[inline]
pub fn moment_of_inertia(mass: f64, radius: f64) -> f64 {
    0.4 * mass * radius * radius
}

/// The material's default k_t / k_n (defined with the material, which the forces read: the
/// material module imports no force).
pub use crate::material::DEFAULT_TANGENTIAL_STIFFNESS_RATIO;

/// 1 + m R^2 / I for I = 2/5 m R^2: how much stiffer a tangential spring acts on a free disk
/// than on a sliding block, since the contact point also moves by spin.
pub const TANGENTIAL_MODE_FACTOR: f64 = 3.5;

/// Coulomb's limit on the tangential force of a contact, N: mu times the repulsive part of the
/// normal force. `normal_force` follows the law's sign (positive = attraction): a contact that
/// attracts or does not touch carries no friction (only pairs in the repulsive branch do).
#[inline]
pub fn coulomb_limit(mu: f64, normal_force: f64) -> f64 {
    if normal_force < 0.0 {
        -mu * normal_force
    } else {
        0.0
    }
}

/// The slip rate of a contact, m/s: the velocity of j's contact point relative to i's, along t.
/// The contact point sits at R_i n from i's centre and at -R_j n from j's, so spin moves them by
/// w_i R_i t and -w_j R_j t. For a face, j is the face: at rest, R_j = 0.
#[inline]
pub fn slip_rate(
    relative_velocity_along_t: f64,
    spin_i: f64,
    radius_i: f64,
    spin_j: f64,
    radius_j: f64,
) -> f64 {
    relative_velocity_along_t - spin_i * radius_i - spin_j * radius_j
}

/// One update of a contact's tangential spring (Cundall-Strack): the trial force after a slip
/// increment `slip` (m) is previous + k_t slip; beyond Coulomb's `limit` (N) the contact slides
/// and the force is the limit. Returns (force N, energy dissipated by sliding J). A contact that
/// has lost its normal load (limit 0) lets go. Its limit fell to zero with the load, so the
/// force it lets go of, and its energy, are those of the last step's small limit; they are not
/// counted as dissipated (the stiffness they were stored at is not kept).
#[inline]
pub fn tangential_update(previous: f64, stiffness: f64, slip: f64, limit: f64) -> (f64, f64) {
    if limit <= 0.0 {
        return (0.0, 0.0);
    }
    let trial = previous + stiffness * slip;
    if trial.abs() <= limit {
        (trial, 0.0)
    } else {
        (limit.copysign(trial), limit * (trial.abs() - limit) / stiffness)
    }
}

/// Energy stored in a tangential spring carrying `force` (N), J.
#[inline]
pub fn spring_energy(force: f64, stiffness: f64) -> f64 {
    if force == 0.0 {
        0.0
    } else {
        0.5 * force * force / stiffness
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_contact_sticks_below_the_limit_and_slides_above_it() {
        let (k, limit) = (2.0, 1.0);
        // Sticks: the spring force follows the slip.
        let (f, lost) = tangential_update(0.1, k, 0.2, limit);
        assert_eq!((f, lost), (0.1 + 0.4, 0.0));
        // Slides: the force stays at the limit, with its sign, and the excess slip dissipates.
        let (f, lost) = tangential_update(0.8, k, 0.5, limit);
        assert_eq!(f, 1.0);
        let slipped = (0.8 + 1.0 - 1.0) / k;
        assert!((lost - limit * slipped).abs() < 1e-15);
        let (f, _) = tangential_update(-0.8, k, -0.5, limit);
        assert_eq!(f, -1.0);
        // Work in = spring energy change + dissipated, for a stick-to-slide increment.
        let (prev, slip) = (0.5, 0.6);
        let (f, lost) = tangential_update(prev, k, slip, limit);
        let elastic_part = (f - prev) / k;
        let work = 0.5 * (prev + f) * elastic_part + f * (slip - elastic_part);
        let stored = spring_energy(f, k) - spring_energy(prev, k);
        assert!((work - stored - lost).abs() < 1e-15);
    }

    #[test]
    fn only_repulsive_contacts_carry_friction_and_a_lost_contact_lets_go() {
        assert_eq!(coulomb_limit(0.3, -2.0), 0.3 * 2.0);
        assert_eq!(coulomb_limit(0.3, 2.0), 0.0);
        assert_eq!(coulomb_limit(0.3, 0.0), 0.0);
        assert_eq!(tangential_update(0.6, 2.0, 0.1, 0.0), (0.0, 0.0));
    }

    #[test]
    fn spin_moves_the_contact_points_against_each_other() {
        // Two disks spinning the same way (both +z) move their touching points in opposite
        // directions: the slip adds up; pure rolling of j on a fixed i (w_j R_j = v_t) does not slip.
        assert_eq!(slip_rate(0.0, 1.0, 2.0, 1.0, 3.0), -5.0);
        assert_eq!(slip_rate(6.0, 0.0, 2.0, 2.0, 3.0), 0.0);
        assert!((moment_of_inertia(5.0, 2.0) - 8.0).abs() < 1e-15);
        assert!((DEFAULT_TANGENTIAL_STIFFNESS_RATIO * TANGENTIAL_MODE_FACTOR - 1.0).abs() < 1e-15);
    }
}
