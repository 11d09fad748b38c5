//! Every shipped problem simulates (issue 3, test 6): the baseline design — or, for a problem without
//! one, the lightest corner of its design space — in every load case, with physically sane results.

use hoistopt::motion::Jerks;
use hoistopt::problem::{Design, Problem, TravelDirection};
use hoistopt::sim::simulate;

/// Rest-to-rest: the car ends at the far landing (the profile's end tolerance is 1e-9 m).
const TRAVEL_END_TOL_M: f64 = 1e-6;
/// The trip starts in static equilibrium, so the dynamic displacement starts at zero (round-off of the
/// static solve on a stretch of a few cm).
const D_DYN_START_TOL_M: f64 = 1e-9;

#[test]
fn every_shipped_problem_simulates_in_every_case() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/problems");
    let mut n = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let p = Problem::from_toml_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        let d = p.baseline.clone().unwrap_or_else(|| Design {
            frame_mass: p.design.frame_mass[0],
            rope_count: p.design.rope_count[0],
            rope: p.design.ropes[0].clone(),
            jerks: Jerks::uniform(p.design.jerk[0]),
            balance: None,
        });
        for case in &p.cases {
            let r = simulate(&p, &d, case, &p.model)
                .unwrap_or_else(|e| panic!("{} {}: {e}", path.display(), case.label()));
            let s = &r.series;
            let name = format!("{} {}", path.display(), case.label());
            assert!(s.t.len() > 1000, "{name}: too few samples");
            for col in [
                &s.car_accel,
                &s.car_accel_vib,
                &s.disp_dyn,
                &s.tension_sheave,
            ] {
                assert!(
                    col.iter().all(|x| x.is_finite()),
                    "{name}: non-finite output"
                );
            }
            // Rest-to-rest: the distance travelled ends at H whatever the direction.
            let h = p.hoistway.travel;
            let end = *s.travel.last().unwrap();
            assert!(
                (end - h).abs() < TRAVEL_END_TOL_M,
                "{name}: travel ends at {end}"
            );
            // The span runs between l_top + H and l_top (model.md §2).
            let (l0, l1) = (s.span[0], *s.span.last().unwrap());
            let (lt, lb) = (p.hoistway.top_span, p.hoistway.top_span + h);
            match case.direction {
                TravelDirection::Up => assert!(
                    (l0 - lb).abs() < 1e-9 && (l1 - lt).abs() < TRAVEL_END_TOL_M,
                    "{name}"
                ),
                TravelDirection::Down => assert!(
                    (l0 - lt).abs() < 1e-9 && (l1 - lb).abs() < TRAVEL_END_TOL_M,
                    "{name}"
                ),
            }
            assert!(
                s.disp_dyn[0].abs() < D_DYN_START_TOL_M,
                "{name}: d_dyn(0) = {}",
                s.disp_dyn[0]
            );
            // The shipped designs keep every rope taut (a design property, checked by `solve`).
            assert!(!r.summary.slack, "{name}: slack rope");
            n += 1;
        }
    }
    assert!(
        n >= 12,
        "expected at least 12 (problem, case) pairs, got {n}"
    );
}
