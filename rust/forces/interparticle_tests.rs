//! Tests of the force law (Eqs. 2-5): hand-computed values, continuity, derivatives, the
//! potential, the cutoff and taper, and the input checks.

use super::*;
use proptest::prelude::*;

fn fly() -> Material {
    Material::fly_ash()
}
fn cement() -> Material {
    Material::cement_paste()
}
/// `m` with the law in closed form: for the tests of the formulas themselves.
fn exact(m: Material) -> Material {
    Material { force_evaluation: ForceEvaluation::Exact, ..m }
}
/// `m` with the law from its table.
fn table(m: Material) -> Material {
    Material { force_evaluation: ForceEvaluation::Table, ..m }
}
fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
}
fn error_of(m: Material) -> (String, String) {
    match InterparticleLaw::new(&m) {
        Err(Error::InvalidInput { parameter, message }) => (parameter, message),
        other => panic!("expected an input error, got {other:?}"),
    }
}

// Reference values below were computed independently with mpmath (30 digits) from the
// formulas of Eqs. 2 and 3 as printed in the paper, with CODATA 2022 constants.
#[test]
fn debye_length_of_the_presets_matches_eq3() {
    assert!(rel(fly().debye_length(), 3.048_928_901_336_066e-9) < 1e-12);
    assert!(rel(cement().debye_length(), 9.641_559_752_136_762e-10) < 1e-12);
}

#[test]
fn debye_length_scales_with_concentration_and_valence() {
    let base = fly();
    let quadrupled = Material { electrolyte_concentration: 40.0, ..fly() };
    assert!(rel(quadrupled.debye_length(), 0.5 * base.debye_length()) < 1e-14);
    let divalent = Material { valence: 2.0, ..fly() };
    assert!(rel(divalent.debye_length(), 0.5 * base.debye_length()) < 1e-14);
}

#[test]
fn eq2_and_eq3_match_hand_computed_values() {
    let (a, r) = (1e-8, 1e-6);
    let (fv, dv) = vdw(a, r, 1e-20);
    assert!(rel(fv, 8.333_333_333_333_333e-12) < 1e-14);
    assert!(rel(dv, -2.0 * 8.333_333_333_333_333e-12 / a) < 1e-14);
    assert!(rel(electrostatic_prefactor(&fly()), 9.146_094_558_433_011e-4) < 1e-12);
    let law = InterparticleLaw::new(&fly()).unwrap();
    assert!(rel(law.electrostatic_3d(a, r).0, -3.317_224_175_620_828_4e-11) < 1e-12);
    let law = InterparticleLaw::new(&cement()).unwrap();
    assert!(rel(law.vdw_3d(a, r).0, 1.333_333_333_333_333_3e-11) < 1e-14);
    assert!(rel(law.electrostatic_3d(a, r).0, -1.303_718_763_402_569_3e-13) < 1e-11);
}

#[test]
fn electrostatic_is_half_the_prefactor_at_contact_and_a_quarter_at_delta_ln3() {
    let (c, d, r) = (2.0, 3e-9, 5e-6);
    assert!(rel(electrostatic(0.0, r, c, d).0, -0.5 * c * r) < 1e-15);
    assert!(rel(electrostatic(d * 3.0_f64.ln(), r, c, d).0, -0.25 * c * r) < 1e-14);
    // slope C R x/(delta (1+x)^2) with x = 1/3: C R (3/16) / delta
    assert!(rel(electrostatic(d * 3.0_f64.ln(), r, c, d).1, c * r * 3.0 / 16.0 / d) < 1e-14);
}

#[test]
fn equilibrium_distance_3d_of_the_presets() {
    assert!(rel(equilibrium_distance_3d(&fly()).unwrap(), 1.784_857_028_613_755e-8) < 1e-11);
    assert!(rel(equilibrium_distance_3d(&cement()).unwrap(), 3.473_041_069_858_372_3e-9) < 1e-11);
}

#[test]
fn equilibrium_3d_is_the_outer_zero_and_independent_of_radii() {
    for m in [fly(), cement()] {
        let a0 = equilibrium_distance_3d(&m).unwrap();
        let (c, d) = (electrostatic_prefactor(&m), m.debye_length());
        for r in [1e-6, 3.7e-6, 1e-5, 6.4e-5] {
            let peak = r * 1.1e-6_f64.max(1.0);
            let (f, df) = resultant_3d(a0, r, m.hamaker, c, d);
            assert!(f.abs() < 1e-12 * peak, "F(a0) = {f} for R = {r}");
            assert!(df > 0.0, "repulsive below, attractive above");
            assert!(resultant_3d(a0 * (1.0 - 1e-6), r, m.hamaker, c, d).0 < 0.0);
            assert!(resultant_3d(a0 * (1.0 + 1e-6), r, m.hamaker, c, d).0 > 0.0);
        }
    }
}

