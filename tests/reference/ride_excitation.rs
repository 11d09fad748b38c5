//! The governing vibration figure split by excitation (`assess::ride`): the profile-alone step
//! against an independent run of the problem with the runout and the ripple removed from its
//! `[machine]`, the full step against the evaluation, the linearity of the car's response in the
//! runout, and the runout at the limit against a run of the problem with that runout.

use hoistopt::api::{design, DesignOverrides, ProblemBuilder};
use hoistopt::assess::ride::{excitation_shares, TO_LIMIT_REL_TOL};
use hoistopt::assess::{evaluate, simulate};
use hoistopt::problem::Problem;

/// The template's lift shortened to 30 m at 4 m/s, one case (up, empty car), 4 modes, with a
/// 0.15 mm sheave runout so that the runout governs the ride (the template's coupled drive: 4 Hz
/// speed loop, 6th-order 1 % torque ripple).
fn lift() -> ProblemBuilder {
    ProblemBuilder::template()
        .set("hoistway.travel", 30.0)
        .set("cases.load_fractions", vec![0.0])
        .set("cases.directions", vec!["up"])
        .set("model.modes", 4)
        .set("machine.eccentricity", 1.5e-4)
}

fn built(b: &ProblemBuilder) -> Problem {
    b.build().expect("a valid problem")
}

/// The maximum p-p vibration of the one case of `p` at its baseline [m/s²].
fn pp_max(p: &Problem) -> f64 {
    let d = design(p, &DesignOverrides::default()).unwrap();
    let (ev, _) = evaluate(p, &d, &p.model, &p.comfort).unwrap();
    ev.cases[0].comfort.vibration_pp_max_mps2
}

#[test]
fn profile_alone_matches_the_problem_without_drive_excitations_and_the_runout_acts_linearly() {
    let b = lift();
    let p = built(&b);
    let d = design(&p, &DesignOverrides::default()).unwrap();
    let (ev, _) = evaluate(&p, &d, &p.model, &p.comfort).unwrap();
    let r = excitation_shares(&p, &d, &ev, &p.model, &p.comfort)
        .unwrap()
        .expect("a vibration constraint is evaluated");
    assert!(r.drive_excitations);
    assert_eq!(r.steps.len(), 3);
    let pp = |i: usize| r.steps[i].vibration_pp_max_mps2;
    eprintln!(
        "constraint {} figure {} limit {}; steps pp {:?}; shares {:?}; to_limit {:?}",
        r.constraint,
        r.figure_mps2,
        r.limit_mps2,
        (pp(0), pp(1), pp(2)),
        r.steps.iter().map(|s| s.share).collect::<Vec<_>>(),
        r.to_limit
    );
    // The full step is the evaluation's own figure (same run, deterministic simulation).
    assert_eq!(pp(2), ev.cases[0].comfort.vibration_pp_max_mps2);
    // Independent path: the problem file without runout and ripple, evaluated from scratch, gives
    // the profile-alone step (same simulation path, so equal to rounding).
    let quiet = built(
        &b.clone()
            .set("machine.eccentricity", 0.0)
            .remove("machine.ripple"),
    );
    let f_quiet = pp_max(&quiet);
    assert!(
        (f_quiet - pp(0)).abs() <= 1e-9 * f_quiet.max(1e-6),
        "profile alone {} vs no drive excitation {f_quiet}",
        pp(0)
    );
    // The quiet run's A95 rests on a handful of p-p values (2 in the constant regions): it is
    // flagged, and with fewer than 20 values the nearest rank ceil(0.95 n) = n makes it the maximum.
    let dq = design(&quiet, &DesignOverrides::default()).unwrap();
    let (evq, _) = evaluate(&quiet, &dq, &quiet.model, &quiet.comfort).unwrap();
    let cq = &evq.cases[0].comfort;
    assert!(cq.vibration_pp_count < 20, "{}", cq.vibration_pp_count);
    assert!(cq.vibration_pp_few_peaks);
    assert_eq!(cq.vibration_pp_a95_mps2, cq.vibration_pp_max_mps2);
    assert_eq!(
        r.few_peaks_cases.is_empty(),
        !ev.cases[0].comfort.vibration_pp_few_peaks
    );
    // The shares add up to one by construction (increments over the full figure).
    let sum: f64 = r.steps.iter().map(|s| s.share).sum();
    assert!((sum - 1.0).abs() < 1e-12, "shares sum {sum}");

    // Linearity in the runout: the runout-driven part of the car acceleration (the run with the
    // runout minus the run without, ripple removed) doubles with the runout. The model is linear
    // in e (docs/model.md §8.2); the residual is the integrator's rounding (observed 1.2e-12 of the
    // runout-driven part, asserted at about 3 times that).
    let no_ripple = b.clone().remove("machine.ripple");
    let series = |e: f64| {
        let q = built(&no_ripple.clone().set("machine.eccentricity", e));
        simulate(&q, &d, &q.cases[0], &q.model).unwrap().series
    };
    let (s0, s1, s2) = (series(0.0), series(1.5e-4), series(3.0e-4));
    let mut worst = 0.0f64;
    let mut scale = 0.0f64;
    for k in 0..s0.car_accel.len() {
        let d1 = s1.car_accel[k] - s0.car_accel[k];
        let d2 = s2.car_accel[k] - s0.car_accel[k];
        worst = worst.max((d2 - 2.0 * d1).abs());
        scale = scale.max(d2.abs());
    }
    eprintln!("linearity: max |d(2e) - 2 d(e)| = {worst:e}, max |d(2e)| = {scale:e}");
    assert!(scale > 1e-3, "the runout drives the car: {scale}");
    assert!(
        worst <= 4e-12 * scale,
        "runout-driven part not linear: {worst} of {scale}"
    );
}

