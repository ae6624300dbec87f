//! The water front: exact meniscus geometry, water loss, air entry and capillary forces
//! (paper 2.1; model.md sections 4 and 5).
//!
//! Construction (probe-centre space, see `docs/front.md`): every obstacle is grown by the meniscus
//! radius r = 2 gamma / p (Eq. 1); the exposed pieces of the grown boundaries are chained into
//! loops by combinatorial vertex keys; the free face that contains the sky (above the rim) is air,
//! and so is every face that held air before (drainage only). Exposed grown arcs become dry arcs,
//! vertices become menisci (probe arcs between the two tangent points). Areas follow in closed
//! form by Green's theorem with the form -(y - H) dx, which vanishes on the rim line and so clips
//! the air region to the mold below the rim for free.
//!
//! [`compute`] runs the stages in order, one module each, every stage reading the outputs of
//! the ones before: `covers` (obstacles and covers, with `pieces` and `adjacency`),
//! `drainage` (what the previous front left), `arrangement` (loops, faces), `classify` (air
//! faces, dry arcs, islands, pockets), `menisci`, `measures` (areas), then the water bodies
//! and their capillary loads (`bodies`) and `events` (air entry).

mod adjacency;
mod arrangement;
mod bodies;
mod classify;
mod clusters;
mod covers;
mod cull;
mod drainage;
mod events;
mod fasthash;
mod geometry;
mod measures;
mod menisci;
mod pieces;
pub(crate) mod restart;
mod surface;

use fasthash::FastSet;

use nalgebra::Vector2;

use crate::error::{require_positive, Error, Result};
use crate::forces::capillary::CapillaryModel;
pub use bodies::WaterBody;
#[cfg(test)]
pub(crate) use covers::reaches_less_far;
use geometry::V2;
use menisci::PathPiece;
pub use surface::Notch;

/// Particles and mold for one front evaluation (SI: m).
#[derive(Debug, Clone, Copy)]
pub struct FrontInput<'a> {
    /// Particle centres, m; each inside the mold (0 <= x <= width, y >= 0).
    pub positions: &'a [Vector2<f64>],
    /// Particle radii, m (> 0).
    pub radii: &'a [f64],
    /// Mold width W, m.
    pub width: f64,
    /// Rim height H (initial water level), m.
    pub height: f64,
    /// Pairs known to hold every close pair (a DEM engine's neighbour list), or `None`.
    pub near_pairs: Option<NearPairs<'a>>,
}

/// Pairs of particles (ids, the smaller first) among which is every pair whose surface gap is
/// below `gap` (m). Where the grown disks of a front reach less far (2 r < gap), the touching
/// pairs are taken from them instead of a cell grid: the same pairs, found in fewer tests.
#[derive(Debug, Clone, Copy)]
pub struct NearPairs<'a> {
    pub pairs: &'a [(u32, u32)],
    pub gap: f64,
}

/// A solid a meniscus or throat touches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Solid {
    Particle(usize),
    LeftFace,
    RightFace,
    Bottom,
    LeftRim,
    RightRim,
}

impl Solid {
    /// Integer code used by the bindings: particle index >= 0; faces and rims negative
    /// (-1 left face, -2 right face, -3 bottom, -4 left rim corner, -5 right rim corner).
    pub fn code(self) -> i64 {
        match self {
            Solid::Particle(i) => i as i64,
            Solid::LeftFace => -1,
            Solid::RightFace => -2,
            Solid::Bottom => -3,
            Solid::LeftRim => -4,
            Solid::RightRim => -5,
        }
    }
}

/// A meniscus: the arc of radius r about `centre` from `start_angle` counter-clockwise to
/// `end_angle` (rad, end > start), air inside the circle; it touches `solids`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Meniscus {
    pub centre: Vector2<f64>,
    pub radius: f64,
    pub start_angle: f64,
    pub end_angle: f64,
    pub solids: [Solid; 2],
}

/// A dry arc of a particle: angles (rad, counter-clockwise, 0 <= start < 2 pi, start < end <
/// start + 2 pi) of its surface in air.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DryArc {
    pub particle: usize,
    pub start_angle: f64,
    pub end_angle: f64,
}

/// A dry piece of a mold face (x = 0, x = W or y = 0) from `start` to `end`, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrySegment {
    pub face: Solid,
    pub start: Vector2<f64>,
    pub end: Vector2<f64>,
}

/// Air passed a throat: the pair of solids, the middle of their gap (m) and the entry pressure
/// p = 4 gamma / gap (Pa), clamped to the pressure interval of this evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EntryEvent {
    pub throat: [Solid; 2],
    pub position: Vector2<f64>,
    pub pressure: f64,
}

/// Water held by an island, cut off from the bulk: its particles and water area (m^2 per m).
#[derive(Debug, Clone, PartialEq)]
pub struct Pocket {
    pub particles: Vec<usize>,
    pub water_area: f64,
}

