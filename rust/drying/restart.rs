//! A drying run in a restart file (`crate::restart`): the engine, the last front and every
//! piece of the programme's and the records' state, so that the resumed run takes the same
//! steps with the same numbers as one never stopped (docs/restart.md).

use super::*;
use crate::front::restart::{entry_event_in, entry_event_out};
use crate::restart::{Reader, Writer};
use crate::solver::relax::Relaxation;

const TAG: u64 = 0x4452_5949_4e47; // "DRYING"

/// Which stage a restart file holds.
pub const STAGE_RELAXING: u64 = 0;
pub const STAGE_DRYING: u64 = 1;

fn invalid(message: impl Into<String>) -> Error {
    Error::invalid("restart", message)
}

fn end_reason_code(r: EndReason) -> u64 {
    match r {
        EndReason::AirReachedBottom => 0,
        EndReason::MaxPressure => 1,
        EndReason::TimeLimit => 2,
    }
}

fn end_reason(code: u64) -> Result<EndReason> {
    Ok(match code {
        0 => EndReason::AirReachedBottom,
        1 => EndReason::MaxPressure,
        2 => EndReason::TimeLimit,
        c => return Err(invalid(format!("inconsistent: end reason {c}"))),
    })
}

fn opt_index(w: &mut Writer, v: Option<usize>) {
    w.opt_u64(v.map(|i| i as u64));
}

impl DryingRun {
    /// Appends the run's dynamic state. The rows, snapshots and frames recorded so far must have
    /// been taken (they belong to the results already written).
    pub fn write_state(&self, w: &mut Writer) -> Result<()> {
        if self.implicit.is_some() {
            return Err(Error::invalid(
                "checkpoint",
                "the implicit scheme writes no restart files (solver = \"implicit\")",
            ));
        }
        if !(self.rows.is_empty() && self.snapshots.is_empty() && self.frames.is_empty()) {
            return Err(Error::invalid(
                "checkpoint",
                "take the rows, snapshots and frames recorded so far first",
            ));
        }
        w.u64(TAG);
        w.v2s(&self.initial_positions);
        self.engine.write_state(w);
        w.f64(self.start_time);
        w.u64(self.start_steps);
        w.f64(self.pressure);
        w.bool(self.front.is_some());
        if let Some(front) = &self.front {
            front.write_state(w);
        }
        w.v2s(&self.front_positions);
        w.f64(self.front_pressure);
        w.u64(self.steps_since_front);
        w.f64(self.next_curve_pressure);
        w.opt_u64(self.last_row_step);
        w.f64s(&self.record_queue);
        self.write_events(w);
        self.write_programme(w);
        w.u64(TAG);
        Ok(())
    }

    /// Puts this run (just built by [`DryingRun::new`] from the same inputs and options, at the
    /// relaxed positions the file holds) into the saved state.
    pub fn read_state(&mut self, r: &mut Reader<'_>) -> Result<()> {
        r.expect(TAG, "drying")?;
        let n = self.radii.len();
        self.initial_positions = r.v2s()?;
        self.engine.read_state(r)?;
        self.start_time = r.f64()?;
        self.start_steps = r.u64()?;
        self.pressure = r.f64()?;
        self.front = if r.bool()? { Some(Front::read_state(r)?) } else { None };
        self.front_positions = r.v2s()?;
        if self.initial_positions.len() != n || self.front_positions.len() != n {
            return Err(invalid("inconsistent: particle counts differ"));
        }
        self.opening = crate::cracks::OpeningReference::new(
            &self.initial_positions,
            &self.radii,
            self.engine.width(),
            self.cutoff,
        )?;
        self.front_pressure = r.f64()?;
        self.steps_since_front = r.u64()?;
        self.next_curve_pressure = r.f64()?;
        self.last_row_step = r.opt_u64()?;
        self.record_queue = r.f64s()?;
        self.read_events(r, n)?;
        self.read_programme(r)?;
        r.expect(TAG, "drying")?;
        self.rows.clear();
        self.snapshots.clear();
        self.frames.clear();
        Ok(())
    }

