//! The scene runner: chunks change no number, a restart file continues bit for bit, options are
//! checked before any work, calls out of order are refused.

use super::*;
use crate::drying::{DryingOptions, FrontUpdate};
use crate::forces::capillary::CapillaryModel;
use crate::solver::relax::{RelaxMethod, RelaxOutcome};
use crate::solver::scenes::random_packing;

struct Packing {
    positions: Vec<V2>,
    radii: Vec<f64>,
    width: f64,
    options: SceneOptions,
}

fn packing() -> Packing {
    let p = random_packing(0.12e-3, 0.08e-3, 20e-6, 4e-6, 24e-6, 0.4, 0.5e-6, 5).unwrap();
    let mut options = SceneOptions::default();
    options.engine.threads = Some(1);
    // A relaxation of 2600 steps: over a chunk boundary, whatever its tolerances would say.
    options.relaxation.stop.max_steps = 2600;
    options.relaxation.stop.force_tolerance = 1e-30;
    options.drying = DryingOptions {
        rate: 1e10,
        p_max: 40e3,
        front_update: FrontUpdate::EveryKSteps(3),
        capillary: CapillaryModel::Balanced,
        curve_every: 1e3,
        record_at: vec![10e3],
        height: p.height,
        film: 20e-6,
        ..DryingOptions::default()
    };
    Packing { positions: p.positions, radii: p.radii, width: p.width, options }
}

fn new_run(p: &Packing) -> SceneRun {
    SceneRun::new(&p.positions, &p.radii, p.width, &Material::fly_ash(), p.options.clone()).unwrap()
}

/// Relaxes with `budget` steps a call, then dries in chunks of `chunk`: the rows and the final
/// positions.
fn rows_in_chunks(p: &Packing, budget: u64, chunk: u64) -> (String, Vec<V2>) {
    let mut run = new_run(p);
    while run.relax(budget, |_| Ok::<(), Error>(())).unwrap().is_none() {}
    run.start_drying().unwrap();
    let mut rows = Vec::new();
    while !run.advance(chunk).unwrap() {
        rows.extend(run.drying_mut().unwrap().take_rows());
    }
    rows.extend(run.drying_mut().unwrap().take_rows());
    (format!("{rows:?}"), run.drying().unwrap().current_positions())
}

#[test]
fn chunks_change_no_number() {
    let p = packing();
    let mut whole = new_run(&p);
    let mut rows = Vec::new();
    let report = whole
        .run(u64::MAX, |run| {
            rows.extend(run.drying_mut().unwrap().take_rows());
            Ok::<(), Error>(())
        })
        .unwrap()
        .unwrap();
    assert_eq!((report.outcome, report.steps), (RelaxOutcome::StepLimit, 2600));
    let whole = (format!("{rows:?}"), whole.drying().unwrap().current_positions());
    assert!(rows.len() > 10);
    assert_eq!(rows_in_chunks(&p, 700, 37), whole);
    assert_eq!(rows_in_chunks(&p, u64::MAX, 1000), whole);
}

#[test]
fn the_relaxation_reports_both_criteria_between_chunks() {
    let mut p = packing();
    p.options.relaxation.stop.displacement_tolerance = 1e-30;
    p.options.relaxation.stop.max_steps = 5000;
    let mut run = new_run(&p);
    let mut seen = Vec::new();
    let report = run
        .relax(u64::MAX, |progress| {
            seen.push(*progress);
            Ok::<(), Error>(())
        })
        .unwrap()
        .unwrap();
    assert_eq!(report.outcome, RelaxOutcome::StepLimit);
    assert_eq!(seen.iter().map(|s| s.steps).collect::<Vec<_>>(), [2000, 4000]);
    for s in &seen {
        assert_eq!(
            (s.max_steps, s.displacement_tolerance, s.force_tolerance),
            (5000, 1e-30, 1e-30)
        );
        assert!(s.displacement > 0.0 && s.force_ratio > 0.0);
    }
    // An error from `between` stops there; the next call continues the same relaxation.
    let mut run = new_run(&p);
    let stopped = run.relax(u64::MAX, |_| Err(Error::Interrupted { step: 0 }));
    assert_eq!(stopped, Err(Error::Interrupted { step: 0 }));
    assert_eq!(run.relax_progress().unwrap().steps, 2000);
    let rest = run.relax(u64::MAX, |_| Ok::<(), Error>(())).unwrap().unwrap();
    assert_eq!(rest, report);
}

