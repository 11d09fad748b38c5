//! `objective.pareto_against = "moving_mass"` end to end: the seed lift (108 m, coupled drive with
//! runout and ripple, where a heavier frame buys a smoother ride) cut to one load case (up, empty
//! car), one (rope, count) combination, one jerk (0.5 m/s³: the frame mass is the variable this front
//! trades), no emergency stop, 4 modes and a 5 ms step. The front is non-dominated in
//! (moving mass, worst-case vibration) with the moving mass rising as the vibration falls, every
//! point is feasible when evaluated again from scratch, meets its level, and its moving mass is its
//! frame plus the combination's constant rope mass (the closed form behind the frame-mass bound).

use hoistopt::api::{solve, ProblemBuilder};
use hoistopt::assess::evaluate;
use hoistopt::problem::ParetoAgainst;
use std::sync::atomic::AtomicBool;

fn seed_against_mass() -> ProblemBuilder {
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/seed-108m.toml"),
    )
    .unwrap();
    ProblemBuilder::from_toml_str(&text)
        .remove("uncertainty")
        .remove("emergency_stop")
        .set("design.jerk", vec![0.5, 0.5])
        .set("cases.load_fractions", vec![0.0])
        .set("cases.directions", vec!["up"])
        .set("model.modes", 4)
        .set("model.time_step", 0.005)
        .set("design.ropes", vec!["8x19S-FC-12"])
        .set("design.rope_count", vec![7, 7])
        .set("baseline.rope", "8x19S-FC-12")
        .set("baseline.rope_count", 7)
        .set("objective.minimize", "pareto")
        .set("objective.pareto_against", "moving_mass")
}

#[test]
fn the_mass_front_is_feasible_non_dominated_and_trades_mass_for_ride() {
    let problem = seed_against_mass().build().unwrap();
    assert_eq!(problem.pareto_against, ParetoAgainst::MovingMass);
    let sol = solve(&problem, &|_, _| {}, &|_| {}, &AtomicBool::new(false)).unwrap();
    let front = sol.pareto.as_ref().expect("a Pareto run has a front");
    assert_eq!(front.against, ParetoAgainst::MovingMass);
    let p = &front.points;
    eprintln!(
        "{} points: {:?}",
        p.len(),
        p.iter()
            .map(|q| (q.moving_mass_kg, q.vibration_pp_mps2, q.level))
            .collect::<Vec<_>>()
    );
    assert!(p.len() >= 3, "{} points", p.len());
    // Non-dominated with the moving mass rising strictly as the vibration falls strictly.
    for w in p.windows(2) {
        assert!(w[0].moving_mass_kg < w[1].moving_mass_kg, "{w:?}");
        assert!(w[0].vibration_pp_mps2 > w[1].vibration_pp_mps2, "{w:?}");
    }
    // The moving mass is the frame plus the ropes of the one combination: the same constant
    // n rho (l_top + H) + n rho_c (H + l_pit) for every point (assess::moving_mass).
    let ropes = p[0].moving_mass_kg - p[0].design.frame_mass;
    assert!(ropes > 0.0);
    for q in p {
        assert!(
            (q.moving_mass_kg - q.design.frame_mass - ropes).abs() <= 1e-9 * ropes,
            "{q:?}"
        );
        // It meets the level it was found at (the frame-mass bound is exact); the knee's frame is
        // rounded to the nearest kilogram, so it may lie up to half a kilogram above its level.
        assert!(q.moving_mass_kg <= q.level * (1.0 + 1e-9) + 0.5, "{q:?}");
        // Feasible when evaluated again from scratch, with the same figures.
        let (ev, _) = evaluate(&problem, &q.design, &problem.model, &problem.comfort).unwrap();
        assert!(ev.feasible, "{:?}", q.design);
        assert_eq!(ev.moving_mass_kg, q.moving_mass_kg);
        assert!(
            (ev.objective - q.vibration_pp_mps2).abs() <= 1e-12 * q.vibration_pp_mps2,
            "{} vs {}",
            ev.objective,
            q.vibration_pp_mps2
        );
    }
    // The recommendation is the knee as a drawing states it: a frame mass of a whole kilogram
    // (stages::FRAME_MASS_STEP_KG), feasible when evaluated again (above, with every point), and the
    // design the solution recommends.
    let k = front.knee.expect("three or more points have a knee");
    let knee = &p[k].design;
    assert_eq!(knee.frame_mass, knee.frame_mass.round(), "{knee:?}");
    let rec = &sol.candidates[sol.recommended];
    let rec_ev = rec
        .evaluation
        .as_ref()
        .expect("the recommendation is evaluated");
    assert!(rec_ev.feasible);
    assert_eq!(rec_ev.design.frame_mass, knee.frame_mass);
}

#[test]
fn a_bad_pareto_axis_is_refused_with_key_value_and_rule() {
    let e = seed_against_mass()
        .set("objective.pareto_against", "mass")
        .build()
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("objective.pareto_against")
            && e.contains("\"mass\"")
            && e.contains("\"flight_time\" or \"moving_mass\""),
        "{e}"
    );
    let e = seed_against_mass()
        .set("objective.minimize", "vibration")
        .build()
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("objective.pareto_against") && e.contains("only with objective.minimize"),
        "{e}"
    );
}
