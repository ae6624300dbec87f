//! The inter-particle force law (paper 2.2, Eqs. 2-5): van der Waals plus electrostatic double
//! layer, carried over to the 2D section, with the parabolic short-range branch.
//!
//! Sign convention: positive force = attraction. Every function returns the force and its
//! derivative with respect to the surface gap `a` (the tangent stiffness).

use crate::error::{Error, Result};
use crate::material::{Mapping, Material, VACUUM_PERMITTIVITY};

/// Effective radius of Eq. 2, R = 2 r1 r2 / (r1 + r2). A mold face is the limit r2 -> inf, R = 2 r1.
#[inline]
pub fn effective_radius(r1: f64, r2: f64) -> f64 {
    2.0 * r1 * r2 / (r1 + r2)
}

/// Eq. 2: van der Waals attraction A_H R / (12 a^2) and its derivative.
#[inline]
pub fn vdw(a: f64, r_eff: f64, hamaker: f64) -> (f64, f64) {
    let f = hamaker * r_eff / (12.0 * a * a);
    (f, -2.0 * f / a)
}

/// Prefactor of Eq. 3 per unit effective radius, 2 pi eps0 eps_r zeta^2 / delta, N/m^2.
#[inline]
pub fn electrostatic_prefactor(m: &Material) -> f64 {
    2.0 * std::f64::consts::PI * VACUUM_PERMITTIVITY * m.permittivity * m.zeta * m.zeta / m.debye_length()
}

/// Eq. 3: double-layer repulsion -C R exp(-a/delta) / (1 + exp(-a/delta)) and its derivative,
/// with C from [`electrostatic_prefactor`].
#[inline]
pub fn electrostatic(a: f64, r_eff: f64, prefactor: f64, debye: f64) -> (f64, f64) {
    let x = (-a / debye).exp();
    let f = -prefactor * r_eff * x / (1.0 + x);
    let df = prefactor * r_eff * x / (debye * (1.0 + x) * (1.0 + x));
    (f, df)
}

/// Eq. 4: F_res = F_vdW + F_el (3D, physical gap).
#[inline]
pub fn resultant_3d(a: f64, r_eff: f64, hamaker: f64, prefactor: f64, debye: f64) -> (f64, f64) {
    let (fv, dv) = vdw(a, r_eff, hamaker);
    let (fe, de) = electrostatic(a, r_eff, prefactor, debye);
    (fv + fe, dv + de)
}

/// Antiderivative of Eq. 4 with respect to the gap (used for the potential energy).
#[inline]
fn resultant_3d_antiderivative(a: f64, r_eff: f64, hamaker: f64, prefactor: f64, debye: f64) -> f64 {
    -hamaker * r_eff / (12.0 * a) + prefactor * r_eff * debye * (-a / debye).exp().ln_1p()
}

