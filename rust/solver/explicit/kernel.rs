//! The force pass of one step: the pair pass of each part of the particles (pair forces summed
//! in pair-list order, the same bits for any split), the per-particle kernel over the effects
//! that are on, and the split of the particles among threads.

use nalgebra::Vector2;
use rayon::prelude::*;

use crate::forces::faces::face_action;
use crate::forces::{InterparticleLaw, FORCE_BATCH};
use crate::neighbors::{NeighborList, Pair};

type V2 = Vector2<f64>;

/// A particle's pair forces, summed in pair-list order: kept so that a change of the external
/// forces only re-sums (the positions have not moved).
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct PairSum {
    pub(super) force: V2,
    /// Largest and summed |dF/da| of the particle's pairs, N/m.
    pub(super) stiffness_max: f64,
    pub(super) stiffness_sum: f64,
}

impl PairSum {
    #[inline]
    pub(super) fn add(&mut self, force: V2, stiffness: f64) {
        self.force += force;
        self.stiffness_max = larger(self.stiffness_max, stiffness);
        self.stiffness_sum += stiffness;
    }
}

/// Reduction of one chunk of the per-particle force pass.
#[derive(Debug, Clone, Copy)]
pub(super) struct ForceSummary {
    pub(super) stiffness_max: f64,
    /// min over particles with stiffness of m_i / sum_j k_ij, kg m/N = s^2.
    pub(super) mass_per_stiffness_min: f64,
    pub(super) face_evaluations: u64,
    pub(super) force_max: f64,
}

impl ForceSummary {
    pub(super) const EMPTY: ForceSummary = ForceSummary {
        stiffness_max: 0.0,
        mass_per_stiffness_min: f64::INFINITY,
        face_evaluations: 0,
        force_max: 0.0,
    };

    pub(super) fn merge(self, o: ForceSummary) -> ForceSummary {
        ForceSummary {
            stiffness_max: self.stiffness_max.max(o.stiffness_max),
            mass_per_stiffness_min: self.mass_per_stiffness_min.min(o.mass_per_stiffness_min),
            face_evaluations: self.face_evaluations + o.face_evaluations,
            force_max: self.force_max.max(o.force_max),
        }
    }
}

/// Reduction of one chunk of the update pass.
#[derive(Debug, Clone, Copy)]
pub(super) struct UpdateSummary {
    pub(super) step_max_squared: f64,
    pub(super) speed_max_squared: f64,
    /// Largest centre height after the update, m.
    pub(super) height_max: f64,
    /// The two largest squared drifts since the last neighbour build (distinct particles).
    pub(super) drift_top_squared: [f64; 2],
    pub(super) dissipated: f64,
    pub(super) external_work: f64,
    /// First particle of the chunk with a non-finite or too large update, and its displacement.
    pub(super) failure: Option<(usize, f64)>,
}

impl UpdateSummary {
    pub(super) const EMPTY: UpdateSummary = UpdateSummary {
        step_max_squared: 0.0,
        speed_max_squared: 0.0,
        height_max: f64::NEG_INFINITY,
        drift_top_squared: [0.0; 2],
        dissipated: 0.0,
        external_work: 0.0,
        failure: None,
    };

    /// `self` followed by the next chunk `s` (sums in chunk order; the first failure kept).
    pub(super) fn merge(mut self, s: &UpdateSummary) -> UpdateSummary {
        self.step_max_squared = self.step_max_squared.max(s.step_max_squared);
        self.speed_max_squared = self.speed_max_squared.max(s.speed_max_squared);
        self.height_max = self.height_max.max(s.height_max);
        self.drift_top_squared = keep_top_two(
            keep_top_two(self.drift_top_squared, s.drift_top_squared[0]),
            s.drift_top_squared[1],
        );
        self.dissipated += s.dissipated;
        self.external_work += s.external_work;
        if self.failure.is_none() {
            self.failure = s.failure;
        }
        self
    }
}

pub(super) struct ForceInputs<'a> {
    pub(super) law: &'a InterparticleLaw,
    pub(super) width: f64,
    pub(super) position: &'a [V2],
    pub(super) radius: &'a [f64],
    pub(super) mass: &'a [f64],
    pub(super) weight: &'a [f64],
    pub(super) external: &'a [V2],
    /// Only the per-particle time-step rule needs m_i / sum_j k_ij (a division per particle).
    pub(super) per_particle_rule: bool,
}

