//! Traction (EN 81-50 5.11) against published worked examples, the groove formulas at their check
//! values, monotonicity in the car mass, and the exact minimum frame mass.
//!
//! Example A: S. Kaczmarczyk & J. Andrew, "The systems analysis and design of lifts (elevators): the
//! models and assumptions appraised", 10th Symposium on Lift & Escalator Technologies, 2019, section 2
//! (liftescalatorlibrary.org paper 00000207). Inputs and printed results as transcribed in
//! `ekremsekmen/Asansor_Hesaplama`, `testler/test_mukavemet.py`,
//! `test_kaczmarczyk_andrew_2019_halat_ve_tahrik` (Q 800 kg, P 1000 kg, H 25 m, 1:1, 4 x 13 mm 8x19 S-FC
//! of 0.569 kg/m, hardened V groove 40 deg, alpha 139.87 deg, q 0.45, a 1 m/s^2, overhead rope 3.5 m on
//! both sides; printed f 0.2924 / 0.2658, e^(f alpha) 2.04 / 1.91, loading 20 256 / 13 420 N = 1.51,
//! braking 20 159 / 12 052 N = 1.67). The empty-car braking and stalled values are not printed by the
//! paper; they are the recomputation of the research notes (shared background traction.md 5.1).
//!
//! Example B: the commercial 2:1 sheet (ELEport, "PROJE 5 / Elevator 3") transcribed in
//! `ekremsekmen/Asansor_Hesaplama`, `testler/test_referans_paftalar.py` (`ELEPORT`, `ELEPORT_BEKLENEN`):
//! Q 800 kg, P 900 kg, q 0.50, 2:1, 1.6 m/s, H 29 m, 7 x 6.5 mm of 0.179 kg/m, hardened V 38 deg,
//! alpha 180 deg, a 0.5 m/s^2, 100 % compensation chain, travelling cable 0.44 kg/m. hoistopt's problem
//! file is 1:1 only; the roping factor exists in the pure traction module (`Roping::TwoToOne`) for this
//! example. The sheet's braking figures include 2 % well friction and pulley inertias, which hoistopt
//! does not model; the braking values checked here are the frictionless, inertia-free recomputation of
//! traction.md 5.2.

use hoistopt::traction::{
    check, frame_window, friction_factor, u_groove_factor, undercut_v_groove_factor,
    v_groove_factor, Condition, Groove, Roping, Rule, StallProtection, TractionInput,
};

/// Standard gravity used by both examples [m/s^2].
const G: f64 = 9.81;

/// Example A's inputs.
fn example_a() -> TractionInput {
    TractionInput {
        car_mass: 1000.0,
        rated_load: 800.0,
        counterweight_mass: 1000.0 + 0.45 * 800.0,
        counterweight_per_frame: 1.0,
        rope_count: 4,
        rope_density: 0.569,
        compensation_density: 0.0,
        branch_pull: 0.0,
        travelling_cable_density: 0.0,
        travel: 25.0,
        car_top_span: 3.5,
        counterweight_top_span: 3.5,
        pit_loop: 0.0,
        rated_speed: 1.0,
        roping: Roping::OneToOne,
        groove: Groove::V {
            angle_deg: 40.0,
            hardened: true,
            undercut_angle_deg: None,
        },
        wrap_angle: 139.87_f64.to_radians(),
        braking_deceleration: 1.0,
        stall_protection: StallProtection::RopeSlip,
        positions: 11,
        gravity: G,
    }
}

/// Example B's inputs (2:1; compensation chain at 100 % = r n m = 2 * 7 * 0.179 kg/m).
fn example_b() -> TractionInput {
    TractionInput {
        car_mass: 900.0,
        rated_load: 800.0,
        counterweight_mass: 900.0 + 0.5 * 800.0,
        counterweight_per_frame: 1.0,
        rope_count: 7,
        rope_density: 0.179,
        compensation_density: 2.0 * 7.0 * 0.179,
        branch_pull: 0.0,
        travelling_cable_density: 0.44,
        travel: 29.0,
        car_top_span: 0.0,
        counterweight_top_span: 0.0,
        pit_loop: 0.0,
        rated_speed: 1.6,
        roping: Roping::TwoToOne,
        groove: Groove::V {
            angle_deg: 38.0,
            hardened: true,
            undercut_angle_deg: None,
        },
        wrap_angle: std::f64::consts::PI,
        braking_deceleration: 0.5,
        stall_protection: StallProtection::RopeSlip,
        positions: 11,
        gravity: G,
    }
}