#[test]
fn zero_force_at_the_2d_equilibrium_distance_for_any_radius_and_mapping() {
    for mapping in [Mapping::Scale, Mapping::Shift] {
        for a0 in [1.5e-6, 3.0e-6] {
            let law =
                InterparticleLaw::new(&Material { mapping, equilibrium_distance: a0, ..fly() })
                    .unwrap();
            for r in [1e-6, 2e-6, 1e-5, 3.2e-5] {
                let (f, df) = law.force(a0, r);
                // |F| against the force change over a relative gap change of 1e-9
                assert!(f.abs() <= 1e-9 * df * a0, "F(a0_2D) = {f} for R = {r}, {mapping:?}");
                assert!(law.force(a0 * (1.0 - 1e-6), r).0 < 0.0);
                assert!(law.force(a0 * (1.0 + 1e-6), r).0 > 0.0);
            }
        }
    }
}

#[test]
fn value_and_slope_are_continuous_at_the_transition() {
    let cases = [
        (Mapping::Scale, None),
        (Mapping::Scale, Some(1.2 * 1.5e-6)),
        (Mapping::Scale, Some(0.9 * 1.5e-6)),
        (Mapping::Shift, None),
        (Mapping::Shift, Some(1.5e-6 + 3e-9)),
    ];
    {
        for (mapping, transition) in cases {
            let m = Material { mapping, transition_distance: transition, ..fly() };
            let law = InterparticleLaw::new(&m).unwrap();
            let at = law.transition();
            for r in [1e-6, 1e-5, 6.4e-5] {
                let (fp, dp) = law.parabola(at, r);
                let (fm, dm) = law.mapped(at, r);
                // at the equilibrium distance F = 0: compare against the slope scale there
                let scale = fm.abs().max(dm * at);
                assert!((fp - fm).abs() <= 1e-9 * scale, "value {fp} vs {fm}");
                assert!(rel(dp, dm) < 1e-9, "slope {dp} vs {dm}");
                // and the assembled law one float below the point
                let below = law.force(f64::from_bits(at.to_bits() - 1), r);
                assert!((below.0 - fm).abs() <= 1e-9 * scale);
            }
        }
    }
}

#[test]
fn parabola_vertex_from_eq5_conditions() {
    let law = InterparticleLaw::new(&fly()).unwrap();
    let r = 1e-5;
    let (ft, dft) = law.mapped(law.transition(), r);
    let (a_ps, f_ps) = law.parabola_vertex(r);
    assert!(rel(a_ps, law.transition() + dft / (2.0 * law.f_p())) < 1e-14);
    assert!((f_ps - (ft + dft * dft / (4.0 * law.f_p()))).abs() < 1e-12 * f_ps.abs());
    // the vertex is the parabola's maximum: zero slope there
    let (f_top, slope_top) = law.parabola(a_ps, r);
    assert!(slope_top.abs() < 1e-6 * dft && rel(f_top, f_ps) < 1e-9);
}

#[test]
fn scale_and_shift_mappings_follow_their_definitions() {
    let scale = InterparticleLaw::new(&exact(fly())).unwrap();
    let shift =
        InterparticleLaw::new(&exact(Material { mapping: Mapping::Shift, ..fly() })).unwrap();
    let m = fly();
    let (c, d) = (electrostatic_prefactor(&m), m.debye_length());
    let a03 = equilibrium_distance_3d(&m).unwrap();
    let a02 = m.equilibrium_distance;
    let r = 7e-6;
    for a in [1.6e-6, 2.0e-6, 3.3e-6, 5.9e-6] {
        let (f3, d3) = resultant_3d(a * a03 / a02, r, m.hamaker, c, d);
        let (f2, d2) = scale.force(a, r);
        assert!(rel(f2, f3) < 1e-12 && rel(d2, d3 * a03 / a02) < 1e-12);
        let (f3, d3) = resultant_3d(a - (a02 - a03), r, m.hamaker, c, d);
        let (f2, d2) = shift.force(a, r);
        assert!(rel(f2, f3) < 1e-12 && rel(d2, d3) < 1e-12);
    }
}

