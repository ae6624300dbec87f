//! The records when they are due: curve rows (with the local breach, the crack opening and
//! the skeleton stress), snapshots and movie frames.

use super::*;
use crate::cracks::{profile_edges, surface_level, LayerStress, Skeleton};

impl DryingRun {
    pub(super) fn push_frame(&mut self) {
        self.last_frame_step = Some(self.steps());
        self.frames.push(Frame {
            pressure: self.pressure,
            water_loss: self.evaporated,
            step: self.steps(),
            positions: self.current_positions(),
            front: self.front.clone(),
        });
    }

    pub(super) fn record_if_due(&mut self, initial: bool) {
        let water_due = self.target_deficit().is_some() && self.evaporated >= self.next_curve_water;
        if initial || self.pressure >= self.next_curve_pressure || water_due {
            self.push_row();
            let every = self.options.curve_every;
            self.next_curve_pressure = ((self.pressure / every).floor() + 1.0) * every;
            self.next_curve_water =
                ((self.evaporated / CURVE_EVERY_WATER).floor() + 1.0) * CURVE_EVERY_WATER;
        }
        while let Some(&requested) = self.record_queue.last() {
            if self.pressure < requested {
                break;
            }
            self.record_queue.pop();
            self.push_snapshot(requested);
        }
        if let Some(every) = self.movie_every {
            if self.pressure >= self.next_frame_pressure {
                self.push_frame();
                self.next_frame_pressure = ((self.pressure / every).floor() + 1.0) * every;
            }
        }
    }

    pub(super) fn push_row(&mut self) {
        self.last_row_step = Some(self.steps());
        let deficit = self.front.as_ref().map_or(0.0, |f| f.water_loss(self.density_water));
        let (max_speed, above_rim) = self.watch_particles();
        let notch = self.front.as_ref().map(|f| f.notch(self.notch_column));
        let notch_depth = notch.map_or(0.0, |n| n.depth);
        if let Some(n) = notch.filter(|n| self.breach.is_none() && n.depth >= self.breach_depth) {
            self.breach = Some(Breach {
                pressure: self.pressure,
                step: self.steps(),
                depth: n.depth,
                position: n.position,
            });
        }
        let positions = self.current_positions();
        let opening = self.opening.measure(&positions);
        self.note_sites(&opening);
        let stress_ratio = self.skeleton_stress(&positions).last().map_or(f64::NAN, |l| l.ratio());
        let widest_throat = self.front.as_ref().and_then(|f| f.widest_throat()).unwrap_or(f64::NAN);
        self.rows.push(CurveRow {
            pressure: self.pressure,
            water_loss: self.evaporated,
            water_loss_without_film: self.evaporated - self.density_water * self.options.film,
            pseudo_time: self.pseudo_time(),
            steps: self.steps(),
            max_unbalanced_force: self.engine.max_unbalanced_force(),
            front_evaluations: self.engine.stats().front_evaluations,
            water_deficit: deficit,
            max_speed,
            above_rim,
            real_time: self.real_time(),
            notch_depth,
            crack_opening: opening.largest(),
            gaps: opening.gaps.len() as u64,
            deep_gaps: opening.deep_gaps() as u64,
            stress_ratio,
            widest_throat,
            face_opening_left: opening.left_face,
            face_opening_right: opening.right_face,
        });
    }

    /// The skeleton stress at `positions` (input order, m) by layer, bottom first: layers one
    /// d_max thick below the top band (`BAND_DEPTH` d_max under the current mean surface).
    pub fn skeleton_stress(&self, positions: &[V2]) -> Vec<LayerStress> {
        let effects = self.engine.options().effects;
        let width = self.engine.width();
        let skeleton = Skeleton {
            positions,
            radii: &self.radii,
            width,
            law: self.engine.law(),
            interparticle: effects.interparticle,
            faces: effects.faces,
        };
        let surface = surface_level(positions, &self.radii, width, self.d_max);
        let highest =
            positions.iter().zip(&self.radii).map(|(p, r)| p.y + r).fold(f64::MIN, f64::max);
        let band = crate::cracks::opening::BAND_DEPTH * self.d_max;
        skeleton.layers(&profile_edges(surface, highest, band, self.d_max))
    }

    pub(super) fn push_snapshot(&mut self, requested: f64) {
        let forces = match &self.front {
            Some(f) => f.forces.clone(),
            None => vec![V2::zeros(); self.radii.len()],
        };
        let positions = self.current_positions();
        let opening = self.opening.measure(&positions);
        let stress = self.skeleton_stress(&positions);
        self.snapshots.push(Snapshot {
            requested,
            pressure: self.pressure,
            positions,
            forces,
            front: self.front.clone(),
            opening,
            stress,
            entry_sites: self.entry_sites(),
            gap_sites: self.gap_sites.clone(),
            deep_gap_sites: self.deep_gap_sites.clone(),
        });
    }
}
