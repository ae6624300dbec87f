//! The inter-particle force law (paper 2.2, Eqs. 2-5): van der Waals plus electrostatic double
//! layer, carried over to the 2D section, with the parabolic short-range branch.
//!
//! Sign convention: positive force = attraction; `a` is the surface gap (negative = overlap).
//! Every function returns the force and its derivative with respect to the gap (the tangent
//! stiffness dF/da, N/m). Formulas, defaults and their sources: `docs/forces.md`.

use super::law_table::{LawTable, Sample};
use crate::error::{Error, Result};
use crate::material::{ForceEvaluation, Mapping, Material, MoldFaces, VACUUM_PERMITTIVITY};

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

/// The largest batch of [`InterparticleLaw::force_batch`].
pub const FORCE_BATCH: usize = 32;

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
    /// The piecewise polynomial of the mapped law (`force_evaluation = "table"`); `None`: exact.
    table: Option<LawTable>,
    /// Gap beyond which a mold face exerts no force, m: the cutoff, or the 2D equilibrium
    /// distance of an oiled mold (`MoldFaces::Oiled`: repulsion only).
    face_reach: f64,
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
            table: None,
            face_reach: match m.mold_faces {
                MoldFaces::Attracting => cutoff,
                MoldFaces::Oiled => a0.min(cutoff),
            },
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
        let (_, dft) = law.mapped_exact(transition, 1.0);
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
        if m.force_evaluation == ForceEvaluation::Table {
            let (lo, hi) = (law.to_3d_gap(transition), law.to_3d_gap(cutoff));
            law.table = Some(LawTable::build(|b| law.exact_sample(b), lo, hi)?);
        }
        // The parabola meets the law as evaluated, so value and slope stay continuous.
        let (ft, dft) = law.mapped(transition, 1.0);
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
    /// rule: F_2D(a) = F_3D(b(a)), dF_2D/da = F_3D'(b) db/da, as the material's
    /// `force_evaluation` evaluates it (the table, or [`Self::mapped_exact`]). Valid for
    /// b(a) > 0; the table holds it between the transition and the cutoff.
    #[inline]
    pub fn mapped(&self, a: f64, r_eff: f64) -> (f64, f64) {
        match &self.table {
            Some(table) => self.mapped_from_table(table, self.to_3d_gap(a), r_eff),
            None => self.mapped_exact(a, r_eff),
        }
    }

    /// [`Self::mapped`] in closed form whatever the material's `force_evaluation`: the reference
    /// the table is fitted to and tested against. Same algebra as [`resultant_3d`], arranged for
    /// speed: one exp and one division.
    #[inline]
    pub fn mapped_exact(&self, a: f64, r_eff: f64) -> (f64, f64) {
        let b = self.to_3d_gap(a);
        self.mapped_at(b, self.debye_factor(b), r_eff)
    }

    /// The table's (F, dF/da) at the 3D gap `b`: g and dg/db per unit R, times R and db/da.
    #[inline(always)]
    fn mapped_from_table(&self, table: &LawTable, b: f64, r_eff: f64) -> (f64, f64) {
        let (g, dg) = table.eval(b);
        (r_eff * g, r_eff * dg * self.gap_scale)
    }

    /// What the table reproduces at the 3D gap `b`, per unit effective radius.
    fn exact_sample(&self, b: f64) -> Sample {
        let x = self.debye_factor(b);
        let (value, slope_in_a) = self.mapped_at(b, x, 1.0);
        let scale = self.hamaker_12 / (b * b) + self.prefactor * x / (1.0 + x);
        Sample { value, slope: slope_in_a / self.gap_scale, scale }
    }

    /// The table, when the law is evaluated from one.
    pub fn table(&self) -> Option<&LawTable> {
        self.table.as_ref()
    }

    /// exp(-b / lambda_D) at the 3D gap `b`: the one transcendental of the mapped law.
    #[inline]
    fn debye_factor(&self, b: f64) -> f64 {
        (-b * self.inv_debye).exp()
    }

    /// [`Self::mapped`] at the 3D gap `b` with its Debye factor `x` = exp(-b / lambda_D) given,
    /// so a batch can take its exponentials apart from the rest (`force_batch`).
    #[inline(always)]
    fn mapped_at(&self, b: f64, x: f64, r_eff: f64) -> (f64, f64) {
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

    /// [`Self::force`] on a batch of gaps `a` and effective radii `r_eff` (equal lengths, at most
    /// [`FORCE_BATCH`]), into `force` and `stiffness` (dF/da); the same bits as `force` lane by
    /// lane. The exponentials are taken in a loop of their own, only for the lanes on the
    /// mapped branch, so the loops around them have no call and no branch to keep the
    /// compiler from evaluating several lanes at once.
    #[inline(always)]
    pub fn force_batch(&self, a: &[f64], r_eff: &[f64], force: &mut [f64], stiffness: &mut [f64]) {
        let n = a.len();
        assert!(n <= FORCE_BATCH && r_eff.len() == n && force.len() == n && stiffness.len() == n);
        let mut b = [0.0; FORCE_BATCH];
        let mut x = [0.0; FORCE_BATCH];
        let mut special = false;
        for k in 0..n {
            b[k] = self.to_3d_gap(a[k]);
            // The taper, the cutoff and a NaN gap take the scalar law.
            special |= !(a[k] < self.taper_start);
        }
        match &self.table {
            // Lane by lane: a loop of its own for the table (gathered coefficients, then
            // Horner's rule) measured slower in the engine (in-process A/B 0.967 against 1.046).
            Some(table) => self.batch_branches(a, r_eff, force, stiffness, |k| {
                self.mapped_from_table(table, b[k], r_eff[k])
            }),
            None => {
                for k in 0..n {
                    if a[k] >= self.transition {
                        x[k] = self.debye_factor(b[k]);
                    }
                }
                self.batch_branches(a, r_eff, force, stiffness, |k| {
                    self.mapped_at(b[k], x[k], r_eff[k])
                })
            }
        }
        if special {
            for k in 0..n {
                if !(a[k] < self.taper_start) {
                    (force[k], stiffness[k]) = self.force(a[k], r_eff[k]);
                }
            }
        }
    }

    /// The batch's branch-free choice between the mapped law (`mapped(k)` for lane k) and the
    /// parabola below the transition.
    #[inline(always)]
    fn batch_branches(
        &self,
        a: &[f64],
        r_eff: &[f64],
        force: &mut [f64],
        stiffness: &mut [f64],
        mapped: impl Fn(usize) -> (f64, f64),
    ) {
        for k in 0..a.len() {
            let (fm, km) = mapped(k);
            let (fp, kp) = self.parabola(a[k], r_eff[k]);
            let on_mapped = a[k] >= self.transition;
            force[k] = if on_mapped { fm } else { fp };
            stiffness[k] = if on_mapped { km } else { kp };
        }
    }

    /// Force between two particles of radii r1, r2 at surface gap `a`.
    #[inline]
    pub fn pair(&self, a: f64, r1: f64, r2: f64) -> (f64, f64) {
        self.force(a, effective_radius(r1, r2))
    }

    /// Force between a particle of radius r and a mold face at gap `a` (R = 2 r, the
    /// sphere-plane limit of Eq. 2's R).
    /// Zero at and beyond [`Self::face_reach`] (an oiled mold only repels).
    #[inline]
    pub fn face(&self, a: f64, r: f64) -> (f64, f64) {
        if a >= self.face_reach {
            return (0.0, 0.0);
        }
        self.force(a, 2.0 * r)
    }

    /// Gap beyond which a mold face exerts no force, m (the cutoff, or a0 for an oiled mold).
    #[inline]
    pub fn face_reach(&self) -> f64 {
        self.face_reach
    }

    /// Potential energy of a particle of radius r at gap `a` from a face, J: the law's potential
    /// with R = 2 r, less its value at the face's reach (0 at the cutoff), so dU/da = the face force.
    pub fn face_potential(&self, a: f64, r: f64) -> f64 {
        if a >= self.face_reach {
            return 0.0;
        }
        self.potential(a, 2.0 * r) - self.potential(self.face_reach, 2.0 * r)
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
#[path = "interparticle_tests.rs"]
mod tests;