/// The table against the closed form, densely between the transition and the cutoff (far more
/// points than the build checks): the force within 2x the build's tolerance of the law's terms,
/// the slope within 1e-8 of their scale, and the exact evaluation holding no table at all.
#[test]
fn the_table_matches_the_exact_law_to_its_bound_over_the_whole_mapped_range() {
    use crate::forces::law_table::TABLE_TOLERANCE;
    let materials = [
        fly(),
        cement(),
        Material { mapping: Mapping::Shift, ..fly() },
        Material { cutoff_taper: 2.0e-6, ..fly() },
        Material { transition_distance: Some(1.2e-6), ..cement() },
    ];
    for m in materials {
        assert!(InterparticleLaw::new(&m).unwrap().table().is_none(), "the default is exact");
        let law = InterparticleLaw::new(&table(m.clone())).unwrap();
        let table = law.table().expect("a table was asked for");
        assert!(table.value_error() <= TABLE_TOLERANCE, "{m:?}: {:e}", table.value_error());
        let (lo, hi) = (law.transition(), law.cutoff());
        let n = 100_000;
        let (mut worst_value, mut worst_slope) = (0.0_f64, 0.0_f64);
        for i in 0..n {
            let a = lo + (hi - lo) * (i as f64 + 0.37) / n as f64;
            let b = law.to_3d_gap(a);
            let reference = law.exact_sample(b);
            for r in [1e-6, 1.6e-5] {
                let (f, df) = law.mapped(a, r);
                let (fe, dfe) = law.mapped_exact(a, r);
                worst_value = worst_value.max((f - fe).abs() / (r * reference.scale));
                let slope_scale = r * reference.scale / b * law.gap_scale;
                worst_slope = worst_slope.max((df - dfe).abs() / slope_scale);
            }
        }
        eprintln!(
            "{} segments: force error {worst_value:.2e} (build {:.2e}), slope error {worst_slope:.2e}",
            table.segments(),
            table.value_error(),
        );
        assert!(worst_value <= 2.0 * TABLE_TOLERANCE, "{m:?}: force error {worst_value:e}");
        assert!(worst_slope <= 1e-8, "{m:?}: slope error {worst_slope:e}");
    }
}

#[test]
fn the_evaluation_choice_parses_its_names_and_rejects_others_naming_itself() {
    for e in ForceEvaluation::ALL {
        assert_eq!(ForceEvaluation::parse(e.name()).unwrap(), e);
    }
    let message = ForceEvaluation::parse("fast").unwrap_err().to_string();
    assert!(message.starts_with("force_evaluation"), "{message}");
}

fn central_difference(law: &InterparticleLaw, a: f64, r: f64, h: f64) -> f64 {
    (law.force(a + h, r).0 - law.force(a - h, r).0) / (2.0 * h)
}

fn check_derivative_everywhere(m: Material) {
    let law = InterparticleLaw::new(&m).unwrap();
    let kinks = [law.transition(), law.taper_start(), law.cutoff()];
    for r in [1e-6, 1e-5, 5e-5] {
        let lo = -2.0 * r;
        let hi = 1.2 * law.cutoff();
        let n = 4000;
        for i in 0..=n {
            let a = lo + (hi - lo) * i as f64 / n as f64;
            let h = 1e-3 * law.debye_length();
            if kinks.iter().any(|k| (a - k).abs() < 2.0 * h) {
                continue;
            }
            let (_, df) = law.force(a, r);
            let fd = central_difference(&law, a, r, h);
            let scale = df.abs().max(1e-6 * law.force(law.transition() * 0.5, r).1.abs());
            assert!((df - fd).abs() <= 1e-5 * scale, "a = {a}, R = {r}: dF/da {df} vs FD {fd}");
        }
    }
}

#[test]
fn derivative_matches_finite_differences_over_the_whole_range() {
    check_derivative_everywhere(fly());
    check_derivative_everywhere(cement());
    check_derivative_everywhere(Material { mapping: Mapping::Shift, ..fly() });
    check_derivative_everywhere(Material { cutoff_taper: 2.0e-6, ..fly() });
    check_derivative_everywhere(Material { f_p: 1e9, ..cement() });
}

