//! A scene run in a restart file (`crate::restart`, docs/restart.md): a header with the scene's
//! fingerprint and the caller's note, then the stage it was in, the relaxation's state or the
//! drying run's.

use super::{SceneRun, Stage};
use crate::drying::{
    drying_engine_at, peek_relaxed_positions, read_header, read_relaxing, write_header,
    write_relaxing, DryingRun, RestartHeader, STAGE_DRYING, STAGE_RELAXING,
};
use crate::error::{Error, Result};
use crate::restart::{Reader, Writer};

impl SceneRun {
    /// The complete dynamic state as the bytes of a restart file, with `note` (the caller's
    /// record of the results written so far) inside. Take the rows, snapshots and frames first.
    pub fn checkpoint(&self, note: &str) -> Result<Vec<u8>> {
        let mut w = Writer::new();
        let header = |stage| RestartHeader {
            fingerprint: self.fingerprint,
            note: note.as_bytes().to_vec(),
            stage,
        };
        match &self.stage {
            Stage::Relaxing { engine, relaxation, pending } => {
                if pending.is_some() {
                    return Err(Error::order(
                        "checkpoint",
                        "call relax() first to continue the restored relaxation",
                    ));
                }
                write_header(&mut w, &header(STAGE_RELAXING));
                write_relaxing(&mut w, engine, relaxation.as_ref());
            }
            Stage::Drying(run) => {
                write_header(&mut w, &header(STAGE_DRYING));
                run.write_state(&mut w)?;
            }
            Stage::Empty => return Err(Error::order("checkpoint", "invalid state")),
        }
        Ok(w.finish())
    }

    /// Puts this freshly built run (same scene and settings) into the state of a restart file
    /// written by [`SceneRun::checkpoint`]; returns its note. A damaged file or one of another
    /// scene is refused (`InvalidInput` on "restart").
    pub fn restore(&mut self, data: &[u8]) -> Result<String> {
        let not_fresh =
            || Error::order("restore", "only a run that has not started can be restored");
        let Stage::Relaxing { engine: relaxing, relaxation, pending } = &mut self.stage else {
            return Err(not_fresh());
        };
        if relaxation.is_some() || pending.is_some() || relaxing.stats().steps > 0 {
            return Err(not_fresh());
        }
        let mut r = Reader::open(data)?;
        let header = read_header(&mut r)?;
        if header.fingerprint != self.fingerprint {
            return Err(Error::invalid(
                "restart",
                "the file belongs to another scene or other settings (the specimen, material or an option differs)",
            ));
        }
        let note = String::from_utf8(header.note)
            .map_err(|_| Error::invalid("restart", "inconsistent: the note is not text"))?;
        if header.stage != STAGE_DRYING {
            *pending = read_relaxing(&mut r, relaxing)?;
            return Ok(note);
        }
        if self.options.solver.implicit().is_some() {
            return Err(Error::invalid(
                "restart",
                "the implicit scheme cannot resume from a restart file",
            ));
        }
        let relaxed = peek_relaxed_positions(&r)?;
        if relaxed.len() != self.radii.len() {
            return Err(Error::invalid("restart", "inconsistent: particle counts differ"));
        }
        let engine =
            drying_engine_at(relaxing, &relaxed, &self.material, self.options.engine.clone())?;
        let mut run = DryingRun::new(engine, &self.material, self.options.drying.clone())?;
        run.read_state(&mut r)?;
        r.end()?;
        run.set_movie_every(self.options.movie_every)?;
        self.stage = Stage::Drying(Box::new(run));
        Ok(note)
    }
}
