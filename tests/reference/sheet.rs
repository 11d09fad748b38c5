//! The calculation sheet (`hoistopt::sheet`): the classical groove-pressure formulas and their limit
//! against hand calculations, the static figures of the seed problem's baseline against a hand
//! calculation of its rope forces, and the simulated peak torque against the closed form of a rigid
//! body accelerated by the profile.

use hoistopt::assess::{calculation_sheet, evaluate, sheet_runs};
use hoistopt::problem::Problem;
use hoistopt::sheet::{
    groove_pressure, groove_pressure_factor, groove_pressure_limit, shaft_load,
    u_groove_pressure_factor, v_groove_pressure_factor,
};
use hoistopt::traction::Groove;
use std::f64::consts::PI;

/// Closed forms evaluated in double precision: agreement to 1e-12 relative.
const EXACT: f64 = 1e-12;

fn seed() -> Problem {
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/seed-108m.toml"),
    )
    .unwrap();
    Problem::from_toml_str(&text).unwrap()
}

#[test]
fn groove_pressure_limit_is_five_point_oh_six_at_seven_metres_per_second() {
    // (12.5 + 4 v)/(1 + v) N/mm² (EN 81-1:1998 9.3): at 7 m/s 40.5 / 8 = 5.0625, the 5.06 N/mm² of the
    // 150 m, 7 m/s check; at 6 m/s 36.5 / 7 = 5.2143; 12.5 at rest; it tends to 4 at high speed.
    for (v, want) in [(7.0, 5.0625), (6.0, 36.5 / 7.0), (0.0, 12.5), (1e9, 4.0)] {
        let got = groove_pressure_limit(v) * 1e-6;
        assert!((got - want).abs() <= 1e-8 * want, "v {v}: {got} vs {want}");
    }
    assert_eq!(format!("{:.2}", groove_pressure_limit(7.0) * 1e-6), "5.06");
}

#[test]
fn groove_factors_match_the_hand_calculation() {
    // Hand values (Python, math module) of the EN 81-1 formulas:
    // U: 8/π = 2.5464790894703255; undercut β = 90°: 8 cos 45° / (π − π/2 − 1) = 9.910460148292177;
    // β = 95°: 8 cos 47.5° / (π − 95° − sin 95°) = 11.090358416240697; V γ = 40°: 4.5 / sin 20° =
    // 13.157119800733893.
    let cases = [
        (u_groove_pressure_factor(0.0), 2.5464790894703255),
        (u_groove_pressure_factor(PI / 2.0), 9.910460148292177),
        (
            u_groove_pressure_factor(95f64.to_radians()),
            11.090358416240697,
        ),
        (
            v_groove_pressure_factor(40f64.to_radians()),
            13.157119800733893,
        ),
    ];
    for (got, want) in cases {
        assert!((got - want).abs() <= EXACT * want, "{got} vs {want}");
    }
    // The groove enum picks the formula: an undercut U of 0° is the plain U groove.
    let u = groove_pressure_factor(&Groove::U {
        seat_angle_deg: None,
    })
    .0;
    let u0 = groove_pressure_factor(&Groove::UUndercut {
        angle_deg: 0.0,
        seat_angle_deg: None,
    })
    .0;
    assert!((u - u0).abs() <= EXACT * u);
    // An unhardened V of 40° with a 90° undercut is taken at the larger of its two values (13.16).
    let v_u = groove_pressure_factor(&Groove::V {
        angle_deg: 40.0,
        hardened: false,
        undercut_angle_deg: Some(90.0),
    })
    .0;
    assert!((v_u - 13.157119800733893).abs() <= EXACT * v_u);
    // Pressure = T / (n d D_t) × factor: 50 kN on 6 × 13 mm over a 640 mm sheave, undercut 90°:
    // 50 000 / (6 · 13 · 640) = 1.001603 N/mm², times 9.910460 = 9.92628 N/mm².
    let g = Groove::UUndercut {
        angle_deg: 90.0,
        seat_angle_deg: None,
    };
    let p = groove_pressure(&g, 50e3, 6, 0.013, 0.64) * 1e-6;
    let want = 50e3 / (6.0 * 13.0 * 640.0) * 9.910460148292177;
    assert!((p - want).abs() <= EXACT * want, "{p} vs {want}");
}

