//! The explicit DEM engine (paper 2.3, Eqs. 7-9): central differences with the adaptive time
//! step of Eq. 8 and mass-proportional damping, over the effects a scene names.
//!
//! One step: velocities and positions from the forces at the current positions, then the
//! neighbour list check, then the forces (and the next time step) at the new positions. So after
//! construction and after every step, `force`, `dt` and the diagnostics belong to the current
//! positions.
//!
//! Determinism: each particle sums its pair forces in the order of the pair list (pairs sorted by
//! their first particle), whichever way the particles are split among threads: a thread that owns
//! the particles [a, b) first adds the pairs that reach into its range from below a (their list
//! index is lower than that of every pair listed from the range), then scatters the pairs listed
//! from its range to both particles in list order (tested against a gather of one slot per pair).
//! Sums over particles (energies) combine fixed-size chunks in chunk order. So 1 and N threads
//! give bitwise the same numbers.

use std::sync::Arc;

use nalgebra::Vector2;
use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::forces::damping::{damped_velocity, dissipated_energy};
use crate::forces::faces::{face_action, face_potential};
use crate::forces::gravity::{buoyant_weight, gravity_potential};
use crate::forces::InterparticleLaw;
use crate::material::Material;
use crate::neighbors::{NeighborList, Pair};
use crate::particles::Particles;

type V2 = Vector2<f64>;

mod restart;

/// Particles per chunk of the per-particle passes; fixed so results do not depend on threads.
const PARTICLE_CHUNK: usize = 128;
/// Fewest particles for which the passes run in parallel.
pub const MIN_PARALLEL_PARTICLES: usize = 1024;
/// Default Verlet skin in units of the force cutoff.
pub const DEFAULT_SKIN_FACTOR: f64 = 0.25;
/// Default travel limit per step, as a fraction of the transition distance of the force law.
pub const DEFAULT_TRAVEL_LIMIT: f64 = 0.1;
/// Largest displacement in one step, as a fraction of the particle radius, before the run stops.
pub const MAX_STEP_FRACTION_OF_RADIUS: f64 = 0.25;

/// The effects a scene asks for. Each one off costs nothing in the step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Effects {
    pub interparticle: bool,
    pub faces: bool,
    pub gravity: bool,
    pub damping: bool,
    /// Capillary forces: supplied by the drying loop as external forces
    /// ([`Engine::set_external_forces`]).
    pub capillary: bool,
}

impl Effects {
    pub const NAMES: [&'static str; 5] =
        ["interparticle", "faces", "gravity", "damping", "capillary"];

    /// The relaxation default: interparticle + faces + damping.
    pub fn relaxation() -> Self {
        Effects { interparticle: true, faces: true, damping: true, ..Default::default() }
    }

    pub fn from_names<S: AsRef<str>>(names: &[S]) -> Result<Self> {
        let mut e = Effects::default();
        for name in names {
            let slot = match name.as_ref() {
                "interparticle" => &mut e.interparticle,
                "faces" => &mut e.faces,
                "gravity" => &mut e.gravity,
                "damping" => &mut e.damping,
                "capillary" => &mut e.capillary,
                other => {
                    return Err(Error::invalid(
                        "effects",
                        format!("unknown effect {other:?}; known: {}", Effects::NAMES.join(", ")),
                    ))
                }
            };
            *slot = true;
        }
        Ok(e)
    }

    pub fn names(&self) -> Vec<&'static str> {
        let on = [self.interparticle, self.faces, self.gravity, self.damping, self.capillary];
        Effects::NAMES.iter().zip(on).filter(|(_, on)| *on).map(|(n, _)| *n).collect()
    }
}

/// How the time step follows the stiffness.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TimeStepRule {
    /// Eq. 8: dt = 2 beta sqrt(m_min / k_max), k_max over all interacting pairs and faces.
    #[default]
    Eq8,
    /// dt = 2 beta min_i sqrt(m_i / sum_j k_ij): each particle with the sum of its stiffnesses.
    PerParticle,
}

