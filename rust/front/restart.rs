//! A front in a restart file (`crate::restart`): every field, the private ones included, since
//! the next front is built from this one (drainage marks, air keys, the walk hint).

use super::{
    DryArc, DrySegment, EntryEvent, FastSet, Front, Meniscus, PathPiece, Pocket, Solid, WalkHint,
    WaterBody,
};
use crate::error::{Error, Result};
use crate::restart::{Reader, Writer};

fn solid_out(w: &mut Writer, s: Solid) {
    w.i64(s.code());
}

fn solid_in(r: &mut Reader<'_>) -> Result<Solid> {
    Ok(match r.i64()? {
        i if i >= 0 => Solid::Particle(i as usize),
        -1 => Solid::LeftFace,
        -2 => Solid::RightFace,
        -3 => Solid::Bottom,
        -4 => Solid::LeftRim,
        -5 => Solid::RightRim,
        other => {
            return Err(Error::invalid("restart", format!("inconsistent: solid code {other}")))
        }
    })
}

pub fn entry_event_out(w: &mut Writer, e: &EntryEvent) {
    solid_out(w, e.throat[0]);
    solid_out(w, e.throat[1]);
    w.v2(e.position);
    w.f64(e.pressure);
}

pub fn entry_event_in(r: &mut Reader<'_>) -> Result<EntryEvent> {
    Ok(EntryEvent { throat: [solid_in(r)?, solid_in(r)?], position: r.v2()?, pressure: r.f64()? })
}

fn meniscus_out(w: &mut Writer, m: &Meniscus) {
    w.v2(m.centre);
    w.f64(m.radius);
    w.f64(m.start_angle);
    w.f64(m.end_angle);
    solid_out(w, m.solids[0]);
    solid_out(w, m.solids[1]);
}

fn meniscus_in(r: &mut Reader<'_>) -> Result<Meniscus> {
    Ok(Meniscus {
        centre: r.v2()?,
        radius: r.f64()?,
        start_angle: r.f64()?,
        end_angle: r.f64()?,
        solids: [solid_in(r)?, solid_in(r)?],
    })
}

fn body_out(w: &mut Writer, b: &WaterBody) {
    w.usizes(&b.particles);
    w.bool(b.touches_mold);
    w.f64(b.water_area);
    w.opt_f64(b.depth);
    w.v2(b.net_force);
    w.f64(b.net_torque);
    w.f64(b.load);
}

fn body_in(r: &mut Reader<'_>) -> Result<WaterBody> {
    Ok(WaterBody {
        particles: r.usizes()?,
        touches_mold: r.bool()?,
        water_area: r.f64()?,
        depth: r.opt_f64()?,
        net_force: r.v2()?,
        net_torque: r.f64()?,
        load: r.f64()?,
    })
}

/// A piece of an air path: its kind (0 line, 1 arc), then its fields.
fn path_piece_out(w: &mut Writer, piece: &PathPiece) {
    match *piece {
        PathPiece::Line { from, to } => {
            w.u64(0);
            w.v2(from);
            w.v2(to);
        }
        PathPiece::Arc { centre, radius, from, to } => {
            w.u64(1);
            w.v2(centre);
            w.f64(radius);
            w.f64(from);
            w.f64(to);
        }
    }
}

fn path_piece_in(r: &mut Reader<'_>) -> Result<PathPiece> {
    match r.u64()? {
        0 => Ok(PathPiece::Line { from: r.v2()?, to: r.v2()? }),
        1 => Ok(PathPiece::Arc { centre: r.v2()?, radius: r.f64()?, from: r.f64()?, to: r.f64()? }),
        other => Err(Error::invalid("restart", format!("inconsistent: path piece kind {other}"))),
    }
}

