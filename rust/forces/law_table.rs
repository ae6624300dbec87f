//! The mapped force law per unit effective radius as a piecewise polynomial of the 3D gap b: the
//! "table" evaluation of [`super::interparticle::InterparticleLaw`] (no `exp` and no division in
//! the hot loop).
//!
//! Segments follow the bits of b: the exponent and the top `k` mantissa bits of b name its
//! segment, so each binade [2^e, 2^(e+1)) holds 2^k segments of equal width and a segment's width
//! is at most b / 2^k wherever it lies. This matches the law, whose van der Waals term 1/b^2
//! varies on the scale of b itself. Finding the segment is a shift and a subtraction; the
//! segment's midpoint is b's bits with the low mantissa bits replaced, so t = b - midpoint is
//! exact (Sterbenz) and the polynomial is evaluated in t with no scaling step.
//!
//! Each segment holds the degree-[`DEGREE`] Chebyshev interpolant of the exact law at the
//! segment's Chebyshev nodes, written as a polynomial in t. `k` is chosen at build time as the
//! smallest that meets [`TABLE_TOLERANCE`] at every check point, and the error actually reached
//! is kept with the table (`docs/forces.md`, "Table evaluation").

use crate::error::{Error, Result};

/// Degree of each segment's polynomial.
pub const DEGREE: usize = 5;
const COEFFS: usize = DEGREE + 1;

/// The build's target: |g_table - g| <= TABLE_TOLERANCE (|g_vdW| + |g_el|) at every check point,
/// i.e. relative to the size of the two terms the law balances (the law itself is zero at the
/// equilibrium distance, where a plain relative error has no meaning).
pub const TABLE_TOLERANCE: f64 = 1e-12;

/// Check points per segment (besides its two ends) for the error bound.
const CHECKS_PER_SEGMENT: usize = 15;

/// Most sub-segments per binade, 2^MAX_SUBDIVISION_BITS.
const MAX_SUBDIVISION_BITS: u32 = 12;
const MANTISSA_BITS: u32 = 52;

/// What the table reproduces at one 3D gap b (m), per unit effective radius: the law g (N/m),
/// its derivative dg/db (N/m^2) and the size |g_vdW| + |g_el| of its two terms (N/m), the scale of
/// the error bound.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    pub value: f64,
    pub slope: f64,
    pub scale: f64,
}

/// The piecewise polynomial and its measured error.
#[derive(Debug, Clone, PartialEq)]
pub struct LawTable {
    /// Bits of b below a segment's key.
    shift: u32,
    first_key: u64,
    last_index: u64,
    /// The bit that puts a segment start at its midpoint.
    half_bit: u64,
    /// Per segment, ascending powers of t = b - midpoint.
    coeffs: Vec<[f64; COEFFS]>,
    /// Largest |g_table - g| / scale over the check points, and the same for dg/db.
    value_error: f64,
    slope_error: f64,
}

impl LawTable {
    /// The table of `law` over 3D gaps [lo, hi] (m, 0 < lo < hi): the coarsest subdivision whose
    /// error meets [`TABLE_TOLERANCE`].
    pub fn build(law: impl Fn(f64) -> Sample, lo: f64, hi: f64) -> Result<Self> {
        if !(lo > 0.0 && hi > lo && hi.is_finite()) {
            return Err(Error::invalid(
                "force_evaluation",
                format!("the table needs 0 < lo < hi (3D gaps, m), got [{lo}, {hi}]"),
            ));
        }
        let mut last = None;
        for bits in 2..=MAX_SUBDIVISION_BITS {
            let table = Self::fit(&law, lo, hi, bits);
            if table.value_error <= TABLE_TOLERANCE {
                return Ok(table);
            }
            last = Some(table.value_error);
        }
        Err(Error::invalid(
            "force_evaluation",
            format!(
                "the table of the force law misses its tolerance {TABLE_TOLERANCE:e} (reached {:e} \
                 with 2^{MAX_SUBDIVISION_BITS} segments per binade); use force_evaluation = \"exact\"",
                last.unwrap_or(f64::NAN)
            ),
        ))
    }

    fn fit(law: &impl Fn(f64) -> Sample, lo: f64, hi: f64, bits: u32) -> Self {
        let shift = MANTISSA_BITS - bits;
        let first_key = lo.to_bits() >> shift;
        let last_key = hi.to_bits() >> shift;
        let half_bit = 1u64 << (shift - 1);
        let mut table = LawTable {
            shift,
            first_key,
            last_index: last_key - first_key,
            half_bit,
            coeffs: Vec::with_capacity((last_key - first_key + 1) as usize),
            value_error: 0.0,
            slope_error: 0.0,
        };
        for key in first_key..=last_key {
            let start = f64::from_bits(key << shift);
            let mid = f64::from_bits((key << shift) | half_bit);
            table.coeffs.push(chebyshev_fit(law, mid, mid - start));
        }
        for key in first_key..=last_key {
            let start = f64::from_bits(key << shift);
            let end = f64::from_bits((key + 1) << shift);
            for c in 0..=CHECKS_PER_SEGMENT + 1 {
                let b = start + (end - start) * c as f64 / (CHECKS_PER_SEGMENT + 1) as f64;
                let b = if c == CHECKS_PER_SEGMENT + 1 { next_down(end) } else { b };
                if b < lo || b > hi {
                    continue;
                }
                let exact = law(b);
                let (value, slope) = table.eval(b);
                table.value_error =
                    table.value_error.max((value - exact.value).abs() / exact.scale);
                let slope_scale = exact.scale / b;
                table.slope_error =
                    table.slope_error.max((slope - exact.slope).abs() / slope_scale);
            }
        }
        table
    }

