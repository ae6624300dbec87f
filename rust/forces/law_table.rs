//! The mapped law (Eq. 4 at the 3D gap b) as a table: a cubic Hermite interpolant of
//! g(b) = F / R_eff, built once per material. The law is proportional to the effective radius,
//! so one table serves every pair and face. It replaces one `exp` and one division per pair by a
//! few multiplications (`force_evaluation = "table"`; the exact law stays the reference and the
//! default).
//!
//! The grid is geometric in octaves and uniform within each: the van der Waals term varies as
//! 1 / b^2, so the spacing must follow b. With x = b / b_start, octave k = floor(log2 x) comes from
//! the exponent bits of x and the place within it from the mantissa, so a lookup costs no `log`.
//! A cubic Hermite interpolant with exact values and slopes errs by at most h^4 / 384 max|g''''|;
//! for 1 / b^2 and [`NODES_PER_OCTAVE`] nodes that is below 1e-10 of |g| (relative spacing 1/256).
//! The tested bound: within 1e-9 of the size of the law's two terms, |F_vdW| + |F_el|, over the
//! whole range, both mappings, two materials. The slope is the interpolant's derivative, within
//! about 1e-6 of the exact one: only the time step uses it.

/// Uniform intervals per octave of the 3D gap.
pub const NODES_PER_OCTAVE: usize = 256;

#[derive(Debug, Clone, PartialEq)]
pub struct LawTable {
    start: f64,
    inverse_start: f64,
    octaves: usize,
    /// (g, dg/dt) at each node: the value per unit R (N/m) and the slope times the local spacing.
    nodes: Vec<[f64; 2]>,
}

const MANTISSA: u64 = (1 << 52) - 1;
const ONE_BITS: u64 = 1023 << 52;

impl LawTable {
    /// The table of `law(b) = (g, dg/db)` (per unit effective radius) on [start, end], start > 0.
    pub fn new(start: f64, end: f64, law: impl Fn(f64) -> (f64, f64)) -> Self {
        let octaves = ((end / start).log2().ceil() as usize).max(1);
        let n = NODES_PER_OCTAVE;
        let mut nodes = Vec::with_capacity(octaves * n + 1);
        for k in 0..octaves {
            let base = start * (1u64 << k) as f64;
            let spacing = base / n as f64;
            for j in 0..n {
                let (g, slope) = law(base + j as f64 * spacing);
                nodes.push([g, slope * spacing]);
            }
        }
        let last = start * (1u64 << octaves) as f64;
        let (g, slope) = law(last);
        nodes.push([g, slope * last / n as f64]); // as the first node of a next octave
        LawTable { start, inverse_start: 1.0 / start, octaves, nodes }
    }

    /// (g, dg/db) at the 3D gap `b` (m, clamped to the table), per unit effective radius.
    #[inline(always)]
    pub fn eval(&self, b: f64) -> (f64, f64) {
        let x = (b * self.inverse_start).max(1.0);
        let bits = x.to_bits();
        let octave = (((bits >> 52) as usize) - 1023).min(self.octaves - 1);
        // x / 2^octave in [1, 2) (the last octave may reach 2 at the end of the table).
        let scale = f64::from_bits(((1023 - octave as u64) << 52) & !MANTISSA);
        let within = if octave == self.octaves - 1 {
            x * scale
        } else {
            f64::from_bits((bits & MANTISSA) | ONE_BITS)
        };
        let u = (within - 1.0) * NODES_PER_OCTAVE as f64;
        let j = (u as usize).min(NODES_PER_OCTAVE - 1);
        let t = u - j as f64;
        let k = octave * NODES_PER_OCTAVE + j;
        let [y0, m0] = self.nodes[k];
        let [y1, mut m1] = self.nodes[k + 1];
        if j == NODES_PER_OCTAVE - 1 {
            m1 *= 0.5; // the next node belongs to an octave of twice the spacing
        }
        let d = y1 - y0;
        let c2 = 3.0 * d - 2.0 * m0 - m1;
        let c3 = m0 + m1 - 2.0 * d;
        let value = y0 + t * (m0 + t * (c2 + t * c3));
        // d/db = d/dt / spacing, spacing = start 2^octave / NODES_PER_OCTAVE.
        let per_spacing = NODES_PER_OCTAVE as f64 * self.inverse_start * scale;
        let slope = (m0 + t * (2.0 * c2 + t * 3.0 * c3)) * per_spacing;
        (value, slope)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cubic_is_reproduced_in_every_octave_and_the_nodes_are_the_laws_values() {
        let cubic = |b: f64| (1.0 + b * (2.0 - b * (0.5 - b)), 2.0 - b + 3.0 * b * b);
        let table = LawTable::new(0.3, 5.0, cubic);
        for k in 0..=3000 {
            let b = 0.3 + (4.8 - 0.3) * k as f64 / 3000.0;
            let (g, s) = table.eval(b);
            let (ge, se) = cubic(b);
            assert!((g - ge).abs() < 1e-12 * ge.abs().max(1.0), "b = {b}: {g} vs {ge}");
            assert!((s - se).abs() < 1e-9 * se.abs().max(1.0), "b = {b}: slope {s} vs {se}");
        }
        assert_eq!(table.eval(0.3 * 4.0).0, cubic(0.3 * 4.0).0);
    }
}
