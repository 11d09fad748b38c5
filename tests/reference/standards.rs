//! EN 81 rope safety (src/rope/standards.rs) on small inline problems.

use hoistopt::problem::{Problem, G};
use hoistopt::rope::standards::*;

/// Relative tolerance for results that are the same closed form evaluated in another order
/// (only rounding differs): observed at most 3.3e-16; 3x.
const REL_TOL: f64 = 1e-15;

/// Relative tolerance against values computed by hand to 4 decimals (rounding of the last digit:
/// up to 0.5e-4 / 9.6 = 5e-6, so no tighter bound is possible; observed at most 3.9e-6).
const HAND_REL_TOL: f64 = 6e-6;

/// A minimal problem: 100 m travel, 5 m top span, 3 m pit loop, 1000 kg cabin, 1000 kg rated load,
/// full compensation and a 4000 N tension device; a 13 mm test rope with round figures.
fn problem(drive_extra: &str, limits: &str) -> Problem {
    let text = format!(
        r#"
[hoistway]
travel = 100.0
top_span = 5.0
pit_loop = 3.0

[car]
cabin_mass = 1000.0
rated_load = 1000.0

[drive]
speed = 4.0
acceleration = 1.0
sheave_diameter = 0.52
{drive_extra}

[compensation]
mass_ratio = 1.0
tension = 4000.0

[[rope]]
id = "test-13"
diameter = 0.013
linear_density = 0.6
breaking_load = 80000.0
axial_stiffness = 5.0e6

[design]
frame_mass = [200.0, 1500.0]
rope_count = [2, 8]
ropes = ["test-13"]
jerk = [0.5, 1.5]

[limits]
{limits}
"#
    );
    Problem::from_toml_str(&text).expect("test problem is valid")
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1e-300)
}

#[test]
fn static_force_matches_hand_calculation() {
    // By hand: g((1000 + 500 + 1000)/4 + 0.6*3) + 4000/(2*4) + 0.6*g*(5 + 100)
    //        = 9.81*626.8 + 500 + 618.03 = 7266.938 N; S = 80000 / 7266.938 = 11.00878...
    // (the 4000 N device hangs in the compensation loop: the car branch carries half).
    let p = problem("", "");
    let rope = p.rope("test-13").unwrap().clone();
    let t = static_rope_force(&p.rope_safety(), &rope, 4, 500.0);
    assert!(close(t, 7266.938, REL_TOL), "T_static = {t}");
    let s = safety_factor(&p.rope_safety(), &rope, 4, 500.0);
    assert!(close(s, 80000.0 / 7266.938, REL_TOL), "S = {s}");
}

#[test]
fn static_force_is_affine_in_frame_mass_with_slope_g_over_n() {
    // T_static(frame) = T_static(0) + g frame / n exactly (EN 81-50 5.12: the static tension is linear in the suspended mass).
    let p = problem("", "");
    let rope = p.rope("test-13").unwrap().clone();
    for n in [2u32, 3, 6] {
        let t0 = static_rope_force(&p.rope_safety(), &rope, n, 0.0);
        for frame in [100.0, 733.3, 1500.0] {
            let t = static_rope_force(&p.rope_safety(), &rope, n, frame);
            assert!(close(t, t0 + G * frame / n as f64, REL_TOL));
        }
    }
}

#[test]
fn safety_factor_at_max_frame_mass_equals_requirement() {
    // max_frame_mass solves S(frame) = required; S is decreasing in frame, so a bit more frame fails.
    for limits in ["", "safety_factor = 10.0", "safety_factor = 20.0"] {
        let p = problem("", limits);
        let rope = p.rope("test-13").unwrap().clone();
        for n in [2u32, 3, 4, 8] {
            let req = requirement(&p.rope_safety(), &rope, n).required;
            let m = max_frame_mass(&p.rope_safety(), &rope, n);
            let s = safety_factor(&p.rope_safety(), &rope, n, m);
            assert!(close(s, req, REL_TOL), "n={n}: S={s} required={req}");
            assert!(safety_factor(&p.rope_safety(), &rope, n, m + 1.0) < req);
            assert!(safety_factor(&p.rope_safety(), &rope, n, m - 1.0) > req);
        }
    }
}