/// (inputs, first particle, its pair sums, its forces out).
pub(super) type ParticleKernel = fn(&ForceInputs<'_>, usize, &[PairSum], &mut [V2]) -> ForceSummary;

/// Per-particle force pass, one monomorphised kernel per effect set: an effect that is off is
/// compiled out of the loop.
pub(super) fn particle_forces<
    const PAIRS: bool,
    const FACES: bool,
    const GRAVITY: bool,
    const EXTERNAL: bool,
>(
    inp: &ForceInputs<'_>,
    start: usize,
    pair_sums: &[PairSum],
    out: &mut [V2],
) -> ForceSummary {
    let mut s = ForceSummary::EMPTY;
    for (offset, force) in out.iter_mut().enumerate() {
        let i = start + offset;
        let mut f = V2::zeros();
        let mut k_max = 0.0_f64;
        let mut k_sum = 0.0;
        if PAIRS {
            let sum = &pair_sums[offset];
            (f, k_max, k_sum) = (sum.force, sum.stiffness_max, sum.stiffness_sum);
        }
        if FACES {
            let a = face_action(inp.law, inp.position[i], inp.radius[i], inp.width);
            f += a.force;
            k_max = larger(k_max, a.stiffness_max);
            k_sum += a.stiffness_sum;
            s.face_evaluations += a.evaluations as u64;
        }
        if GRAVITY {
            f.y -= inp.weight[i];
        }
        if EXTERNAL {
            f += inp.external[i];
        }
        *force = f;
        s.stiffness_max = larger(s.stiffness_max, k_max);
        if inp.per_particle_rule && k_sum > 0.0 {
            s.mass_per_stiffness_min = s.mass_per_stiffness_min.min(inp.mass[i] / k_sum);
        }
        s.force_max = larger(s.force_max, f.norm_squared());
    }
    s.force_max = s.force_max.sqrt();
    s
}

pub(super) fn select_kernel(
    pairs: bool,
    faces: bool,
    gravity: bool,
    external: bool,
) -> ParticleKernel {
    match (pairs, faces, gravity, external) {
        (false, false, false, false) => particle_forces::<false, false, false, false>,
        (false, false, false, true) => particle_forces::<false, false, false, true>,
        (false, false, true, false) => particle_forces::<false, false, true, false>,
        (false, false, true, true) => particle_forces::<false, false, true, true>,
        (false, true, false, false) => particle_forces::<false, true, false, false>,
        (false, true, false, true) => particle_forces::<false, true, false, true>,
        (false, true, true, false) => particle_forces::<false, true, true, false>,
        (false, true, true, true) => particle_forces::<false, true, true, true>,
        (true, false, false, false) => particle_forces::<true, false, false, false>,
        (true, false, false, true) => particle_forces::<true, false, false, true>,
        (true, false, true, false) => particle_forces::<true, false, true, false>,
        (true, false, true, true) => particle_forces::<true, false, true, true>,
        (true, true, false, false) => particle_forces::<true, true, false, false>,
        (true, true, false, true) => particle_forces::<true, true, false, true>,
        (true, true, true, false) => particle_forces::<true, true, true, false>,
        (true, true, true, true) => particle_forces::<true, true, true, true>,
    }
}

/// The central force of the 2D law on a listed pair (on its particle i, N; the one on j is its
/// negative) and |dF/da| (N/m); `None` when the pair is clearly beyond the cutoff. Nearer the
/// cutoff the law itself decides (zero beyond it), so the cutoff holds exactly.
#[inline(always)]
pub(super) fn pair_force(
    law: &InterparticleLaw,
    cutoff: f64,
    p: &Pair,
    position: &[V2],
) -> Option<(V2, f64)> {
    let d = position[p.j as usize] - position[p.i as usize];
    let distance_squared = d.norm_squared();
    let reach = p.radius_sum + cutoff;
    // Skips the square root; the margin leaves the boundary to the law.
    if distance_squared > reach * reach * (1.0 + 1e-9) {
        return None;
    }
    let distance = distance_squared.sqrt();
    let (f, k) = law.force(distance - p.radius_sum, p.effective_radius);
    // Coinciding centres: a fixed direction keeps the force finite and deterministic.
    let n = if distance > 0.0 { d / distance } else { V2::new(1.0, 0.0) };
    Some((n * f, k.abs()))
}

/// The forces of up to [`FORCE_BATCH`] listed pairs, lane by lane the bits of [`pair_force`]:
/// the geometry in one loop, the law in [`InterparticleLaw::force_batch`], the directions in a
/// third, so each loop can run several pairs at once.
struct PairBatch {
    len: usize,
    /// Whether the pair is within reach (else it adds nothing, as `pair_force`'s `None`).
    near: [bool; FORCE_BATCH],
    d: [V2; FORCE_BATCH],
    distance: [f64; FORCE_BATCH],
    gap: [f64; FORCE_BATCH],
    r_eff: [f64; FORCE_BATCH],
    force: [f64; FORCE_BATCH],
    stiffness: [f64; FORCE_BATCH],
}

impl PairBatch {
    fn new() -> Self {
        PairBatch {
            len: 0,
            near: [false; FORCE_BATCH],
            d: [V2::zeros(); FORCE_BATCH],
            distance: [0.0; FORCE_BATCH],
            gap: [0.0; FORCE_BATCH],
            r_eff: [0.0; FORCE_BATCH],
            force: [0.0; FORCE_BATCH],
            stiffness: [0.0; FORCE_BATCH],
        }
    }

    /// Evaluates the pairs `pair(0..len)`.
    #[inline(always)]
    fn evaluate<'p>(
        &mut self,
        law: &InterparticleLaw,
        cutoff: f64,
        position: &[V2],
        len: usize,
        pair: impl Fn(usize) -> &'p Pair,
    ) {
        self.len = len;
        // The gather alone, so that the square roots below run several lanes at once.
        for k in 0..len {
            let p = pair(k);
            let d = position[p.j as usize] - position[p.i as usize];
            self.d[k] = d;
            self.distance[k] = d.norm_squared();
            self.gap[k] = p.radius_sum;
            self.r_eff[k] = p.effective_radius;
        }
        for k in 0..len {
            let (distance_squared, radius_sum) = (self.distance[k], self.gap[k]);
            let reach = radius_sum + cutoff;
            self.near[k] = distance_squared <= reach * reach * (1.0 + 1e-9);
            let distance = distance_squared.sqrt();
            self.distance[k] = distance;
            // A far pair's lane is evaluated at gap 0 (on the parabola, no exponential) and
            // dropped.
            self.gap[k] = if self.near[k] { distance - radius_sum } else { 0.0 };
        }
        law.force_batch(
            &self.gap[..len],
            &self.r_eff[..len],
            &mut self.force[..len],
            &mut self.stiffness[..len],
        );
    }

    /// Pair k's force on its particle i (N) and |dF/da| (N/m), if within reach.
    #[inline(always)]
    fn get(&self, k: usize) -> Option<(V2, f64)> {
        if !self.near[k] {
            return None;
        }
        let distance = self.distance[k];
        let n = if distance > 0.0 { self.d[k] / distance } else { V2::new(1.0, 0.0) };
        Some((n * self.force[k], self.stiffness[k].abs()))
    }
}