    /// g (N/m) and dg/db (N/m^2) at the 3D gap `b` (m). A gap outside the table (or NaN)
    /// reads the nearest end segment, so a batch may evaluate every lane without a branch; the
    /// law's branches keep such lanes from being used.
    #[inline(always)]
    pub fn eval(&self, b: f64) -> (f64, f64) {
        let bits = b.to_bits();
        let index = (bits >> self.shift).wrapping_sub(self.first_key);
        let index = if index > self.last_index { self.last_index } else { index };
        debug_assert!((index as usize) < self.coeffs.len());
        // SAFETY: index <= last_index = coeffs.len() - 1 by construction (`fit`). Unchecked, so
        // a batch's loop has no panic path and the compiler may gather several lanes at once.
        let c = unsafe { self.coeffs.get_unchecked(index as usize) };
        let segment = (index + self.first_key) << self.shift;
        let t = b - f64::from_bits(segment | self.half_bit);
        let mut value = c[DEGREE];
        let mut slope = 0.0;
        for j in (0..DEGREE).rev() {
            slope = slope * t + value;
            value = value * t + c[j];
        }
        (value, slope)
    }

    /// Largest error of g over the build's check points, relative to |g_vdW| + |g_el|.
    pub fn value_error(&self) -> f64 {
        self.value_error
    }

    /// Largest error of dg/db over the check points, relative to (|g_vdW| + |g_el|) / b.
    pub fn slope_error(&self) -> f64 {
        self.slope_error
    }

    /// Number of segments.
    pub fn segments(&self) -> usize {
        self.coeffs.len()
    }
}

fn next_down(x: f64) -> f64 {
    f64::from_bits(x.to_bits() - 1)
}

/// Monomial coefficients of the Chebyshev polynomials T_0..T_5 in u.
const CHEBYSHEV_MONOMIALS: [[f64; COEFFS]; COEFFS] = [
    [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
    [-1.0, 0.0, 2.0, 0.0, 0.0, 0.0],
    [0.0, -3.0, 0.0, 4.0, 0.0, 0.0],
    [1.0, 0.0, -8.0, 0.0, 8.0, 0.0],
    [0.0, 5.0, 0.0, -20.0, 0.0, 16.0],
];

/// The interpolant of `law` at the Chebyshev nodes of [mid - half, mid + half], as ascending
/// coefficients of t = b - mid. `half` is a power of two, so dividing by its powers is exact.
fn chebyshev_fit(law: &impl Fn(f64) -> Sample, mid: f64, half: f64) -> [f64; COEFFS] {
    let n = COEFFS as f64;
    let angles: [f64; COEFFS] =
        std::array::from_fn(|j| std::f64::consts::PI * (j as f64 + 0.5) / n);
    let values: [f64; COEFFS] = std::array::from_fn(|j| law(mid + half * angles[j].cos()).value);
    let mut in_u = [0.0; COEFFS];
    for (degree, monomials) in CHEBYSHEV_MONOMIALS.iter().enumerate() {
        let mut c = 0.0;
        for j in 0..COEFFS {
            c += values[j] * (degree as f64 * angles[j]).cos();
        }
        c *= if degree == 0 { 1.0 / n } else { 2.0 / n };
        for (power, m) in monomials.iter().enumerate() {
            in_u[power] += c * m;
        }
    }
    let mut scale = 1.0;
    std::array::from_fn(|power| {
        let c = in_u[power] / scale;
        scale *= half;
        c
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn inverse_square(b: f64) -> Sample {
        Sample { value: 1.0 / (b * b), slope: -2.0 / (b * b * b), scale: 1.0 / (b * b) }
    }

    #[test]
    fn a_table_of_an_inverse_square_meets_its_bound_everywhere_not_just_at_its_checks() {
        let table = LawTable::build(inverse_square, 3e-9, 13e-9).unwrap();
        assert!(table.value_error() <= TABLE_TOLERANCE);
        let mut worst = 0.0_f64;
        for i in 0..=20_000 {
            let b = 3e-9 + 10e-9 * i as f64 / 20_000.0;
            let (v, _) = table.eval(b);
            worst = worst.max((v - 1.0 / (b * b)).abs() * b * b);
        }
        assert!(worst <= 2.0 * TABLE_TOLERANCE, "worst {worst:e}");
        assert!(table.slope_error() < 1e-9, "slope error {:e}", table.slope_error());
    }

    #[test]
    fn a_polynomial_of_the_table_s_degree_is_reproduced_to_rounding() {
        let quintic = |b: f64| {
            let x = b * 1e9;
            Sample {
                value: 1.0 + x * (0.5 + x * (-0.25 + x * (0.125 + x * (0.01 + x * 0.002)))),
                slope: 0.0,
                scale: 1.0 + x.powi(5),
            }
        };
        let table = LawTable::build(quintic, 1e-9, 2e-9).unwrap();
        assert_eq!(table.segments(), 4 + 1, "the coarsest subdivision, 2^2 per binade");
        assert!(table.value_error() < 1e-14, "{:e}", table.value_error());
    }

    #[test]
    fn out_of_range_and_nan_gaps_read_an_end_segment_without_panicking() {
        let table = LawTable::build(inverse_square, 3e-9, 13e-9).unwrap();
        for b in [-1.0, 0.0, 1e-12, 1.0, f64::INFINITY, f64::NAN] {
            let _ = table.eval(b);
        }
    }

    #[test]
    fn a_bad_range_is_an_error_naming_the_option() {
        let e = LawTable::build(inverse_square, 0.0, 1e-9).unwrap_err().to_string();
        assert!(e.starts_with("force_evaluation"), "{e}");
    }
}
