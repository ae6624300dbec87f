//! What the engine is asked to do: the effects, the time-step rule and the engine options with
//! their defaults; the counters and energy terms it reports.

use crate::error::{Error, Result};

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

    /// A drying scene's: every effect (interparticle, faces, gravity, damping, capillary).
    pub fn drying() -> Self {
        Effects { interparticle: true, faces: true, gravity: true, damping: true, capillary: true }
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