#[test]
fn en81_requirement_is_max_of_s_min_and_s_f_and_the_two_rope_rule() {
    // D_t/d = 0.52/0.013 = 40, U groove: N_equiv = 1, S_f = 8.0834 (Python reference, see unit tests),
    // so the EN 81-20 minimum governs: 16 with two ropes, 12 with three or more.
    let p = problem("", "");
    let rope = p.rope("test-13").unwrap().clone();
    let r2 = requirement(&p.rope_safety(), &rope, 2);
    let r3 = requirement(&p.rope_safety(), &rope, 3);
    assert!(close(r2.d_ratio, 40.0, REL_TOL));
    assert_eq!(r2.n_equiv, 1.0);
    assert!(close(r2.s_f, 8.083425832330814, REL_TOL));
    assert_eq!((r2.s_min, r2.required), (16.0, 16.0));
    assert_eq!((r3.s_min, r3.required), (12.0, 12.0));
    // Fewer than two ropes always fails, whatever the factor.
    let one = assess(&p.rope_safety(), &rope, 1, 0.0, None, None);
    assert!(!one.pass);
    assert!(one.failures.iter().any(|f| f.contains("at least 2")));
}

#[test]
fn fixed_minimum_replaces_the_rule_but_s_min_and_s_f_are_reported() {
    let p = problem("", "safety_factor = 10.0");
    let rope = p.rope("test-13").unwrap().clone();
    let r = requirement(&p.rope_safety(), &rope, 2);
    assert_eq!(r.required, 10.0);
    assert_eq!(r.s_min, 16.0);
    assert!(close(r.s_f, 8.083425832330814, REL_TOL));
}

#[test]
fn n_equiv_adds_pulleys_with_kp() {
    // V groove 40 deg: N_equiv(t) = 10.0 (EN 81-50:2020 Table 2). D_p = 0.4 m:
    // K_p = (0.52/0.4)^4 = 1.3^4 = 2.8561; one simple and one reverse bend: 2.8561 * (1 + 4) = 14.2805;
    // total 24.2805.
    let p = problem(
        "groove = \"v\"\ngroove_angle = 40.0\nsimple_bends = 1\nreverse_bends = 1\npulley_diameter = 0.4",
        "",
    );
    assert!(close(n_equiv(&p.drive.sheave()), 24.2805, REL_TOL));
    // S_f at D_t/d = 40 and N_equiv = 24.2805 exceeds both S_min values, so it governs.
    let rope = p.rope("test-13").unwrap().clone();
    let r = requirement(&p.rope_safety(), &rope, 4);
    assert!(r.s_f > 12.0);
    assert_eq!(r.required, r.s_f);
}

#[test]
fn groove_table_interpolates_through_the_problem_file() {
    // Undercut 92.5 deg lies halfway between 90 (5.0) and 95 (6.7): 5.85.
    let p = problem("groove = \"u-undercut\"\ngroove_angle = 92.5", "");
    assert!(close(groove_n_equiv(&p.drive.groove), 5.85, REL_TOL));
    // V 35 deg is the table end: 18.5.
    let p = problem("groove = \"v\"\ngroove_angle = 35.0", "");
    assert!(close(groove_n_equiv(&p.drive.groove), 18.5, REL_TOL));
    // V 50 deg is the other end of the EN 81-50:2020 row (5.0); 47.5 deg lies halfway from 45 (6.5): 5.75.
    let p = problem("groove = \"v\"\nhardened = true\ngroove_angle = 50.0", "");
    assert!(close(groove_n_equiv(&p.drive.groove), 5.0, REL_TOL));
    let p = problem("groove = \"v\"\nhardened = true\ngroove_angle = 47.5", "");
    assert!(close(groove_n_equiv(&p.drive.groove), 5.75, REL_TOL));
}

/// A hardened V groove of angle `gamma` [deg], or an unhardened one undercut by `beta` [deg].
fn v_groove(gamma: f64, beta: Option<f64>) -> Groove {
    Groove::V {
        angle_deg: gamma,
        hardened: beta.is_none(),
        undercut_angle_deg: beta,
    }
}

