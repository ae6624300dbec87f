//! What the run watches as it goes: the water accounting (refills), particles that leave the
//! mold, the air entries and the crack initiation.

use super::*;

impl DryingRun {
    /// Evaporated water never decreases; a deficit that falls below it is a refill.
    pub(super) fn account_water(&mut self, front: &Front, positions: &[V2], pressure: f64) {
        let deficit = front.water_loss(self.density_water);
        if deficit >= self.evaporated {
            self.evaporated = deficit;
            self.refilling = false;
        } else if !self.refilling && deficit < (1.0 - REFILL_TOLERANCE) * self.evaporated {
            self.refilling = true;
            let moved = positions
                .iter()
                .zip(&self.front_positions)
                .enumerate()
                .max_by(|a, b| {
                    (a.1 .0 - a.1 .1).norm_squared().total_cmp(&(b.1 .0 - b.1 .1).norm_squared())
                })
                .map_or(V2::zeros(), |(_, (p, _))| *p);
            self.refills.push(Refill {
                pressure,
                step: self.steps(),
                evaporated: self.evaporated,
                deficit,
                position: moved,
            });
        }
    }

    /// Records the particles whose centre rose above the rim since the last call, and the
    /// largest speed; returns (largest speed now, particles above the rim).
    pub(super) fn watch_particles(&mut self) -> (f64, u64) {
        let p = self.engine.particles();
        let height = self.options.height;
        // The step's own pass found both extremes; a scan only after a move outside a step.
        let (speed, height_max) = self.engine.last_step_extremes().unwrap_or_else(|| {
            let speed2 = p.velocity.iter().fold(0.0_f64, |m, v| m.max(v.norm_squared()));
            let top = p.position.iter().fold(f64::NEG_INFINITY, |m, x| m.max(x.y));
            (speed2.sqrt(), top)
        });
        let mut above = 0;
        let mut newly = Vec::new();
        if height_max > height {
            for k in 0..p.len() {
                if p.position[k].y > height {
                    above += 1;
                    let id = p.id[k] as usize;
                    if !self.departed[id] {
                        newly.push((id, p.position[k]));
                    }
                }
            }
        }
        newly.sort_by_key(|&(id, _)| id);
        for (id, position) in newly {
            self.departed[id] = true;
            self.departures.push(Departure {
                particle: id,
                pressure: self.pressure,
                step: self.steps(),
                position,
            });
        }
        self.max_speed = self.max_speed.max(speed);
        (speed, above)
    }

    pub(super) fn note_entry(&mut self, event: EntryEvent, step_pressure: f64) {
        let initial_gap = match event.throat {
            [Solid::Particle(i), Solid::Particle(j)] => Some(
                (self.initial_positions[i] - self.initial_positions[j]).norm()
                    - self.radii[i]
                    - self.radii[j],
            ),
            _ => None,
        };
        let index = self.entries.len();
        self.entries.push(Entry { event, step_pressure, step: self.steps(), initial_gap });
        if let Some(gap) = initial_gap {
            if self.air_entry.is_none() {
                self.air_entry = Some(index);
            }
            if self.crack.is_none() && gap < self.cutoff {
                self.crack = Some(index);
            }
        }
    }
}