/// Pair pass of the particles [start, start + out.len()): each particle's pair forces summed in
/// pair-list order, the same order (hence the same bits) for any split of the particles. A pair
/// skipped beyond the cutoff would add exact zeros, which change no sum. The forces are taken
/// in batches of [`FORCE_BATCH`] pairs and summed in the same order as one by one.
// Not inlined: merged into its caller's closure the loop compiled ~8 % slower (in-process A/B).
#[inline(never)]
pub(super) fn pair_sums_of_part(
    law: &InterparticleLaw,
    list: &NeighborList,
    position: &[V2],
    start: usize,
    out: &mut [PairSum],
) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2 (checked just above).
        return unsafe { pair_sums_avx2(law, list, position, start, out) };
    }
    pair_sums(law, list, position, start, out)
}

/// [`pair_sums`] compiled for AVX2: four lanes of f64 per instruction in the batch loops. AVX2
/// alone brings no fused multiply-add, so every lane rounds as the scalar code does.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn pair_sums_avx2(
    law: &InterparticleLaw,
    list: &NeighborList,
    position: &[V2],
    start: usize,
    out: &mut [PairSum],
) {
    pair_sums(law, list, position, start, out)
}

/// The batched pair pass itself, portable; [`pair_sums_of_part`] picks its build.
#[inline(always)]
pub(super) fn pair_sums(
    law: &InterparticleLaw,
    list: &NeighborList,
    position: &[V2],
    start: usize,
    out: &mut [PairSum],
) {
    let end = start + out.len();
    let cutoff = law.cutoff();
    out.fill(PairSum::default());
    let mut batch = PairBatch::new();
    // Pairs from below the range come first in every member's list order. The entries are sorted
    // by pair index, and the pairs by their i, so they lead each member's entries: a pair is from
    // below iff its index is below the first pair listed from `start`. Comparing the index
    // decides without loading the pair (a cache miss per particle, ~12 % of this function's
    // samples in a drying run, `perf`), and the first part (all of one thread's) has none.
    let below = list.pair_starts[start];
    if below > 0 {
        // (member, pair) in summing order, evaluated a batch at a time.
        let mut queue: [(u32, u32); FORCE_BATCH] = [(0, 0); FORCE_BATCH];
        let mut queued = 0;
        let flush = |queue: &[(u32, u32)], out: &mut [PairSum], batch: &mut PairBatch| {
            batch
                .evaluate(law, cutoff, position, queue.len(), |k| &list.pairs[queue[k].1 as usize]);
            for (k, &(member, _)) in queue.iter().enumerate() {
                if let Some((f, stiffness)) = batch.get(k) {
                    // x * -1 is exact: the same bits as the owner of i subtracting.
                    out[member as usize - start].add(f * -1.0, stiffness);
                }
            }
        };
        for k in start..end {
            for &code in list.entries_of(k) {
                if code >> 1 >= below {
                    break;
                }
                queue[queued] = (k as u32, code >> 1);
                queued += 1;
                if queued == FORCE_BATCH {
                    flush(&queue, out, &mut batch);
                    queued = 0;
                }
            }
        }
        flush(&queue[..queued], out, &mut batch);
    }
    for pairs in list.pairs_from(start..end).chunks(FORCE_BATCH) {
        batch.evaluate(law, cutoff, position, pairs.len(), |k| &pairs[k]);
        for (k, p) in pairs.iter().enumerate() {
            if let Some((f, stiffness)) = batch.get(k) {
                out[p.i as usize - start].add(f, stiffness);
                let j = p.j as usize;
                if j < end {
                    out[j - start].add(f * -1.0, stiffness);
                }
            }
        }
    }
}