/// The water front at one pressure.
#[derive(Debug, Clone)]
pub struct Front {
    pub pressure: f64,
    pub gamma: f64,
    /// r = 2 gamma / p, m (Eq. 1).
    pub meniscus_radius: f64,
    pub width: f64,
    pub height: f64,
    /// Air inside the mold below the rim, m^2 per m depth.
    pub air_area: f64,
    /// W H - air_area - solid_area, m^2 per m depth.
    pub water_area: f64,
    /// Particle area below the rim (each disk clipped at y = H), m^2 per m depth.
    pub solid_area: f64,
    pub menisci: Vec<Meniscus>,
    pub dry_arcs: Vec<DryArc>,
    pub dry_segments: Vec<DrySegment>,
    /// Air touches the mold bottom (end of a drying run).
    pub reached_bottom: bool,
    pub pockets: Vec<Pocket>,
    /// Particle clusters surrounded by air (no contact with the mold through water).
    pub islands: Vec<Vec<usize>>,
    /// The water bodies that carry capillary loads: first the one in contact with the mold
    /// (every particle not on an island), then one per island in the order of `islands`.
    pub bodies: Vec<WaterBody>,
    /// Capillary force on each particle, N per particle (the model chosen, `bodies.rs`).
    pub forces: Vec<Vector2<f64>>,
    pub entry_events: Vec<EntryEvent>,
    next_entry: Option<f64>,
    air_paths: Vec<Vec<PathPiece>>,
    /// Drainage markers: (particle, angle) samples along each dry arc.
    dry_marks: Vec<(usize, f64)>,
    /// Ordered vertex keys (solid pairs) of the air menisci.
    air_keys: FastSet<(Solid, Solid)>,
    /// The particles the air walk passed (computed up front by the next evaluation).
    walked: WalkHint,
}

/// A speed hint carried from one evaluation to the next; it changes no result, so it is left
/// out of the `Debug` text the tests compare.
#[derive(Clone, Default)]
struct WalkHint(Vec<u32>);

impl std::fmt::Debug for WalkHint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("WalkHint")
    }
}

impl Front {
    /// Water loss per unit top area, kg/m^2: rho_w x air_area / W (the initial state is water up
    /// to the rim; the solids below the rim are unchanged). `density_water` kg/m^3.
    pub fn water_loss(&self, density_water: f64) -> f64 {
        density_water * self.air_area / self.width
    }

    /// Water loss without the bleeding film: water_loss - rho_w x film (kg/m^2, `film` m).
    pub fn water_loss_without_film(&self, density_water: f64, film: f64) -> f64 {
        self.water_loss(density_water) - density_water * film
    }

    /// For this frozen configuration, the smallest pressure above `pressure` at which air passes
    /// a closed throat on the front into water (p = 4 gamma / gap of the widest such throat),
    /// or None if no throat on the front can open.
    pub fn next_entry_pressure(&self) -> Option<f64> {
        self.next_entry
    }

    /// The widest closed throat on the front that can open (m): the gap 4 gamma / p of the
    /// throat that sets [`Front::next_entry_pressure`]; it is below the entry width
    /// 2r = 4 gamma / p now, and air enters when the two meet. None where no throat can open.
    pub fn widest_throat(&self) -> Option<f64> {
        self.next_entry.map(|p| 4.0 * self.gamma / p)
    }

    /// The boundary of the air region as closed polylines (m), one per loop, with arcs sampled
    /// at about `points_per_radian` points per radian (for drawing; crossing menisci are drawn
    /// whole and fill correctly with the non-zero rule).
    pub fn air_boundary(&self, points_per_radian: f64) -> Vec<Vec<Vector2<f64>>> {
        let density = points_per_radian.clamp(1.0, 1.0e3);
        self.air_paths
            .iter()
            .map(|path| {
                let mut out = Vec::new();
                for piece in path {
                    match *piece {
                        PathPiece::Line { from, to } => {
                            out.push(from);
                            out.push(to);
                        }
                        PathPiece::Arc { centre, radius, from, to } => {
                            let steps =
                                (((to - from).abs() * density).ceil() as usize).clamp(1, 100_000);
                            for s in 0..=steps {
                                let t = from + (to - from) * s as f64 / steps as f64;
                                out.push(centre + radius * V2::new(t.cos(), t.sin()));
                            }
                        }
                    }
                }
                out
            })
            .collect()
    }
}

/// Computes the front at capillary pressure `pressure` (Pa, > 0) with surface tension `gamma`
/// (N/m, > 0). `previous` carries the drainage markers (air stays where it was) and is the
/// reference for the entry events.
pub fn compute(
    input: &FrontInput,
    pressure: f64,
    gamma: f64,
    model: CapillaryModel,
    previous: Option<&Front>,
) -> Result<Front> {
    compute_with(input, pressure, gamma, model, previous, Cull::Auto, Walk::Air)
}

/// When to try the exact cull of covered particles (`cull.rs`); the output is the same in
/// every mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Cull {
    /// Never (the reference the tests compare against).
    #[cfg(test)]
    Off,
    /// Where every circle is built (`Walk::All`) and the grown disks overlap many neighbours
    /// (low pressure); the air walk never reaches a covered circle.
    Auto,
    /// Always (tests).
    #[cfg(test)]
    Always,
}

