//! Material parameter sets (SI units) and the quantities derived from them (paper 2.2, Eq. 3).

use crate::error::{require_non_negative, require_positive, Error, Result};

/// Default tangential-to-normal stiffness ratio k_t / k_n. With I = 2/5 m R^2 a tangential
/// contact mode has the effective mass m / 3.5 (translation and spin together), so k_t = 2/7 k_n
/// gives the tangential mode the period of the normal one and Eq. 8's time step covers both
/// (`forces::friction::moment_of_inertia`).
pub const DEFAULT_TANGENTIAL_STIFFNESS_RATIO: f64 = 2.0 / 7.0;

/// CODATA 2022 (the other three constants are exact in the 2019 SI).
pub const VACUUM_PERMITTIVITY: f64 = 8.8541878188e-12; // F/m
pub const BOLTZMANN: f64 = 1.380649e-23; // J/K
pub const ELEMENTARY_CHARGE: f64 = 1.602176634e-19; // C
pub const AVOGADRO: f64 = 6.02214076e23; // 1/mol

/// How the 3D force law is carried over to the 2D section (the paper gives only the 2D
/// equilibrium distance, not the mapping).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mapping {
    /// F_2D(a) = F_3D(a * a0_3D / a0_2D)
    Scale,
    /// F_2D(a) = F_3D(a - (a0_2D - a0_3D))
    Shift,
}

impl Mapping {
    pub fn parse(name: &str) -> Result<Self> {
        match name {
            "scale" => Ok(Mapping::Scale),
            "shift" => Ok(Mapping::Shift),
            other => Err(Error::invalid(
                "mapping",
                format!("must be \"scale\" or \"shift\", got {other:?}"),
            )),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Mapping::Scale => "scale",
            Mapping::Shift => "shift",
        }
    }
}

/// How the mapped force law is evaluated between the transition distance and the cutoff: a
/// numerical choice, kept with the material because every consumer of the law builds it from here.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ForceEvaluation {
    /// A piecewise polynomial of the law in the 3D gap, fitted once per material to a relative
    /// error of 1e-12 of the law's terms (`forces::law_table`); no `exp` or division per pair.
    Table,
    /// The closed form of Eqs. 2-4 at every pair: one `exp` and one division.
    Exact,
}

impl ForceEvaluation {
    pub const ALL: [ForceEvaluation; 2] = [ForceEvaluation::Table, ForceEvaluation::Exact];

    pub fn parse(name: &str) -> Result<Self> {
        Self::ALL.into_iter().find(|e| e.name() == name).ok_or_else(|| {
            Error::invalid(
                "force_evaluation",
                format!("must be \"table\" or \"exact\", got {name:?}"),
            )
        })
    }

    pub fn name(self) -> &'static str {
        match self {
            ForceEvaluation::Table => "table",
            ForceEvaluation::Exact => "exact",
        }
    }
}

/// What the mold's faces do (docs/forces.md, "Mold faces"): the particles' law with R = 2 r, or
/// only its repulsive branch, as a mold coated with a release agent would.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MoldFaces {
    /// The inter-particle law with the sphere-plane limit R = 2 r (the paper's model).
    Attracting,
    /// The same law where it repels (gaps below the 2D equilibrium distance), zero beyond: an
    /// oiled mold holds no particle by attraction.
    Oiled,
}

impl MoldFaces {
    pub const ALL: [MoldFaces; 2] = [MoldFaces::Attracting, MoldFaces::Oiled];

    pub fn parse(name: &str) -> Result<Self> {
        Self::ALL.into_iter().find(|e| e.name() == name).ok_or_else(|| {
            Error::invalid(
                "mold_faces",
                format!("must be \"attracting\" or \"oiled\", got {name:?}"),
            )
        })
    }

    pub fn name(self) -> &'static str {
        match self {
            MoldFaces::Attracting => "attracting",
            MoldFaces::Oiled => "oiled",
        }
    }
}