#[test]
fn potential_derivative_is_the_force_and_vanishes_at_the_cutoff() {
    for m in [
        fly(),
        cement(),
        Material { cutoff_taper: 3.0e-6, ..fly() },
        Material { mapping: Mapping::Shift, ..fly() },
    ] {
        let law = InterparticleLaw::new(&m).unwrap();
        let r = 1e-5;
        let h = 1e-3 * law.debye_length();
        let kinks = [law.transition(), law.taper_start(), law.cutoff()];
        for i in 0..=400 {
            let a = -r + (1.1 * law.cutoff() + r) * i as f64 / 400.0;
            if kinks.iter().any(|k| (a - k).abs() < 2.0 * h) {
                continue;
            }
            let fd = (law.potential(a + h, r) - law.potential(a - h, r)) / (2.0 * h);
            let f = law.force(a, r).0;
            let scale = f.abs().max(law.force(law.transition(), r).1 * h);
            assert!((fd - f).abs() <= 1e-5 * scale, "a = {a}: dU/da {fd} vs F {f}");
        }
        assert_eq!(law.potential(law.cutoff(), r), 0.0);
        let just_below = law.potential(law.cutoff() * (1.0 - 1e-9), r);
        assert!(
            just_below.abs() <= law.force(law.cutoff() * 0.99, r).0.abs() * law.cutoff() * 2e-9
        );
        // continuous across the transition
        let t = law.transition();
        let jump = law.potential(t * (1.0 + 1e-12), r) - law.potential(t * (1.0 - 1e-12), r);
        assert!(jump.abs() <= 1e-9 * law.potential(0.0, r).abs());
    }
}

#[test]
fn hard_cutoff_is_zero_from_the_cutoff_on() {
    let law = InterparticleLaw::new(&fly()).unwrap();
    assert_eq!(law.cutoff(), 4.0 * 1.5e-6);
    assert_eq!(law.force(law.cutoff(), 1e-5), (0.0, 0.0));
    assert_eq!(law.force(1.0, 1e-5), (0.0, 0.0));
    assert!(law.force(law.cutoff() * (1.0 - 1e-12), 1e-5).0 > 0.0);
}

#[test]
fn taper_brings_the_force_smoothly_to_zero_and_leaves_the_rest_alone() {
    let hard = InterparticleLaw::new(&fly()).unwrap();
    let soft = InterparticleLaw::new(&Material { cutoff_taper: 2.0e-6, ..fly() }).unwrap();
    let r = 1e-5;
    let (f, df) = soft.force(soft.cutoff() * (1.0 - 1e-9), r);
    assert!(
        f.abs() < 1e-15 * hard.force(2e-6, r).0.max(1.0)
            && df.abs() < 1e-6 * hard.force(4e-6, r).1.abs()
    );
    for a in [-1e-6, 0.0, 1.0e-6, 1.5e-6, 2.0e-6, 3.9e-6] {
        assert_eq!(soft.force(a, r), hard.force(a, r));
    }
    let start = soft.taper_start();
    let below = soft.force(start * (1.0 - 1e-12), r);
    let above = soft.force(start * (1.0 + 1e-12), r);
    assert!(rel(above.0, below.0) < 1e-9 && rel(above.1, below.1) < 1e-6);
}

#[test]
fn overlap_and_coincident_centres_give_finite_growing_repulsion() {
    let law = InterparticleLaw::new(&fly()).unwrap();
    let (r1, r2) = (2e-6, 3.2e-5);
    let mut previous = law.pair(law.transition(), r1, r2).0;
    for i in 1..=100 {
        let a = law.transition() - (law.transition() + r1 + r2) * i as f64 / 100.0;
        let (f, df) = law.pair(a, r1, r2);
        assert!(f.is_finite() && df.is_finite());
        assert!(f < previous, "repulsion must grow as the gap closes");
        assert!(df > 0.0);
        previous = f;
    }
    // coincident centres: a = -(r1 + r2); the same answer every time
    assert_eq!(law.pair(-(r1 + r2), r1, r2), law.pair(-(r1 + r2), r1, r2));
    assert!(law.face(-2e-6, 2e-6).0 < 0.0);
    let (f, df) = law.pair(f64::NAN, r1, r2);
    assert!(f.is_nan() && df.is_nan(), "a NaN gap must not pass as a zero force");
}

