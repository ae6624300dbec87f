//! The inter-particle force law (paper 2.2, Eqs. 2-5): van der Waals plus electrostatic double
//! layer, carried over to the 2D section, with the parabolic short-range branch.
//!
//! Sign convention: positive force = attraction; `a` is the surface gap (negative = overlap).
//! Every function returns the force and its derivative with respect to the gap (the tangent
//! stiffness dF/da, N/m). Formulas, defaults and their sources: `docs/forces.md`.

use crate::error::{Error, Result};
use crate::material::{Mapping, Material, VACUUM_PERMITTIVITY};

/// Effective radius of Eq. 2, R = 2 r1 r2 / (r1 + r2). A mold face is the limit r2 -> inf, R = 2 r1.
#[inline]
pub fn effective_radius(r1: f64, r2: f64) -> f64 {
    2.0 * r1 * r2 / (r1 + r2)
}

/// Eq. 2: van der Waals attraction F = A_H R / (12 a^2) (N) and its derivative -2 F / a.
#[inline]
pub fn vdw(a: f64, r_eff: f64, hamaker: f64) -> (f64, f64) {
    let f = hamaker * r_eff / (12.0 * a * a);
    (f, -2.0 * f / a)
}

/// Prefactor of Eq. 3 per unit effective radius, C = 2 pi eps0 eps_r zeta^2 / delta, N/m^2.
#[inline]
pub fn electrostatic_prefactor(m: &Material) -> f64 {
    2.0 * std::f64::consts::PI * VACUUM_PERMITTIVITY * m.permittivity * m.zeta * m.zeta
        / m.debye_length()
}

/// Eq. 3: double-layer repulsion F = -C R x / (1 + x), x = exp(-a / delta) (N), and its
/// derivative C R x / (delta (1 + x)^2), with C from [`electrostatic_prefactor`].
#[inline]
pub fn electrostatic(a: f64, r_eff: f64, prefactor: f64, debye: f64) -> (f64, f64) {
    let x = (-a / debye).exp();
    let f = -prefactor * r_eff * x / (1.0 + x);
    let df = prefactor * r_eff * x / (debye * (1.0 + x) * (1.0 + x));
    (f, df)
}

/// Eq. 4: F_res = F_vdW + F_el (3D, physical gap), and its derivative.
#[inline]
pub fn resultant_3d(a: f64, r_eff: f64, hamaker: f64, prefactor: f64, debye: f64) -> (f64, f64) {
    let (fv, dv) = vdw(a, r_eff, hamaker);
    let (fe, de) = electrostatic(a, r_eff, prefactor, debye);
    (fv + fe, dv + de)
}

/// Antiderivative of Eq. 4 with respect to the gap: -A_H R / (12 a) + C R delta ln(1 + x).
#[inline]
fn resultant_3d_antiderivative(
    a: f64,
    r_eff: f64,
    hamaker: f64,
    prefactor: f64,
    debye: f64,
) -> f64 {
    -hamaker * r_eff / (12.0 * a) + prefactor * r_eff * debye * (-a / debye).exp().ln_1p()
}