/// `|got - want| <= tol`, with a message.
fn near(what: &str, got: f64, want: f64, tol: f64) {
    assert!(
        (got - want).abs() <= tol,
        "{what}: got {got}, want {want} +- {tol}"
    );
}

#[test]
fn kaczmarczyk_andrew_2019_reproduced() {
    let t = check(&example_a()).unwrap();
    let by = |n: &str| t.conditions.iter().find(|c| c.name == n).unwrap().clone();
    let load = by("loading");
    let down = by("braking-loaded-down");
    let up = by("braking-empty-up");
    let stall = by("stalled");
    // Printed by the paper, to its three significant digits (tolerance: half a unit of the last
    // printed digit): f 0.2924 / 0.2658, e^(f alpha) 2.04 / 1.91, ratios 1.51 / 1.67, forces in N.
    near("f loading", load.f, 0.2924, 0.00005);
    near("f braking", down.f, 0.2658, 0.00005);
    near("e^(f a) loading", load.e_f_alpha, 2.04, 0.005);
    near("e^(f a) braking", down.e_f_alpha, 1.91, 0.005);
    near("loading ratio", load.ratio, 1.51, 0.005);
    near("braking ratio", down.ratio, 1.67, 0.005);
    near("loading T1", load.t_car_n, 20256.0, 0.5);
    near("loading T2", load.t_cwt_n, 13420.0, 0.5);
    near("braking T1", down.t_car_n, 20159.0, 0.5);
    near("braking T2", down.t_cwt_n, 12052.0, 0.5);
    // Recomputed values (traction.md 5.1, printed to 0.1 N and 4-5 digits): observed agreement within
    // the print rounding; tolerance 3x the half-unit of the last printed digit.
    near("loading T1", load.t_car_n, 20256.3, 0.15);
    near("loading T2", load.t_cwt_n, 13419.7, 0.15);
    near("loading ratio", load.ratio, 1.5094, 0.00015);
    near("e^(f a) loading", load.e_f_alpha, 2.0416, 0.00015);
    near("e^(f a) braking", down.e_f_alpha, 1.9134, 0.00015);
    near("braking (a) T1", down.t_car_n, 20159.2, 0.15);
    near("braking (a) T2", down.t_cwt_n, 12051.8, 0.15);
    near("braking (a) ratio", down.ratio, 1.6727, 0.00015);
    // Braking (b), empty car at the top: (M_cwt + 64.866)(g + a) / ((P + 7.966)(g - a)).
    near("braking (b) T_cwt", up.t_cwt_n, 15402.8, 0.15);
    near("braking (b) T_car", up.t_car_n, 8880.2, 0.15);
    near("braking (b) ratio", up.ratio, 1.7345, 0.00015);
    // Stalled: f = 0.2 / sin 20 deg = 0.5848, e^(f a) = 4.1683, T1 = (P + 7.966) g, T2 = 64.866 g.
    near("f stalled", stall.f, 0.5848, 0.00015);
    near("e^(f a) stalled", stall.e_f_alpha, 4.1683, 0.00015);
    near("stalled T_car", stall.t_car_n, 9888.1, 0.15);
    near("stalled T_cwt", stall.t_cwt_n, 636.3, 0.15);
    near("stalled ratio", stall.ratio, 15.54, 0.015);
    // Without compensation the rope weight moves to the car side at the bottom: the landings are the
    // worst positions of the 11 evaluated (bottom for loading and braking down, top for braking up).
    assert_eq!(load.worst_position_m, 0.0);
    assert_eq!(down.worst_position_m, 0.0);
    assert_eq!(up.worst_position_m, 25.0);
    // In this example the empty-car braking case governs the braking check (1.73 > 1.67), and every
    // check passes.
    assert!(up.ratio > down.ratio);
    assert!(t.pass);
    assert_eq!(stall.sense, Rule::AtLeast);
}