#[test]
fn seed_baseline_sheet_matches_the_hand_calculation() {
    // Seed baseline: 6 × seed-13 (13 mm, 0.58 kg/m), cabin 800 + frame 540 kg, Q 1000 kg, balance 0.45,
    // H 108 m, l_top 5 m, l_pit 2 m, full compensation, device pull 4000 N, l_wtop 4 m, D_t 0.64 m,
    // undercut U 95°, 6 m/s, g 9.81. By hand (Python):
    // car side, bottom, rated: 6 (9.81 ((800+540+1000)/6 + 0.58·2) + 4000/12 + 0.58·9.81·113)
    //   = 28 881.36 N;
    // counterweight 800 + 540 + 450 = 1790 kg; its side: 9.81 (1790 + 3.48·110) + 2000 + 3.48·9.81·4
    //   = 23 451.72 N;
    // unbalance 0.32 (28 881.36 − 23 451.72) = 1737.48 N·m; shaft load at 180° the sum 52 333.09 N;
    // groove pressure 28 881.36 / (6·13·640) · 11.090358 = 6.41636 N/mm²; sheave 60·6/(π·0.64)
    // = 179.0493 r/min.
    let p = seed();
    let b = p.baseline.clone().unwrap();
    let s = calculation_sheet(&p, &b, &[]).unwrap();
    let rel = |got: f64, want: f64| (got - want).abs() / want.abs();
    // The hand values are printed to 6-7 figures: 1e-6.
    let tol = 1e-6;
    assert!((s.counterweight_mass_kg - 1790.0).abs() < 1e-9);
    assert!(rel(s.static_tension_car_n.bottom_rated, 28_881.362) < tol);
    assert!(rel(s.static_tension_cwt_n.bottom_rated, 23_451.723_2) < tol);
    assert!(
        rel(s.static_torque_nm, 1737.484416) < tol,
        "{}",
        s.static_torque_nm
    );
    assert!(
        rel(
            s.shaft_load_n.static_n.bottom_rated,
            28_881.362 + 23_451.723_2
        ) < tol
    );
    assert!(rel(s.groove_pressure_mpa, 6.41635929745982) < tol);
    assert!(rel(s.groove_pressure_limit_mpa, 36.5 / 7.0) < tol);
    assert!(!s.groove_pressure_pass);
    assert!(rel(s.sheave_speed_rpm, 179.04931097838224) < tol);
    // The groove force (rope-safety module) and the traction module's car-side force are the same
    // force by two codes: they agree to rounding.
    assert!(rel(s.groove_force_n, s.static_tension_car_n.bottom_rated) < EXACT * 10.0);
    // Full compensation: the forces do not depend on the car position.
    assert!(
        rel(
            s.static_tension_car_n.top_rated,
            s.static_tension_car_n.bottom_rated
        ) < 1e-9
    );
    // The loading condition (125 % Q) gives the largest static shaft load: 0.25 · 1000 · 9.81 more.
    assert!(rel(s.shaft_load_n.worst, 28_881.362 + 23_451.723_2 + 2452.5) < tol);
    // `check` simulates nothing: no simulated peaks.
    assert!(s.peak_torque_nm.is_none() && s.shaft_load_n.simulated_max.is_none());
}

#[test]
fn simulated_peak_torque_is_unbalance_plus_the_inertia_of_the_moving_masses() {
    // Rigid-body closed form of the seed baseline: M = R (ΔT_static + a Σm) + J a / R with the rim
    // acceleration a = 1 m/s² (drive.acceleration): Σm = car 2340 + counterweight 1790 + hoist ropes
    // 3.48 · 117 + compensation 3.48 · 112 = 4926.92 kg, J / R² = 60 / 0.1024 = 585.94 kg, so
    // M = 1737.48 + 0.32 · 5512.86 = 3501.6 N·m at rated load accelerating up (or decelerating down).
    // The simulated peak adds the rope vibration on top; observed 1.7 % above the closed form (the
    // nominal scenario), so it must lie within -1 % to +5 % of it.
    let mut p = seed();
    p.uncertainty = None;
    let b = p.baseline.clone().unwrap();
    let (ev, responses) = evaluate(&p, &b, &p.model, &Default::default()).unwrap();
    let s = calculation_sheet(&p, &b, &sheet_runs(&ev, &responses)).unwrap();
    let closed = 1737.484416 + 0.32 * (4926.92 + 60.0 / 0.1024);
    let peak = s.peak_torque_nm.unwrap();
    assert!(
        peak >= closed * 0.99 && peak <= closed * 1.05,
        "peak {peak} vs closed form {closed}"
    );
    assert!(s.peak_basis.unwrap().contains("inertia"));
    // Peak power at most the peak torque at the rated sheave speed (6 / 0.32 rad/s), and above the
    // static unbalance at that speed (cruise with rated load up).
    let kw = s.peak_power_kw.unwrap();
    assert!(kw * 1e3 <= peak * 6.0 / 0.32 * (1.0 + 1e-9), "{kw} kW");
    assert!(kw * 1e3 >= 1737.48 * 6.0 / 0.32, "{kw} kW");
    // The simulated shaft load at 180° is the sum of the two simulated sides: at least the static sum.
    let sim = s.shaft_load_n.simulated_max.unwrap();
    assert!(sim >= s.shaft_load_n.static_n.bottom_rated, "{sim}");
    assert!((shaft_load(3.0, 4.0, PI) - 7.0).abs() < EXACT);
}
