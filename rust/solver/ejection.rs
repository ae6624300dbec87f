//! Can the stored contact energy of a state throw particles out of the mold?
//!
//! A generated packing touches (gap 0), deep in the Eq. 5 parabola; released at once, that
//! energy gives small particles speeds of metres per second. Under mass-proportional damping
//! (Eq. 9) a free particle launched at speed v stops after v / alpha. A compressed packing
//! expands as a whole and its surface particles are pushed by their neighbours, so each
//! particle is credited with its own releasable energy plus that of its neighbours (one ring):
//! an estimate, checked against direct runs in docs/specimen.md, not a bound.

use super::explicit::Engine;

/// The particles whose stored energy could carry their centre above the rim.
#[derive(Debug, Clone, PartialEq)]
pub struct EjectionRisk {
    /// Input indices of the particles at risk, ascending.
    pub particles: Vec<usize>,
    /// The particle that would rise highest above the rim, its height above the rim (m) and its
    /// launch speed (m/s).
    pub worst: Option<(usize, f64, f64)>,
    /// The damping (1/s) under which no particle's reach passes the rim.
    pub safe_damping: f64,
}

/// Releasable energy of a gap a (J): U(a) - U(a0) below the equilibrium distance a0, else 0.
fn releasable(engine: &Engine, a: f64, r_eff: f64) -> f64 {
    let law = engine.law();
    let a0 = law.equilibrium_distance_2d();
    if a >= a0 {
        return 0.0;
    }
    (law.potential(a, r_eff) - law.potential(a0, r_eff)).max(0.0)
}

/// The ejection risk of the engine's current state for a rim at `height` (m), at the engine's
/// damping (none if the damping effect is off).
pub fn ejection_risk(engine: &Engine, height: f64) -> EjectionRisk {
    let p = engine.particles();
    let n = p.len();
    let mut energy = vec![0.0; n];
    for pair in &engine.neighbors().pairs {
        let (i, j) = (pair.i as usize, pair.j as usize);
        let a = (p.position[i] - p.position[j]).norm() - pair.radius_sum;
        let e = releasable(engine, a, pair.effective_radius);
        if e > 0.0 {
            // Momentum is shared: the lighter particle takes the larger part of the energy.
            let (mi, mj) = (p.mass[i], p.mass[j]);
            energy[i] += e * mj / (mi + mj);
            energy[j] += e * mi / (mi + mj);
        }
    }
    if engine.options().effects.faces {
        let w = engine.width();
        for k in 0..n {
            let (c, r) = (p.position[k], p.radius[k]);
            for a in [c.x - r, w - c.x - r, c.y - r] {
                energy[k] += releasable(engine, a, 2.0 * r);
            }
        }
    }
    // One ring of neighbours' energy funnelled into each particle.
    let mut pooled = energy.clone();
    for pair in &engine.neighbors().pairs {
        let (i, j) = (pair.i as usize, pair.j as usize);
        let a = (p.position[i] - p.position[j]).norm() - pair.radius_sum;
        if a < engine.law().cutoff() {
            pooled[i] += energy[j];
            pooled[j] += energy[i];
        }
    }
    let energy = pooled;
    let damping = if engine.options().effects.damping { engine.options().damping } else { 0.0 };
    let mut risk = EjectionRisk { particles: Vec::new(), worst: None, safe_damping: 0.0 };
    for k in 0..n {
        if energy[k] <= 0.0 {
            continue;
        }
        let speed = (2.0 * energy[k] / p.mass[k]).sqrt();
        let headroom = height - p.position[k].y;
        let reach = if damping > 0.0 { speed / damping } else { f64::INFINITY };
        let id = p.id[k] as usize;
        if headroom > 0.0 {
            risk.safe_damping = risk.safe_damping.max(speed / headroom);
        }
        let above = reach - headroom;
        if above > 0.0 {
            risk.particles.push(id);
            if risk.worst.map_or(true, |(_, h, _)| above > h) {
                risk.worst = Some((id, above, speed));
            }
        }
    }
    risk.particles.sort_unstable();
    risk
}