/// Every physical parameter of a suspension, in SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    /// Hamaker constant of the solid in water, J.
    pub hamaker: f64,
    /// Zeta potential, V.
    pub zeta: f64,
    /// Concentration of the equivalent symmetric electrolyte, mol/m^3 (1 mol/L = 1000 mol/m^3).
    pub electrolyte_concentration: f64,
    /// Valence z of the electrolyte ions, dimensionless.
    pub valence: f64,
    /// Relative permittivity of the water, dimensionless.
    pub permittivity: f64,
    /// Absolute temperature, K.
    pub temperature: f64,
    /// Density of the solid particles, kg/m^3.
    pub density_solid: f64,
    /// Density of the water, kg/m^3.
    pub density_water: f64,
    /// Surface tension of the water, N/m.
    pub surface_tension: f64,
    /// Gravitational acceleration, m/s^2.
    pub gravity: f64,
    /// Shape factor of the short-range parabola (Eq. 5), N/m^2.
    pub f_p: f64,
    /// 3D-to-2D mapping of the force law.
    pub mapping: Mapping,
    /// 2D equilibrium distance a0_2D, m (paper: 1.5 um standard, 3.0 um in Fig. 13).
    pub equilibrium_distance: f64,
    /// Gap below which the parabola replaces the law, m; `None` means the 2D equilibrium distance.
    pub transition_distance: Option<f64>,
    /// Gap beyond which the inter-particle force is zero, m; `None` means the default
    /// (`DEFAULT_CUTOFF_FACTOR` x the 2D equilibrium distance).
    pub cutoff: Option<f64>,
    /// Width of the smooth taper that brings the force to zero at the cutoff, m; 0 (the default)
    /// means a hard cutoff. The force is multiplied by the cubic smoothstep
    /// S(u) = 1 - 3u^2 + 2u^3, u = (a - (cutoff - taper)) / taper, on the last `taper` of the range.
    pub cutoff_taper: f64,
    /// Coulomb friction coefficient mu of contacts in the repulsive branch, dimensionless; 0 (the
    /// default, the paper's model) means frictionless central forces and no rotation.
    pub friction: f64,
    /// Tangential spring stiffness as a fraction of the contact's normal stiffness |dF/da|,
    /// dimensionless (used only with friction > 0).
    pub tangential_stiffness_ratio: f64,
    /// How the force law is evaluated (a numerical choice, not a physical parameter).
    pub force_evaluation: ForceEvaluation,
    /// What the mold faces do: attract as a particle would (default) or only repel (oiled).
    pub mold_faces: MoldFaces,
}

/// Default interaction cutoff in units of the 2D equilibrium distance.
pub const DEFAULT_CUTOFF_FACTOR: f64 = 4.0;

impl Material {
    /// Fly-ash suspension (model.md section 3, the paper's standard material).
    pub fn fly_ash() -> Self {
        Material {
            hamaker: 1.0e-20,
            zeta: 0.025,
            electrolyte_concentration: 10.0,
            valence: 1.0,
            permittivity: 80.2,
            temperature: 293.15,
            density_solid: 2300.0,
            density_water: 1000.0,
            surface_tension: 0.07275,
            gravity: 9.81,
            f_p: 1.0e7,
            mapping: Mapping::Scale,
            equilibrium_distance: 1.5e-6,
            transition_distance: None,
            cutoff: None,
            cutoff_taper: 0.0,
            friction: 0.0,
            tangential_stiffness_ratio: DEFAULT_TANGENTIAL_STIFFNESS_RATIO,
            force_evaluation: ForceEvaluation::Exact,
            mold_faces: MoldFaces::Attracting,
        }
    }

    /// Plastic cement paste (model.md section 3).
    pub fn cement_paste() -> Self {
        Material {
            hamaker: 1.6e-20,
            zeta: 0.030,
            electrolyte_concentration: 100.0,
            density_solid: 3150.0,
            ..Material::fly_ash()
        }
    }

