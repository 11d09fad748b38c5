//! A binding stop constraint is priced as the trip constraints are: `stop_deceleration` at its
//! limit, with the frame mass the one free variable and the moving mass the objective, gets the
//! price of the one-constraint, one-variable envelope theorem, from evaluations with the stops.

use crate::hardening::seed_nominal_text;
use hoistopt::assess::ConstraintId;
use hoistopt::comfort::ComfortSettings;
use hoistopt::optimize::axes::Layout;
use hoistopt::optimize::explain::Priced;
use hoistopt::optimize::sensitivity::{sensitivities, Fidelity, Kind, PriceStatus, Recommended};
use hoistopt::optimize::solve::frame_window;
use hoistopt::optimize::{Bounds, SearchSettings};
use hoistopt::problem::{Design, Problem};

/// The seed problem, nominal scenario, 6 × seed-13 (rope count inside `5..7`, so no neighbouring
/// count is re-optimised), one case (down, rated load), the stops of the car going down with the
/// rated load, the moving mass the objective and the ride-quality limits far away, so that only
/// the stop deceleration can bind.
fn problem(stop_deceleration: f64) -> Problem {
    hoistopt::api::ProblemBuilder::from_toml_str(&seed_nominal_text())
        .set("design.ropes", vec!["seed-13"])
        .set("design.rope_count", vec![5, 7])
        .set("cases.load_fractions", vec![1.0])
        .set("cases.directions", vec!["down"])
        .set("emergency_stop.load_fractions", vec![1.0])
        .set("objective.minimize", "moving_mass")
        .set("limits.vibration_pp", 10.0)
        .set("limits.vibration_a95", 10.0)
        .set("limits.acceleration", 5.0)
        .set("limits.stop_deceleration", stop_deceleration)
        .build()
        .expect("valid problem")
}

fn design(p: &Problem, frame: f64) -> Design {
    let mut d = p.baseline.clone().expect("the seed has a [baseline]");
    d.rope = "seed-13".into();
    d.rope_count = 6;
    d.frame_mass = frame;
    d
}

/// Peak car deceleration of the stops of the design with frame `frame` [m/s²].
fn peak_deceleration(p: &Problem, frame: f64) -> f64 {
    let (ev, _) =
        hoistopt::stop::evaluate(p, &design(p, frame), &p.model, &ComfortSettings::default())
            .expect("stops run");
    ev.constraints
        .iter()
        .find(|c| c.name == hoistopt::assess::ConstraintId::StopDeceleration)
        .expect("stop_deceleration is a constraint")
        .value
}

#[test]
fn a_binding_stop_deceleration_is_priced_by_the_envelope_theorem() {
    let frame = 800.0;
    // The limit at the design's own peak deceleration: the constraint binds (margin 0).
    let v0 = peak_deceleration(&problem(100.0), frame);
    let p = problem(v0);
    let comfort = ComfortSettings::default();
    let d = design(&p, frame);
    let eval = |d: &Design, f: Fidelity<'_>| match f {
        Fidelity::FinalWithStops => hoistopt::stop::evaluate(&p, d, &p.model, &comfort)
            .ok()
            .map(|(e, _)| e),
        _ => hoistopt::assess::evaluate(&p, d, &p.model, &comfort)
            .ok()
            .map(|(e, _)| e),
    };
    let best = eval(&d, Fidelity::FinalWithStops).expect("evaluated");
    let jerk = d.jerks.0[0];
    // Frame free in 300..1300 kg, the jerk fixed (a zero-width range): one free variable.
    let bounds = Bounds {
        lo: vec![300.0, jerk],
        hi: vec![1300.0, jerk],
    };
    let x = [frame, jerk];
    let rope = p.rope("seed-13").expect("seed rope");
    let window = frame_window(&p, rope, 6, d.balance);
    let rec = Recommended {
        design: &d,
        layout: Layout::Uniform,
        x: &x,
        bounds: &bounds,
        window: &window,
    };
    let prices = sensitivities(&p, &rec, &best, &SearchSettings::default(), eval);
    let s = prices
        .iter()
        .find(|s| s.kind == Kind::Limit && s.item == Priced::Limit(ConstraintId::StopDeceleration))
        .unwrap_or_else(|| panic!("stop_deceleration priced: {prices:?}"));
    assert_eq!(s.status, PriceStatus::Priced, "{s:?}");
    // With one binding constraint V(m) <= V_lim and one free variable m, the moving mass
    // f = m + const has d f*/d V_lim = 1 / (dV/dm) (envelope theorem, d f/d m = 1). dV/dm here from
    // the stops' own peak deceleration by the module's documented rule (central differences at
    // 1e-3 and 5e-4 of the 1000 kg range, Richardson-combined): the multiplier algebra is then
    // exact to rounding. The peak of a stop is not smooth on a 10 kg scale (±10 kg gives
    // 1/(dV/dm) = +1.8e3 kg per m/s^2, ±1 kg −1.5e3), so the price is the local one.
    let (h1, r) = (1.0, 0.5);
    let d =
        |h: f64| (peak_deceleration(&p, frame + h) - peak_deceleration(&p, frame - h)) / (2.0 * h);
    let (a, c) = (d(h1), d(h1 * r));
    let dv_dm = (c - r * r * a) / (1.0 - r * r);
    let expected = 1.0 / dv_dm;
    let per_unit = s.per_unit.expect("a price");
    assert!(
        (per_unit - expected).abs() <= 1e-6 * expected.abs(),
        "price {per_unit} kg per m/s^2 against 1/(dV/dm) = {expected}"
    );
    let check = s
        .check
        .as_ref()
        .expect("the price is checked by an evaluation");
    assert!(check.predicted_change.is_finite() && check.evaluated_change.is_finite());
}