#[test]
fn pair_law_is_symmetric_and_face_is_the_infinite_partner_limit() {
    let law = InterparticleLaw::new(&cement()).unwrap();
    for a in [-1e-6, 0.5e-6, 1.5e-6, 2.0e-6, 4.0e-6] {
        let (r1, r2) = (3.1e-6, 1.7e-5);
        // Newton's third law: both particles see the same magnitude along the centre line
        assert_eq!(law.pair(a, r1, r2), law.pair(a, r2, r1));
        let face = law.face(a, r1);
        let far = law.pair(a, r1, 1e12 * r1);
        assert!(rel(face.0, far.0) < 1e-9 && rel(face.1, far.1) < 1e-9);
        assert_eq!(face, law.force(a, 2.0 * r1));
    }
}

#[test]
fn every_rejected_input_names_its_parameter() {
    let cases: Vec<(Material, &str, &str)> = vec![
        (Material { hamaker: 0.0, ..fly() }, "hamaker", "> 0 J"),
        (Material { hamaker: f64::NAN, ..fly() }, "hamaker", "> 0 J"),
        (Material { zeta: 0.0, ..fly() }, "zeta", "non-zero"),
        (Material { zeta: f64::INFINITY, ..fly() }, "zeta", "finite"),
        (Material { zeta: 0.005, ..fly() }, "zeta", "too small"),
        (
            Material { electrolyte_concentration: -1.0, ..fly() },
            "electrolyte_concentration",
            "mol/m^3",
        ),
        (Material { valence: 0.0, ..fly() }, "valence", "> 0"),
        (Material { permittivity: -80.0, ..fly() }, "permittivity", "> 0"),
        (Material { temperature: 0.0, ..fly() }, "temperature", "> 0 K"),
        (Material { density_solid: 0.0, ..fly() }, "density_solid", "kg/m^3"),
        (Material { density_water: f64::NAN, ..fly() }, "density_water", "kg/m^3"),
        (Material { surface_tension: 0.0, ..fly() }, "surface_tension", "N/m"),
        (Material { gravity: -9.81, ..fly() }, "gravity", ">= 0 m/s^2"),
        (Material { f_p: 0.0, ..fly() }, "f_p", "N/m^2"),
        (Material { equilibrium_distance: 0.0, ..fly() }, "equilibrium_distance", "> 0 m"),
        (Material { transition_distance: Some(-1.0), ..fly() }, "transition_distance", "> 0 m"),
        (
            Material { transition_distance: Some(7e-6), ..fly() },
            "transition_distance",
            "default cutoff",
        ),
        (
            Material { transition_distance: Some(1e-8), ..fly() },
            "transition_distance",
            "rise with the gap",
        ),
        (
            Material { transition_distance: Some(2.5e-6), ..fly() },
            "transition_distance",
            "rise with the gap",
        ),
        (
            Material { mapping: Mapping::Shift, transition_distance: Some(1e-6), ..fly() },
            "transition_distance",
            "non-positive 3D gap",
        ),
        (Material { cutoff: Some(1e-6), ..fly() }, "cutoff", "must exceed the transition"),
        (Material { cutoff: Some(f64::INFINITY), ..fly() }, "cutoff", "finite"),
        (Material { cutoff_taper: -1e-6, ..fly() }, "cutoff_taper", ">= 0 m"),
        (Material { cutoff_taper: 5e-6, ..fly() }, "cutoff_taper", "at most"),
    ];
    for (m, parameter, fragment) in cases {
        let (p, message) = error_of(m);
        assert_eq!(p, parameter, "{message}");
        assert!(message.contains(fragment), "{parameter}: {message:?} lacks {fragment:?}");
    }
    assert!(Mapping::parse("stretch").unwrap_err().to_string().starts_with("mapping: must be"));
}

#[test]
fn too_small_zeta_message_gives_a_threshold_that_works() {
    let (_, message) = error_of(Material { zeta: 0.005, ..fly() });
    let threshold: f64 = message
        .rsplit("about ")
        .next()
        .unwrap()
        .trim_end_matches(" V for these values")
        .parse()
        .unwrap();
    assert!(InterparticleLaw::new(&Material { zeta: threshold * 1.001, ..fly() }).is_ok());
    assert!(InterparticleLaw::new(&Material { zeta: threshold * 0.999, ..fly() }).is_err());
}

