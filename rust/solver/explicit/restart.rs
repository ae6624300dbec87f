//! The engine's dynamic state in a restart file (`crate::restart`). The derived state (pair
//! list, pair sums, forces, time step) is rebuilt from it and checked bit for bit against the
//! forces and time step that were saved.

use super::{Engine, Stats, V2};
use crate::error::{Error, Result};
use crate::restart::{Reader, Writer};

const TAG: u64 = 0x454e_4749_4e45; // "ENGINE"

fn mismatch(what: &str) -> Error {
    Error::invalid(
        "restart",
        format!("the saved state does not fit this run ({what} differ): not a restart file of this scene and settings"),
    )
}

impl Engine {
    /// Appends the dynamic state (storage order) to a restart payload.
    pub fn write_state(&self, w: &mut Writer) {
        w.u64(TAG);
        let p = &self.particles;
        w.len(p.len());
        p.id.iter().for_each(|&id| w.u64(id));
        w.v2s(&p.position);
        w.v2s(&p.velocity);
        w.v2s(&p.force);
        w.f64(self.time);
        w.f64(self.dt);
        w.opt_f64(self.dt_previous);
        let s = &self.stats;
        for v in [
            s.steps,
            s.force_computations,
            s.pair_evaluations,
            s.face_evaluations,
            s.gravity_evaluations,
            s.external_force_applications,
            s.neighbor_rebuilds,
            s.front_evaluations,
        ] {
            w.u64(v);
        }
        w.f64(self.dissipated);
        w.f64(self.external_work);
        w.f64(self.last_step_displacement);
        w.f64(self.speed_max);
        w.bool(self.external.is_some());
        w.v2s(self.external.as_deref().unwrap_or(&[]));
        w.v2s(&self.neighbors.reference);
        if let Some(f) = &self.friction {
            f.write_state(w);
        }
    }

    /// Puts this engine (built from the same inputs and options) into the state that
    /// [`Engine::write_state`] saved.
    pub fn read_state(&mut self, r: &mut Reader<'_>) -> Result<()> {
        r.expect(TAG, "engine")?;
        let n = r.len(8)?;
        let ids: Vec<u64> = (0..n).map(|_| r.u64()).collect::<Result<_>>()?;
        if ids != self.particles.id {
            return Err(mismatch("particle counts or orders"));
        }
        let position = r.v2s()?;
        let velocity = r.v2s()?;
        let force = r.v2s()?;
        if position.len() != n || velocity.len() != n || force.len() != n {
            return Err(mismatch("particle counts"));
        }
        let time = r.f64()?;
        let dt = r.f64()?;
        let dt_previous = r.opt_f64()?;
        let mut c = [0u64; 8];
        for v in &mut c {
            *v = r.u64()?;
        }
        let stats = Stats {
            steps: c[0],
            force_computations: c[1],
            pair_evaluations: c[2],
            face_evaluations: c[3],
            gravity_evaluations: c[4],
            external_force_applications: c[5],
            neighbor_rebuilds: c[6],
            front_evaluations: c[7],
        };
        let dissipated = r.f64()?;
        let external_work = r.f64()?;
        let last_step_displacement = r.f64()?;
        let speed_max = r.f64()?;
        let has_external = r.bool()?;
        let external = r.v2s()?;
        let reference = r.v2s()?;
        if (has_external && external.len() != n) || !(reference.is_empty() || reference.len() == n)
        {
            return Err(mismatch("particle counts"));
        }
        self.external = has_external.then_some(external);
        self.time = time;
        self.dt_previous = dt_previous;
        self.dissipated = dissipated;
        self.external_work = external_work;
        self.last_step_displacement = last_step_displacement;
        self.speed_max = speed_max;
        self.height_max = None;
        // The pair list as it was built, at the positions of its build.
        if self.options.effects.interparticle && !reference.is_empty() {
            self.particles.position = reference;
            self.rebuild_neighbors();
        }
        let pairs = self.neighbors.pairs.len();
        if let Some(f) = &mut self.friction {
            f.read_state(r, pairs)?;
        }
        self.particles.position = position;
        self.particles.velocity = velocity;
        // The drift since the list's build is not in the file.
        self.listed_gap = None;
        self.compute_forces();
        self.stats = stats;
        let same = |a: &[V2], b: &[V2]| {
            a.iter()
                .zip(b)
                .all(|(x, y)| x.x.to_bits() == y.x.to_bits() && x.y.to_bits() == y.y.to_bits())
        };
        if !same(&self.particles.force, &force) || self.dt.to_bits() != dt.to_bits() {
            return Err(mismatch("the forces or the time step rebuilt from it"));
        }
        Ok(())
    }
}