impl TimeStepRule {
    pub fn parse(name: &str) -> Result<Self> {
        match name {
            "eq8" => Ok(TimeStepRule::Eq8),
            "per_particle" => Ok(TimeStepRule::PerParticle),
            other => Err(Error::invalid(
                "time_step_rule",
                format!("must be \"eq8\" or \"per_particle\", got {other:?}"),
            )),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            TimeStepRule::Eq8 => "eq8",
            TimeStepRule::PerParticle => "per_particle",
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct EngineOptions {
    pub effects: Effects,
    /// beta of Eq. 8, 0 < beta <= 1 (paper: 0.1).
    pub beta: f64,
    /// alpha of Eq. 9, 1/s (paper: 1e5); used when `effects.damping` is on.
    pub damping: f64,
    /// Worker threads of the engine's own pool; `None` means rayon's default count.
    pub threads: Option<usize>,
    /// Verlet skin, m; `None` means DEFAULT_SKIN_FACTOR x the force cutoff.
    pub skin: Option<f64>,
    pub time_step_rule: TimeStepRule,
    /// Upper bound on the time step, s (`None`: none).
    pub max_time_step: Option<f64>,
    /// Guard 1: take at least the load stiffness 2 sqrt(f_p |F_i|) of every particle as k in
    /// Eq. 8 (see [`load_stiffness`]).
    pub stiffness_guard: bool,
    /// Guard 2: no particle travels more than this fraction of the transition distance in a step
    /// (0 = off).
    pub travel_limit: f64,
}

impl Default for EngineOptions {
    fn default() -> Self {
        EngineOptions {
            effects: Effects::relaxation(),
            beta: 0.1,
            damping: 1e5,
            threads: None,
            skin: None,
            time_step_rule: TimeStepRule::Eq8,
            max_time_step: None,
            stiffness_guard: true,
            travel_limit: DEFAULT_TRAVEL_LIMIT,
        }
    }
}

/// Counters of the work done, so tests can prove an effect that is off costs nothing.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    pub steps: u64,
    /// Force passes (one after each step, plus one per change of the external forces).
    pub force_computations: u64,
    /// Listed pairs visited by the pair pass (each one either in or beyond the cutoff).
    pub pair_evaluations: u64,
    /// Particle-face force law evaluations (faces within the cutoff).
    pub face_evaluations: u64,
    pub gravity_evaluations: u64,
    pub external_force_applications: u64,
    pub neighbor_rebuilds: u64,
    /// Water-front constructions, counted by the drying loop via [`Engine::record_front_evaluation`].
    pub front_evaluations: u64,
}

/// Energy terms, J. In a run, kinetic + potential + dissipated - external_work stays constant.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Energy {
    pub kinetic: f64,
    pub potential: f64,
    pub dissipated: f64,
    pub external_work: f64,
}

/// A particle's pair forces, summed in pair-list order: kept so that a change of the external
/// forces only re-sums (the positions have not moved).
#[derive(Debug, Clone, Copy, Default)]
struct PairSum {
    force: V2,
    /// Largest and summed |dF/da| of the particle's pairs, N/m.
    stiffness_max: f64,
    stiffness_sum: f64,
}

impl PairSum {
    #[inline]
    fn add(&mut self, force: V2, stiffness: f64) {
        self.force += force;
        self.stiffness_max = larger(self.stiffness_max, stiffness);
        self.stiffness_sum += stiffness;
    }
}

/// Reduction of one chunk of the per-particle force pass.
#[derive(Debug, Clone, Copy)]
struct ForceSummary {
    stiffness_max: f64,
    /// min over particles with stiffness of m_i / sum_j k_ij, kg m/N = s^2.
    mass_per_stiffness_min: f64,
    face_evaluations: u64,
    force_max: f64,
}

impl ForceSummary {
    const EMPTY: ForceSummary = ForceSummary {
        stiffness_max: 0.0,
        mass_per_stiffness_min: f64::INFINITY,
        face_evaluations: 0,
        force_max: 0.0,
    };

