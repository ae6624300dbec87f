//! Crack opening along the surface (COD) from the particles' horizontal displacements relative
//! to the state at the start of drying (docs/drying.md, "Crack opening").
//!
//! The band is fixed once, from the reference state: the particles whose top (y + R) lies within
//! `BAND_DEPTH` d_max of the reference mean surface. At a cut x_c the opening is the mean u_x of
//! the band particles in the window [x_c, x_c + l) minus that of [x_c - l, x_c), l = d_max:
//! positive where the two sides move apart. Gaps are the local maxima that stand out of the
//! profile's own noise; a gap is deep where the cut also opens a band lower down. Each curve row
//! costs O(N + cuts + bonds): prefix sums over the band sorted by its reference x.

use nalgebra::Vector2;

use crate::error::{Error, Result};
use crate::spatial::CellGrid;

type V2 = Vector2<f64>;

/// Depth of the surface band below the reference mean surface, in d_max.
pub const BAND_DEPTH: f64 = 2.0;
/// The deep band: reference tops between these depths below the surface, in d_max.
pub const DEEP_BAND: (f64, f64) = (1.0, 2.0);
/// A gap opens by at least max(d_min, `NOISE_MULTIPLE` x the profile's noise).
pub const NOISE_MULTIPLE: f64 = 4.0;
/// Two gaps are more than this many d_max apart.
pub const GAP_SEPARATION: f64 = 2.0;
/// A deep gap opens the deep band by at least this fraction of the gap threshold.
pub const DEEP_FRACTION: f64 = 0.5;
/// The MAD of normally distributed values times this is their standard deviation.
const MAD_TO_SIGMA: f64 = 1.4826;

/// A gap of the opening profile (SI: m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gap {
    /// The cut, m.
    pub x: f64,
    /// Opening of the surface band there, m.
    pub opening: f64,
    /// Opening of the deep band at the same cut, m (NaN where a window of it is empty).
    pub deep_opening: f64,
    /// The deep band opens by at least `DEEP_FRACTION` of the threshold.
    pub deep: bool,
    /// Bonds of the reference state (band pairs with a gap below the force cutoff) that cross
    /// the cut and whose gap now exceeds the cutoff.
    pub broken_bonds: u32,
}

/// The opening profile at one state (SI: m).
#[derive(Debug, Clone, PartialEq)]
pub struct Opening {
    /// The cuts x_c, m (ascending).
    pub cuts: Vec<f64>,
    /// Opening of the surface band at each cut, m (NaN where a window is empty).
    pub delta: Vec<f64>,
    /// Opening of the deep band at each cut, m (NaN where a window is empty).
    pub deep_delta: Vec<f64>,
    /// Separation of the band from the left and right faces: the mean u_x of the band in
    /// [0, l) and minus that in [W - l, W], m (NaN where empty).
    pub left_face: f64,
    pub right_face: f64,
    /// Noise of the profile, 1.4826 MAD(delta), m.
    pub noise: f64,
    /// Opening a gap needs: max(d_min, 4 noise), m.
    pub threshold: f64,
    /// The gaps, by x.
    pub gaps: Vec<Gap>,
}

impl Opening {
    /// Largest opening of the surface band, m (NaN without a finite cut).
    pub fn largest(&self) -> f64 {
        self.delta.iter().copied().filter(|d| d.is_finite()).fold(f64::NAN, f64::max)
    }
    /// Number of deep gaps.
    pub fn deep_gaps(&self) -> usize {
        self.gaps.iter().filter(|g| g.deep).count()
    }
}

/// A band of particles sorted by reference x.
#[derive(Debug, Clone)]
struct Band {
    members: Vec<usize>,
    x: Vec<f64>,
}

impl Band {
    fn new(reference: &[V2], mut members: Vec<usize>) -> Band {
        members.sort_by(|&a, &b| reference[a].x.total_cmp(&reference[b].x).then(a.cmp(&b)));
        let x = members.iter().map(|&k| reference[k].x).collect();
        Band { members, x }
    }

    /// Prefix sums of u_x in band order.
    fn prefix(&self, reference: &[V2], positions: &[V2]) -> Vec<f64> {
        let mut sums = Vec::with_capacity(self.members.len() + 1);
        let mut s = 0.0;
        sums.push(s);
        for &k in &self.members {
            s += positions[k].x - reference[k].x;
            sums.push(s);
        }
        sums
    }

    /// Mean of u_x over the members with reference x in [lo, hi) (NaN if none), from the prefix
    /// sums.
    fn mean(&self, sums: &[f64], lo: f64, hi: f64) -> f64 {
        let a = self.x.partition_point(|&x| x < lo);
        let b = self.x.partition_point(|&x| x < hi);
        if b > a {
            (sums[b] - sums[a]) / (b - a) as f64
        } else {
            f64::NAN
        }
    }

    /// delta(x_c) at every cut: right window mean minus left window mean.
    fn profile(&self, sums: &[f64], cuts: &[f64], l: f64) -> Vec<f64> {
        cuts.iter().map(|&c| self.mean(sums, c, c + l) - self.mean(sums, c - l, c)).collect()
    }
}