    /// The events so far (entries, end, refills, departures, breach, gaps) for a restart file.
    fn write_events(&self, w: &mut Writer) {
        w.len(self.entries.len());
        for e in &self.entries {
            entry_event_out(w, &e.event);
            w.f64(e.step_pressure);
            w.u64(e.step);
            w.opt_f64(e.initial_gap);
        }
        opt_index(w, self.air_entry);
        opt_index(w, self.crack);
        w.bool(self.end.is_some());
        if let Some(end) = self.end {
            w.u64(end_reason_code(end.reason));
            w.f64(end.pressure);
            w.u64(end.step);
        }
        w.f64(self.evaporated);
        w.bool(self.refilling);
        w.len(self.refills.len());
        for r in &self.refills {
            w.f64(r.pressure);
            w.u64(r.step);
            w.f64(r.evaporated);
            w.f64(r.deficit);
            w.v2(r.position);
        }
        w.len(self.departed.len());
        self.departed.iter().for_each(|&d| w.bool(d));
        w.len(self.departures.len());
        for d in &self.departures {
            w.u64(d.particle as u64);
            w.f64(d.pressure);
            w.u64(d.step);
            w.v2(d.position);
        }
        w.f64(self.max_speed);
        w.bool(self.breach.is_some());
        if let Some(b) = &self.breach {
            w.f64(b.pressure);
            w.u64(b.step);
            w.f64(b.depth);
            w.v2(b.position);
        }
        for sites in [&self.gap_sites, &self.deep_gap_sites] {
            w.len(sites.len());
            for g in sites {
                w.f64(g.pressure);
                w.u64(g.step);
                for v in [g.x, g.opening, g.deep_opening] {
                    w.f64(v);
                }
            }
        }
        for face in &self.face_separations {
            w.bool(face.is_some());
            if let Some(f) = face {
                w.f64(f.pressure);
                w.u64(f.step);
                w.f64(f.opening);
                w.f64(f.threshold);
            }
        }
    }

    /// The evaporation programme's state (schedule, rewetting, jumps) and the movie's schedule.
    fn write_programme(&self, w: &mut Writer) {
        w.f64(self.schedule.0);
        w.f64(self.schedule.1);
        w.f64(self.schedule.2);
        w.bool(self.rewetting.is_some());
        let (a, b, c) = self.rewetting.unwrap_or_default();
        w.f64(a);
        w.f64(b);
        w.f64(c);
        w.f64(self.next_curve_water);
        w.f64(self.front_target);
        w.len(self.rewets.len());
        for r in &self.rewets {
            w.u64(r.step);
            for v in [r.time, r.duration, r.pressure_before, r.pressure_after, r.water_added] {
                w.f64(v);
            }
        }
        w.u64(self.search_evaluations);
        w.len(self.jumps.len());
        for &(p, step) in &self.jumps {
            w.f64(p);
            w.u64(step);
        }
        w.opt_f64(self.movie_every);
        w.f64(self.next_frame_pressure);
        w.opt_u64(self.last_frame_step);
    }