    fn merge(self, o: ForceSummary) -> ForceSummary {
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
struct UpdateSummary {
    step_max_squared: f64,
    speed_max_squared: f64,
    /// The two largest squared drifts since the last neighbour build (distinct particles).
    drift_top_squared: [f64; 2],
    dissipated: f64,
    external_work: f64,
    /// First particle of the chunk with a non-finite or too large update, and its displacement.
    failure: Option<(usize, f64)>,
}

impl UpdateSummary {
    const EMPTY: UpdateSummary = UpdateSummary {
        step_max_squared: 0.0,
        speed_max_squared: 0.0,
        drift_top_squared: [0.0; 2],
        dissipated: 0.0,
        external_work: 0.0,
        failure: None,
    };
}

struct ForceInputs<'a> {
    law: &'a InterparticleLaw,
    width: f64,
    position: &'a [V2],
    radius: &'a [f64],
    mass: &'a [f64],
    weight: &'a [f64],
    external: &'a [V2],
    /// Only the per-particle time-step rule needs m_i / sum_j k_ij (a division per particle).
    per_particle_rule: bool,
}

/// (inputs, first particle, its pair sums, its forces out).
type ParticleKernel = fn(&ForceInputs<'_>, usize, &[PairSum], &mut [V2]) -> ForceSummary;

/// Per-particle force pass, one monomorphised kernel per effect set: an effect that is off is
/// compiled out of the loop.
fn particle_forces<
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

fn select_kernel(pairs: bool, faces: bool, gravity: bool, external: bool) -> ParticleKernel {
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
fn pair_force(law: &InterparticleLaw, cutoff: f64, p: &Pair, position: &[V2]) -> Option<(V2, f64)> {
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

/// Pair pass of the particles [start, start + out.len()): each particle's pair forces summed in
/// pair-list order, the same order (hence the same bits) for any split of the particles. A pair
/// skipped beyond the cutoff would add exact zeros, which change no sum.
// Not inlined: merged into its caller's closure the loop compiled ~8 % slower (in-process A/B).
#[inline(never)]
fn pair_sums_of_part(
    law: &InterparticleLaw,
    list: &NeighborList,
    position: &[V2],
    start: usize,
    out: &mut [PairSum],
) {
    let end = start + out.len();
    let cutoff = law.cutoff();
    out.fill(PairSum::default());
    // Pairs from below the range come first in every member's list order. The entries are sorted
    // by pair index, and the pairs by their i, so they lead each member's entries: a pair is from
    // below iff its index is below the first pair listed from `start`. Comparing the index
    // decides without loading the pair (a cache miss per particle, ~12 % of this function's
    // samples in a drying run, `perf`), and the first part (all of one thread's) has none.
    let below = list.pair_starts[start];
    if below > 0 {
        for (k, sum) in (start..end).zip(out.iter_mut()) {
            for &code in list.entries_of(k) {
                if code >> 1 >= below {
                    break;
                }
                let p = &list.pairs[(code >> 1) as usize];
                if let Some((f, stiffness)) = pair_force(law, cutoff, p, position) {
                    // x * -1 is exact: the same bits as the owner of i subtracting.
                    sum.add(f * -1.0, stiffness);
                }
            }
        }
    }
    for p in list.pairs_from(start..end) {
        if let Some((f, stiffness)) = pair_force(law, cutoff, p, position) {
            out[p.i as usize - start].add(f, stiffness);
            let j = p.j as usize;
            if j < end {
                out[j - start].add(f * -1.0, stiffness);
            }
        }
    }
}

/// The stiffness of the Eq. 5 parabola at the depth where it balances a force `force` (N):
/// F = f_p d^2 gives k = 2 f_p d = 2 sqrt(f_p F), N/m. The law's tangent stiffness nearly
/// vanishes around the equilibrium distance while the parabola stiffens at once below it, so a
/// particle pushed by `force` meets this stiffness within a few steps; Eq. 8 with the current
/// tangent stiffness alone would let it overshoot deep into the parabola.
#[inline]
pub fn load_stiffness(f_p: f64, force: f64) -> f64 {
    2.0 * (f_p * force).sqrt()
}

/// Eq. 8: dt = 2 beta sqrt(m_min / k_max), s.
#[inline]
pub fn time_step_eq8(beta: f64, mass_min: f64, stiffness_max: f64) -> f64 {
    2.0 * beta * (mass_min / stiffness_max).sqrt()
}

/// The per-particle rule: dt = 2 beta sqrt(min_i m_i / sum_j k_ij), s. For a particle with one
/// neighbour of equal mass the undamped stability limit is sqrt(2) sqrt(m/k), i.e. beta = 0.707.
#[inline]
pub fn time_step_per_particle(beta: f64, mass_per_stiffness_min: f64) -> f64 {
    2.0 * beta * mass_per_stiffness_min.sqrt()
}

/// A spatial order for storage: columns of cells (width about one interaction reach), by height
/// within a column. Neighbours then sit close in memory, which keeps the per-particle gather of
/// pair slots in cache. Ties break by input index, so the order is deterministic.
fn spatial_order(positions: &[V2], radii: &[f64], cutoff: f64) -> Vec<usize> {
    let r_max = radii.iter().copied().fold(0.0, f64::max);
    let cell = (2.0 * r_max + cutoff).max(f64::MIN_POSITIVE);
    let x_min = positions.iter().map(|p| p.x).fold(f64::INFINITY, f64::min);
    let mut order: Vec<usize> = (0..positions.len()).collect();
    let column = |k: usize| ((positions[k].x - x_min) / cell).floor() as i64;
    order.sort_by(|&a, &b| {
        column(a).cmp(&column(b)).then(positions[a].y.total_cmp(&positions[b].y)).then(a.cmp(&b))
    });
    order
}

/// max(a, b) for an accumulator `a` that is never NaN: a NaN `b` is ignored as `f64::max` would,
/// in one compare instead of f64::max's NaN handling (the hot loops run it per pair).
#[inline]
fn larger(a: f64, b: f64) -> f64 {
    if b > a {
        b
    } else {
        a
    }
}

/// The two largest of `top` (sorted, largest first) and `x`.
#[inline]
fn keep_top_two(top: [f64; 2], x: f64) -> [f64; 2] {
    if x > top[0] {
        [x, top[0]]
    } else if x > top[1] {
        [top[0], x]
    } else {
        top
    }
}

/// Part boundaries [0, .., n] of about equal work (pairs listed from a part, plus its particles).
fn balanced_parts(pair_starts: &[u32], parts: usize) -> Vec<usize> {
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

/// One part of the particles: (first index, forces), (first index, pair sums).
type PartOf<'a> = ((usize, &'a mut [V2]), (usize, &'a mut [PairSum]));

/// `data` cut at `starts` ([0, .., n]), with each part's first index.
fn split_at_starts<'a, T>(starts: &[usize], mut data: &'a mut [T]) -> Vec<(usize, &'a mut [T])> {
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
fn chunked_pair<T: Send, U: Send, S: Send>(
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

pub struct Engine {
    particles: Particles,
    law: InterparticleLaw,
    options: EngineOptions,
    width: f64,
    /// Buoyant weight per particle, N (empty without gravity).
    weight: Vec<f64>,
    external: Option<Vec<V2>>,
    neighbors: NeighborList,
    pair_sums: Vec<PairSum>,
    /// First particle of each part of the pair pass, and n: one part per thread (each part
    /// boundary repeats the pairs that cross it), of about equal work, set at every rebuild.
    part_starts: Vec<usize>,
    position_next: Vec<V2>,
    velocity_next: Vec<V2>,
    pool: Option<Arc<rayon::ThreadPool>>,
    parallel: bool,
    mass_min: f64,
    /// Stiffness used when nothing interacts, N/m (see `reference_stiffness`).
    reference_stiffness: f64,
    time: f64,
    dt: f64,
    /// The previous step's dt; `None` before the first step (which then kicks half a step).
    dt_previous: Option<f64>,
    stats: Stats,
    dissipated: f64,
    external_work: f64,
    last_step_displacement: f64,
    /// Largest speed after the last step, m/s.
    speed_max: f64,
    force_summary: ForceSummary,
}

impl Engine {
    /// An engine for particles at rest at `positions` (m) with `radii` (m) in a mold of `width` (m).
    pub fn new(
        positions: &[V2],
        radii: &[f64],
        width: f64,
        material: &Material,
        options: EngineOptions,
    ) -> Result<Self> {
        let law = InterparticleLaw::new(material)?;
        Self::with_law(positions, radii, width, material, law, options)
    }

    /// As [`Engine::new`] with a force law already built from `material`.
    pub fn with_law(
        positions: &[V2],
        radii: &[f64],
        width: f64,
        material: &Material,
        law: InterparticleLaw,
        options: EngineOptions,
    ) -> Result<Self> {
        crate::error::require_positive("width", width, "m")?;
        if !(options.beta > 0.0 && options.beta <= 1.0) {
            return Err(Error::invalid(
                "beta",
                format!("must lie in (0, 1] (Eq. 8), got {}", options.beta),
            ));
        }
        crate::error::require_non_negative("damping", options.damping, "1/s")?;
        if let Some(s) = options.skin {
            crate::error::require_positive("skin", s, "m")?;
        }
        if !(options.travel_limit.is_finite() && options.travel_limit >= 0.0) {
            return Err(Error::invalid(
                "travel_limit",
                format!(
                    "must be a finite fraction >= 0 of the transition distance (0 = off), got {}",
                    options.travel_limit
                ),
            ));
        }
        if let Some(t) = options.max_time_step {
            crate::error::require_positive("max_time_step", t, "s")?;
        }
        let pool = match options.threads {
            None => None,
            Some(0) => {
                return Err(Error::invalid(
                    "threads",
                    "must be at least 1 (or None for rayon's default)",
                ))
            }
            Some(n) => {
                Some(Arc::new(rayon::ThreadPoolBuilder::new().num_threads(n).build().map_err(
                    |e| Error::invalid("threads", format!("cannot start {n} threads: {e}")),
                )?))
            }
        };
        // Without a thread count, a dedicated pool of rayon's default size (so steps can run
        // inside it, see `in_pool`); one thread needs no pool.
        let pool = match (pool, rayon::current_num_threads()) {
            (None, n) if n > 1 => {
                Some(Arc::new(rayon::ThreadPoolBuilder::new().num_threads(n).build().map_err(
                    |e| Error::invalid("threads", format!("cannot start {n} threads: {e}")),
                )?))
            }
            (p, _) => p,
        };
        let threads = pool.as_ref().map_or(1, |p| p.current_num_threads());
        // Validate in input order (errors name the input index), then store in spatial order.
        Particles::new(positions, radii, material)?;
        if positions.is_empty() {
            return Err(Error::invalid("positions", "needs at least one particle"));
        }
        let order = spatial_order(positions, radii, law.cutoff());
        let sorted_positions: Vec<V2> = order.iter().map(|&k| positions[k]).collect();
        let sorted_radii: Vec<f64> = order.iter().map(|&k| radii[k]).collect();
        let mut particles = Particles::new(&sorted_positions, &sorted_radii, material)?;
        particles.id = order.iter().map(|&k| k as u64).collect();
        let n = particles.len();
        let weight = if options.effects.gravity {
            particles.radius.iter().map(|&r| buoyant_weight(material, r)).collect()
        } else {
            Vec::new()
        };
        let skin = options.skin.unwrap_or(DEFAULT_SKIN_FACTOR * law.cutoff());
        let r_min = particles.min_radius();
        let reference_stiffness = match law.pair(law.transition(), r_min, r_min).1.abs() {
            k if k > 0.0 && k.is_finite() => k,
            // A law that is flat at the transition: fall back to the parabola's scale.
            _ => law.f_p() * law.transition(),
        };
        let mut engine = Engine {
            mass_min: particles.min_mass(),
            particles,
            neighbors: NeighborList::new(law.cutoff(), skin),
            law,
            options,
            width,
            weight,
            external: None,
            pair_sums: vec![PairSum::default(); n],
            part_starts: vec![0, n],
            position_next: vec![V2::zeros(); n],
            velocity_next: vec![V2::zeros(); n],
            pool,
            // A small system runs its passes on the calling thread: a fork-join per pass costs
            // more than the work, and on a busy machine waiting for a descheduled worker at every
            // pass made tiny runs crawl. The chunks are the same, so are the numbers.
            parallel: threads > 1 && n >= MIN_PARALLEL_PARTICLES,
            reference_stiffness,
            time: 0.0,
            dt: 0.0,
            dt_previous: None,
            stats: Stats::default(),
            dissipated: 0.0,
            external_work: 0.0,
            last_step_displacement: 0.0,
            speed_max: 0.0,
            force_summary: ForceSummary::EMPTY,
        };
        if engine.options.effects.interparticle {
            engine.rebuild_neighbors();
        }
        engine.compute_forces();
        Ok(engine)
    }

    fn rebuild_neighbors(&mut self) {
        let parallel = self.parallel;
        let pool = self.pool.clone();
        let Engine { neighbors, particles, .. } = self;
        let mut build = || neighbors.build(&particles.position, &particles.radius, parallel);
        match (pool, parallel) {
            (Some(p), true) => p.install(build),
            _ => build(),
        }
        if let (Some(pool), true) = (&self.pool, self.parallel) {
            self.part_starts =
                balanced_parts(&self.neighbors.pair_starts, pool.current_num_threads());
        }
        self.stats.neighbor_rebuilds += 1;
    }

    /// Forces at the current positions, and the time step that goes with them.
    fn compute_forces(&mut self) {
        self.particle_pass(true);
    }

    /// The totals again after a change of the external forces (the positions have not moved, so
    /// the pair sums stand), and the time step.
    fn sum_particle_forces(&mut self) {
        self.particle_pass(false);
    }

    /// The particle pass: each particle adds its pair sum (recomputed if `pairs_moved`), faces,
    /// gravity and external force; then the time step.
    fn particle_pass(&mut self, pairs_moved: bool) {
        let effects = self.options.effects;
        let pairs_on = effects.interparticle && !self.neighbors.pairs.is_empty();
        let recompute_pairs = pairs_moved && pairs_on;
        let external_on = self.external.is_some();
        let parallel = self.parallel;
        let pool = self.pool.clone();
        let n = self.particles.len();
        let per_particle_rule = self.options.time_step_rule == TimeStepRule::PerParticle;
        let empty: [V2; 0] = [];
        let Engine {
            particles,
            law,
            neighbors,
            pair_sums,
            weight,
            external,
            width,
            part_starts,
            ..
        } = self;
        let mut work = || {
            let (law, list) = (&*law, &*neighbors);
            let Particles { position, radius, mass, force, .. } = particles;
            let inputs = ForceInputs {
                law,
                width: *width,
                position,
                radius,
                mass,
                weight,
                external: external.as_deref().unwrap_or(&empty),
                per_particle_rule,
            };
            let kernel = select_kernel(pairs_on, effects.faces, effects.gravity, external_on);
            if recompute_pairs {
                // One part per thread: its pair sums, then its particles' totals (no barrier
                // between the two). The summary's max, min and counts do not depend on the split.
                let run = |((start, forces), (_, sums)): PartOf<'_>| {
                    pair_sums_of_part(law, list, position, start, sums);
                    kernel(&inputs, start, sums, forces)
                };
                // (One split per array, zipped: a single split returning triples compiled ~10 %
                // slower on one thread, in-process A/B.)
                let parts = split_at_starts(part_starts, force)
                    .into_iter()
                    .zip(split_at_starts(part_starts, pair_sums));
                if parallel {
                    parts
                        .collect::<Vec<_>>()
                        .into_par_iter()
                        .map(run)
                        .reduce(|| ForceSummary::EMPTY, ForceSummary::merge)
                } else {
                    parts.map(run).fold(ForceSummary::EMPTY, ForceSummary::merge)
                }
            } else {
                chunked_pair(parallel, force, pair_sums, PARTICLE_CHUNK, |start, forces, sums| {
                    kernel(&inputs, start, sums, forces)
                })
                .into_iter()
                .fold(ForceSummary::EMPTY, ForceSummary::merge)
            }
        };
        let summary = match (pool, parallel) {
            (Some(p), true) => p.install(work),
            _ => work(),
        };
        if recompute_pairs {
            self.stats.pair_evaluations += self.neighbors.pairs.len() as u64;
        }
        self.stats.force_computations += 1;
        self.stats.face_evaluations += summary.face_evaluations;
        if effects.gravity {
            self.stats.gravity_evaluations += n as u64;
        }
        if external_on {
            self.stats.external_force_applications += n as u64;
        }
        self.force_summary = summary;
        self.dt = self.time_step_for(&summary);
    }

    fn time_step_for(&self, s: &ForceSummary) -> f64 {
        let beta = self.options.beta;
        let guard = if self.options.stiffness_guard {
            load_stiffness(self.law.f_p(), s.force_max)
        } else {
            0.0
        };
        let mut dt = match self.options.time_step_rule {
            TimeStepRule::Eq8 => {
                let k = s.stiffness_max.max(guard);
                let k = if k > 0.0 { k } else { self.reference_stiffness };
                time_step_eq8(beta, self.mass_min, k)
            }
            TimeStepRule::PerParticle => {
                let mut ratio = s.mass_per_stiffness_min;
                if guard > 0.0 {
                    ratio = ratio.min(self.mass_min / guard);
                }
                if !ratio.is_finite() {
                    ratio = self.mass_min / self.reference_stiffness;
                }
                time_step_per_particle(beta, ratio)
            }
        };
        if self.options.travel_limit > 0.0 && self.speed_max > 0.0 {
            dt = dt.min(self.max_travel() / self.speed_max);
        }
        if let Some(cap) = self.options.max_time_step {
            dt = dt.min(cap);
        }
        dt
    }

    /// One central-difference step (Eqs. 7-9). On failure the state of the last finished step is
    /// kept and the error names the particle, the step and the quantity.
    pub fn step(&mut self) -> Result<()> {
        let alpha = if self.options.effects.damping { self.options.damping } else { 0.0 };
        self.step_with(self.dt, alpha)
    }

    /// [`Engine::step`] with a time step `dt` (s) and damping `alpha` (1/s) chosen by the caller
    /// (the FIRE relaxation, `solver::fire`); the same guards apply.
    pub(crate) fn step_with(&mut self, dt: f64, alpha: f64) -> Result<()> {
        // Velocities live at half steps; with a changing dt the kick spans the mean of both.
        let h = match self.dt_previous {
            Some(prev) => 0.5 * (prev + dt),
            None => 0.5 * dt,
        };
        let step_limit = 0.5 * self.neighbors.skin;
        let parallel = self.parallel;
        let pool = self.pool.clone();
        let empty: [V2; 0] = [];
        let Engine { particles, neighbors, external, position_next, velocity_next, .. } = self;
        let (p, n) = (&*particles, &*neighbors);
        let external = external.as_deref().unwrap_or(&empty);
        let track_drift = self.options.effects.interparticle;
        let mut work = || {
            chunked_pair(
                parallel,
                position_next,
                velocity_next,
                PARTICLE_CHUNK,
                |start, out, out_v| {
                    let mut s = UpdateSummary::EMPTY;
                    for (offset, (x_new, v_new)) in out.iter_mut().zip(out_v.iter_mut()).enumerate()
                    {
                        let i = start + offset;
                        let v_old = p.velocity[i];
                        let v = damped_velocity(v_old, p.force[i], p.inverse_mass[i], alpha, h);
                        let dx = v * dt;
                        *x_new = p.position[i] + dx;
                        *v_new = v;
                        let step_squared = dx.norm_squared();
                        let limit = (MAX_STEP_FRACTION_OF_RADIUS * p.radius[i]).min(step_limit);
                        // Written negated so that a NaN displacement fails too.
                        #[allow(clippy::neg_cmp_op_on_partial_ord)]
                        let too_far = !(step_squared <= limit * limit);
                        if s.failure.is_none() && too_far {
                            s.failure = Some((i, step_squared.sqrt()));
                        }
                        s.step_max_squared = larger(s.step_max_squared, step_squared);
                        s.speed_max_squared = larger(s.speed_max_squared, v.norm_squared());
                        if track_drift {
                            s.drift_top_squared = keep_top_two(
                                s.drift_top_squared,
                                (*x_new - n.reference[i]).norm_squared(),
                            );
                        }
                        if alpha > 0.0 {
                            s.dissipated += dissipated_energy(alpha, p.mass[i], v_old, v, h);
                        }
                        if !external.is_empty() {
                            s.external_work += external[i].dot(&dx);
                        }
                    }
                    s
                },
            )
        };
        let summaries = match (pool, parallel) {
            (Some(pl), true) => pl.install(work),
            _ => work(),
        };
        let mut total = UpdateSummary::EMPTY;
        for s in &summaries {
            total.step_max_squared = total.step_max_squared.max(s.step_max_squared);
            total.speed_max_squared = total.speed_max_squared.max(s.speed_max_squared);
            total.drift_top_squared = keep_top_two(
                keep_top_two(total.drift_top_squared, s.drift_top_squared[0]),
                s.drift_top_squared[1],
            );
            total.dissipated += s.dissipated;
            total.external_work += s.external_work;
            if total.failure.is_none() {
                total.failure = s.failure;
            }
        }
        if let Some((i, moved)) = total.failure {
            let limit = (MAX_STEP_FRACTION_OF_RADIUS * self.particles.radius[i]).min(step_limit);
            return Err(Error::simulation(
                "displacement",
                Some(self.particles.id[i] as usize),
                Some(self.stats.steps + 1),
                format!(
                    "the particle would move {moved:e} m in one step (dt = {dt:e} s), more than the allowed \
                     {limit:e} m (a quarter of its radius or half the neighbour skin): the forces are too \
                     large for the time step; reduce beta or check the inputs. The state of step {} is kept",
                    self.stats.steps
                ),
            ));
        }
        std::mem::swap(&mut self.particles.position, &mut self.position_next);
        std::mem::swap(&mut self.particles.velocity, &mut self.velocity_next);
        self.time += dt;
        self.dt_previous = Some(dt);
        self.stats.steps += 1;
        self.dissipated += total.dissipated;
        self.external_work += total.external_work;
        self.last_step_displacement = total.step_max_squared.sqrt();
        self.speed_max = total.speed_max_squared.sqrt();
        let [a, b] = total.drift_top_squared;
        if self.options.effects.interparticle && self.neighbors.needs_rebuild(a.sqrt(), b.sqrt()) {
            self.rebuild_neighbors();
        }
        self.compute_forces();
        Ok(())
    }

    /// `n` steps; stops at the first failure with the state of the last finished step.
    pub fn step_n(&mut self, n: u64) -> Result<()> {
        self.in_pool(|e| {
            for _ in 0..n {
                e.step()?;
            }
            Ok(())
        })
    }

    /// The engine's dedicated pool when it runs in parallel, so that loops around `step` that
    /// live outside the engine (the drying programme) can run on one of its workers too.
    pub fn pool(&self) -> Option<Arc<rayon::ThreadPool>> {
        if self.parallel {
            self.pool.clone()
        } else {
            None
        }
    }

    /// Runs `f` on a worker of the engine's pool, so the parallel passes of many steps do not
    /// each pay a wake-up of the pool from an outside thread.
    pub fn in_pool<R: Send>(&mut self, f: impl FnOnce(&mut Engine) -> R + Send) -> R {
        match (self.pool.clone(), self.parallel) {
            (Some(pool), true) => pool.install(|| f(self)),
            _ => f(self),
        }
    }

    /// Per-particle external forces (N) in input (id) order, e.g. the capillary forces of the drying loop; held until
    /// changed. The forces and the time step are recomputed at once.
    pub fn set_external_forces(&mut self, forces: &[V2]) -> Result<()> {
        if forces.len() != self.particles.len() {
            return Err(Error::invalid(
                "external_forces",
                format!(
                    "must hold one force per particle: {} particles, {} forces",
                    self.particles.len(),
                    forces.len()
                ),
            ));
        }
        if let Some(i) = forces.iter().position(|f| !f.x.is_finite() || !f.y.is_finite()) {
            // `i` is an input index here: forces come in input (id) order.
            return Err(Error::invalid(
                "external_forces",
                format!("force on particle {i} is not finite (N)"),
            ));
        }
        self.external = Some(self.particles.id.iter().map(|&k| forces[k as usize]).collect());
        // The positions have not moved: the pair sums stand, only the totals change.
        self.sum_particle_forces();
        Ok(())
    }

    /// The stored particles' velocities (spatial order, m/s), for FIRE's velocity mixing.
    pub(crate) fn velocities_mut(&mut self) -> &mut [V2] {
        &mut self.particles.velocity
    }

    /// Puts the particles at rest at `positions` (input order, m), at pseudo-time `time` (s),
    /// counting `steps` more steps: the state a solver found by itself (the implicit scheme,
    /// `solver::implicit`). Neighbours and forces follow the new positions; the external forces
    /// are kept.
    pub fn place(&mut self, positions: &[V2], time: f64, steps: u64) -> Result<()> {
        if positions.len() != self.particles.len() {
            return Err(Error::invalid(
                "positions",
                format!(
                    "must hold one position per particle: {} particles, {} positions",
                    self.particles.len(),
                    positions.len()
                ),
            ));
        }
        if let Some(i) = positions.iter().position(|p| !p.x.is_finite() || !p.y.is_finite()) {
            return Err(Error::invalid(
                "positions",
                format!("position of particle {i} is not finite (m)"),
            ));
        }
        for (k, &id) in self.particles.id.iter().enumerate() {
            self.particles.position[k] = positions[id as usize];
            self.particles.velocity[k] = V2::zeros();
        }
        self.time = time;
        self.dt_previous = None;
        self.speed_max = 0.0;
        self.last_step_displacement = 0.0;
        self.stats.steps += steps;
        if self.options.effects.interparticle {
            self.rebuild_neighbors();
        }
        self.compute_forces();
        Ok(())
    }

    /// Removes the external forces.
    pub fn clear_external_forces(&mut self) {
        if self.external.take().is_some() {
            self.sum_particle_forces();
        }
    }

    /// Counts one water-front construction (called by the drying loop).
    pub fn record_front_evaluation(&mut self) {
        self.stats.front_evaluations += 1;
    }

    /// Kinetic, potential, dissipated energy and external work, J. The kinetic energy uses the
    /// velocity synchronised to the current time (half a kick from the stored half-step velocity).
    pub fn energy(&self) -> Energy {
        let p = &self.particles;
        let alpha = if self.options.effects.damping { self.options.damping } else { 0.0 };
        let half = 0.5 * self.dt_previous.unwrap_or(0.0);
        let mut kinetic = 0.0;
        for i in 0..p.len() {
            let v = damped_velocity(p.velocity[i], p.force[i], p.inverse_mass[i], alpha, half);
            kinetic += 0.5 * p.mass[i] * v.norm_squared();
        }
        let mut potential = 0.0;
        if self.options.effects.interparticle {
            for pair in &self.neighbors.pairs {
                let d = (p.position[pair.j as usize] - p.position[pair.i as usize]).norm();
                potential += self.law.potential(d - pair.radius_sum, pair.effective_radius);
            }
        }
        if self.options.effects.faces {
            for i in 0..p.len() {
                potential += face_potential(&self.law, p.position[i], p.radius[i], self.width);
            }
        }
        if self.options.effects.gravity {
            for i in 0..p.len() {
                potential += gravity_potential(self.weight[i], p.position[i].y);
            }
        }
        Energy {
            kinetic,
            potential,
            dissipated: self.dissipated,
            external_work: self.external_work,
        }
    }

    /// Largest magnitude of a pair force at the current positions, N.
    pub fn max_pair_force(&self) -> f64 {
        if !self.options.effects.interparticle {
            return 0.0;
        }
        let (law, position) = (&self.law, &self.particles.position);
        self.neighbors
            .pairs
            .iter()
            .filter_map(|p| pair_force(law, law.cutoff(), p, position))
            .map(|(f, _)| f.norm())
            .fold(0.0, f64::max)
    }

    /// Largest magnitude of the resultant non-damping force on a particle, N.
    pub fn max_unbalanced_force(&self) -> f64 {
        self.force_summary.force_max
    }

    /// Largest displacement of a particle in the last step, m.
    pub fn last_step_displacement(&self) -> f64 {
        self.last_step_displacement
    }

    /// Largest tangent stiffness over interacting pairs and faces at the current positions, N/m
    /// (zero when nothing interacts).
    pub fn max_stiffness(&self) -> f64 {
        self.force_summary.stiffness_max
    }

    /// Guard 2's largest travel per step, m: travel_limit x the transition distance, and at most a
    /// quarter of the skin so the neighbour list stays valid (0 when off).
    pub fn max_travel(&self) -> f64 {
        (self.options.travel_limit * self.law.transition()).min(0.25 * self.neighbors.skin)
    }

    /// `values` (one per stored particle) rearranged into input (id) order.
    pub fn in_input_order<T: Copy + Default>(&self, values: &[T]) -> Vec<T> {
        let mut out = vec![T::default(); values.len()];
        for (k, &id) in self.particles.id.iter().enumerate() {
            out[id as usize] = values[k];
        }
        out
    }

    /// The stored particles, in the engine's spatial order; `id[k]` is the input index of the
    /// k-th stored particle.
    pub fn particles(&self) -> &Particles {
        &self.particles
    }
    pub fn law(&self) -> &InterparticleLaw {
        &self.law
    }
    pub fn options(&self) -> &EngineOptions {
        &self.options
    }
    pub fn neighbors(&self) -> &NeighborList {
        &self.neighbors
    }
    pub fn width(&self) -> f64 {
        self.width
    }
    /// Simulated (pseudo-)time, s.
    pub fn time(&self) -> f64 {
        self.time
    }
    /// The time step the next step will take, s (Eq. 8 at the current positions).
    pub fn dt(&self) -> f64 {
        self.dt
    }
    pub fn stats(&self) -> Stats {
        self.stats
    }
    pub fn mass_min(&self) -> f64 {
        self.mass_min
    }
    /// Stiffness Eq. 8 uses when nothing interacts: |dF/da| of the law at the transition point
    /// for two particles of the smallest radius, N/m.
    pub fn reference_stiffness(&self) -> f64 {
        self.reference_stiffness
    }
}

#[cfg(test)]
mod split_tests {
    use super::*;
    use crate::solver::scenes::random_packing;

    /// The reference order: the particles [start, start + out.len()) each sum their
    /// slots in list order (beyond the cutoff a slot holds exact zeros, which change no sum).
    fn gather_pair_sums(
        list: &NeighborList,
        slots: &[(V2, f64)],
        start: usize,
        out: &mut [PairSum],
    ) {
        for (i, sum) in (start..).zip(out.iter_mut()) {
            *sum = PairSum::default();
            for &code in list.entries_of(i) {
                let (f, stiffness) = slots[(code >> 1) as usize];
                // Branch-free sign (the role is unpredictable); x * -1 is exact, so this equals
                // subtracting, and x * 1 is x.
                sum.add(f * (1.0 - 2.0 * (code & 1) as f64), stiffness);
            }
        }
    }

    fn bits(sums: &[PairSum]) -> Vec<[u64; 4]> {
        sums.iter()
            .map(|s| {
                [
                    s.force.x.to_bits(),
                    s.force.y.to_bits(),
                    s.stiffness_max.to_bits(),
                    s.stiffness_sum.to_bits(),
                ]
            })
            .collect()
    }

    #[test]
    fn balanced_parts_cut_the_work_evenly() {
        // Particle i lists i - 1 pairs (i >= 1): work(i) = pair_starts[i] + i.
        let starts: Vec<u32> = (0..=100u32).map(|i| i * i.saturating_sub(1) / 2).collect();
        let parts = balanced_parts(&starts, 4);
        assert_eq!((parts.len(), parts[0], parts[4]), (5, 0, 100));
        let work = |i: usize| starts[i] as usize + i;
        for w in parts.windows(2) {
            let share = (work(w[1]) - work(w[0])) as f64;
            assert!((share / (work(100) as f64 / 4.0) - 1.0).abs() < 0.1, "{parts:?}");
        }
    }

    #[test]
    fn scatter_and_gather_give_the_same_pair_sums_for_any_split() {
        let m = Material::fly_ash();
        let p = random_packing(0.6e-3, 0.2e-3, 0.0, 4e-6, 32e-6, 0.5, 0.5e-6, 3).unwrap();
        let mut e =
            Engine::new(&p.positions, &p.radii, p.width, &m, EngineOptions::default()).unwrap();
        e.step_n(50).unwrap();
        let (law, list, position) = (&e.law, &e.neighbors, &e.particles.position);
        let n = position.len();
        // One slot per pair, gathered per particle.
        let slots: Vec<(V2, f64)> = list
            .pairs
            .iter()
            .map(|p| pair_force(law, law.cutoff(), p, position).unwrap_or((V2::zeros(), 0.0)))
            .collect();
        let mut gathered = vec![PairSum::default(); n];
        gather_pair_sums(list, &slots, 0, &mut gathered);
        let reference = bits(&gathered);
        assert!(reference.iter().filter(|s| s[3] != 0).count() > n / 2, "most particles interact");
        for starts in [
            vec![0, n],
            balanced_parts(&list.pair_starts, 2),
            balanced_parts(&list.pair_starts, 5),
            vec![0, 1, 2, 77, n / 3, n - 1, n],
        ] {
            let mut sums = vec![PairSum::default(); n];
            for (start, part) in split_at_starts(&starts, &mut sums) {
                pair_sums_of_part(law, list, position, start, part);
            }
            assert_eq!(bits(&sums), reference, "parts {starts:?}");
        }
    }
}
