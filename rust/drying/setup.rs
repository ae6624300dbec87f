//! The engines of a drying run: the relaxation's options and the drying engine built from the
//! relaxed state (paper 3.2).

use nalgebra::Vector2;

use crate::error::{require_non_negative, Error, Result};
use crate::material::Material;
// Lives with the particles (the solvers use it too); kept here under its old path.
pub use crate::particles::max_displacement;
use crate::solver::explicit::{Engine, EngineOptions};

type V2 = Vector2<f64>;

/// A fresh engine at rest at the relaxed engine's positions, for drying with `options`.
/// Relaxation runs with its own (heavier) damping; drying starts from rest with the scene's.
/// Without a skin in `options`, the drying takes `DRYING_SKIN_FACTOR` x the cutoff.
pub fn drying_engine(
    relaxed: &Engine,
    material: &Material,
    mut options: EngineOptions,
) -> Result<Engine> {
    let positions = relaxed.in_input_order(&relaxed.particles().position);
    let radii = relaxed.in_input_order(&relaxed.particles().radius);
    options.skin = options.skin.or(Some(DRYING_SKIN_FACTOR * relaxed.law().cutoff()));
    Engine::with_law(&positions, &radii, relaxed.width(), material, relaxed.law().clone(), options)
}

/// The engine [`drying_engine`] builds, from relaxed `positions` (input order, m) given apart
/// from the relaxed engine (`like`: its radii, mold and law): a restart file's drying stage.
pub fn drying_engine_at(
    like: &Engine,
    positions: &[V2],
    material: &Material,
    mut options: EngineOptions,
) -> Result<Engine> {
    let radii = like.in_input_order(&like.particles().radius);
    options.skin = options.skin.or(Some(DRYING_SKIN_FACTOR * like.law().cutoff()));
    Engine::with_law(positions, &radii, like.width(), material, like.law().clone(), options)
}

/// Default Verlet skin of the drying engine, in units of the force cutoff (the relaxation keeps
/// the engine's default, `solver::explicit::DEFAULT_SKIN_FACTOR` = 0.25). The skin changes the
/// work, never the numbers (`docs/engine.md`). Drying moves the surface particles far more than
/// the relaxation does: in the standard run 3 um instead of 1.5 um cut the neighbour rebuilds
/// from 3532 to 1244 and the drying's wall time from 30.4-32.0 s to 28.9 s, with bitwise the same
/// curve and positions, while the relaxation alone is faster with the thinner skin.
pub const DRYING_SKIN_FACTOR: f64 = 0.5;

/// Default damping of the relaxation, 1/s. The generator's packings touch (gap 0), where the
/// Eq. 5 parabola stores enough energy to throw a small particle ~0.1 mm at the drying damping
/// (1e5 1/s); 2e6 1/s keeps the relaxation close to quasi-static (docs/drying.md, measured).
pub const DEFAULT_RELAX_DAMPING: f64 = 2.0e6;

/// Default Eq. 8 beta of the relaxation. The relaxation is overdamped (alpha dt ~ 0.1), so its
/// path hardly depends on the step: 0.2 instead of the drying's 0.1 halves its steps and moved
/// the standard case's water loss at 40 kPa by -0.17 % (docs/drying.md, measured).
pub const DEFAULT_RELAX_BETA: f64 = 0.2;

/// Default snapshot pressures of a scene, Pa.
pub const DEFAULT_RECORD_AT: [f64; 14] =
    [0.0, 4e3, 10e3, 15e3, 20e3, 25e3, 30e3, 35e3, 40e3, 45e3, 50e3, 54e3, 55e3, 56e3];

/// The engine options of the relaxation: the drying's, with the relaxation's own damping
/// (1/s) and Eq. 8 beta, and no capillary forces.
pub fn relaxation_engine_options(
    drying: &EngineOptions,
    damping: f64,
    beta: f64,
) -> Result<EngineOptions> {
    require_non_negative("relax_damping", damping, "1/s")?;
    if !(beta > 0.0 && beta <= 1.0) {
        return Err(Error::invalid(
            "relax_beta",
            format!("must lie in (0, 1] (Eq. 8), got {beta}"),
        ));
    }
    let effects = crate::solver::Effects { capillary: false, ..drying.effects };
    Ok(EngineOptions { damping, beta, effects, ..drying.clone() })
}