    /// Reads what [`DryingRun::write_events`] wrote, for `n` particles.
    fn read_events(&mut self, r: &mut Reader<'_>, n: usize) -> Result<()> {
        self.entries = (0..r.len(80)?)
            .map(|_| {
                Ok(Entry {
                    event: entry_event_in(r)?,
                    step_pressure: r.f64()?,
                    step: r.u64()?,
                    initial_gap: r.opt_f64()?,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let index = |v: Option<u64>, len: usize| match v {
            Some(i) if i as usize >= len => Err(invalid("inconsistent: event index")),
            v => Ok(v.map(|i| i as usize)),
        };
        self.air_entry = index(r.opt_u64()?, self.entries.len())?;
        self.crack = index(r.opt_u64()?, self.entries.len())?;
        self.end = if r.bool()? {
            Some(End { reason: end_reason(r.u64()?)?, pressure: r.f64()?, step: r.u64()? })
        } else {
            None
        };
        self.evaporated = r.f64()?;
        self.refilling = r.bool()?;
        self.refills = (0..r.len(48)?)
            .map(|_| {
                Ok(Refill {
                    pressure: r.f64()?,
                    step: r.u64()?,
                    evaporated: r.f64()?,
                    deficit: r.f64()?,
                    position: r.v2()?,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        self.departed = (0..r.len(8)?).map(|_| r.bool()).collect::<Result<Vec<_>>>()?;
        if self.departed.len() != n {
            return Err(invalid("inconsistent: particle counts differ"));
        }
        self.departures = (0..r.len(40)?)
            .map(|_| {
                Ok(Departure {
                    particle: r.u64()? as usize,
                    pressure: r.f64()?,
                    step: r.u64()?,
                    position: r.v2()?,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        self.max_speed = r.f64()?;
        self.breach = match r.bool()? {
            true => Some(Breach {
                pressure: r.f64()?,
                step: r.u64()?,
                depth: r.f64()?,
                position: r.v2()?,
            }),
            false => None,
        };
        let mut read_sites = || -> Result<Vec<GapEvent>> {
            (0..r.len(40)?)
                .map(|_| {
                    Ok(GapEvent {
                        pressure: r.f64()?,
                        step: r.u64()?,
                        x: r.f64()?,
                        opening: r.f64()?,
                        deep_opening: r.f64()?,
                    })
                })
                .collect()
        };
        self.gap_sites = read_sites()?;
        self.deep_gap_sites = read_sites()?;
        for side in 0..2 {
            self.face_separations[side] = match r.bool()? {
                true => Some(FaceSeparation {
                    pressure: r.f64()?,
                    step: r.u64()?,
                    opening: r.f64()?,
                    threshold: r.f64()?,
                }),
                false => None,
            };
        }
        Ok(())
    }

    /// Reads what [`DryingRun::write_programme`] wrote.
    fn read_programme(&mut self, r: &mut Reader<'_>) -> Result<()> {
        self.schedule = (r.f64()?, r.f64()?, r.f64()?);
        let rewetting = r.bool()?;
        let state = (r.f64()?, r.f64()?, r.f64()?);
        self.rewetting = rewetting.then_some(state);
        self.next_curve_water = r.f64()?;
        self.front_target = r.f64()?;
        self.rewets = (0..r.len(48)?)
            .map(|_| {
                Ok(Rewet {
                    step: r.u64()?,
                    time: r.f64()?,
                    duration: r.f64()?,
                    pressure_before: r.f64()?,
                    pressure_after: r.f64()?,
                    water_added: r.f64()?,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        self.search_evaluations = r.u64()?;
        self.jumps = (0..r.len(16)?).map(|_| Ok((r.f64()?, r.u64()?))).collect::<Result<_>>()?;
        // The movie setting is the caller's; its schedule is the run's.
        let _saved_every = r.opt_f64()?;
        self.next_frame_pressure = r.f64()?;
        self.last_frame_step = r.opt_u64()?;
        Ok(())
    }

    /// The relaxed positions (input order, m) the run started drying from.
    pub fn relaxed_positions(&self) -> &[V2] {
        &self.initial_positions
    }
}

/// A restart file: the fingerprint of the run it belongs to, the caller's note (the results
/// written so far), the stage, then the stage's state.
pub struct RestartHeader {
    pub fingerprint: u64,
    pub note: Vec<u8>,
    pub stage: u64,
}

pub fn write_header(w: &mut Writer, h: &RestartHeader) {
    w.u64(h.fingerprint);
    w.bytes(&h.note);
    w.u64(h.stage);
}

pub fn read_header(r: &mut Reader<'_>) -> Result<RestartHeader> {
    let fingerprint = r.u64()?;
    let note = r.bytes()?;
    let stage = r.u64()?;
    if stage != STAGE_RELAXING && stage != STAGE_DRYING {
        return Err(invalid(format!("inconsistent: stage {stage}")));
    }
    Ok(RestartHeader { fingerprint, note, stage })
}

/// The relaxation stage: the engine and the relaxation's progress (`None` before it began).
pub fn write_relaxing(w: &mut Writer, engine: &Engine, relaxation: Option<&Relaxation>) {
    engine.write_state(w);
    w.bool(relaxation.is_some());
    let mut progress = Writer::new();
    if let Some(r) = relaxation {
        r.write_state(&mut progress);
    }
    w.bytes(&progress.into_raw());
    w.u64(TAG);
    w.u64(TAG);
}

/// Reads the relaxation stage into `engine`; returns the relaxation's progress, applied by
/// [`Relaxation::read_state`] once the relaxation's options are known.
pub fn read_relaxing(r: &mut Reader<'_>, engine: &mut Engine) -> Result<Option<Vec<u8>>> {
    engine.read_state(r)?;
    let some = r.bool()?;
    let progress = r.bytes()?;
    r.expect(TAG, "relaxation")?;
    r.expect(TAG, "relaxation")?;
    r.end()?;
    Ok(some.then_some(progress))
}

/// Applies the progress [`read_relaxing`] returned to a fresh relaxation.
pub fn resume_relaxation(relaxation: &mut Relaxation, progress: &[u8]) -> Result<()> {
    let mut r = Reader::raw(progress);
    relaxation.read_state(&mut r)?;
    r.end()
}

/// The relaxed positions (input order, m) a drying section starts with, the ones its engine
/// is built from; read ahead on a copy of `r`.
pub fn peek_relaxed_positions(r: &Reader<'_>) -> Result<Vec<V2>> {
    let mut ahead = r.clone();
    ahead.expect(TAG, "drying")?;
    ahead.v2s()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::forces::capillary::CapillaryModel;
    use crate::solver::explicit::{Effects, EngineOptions};
    use crate::solver::scenes::random_packing;

    fn new_run(seed: u64, threads: usize) -> DryingRun {
        let p = random_packing(0.12e-3, 0.08e-3, 20e-6, 4e-6, 24e-6, 0.4, 0.5e-6, seed).unwrap();
        let m = Material::fly_ash();
        let effects =
            Effects::from_names(&["interparticle", "faces", "damping", "capillary"]).unwrap();
        let options = EngineOptions { effects, threads: Some(threads), ..Default::default() };
        let engine = Engine::new(&p.positions, &p.radii, p.width, &m, options).unwrap();
        let options = DryingOptions {
            rate: 1e10,
            p_max: 60e3,
            front_update: FrontUpdate::EveryKSteps(3),
            capillary: CapillaryModel::Full,
            curve_every: 1e3,
            record_at: vec![5e3, 20e3],
            height: p.height,
            film: 20e-6,
            programme: Default::default(),
        };
        let mut run = DryingRun::new(engine, &m, options).unwrap();
        run.set_movie_every(Some(7e3)).unwrap();
        run
    }

    fn records(run: &mut DryingRun) -> String {
        let frames: Vec<_> = run.take_frames().iter().map(|f| (f.pressure, f.step)).collect();
        let snapshots: Vec<_> =
            run.take_snapshots().iter().map(|s| (s.pressure, s.positions.clone())).collect();
        format!("{:?}{snapshots:?}{frames:?}", run.take_rows())
    }

    fn saved(run: &DryingRun) -> Vec<u8> {
        let mut w = Writer::new();
        run.write_state(&mut w).unwrap();
        w.finish()
    }

    /// A run restored from its restart file (on another thread count) takes the same steps with
    /// the same numbers as the run it was saved from.
    #[test]
    fn a_restored_run_continues_bit_for_bit() {
        let mut a = new_run(7, 1);
        a.advance(400).unwrap();
        records(&mut a);
        let file = saved(&a);
        let mut b = new_run(7, 2);
        let mut r = Reader::open(&file).unwrap();
        b.read_state(&mut r).unwrap();
        r.end().unwrap();
        let (fa, fb) = (a.front().unwrap(), b.front().unwrap());
        assert_eq!(format!("{fa:?}"), format!("{fb:?}"));
        assert_eq!(fa.walk_hint(), fb.walk_hint());
        assert_eq!(saved(&b), file);
        while !a.advance(500).unwrap() {}
        while !b.advance(500).unwrap() {}
        let (ra, rb) = (records(&mut a), records(&mut b));
        assert!(ra.len() > 1000);
        assert_eq!(ra, rb);
        assert_eq!(format!("{:?}", a.entries()), format!("{:?}", b.entries()));
        assert_eq!(format!("{:?}", a.end()), format!("{:?}", b.end()));
        assert_eq!(a.engine().stats(), b.engine().stats());
    }

    /// The state of another specimen, or with undrained records, is refused.
    #[test]
    fn a_restart_file_of_another_run_is_refused() {
        let mut a = new_run(7, 1);
        a.advance(50).unwrap();
        let mut w = Writer::new();
        assert!(a.write_state(&mut w).is_err()); // the rows are not taken yet
        records(&mut a);
        let file = saved(&a);
        let mut other = new_run(8, 1);
        let err = other.read_state(&mut Reader::open(&file).unwrap()).unwrap_err();
        assert!(err.to_string().starts_with("restart:"), "{err}");
    }
}