#[test]
fn the_runout_at_the_limit_brings_the_figure_to_the_limit() {
    // No ripple and a 1.2 mm runout, so that the runout governs (at 0.6 mm the profile's own
    // transients at the regions' edges still give the larger share: 0.099 of 0.173 m/s²); the p-p
    // limit halfway between the figure without runout and the figure with it, so that a runout
    // between 0 and 1.2 mm brings the figure to it (the A95 limit out of the way).
    let e = 1.2e-3;
    let base = lift()
        .remove("machine.ripple")
        .set("limits.vibration_a95", 10.0);
    let f0 = pp_max(&built(&base.clone().set("machine.eccentricity", 0.0)));
    let f1 = pp_max(&built(&base.clone().set("machine.eccentricity", e)));
    let b = base
        .set("machine.eccentricity", e)
        .set("limits.vibration_pp", 0.5 * (f0 + f1));
    let p = built(&b);
    let d = design(&p, &DesignOverrides::default()).unwrap();
    let (ev, _) = evaluate(&p, &d, &p.model, &p.comfort).unwrap();
    let r = excitation_shares(&p, &d, &ev, &p.model, &p.comfort)
        .unwrap()
        .unwrap();
    eprintln!(
        "f0 {f0} f1 {f1}; governing {} {}; steps {:?}; without {:?}; to_limit {:?}",
        r.constraint, r.governing_excitation, r.steps, r.without_governing_mps2, r.to_limit
    );
    assert_eq!(r.constraint, "vibration_pp");
    assert_eq!(r.governing_excitation, "runout");
    let t = r
        .to_limit
        .as_ref()
        .expect("the figure without runout is below the limit");
    assert!(t.converged);
    assert!(t.amplitude > 0.0 && t.amplitude < e, "{}", t.amplitude);
    // Independent check: the problem with that runout, evaluated from scratch.
    let at = built(&b.clone().set("machine.eccentricity", t.amplitude));
    let (ev_at, _) = evaluate(&at, &d, &at.model, &at.comfort).unwrap();
    let c = ev_at
        .constraints
        .iter()
        .find(|c| c.name.as_str() == r.constraint)
        .unwrap();
    assert!(
        (c.value - r.limit_mps2).abs() <= TO_LIMIT_REL_TOL * r.limit_mps2,
        "{} at the runout found vs limit {}",
        c.value,
        r.limit_mps2
    );
}
