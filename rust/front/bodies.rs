//! The front's last stage, water bodies and the capillary loads on their particles (model.md
//! section 5, docs/model.md "balanced capillary load"); the per-arc physics is
//! `forces::capillary`.
//!
//! A water body is water connected through the pore space. The front finds two kinds: the body
//! in contact with the mold (every particle that is not on an island), whose residual load the
//! mold takes, and one body per island (a cluster surrounded by air), whose loads must sum to
//! zero. Under `CapillaryModel::Balanced` every arc's 2D line load is scaled by its body's
//! depth (the one that keeps the caps' total magnitude), so each island stays balanced to
//! round-off; the cap models apply the per-arc spherical caps as they are.

use nalgebra::Vector2;

use super::DryArc;
use crate::forces::capillary::{
    arc_depth, dry_arc_force, dry_arc_line_load, BodyDepth, CapillaryModel,
};

type V2 = Vector2<f64>;

/// A water body and the capillary load on it.
#[derive(Debug, Clone, PartialEq)]
pub struct WaterBody {
    /// Its particles, ascending (for the mold body: every particle not on an island).
    pub particles: Vec<usize>,
    /// In contact with the mold (only the first body).
    pub touches_mold: bool,
    /// Water it holds, m^2 per m depth.
    pub water_area: f64,
    /// The depth (m) that scales its arcs' line loads under `Balanced`; `None` for the cap
    /// models.
    pub depth: Option<f64>,
    /// Sum of the capillary forces on its particles, N (zero to round-off for an island under
    /// `Balanced`; for the mold body minus the load the mold takes).
    pub net_force: V2,
    /// Their moment about the body's centroid (area-weighted particle centres), N m.
    pub net_torque: f64,
    /// Sum of the force magnitudes on its particles, N (the scale of `net_force`).
    pub load: f64,
}

impl WaterBody {
    /// |net force| / sum |force| (0 for an unloaded body).
    pub fn imbalance(&self) -> f64 {
        if self.load > 0.0 {
            self.net_force.norm() / self.load
        } else {
            0.0
        }
    }
}

/// What the loads are computed from.
pub(crate) struct BodyInput<'a> {
    pub model: CapillaryModel,
    /// Pa.
    pub pressure: f64,
    /// N/m.
    pub gamma: f64,
    pub positions: &'a [V2],
    pub radii: &'a [f64],
    pub dry_arcs: &'a [DryArc],
    /// Island particle lists (ascending each), in the front's order.
    pub islands: &'a [Vec<usize>],
    /// Water held by each island, m^2 per m.
    pub island_water: &'a [f64],
    /// Water in the whole mold, m^2 per m.
    pub water_area: f64,
}

/// The capillary force on every particle (N) and the water bodies (the mold body first).
pub(crate) fn capillary_loads(input: BodyInput) -> (Vec<V2>, Vec<WaterBody>) {
    let n = input.positions.len();
    let n_bodies = 1 + input.islands.len();
    let mut body_of = vec![0usize; n];
    for (k, list) in input.islands.iter().enumerate() {
        for &i in list {
            body_of[i] = k + 1;
        }
    }
    let mut forces = vec![V2::zeros(); n];
    let depths: Option<Vec<f64>> = match input.model {
        CapillaryModel::Full | CapillaryModel::PressureOnly => {
            for a in input.dry_arcs {
                let r = input.radii[a.particle];
                forces[a.particle] += dry_arc_force(
                    input.model,
                    input.pressure,
                    input.gamma,
                    r,
                    a.start_angle,
                    a.end_angle,
                );
            }
            None
        }
        CapillaryModel::Balanced => {
            let loads: Vec<V2> = input
                .dry_arcs
                .iter()
                .map(|a| {
                    dry_arc_line_load(
                        input.pressure,
                        input.gamma,
                        input.radii[a.particle],
                        a.start_angle,
                        a.end_angle,
                    )
                })
                .collect();
            let mut depth = vec![BodyDepth::default(); n_bodies];
            for (a, f) in input.dry_arcs.iter().zip(&loads) {
                depth[body_of[a.particle]]
                    .add(*f, arc_depth(input.radii[a.particle], a.start_angle, a.end_angle));
            }
            let depth: Vec<f64> = depth.iter().map(BodyDepth::depth).collect();
            for (a, f) in input.dry_arcs.iter().zip(&loads) {
                forces[a.particle] += depth[body_of[a.particle]] * f;
            }
            Some(depth)
        }
    };

    let mut members: Vec<Vec<usize>> = vec![Vec::new(); n_bodies];
    for (i, &b) in body_of.iter().enumerate() {
        members[b].push(i);
    }
    let island_water: f64 = input.island_water.iter().sum();
    let bodies = members
        .into_iter()
        .enumerate()
        .map(|(b, particles)| {
            let (net_force, net_torque, load) =
                resultant(&particles, input.positions, input.radii, &forces);
            WaterBody {
                touches_mold: b == 0,
                water_area: if b == 0 {
                    (input.water_area - island_water).max(0.0)
                } else {
                    input.island_water[b - 1]
                },
                depth: depths.as_ref().map(|d| d[b]),
                net_force,
                net_torque,
                load,
                particles,
            }
        })
        .collect();
    (forces, bodies)
}

/// Net force (N), its moment about the area-weighted centroid (N m) and the sum of the force
/// magnitudes (N) over `particles`.
fn resultant(
    particles: &[usize],
    positions: &[V2],
    radii: &[f64],
    forces: &[V2],
) -> (V2, f64, f64) {
    let (mut weight, mut centroid) = (0.0, V2::zeros());
    let (mut net, mut load) = (V2::zeros(), 0.0);
    for &i in particles {
        let w = radii[i] * radii[i];
        weight += w;
        centroid += w * positions[i];
        net += forces[i];
        load += forces[i].norm();
    }
    if weight > 0.0 {
        centroid /= weight;
    }
    let torque = particles
        .iter()
        .map(|&i| {
            let d = positions[i] - centroid;
            d.x * forces[i].y - d.y * forces[i].x
        })
        .sum();
    (net, torque, load)
}

#[cfg(test)]
#[path = "bodies_tests.rs"]
mod tests;
