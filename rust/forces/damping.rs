//! Mass-proportional damping (paper Eq. 9) and the damped central-difference velocity update.

use nalgebra::Vector2;

/// Eq. 9: damping force F_d = -alpha m v, N.
#[inline]
pub fn damping_force(alpha: f64, mass: f64, velocity: Vector2<f64>) -> Vector2<f64> {
    -alpha * mass * velocity
}

/// Central-difference velocity update with Eq. 9 taken at the mid-point of the step,
/// v' = ((1 - alpha h/2) v + h F/m) / (1 + alpha h/2). The amplification factor
/// (1 - alpha h/2)/(1 + alpha h/2) lies in (-1, 1] for every alpha h >= 0, so damping never
/// destabilises the scheme, and the steady state v = F/(m alpha) is exact.
#[inline]
pub fn damped_velocity(
    velocity: Vector2<f64>,
    force: Vector2<f64>,
    inverse_mass: f64,
    alpha: f64,
    h: f64,
) -> Vector2<f64> {
    let half = 0.5 * alpha * h;
    ((1.0 - half) * velocity + h * inverse_mass * force) / (1.0 + half)
}

/// Energy (J) the damping force removes over a velocity update of length `h` (s): the damping
/// force at the mid-point velocity times the distance travelled at it.
#[inline]
pub fn dissipated_energy(
    alpha: f64,
    mass: f64,
    before: Vector2<f64>,
    after: Vector2<f64>,
    h: f64,
) -> f64 {
    let mid = 0.5 * (before + after);
    alpha * mass * mid.norm_squared() * h
}

/// [`damped_velocity`] for a disk's spin w (rad/s) under a torque (N m), with Eq. 9's damping
/// acting on spin as on translation (alpha I w).
#[inline]
pub fn damped_spin(spin: f64, torque: f64, inverse_inertia: f64, alpha: f64, h: f64) -> f64 {
    let half = 0.5 * alpha * h;
    ((1.0 - half) * spin + h * inverse_inertia * torque) / (1.0 + half)
}

/// [`dissipated_energy`] for spin: the damping torque at the mid-point spin times the angle
/// turned at it, J.
#[inline]
pub fn spin_dissipated_energy(alpha: f64, inertia: f64, before: f64, after: f64, h: f64) -> f64 {
    let mid = 0.5 * (before + after);
    alpha * inertia * mid * mid * h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn update_reaches_the_exact_terminal_velocity() {
        let (m, alpha, f) = (2.0e-12, 1e5, Vector2::new(0.0, -3.0e-9));
        let mut v = Vector2::zeros();
        // Transient factor (1 - 0.005)/(1 + 0.005) per step: 5000 steps leave < 1e-21 of it.
        for _ in 0..5000 {
            v = damped_velocity(v, f, 1.0 / m, alpha, 1e-7);
        }
        let terminal = f / (m * alpha);
        assert!((v - terminal).norm() < 1e-12 * terminal.norm());
    }

    #[test]
    fn update_is_stable_for_huge_alpha_h() {
        let mut v = Vector2::new(1.0, -2.0);
        for _ in 0..100 {
            v = damped_velocity(v, Vector2::zeros(), 1.0, 1e9, 1.0);
            assert!(v.norm() <= 2.24);
        }
        assert!(v.norm() < 2.3);
    }

    #[test]
    fn without_damping_it_is_the_plain_central_difference() {
        let v = damped_velocity(Vector2::new(1.0, 2.0), Vector2::new(3.0, 4.0), 0.5, 0.0, 0.1);
        assert_eq!(v, Vector2::new(1.0 + 0.1 * 1.5, 2.0 + 0.1 * 2.0));
        assert_eq!(damping_force(2.0, 3.0, Vector2::new(1.0, 0.0)), Vector2::new(-6.0, 0.0));
    }
}