#[test]
fn commercial_2_to_1_sheet_reproduced() {
    let input = example_b();
    let t = check(&input).unwrap();
    let by = |n: &str| t.conditions.iter().find(|c| c.name == n).unwrap().clone();
    // mu braking from the rope speed 2 x 1.6 = 3.2 m/s: 0.1 / 1.32.
    assert!((input.rope_speed() - 3.2).abs() < 1e-12);
    // Printed f (3 digits) and e^(f alpha) (2 digits); recomputed 0.30716 / 0.61431 and
    // 2.6247 / 2.0772 / 6.8889 (traction.md 5.2), tolerance 3x half a unit of the 5th digit.
    near("f loading", by("loading").f, 0.307, 0.0005);
    near("f stalled", by("stalled").f, 0.614, 0.0005);
    near("f loading", by("loading").f, 0.30716, 0.000015);
    near("f stalled", by("stalled").f, 0.61431, 0.000015);
    near("e loading", by("loading").e_f_alpha, 2.6247, 0.00015);
    near(
        "e braking",
        by("braking-loaded-down").e_f_alpha,
        2.0772,
        0.00015,
    );
    near("e stalled", by("stalled").e_f_alpha, 6.8889, 0.00015);
    near("e loading printed", by("loading").e_f_alpha, 2.62, 0.005);
    near(
        "e braking printed",
        by("braking-loaded-down").e_f_alpha,
        2.08,
        0.005,
    );
    near("e stalled printed", by("stalled").e_f_alpha, 6.89, 0.005);
    // The sheet's landing values: loading at the bottom, stalled at the top.
    let h = input.travel;
    let load = input.forces(Condition::Loading, 0.0);
    near("loading T1 printed", load.t_car, 9676.0, 0.5);
    near("loading T2 printed", load.t_cwt, 6733.0, 0.5);
    near("loading T1", load.t_car, 9675.97, 0.015);
    near("loading T2", load.t_cwt, 6732.97, 0.015);
    let stall = input.forces(Condition::Stalled, h);
    // Printed 4 802.29 N; the 0.03 N difference is the sheet's rounding of the chain mass.
    near("stalled T1 printed", stall.t_car, 4802.29, 0.1);
    near("stalled T1", stall.t_car, 4802.26, 0.015);
    near("stalled T2 printed", stall.t_cwt, 356.5, 0.05);
    near(
        "stalled ratio printed",
        stall.t_car / stall.t_cwt,
        13.47,
        0.005,
    );
    // Braking without well friction or pulley inertia (recomputed, traction.md 5.2).
    let down = input.forces(Condition::BrakingLoadedDown, 0.0);
    near("braking (a) T1", down.t_car, 9156.30, 0.015);
    near("braking (a) T2", down.t_cwt, 6389.80, 0.015);
    let up = input.forces(Condition::BrakingEmptyUp, h);
    near("braking (b) T_cwt", up.t_cwt, 7094.30, 0.015);
    near("braking (b) T_car", up.t_car, 4557.50, 0.015);
    // The travelling cable moves the worst loading position to the top landing: with full
    // compensation the rope terms cancel and the car side gains the cable's 0.22 kg/m over 2:
    // (986.337 + 0.11 * 29) / 686.337 = 1.44175 against 1.4371 at the bottom.
    let worst = by("loading");
    assert_eq!(worst.worst_position_m, h);
    near("loading worst ratio", worst.ratio, 989.527 / 686.337, 2e-5);
}

