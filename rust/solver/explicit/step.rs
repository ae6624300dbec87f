//! One step of the engine: the update of velocities and positions (central differences with
//! Eq. 9 damping), the neighbour-list check, the forces and the next time step.

use super::*;

impl Engine {
    pub(super) fn rebuild_neighbors(&mut self) {
        let parallel = self.parallel;
        let pool = self.pool.clone();
        let old_pairs: Vec<(u32, u32)> = match &self.friction {
            Some(_) => self.neighbors.pairs.iter().map(|p| (p.i, p.j)).collect(),
            None => Vec::new(),
        };
        let Engine { neighbors, particles, .. } = self;
        let mut build = || neighbors.build(&particles.position, &particles.radius, parallel);
        match (pool, parallel) {
            (Some(p), true) => p.install(build),
            _ => build(),
        }
        self.listed_gap = Some(self.neighbors.cutoff + self.neighbors.skin);
        if let (Some(pool), true) = (&self.pool, self.parallel) {
            self.part_starts =
                balanced_parts(&self.neighbors.pair_starts, pool.current_num_threads());
        }
        if let Some(f) = &mut self.friction {
            f.follow_rebuild(&old_pairs, &self.neighbors.pairs);
        }
        self.stats.neighbor_rebuilds += 1;
    }

    /// Forces at the current positions, and the time step that goes with them.
    /// (The tangential history, with friction, is held: see `friction`.)
    pub(super) fn compute_forces(&mut self) {
        self.particle_pass(true, 0.0);
    }

    /// Forces after a step of `dt` (s): with friction, the contacts' slip over the step moves
    /// their tangential springs.
    fn compute_forces_after_step(&mut self, dt: f64) {
        self.particle_pass(true, dt);
    }

    /// The totals again after a change of the external forces (the positions have not moved, so
    /// the pair sums stand), and the time step.
    pub(super) fn sum_particle_forces(&mut self) {
        self.particle_pass(false, 0.0);
    }

