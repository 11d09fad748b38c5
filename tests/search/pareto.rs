//! `objective.minimize = "pareto"` end to end on a cheap problem (the shipped mid-rise Pareto problem
//! cut to 20 m of travel, 3 modes, a 5 ms step, one load case, up at rated load, and no emergency
//! stops): the front has at least 12 points,
//! every one feasible when simulated again from scratch in every scenario and against every limit,
//! pairwise non-dominated with flight time strictly rising and vibration strictly falling, the knee
//! (the recommendation) is one of them, and `results.json` and `pareto.svg` carry the front.

use crate::hardening;
use hardening::*;

use hoistopt::assess::evaluate;
use hoistopt::comfort::ComfortSettings;
use hoistopt::motion::Jerks;
use hoistopt::problem::{Design, Problem};

/// The cheap variant of `problems/midrise-60m-pareto.toml`. Without `[emergency_stop]` (and the
/// `[machine]` inertia that only the stops use) every design is evaluated by its trips alone: the
/// front's properties (feasible, non-dominated, the knee among its points) hold for whatever
/// constraints the evaluation has, and the stops in the search are tested by `solve_stops` and
/// `stop_price`.
fn cheap_text() -> String {
    let t = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/midrise-60m-pareto.toml"),
    )
    .unwrap();
    let t = without_table(&without_table(&t, "emergency_stop"), "machine");
    let t = set_line(&t, "travel", "travel = 20.0");
    let t = set_line(&t, "load_fractions", "load_fractions = [1.0]");
    let t = set_line(&t, "directions", "directions = [\"up\"]");
    t + "\n[model]\nmodes = 3\ntime_step = 0.005\n"
}

#[test]
fn the_front_is_feasible_non_dominated_and_holds_the_knee() {
    let dir = tempfile::tempdir().unwrap();
    let toml = cheap_text();
    let f = write(dir.path(), &toml);
    let out = dir.path().join("out");
    let o = run_out("solve", &f, &out);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(out.join("pareto.svg").exists());
    let svg = std::fs::read_to_string(out.join("pareto.svg")).unwrap();
    assert!(svg.contains("<svg") && svg.contains("flight time"));
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    let front = doc["pareto"]
        .as_array()
        .expect("results.json has the pareto list");
    // The requirement: at least 12 non-dominated points.
    assert!(front.len() >= 12, "{} points", front.len());
    let problem = Problem::from_toml_str(&toml).unwrap();
    let comfort = ComfortSettings::default();
    let mut pts = Vec::new();
    for p in front {
        let d = &p["design"];
        let design = Design {
            frame_mass: d["frame_mass"].as_f64().unwrap(),
            rope_count: d["rope_count"].as_u64().unwrap() as u32,
            rope: d["rope"].as_str().unwrap().to_string(),
            jerks: Jerks::uniform(d["jerks"][0].as_f64().unwrap()),
            balance: None,
        };
        let (ev, _) = evaluate(&problem, &design, &problem.model, &comfort).unwrap();
        // Feasible from scratch: every limit in every scenario and case.
        assert!(
            ev.feasible,
            "{design:?}: {:?}",
            ev.constraints
                .iter()
                .filter(|c| !c.pass)
                .collect::<Vec<_>>()
        );
        // The listed figures are the re-simulated ones (deterministic simulator: equal to 1e-12).
        let (t, v) = (
            p["flight_time_s"].as_f64().unwrap(),
            p["vibration_pp_mps2"].as_f64().unwrap(),
        );
        assert!((ev.flight_time_s - t).abs() <= 1e-12 * t);
        assert!((ev.objective - v).abs() <= 1e-12 * v);
        assert!((ev.moving_mass_kg - p["moving_mass_kg"].as_f64().unwrap()).abs() <= 1e-9);
        pts.push((t, v));
    }
    // Sorted by flight time: strictly rising trip, strictly falling vibration, hence pairwise
    // non-dominated.
    for w in pts.windows(2) {
        assert!(w[0].0 < w[1].0 && w[0].1 > w[1].1, "{w:?}");
    }
    for (i, a) in pts.iter().enumerate() {
        for (j, b) in pts.iter().enumerate() {
            assert!(
                i == j || !(b.0 <= a.0 && b.1 <= a.1),
                "{b:?} dominates {a:?}"
            );
        }
    }
    // The knee is one of the points, and it is the recommended design.
    let k = doc["pareto_knee"]["knee"].as_u64().expect("a knee") as usize;
    assert!(
        k > 0 && k + 1 < front.len(),
        "the knee is an interior point"
    );
    assert_eq!(front[k]["knee"], true);
    assert_eq!(doc["recommended"]["design"], front[k]["design"]);
    // Spread: no gap between neighbours exceeds half the front's normalised extent (observed 0.37,
    // 17 points, 14 levels).
    assert!(doc["pareto_knee"]["largest_gap"].as_f64().unwrap() < 0.5);
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("## Pareto front") && md.contains("knee: recommended"));
}

#[test]
fn pareto_needs_a_uniform_jerk_and_the_search() {
    let dir = tempfile::tempdir().unwrap();
    for (key, line) in [
        ("jerk_mode", "jerk_mode = \"corners\""),
        (
            "minimize",
            "minimize = \"pareto\"\n[solver]\nmethod = \"grid\"",
        ),
    ] {
        let t = set_line(&cheap_text(), key, line);
        let f = write(dir.path(), &t);
        let o = run(&["check".as_ref(), f.as_os_str()]);
        assert_eq!(o.status.code(), Some(2), "{}", text(&o));
        assert!(text(&o).contains("objective.minimize"), "{}", text(&o));
    }
}