#[test]
fn groove_factors_at_their_check_values() {
    // traction.md 3.3, mu = 0.1 (closed forms evaluated by hand to 5 digits; tolerance 3x half a unit
    // of the 5th digit).
    let tol = 1.5e-5;
    near(
        "hardened V 40",
        v_groove_factor(0.1, 40f64.to_radians()),
        0.29238,
        tol,
    );
    near(
        "unhardened V beta 90",
        undercut_v_groove_factor(0.1, 90f64.to_radians()),
        0.20525,
        tol,
    );
    near(
        "undercut U gamma 30 beta 90",
        u_groove_factor(0.1, 30f64.to_radians(), 90f64.to_radians()),
        0.18920,
        tol,
    );
    // The same through the groove definition.
    let u = Groove::UUndercut {
        angle_deg: 90.0,
        seat_angle_deg: Some(30.0),
    };
    near(
        "undercut U via Groove",
        friction_factor(&u, 0.1, Condition::Loading).unwrap(),
        0.18920,
        tol,
    );
    let v = Groove::V {
        angle_deg: 40.0,
        hardened: false,
        undercut_angle_deg: Some(90.0),
    };
    near(
        "unhardened V via Groove",
        friction_factor(&v, 0.1, Condition::BrakingEmptyUp).unwrap(),
        0.20525,
        tol,
    );
}

/// The seed case's sheave with the figures the design notes give: 108 m, l_top 5 m, l_wtop 4 m,
/// l_pit 2 m, 0.58 kg/m ropes, full compensation, 2000 N device pull in total (1000 N per branch),
/// undercut 95 deg with a 30 deg seat, single wrap 180 deg, a = 0.5 m/s^2, 6 m/s.
fn seed_like(rope_count: u32, frame: f64, mass_ratio: f64, pull: f64) -> TractionInput {
    let cabin = 800.0;
    let q_load = 1000.0;
    let n = rope_count as f64;
    TractionInput {
        car_mass: cabin + frame,
        rated_load: q_load,
        counterweight_mass: cabin + frame + 0.45 * q_load,
        counterweight_per_frame: 1.0,
        rope_count,
        rope_density: 0.58,
        compensation_density: mass_ratio * n * 0.58,
        // 1:1: half the device's total pull on each branch.
        branch_pull: pull / 2.0,
        travelling_cable_density: 0.0,
        travel: 108.0,
        car_top_span: 5.0,
        counterweight_top_span: 4.0,
        pit_loop: 2.0,
        rated_speed: 6.0,
        roping: Roping::OneToOne,
        groove: Groove::UUndercut {
            angle_deg: 95.0,
            seat_angle_deg: Some(30.0),
        },
        wrap_angle: std::f64::consts::PI,
        braking_deceleration: 0.5,
        stall_protection: StallProtection::RopeSlip,
        positions: 11,
        gravity: G,
    }
}

#[test]
fn seed_recommendation_fails_stalled_and_the_paper_design_passes() {
    // Hand computation (figures of the design notes): 8 ropes, 300 kg frame: stalled
    // T_car = (1100 + 4.64 * 110 + 4.64 * 5) * 9.81 + 1000 = 17 025.6 N, T_cwt = 4.64 * 112 * 9.81
    // = 5 098.1 N, ratio 3.340 < e^(f alpha) = 3.453 (f = 0.39444); 6 ropes, 540 kg: 4.726.
    let stalled = |n, frame| {
        let t = check(&seed_like(n, frame, 1.0, 2000.0)).unwrap();
        t.conditions
            .into_iter()
            .find(|c| c.name == "stalled")
            .unwrap()
    };
    let s8 = stalled(8, 300.0);
    near("8 ropes 300 kg stalled ratio", s8.ratio, 3.340, 0.0015);
    near("stalled e^(f alpha)", s8.e_f_alpha, 3.453, 0.0015);
    assert!(!s8.pass);
    let s6 = stalled(6, 540.0);
    near("6 ropes 540 kg stalled ratio", s6.ratio, 4.726, 0.0015);
    assert!(s6.pass);
    // Without compensation ropes (and so without a tension device) the empty car going up fails
    // emergency braking instead: (1550 + 519.68) * 10.31 / ((1100 + 23.2) * 9.31) = 2.0406 > 1.473.
    let t = check(&seed_like(8, 300.0, 0.0, 0.0)).unwrap();
    let up = t
        .conditions
        .iter()
        .find(|c| c.name == "braking-empty-up")
        .unwrap();
    near("empty car up ratio", up.ratio, 2.0406, 0.0015);
    near("braking e^(f alpha)", up.e_f_alpha, 1.473, 0.0015);
    assert!(!up.pass);
    // The stalled check fails too without compensation (the 112 m of hoist rope above the stalled
    // counterweight is no longer balanced by compensation under the car): (1100 + 23.2) / 519.68 = 2.1613.
    let st = t.conditions.iter().find(|c| c.name == "stalled").unwrap();
    near(
        "stalled ratio without compensation",
        st.ratio,
        2.1613,
        0.00015,
    );
    assert!(!st.pass);
}

