//! Mold faces acting on particles (model.md section 3): the inter-particle law with the
//! sphere-plane limit R = 2 R_i, for the side faces x = 0 and x = W and the bottom y = 0. The
//! top is open.

use nalgebra::Vector2;

use crate::forces::InterparticleLaw;

/// What the faces do to one particle.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FaceAction {
    /// Resultant face force, N.
    pub force: Vector2<f64>,
    /// Largest tangent stiffness |dF/da| of the faces in range, N/m.
    pub stiffness_max: f64,
    /// Sum of those stiffnesses, N/m.
    pub stiffness_sum: f64,
    /// Number of faces within the cutoff (force law evaluations).
    pub evaluations: u32,
}

/// Surface gaps (m) to the left, right and bottom faces, with the unit vector towards each face.
#[inline]
pub fn face_gaps(position: Vector2<f64>, radius: f64, width: f64) -> [(f64, Vector2<f64>); 3] {
    [
        (position.x - radius, Vector2::new(-1.0, 0.0)),
        (width - position.x - radius, Vector2::new(1.0, 0.0)),
        (position.y - radius, Vector2::new(0.0, -1.0)),
    ]
}

/// Face forces on a particle of radius `radius` (m) at `position` (m) in a mold of `width` (m).
/// Positive law force = attraction, so it points towards the face.
#[inline]
pub fn face_action(
    law: &InterparticleLaw,
    position: Vector2<f64>,
    radius: f64,
    width: f64,
) -> FaceAction {
    let mut action = FaceAction::default();
    for (gap, towards) in face_gaps(position, radius, width) {
        if gap < law.face_reach() {
            add_face(&mut action, law, gap, radius, towards);
        }
    }
    action
}

/// One face in range; out of line, so the test of the three gaps that most particles fail
/// stays small enough to inline into the engine's per-particle pass.
#[inline(never)]
fn add_face(
    action: &mut FaceAction,
    law: &InterparticleLaw,
    gap: f64,
    radius: f64,
    towards: Vector2<f64>,
) {
    let (f, k) = law.face(gap, radius);
    action.force += towards * f;
    let k = k.abs();
    action.stiffness_max = action.stiffness_max.max(k);
    action.stiffness_sum += k;
    action.evaluations += 1;
}

/// Potential energy (J) of the face interactions of one particle (zero beyond the face's reach).
pub fn face_potential(
    law: &InterparticleLaw,
    position: Vector2<f64>,
    radius: f64,
    width: f64,
) -> f64 {
    face_gaps(position, radius, width).iter().map(|&(gap, _)| law.face_potential(gap, radius)).sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::Material;

    #[test]
    fn each_face_uses_the_law_with_twice_the_radius_and_pulls_towards_itself() {
        let law = InterparticleLaw::new(&Material::fly_ash()).unwrap();
        let (r, w) = (5e-6, 1e-3);
        let gap = 2.0e-6; // attractive region
        let (f, _) = law.force(gap, 2.0 * r);
        assert!(f > 0.0);
        let left = face_action(&law, Vector2::new(r + gap, 0.5e-3), r, w);
        assert_eq!(left.force, Vector2::new(-f, 0.0));
        assert_eq!(left.evaluations, 1);
        // w - r - gap rounds, so the recomputed gap differs in the last bits.
        let right = face_action(&law, Vector2::new(w - r - gap, 0.5e-3), r, w);
        assert!((right.force - Vector2::new(f, 0.0)).norm() < 1e-9 * f);
        let bottom = face_action(&law, Vector2::new(0.5e-3, r + gap), r, w);
        assert_eq!(bottom.force, Vector2::new(0.0, -f));
        let corner = face_action(&law, Vector2::new(r + gap, r + gap), r, w);
        assert_eq!(corner.force, Vector2::new(-f, -f));
        assert_eq!(corner.evaluations, 2);
        let far = face_action(&law, Vector2::new(0.5e-3, 0.5e-3), r, w);
        assert_eq!(far, FaceAction::default());
    }

    #[test]
    fn face_potential_is_the_integral_of_the_face_force() {
        let law = InterparticleLaw::new(&Material::fly_ash()).unwrap();
        let r = 4e-6;
        let y = r + 1.0e-6;
        let h = 1e-12;
        let u = |y: f64| face_potential(&law, Vector2::new(0.5e-3, y), r, 1e-3);
        let force_y = face_action(&law, Vector2::new(0.5e-3, y), r, 1e-3).force.y;
        let numeric = -(u(y + h) - u(y - h)) / (2.0 * h);
        assert!((numeric - force_y).abs() < 1e-5 * force_y.abs(), "{numeric} vs {force_y}");
    }

    #[test]
    fn an_oiled_face_repels_as_the_law_does_and_never_attracts() {
        use crate::material::MoldFaces;
        let m = Material { mold_faces: MoldFaces::Oiled, ..Material::fly_ash() };
        let oiled = InterparticleLaw::new(&m).unwrap();
        let plain = InterparticleLaw::new(&Material::fly_ash()).unwrap();
        let (r, w) = (5e-6, 1e-3);
        assert_eq!(oiled.face_reach(), m.equilibrium_distance);
        for k in 1..400 {
            let gap = k as f64 * 0.02e-6; // 0.02 to 8 um, through repulsion and attraction
            let (f, df) = oiled.face(gap, r);
            let (f_plain, df_plain) = plain.face(gap, r);
            assert!(f <= 0.0, "an oiled face attracts at {gap} m: {f} N");
            if gap < m.equilibrium_distance {
                assert_eq!((f, df), (f_plain, df_plain), "repulsion is the law's at {gap} m");
            } else {
                assert_eq!((f, df), (0.0, 0.0));
            }
            // The potential is the integral of the force, and zero at the reach.
            let y = r + gap;
            let u = |y: f64| face_potential(&oiled, Vector2::new(0.5e-3, y), r, w);
            let force_y = face_action(&oiled, Vector2::new(0.5e-3, y), r, w).force.y;
            let h = 1e-12;
            let numeric = -(u(y + h) - u(y - h)) / (2.0 * h);
            let scale = f_plain.abs().max(1e-15);
            let near_reach = (gap - m.equilibrium_distance).abs() < 2.0 * h;
            assert!(
                near_reach || (numeric - force_y).abs() < 1e-4 * scale,
                "{gap}: {numeric} vs {force_y}"
            );
        }
        assert_eq!(face_potential(&oiled, Vector2::new(0.5e-3, r + 2e-6), r, w), 0.0);
    }
}
