//! Where the surface opened, as sites along the mold (docs/drying.md, "Sites"): the air-entry
//! sites (entries through a throat between two particles, merged along the surface), every gap
//! and deep gap of the opening profile with the row it first appeared in, and the separation of
//! the surface band from each side face.

use super::*;
use crate::cracks::opening::GAP_SEPARATION;
use crate::cracks::{Gap, Opening};

/// Entries or gaps closer than this many largest diameters along the surface are one site (the
/// distance two gaps of one opening profile keep, `cracks::opening::GAP_SEPARATION`).
pub const SITE_SEPARATION: f64 = GAP_SEPARATION;

/// One air-entry site: the first entry there and how many entries it gathered.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EntrySite {
    /// x of the first entry, m.
    pub x: f64,
    /// Entry pressure of the first entry (`EntryEvent::pressure`), Pa.
    pub pressure: f64,
    pub step: u64,
    /// Index of the first entry in the run's entries.
    pub first_entry: usize,
    /// Entries merged into the site.
    pub entries: u32,
}

/// The surface band first separated from a side face by more than the row's gap threshold.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FaceSeparation {
    /// Pressure of the row, Pa.
    pub pressure: f64,
    pub step: u64,
    /// The separation and the threshold it exceeded, m.
    pub opening: f64,
    pub threshold: f64,
}

/// The index of the site nearest to `x` within `distance` (m), if any; the first on ties.
fn nearest_site(xs: impl Iterator<Item = f64>, x: f64, distance: f64) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for (k, site) in xs.enumerate() {
        let d = (site - x).abs();
        let closer = match best {
            Some((_, b)) => d < b,
            None => true,
        };
        if d < distance && closer {
            best = Some((k, d));
        }
    }
    best.map(|(k, _)| k)
}

/// The air-entry sites of `entries` in the order they happened: an entry through a throat
/// between two particles joins the nearest site within `distance` (m) of its x, else opens a
/// new one. Entries through a face or rim throat are not sites (they are not air entries).
pub fn entry_sites(entries: &[Entry], distance: f64) -> Vec<EntrySite> {
    let mut sites: Vec<EntrySite> = Vec::new();
    for (index, e) in entries.iter().enumerate() {
        if e.initial_gap.is_none() {
            continue;
        }
        let x = e.event.position.x;
        match nearest_site(sites.iter().map(|s| s.x), x, distance) {
            Some(k) => sites[k].entries += 1,
            None => sites.push(EntrySite {
                x,
                pressure: e.event.pressure,
                step: e.step,
                first_entry: index,
                entries: 1,
            }),
        }
    }
    sites
}

/// Adds each gap of a row that lies farther than `distance` (m) from every known site as a
/// new site, in the row's order (by x).
pub(super) fn add_gap_sites<'a>(
    sites: &mut Vec<GapEvent>,
    gaps: impl Iterator<Item = &'a Gap>,
    distance: f64,
    (pressure, step): (f64, u64),
) {
    for g in gaps {
        if nearest_site(sites.iter().map(|s| s.x), g.x, distance).is_none() {
            sites.push(GapEvent {
                pressure,
                step,
                x: g.x,
                opening: g.opening,
                deep_opening: g.deep_opening,
            });
        }
    }
}

/// The first row's event among `sites` (the widest gap of the earliest row), as the first
/// gap and first deep gap have always been defined.
pub(super) fn first_of_sites(sites: &[GapEvent]) -> Option<&GapEvent> {
    let step = sites.first()?.step;
    sites.iter().take_while(|s| s.step == step).max_by(|a, b| a.opening.total_cmp(&b.opening))
}

/// The first row at which the band's separation from each side face (left, right) exceeds
/// that row's gap threshold; later rows change nothing.
pub(super) fn note_face_separations(
    separations: &mut [Option<FaceSeparation>; 2],
    opening: &Opening,
    (pressure, step): (f64, u64),
) {
    for (side, opened) in [opening.left_face, opening.right_face].into_iter().enumerate() {
        if separations[side].is_none() && opened > opening.threshold {
            separations[side] = Some(FaceSeparation {
                pressure,
                step,
                opening: opened,
                threshold: opening.threshold,
            });
        }
    }
}

impl DryingRun {
    /// The gap sites, the deep-gap sites and the face separations of a row's opening profile.
    pub(super) fn note_sites(&mut self, opening: &Opening) {
        let at = (self.pressure, self.steps());
        let distance = SITE_SEPARATION * self.d_max;
        add_gap_sites(&mut self.gap_sites, opening.gaps.iter(), distance, at);
        add_gap_sites(
            &mut self.deep_gap_sites,
            opening.gaps.iter().filter(|g| g.deep),
            distance,
            at,
        );
        note_face_separations(&mut self.face_separations, opening, at);
    }