#[test]
fn v_row_is_the_en81_50_one_not_the_en81_1_one() {
    // EN 81-50:2020 Table 2, V grooves: 35° 18.5, 36° 16.0, 38° 12.0, 40° 10.0, 42° 8.0, 45° 6.5,
    // 50° 5.0 (the EN 81-1:1998 Table N.1 row read 15.2, 10.5, 7.1, 5.6, 4.0 at 36 ... 45°).
    for (gamma, want) in [
        (35.0, 18.5),
        (36.0, 16.0),
        (38.0, 12.0),
        (40.0, 10.0),
        (42.0, 8.0),
        (45.0, 6.5),
        (50.0, 5.0),
    ] {
        let got = groove_n_equiv(&v_groove(gamma, None));
        assert_eq!(got, want, "V {gamma} deg");
    }
    // The undercut row is unchanged from EN 81-1 (75° 2.5 ... 105° 15.2).
    for (beta, want) in [(75.0, 2.5), (90.0, 5.0), (95.0, 6.7), (105.0, 15.2)] {
        let g = Groove::UUndercut {
            angle_deg: beta,
            seat_angle_deg: None,
        };
        assert_eq!(groove_n_equiv(&g), want, "undercut {beta} deg");
    }
    // An undercut V groove: the larger of the V value (40°: 10.0) and the undercut value
    // (90°: 5.0 -> 10.0; 105°: 15.2 -> 15.2).
    assert_eq!(groove_n_equiv(&v_groove(40.0, Some(90.0))), 10.0);
    assert_eq!(groove_n_equiv(&v_groove(40.0, Some(105.0))), 15.2);
}

/// The drive of the Kaczmarczyk & Andrew (2019) worked example: a hardened V groove of 40° and one
/// deflector pulley (one simple bend) of the sheave's diameter, so `K_p = 1`; the sheave is 560 mm.
/// The paper prints `N_equiv = 11` and `S_f = 17.18` for its 4 x 13 mm ropes. The 560 mm is the
/// diameter those two printed figures fix: `S_f` is strictly decreasing in `D_t/d`, and
/// `S_f(D_t/d, 11) = 17.18` (to the printed digits) only for `D_t/d` in about [43.07, 43.09], i.e.
/// `D_t` = 0.560 m with `d` = 13 mm, a catalogue sheave size.
fn kaczmarczyk_andrew_drive() -> Sheave {
    Sheave {
        sheave_diameter: 0.56,
        groove: v_groove(40.0, None),
        simple_bends: 1,
        reverse_bends: 0,
        pulley_diameter: 0.56,
    }
}

#[test]
fn kaczmarczyk_andrew_2019_example_n_equiv_and_s_f() {
    // Printed: N_equiv = 11 (= N_equiv(t) 10.0 of V 40° from EN 81-50 Table 2 + K_p 1 x 1 bend) and
    // S_f = 17.18. The EN 81-1 row would give 7.1 + 1 = 8.1 and S_f = 15.43 instead.
    let drive = kaczmarczyk_andrew_drive();
    let n = n_equiv(&drive);
    assert!(close(n, 11.0, REL_TOL), "N_equiv = {n}");
    let r = drive.sheave_diameter / 0.013;
    let sf = s_f(r, n);
    // To the printed digits: |S_f - 17.18| <= 0.005 (observed 17.1849).
    assert!((sf - 17.18).abs() <= 0.005, "S_f = {sf}");
    // The old row's figures, which the example does not print.
    let old = s_f(r, 7.1 + 1.0);
    assert!(
        (old - 15.43).abs() <= 0.005,
        "S_f with the EN 81-1 row = {old}"
    );
}

#[test]
fn published_s_f_values_of_other_worked_examples() {
    // liftdesign.it calculation report (EN 81-50 5.12), as reproduced by public lift-calculation code:
    // N_equiv = 20.898 on a 560 mm sheave with 11 mm ropes (D_t/d = 50.9) prints S_f = 16.69
    // (observed 16.6898).
    let sf = s_f(0.56 / 0.011, 20.898);
    assert!((sf - 16.69).abs() <= 0.005, "S_f = {sf}");
    // Mellor (2014), "Lift system calculations in EN 81-50": N_equiv = 7 at D_t/d = 40 gives S_f of
    // "about 16" (observed 16.405; the printed figure is rounded to the unit).
    let sf = s_f(40.0, 7.0);
    assert!((sf - 16.0).abs() < 0.5, "S_f = {sf}");
}

