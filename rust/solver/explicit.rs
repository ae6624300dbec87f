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

use crate::error::{Error, Result};
use crate::forces::damping::{damped_velocity, dissipated_energy};
use crate::forces::faces::{face_action, face_potential};
use crate::forces::gravity::{buoyant_weight, gravity_potential};
use crate::forces::InterparticleLaw;
use crate::material::Material;
use crate::neighbors::NeighborList;
use crate::particles::Particles;

type V2 = Vector2<f64>;

mod friction;
mod kernel;
mod options;
mod restart;
mod state;
mod step;
mod time_step;

use friction::{frictional_sums_of_part, Friction};
use kernel::*;
pub use options::*;
pub use time_step::{load_stiffness, time_step_eq8, time_step_per_particle};

/// Particles per chunk of the per-particle passes; fixed so results do not depend on threads.
const PARTICLE_CHUNK: usize = 128;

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

/// Rejects engine options outside their ranges, naming the option.
fn check_options(options: &EngineOptions) -> Result<()> {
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
    Ok(())
}

/// The engine's own pool: `threads` workers, or without a count one of rayon's default size
/// (so steps can run inside it, see `in_pool`); one thread needs no pool.
fn engine_pool(threads: Option<usize>) -> Result<Option<Arc<rayon::ThreadPool>>> {
    let build = |n: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map(Arc::new)
            .map_err(|e| Error::invalid("threads", format!("cannot start {n} threads: {e}")))
    };
    match threads {
        Some(0) => {
            Err(Error::invalid("threads", "must be at least 1 (or None for rayon's default)"))
        }
        Some(n) => build(n).map(Some),
        None => match rayon::current_num_threads() {
            n if n > 1 => build(n).map(Some),
            _ => Ok(None),
        },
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
    /// Largest centre height after the last step, m; `None` once the particles were moved or
    /// their velocities set outside a step (then `speed_max` may be stale too).
    height_max: Option<f64>,
    /// Every pair of particles whose surface gap is below this (m) is in the neighbour list:
    /// cutoff + skin less the two largest drifts since the build; `None` where unknown.
    listed_gap: Option<f64>,
    force_summary: ForceSummary,
    /// Spin and tangential history, only when the material has friction.
    friction: Option<Friction>,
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
        check_options(&options)?;
        let pool = engine_pool(options.threads)?;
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
        let friction = Friction::for_material(material, &particles);
        let mut engine = Engine {
            friction,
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
            height_max: None,
            listed_gap: None,
            force_summary: ForceSummary::EMPTY,
        };
        if engine.options.effects.interparticle {
            engine.rebuild_neighbors();
        }
        engine.compute_forces();
        Ok(engine)
    }
}

#[cfg(test)]
mod friction_tests;
#[cfg(test)]
mod split_tests;