#[test]
fn margins_never_fall_as_the_frame_gets_heavier() {
    // EN 81-50 5.11 with the counterweight following the car (P + q Q): every check gets easier with
    // a heavier car (background notes section 7). Checked on a 50 kg grid from 0 to 3000 kg, with and
    // without compensation, for every condition's worst-position margin.
    for (ratio, pull) in [(1.0, 2000.0), (0.0, 0.0), (0.5, 0.0)] {
        for n in [4, 6, 8] {
            let mut prev: Option<Vec<f64>> = None;
            for k in 0..=60 {
                let frame = 50.0 * k as f64;
                let t = check(&seed_like(n, frame, ratio, pull)).unwrap();
                let m: Vec<f64> = t.conditions.iter().map(|c| c.margin).collect();
                if let Some(p) = &prev {
                    for (i, (a, b)) in p.iter().zip(&m).enumerate() {
                        // 1e-12: rounding of the ratio of two forces of order 1e4 N.
                        assert!(
                            b >= &(a - 1e-12),
                            "{} margin fell from {a} to {b} at frame {frame} kg (n {n}, ratio {ratio})",
                            t.conditions[i].name
                        );
                    }
                }
                prev = Some(m);
            }
        }
    }
}

#[test]
fn min_frame_mass_is_where_the_governing_ratio_meets_the_limit() {
    // frame_window solves the affine inequalities in closed form; at its lower end the governing
    // condition's worst ratio equals e^(f alpha) (to rounding, 1e-9 relative), 1 g lighter fails, and
    // 1 g heavier passes.
    for n in [6, 7, 8] {
        let base = seed_like(n, 0.0, 1.0, 2000.0);
        let w = frame_window(&base).unwrap();
        assert!(
            w.hi.is_infinite(),
            "a following counterweight gives no upper bound"
        );
        let lo = w.lo;
        let name = w.lo_condition.expect("a lower bound is set");
        let at = check(&seed_like(n, lo, 1.0, 2000.0)).unwrap();
        let c = at.conditions.iter().find(|c| c.name == name).unwrap();
        assert!(
            (c.ratio / c.e_f_alpha - 1.0).abs() < 1e-9,
            "{n} ropes: {name} ratio {} vs {} at {lo} kg",
            c.ratio,
            c.e_f_alpha
        );
        assert!(!check(&seed_like(n, lo - 1e-3, 1.0, 2000.0)).unwrap().pass);
        assert!(check(&seed_like(n, lo + 1e-3, 1.0, 2000.0)).unwrap().pass);
    }
    // Eight ropes: the stalled rule sets it. By hand, T_car = (800 + x + 510.4 + 23.2) g + 1000 must
    // reach 3.4530 * 5098.1 N: x = (3.4530 * 5098.1 - 1000) / 9.81 - 1333.6 = 359 kg (3 digits of
    // e^(f alpha)); the exact value is within 1 kg of it.
    let w = frame_window(&seed_like(8, 0.0, 1.0, 2000.0)).unwrap();
    assert_eq!(w.lo_condition, Some("stalled"));
    near("8 ropes min frame", w.lo, 359.0, 1.5);
}

#[test]
fn safety_device_makes_stalled_not_applicable() {
    // EN 81-20 5.5.3 c) 2): the stalled rule does not apply; the 300 kg, 8-rope car then passes.
    let mut input = seed_like(8, 300.0, 1.0, 2000.0);
    input.stall_protection = StallProtection::SafetyDevice;
    let t = check(&input).unwrap();
    let s = t.conditions.iter().find(|c| c.name == "stalled").unwrap();
    assert!(!s.applicable && s.pass);
    assert!(t.pass);
    let w = frame_window(&input).unwrap();
    assert_ne!(w.lo_condition, Some("stalled"));
}