/// The mean surface level, m: the median over columns of width `column` (m) of the highest
/// particle top (y + R) whose centre lies in the column; empty columns do not count.
pub fn surface_level(positions: &[V2], radii: &[f64], width: f64, column: f64) -> f64 {
    let count = ((width / column).ceil().max(1.0) as usize).min(1 << 24);
    let mut top = vec![f64::NEG_INFINITY; count];
    for (p, &r) in positions.iter().zip(radii) {
        let c = ((p.x / column).max(0.0) as usize).min(count - 1);
        top[c] = top[c].max(p.y + r);
    }
    let mut tops: Vec<f64> = top.into_iter().filter(|t| t.is_finite()).collect();
    median(&mut tops)
}

/// Median of the values (NaN for none); reorders them.
pub(crate) fn median(values: &mut [f64]) -> f64 {
    let n = values.len();
    if n == 0 {
        return f64::NAN;
    }
    values.sort_by(f64::total_cmp);
    if n % 2 == 1 {
        values[n / 2]
    } else {
        0.5 * (values[n / 2 - 1] + values[n / 2])
    }
}

/// The reference of the opening measure: the band, the cuts and the band's bonds, fixed at the
/// start of drying.
#[derive(Debug, Clone)]
pub struct OpeningReference {
    reference: Vec<V2>,
    radii: Vec<f64>,
    width: f64,
    d_min: f64,
    d_max: f64,
    cutoff: f64,
    surface: f64,
    band: Band,
    deep: Band,
    cuts: Vec<f64>,
    /// Band pairs (i < j, input indices) bonded in the reference state.
    bonds: Vec<(u32, u32)>,
}

impl OpeningReference {
    /// The reference at `reference` positions (m, input order) with `radii` (m) in a mold of
    /// `width` (m); `cutoff` (m) is the force law's, which defines a bond.
    pub fn new(reference: &[V2], radii: &[f64], width: f64, cutoff: f64) -> Result<Self> {
        crate::error::require_positive("width", width, "m")?;
        if reference.len() != radii.len() || reference.is_empty() {
            return Err(Error::invalid(
                "radii",
                format!(
                    "must have one radius per position and at least one particle ({} positions, {} radii)",
                    reference.len(),
                    radii.len()
                ),
            ));
        }
        if radii.iter().any(|r| !(r.is_finite() && *r > 0.0))
            || reference.iter().any(|p| !(p.x.is_finite() && p.y.is_finite()))
        {
            return Err(Error::invalid(
                "positions",
                "positions and radii must be finite, radii > 0 m",
            ));
        }
        let d_min = 2.0 * radii.iter().copied().fold(f64::INFINITY, f64::min);
        let d_max = 2.0 * radii.iter().copied().fold(0.0, f64::max);
        let surface = surface_level(reference, radii, width, d_max);
        let top = |k: usize| reference[k].y + radii[k];
        let all = 0..reference.len();
        let band_bottom = surface - BAND_DEPTH * d_max;
        let band = Band::new(reference, all.clone().filter(|&k| top(k) >= band_bottom).collect());
        let (deep_hi, deep_lo) = (surface - DEEP_BAND.0 * d_max, surface - DEEP_BAND.1 * d_max);
        let deep =
            Band::new(reference, all.filter(|&k| top(k) >= deep_lo && top(k) < deep_hi).collect());
        let cuts = cut_grid(width, d_max, d_min);
        let bonds = band_bonds(reference, radii, &band.members, cutoff);
        Ok(OpeningReference {
            reference: reference.to_vec(),
            radii: radii.to_vec(),
            width,
            d_min,
            d_max,
            cutoff,
            surface,
            band,
            deep,
            cuts,
            bonds,
        })
    }

    /// The reference mean surface level, m.
    pub fn surface(&self) -> f64 {
        self.surface
    }
    /// The surface band's particles (input indices, by reference x).
    pub fn band(&self) -> &[usize] {
        &self.band.members
    }
    /// The deep band's particles (input indices, by reference x).
    pub fn deep_band(&self) -> &[usize] {
        &self.deep.members
    }
    /// The cuts, m.
    pub fn cuts(&self) -> &[f64] {
        &self.cuts
    }
    /// The band's bonds in the reference state (i < j).
    pub fn bonds(&self) -> &[(u32, u32)] {
        &self.bonds
    }