    /// The particle pass: each particle adds its pair sum (recomputed if `pairs_moved`), faces,
    /// gravity and external force; then the time step. With friction, the pair pass is the
    /// frictional one, with the slip rates acting over `slip_interval` (s).
    pub(super) fn particle_pass(&mut self, pairs_moved: bool, slip_interval: f64) {
        let effects = self.options.effects;
        // With friction the pair sums also hold the faces' tangential forces.
        let with_friction = self.friction.is_some() && (effects.interparticle || effects.faces);
        let frictional = pairs_moved && with_friction;
        let pairs_on = (effects.interparticle && !self.neighbors.pairs.is_empty()) || with_friction;
        let recompute_pairs = pairs_moved && pairs_on;
        let external_on = self.external.is_some();
        let parallel = self.parallel;
        let pool = self.pool.clone();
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
            friction,
            ..
        } = self;
        let mut work = || {
            let (law, list) = (&*law, &*neighbors);
            let Particles { position, velocity, radius, mass, force, .. } = particles;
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
            if let (true, Some(friction)) = (frictional, friction.as_mut()) {
                let (finputs, fparts) = friction.pass_parts(
                    law,
                    list,
                    (position, velocity, radius),
                    *width,
                    (effects.interparticle, effects.faces),
                    slip_interval,
                    part_starts,
                );
                let run = |(((start, forces), (_, sums)), fpart): (PartOf<'_>, _)| {
                    frictional_sums_of_part(&finputs, start, sums, fpart);
                    kernel(&inputs, start, sums, forces)
                };
                let parts = split_at_starts(part_starts, force)
                    .into_iter()
                    .zip(split_at_starts(part_starts, pair_sums))
                    .zip(fparts);
                reduce_parts(parallel, parts, run)
            } else if recompute_pairs {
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
                reduce_parts(parallel, parts, run)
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
        if let (true, Some(f)) = (frictional, &mut self.friction) {
            self.dissipated += f.commit();
        }
        self.count_pass(&summary, recompute_pairs, external_on);
        self.force_summary = summary;
        self.dt = self.time_step_for(&summary);
    }

    /// The work counters of one force pass.
    fn count_pass(&mut self, summary: &ForceSummary, pairs: bool, external: bool) {
        let n = self.particles.len() as u64;
        if pairs {
            self.stats.pair_evaluations += self.neighbors.pairs.len() as u64;
        }
        self.stats.force_computations += 1;
        self.stats.face_evaluations += summary.face_evaluations;
        if self.options.effects.gravity {
            self.stats.gravity_evaluations += n;
        }
        if external {
            self.stats.external_force_applications += n;
        }
    }

    pub(super) fn time_step_for(&self, s: &ForceSummary) -> f64 {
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
                    let update = UpdateInputs {
                        p,
                        reference: &n.reference,
                        external,
                        dt,
                        h,
                        alpha,
                        step_limit,
                        track_drift,
                    };
                    update_chunk(&update, start, out, out_v)
                },
            )
        };
        let summaries = match (pool, parallel) {
            (Some(pl), true) => pl.install(work),
            _ => work(),
        };
        // Chunk by chunk in chunk order: the same sums for any thread count.
        let total = summaries.iter().fold(UpdateSummary::EMPTY, UpdateSummary::merge);
        if let Some((i, moved)) = total.failure {
            return Err(self.displacement_error(i, moved, dt, step_limit));
        }
        std::mem::swap(&mut self.particles.position, &mut self.position_next);
        std::mem::swap(&mut self.particles.velocity, &mut self.velocity_next);
        if let Some(f) = &mut self.friction {
            self.dissipated += f.spin_step(alpha, h);
        }
        self.time += dt;
        self.dt_previous = Some(dt);
        self.stats.steps += 1;
        self.dissipated += total.dissipated;
        self.external_work += total.external_work;
        self.last_step_displacement = total.step_max_squared.sqrt();
        self.speed_max = total.speed_max_squared.sqrt();
        self.height_max = Some(total.height_max);
        let [a, b] = total.drift_top_squared;
        if self.options.effects.interparticle {
            let (first, second) = (a.sqrt(), b.sqrt());
            // A pair's gap has shrunk by at most the two largest drifts since the build; where
            // those two exceed the skin, by at most the two largest of one neighbourhood.
            let step = self.last_step_displacement;
            let Engine { neighbors, particles, .. } = self;
            let drift = neighbors.drift_bound(
                &particles.position,
                &particles.radius,
                (first, second),
                step,
            );
            self.listed_gap = Some(self.neighbors.cutoff + self.neighbors.skin - drift);
            if drift > self.neighbors.skin {
                self.rebuild_neighbors();
            }
        }
        self.compute_forces_after_step(dt);
        Ok(())
    }

    /// The error of a step that would move particle `i` (storage index) by `moved` (m).
    fn displacement_error(&self, i: usize, moved: f64, dt: f64, step_limit: f64) -> Error {
        let limit = (MAX_STEP_FRACTION_OF_RADIUS * self.particles.radius[i]).min(step_limit);
        Error::simulation(
            "displacement",
            Some(self.particles.id[i] as usize),
            Some(self.stats.steps + 1),
            format!(
                "the particle would move {moved:e} m in one step (dt = {dt:e} s), more than the allowed \
                 {limit:e} m (a quarter of its radius or half the neighbour skin): the forces are too \
                 large for the time step; reduce beta or check the inputs. The state of step {} is kept",
                self.stats.steps
            ),
        )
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
}

/// What the update pass of one step reads.
struct UpdateInputs<'a> {
    p: &'a Particles,
    reference: &'a [V2],
    external: &'a [V2],
    dt: f64,
    h: f64,
    alpha: f64,
    step_limit: f64,
    track_drift: bool,
}

