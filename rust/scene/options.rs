//! What a scene run is asked to do, as typed options with the scene's defaults (the paper's
//! Fig. 4 case, the defaults of a scene file): the drying engine, the relaxation, the drying
//! programme, the solver and the movie.

use std::str::FromStr;

use crate::drying::{auto_time_acceleration, DEFAULT_RECORD_AT, DEFAULT_RELAX_DAMPING};
use crate::drying::{DryingOptions, FrontUpdate, Programme, DEFAULT_RELAX_BETA};
use crate::error::{require_positive, Error, Result};
use crate::evaporation::Control;
use crate::forces::capillary::CapillaryModel;
use crate::solver::explicit::{Effects, EngineOptions, TimeStepRule};
use crate::solver::fire::FireOptions;
use crate::solver::implicit::{Fallback, ImplicitOptions, LinearSolver, Stiffness};
use crate::solver::relax::{ForceReference, RelaxMethod, RelaxOptions, DAMPED_STEPS_BEFORE_FIRE};

/// Every option of a scene run.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneOptions {
    /// The drying engine: effects (capillary among them), Eq. 8 beta, Eq. 9 damping, threads,
    /// skin, time-step rule. The relaxation runs on the same options with its own damping and
    /// beta and without capillary forces.
    pub engine: EngineOptions,
    pub relaxation: RelaxationOptions,
    /// The drying programme and the mold it dries (rim height and film of the specimen).
    pub drying: DryingOptions,
    pub solver: Solver,
    /// A movie frame each time the pressure has risen by this many Pa (`None`: no movie).
    pub movie_every: Option<f64>,
}

impl Default for SceneOptions {
    fn default() -> Self {
        SceneOptions {
            engine: EngineOptions { effects: Effects::drying(), ..EngineOptions::default() },
            relaxation: RelaxationOptions::default(),
            drying: DryingOptions::default(),
            solver: Solver::Explicit,
            movie_every: None,
        }
    }
}

impl SceneOptions {
    /// Checks every option before any work; errors name the parameter.
    pub fn validate(&self) -> Result<()> {
        if let Some(every) = self.movie_every {
            require_positive("movie_every", every, "Pa")?;
        }
        if let Solver::Implicit(implicit) = &self.solver {
            implicit.validate()?;
        }
        self.drying.validate()?;
        self.relaxation.validate()
    }
}

/// The relaxation before drying (paper 3.2): its damping and Eq. 8 beta, and when it stops.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RelaxationOptions {
    /// Eq. 9 damping of the relaxation, 1/s.
    pub damping: f64,
    /// Eq. 8 beta of the relaxation.
    pub beta: f64,
    /// Tolerances, step limit, force reference and method.
    pub stop: RelaxOptions,
}

/// The scene's relaxation stopping rule: largest displacement per step, m.
pub const SCENE_RELAX_DISPLACEMENT_TOLERANCE: f64 = 1e-9;
/// The scene's relaxation stopping rule: largest unbalanced / initial largest pair force.
pub const SCENE_RELAX_FORCE_TOLERANCE: f64 = 1e-3;
/// The scene's relaxation step limit.
pub const SCENE_RELAX_MAX_STEPS: u64 = 200_000;

impl Default for RelaxationOptions {
    fn default() -> Self {
        RelaxationOptions {
            damping: DEFAULT_RELAX_DAMPING,
            beta: DEFAULT_RELAX_BETA,
            stop: RelaxOptions {
                displacement_tolerance: SCENE_RELAX_DISPLACEMENT_TOLERANCE,
                force_tolerance: SCENE_RELAX_FORCE_TOLERANCE,
                max_steps: SCENE_RELAX_MAX_STEPS,
                force_reference: ForceReference::Initial,
                method: RelaxMethod::DampedThenFire {
                    after: DAMPED_STEPS_BEFORE_FIRE,
                    fire: FireOptions::default(),
                },
            },
        }
    }
}

impl RelaxationOptions {
    pub fn validate(&self) -> Result<()> {
        crate::drying::relaxation_engine_options(
            &EngineOptions::default(),
            self.damping,
            self.beta,
        )?;
        self.stop.validate()
    }
}

/// What solves the drying: the explicit ramp of the DEM engine, or the implicit scheme's
/// pressure steps (paper 2.3, docs/implicit.md).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Solver {
    Explicit,
    Implicit(ImplicitOptions),
}

impl Solver {
    /// The implicit scheme's options, when it drives the run.
    pub fn implicit(&self) -> Option<ImplicitOptions> {
        match self {
            Solver::Explicit => None,
            Solver::Implicit(o) => Some(*o),
        }
    }

    pub fn name(&self) -> &'static str {
        match self {
            Solver::Explicit => "explicit",
            Solver::Implicit(_) => "implicit",
        }
    }
}