#[test]
fn s_f_reference_values_and_monotonicity() {
    // Hand computation with the EN 81-50 5.12 formula, six-decimal logarithms (log10 77.09 = 1.886998):
    // (D_t/d, N_equiv) = (40, 3.8): log10(695.85e6 * 3.8) = 9.422299, 8.567 log10 40 = 13.724848,
    //   numerator -4.302549; 2.894 log10 40 = 4.636362, denominator -2.749364; ratio 1.564925;
    //   S_f = 10^(2.6834 - 1.564925) = 10^1.118475 = 13.1364.
    // (45, 2.5): 9.240456 - 14.163076 = -4.922620; 1.886998 - 4.784398 = -2.897400; ratio 1.698978;
    //   S_f = 10^0.984422 = 9.6477.
    // (35, 7.1): 9.693774 - 13.228031 = -3.534257; 1.886998 - 4.468533 = -2.581535; ratio 1.369053;
    //   S_f = 10^1.314347 = 20.6228.
    // The rounded hand values agree with the code to 1e-6 relative (observed 7.8e-7, 9.1e-7, 9.9e-7).
    for (r, n, hand) in [
        (40.0, 3.8, 13.1364),
        (45.0, 2.5, 9.6477),
        (35.0, 7.1, 20.6228),
    ] {
        assert!(
            close(s_f(r, n), hand, HAND_REL_TOL),
            "S_f({r}, {n}) = {}",
            s_f(r, n)
        );
    }
    // EN 81-50 figure: S_f falls as D_t/d grows and rises with N_equiv.
    for &n in &[1.0, 2.5, 5.0, 10.0, 20.0] {
        let mut prev = f64::INFINITY;
        for k in 0..=80 {
            let r = 20.0 + k as f64;
            let v = s_f(r, n);
            assert!(v < prev, "S_f not decreasing at D_t/d = {r}, N = {n}");
            prev = v;
        }
    }
    for &r in &[25.0, 40.0, 60.0, 100.0] {
        let mut prev = 0.0;
        for k in 0..=40 {
            let n = 1.0 + 0.5 * k as f64;
            let v = s_f(r, n);
            assert!(v > prev, "S_f not increasing at N = {n}, D_t/d = {r}");
            prev = v;
        }
    }
}

#[test]
fn assess_reports_each_broken_rule() {
    let p = problem("", "");
    let rope = p.rope("test-13").unwrap().clone();
    // Four ropes, 500 kg frame: S = 10.3 < 12 fails; D_t/d = 40 passes; tensions given.
    let r = assess(
        &p.rope_safety(),
        &rope,
        4,
        500.0,
        Some(10_000.0),
        Some(-5.0),
    );
    assert!(!r.pass);
    assert_eq!(r.failures.len(), 2, "{:?}", r.failures);
    assert!(r.failures.iter().any(|f| f.contains("safety factor")));
    assert!(r.failures.iter().any(|f| f.contains("slack")));
    // dynamic_factor = MBL / max simulated tension = 80000 / 10000.
    assert!(close(r.dynamic_factor.unwrap(), 8.0, REL_TOL));
    // Eight ropes, frame at its bound: passes everything.
    let m = max_frame_mass(&p.rope_safety(), &rope, 8);
    let ok = assess(&p.rope_safety(), &rope, 8, m - 1e-6, None, Some(100.0));
    assert!(ok.pass, "{:?}", ok.failures);
    assert!(close(ok.max_frame_mass_kg, m, REL_TOL));
    // A 0.5 m sheave with the 13 mm rope: D_t/d = 38.5 < 40 fails.
    let mut small = problem("", "");
    small.drive.sheave_diameter = 0.5;
    small.drive.pulley_diameter = 0.5;
    let r = assess(&small.rope_safety(), &rope, 8, 0.0, None, None);
    assert!(r.failures.iter().any(|f| f.contains("D_t/d")));
}