/// Which loops of the arrangement to build; the output is the same in every mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Walk {
    /// Every loop and face (the reference the tests compare against).
    #[cfg(test)]
    All,
    /// Only the loops that can bound air (`arrangement::link_air`), falling back to every loop
    /// where that needs the exact chain's coordinate fallback.
    Air,
}

impl Walk {
    /// Whether every circle is built.
    fn builds_all(self) -> bool {
        match self {
            #[cfg(test)]
            Walk::All => true,
            Walk::Air => false,
        }
    }
}

/// `compute` with a chosen cull mode and loop walk: the stages in order.
fn compute_with(
    input: &FrontInput,
    pressure: f64,
    gamma: f64,
    model: CapillaryModel,
    previous: Option<&Front>,
    cull: Cull,
    walk: Walk,
) -> Result<Front> {
    validate(input, pressure, gamma)?;
    let (w, h) = (input.width, input.height);
    let r = 2.0 * gamma / pressure;
    if !r.is_finite() {
        return Err(Error::invalid(
            "pressure",
            format!("gives an infinite meniscus radius 2 gamma / p (p = {pressure} Pa)"),
        ));
    }
    let (obstacles, mut uf) = covers::Obstacles::build(input, r, cull, walk)?;
    let drainage = drainage::Drainage::new(input, previous, &mut uf, &obstacles.touches_mold);
    let arr = arrangement::arrange(&obstacles, &drainage, previous, walk)?;
    let air_face = classify::air_faces(&arr);
    let mut tally = measures::Tally::new(arr.loops.count());
    let boundary = classify::boundary(&obstacles, &arr, &air_face, &mut tally);
    let (menisci, air_keys) = menisci::menisci(&obstacles, &boundary.vertices, &mut tally);
    let air_paths = menisci::air_paths(&obstacles, &arr, &air_face);
    let (solid_parts, solid_area) = measures::solid_areas(input);
    let air_area = tally.air_area();
    let water_area = (w * h - air_area - solid_area).max(0.0);
    let dry_marks = measures::dry_marks(&boundary.dry_arcs);
    let (islands, pockets) =
        classify::islands(&obstacles, &arr, &air_face, &drainage, &mut uf, &tally, &solid_parts);

    // Capillary forces from the dry arcs (model.md section 5), and the water bodies they load.
    let island_water: Vec<f64> = islands
        .iter()
        .map(|list| {
            pockets
                .binary_search_by(|pk| pk.particles.cmp(list))
                .map_or(0.0, |k| pockets[k].water_area)
        })
        .collect();
    let (forces, bodies) = bodies::capillary_loads(bodies::BodyInput {
        model,
        pressure,
        gamma,
        positions: input.positions,
        radii: input.radii,
        dry_arcs: &boundary.dry_arcs,
        islands: &islands,
        island_water: &island_water,
        water_area,
    });

    let geom = events::Geom { input, r };
    let entry_events = match previous {
        Some(prev) => events::entry_events(&geom, prev, pressure, gamma, &air_keys),
        None => Vec::new(),
    };
    let next_entry = events::next_entry(&geom, &obstacles.grid, &air_keys, pressure, gamma);

    Ok(Front {
        pressure,
        gamma,
        meniscus_radius: r,
        width: w,
        height: h,
        air_area,
        water_area,
        solid_area,
        menisci,
        dry_arcs: boundary.dry_arcs,
        dry_segments: boundary.dry_segments,
        reached_bottom: boundary.reached_bottom,
        pockets,
        islands,
        bodies,
        forces,
        entry_events,
        next_entry,
        air_paths,
        dry_marks,
        air_keys,
        walked: WalkHint(arr.walked),
    })
}

fn validate(input: &FrontInput, pressure: f64, gamma: f64) -> Result<()> {
    require_positive("pressure", pressure, "Pa")?;
    require_positive("gamma", gamma, "N/m")?;
    require_positive("width", input.width, "m")?;
    require_positive("height", input.height, "m")?;
    if input.positions.len() != input.radii.len() {
        return Err(Error::invalid(
            "radii",
            format!(
                "must have one radius per position ({} positions, {} radii)",
                input.positions.len(),
                input.radii.len()
            ),
        ));
    }
    for (i, (c, &rad)) in input.positions.iter().zip(input.radii).enumerate() {
        if !rad.is_finite() || rad <= 0.0 {
            return Err(Error::invalid(
                "radii",
                format!("must be finite and > 0 m; particle {i} has {rad}"),
            ));
        }
        if !c.x.is_finite() || !c.y.is_finite() || c.x < 0.0 || c.x > input.width || c.y < 0.0 {
            return Err(Error::invalid(
                "positions",
                format!(
                    "particle centres must be finite and inside the mold (0 <= x <= {} m, y >= 0 m); particle {i} is at ({}, {})",
                    input.width, c.x, c.y
                ),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod cull_tests;
#[cfg(test)]
mod parry_check;
#[cfg(test)]
mod tests;
