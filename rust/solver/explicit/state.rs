//! The engine between steps: its pool, the external forces, placing particles, energies and
//! the diagnostics and accessors callers read.

use super::*;

impl Engine {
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
        self.height_max = None;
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
        self.height_max = None;
        self.last_step_displacement = 0.0;
        self.stats.steps += steps;
        if let Some(f) = &mut self.friction {
            f.reset();
        }
        if self.options.effects.interparticle {
            self.rebuild_neighbors();
        }
        self.compute_forces();
        Ok(())
    }

    /// Angular velocities at the last half step (rad/s, counter-clockwise, storage order), when
    /// the material has friction.
    pub fn spins(&self) -> Option<&[f64]> {
        self.friction.as_ref().map(|f| f.spin.as_slice())
    }

    /// Sets the angular velocities (rad/s, input order): a disk launched spinning. An error
    /// without friction, where disks do not turn.
    pub fn set_spins(&mut self, spins: &[f64]) -> Result<()> {
        let n = self.particles.len();
        let Some(f) = &mut self.friction else {
            return Err(Error::invalid(
                "spins",
                "the material has no friction, so disks do not turn",
            ));
        };
        if spins.len() != n || spins.iter().any(|w| !w.is_finite()) {
            return Err(Error::invalid("spins", format!("must hold {n} finite values (rad/s)")));
        }
        for (k, &id) in self.particles.id.iter().enumerate() {
            f.spin[k] = spins[id as usize];
        }
        Ok(())
    }

    /// Sets the velocities (m/s, input order) of particles at their current positions.
    pub fn set_velocities(&mut self, velocities: &[V2]) -> Result<()> {
        let n = self.particles.len();
        if velocities.len() != n || velocities.iter().any(|v| !v.x.is_finite() || !v.y.is_finite())
        {
            return Err(Error::invalid(
                "velocities",
                format!("must hold {n} finite vectors (m/s)"),
            ));
        }
        for (k, &id) in self.particles.id.iter().enumerate() {
            self.particles.velocity[k] = velocities[id as usize];
        }
        self.height_max = None;
        Ok(())
    }

    /// FIRE's power from spin, sum of torque x spin, W (0 without friction).
    pub(crate) fn spin_power(&self) -> f64 {
        self.friction.as_ref().map_or(0.0, |f| f.power())
    }

    /// Stops every disk's spin (FIRE's restart).
    pub(crate) fn stop_spin(&mut self) {
        if let Some(f) = &mut self.friction {
            f.stop();
        }
    }

    /// Sets Eq. 9's damping factor alpha (1/s, >= 0) for the steps from now on.
    pub fn set_damping(&mut self, alpha: f64) -> Result<()> {
        crate::error::require_non_negative("damping", alpha, "1/s")?;
        self.options.damping = alpha;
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
        if let Some(f) = &self.friction {
            let (spin, stored) = f.energy(
                &self.law,
                &self.neighbors.pairs,
                (&p.position, &p.radius),
                self.width,
                (alpha, half),
            );
            kinetic += spin;
            potential += stored;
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

    /// Largest magnitude of the face force on a particle, N (0 without the faces effect).
    pub fn max_face_force(&self) -> f64 {
        if !self.options.effects.faces {
            return 0.0;
        }
        let p = &self.particles;
        (0..p.len())
            .map(|i| face_action(&self.law, p.position[i], p.radius[i], self.width).force.norm())
            .fold(0.0, f64::max)
    }

    /// Largest magnitude of the resultant non-damping force on a particle, N.
    pub fn max_unbalanced_force(&self) -> f64 {
        self.force_summary.force_max
    }

    /// The surface gap (m) below which every pair of particles is in the neighbour list, now:
    /// cutoff + skin less the two largest drifts since the build; `None` while unknown (no
    /// interparticle law, or a state restored from a restart file before its first step).
    pub fn listed_gap(&self) -> Option<f64> {
        self.listed_gap
    }

    /// The neighbour pairs as particle ids (input order, the smaller first). The water front
    /// takes its touching pairs from them where its grown disks reach less far than
    /// [`Self::listed_gap`].
    pub fn listed_pairs_by_id(&self) -> Vec<(u32, u32)> {
        let id = &self.particles.id;
        let pair = |p: &crate::neighbors::Pair| {
            let (a, b) = (id[p.i as usize] as u32, id[p.j as usize] as u32);
            (a.min(b), a.max(b))
        };
        self.neighbors.pairs.iter().map(pair).collect()
    }

    /// The neighbour list's build count: [`Self::listed_pairs`] changes only when it does.
    pub fn neighbor_builds(&self) -> u64 {
        self.stats.neighbor_rebuilds
    }

    /// (largest speed m/s, largest centre height m) of the particles as the last step left them,
    /// found in the step's own pass; `None` before a step or once the particles were placed,
    /// restored or given velocities outside one.
    pub fn last_step_extremes(&self) -> Option<(f64, f64)> {
        self.height_max.map(|h| (self.speed_max, h))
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