/// max(a, b) for an accumulator `a` that is never NaN: a NaN `b` is ignored as `f64::max` would,
/// in one compare instead of f64::max's NaN handling (the hot loops run it per pair).
#[inline]
pub(super) fn larger(a: f64, b: f64) -> f64 {
    if b > a {
        b
    } else {
        a
    }
}

pub(super) use crate::neighbors::keep_top_two;

/// Part boundaries [0, .., n] of about equal work (pairs listed from a part, plus its particles).
pub(super) fn balanced_parts(pair_starts: &[u32], parts: usize) -> Vec<usize> {
    let n = pair_starts.len() - 1;
    let work = |i: usize| pair_starts[i] as usize + i;
    let total = work(n);
    let first_reaching = |target: usize| {
        let (mut lo, mut hi) = (0, n);
        while lo < hi {
            let mid = (lo + hi) / 2;
            if work(mid) < target {
                lo = mid + 1
            } else {
                hi = mid
            }
        }
        lo
    };
    let mut starts: Vec<usize> = (0..parts).map(|k| first_reaching(k * total / parts)).collect();
    starts.push(n);
    starts.dedup();
    starts
}

/// Runs `run` over the parts of a force pass, in parallel or not, and merges their summaries
/// (max, min and counts: the same for any split).
pub(super) fn reduce_parts<T: Send>(
    parallel: bool,
    parts: impl Iterator<Item = T>,
    run: impl Fn(T) -> ForceSummary + Sync + Send,
) -> ForceSummary {
    if parallel {
        parts
            .collect::<Vec<_>>()
            .into_par_iter()
            .map(run)
            .reduce(|| ForceSummary::EMPTY, ForceSummary::merge)
    } else {
        parts.map(run).fold(ForceSummary::EMPTY, ForceSummary::merge)
    }
}

/// One part of the particles: (first index, forces), (first index, pair sums).
pub(super) type PartOf<'a> = ((usize, &'a mut [V2]), (usize, &'a mut [PairSum]));

/// `data` cut at `starts` ([0, .., n]), with each part's first index.
pub(super) fn split_at_starts<'a, T>(
    starts: &[usize],
    mut data: &'a mut [T],
) -> Vec<(usize, &'a mut [T])> {
    let mut parts = Vec::with_capacity(starts.len());
    for w in starts.windows(2) {
        let (part, rest) = std::mem::take(&mut data).split_at_mut(w[1] - w[0]);
        parts.push((w[0], part));
        data = rest;
    }
    parts
}

/// Runs `f` over fixed-size chunks of two arrays of equal length, chunk by chunk, in parallel or
/// not; results in chunk order.
pub(super) fn chunked_pair<T: Send, U: Send, S: Send>(
    parallel: bool,
    a: &mut [T],
    b: &mut [U],
    chunk: usize,
    f: impl Fn(usize, &mut [T], &mut [U]) -> S + Sync + Send,
) -> Vec<S> {
    if parallel {
        a.par_chunks_mut(chunk)
            .zip(b.par_chunks_mut(chunk))
            .enumerate()
            .map(|(c, (x, y))| f(c * chunk, x, y))
            .collect()
    } else {
        a.chunks_mut(chunk)
            .zip(b.chunks_mut(chunk))
            .enumerate()
            .map(|(c, (x, y))| f(c * chunk, x, y))
            .collect()
    }
}