    /// The opening profile and its gaps at `positions` (m, input order).
    pub fn measure(&self, positions: &[V2]) -> Opening {
        let l = self.d_max;
        let sums = self.band.prefix(&self.reference, positions);
        let delta = self.band.profile(&sums, &self.cuts, l);
        let deep_sums = self.deep.prefix(&self.reference, positions);
        let deep_delta = self.deep.profile(&deep_sums, &self.cuts, l);
        let left_face = self.band.mean(&sums, f64::NEG_INFINITY, l);
        let right_face = -self.band.mean(&sums, self.width - l, f64::INFINITY);
        let mut finite: Vec<f64> = delta.iter().copied().filter(|d| d.is_finite()).collect();
        let centre = median(&mut finite);
        let mut deviations: Vec<f64> = finite.iter().map(|d| (d - centre).abs()).collect();
        let noise = MAD_TO_SIGMA * median(&mut deviations);
        let threshold = self.d_min.max(NOISE_MULTIPLE * noise);
        let gaps = self
            .gap_cuts(&delta, threshold)
            .into_iter()
            .map(|k| {
                let deep_opening = deep_delta[k];
                Gap {
                    x: plateau_middle(&self.cuts, &delta, k),
                    opening: delta[k],
                    deep_opening,
                    deep: deep_opening >= DEEP_FRACTION * threshold,
                    broken_bonds: self.broken_bonds(positions, self.cuts[k]),
                }
            })
            .collect();
        Opening {
            cuts: self.cuts.clone(),
            delta,
            deep_delta,
            left_face,
            right_face,
            noise: if noise.is_finite() { noise } else { 0.0 },
            threshold,
            gaps,
        }
    }

    /// The cuts of the gaps: local maxima at or above `threshold`, taken largest first, each
    /// more than `GAP_SEPARATION` d_max from one taken before; returned by x.
    fn gap_cuts(&self, delta: &[f64], threshold: f64) -> Vec<usize> {
        let value = |k: usize| delta.get(k).copied().filter(|d| d.is_finite());
        let mut peaks: Vec<usize> = (0..delta.len())
            .filter(|&k| {
                value(k).is_some_and(|d| {
                    d >= threshold
                        && (k == 0 || value(k - 1).map_or(true, |left| d >= left))
                        && value(k + 1).map_or(true, |right| d >= right)
                })
            })
            .collect();
        peaks.sort_by(|&a, &b| delta[b].total_cmp(&delta[a]).then(a.cmp(&b)));
        let separation = GAP_SEPARATION * self.d_max;
        let mut taken: Vec<usize> = Vec::new();
        for k in peaks {
            if taken.iter().all(|&t| (self.cuts[t] - self.cuts[k]).abs() > separation) {
                taken.push(k);
            }
        }
        taken.sort_unstable();
        taken
    }

    /// Reference bonds across the cut `x` whose gap now exceeds the cutoff.
    fn broken_bonds(&self, positions: &[V2], x: f64) -> u32 {
        let mut count = 0;
        for &(i, j) in &self.bonds {
            let (i, j) = (i as usize, j as usize);
            let (xi, xj) = (self.reference[i].x, self.reference[j].x);
            if xi.min(xj) < x && x <= xi.max(xj) {
                let gap = (positions[j] - positions[i]).norm() - self.radii[i] - self.radii[j];
                if gap > self.cutoff {
                    count += 1;
                }
            }
        }
        count
    }
}

/// The middle of the run of cuts around `k` whose opening equals delta[k] exactly (a flat top
/// of a regular packing), so the gap is not pinned to the run's first cut.
fn plateau_middle(cuts: &[f64], delta: &[f64], k: usize) -> f64 {
    let (mut a, mut b) = (k, k);
    while a > 0 && delta[a - 1] == delta[k] {
        a -= 1;
    }
    while b + 1 < delta.len() && delta[b + 1] == delta[k] {
        b += 1;
    }
    0.5 * (cuts[a] + cuts[b])
}

/// Cuts at most d_min / 2 apart, at least l = d_max from each face (none if the mold is
/// narrower than 2 l).
fn cut_grid(width: f64, l: f64, d_min: f64) -> Vec<f64> {
    let span = width - 2.0 * l;
    if !(span >= 0.0) {
        return Vec::new();
    }
    let intervals = ((span / (0.5 * d_min)).ceil().max(1.0) as usize).min(1 << 22);
    let spacing = span / intervals as f64;
    (0..=intervals).map(|k| l + spacing * k as f64).collect()
}

/// Pairs (i < j) of band members whose surface gap is below `cutoff` (m).
fn band_bonds(reference: &[V2], radii: &[f64], members: &[usize], cutoff: f64) -> Vec<(u32, u32)> {
    if members.is_empty() || !(cutoff > 0.0) {
        return Vec::new();
    }
    let points: Vec<V2> = members.iter().map(|&k| reference[k]).collect();
    let rads: Vec<f64> = members.iter().map(|&k| radii[k]).collect();
    let r_max = rads.iter().copied().fold(0.0, f64::max);
    let half = 0.5 * cutoff;
    let grid = CellGrid::new(&points, 2.0 * (r_max + half));
    let mut bonds: Vec<(u32, u32)> = grid
        .touching_pair_parts(&points, &rads, half)
        .concat()
        .into_iter()
        .filter(|&(a, b)| {
            let (a, b) = (a as usize, b as usize);
            (points[b] - points[a]).norm() - rads[a] - rads[b] < cutoff
        })
        .map(|(a, b)| {
            let (i, j) = (members[a as usize] as u32, members[b as usize] as u32);
            (i.min(j), i.max(j))
        })
        .collect();
    bonds.sort_unstable();
    bonds
}

#[cfg(test)]
#[path = "opening_tests.rs"]
mod tests;