/// The 3D equilibrium distance a0_3D: the outer zero of Eq. 4 (repulsive below, attractive above).
/// It does not depend on R, since both terms are proportional to it.
pub fn equilibrium_distance_3d(m: &Material) -> Result<f64> {
    let debye = m.debye_length();
    let c = electrostatic_prefactor(m);
    let target = m.hamaker / 12.0;
    // F = 0  <=>  h(a) = C a^2 x/(1+x) - A/12 = 0; h rises from -A/12, peaks near 2 delta, decays.
    let repulsion = |a: f64| {
        let x = (-a / debye).exp();
        c * a * a * x / (1.0 + x) - target
    };
    let (mut lo, mut hi) = (0.0_f64, 20.0 * debye);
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
    if repulsion(peak) <= 0.0 {
        return Err(Error::invalid(
            "zeta",
            format!(
                "|zeta| = {} V is too small: the van der Waals attraction (hamaker = {} J) exceeds the \
                 double-layer repulsion at every gap (Debye length {} m), so the force law has no \
                 equilibrium distance",
                m.zeta.abs(),
                m.hamaker,
                debye
            ),
        ));
    }
    let (mut lo, mut hi) = (peak, peak + 1000.0 * debye);
    for _ in 0..400 {
        let mid = 0.5 * (lo + hi);
        if repulsion(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-15 * hi {
            break;
        }
    }
    Ok(0.5 * (lo + hi))
}

/// The 2D model law used by the simulation: Eq. 4 mapped to the 2D section, the parabola of
/// Eq. 5 below the transition point, zero beyond the cutoff. Built once per run.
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
    /// F and dF/da of the mapped law at the transition, per unit effective radius.
    transition_force_per_r: f64,
    transition_slope_per_r: f64,
    equilibrium_3d: f64,
    equilibrium_2d: f64,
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
        if cutoff <= transition {
            return Err(Error::invalid(
                "cutoff",
                format!("must exceed the transition distance {transition} m, got {cutoff} m"),
            ));
        }
        let mut law = InterparticleLaw {
            hamaker: m.hamaker,
            prefactor: electrostatic_prefactor(m),
            debye: m.debye_length(),
            gap_scale,
            gap_shift,
            f_p: m.f_p,
            transition,
            cutoff,
            transition_force_per_r: 0.0,
            transition_slope_per_r: 0.0,
            equilibrium_3d,
            equilibrium_2d: a0,
        };
        if law.to_3d_gap(transition) <= 0.0 {
            return Err(Error::invalid(
                "transition_distance",
                format!(
                    "{transition} m maps to a non-positive 3D gap with the \"shift\" mapping; it must \
                     exceed a0_2D - a0_3D = {} m",
                    gap_shift
                ),
            ));
        }
        let (ft, dft) = law.mapped(transition, 1.0);
        if !(dft > 0.0) {
            return Err(Error::invalid(
                "transition_distance",
                format!(
                    "{transition} m lies where the force law softens towards smaller gaps (slope {dft} \
                     N/m per m of R); choose it at or above the repulsion maximum, e.g. the 2D \
                     equilibrium distance {a0} m"
                ),
            ));
        }
        law.transition_force_per_r = ft;
        law.transition_slope_per_r = dft;
        Ok(law)
    }

    #[inline]
    fn to_3d_gap(&self, a: f64) -> f64 {
        self.gap_scale * a - self.gap_shift
    }

    /// Eq. 4 carried over to the 2D gap, by the chosen mapping (exact chain rule).
    #[inline]
    pub fn mapped(&self, a: f64, r_eff: f64) -> (f64, f64) {
        let (f, df) = resultant_3d(self.to_3d_gap(a), r_eff, self.hamaker, self.prefactor, self.debye);
        (f, df * self.gap_scale)
    }

    /// Vertex (a_pS, F_pS) of the Eq. 5 parabola for effective radius `r_eff`, from equal value
    /// and slope at the transition point.
    #[inline]
    pub fn parabola_vertex(&self, r_eff: f64) -> (f64, f64) {
        let ft = self.transition_force_per_r * r_eff;
        let dft = self.transition_slope_per_r * r_eff;
        (self.transition + dft / (2.0 * self.f_p), ft + dft * dft / (4.0 * self.f_p))
    }

    /// Eq. 5: F_p = -f_p (a - a_pS)^2 + F_pS and its derivative.
    #[inline]
    pub fn parabola(&self, a: f64, r_eff: f64) -> (f64, f64) {
        let (a_ps, f_ps) = self.parabola_vertex(r_eff);
        let d = a - a_ps;
        (-self.f_p * d * d + f_ps, -2.0 * self.f_p * d)
    }

    /// The full 2D law at gap `a` (negative = overlap) for effective radius `r_eff`.
    #[inline]
    pub fn force(&self, a: f64, r_eff: f64) -> (f64, f64) {
        if a >= self.cutoff {
            (0.0, 0.0)
        } else if a < self.transition {
            self.parabola(a, r_eff)
        } else {
            self.mapped(a, r_eff)
        }
    }

    /// Force between two particles of radii r1, r2 at surface gap `a`.
    #[inline]
    pub fn pair(&self, a: f64, r1: f64, r2: f64) -> (f64, f64) {
        self.force(a, effective_radius(r1, r2))
    }

    /// Force between a particle of radius r and a mold face at gap `a` (R = 2 r).
    #[inline]
    pub fn face(&self, a: f64, r: f64) -> (f64, f64) {
        self.force(a, 2.0 * r)
    }

    /// Potential energy U(a) with dU/da = F (attraction raises energy with the gap), U = 0 beyond
    /// the cutoff. Continuous everywhere, so energy balances hold across the cutoff.
    pub fn potential(&self, a: f64, r_eff: f64) -> f64 {
        if a >= self.cutoff {
            return 0.0;
        }
        let antiderivative = |x: f64| {
            resultant_3d_antiderivative(self.to_3d_gap(x), r_eff, self.hamaker, self.prefactor, self.debye)
                / self.gap_scale
        };
        let upper = antiderivative(self.cutoff);
        if a >= self.transition {
            return -(upper - antiderivative(a));
        }
        let (a_ps, f_ps) = self.parabola_vertex(r_eff);
        let parabola_antiderivative = |x: f64| -self.f_p * (x - a_ps).powi(3) / 3.0 + f_ps * x;
        -(upper - antiderivative(self.transition))
            - (parabola_antiderivative(self.transition) - parabola_antiderivative(a))
    }

    pub fn cutoff(&self) -> f64 {
        self.cutoff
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
}