    /// Rejects values that make no physical sense, naming the parameter and the allowed range.
    /// (A zeta potential too small for any equilibrium distance is detected by
    /// [`crate::forces::interparticle::equilibrium_distance_3d`], which needs the whole law.)
    pub fn validate(&self) -> Result<()> {
        require_positive("hamaker", self.hamaker, "J")?;
        if !self.zeta.is_finite() || self.zeta == 0.0 {
            return Err(Error::invalid(
                "zeta",
                format!(
                    "must be a finite, non-zero potential in V (either sign), got {}",
                    self.zeta
                ),
            ));
        }
        require_positive("electrolyte_concentration", self.electrolyte_concentration, "mol/m^3")?;
        require_positive("valence", self.valence, "(dimensionless)")?;
        require_positive("permittivity", self.permittivity, "(relative, dimensionless)")?;
        require_positive("temperature", self.temperature, "K")?;
        require_positive("density_solid", self.density_solid, "kg/m^3")?;
        require_positive("density_water", self.density_water, "kg/m^3")?;
        require_non_negative("gravity", self.gravity, "m/s^2")?;
        require_positive("surface_tension", self.surface_tension, "N/m")?;
        require_positive("f_p", self.f_p, "N/m^2")?;
        require_positive("equilibrium_distance", self.equilibrium_distance, "m")?;
        if let Some(t) = self.transition_distance {
            require_positive("transition_distance", t, "m")?;
        }
        if let Some(c) = self.cutoff {
            require_positive("cutoff", c, "m")?;
        }
        require_non_negative("cutoff_taper", self.cutoff_taper, "m")?;
        require_non_negative("friction", self.friction, "(coefficient, dimensionless)")?;
        require_positive(
            "tangential_stiffness_ratio",
            self.tangential_stiffness_ratio,
            "(fraction of the normal stiffness, dimensionless)",
        )?;
        let transition = self.transition_point();
        let cutoff = self.cutoff_distance();
        if !cutoff.is_finite() {
            // Only the default cutoff can overflow: 4 x a huge equilibrium distance.
            return Err(Error::invalid(
                "equilibrium_distance",
                format!(
                    "{} m makes the default cutoff ({DEFAULT_CUTOFF_FACTOR} x equilibrium_distance) infinite;                      use a 2D equilibrium distance of the order of micrometres (paper: 1.5e-6 m)",
                    self.equilibrium_distance
                ),
            ));
        }
        if cutoff <= transition {
            return Err(match self.cutoff {
                Some(_) => Error::invalid(
                    "cutoff",
                    format!("must exceed the transition distance {transition} m, got {cutoff} m"),
                ),
                None => Error::invalid(
                    "transition_distance",
                    format!(
                        "must be below the default cutoff {cutoff} m ({DEFAULT_CUTOFF_FACTOR} x \
                         equilibrium_distance), got {transition} m; raise cutoff too"
                    ),
                ),
            });
        }
        if cutoff - self.cutoff_taper < transition {
            return Err(Error::invalid(
                "cutoff_taper",
                format!(
                    "must be at most cutoff - transition distance = {} m so that the taper leaves \
                     the equilibrium distance and the parabola untouched, got {} m",
                    cutoff - transition,
                    self.cutoff_taper
                ),
            ));
        }
        Ok(())
    }

    /// Debye length delta of Eq. 3, m.
    pub fn debye_length(&self) -> f64 {
        let number_density = self.electrolyte_concentration * AVOGADRO;
        (VACUUM_PERMITTIVITY * self.permittivity * BOLTZMANN * self.temperature
            / (2.0 * ELEMENTARY_CHARGE.powi(2) * self.valence.powi(2) * number_density))
            .sqrt()
    }

    /// The gap where the parabola takes over, m.
    pub fn transition_point(&self) -> f64 {
        self.transition_distance.unwrap_or(self.equilibrium_distance)
    }

    /// The gap beyond which the inter-particle force is zero, m.
    pub fn cutoff_distance(&self) -> f64 {
        self.cutoff.unwrap_or(DEFAULT_CUTOFF_FACTOR * self.equilibrium_distance)
    }

    /// Buoyant weight per unit volume, (rho_s - rho_w) g, N/m^3.
    pub fn buoyant_weight_density(&self) -> f64 {
        (self.density_solid - self.density_water) * self.gravity
    }

    /// Mass of a particle of radius `r`, taken as a sphere (paper 2.2), kg.
    pub fn particle_mass(&self, r: f64) -> f64 {
        self.density_solid * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3)
    }
}