impl FromStr for Solver {
    type Err = Error;
    /// "explicit" or "implicit" (with the implicit scheme's default options).
    fn from_str(name: &str) -> Result<Self> {
        match name {
            "explicit" => Ok(Solver::Explicit),
            "implicit" => Ok(Solver::Implicit(ImplicitOptions::default())),
            other => Err(Error::invalid(
                "solver",
                format!("must be \"explicit\" or \"implicit\", got {other:?}"),
            )),
        }
    }
}

impl Default for DryingOptions {
    /// The scene file's defaults: the paper's pressure ramp (1e5 kPa/s to 100 kPa), a front
    /// every 10 steps, the balanced capillary load, a curve row every 250 Pa, the snapshots of
    /// `DEFAULT_RECORD_AT`, and the standard specimen's rim (0.2 mm) and film (50 um): set
    /// `height` and `film` to the specimen's.
    fn default() -> Self {
        DryingOptions {
            rate: 1e8,
            p_max: 100e3,
            front_update: FrontUpdate::EveryKSteps(DEFAULT_FRONT_EVERY_K_STEPS),
            capillary: CapillaryModel::Balanced,
            curve_every: 250.0,
            record_at: DEFAULT_RECORD_AT.to_vec(),
            height: 0.2e-3,
            film: 50e-6,
            programme: Programme::default(),
        }
    }
}

/// `FromStr` for the option enums named by one word; each delegates to the type's `parse`, whose
/// error names the parameter.
macro_rules! from_str_by_parse {
    ($($t:ty),*) => {$(
        impl FromStr for $t {
            type Err = Error;
            fn from_str(name: &str) -> Result<Self> {
                <$t>::parse(name)
            }
        }
    )*};
}

from_str_by_parse!(
    CapillaryModel,
    TimeStepRule,
    RelaxMethod,
    ForceReference,
    Stiffness,
    LinearSolver,
    Fallback
);

/// Scene defaults that no option struct holds until chosen: the distance of the displacement
/// front-update policy (m), the steps of the every-k-steps one, the evaporation rate of the
/// evaporation control (0.5 kg/m^2/h, a typical laboratory drying rate, in kg/m^2/s) and the
/// water added while rewetting (kg/m^2/s: fogging, a few seconds bring the pressure down).
pub const DEFAULT_FRONT_DISPLACEMENT: f64 = 0.1e-6;
pub const DEFAULT_FRONT_EVERY_K_STEPS: u64 = 10;
pub const DEFAULT_EVAPORATION_RATE: f64 = 0.5 / 3600.0;
pub const DEFAULT_REWET_RATE: f64 = 1e-4;

/// The name of a front-update policy, as [`front_update`] reads it.
pub fn front_update_name(policy: FrontUpdate) -> &'static str {
    match policy {
        FrontUpdate::EveryStep => "every_step",
        FrontUpdate::EveryKSteps(_) => "every_k_steps",
        FrontUpdate::Displacement(_) => "displacement",
    }
}

/// The name of a control, as [`control`] reads it.
pub fn control_name(control: Control) -> &'static str {
    match control {
        Control::Pressure => "pressure",
        Control::Evaporation { .. } => "evaporation",
    }
}

/// The front-update policy by name ("every_step", "every_k_steps" or "displacement") with the
/// policy's parameter: `k` steps or `displacement` m.
pub fn front_update(name: &str, k: u64, displacement: f64) -> Result<FrontUpdate> {
    match name {
        "every_step" => Ok(FrontUpdate::EveryStep),
        "every_k_steps" => Ok(FrontUpdate::EveryKSteps(k)),
        "displacement" => Ok(FrontUpdate::Displacement(displacement)),
        other => Err(Error::invalid(
            "front.update",
            format!("must be \"every_step\", \"every_k_steps\" or \"displacement\", got {other:?}"),
        )),
    }
}

/// The control by name ("pressure" or "evaporation", with `evaporation_rate` kg/m^2/s).
pub fn control(name: &str, evaporation_rate: f64) -> Result<Control> {
    match name {
        "pressure" => Ok(Control::Pressure),
        "evaporation" => Ok(Control::Evaporation { rate: evaporation_rate }),
        other => Err(Error::invalid(
            "drying.control",
            format!("must be \"pressure\" or \"evaporation\", got {other:?}"),
        )),
    }
}

/// The time scale of a scene: the one given, or without one (`None`, "auto") the one that makes
/// evaporation control cost what the pressure ramp costs ([`auto_time_acceleration`], from the
/// specimen's `(height m, film m, density_water kg/m^3)` and the `(evaporation rate kg/m^2/s,
/// ramp rate Pa/s)`); under pressure control "auto" is 1 (real time = pseudo time).
pub fn time_acceleration(
    given: Option<f64>,
    control: &str,
    (height, film, density_water): (f64, f64, f64),
    (evaporation_rate, ramp_rate): (f64, f64),
) -> f64 {
    match given {
        Some(a) => a,
        None if control == "evaporation" && evaporation_rate > 0.0 && ramp_rate > 0.0 => {
            auto_time_acceleration(height, film, density_water, evaporation_rate, ramp_rate)
        }
        None => 1.0,
    }
}