impl Front {
    /// Appends the whole front to a restart payload.
    pub fn write_state(&self, w: &mut Writer) {
        for v in [
            self.pressure,
            self.gamma,
            self.meniscus_radius,
            self.width,
            self.height,
            self.air_area,
            self.water_area,
            self.solid_area,
        ] {
            w.f64(v);
        }
        w.len(self.menisci.len());
        for m in &self.menisci {
            meniscus_out(w, m);
        }
        w.len(self.dry_arcs.len());
        for a in &self.dry_arcs {
            w.u64(a.particle as u64);
            w.f64(a.start_angle);
            w.f64(a.end_angle);
        }
        w.len(self.dry_segments.len());
        for s in &self.dry_segments {
            solid_out(w, s.face);
            w.v2(s.start);
            w.v2(s.end);
        }
        w.bool(self.reached_bottom);
        w.len(self.pockets.len());
        for p in &self.pockets {
            w.usizes(&p.particles);
            w.f64(p.water_area);
        }
        w.len(self.islands.len());
        for i in &self.islands {
            w.usizes(i);
        }
        w.len(self.bodies.len());
        for b in &self.bodies {
            body_out(w, b);
        }
        w.v2s(&self.forces);
        w.len(self.entry_events.len());
        for e in &self.entry_events {
            entry_event_out(w, e);
        }
        w.opt_f64(self.next_entry);
        w.len(self.air_paths.len());
        for path in &self.air_paths {
            w.len(path.len());
            for piece in path {
                path_piece_out(w, piece);
            }
        }
        w.len(self.dry_marks.len());
        for &(i, a) in &self.dry_marks {
            w.u64(i as u64);
            w.f64(a);
        }
        // Sorted: the set's own order depends on its history; every use sorts or looks up.
        let mut keys: Vec<&(Solid, Solid)> = self.air_keys.iter().collect();
        keys.sort();
        w.len(keys.len());
        for &&(a, b) in &keys {
            solid_out(w, a);
            solid_out(w, b);
        }
        w.len(self.walked.0.len());
        for &o in &self.walked.0 {
            w.u64(o as u64);
        }
    }

    /// Reads a front written by [`Front::write_state`].
    pub fn read_state(r: &mut Reader<'_>) -> Result<Front> {
        let mut scalars = [0.0; 8];
        for v in &mut scalars {
            *v = r.f64()?;
        }
        let [pressure, gamma, meniscus_radius, width, height, air_area, water_area, solid_area] =
            scalars;
        let menisci = (0..r.len(56)?).map(|_| meniscus_in(r)).collect::<Result<Vec<_>>>()?;
        let dry_arcs = (0..r.len(24)?)
            .map(|_| {
                Ok(DryArc {
                    particle: r.u64()? as usize,
                    start_angle: r.f64()?,
                    end_angle: r.f64()?,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let dry_segments = (0..r.len(40)?)
            .map(|_| Ok(DrySegment { face: solid_in(r)?, start: r.v2()?, end: r.v2()? }))
            .collect::<Result<Vec<_>>>()?;
        let reached_bottom = r.bool()?;
        let pockets = (0..r.len(16)?)
            .map(|_| Ok(Pocket { particles: r.usizes()?, water_area: r.f64()? }))
            .collect::<Result<Vec<_>>>()?;
        let islands = (0..r.len(8)?).map(|_| r.usizes()).collect::<Result<Vec<_>>>()?;
        let bodies = (0..r.len(64)?).map(|_| body_in(r)).collect::<Result<Vec<_>>>()?;
        let forces = r.v2s()?;
        let entry_events =
            (0..r.len(40)?).map(|_| entry_event_in(r)).collect::<Result<Vec<_>>>()?;
        let next_entry = r.opt_f64()?;
        let air_paths = (0..r.len(8)?)
            .map(|_| (0..r.len(40)?).map(|_| path_piece_in(r)).collect::<Result<Vec<_>>>())
            .collect::<Result<Vec<_>>>()?;
        let dry_marks = (0..r.len(16)?)
            .map(|_| Ok((r.u64()? as usize, r.f64()?)))
            .collect::<Result<Vec<_>>>()?;
        let mut air_keys = FastSet::default();
        for _ in 0..r.len(16)? {
            air_keys.insert((solid_in(r)?, solid_in(r)?));
        }
        let walked = (0..r.len(8)?).map(|_| Ok(r.u64()? as u32)).collect::<Result<Vec<_>>>()?;
        Ok(Front {
            pressure,
            gamma,
            meniscus_radius,
            width,
            height,
            air_area,
            water_area,
            solid_area,
            menisci,
            dry_arcs,
            dry_segments,
            reached_bottom,
            pockets,
            islands,
            bodies,
            forces,
            entry_events,
            next_entry,
            air_paths,
            dry_marks,
            air_keys,
            walked: WalkHint(walked),
        })
    }

    /// The walk hint (left out of `Debug`), for the round-trip test.
    #[cfg(test)]
    pub(crate) fn walk_hint(&self) -> &[u32] {
        &self.walked.0
    }
}