/// The update of the particles [start, start + out.len()): central differences with Eq. 9
/// damping, and the chunk's summary. The AVX2 build when the CPU has it (no FMA: the same bits).
fn update_chunk(
    u: &UpdateInputs<'_>,
    start: usize,
    out: &mut [V2],
    out_v: &mut [V2],
) -> UpdateSummary {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2 (checked just above).
        return unsafe { update_chunk_avx2(u, start, out, out_v) };
    }
    update_chunk_body(u, start, out, out_v)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn update_chunk_avx2(
    u: &UpdateInputs<'_>,
    start: usize,
    out: &mut [V2],
    out_v: &mut [V2],
) -> UpdateSummary {
    update_chunk_body(u, start, out, out_v)
}

#[inline(always)]
fn update_chunk_body(
    u: &UpdateInputs<'_>,
    start: usize,
    out: &mut [V2],
    out_v: &mut [V2],
) -> UpdateSummary {
    let mut s = UpdateSummary::EMPTY;
    for (offset, (x_new, v_new)) in out.iter_mut().zip(out_v.iter_mut()).enumerate() {
        let i = start + offset;
        let v_old = u.p.velocity[i];
        let v = damped_velocity(v_old, u.p.force[i], u.p.inverse_mass[i], u.alpha, u.h);
        let dx = v * u.dt;
        *x_new = u.p.position[i] + dx;
        *v_new = v;
        let step_squared = dx.norm_squared();
        let limit = (MAX_STEP_FRACTION_OF_RADIUS * u.p.radius[i]).min(u.step_limit);
        // Written negated so that a NaN displacement fails too.
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        let too_far = !(step_squared <= limit * limit);
        if s.failure.is_none() && too_far {
            s.failure = Some((i, step_squared.sqrt()));
        }
        s.step_max_squared = larger(s.step_max_squared, step_squared);
        s.speed_max_squared = larger(s.speed_max_squared, v.norm_squared());
        s.height_max = larger(s.height_max, x_new.y);
        if u.track_drift {
            s.drift_top_squared =
                keep_top_two(s.drift_top_squared, (*x_new - u.reference[i]).norm_squared());
        }
        if u.alpha > 0.0 {
            s.dissipated += dissipated_energy(u.alpha, u.p.mass[i], v_old, v, u.h);
        }
        if !u.external.is_empty() {
            s.external_work += u.external[i].dot(&dx);
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::scenes::random_packing;

    #[test]
    fn the_update_gives_the_same_bits_on_every_build() {
        let m = Material::fly_ash();
        let p = random_packing(0.4e-3, 0.2e-3, 0.0, 4e-6, 32e-6, 0.5, 0.2e-6, 2).unwrap();
        let mut e =
            Engine::new(&p.positions, &p.radii, p.width, &m, EngineOptions::default()).unwrap();
        e.step_n(20).unwrap();
        let external: Vec<V2> = (0..p.radii.len()).map(|k| V2::new(1e-9 * k as f64, 0.0)).collect();
        let u = UpdateInputs {
            p: &e.particles,
            reference: &e.neighbors.reference,
            external: &external,
            dt: e.dt(),
            h: e.dt(),
            alpha: 1e5,
            step_limit: 1e-6,
            track_drift: true,
        };
        let n = p.radii.len();
        let (mut x1, mut v1, mut x2, mut v2) = (
            vec![V2::zeros(); n],
            vec![V2::zeros(); n],
            vec![V2::zeros(); n],
            vec![V2::zeros(); n],
        );
        let a = update_chunk(&u, 0, &mut x1, &mut v1);
        let b = update_chunk_body(&u, 0, &mut x2, &mut v2);
        let bits =
            |x: &[V2]| x.iter().flat_map(|v| [v.x.to_bits(), v.y.to_bits()]).collect::<Vec<_>>();
        assert_eq!(bits(&x1), bits(&x2));
        assert_eq!(bits(&v1), bits(&v2));
        assert_eq!(a.dissipated.to_bits(), b.dissipated.to_bits());
        assert_eq!(a.external_work.to_bits(), b.external_work.to_bits());
        assert_eq!(a.drift_top_squared, b.drift_top_squared);
        assert!(a.dissipated > 0.0 && a.external_work != 0.0);
    }
}