#[test]
fn batch_evaluation_validates_and_matches_single_calls() {
    let law = InterparticleLaw::new(&fly()).unwrap();
    let a = [-1e-6, 1.5e-6, 3e-6];
    let r1 = [1e-6, 2e-6, 3e-6];
    let r2 = [4e-6, 5e-6, 6e-6];
    let (f, df) = evaluate(&law, Term::Pair, &a, &r1, &r2).unwrap();
    for i in 0..3 {
        assert_eq!((f[i], df[i]), law.pair(a[i], r1[i], r2[i]));
    }
    let (f, _) = evaluate(&law, Term::Face, &a, &r1, &[]).unwrap();
    assert_eq!(f[2], law.face(a[2], r1[2]).0);
    let err = evaluate(&law, Term::Pair, &a, &[1e-6, -1.0, 1e-6], &r2).unwrap_err().to_string();
    assert!(err.starts_with("r1: must be finite and > 0 m, got -1 at index 1"), "{err}");
    let err = evaluate(&law, Term::VanDerWaals, &a, &r1, &r2).unwrap_err().to_string();
    assert!(err.starts_with("a: must be finite and > 0 m"), "{err}");
    let err = evaluate(&law, Term::Pair, &[f64::NAN], &[1e-6], &[1e-6]).unwrap_err().to_string();
    assert!(err.starts_with("a: must be finite m, got NaN at index 0"), "{err}");
    assert!(evaluate(&law, Term::Pair, &a, &r1[..2], &r2).is_err());
    let u = evaluate_potential(&law, &a, &r1, &r2).unwrap();
    assert_eq!(u[1], law.potential(a[1], effective_radius(r1[1], r2[1])));
}

proptest! {
    #[test]
    fn law_is_finite_and_its_slope_consistent(
        r1 in 1e-6..5e-5_f64, r2 in 1e-6..5e-5_f64, t in -1.0..1.3_f64, shift in proptest::bool::ANY,
    ) {
        let m = Material { mapping: if shift { Mapping::Shift } else { Mapping::Scale }, ..fly() };
        let law = InterparticleLaw::new(&m).unwrap();
        // gaps from full overlap (coincident centres at t = -1) to beyond the cutoff
        let a = if t < 0.0 { t * (r1 + r2) } else { t * law.cutoff() };
        let (f, df) = law.pair(a, r1, r2);
        prop_assert!(f.is_finite() && df.is_finite());
        prop_assert!(law.potential(a, effective_radius(r1, r2)).is_finite());
        let h = 1e-3 * law.debye_length();
        let near_kink = [law.transition(), law.cutoff()].iter().any(|k| (a - k).abs() < 2.0 * h);
        if !near_kink {
            let fd = (law.pair(a + h, r1, r2).0 - law.pair(a - h, r1, r2).0) / (2.0 * h);
            let scale = df.abs().max(1e-9);
            prop_assert!((df - fd).abs() <= 1e-4 * scale, "a {} df {} fd {}", a, df, fd);
        }
    }
}

#[test]
fn the_batch_gives_the_bits_of_the_law_lane_by_lane() {
    // Every branch: overlap, parabola, the transition itself, the mapped law, the taper, the
    // cutoff and beyond, a NaN gap; radii from 2 to 32 um; batches of every length; the closed
    // form and the table.
    let materials = [fly(), cement(), Material { cutoff_taper: 2.0e-6, ..fly() }];
    for m in materials.iter().flat_map(|m| [m.clone(), table(m.clone())]) {
        let law = InterparticleLaw::new(&m).unwrap();
        let mut rng = crate::rng::Rng::new(7);
        let mut gaps =
            vec![law.transition(), law.cutoff(), f64::NAN, -3e-6, 0.0, 1.2 * law.cutoff()];
        gaps.extend((0..400).map(|_| (rng.uniform() * 1.2 - 0.1) * law.cutoff()));
        let radii: Vec<f64> = (0..gaps.len()).map(|_| 1e-6 + rng.uniform() * 15e-6).collect();
        for len in [1, 7, FORCE_BATCH] {
            for (a, r) in gaps.chunks(len).zip(radii.chunks(len)) {
                let (mut f, mut k) = (vec![0.0; a.len()], vec![0.0; a.len()]);
                law.force_batch(a, r, &mut f, &mut k);
                for lane in 0..a.len() {
                    let (fs, ks) = law.force(a[lane], r[lane]);
                    assert_eq!(f[lane].to_bits(), fs.to_bits(), "F at a = {:e}", a[lane]);
                    assert_eq!(k[lane].to_bits(), ks.to_bits(), "dF/da at a = {:e}", a[lane]);
                }
            }
        }
    }
}