#[test]
fn fixed_counterweight_bounds_the_frame_from_above() {
    // A fixed counterweight does not follow the frame: loading then gets harder as the car gets
    // heavier, so the window closes above, where T_car / T_cwt of loading meets e^(f alpha).
    let mut input = seed_like(8, 0.0, 1.0, 2000.0);
    input.counterweight_mass = 800.0 + 500.0 + 450.0;
    input.counterweight_per_frame = 0.0;
    let w = frame_window(&input).unwrap();
    assert!(w.hi.is_finite() && w.hi > w.lo, "{w:?}");
    let mut at = input.clone();
    at.car_mass += w.hi;
    let t = check(&at).unwrap();
    let name = w.hi_condition.unwrap();
    let c = t.conditions.iter().find(|c| c.name == name).unwrap();
    assert!((c.ratio / c.e_f_alpha - 1.0).abs() < 1e-9, "{c:?}");
}

/// A problem file with the seed case's sheave and a 2000 N device pull in total (the figures the
/// stalled check above was computed with), independent of the shipped file's values.
const SEED_LIKE_PROBLEM: &str = r#"
[hoistway]
travel = 108.0
top_span = 5.0
pit_loop = 2.0
[car]
cabin_mass = 800.0
rated_load = 1000.0
[drive]
speed = 6.0
acceleration = 1.0
sheave_diameter = 0.64
groove = "u-undercut"
groove_angle = 95.0
seat_angle = 30.0
wrap_angle = 180.0
[compensation]
mass_ratio = 1.0
tension = 2000.0
[counterweight]
balance = 0.45
top_span = 4.0
[[rope]]
id = "seed-13"
diameter = 0.013
linear_density = 0.58
breaking_load = 75.4e3
axial_stiffness = 6.0e6
[design]
frame_mass = [300.0, 1500.0]
rope_count = [6, 8]
ropes = ["seed-13"]
jerk = [0.3, 1.5]
[baseline]
frame_mass = 300.0
rope_count = 8
rope = "seed-13"
jerk = 0.5
"#;

#[test]
fn the_problem_file_feeds_the_same_check_and_solve_bounds_the_frame() {
    use hoistopt::assess::traction_report;
    use hoistopt::problem::Problem;
    let p = Problem::from_toml_str(SEED_LIKE_PROBLEM).unwrap();
    let b = p.baseline.clone().unwrap();
    let rope = p.rope("seed-13").unwrap();
    let t = traction_report(&p, rope, &b).unwrap().unwrap();
    let st = t.conditions.iter().find(|c| c.name == "stalled").unwrap();
    // Same figures as the pure-module computation above (hand value 3.340 against 3.453).
    near("stalled ratio via the problem", st.ratio, 3.340, 0.0015);
    assert!(!st.pass && !t.pass);
    // The reported minimum frame mass is the exact one of the pure module (359 kg by hand).
    let direct = frame_window(&seed_like(8, 0.0, 1.0, 2000.0)).unwrap();
    let min = t.min_frame_mass_kg.unwrap();
    assert!((min - direct.lo).abs() < 1e-9, "{min} vs {}", direct.lo);
    // solve's screening: the frame bounds of every combination start at the traction minimum, and the
    // window is shown with the condition that sets it.
    let (combos, windows) = hoistopt::optimize::solve::screen(&p);
    for (c, w) in combos.iter().zip(&windows) {
        let lo = c.bounds.as_ref().unwrap().lo[0];
        let tmin = w.traction_min_kg.unwrap();
        assert!(
            lo >= tmin && lo >= 300.0,
            "{} ropes: {lo} vs {tmin}",
            c.rope_count
        );
        assert!(lo - tmin.max(300.0) < 1e-5);
    }
    let w8 = &windows[2];
    assert_eq!(w8.traction_min_condition.as_deref(), Some("stalled"));
    near(
        "8 ropes window lower end",
        w8.traction_min_kg.unwrap(),
        359.0,
        1.5,
    );
}