/// The 3D equilibrium distance a0_3D, m: the outer zero of Eq. 4 (repulsive below, attractive
/// above). It does not depend on R, since both terms are proportional to it.
///
/// F = 0 is equivalent to h(a) = C a^2 x/(1+x) - A_H/12 = 0. h starts at -A_H/12, rises to one
/// maximum (near 2 delta) and decays back to -A_H/12, so the outer zero exists iff that maximum
/// is positive; it is bracketed between the maximum and 1000 delta and found by bisection to
/// full precision.
pub fn equilibrium_distance_3d(m: &Material) -> Result<f64> {
    let debye = m.debye_length();
    let c = electrostatic_prefactor(m);
    let target = m.hamaker / 12.0;
    // h scaled by 1/(C delta^2) and written in u = a / delta, so the search is unit-free.
    let ratio = target / (c * debye * debye);
    let repulsion = |u: f64| {
        let x = (-u).exp();
        u * u * x / (1.0 + x) - ratio
    };
    let (mut lo, mut hi) = (0.0_f64, 20.0);
    let golden = 0.5 * (5.0_f64.sqrt() - 1.0);
    for _ in 0..200 {
        let m1 = hi - golden * (hi - lo);
        let m2 = lo + golden * (hi - lo);
        if repulsion(m1) > repulsion(m2) {
            hi = m2;
        } else {
            lo = m1;
        }
    }
    let peak = 0.5 * (lo + hi);
    if repulsion(peak).is_nan() || repulsion(peak) <= 0.0 {
        return Err(Error::invalid(
            "zeta",
            format!(
                "|zeta| = {} V is too small: the van der Waals attraction (hamaker = {} J) exceeds the \
                 double-layer repulsion at every gap (Debye length {} m), so the force law has no \
                 equilibrium distance; |zeta| must exceed about {:.4e} V for these values",
                m.zeta.abs(),
                m.hamaker,
                debye,
                m.zeta.abs() * (ratio / (ratio + repulsion(peak))).sqrt()
            ),
        ));
    }
    let (mut lo, mut hi) = (peak, peak + 1000.0);
    for _ in 0..2000 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if repulsion(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(0.5 * (lo + hi) * debye)
}

/// Cubic smoothstep S(u) = 1 - 3u^2 + 2u^3 on [0, 1] (1 at u = 0, 0 at u = 1, zero slope at
/// both ends) and dS/du: the optional taper of the force before the cutoff.
#[inline]
fn smoothstep_down(u: f64) -> (f64, f64) {
    (1.0 - u * u * (3.0 - 2.0 * u), 6.0 * u * (u - 1.0))
}

/// Nodes and weights of 8-point Gauss-Legendre quadrature on [-1, 1] (the potential across the
/// taper, where the integrand has no closed form; it is smooth there).
const GAUSS_LEGENDRE_8: [(f64, f64); 8] = [
    (-0.960_289_856_497_536_3, 0.101_228_536_290_376_26),
    (-0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
    (-0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (-0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
    (0.960_289_856_497_536_3, 0.101_228_536_290_376_26),
];

/// The 2D model law used by the simulation: Eq. 4 mapped to the 2D section, the parabola of
/// Eq. 5 below the transition point, zero beyond the cutoff (optionally reached by a smooth
/// taper). Built once per run; every constant of the hot path is precomputed.
#[derive(Debug, Clone, PartialEq)]
pub struct InterparticleLaw {
    hamaker: f64,
    prefactor: f64,
    debye: f64,
    /// 2D gap -> 3D gap: b = gap_scale * a - gap_shift.
    gap_scale: f64,
    gap_shift: f64,
    f_p: f64,
    transition: f64,
    cutoff: f64,
    /// Gap where the taper starts (= cutoff for a hard cutoff).
    taper_start: f64,
    /// F and dF/da of the mapped law at the transition, per unit effective radius.
    transition_force_per_r: f64,
    transition_slope_per_r: f64,
    equilibrium_3d: f64,
    equilibrium_2d: f64,
    // Hot-path constants.
    hamaker_12: f64,
    inv_debye: f64,
    /// a_pS - a_t per unit R, and (F_pS - F(a_t)) per unit R^2 (Eq. 5 vertex).
    vertex_offset_per_r: f64,
    vertex_lift_per_r2: f64,
    inv_taper: f64,
}

impl InterparticleLaw {
    pub fn new(m: &Material) -> Result<Self> {
        m.validate()?;
        let equilibrium_3d = equilibrium_distance_3d(m)?;
        let a0 = m.equilibrium_distance;
        let (gap_scale, gap_shift) = match m.mapping {
            Mapping::Scale => (equilibrium_3d / a0, 0.0),
            Mapping::Shift => (1.0, a0 - equilibrium_3d),
        };
        let transition = m.transition_point();
        let cutoff = m.cutoff_distance();
        let debye = m.debye_length();
        let taper_start = cutoff - m.cutoff_taper;
        let mut law = InterparticleLaw {
            hamaker: m.hamaker,
            prefactor: electrostatic_prefactor(m),
            debye,
            gap_scale,
            gap_shift,
            f_p: m.f_p,
            transition,
            cutoff,
            taper_start,
            transition_force_per_r: 0.0,
            transition_slope_per_r: 0.0,
            equilibrium_3d,
            equilibrium_2d: a0,
            hamaker_12: m.hamaker / 12.0,
            inv_debye: 1.0 / debye,
            vertex_offset_per_r: 0.0,
            vertex_lift_per_r2: 0.0,
            inv_taper: if m.cutoff_taper > 0.0 { 1.0 / m.cutoff_taper } else { 0.0 },
        };
        if law.to_3d_gap(transition) <= 0.0 {
            return Err(Error::invalid(
                "transition_distance",
                format!(
                    "{transition} m maps to a non-positive 3D gap with the \"shift\" mapping; it must \
                     exceed a0_2D - a0_3D = {gap_shift} m"
                ),
            ));
        }
        let (ft, dft) = law.mapped(transition, 1.0);
        if dft.is_nan() || dft <= 0.0 {
            return Err(Error::invalid(
                "transition_distance",
                format!(
                    "{transition} m is where dF/da = {dft} N/m per m of R <= 0; the parabola of Eq. 5 \
                     needs the force to rise with the gap there: choose a transition between the \
                     repulsion maximum and the attraction maximum, e.g. the 2D equilibrium distance \
                     {a0} m"
                ),
            ));
        }
        law.transition_force_per_r = ft;
        law.transition_slope_per_r = dft;
        law.vertex_offset_per_r = dft / (2.0 * m.f_p);
        law.vertex_lift_per_r2 = dft * dft / (4.0 * m.f_p);
        Ok(law)
    }

    #[inline]
    fn to_3d_gap(&self, a: f64) -> f64 {
        self.gap_scale * a - self.gap_shift
    }

    /// Eq. 4 carried over to the 2D gap by the chosen mapping (model.md 3), with the exact chain
    /// rule: F_2D(a) = F_3D(b(a)), dF_2D/da = F_3D'(b) db/da. Valid for b(a) > 0.
    ///
    /// Same algebra as [`resultant_3d`], arranged for speed: one exp and one division.
    #[inline]
    pub fn mapped(&self, a: f64, r_eff: f64) -> (f64, f64) {
        let b = self.to_3d_gap(a);
        let x = (-b * self.inv_debye).exp();
        let one_x = 1.0 + x;
        let q = 1.0 / (b * one_x);
        let inv_b = one_x * q;
        let share = x * b * q; // x / (1 + x)
        let vdw = self.hamaker_12 * inv_b * inv_b;
        let el = self.prefactor * share;
        let f = r_eff * (vdw - el);
        let df = r_eff * (el * self.inv_debye * b * q - 2.0 * vdw * inv_b) * self.gap_scale;
        (f, df)
    }

    /// Vertex (a_pS, F_pS) of the Eq. 5 parabola for effective radius `r_eff`, from equal value
    /// and slope at the transition point a_t: a_pS = a_t + F'(a_t) / (2 f_p),
    /// F_pS = F(a_t) + F'(a_t)^2 / (4 f_p).
    #[inline]
    pub fn parabola_vertex(&self, r_eff: f64) -> (f64, f64) {
        (
            self.transition + self.vertex_offset_per_r * r_eff,
            (self.transition_force_per_r + self.vertex_lift_per_r2 * r_eff) * r_eff,
        )
    }

    /// Eq. 5: F_p = -f_p (a - a_pS)^2 + F_pS and its derivative -2 f_p (a - a_pS).
    ///
    /// Evaluated in the identical form F(a_t) + F'(a_t) u - f_p u^2, u = a - a_t (expand Eq. 5
    /// with the vertex of [`Self::parabola_vertex`]): it avoids the cancellation in a - a_pS, where
    /// a_pS - a_t is some 1e-8 of a_t, and keeps value and slope at the transition exact.
    #[inline]
    pub fn parabola(&self, a: f64, r_eff: f64) -> (f64, f64) {
        let u = a - self.transition;
        let slope_t = self.transition_slope_per_r * r_eff;
        (
            self.transition_force_per_r * r_eff + (slope_t - self.f_p * u) * u,
            slope_t - 2.0 * self.f_p * u,
        )
    }

    /// The mapped law times the taper S on [taper_start, cutoff): (F S, F' S + F S').
    #[inline]
    fn tapered(&self, a: f64, r_eff: f64) -> (f64, f64) {
        let (f, df) = self.mapped(a, r_eff);
        let (s, ds) = smoothstep_down((a - self.taper_start) * self.inv_taper);
        (f * s, df * s + f * ds * self.inv_taper)
    }

    /// The full 2D law at gap `a` (m, negative = overlap) for effective radius `r_eff` (m):
    /// (force N, dF/da N/m). Finite for every finite `a`, overlap and coincident centres included;
    /// a NaN gap gives a NaN force (never a silent zero), so the caller's finiteness check sees it.
    #[inline]
    pub fn force(&self, a: f64, r_eff: f64) -> (f64, f64) {
        if a >= self.cutoff {
            (0.0, 0.0)
        } else if a >= self.taper_start {
            self.tapered(a, r_eff)
        } else if a >= self.transition {
            self.mapped(a, r_eff)
        } else {
            self.parabola(a, r_eff)
        }
    }

    /// Force between two particles of radii r1, r2 at surface gap `a`.
    #[inline]
    pub fn pair(&self, a: f64, r1: f64, r2: f64) -> (f64, f64) {
        self.force(a, effective_radius(r1, r2))
    }

    /// Force between a particle of radius r and a mold face at gap `a` (R = 2 r, the
    /// sphere-plane limit of Eq. 2's R).
    #[inline]
    pub fn face(&self, a: f64, r: f64) -> (f64, f64) {
        self.force(a, 2.0 * r)
    }

    /// Potential energy U(a), J, with dU/da = F (attraction raises the energy with the gap), U = 0
    /// at and beyond the cutoff. Continuous everywhere (a hard cutoff puts a kink, not a jump, in
    /// U), so energy balances hold across the cutoff.
    pub fn potential(&self, a: f64, r_eff: f64) -> f64 {
        if a >= self.cutoff {
            return 0.0;
        }
        let antiderivative = |x: f64| {
            resultant_3d_antiderivative(
                self.to_3d_gap(x),
                r_eff,
                self.hamaker,
                self.prefactor,
                self.debye,
            ) / self.gap_scale
        };
        if a >= self.taper_start {
            return -self.taper_integral(a, r_eff);
        }
        let at_taper = -self.taper_integral(self.taper_start, r_eff);
        let upper = antiderivative(self.taper_start);
        if a >= self.transition {
            return at_taper - (upper - antiderivative(a));
        }
        // integral of the parabola (Taylor form, see `parabola`) from a to the transition
        let u = a - self.transition;
        let (f_t, slope_t) =
            (self.transition_force_per_r * r_eff, self.transition_slope_per_r * r_eff);
        let parabola_work = -u * (f_t + u * (0.5 * slope_t - self.f_p * u / 3.0));
        at_taper - (upper - antiderivative(self.transition)) - parabola_work
    }

    /// Integral of the tapered force from `from` (>= taper_start) to the cutoff, J.
    fn taper_integral(&self, from: f64, r_eff: f64) -> f64 {
        if from >= self.cutoff {
            return 0.0;
        }
        let half = 0.5 * (self.cutoff - from);
        let mid = 0.5 * (self.cutoff + from);
        GAUSS_LEGENDRE_8
            .iter()
            .map(|&(x, w)| w * self.tapered(mid + half * x, r_eff).0)
            .sum::<f64>()
            * half
    }

    /// Eq. 2 with this material's Hamaker constant at the physical 3D gap `a` (m).
    #[inline]
    pub fn vdw_3d(&self, a: f64, r_eff: f64) -> (f64, f64) {
        vdw(a, r_eff, self.hamaker)
    }

    /// Eq. 3 with this material's prefactor and Debye length at the physical 3D gap `a` (m).
    #[inline]
    pub fn electrostatic_3d(&self, a: f64, r_eff: f64) -> (f64, f64) {
        electrostatic(a, r_eff, self.prefactor, self.debye)
    }

    pub fn cutoff(&self) -> f64 {
        self.cutoff
    }
    /// Gap where the taper towards the cutoff starts, m (= cutoff when the cutoff is hard).
    pub fn taper_start(&self) -> f64 {
        self.taper_start
    }
    pub fn transition(&self) -> f64 {
        self.transition
    }
    pub fn equilibrium_distance_3d(&self) -> f64 {
        self.equilibrium_3d
    }
    pub fn equilibrium_distance_2d(&self) -> f64 {
        self.equilibrium_2d
    }
    pub fn f_p(&self) -> f64 {
        self.f_p
    }
    pub fn debye_length(&self) -> f64 {
        self.debye
    }
}

/// Which force a batch evaluation computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Term {
    /// Eq. 2 at the physical 3D gap.
    VanDerWaals,
    /// Eq. 3 at the physical 3D gap.
    Electrostatic,
    /// The 2D model law between two particles.
    Pair,
    /// The 2D model law between a particle (`r1`) and a mold face (`r2` unused).
    Face,
}

fn check_values(name: &str, values: &[f64], positive: bool, unit: &str) -> Result<()> {
    for (i, &v) in values.iter().enumerate() {
        let bad = !v.is_finite() || (positive && v <= 0.0);
        if bad {
            let range = if positive { "finite and > 0" } else { "finite" };
            return Err(Error::invalid(
                name,
                format!("must be {range} {unit}, got {v} at index {i}"),
            ));
        }
    }
    Ok(())
}

/// Evaluates `term` for every entry of equally long arrays of gaps `a` (m) and radii `r1`, `r2`
/// (m; for [`Term::Face`] `r1` is the particle radius, named `r` in messages, and `r2` is
/// ignored: pass an empty slice): (force N, dF/da N/m). Inputs are
/// validated first; the physical 3D terms need a > 0.
pub fn evaluate(
    law: &InterparticleLaw,
    term: Term,
    a: &[f64],
    r1: &[f64],
    r2: &[f64],
) -> Result<(Vec<f64>, Vec<f64>)> {
    let n = a.len();
    if r1.len() != n || (term != Term::Face && r2.len() != n) {
        return Err(Error::invalid(
            "a",
            format!(
                "gaps and radii must have the same length, got {}, {} and {}",
                n,
                r1.len(),
                r2.len()
            ),
        ));
    }
    let physical = matches!(term, Term::VanDerWaals | Term::Electrostatic);
    check_values(
        "a",
        a,
        physical,
        if physical { "m (the physical 3D terms need a gap)" } else { "m" },
    )?;
    check_values(if term == Term::Face { "r" } else { "r1" }, r1, true, "m")?;
    if term != Term::Face {
        check_values("r2", r2, true, "m")?;
    }
    let mut force = vec![0.0; n];
    let mut slope = vec![0.0; n];
    for i in 0..n {
        let (f, df) = match term {
            Term::VanDerWaals => law.vdw_3d(a[i], effective_radius(r1[i], r2[i])),
            Term::Electrostatic => law.electrostatic_3d(a[i], effective_radius(r1[i], r2[i])),
            Term::Pair => law.pair(a[i], r1[i], r2[i]),
            Term::Face => law.face(a[i], r1[i]),
        };
        force[i] = f;
        slope[i] = df;
    }
    Ok((force, slope))
}

/// Potential energy (J) of the 2D pair law for arrays of gaps and radii (m), validated like
/// [`evaluate`].
pub fn evaluate_potential(
    law: &InterparticleLaw,
    a: &[f64],
    r1: &[f64],
    r2: &[f64],
) -> Result<Vec<f64>> {
    if r1.len() != a.len() || r2.len() != a.len() {
        return Err(Error::invalid(
            "a",
            format!(
                "gaps and radii must have the same length, got {}, {} and {}",
                a.len(),
                r1.len(),
                r2.len()
            ),
        ));
    }
    check_values("a", a, false, "m")?;
    check_values("r1", r1, true, "m")?;
    check_values("r2", r2, true, "m")?;
    Ok(a.iter()
        .zip(r1)
        .zip(r2)
        .map(|((&a, &r1), &r2)| law.potential(a, effective_radius(r1, r2)))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn fly() -> Material {
        Material::fly_ash()
    }
    fn cement() -> Material {
        Material::cement_paste()
    }
    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
    }
    fn error_of(m: Material) -> (String, String) {
        match InterparticleLaw::new(&m) {
            Err(Error::InvalidInput { parameter, message }) => (parameter, message),
            other => panic!("expected an input error, got {other:?}"),
        }
    }

    // Reference values below were computed independently with mpmath (30 digits) from the
    // formulas of Eqs. 2 and 3 as printed in the paper, with CODATA 2022 constants.
    #[test]
    fn debye_length_of_the_presets_matches_eq3() {
        assert!(rel(fly().debye_length(), 3.048_928_901_336_066e-9) < 1e-12);
        assert!(rel(cement().debye_length(), 9.641_559_752_136_762e-10) < 1e-12);
    }

    #[test]
    fn debye_length_scales_with_concentration_and_valence() {
        let base = fly();
        let quadrupled = Material { electrolyte_concentration: 40.0, ..fly() };
        assert!(rel(quadrupled.debye_length(), 0.5 * base.debye_length()) < 1e-14);
        let divalent = Material { valence: 2.0, ..fly() };
        assert!(rel(divalent.debye_length(), 0.5 * base.debye_length()) < 1e-14);
    }

    #[test]
    fn eq2_and_eq3_match_hand_computed_values() {
        let (a, r) = (1e-8, 1e-6);
        let (fv, dv) = vdw(a, r, 1e-20);
        assert!(rel(fv, 8.333_333_333_333_333e-12) < 1e-14);
        assert!(rel(dv, -2.0 * 8.333_333_333_333_333e-12 / a) < 1e-14);
        assert!(rel(electrostatic_prefactor(&fly()), 9.146_094_558_433_011e-4) < 1e-12);
        let law = InterparticleLaw::new(&fly()).unwrap();
        assert!(rel(law.electrostatic_3d(a, r).0, -3.317_224_175_620_828_4e-11) < 1e-12);
        let law = InterparticleLaw::new(&cement()).unwrap();
        assert!(rel(law.vdw_3d(a, r).0, 1.333_333_333_333_333_3e-11) < 1e-14);
        assert!(rel(law.electrostatic_3d(a, r).0, -1.303_718_763_402_569_3e-13) < 1e-11);
    }

    #[test]
    fn electrostatic_is_half_the_prefactor_at_contact_and_a_quarter_at_delta_ln3() {
        let (c, d, r) = (2.0, 3e-9, 5e-6);
        assert!(rel(electrostatic(0.0, r, c, d).0, -0.5 * c * r) < 1e-15);
        assert!(rel(electrostatic(d * 3.0_f64.ln(), r, c, d).0, -0.25 * c * r) < 1e-14);
        // slope C R x/(delta (1+x)^2) with x = 1/3: C R (3/16) / delta
        assert!(rel(electrostatic(d * 3.0_f64.ln(), r, c, d).1, c * r * 3.0 / 16.0 / d) < 1e-14);
    }

    #[test]
    fn equilibrium_distance_3d_of_the_presets() {
        assert!(rel(equilibrium_distance_3d(&fly()).unwrap(), 1.784_857_028_613_755e-8) < 1e-11);
        assert!(
            rel(equilibrium_distance_3d(&cement()).unwrap(), 3.473_041_069_858_372_3e-9) < 1e-11
        );
    }

    #[test]
    fn equilibrium_3d_is_the_outer_zero_and_independent_of_radii() {
        for m in [fly(), cement()] {
            let a0 = equilibrium_distance_3d(&m).unwrap();
            let (c, d) = (electrostatic_prefactor(&m), m.debye_length());
            for r in [1e-6, 3.7e-6, 1e-5, 6.4e-5] {
                let peak = r * 1.1e-6_f64.max(1.0);
                let (f, df) = resultant_3d(a0, r, m.hamaker, c, d);
                assert!(f.abs() < 1e-12 * peak, "F(a0) = {f} for R = {r}");
                assert!(df > 0.0, "repulsive below, attractive above");
                assert!(resultant_3d(a0 * (1.0 - 1e-6), r, m.hamaker, c, d).0 < 0.0);
                assert!(resultant_3d(a0 * (1.0 + 1e-6), r, m.hamaker, c, d).0 > 0.0);
            }
        }
    }

    #[test]
    fn zero_force_at_the_2d_equilibrium_distance_for_any_radius_and_mapping() {
        for mapping in [Mapping::Scale, Mapping::Shift] {
            for a0 in [1.5e-6, 3.0e-6] {
                let law =
                    InterparticleLaw::new(&Material { mapping, equilibrium_distance: a0, ..fly() })
                        .unwrap();
                for r in [1e-6, 2e-6, 1e-5, 3.2e-5] {
                    let (f, df) = law.force(a0, r);
                    // |F| against the force change over a relative gap change of 1e-9
                    assert!(f.abs() <= 1e-9 * df * a0, "F(a0_2D) = {f} for R = {r}, {mapping:?}");
                    assert!(law.force(a0 * (1.0 - 1e-6), r).0 < 0.0);
                    assert!(law.force(a0 * (1.0 + 1e-6), r).0 > 0.0);
                }
            }
        }
    }

    #[test]
    fn value_and_slope_are_continuous_at_the_transition() {
        let cases = [
            (Mapping::Scale, None),
            (Mapping::Scale, Some(1.2 * 1.5e-6)),
            (Mapping::Scale, Some(0.9 * 1.5e-6)),
            (Mapping::Shift, None),
            (Mapping::Shift, Some(1.5e-6 + 3e-9)),
        ];
        {
            for (mapping, transition) in cases {
                let m = Material { mapping, transition_distance: transition, ..fly() };
                let law = InterparticleLaw::new(&m).unwrap();
                let at = law.transition();
                for r in [1e-6, 1e-5, 6.4e-5] {
                    let (fp, dp) = law.parabola(at, r);
                    let (fm, dm) = law.mapped(at, r);
                    // at the equilibrium distance F = 0: compare against the slope scale there
                    let scale = fm.abs().max(dm * at);
                    assert!((fp - fm).abs() <= 1e-9 * scale, "value {fp} vs {fm}");
                    assert!(rel(dp, dm) < 1e-9, "slope {dp} vs {dm}");
                    // and the assembled law one float below the point
                    let below = law.force(f64::from_bits(at.to_bits() - 1), r);
                    assert!((below.0 - fm).abs() <= 1e-9 * scale);
                }
            }
        }
    }

    #[test]
    fn parabola_vertex_from_eq5_conditions() {
        let law = InterparticleLaw::new(&fly()).unwrap();
        let r = 1e-5;
        let (ft, dft) = law.mapped(law.transition(), r);
        let (a_ps, f_ps) = law.parabola_vertex(r);
        assert!(rel(a_ps, law.transition() + dft / (2.0 * law.f_p())) < 1e-14);
        assert!((f_ps - (ft + dft * dft / (4.0 * law.f_p()))).abs() < 1e-12 * f_ps.abs());
        // the vertex is the parabola's maximum: zero slope there
        let (f_top, slope_top) = law.parabola(a_ps, r);
        assert!(slope_top.abs() < 1e-6 * dft && rel(f_top, f_ps) < 1e-9);
    }

    #[test]
    fn scale_and_shift_mappings_follow_their_definitions() {
        let scale = InterparticleLaw::new(&fly()).unwrap();
        let shift = InterparticleLaw::new(&Material { mapping: Mapping::Shift, ..fly() }).unwrap();
        let m = fly();
        let (c, d) = (electrostatic_prefactor(&m), m.debye_length());
        let a03 = equilibrium_distance_3d(&m).unwrap();
        let a02 = m.equilibrium_distance;
        let r = 7e-6;
        for a in [1.6e-6, 2.0e-6, 3.3e-6, 5.9e-6] {
            let (f3, d3) = resultant_3d(a * a03 / a02, r, m.hamaker, c, d);
            let (f2, d2) = scale.force(a, r);
            assert!(rel(f2, f3) < 1e-12 && rel(d2, d3 * a03 / a02) < 1e-12);
            let (f3, d3) = resultant_3d(a - (a02 - a03), r, m.hamaker, c, d);
            let (f2, d2) = shift.force(a, r);
            assert!(rel(f2, f3) < 1e-12 && rel(d2, d3) < 1e-12);
        }
    }

    fn central_difference(law: &InterparticleLaw, a: f64, r: f64, h: f64) -> f64 {
        (law.force(a + h, r).0 - law.force(a - h, r).0) / (2.0 * h)
    }

    fn check_derivative_everywhere(m: Material) {
        let law = InterparticleLaw::new(&m).unwrap();
        let kinks = [law.transition(), law.taper_start(), law.cutoff()];
        for r in [1e-6, 1e-5, 5e-5] {
            let lo = -2.0 * r;
            let hi = 1.2 * law.cutoff();
            let n = 4000;
            for i in 0..=n {
                let a = lo + (hi - lo) * i as f64 / n as f64;
                let h = 1e-3 * law.debye_length();
                if kinks.iter().any(|k| (a - k).abs() < 2.0 * h) {
                    continue;
                }
                let (_, df) = law.force(a, r);
                let fd = central_difference(&law, a, r, h);
                let scale = df.abs().max(1e-6 * law.force(law.transition() * 0.5, r).1.abs());
                assert!((df - fd).abs() <= 1e-5 * scale, "a = {a}, R = {r}: dF/da {df} vs FD {fd}");
            }
        }
    }

    #[test]
    fn derivative_matches_finite_differences_over_the_whole_range() {
        check_derivative_everywhere(fly());
        check_derivative_everywhere(cement());
        check_derivative_everywhere(Material { mapping: Mapping::Shift, ..fly() });
        check_derivative_everywhere(Material { cutoff_taper: 2.0e-6, ..fly() });
        check_derivative_everywhere(Material { f_p: 1e9, ..cement() });
    }

    #[test]
    fn potential_derivative_is_the_force_and_vanishes_at_the_cutoff() {
        for m in [
            fly(),
            cement(),
            Material { cutoff_taper: 3.0e-6, ..fly() },
            Material { mapping: Mapping::Shift, ..fly() },
        ] {
            let law = InterparticleLaw::new(&m).unwrap();
            let r = 1e-5;
            let h = 1e-3 * law.debye_length();
            let kinks = [law.transition(), law.taper_start(), law.cutoff()];
            for i in 0..=400 {
                let a = -r + (1.1 * law.cutoff() + r) * i as f64 / 400.0;
                if kinks.iter().any(|k| (a - k).abs() < 2.0 * h) {
                    continue;
                }
                let fd = (law.potential(a + h, r) - law.potential(a - h, r)) / (2.0 * h);
                let f = law.force(a, r).0;
                let scale = f.abs().max(law.force(law.transition(), r).1 * h);
                assert!((fd - f).abs() <= 1e-5 * scale, "a = {a}: dU/da {fd} vs F {f}");
            }
            assert_eq!(law.potential(law.cutoff(), r), 0.0);
            let just_below = law.potential(law.cutoff() * (1.0 - 1e-9), r);
            assert!(
                just_below.abs() <= law.force(law.cutoff() * 0.99, r).0.abs() * law.cutoff() * 2e-9
            );
            // continuous across the transition
            let t = law.transition();
            let jump = law.potential(t * (1.0 + 1e-12), r) - law.potential(t * (1.0 - 1e-12), r);
            assert!(jump.abs() <= 1e-9 * law.potential(0.0, r).abs());
        }
    }

    #[test]
    fn hard_cutoff_is_zero_from_the_cutoff_on() {
        let law = InterparticleLaw::new(&fly()).unwrap();
        assert_eq!(law.cutoff(), 4.0 * 1.5e-6);
        assert_eq!(law.force(law.cutoff(), 1e-5), (0.0, 0.0));
        assert_eq!(law.force(1.0, 1e-5), (0.0, 0.0));
        assert!(law.force(law.cutoff() * (1.0 - 1e-12), 1e-5).0 > 0.0);
    }

    #[test]
    fn taper_brings_the_force_smoothly_to_zero_and_leaves_the_rest_alone() {
        let hard = InterparticleLaw::new(&fly()).unwrap();
        let soft = InterparticleLaw::new(&Material { cutoff_taper: 2.0e-6, ..fly() }).unwrap();
        let r = 1e-5;
        let (f, df) = soft.force(soft.cutoff() * (1.0 - 1e-9), r);
        assert!(
            f.abs() < 1e-15 * hard.force(2e-6, r).0.max(1.0)
                && df.abs() < 1e-6 * hard.force(4e-6, r).1.abs()
        );
        for a in [-1e-6, 0.0, 1.0e-6, 1.5e-6, 2.0e-6, 3.9e-6] {
            assert_eq!(soft.force(a, r), hard.force(a, r));
        }
        let start = soft.taper_start();
        let below = soft.force(start * (1.0 - 1e-12), r);
        let above = soft.force(start * (1.0 + 1e-12), r);
        assert!(rel(above.0, below.0) < 1e-9 && rel(above.1, below.1) < 1e-6);
    }

    #[test]
    fn overlap_and_coincident_centres_give_finite_growing_repulsion() {
        let law = InterparticleLaw::new(&fly()).unwrap();
        let (r1, r2) = (2e-6, 3.2e-5);
        let mut previous = law.pair(law.transition(), r1, r2).0;
        for i in 1..=100 {
            let a = law.transition() - (law.transition() + r1 + r2) * i as f64 / 100.0;
            let (f, df) = law.pair(a, r1, r2);
            assert!(f.is_finite() && df.is_finite());
            assert!(f < previous, "repulsion must grow as the gap closes");
            assert!(df > 0.0);
            previous = f;
        }
        // coincident centres: a = -(r1 + r2); the same answer every time
        assert_eq!(law.pair(-(r1 + r2), r1, r2), law.pair(-(r1 + r2), r1, r2));
        assert!(law.face(-2e-6, 2e-6).0 < 0.0);
        let (f, df) = law.pair(f64::NAN, r1, r2);
        assert!(f.is_nan() && df.is_nan(), "a NaN gap must not pass as a zero force");
    }

    #[test]
    fn pair_law_is_symmetric_and_face_is_the_infinite_partner_limit() {
        let law = InterparticleLaw::new(&cement()).unwrap();
        for a in [-1e-6, 0.5e-6, 1.5e-6, 2.0e-6, 4.0e-6] {
            let (r1, r2) = (3.1e-6, 1.7e-5);
            // Newton's third law: both particles see the same magnitude along the centre line
            assert_eq!(law.pair(a, r1, r2), law.pair(a, r2, r1));
            let face = law.face(a, r1);
            let far = law.pair(a, r1, 1e12 * r1);
            assert!(rel(face.0, far.0) < 1e-9 && rel(face.1, far.1) < 1e-9);
            assert_eq!(face, law.force(a, 2.0 * r1));
        }
    }

    #[test]
    fn every_rejected_input_names_its_parameter() {
        let cases: Vec<(Material, &str, &str)> = vec![
            (Material { hamaker: 0.0, ..fly() }, "hamaker", "> 0 J"),
            (Material { hamaker: f64::NAN, ..fly() }, "hamaker", "> 0 J"),
            (Material { zeta: 0.0, ..fly() }, "zeta", "non-zero"),
            (Material { zeta: f64::INFINITY, ..fly() }, "zeta", "finite"),
            (Material { zeta: 0.005, ..fly() }, "zeta", "too small"),
            (
                Material { electrolyte_concentration: -1.0, ..fly() },
                "electrolyte_concentration",
                "mol/m^3",
            ),
            (Material { valence: 0.0, ..fly() }, "valence", "> 0"),
            (Material { permittivity: -80.0, ..fly() }, "permittivity", "> 0"),
            (Material { temperature: 0.0, ..fly() }, "temperature", "> 0 K"),
            (Material { density_solid: 0.0, ..fly() }, "density_solid", "kg/m^3"),
            (Material { density_water: f64::NAN, ..fly() }, "density_water", "kg/m^3"),
            (Material { surface_tension: 0.0, ..fly() }, "surface_tension", "N/m"),
            (Material { gravity: -9.81, ..fly() }, "gravity", ">= 0 m/s^2"),
            (Material { f_p: 0.0, ..fly() }, "f_p", "N/m^2"),
            (Material { equilibrium_distance: 0.0, ..fly() }, "equilibrium_distance", "> 0 m"),
            (Material { transition_distance: Some(-1.0), ..fly() }, "transition_distance", "> 0 m"),
            (
                Material { transition_distance: Some(7e-6), ..fly() },
                "transition_distance",
                "default cutoff",
            ),
            (
                Material { transition_distance: Some(1e-8), ..fly() },
                "transition_distance",
                "rise with the gap",
            ),
            (
                Material { transition_distance: Some(2.5e-6), ..fly() },
                "transition_distance",
                "rise with the gap",
            ),
            (
                Material { mapping: Mapping::Shift, transition_distance: Some(1e-6), ..fly() },
                "transition_distance",
                "non-positive 3D gap",
            ),
            (Material { cutoff: Some(1e-6), ..fly() }, "cutoff", "must exceed the transition"),
            (Material { cutoff: Some(f64::INFINITY), ..fly() }, "cutoff", "finite"),
            (Material { cutoff_taper: -1e-6, ..fly() }, "cutoff_taper", ">= 0 m"),
            (Material { cutoff_taper: 5e-6, ..fly() }, "cutoff_taper", "at most"),
        ];
        for (m, parameter, fragment) in cases {
            let (p, message) = error_of(m);
            assert_eq!(p, parameter, "{message}");
            assert!(message.contains(fragment), "{parameter}: {message:?} lacks {fragment:?}");
        }
        assert!(Mapping::parse("stretch").unwrap_err().to_string().starts_with("mapping: must be"));
    }

    #[test]
    fn too_small_zeta_message_gives_a_threshold_that_works() {
        let (_, message) = error_of(Material { zeta: 0.005, ..fly() });
        let threshold: f64 = message
            .rsplit("about ")
            .next()
            .unwrap()
            .trim_end_matches(" V for these values")
            .parse()
            .unwrap();
        assert!(InterparticleLaw::new(&Material { zeta: threshold * 1.001, ..fly() }).is_ok());
        assert!(InterparticleLaw::new(&Material { zeta: threshold * 0.999, ..fly() }).is_err());
    }

    #[test]
    fn batch_evaluation_validates_and_matches_single_calls() {
        let law = InterparticleLaw::new(&fly()).unwrap();
        let a = [-1e-6, 1.5e-6, 3e-6];
        let r1 = [1e-6, 2e-6, 3e-6];
        let r2 = [4e-6, 5e-6, 6e-6];
        let (f, df) = evaluate(&law, Term::Pair, &a, &r1, &r2).unwrap();
        for i in 0..3 {
            assert_eq!((f[i], df[i]), law.pair(a[i], r1[i], r2[i]));
        }
        let (f, _) = evaluate(&law, Term::Face, &a, &r1, &[]).unwrap();
        assert_eq!(f[2], law.face(a[2], r1[2]).0);
        let err = evaluate(&law, Term::Pair, &a, &[1e-6, -1.0, 1e-6], &r2).unwrap_err().to_string();
        assert!(err.starts_with("r1: must be finite and > 0 m, got -1 at index 1"), "{err}");
        let err = evaluate(&law, Term::VanDerWaals, &a, &r1, &r2).unwrap_err().to_string();
        assert!(err.starts_with("a: must be finite and > 0 m"), "{err}");
        let err =
            evaluate(&law, Term::Pair, &[f64::NAN], &[1e-6], &[1e-6]).unwrap_err().to_string();
        assert!(err.starts_with("a: must be finite m, got NaN at index 0"), "{err}");
        assert!(evaluate(&law, Term::Pair, &a, &r1[..2], &r2).is_err());
        let u = evaluate_potential(&law, &a, &r1, &r2).unwrap();
        assert_eq!(u[1], law.potential(a[1], effective_radius(r1[1], r2[1])));
    }

    proptest! {
        #[test]
        fn law_is_finite_and_its_slope_consistent(
            r1 in 1e-6..5e-5_f64, r2 in 1e-6..5e-5_f64, t in -1.0..1.3_f64, shift in proptest::bool::ANY,
        ) {
            let m = Material { mapping: if shift { Mapping::Shift } else { Mapping::Scale }, ..fly() };
            let law = InterparticleLaw::new(&m).unwrap();
            // gaps from full overlap (coincident centres at t = -1) to beyond the cutoff
            let a = if t < 0.0 { t * (r1 + r2) } else { t * law.cutoff() };
            let (f, df) = law.pair(a, r1, r2);
            prop_assert!(f.is_finite() && df.is_finite());
            prop_assert!(law.potential(a, effective_radius(r1, r2)).is_finite());
            let h = 1e-3 * law.debye_length();
            let near_kink = [law.transition(), law.cutoff()].iter().any(|k| (a - k).abs() < 2.0 * h);
            if !near_kink {
                let fd = (law.pair(a + h, r1, r2).0 - law.pair(a - h, r1, r2).0) / (2.0 * h);
                let scale = df.abs().max(1e-9);
                prop_assert!((df - fd).abs() <= 1e-4 * scale, "a {} df {} fd {}", a, df, fd);
            }
        }
    }
}
