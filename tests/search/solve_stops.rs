//! `solve` with the emergency stops as constraints: a brake that slips the ropes refuses the
//! design with the stop constraint named, and the report shows the stops.

use crate::hardening;
use hardening::*;
use hoistopt::assess::ConstraintId;
use hoistopt::comfort::ComfortSettings;
use hoistopt::optimize::explain::Binding;
use hoistopt::optimize::solve::{solve, Solution, SolveStatus};
use hoistopt::problem::Problem;
use std::f64::consts::PI;
use std::sync::OnceLock;

/// The seed problem, nominal scenario, one rope combination (6 × seed-13), one case (down, rated
/// load), stops of the car going down with the rated load at the two ends of the cruise, a 2 × 2
/// grid over frame mass and jerk, and the shipped 4 kN m brake with the stop traction a
/// constraint. The 4 kN m reach the sheave as a step (`brake_rise = 0`): the tension ratio jumps at
/// the brake's onset above e^(f α) (the shipped file's `limits.stop_traction` comment), so every
/// design slips.
fn problem() -> Problem {
    hoistopt::api::ProblemBuilder::from_toml_str(&seed_nominal_text())
        .set("design.ropes", vec!["seed-13"])
        .set("design.rope_count", vec![6, 6])
        .set("design.frame_mass", vec![500.0, 700.0])
        .set("cases.load_fractions", vec![1.0])
        .set("cases.directions", vec!["down"])
        .set("emergency_stop.load_fractions", vec![1.0])
        .set("emergency_stop.brake_rise", 0.0)
        .set("limits.stop_traction", true)
        .set("solver.method", "grid")
        .set("solver.grid_points", 2)
        .build()
        .expect("valid problem")
}

fn solved() -> &'static (Problem, Solution) {
    static S: OnceLock<(Problem, Solution)> = OnceLock::new();
    S.get_or_init(|| {
        let p = problem();
        let s = solve(&p, &ComfortSettings::default(), &|_, _| {}, &|_| {}).expect("solve runs");
        (p, s)
    })
}

/// `e^(f α)` of the seed's groove at rope speed `v`, from EN 81-50 5.11.2.3.1 (undercut U groove,
/// undercut angle β = 95°, seat angle γ = 30°) and 5.11.2.2.2 (emergency braking, μ = 0.1 /
/// (1 + v/10)), wrap α = 180°: written out here, independent of the library's traction module.
fn e_f_alpha(v: f64) -> f64 {
    let (beta, gamma) = (95f64.to_radians(), 30f64.to_radians());
    let mu = 0.1 / (1.0 + v.abs() / 10.0);
    let f = mu * 4.0 * ((gamma / 2.0).cos() - (beta / 2.0).sin())
        / (PI - beta - gamma - beta.sin() + gamma.sin());
    (f * PI).exp()
}

#[test]
fn a_brake_that_slips_the_ropes_refuses_the_design_on_stop_traction() {
    let (_, s) = solved();
    assert_eq!(s.status, SolveStatus::Infeasible);
    let ev = s.recommended_evaluation();
    let c = ev
        .constraints
        .iter()
        .find(|c| c.name == ConstraintId::StopTraction)
        .expect("stop_traction is a constraint");
    assert!(!c.pass, "{c:?}");
    assert!(
        s.binding
            .contains(&Binding::Constraint(ConstraintId::StopTraction)),
        "{:?}",
        s.binding
    );
    // Every design of the grid was refused for the same reason: the stop slips.
    for cand in &s.candidates {
        let e = cand.evaluation.as_ref().expect("evaluated");
        assert!(!e.feasible);
        assert!(e.stops.iter().all(|st| st.slip), "{:?}", e.stops);
    }
    // The physics: at the worst instant of each stop of the recommended design the simulated ratio
    // of the sheave tensions exceeds e^(f α) at the rim's speed there, computed from EN 81-50's
    // friction above (the model's own limit agrees to 1e-9; the ratio exceeds it by at least the
    // last step's growth, so it is asserted strictly above).
    assert_eq!(
        s.recommended_stops.len(),
        2,
        "one direction, one load, two positions"
    );
    for (r, run) in &s.recommended_stops {
        let sr = &run.series;
        let k = (run.command_index..sr.t.len())
            .max_by(|&a, &b| {
                (sr.ratio[a] / sr.ratio_limit[a]).total_cmp(&(sr.ratio[b] / sr.ratio_limit[b]))
            })
            .unwrap();
        let lim = e_f_alpha(sr.rim_speed[k]);
        assert!(
            (sr.ratio_limit[k] - lim).abs() <= 1e-9 * lim,
            "{}: model limit {} against EN 81-50 {lim}",
            r.label,
            sr.ratio_limit[k]
        );
        assert!(
            sr.ratio[k] > lim,
            "{}: ratio {} vs {lim}",
            r.label,
            sr.ratio[k]
        );
        assert!(r.slip && !r.pass, "{r:?}");
        // The slip comes at the brake's onset: within 0.1 s after the 0.2 s delay, when the rope
        // waves (2 l / c = 2 × 113 m / 3.2 km/s = 0.07 s) have not yet returned from the car.
        let dt = run.t_end_event.expect("slip instant") - r.t_command_s;
        assert!(
            (0.2..0.3).contains(&dt),
            "{}: slip {dt} s after the command",
            r.label
        );
    }
}

#[test]
fn the_report_has_a_stops_section_and_the_governing_stop_plot() {
    let (p, s) = solved();
    let files =
        hoistopt::api::report_files(p, "p.toml", s, None, hoistopt::report::CsvRate::default());
    let get = |name: &str| {
        files
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, t)| t.as_str())
            .unwrap_or_else(|| panic!("{name} missing"))
    };
    // One `stop-<label>.csv` per stop of the recommended design, the file `simulate` writes.
    for (r, run) in &s.recommended_stops {
        let csv = get(&format!("stop-{}.csv", r.label));
        assert_eq!(csv, hoistopt::stop::stop_csv(run), "{}", r.label);
        assert!(csv.starts_with("t_s,rim_travel_m,"), "{}", r.label);
    }
    let md = get("report.md");
    assert!(md.contains("## Stops"), "{md}");
    assert!(md.contains("![Governing emergency stop](stop.svg)"), "{md}");
    // The headline names the failing stop constraint with its stop.
    assert!(md.contains("stop_traction (case down-1.00-z"), "{md}");
    assert!(md.contains("EN 81-20 5.9.2.2.2.1"), "{md}");
    assert!(md.contains("static sink"), "{md}");
    let svg = get("stop.svg");
    assert!(
        svg.starts_with("<svg") || svg.contains("<svg"),
        "not an SVG"
    );
    assert!(svg.contains("e^(fα)"), "ratio limit line missing");
    let results: serde_json::Value = serde_json::from_str(get("results.json")).unwrap();
    let stops = results["emergency_stop"]
        .as_array()
        .expect("emergency_stop");
    assert_eq!(stops.len(), 2);
    assert_eq!(stops[0]["slip"], true);
    // The landing sink against ΔQ g l / (n EA) with l = l_top + H = 113 m, 1000 kg on 6 × 6 MN
    // (docs/model.md 11.4; the compensation factor is 1 + 1e-4): 30.8 mm.
    let sink = results["landing"]["sink_bottom_m"]
        .as_f64()
        .expect("landing");
    let closed = 1000.0 * 9.81 * 113.0 / (6.0 * 6.0e6);
    assert!((sink - closed).abs() <= 0.01 * closed, "{sink} vs {closed}");
}