    /// The air-entry sites so far (`entry_sites` over the run's entries).
    pub fn entry_sites(&self) -> Vec<EntrySite> {
        entry_sites(&self.entries, SITE_SEPARATION * self.d_max)
    }
    /// Every gap site so far, in the order they opened (docs/drying.md, "Sites").
    pub fn gap_sites(&self) -> &[GapEvent] {
        &self.gap_sites
    }
    /// Every deep-gap site so far, in the order they opened.
    pub fn deep_gap_sites(&self) -> &[GapEvent] {
        &self.deep_gap_sites
    }
    /// The first separation from the left and from the right face.
    pub fn face_separations(&self) -> [Option<FaceSeparation>; 2] {
        self.face_separations
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entry(x: f64, pressure: f64, step: u64, particles: bool) -> Entry {
        let throat = match particles {
            true => [Solid::Particle(0), Solid::Particle(1)],
            false => [Solid::LeftFace, Solid::Particle(1)],
        };
        Entry {
            event: EntryEvent { throat, position: V2::new(x, 1e-4), pressure },
            step_pressure: pressure,
            step,
            initial_gap: particles.then_some(1e-6),
        }
    }

    fn gap(x: f64, opening: f64, deep: bool) -> Gap {
        Gap { x, opening, deep_opening: opening, deep, broken_bonds: 0 }
    }

    #[test]
    fn entries_within_the_distance_of_a_site_join_it_and_face_throats_are_no_sites() {
        let entries = [
            entry(1.0e-3, 30e3, 10, true),
            entry(1.05e-3, 31e3, 11, true), // 50 um from the first: joins it
            entry(0.5e-3, 32e3, 12, false), // a face throat: no site
            entry(1.2e-3, 33e3, 13, true),  // 200 um: a new site
            entry(1.14e-3, 34e3, 14, true), // nearer the second site (60 um) than the first
        ];
        let sites = entry_sites(&entries, 64e-6 * 2.0);
        assert_eq!(sites.len(), 2, "{sites:?}");
        assert_eq!((sites[0].x, sites[0].pressure, sites[0].entries), (1.0e-3, 30e3, 2));
        assert_eq!((sites[1].x, sites[1].pressure, sites[1].step), (1.2e-3, 33e3, 13));
        assert_eq!((sites[1].first_entry, sites[1].entries), (3, 2));
    }

    #[test]
    fn a_gap_opens_a_site_only_away_from_every_known_site_and_the_first_is_the_widest() {
        let mut sites = Vec::new();
        let row = [gap(1e-3, 2e-6, false), gap(2e-3, 5e-6, true)];
        add_gap_sites(&mut sites, row.iter(), 1e-4, (10e3, 100));
        // The next row: both gaps drifted a little, a third appeared.
        let row = [gap(1.05e-3, 3e-6, false), gap(1.98e-3, 6e-6, true), gap(3e-3, 9e-6, false)];
        add_gap_sites(&mut sites, row.iter(), 1e-4, (12e3, 120));
        let xs: Vec<f64> = sites.iter().map(|s| s.x).collect();
        assert_eq!(xs, vec![1e-3, 2e-3, 3e-3]);
        assert_eq!(sites[2].pressure, 12e3);
        let first = first_of_sites(&sites).unwrap();
        assert_eq!((first.x, first.pressure), (2e-3, 10e3), "the earliest row's widest");
        assert!(first_of_sites(&[]).is_none());
    }

    #[test]
    fn a_face_separates_at_the_first_row_above_its_threshold_and_nan_never_does() {
        let opening = |left: f64, right: f64, threshold: f64| Opening {
            cuts: vec![],
            delta: vec![],
            deep_delta: vec![],
            left_face: left,
            right_face: right,
            noise: 0.0,
            threshold,
            gaps: vec![],
        };
        let mut faces = [None; 2];
        note_face_separations(&mut faces, &opening(1e-6, f64::NAN, 2e-6), (10e3, 1));
        assert_eq!(faces, [None, None]);
        note_face_separations(&mut faces, &opening(3e-6, 1e-6, 2e-6), (20e3, 2));
        note_face_separations(&mut faces, &opening(5e-6, 4e-6, 3e-6), (30e3, 3));
        let expected = FaceSeparation { pressure: 20e3, step: 2, opening: 3e-6, threshold: 2e-6 };
        assert_eq!(faces[0], Some(expected), "the first row above the threshold, kept");
        assert_eq!(faces[1].map(|f| (f.pressure, f.opening)), Some((30e3, 4e-6)));
    }
}