#[test]
fn a_restored_run_continues_bit_for_bit() {
    let p = packing();
    let (expected, positions) = rows_in_chunks(&p, u64::MAX, 500);
    // Saved during the relaxation, and again during the drying.
    let mut a = new_run(&p);
    assert!(a.relax(1500, |_| Ok::<(), Error>(())).unwrap().is_none());
    let relaxing = a.checkpoint("one").unwrap();
    let mut b = new_run(&p);
    assert_eq!(b.restore(&relaxing).unwrap(), "one");
    while b.relax(u64::MAX, |_| Ok::<(), Error>(())).unwrap().is_none() {}
    b.start_drying().unwrap();
    let mut rows = Vec::new();
    b.advance(300).unwrap();
    rows.extend(b.drying_mut().unwrap().take_rows());
    b.drying_mut().unwrap().take_snapshots();
    b.drying_mut().unwrap().take_frames();
    let drying = b.checkpoint("two").unwrap();
    let mut c = new_run(&p);
    assert_eq!(c.restore(&drying).unwrap(), "two");
    assert_eq!(c.stage(), StageName::Drying);
    while !c.advance(500).unwrap() {
        rows.extend(c.drying_mut().unwrap().take_rows());
    }
    rows.extend(c.drying_mut().unwrap().take_rows());
    assert_eq!(format!("{rows:?}"), expected);
    assert_eq!(c.drying().unwrap().current_positions(), positions);
    // Another scene's file is refused, naming the restart.
    let mut other = packing();
    other.options.drying.p_max = 50e3;
    let err = new_run(&other).restore(&drying).unwrap_err();
    assert!(err.to_string().starts_with("restart:"), "{err}");
}

#[test]
fn options_are_checked_before_any_work_and_name_the_parameter() {
    let p = packing();
    let fails = |change: &dyn Fn(&mut SceneOptions)| {
        let mut o = p.options.clone();
        change(&mut o);
        let r = SceneRun::new(&p.positions, &p.radii, p.width, &Material::fly_ash(), o);
        r.err().expect("accepted").to_string()
    };
    assert!(fails(&|o| o.movie_every = Some(0.0)).starts_with("movie_every:"));
    assert!(fails(&|o| o.relaxation.beta = 1.5).starts_with("relax_beta:"));
    assert!(fails(&|o| o.relaxation.damping = -1.0).starts_with("relax_damping:"));
    assert!(fails(&|o| o.relaxation.stop.max_steps = 0).starts_with("max_steps:"));
    assert!(fails(&|o| o.drying.p_max = 0.0).starts_with("drying.p_max:"));
    assert!(fails(&|o| o.engine.beta = 0.0).starts_with("beta:"));
    let bad = crate::solver::implicit::ImplicitOptions { increment: -1.0, ..Default::default() };
    assert!(fails(&|o| o.solver = Solver::Implicit(bad)).starts_with("implicit.increment:"));
    let empty = SceneRun::new(&[], &[], p.width, &Material::fly_ash(), p.options.clone());
    let empty = empty.err().unwrap().to_string();
    assert!(empty.starts_with("positions:"), "{empty}");
    assert!("nope".parse::<Solver>().unwrap_err().to_string().starts_with("solver:"));
    assert!(front_update("often", 1, 1.0).unwrap_err().to_string().starts_with("front.update:"));
    assert!(control("wind", 1.0).unwrap_err().to_string().starts_with("drying.control:"));
    assert_eq!("fire".parse::<RelaxMethod>().unwrap().name(), "fire");
}

#[test]
fn calls_out_of_order_are_refused() {
    let p = packing();
    let mut run = new_run(&p);
    assert!(matches!(run.advance(10), Err(Error::Order { .. })));
    run.start_drying().unwrap();
    assert!(matches!(run.start_drying(), Err(Error::Order { .. })));
    assert!(matches!(run.relax(10, |_| Ok::<(), Error>(())), Err(Error::Order { .. })));
    let mut w = new_run(&p);
    w.relax(10, |_| Ok::<(), Error>(())).unwrap();
    assert!(matches!(w.restore(&[]), Err(Error::Order { .. })));
}
