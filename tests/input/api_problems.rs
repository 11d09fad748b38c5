//! The library's entry points on problems built in code: the builder, the structured field errors
//! (key, value, unit, rule as fields) and the `[comfort]` settings.

use hoistopt::api::{self, ProblemBuilder};
use hoistopt::comfort::ComfortSettings;
use hoistopt::problem::{DesignValue, FieldValue};

fn seed() -> ProblemBuilder {
    ProblemBuilder::from_toml_str(include_str!("../../problems/seed-108m.toml"))
}

#[test]
fn the_builder_sets_and_removes_keys() {
    // The seed's 6 m/s set to 5 m/s; without [machine] and [emergency_stop] the sheave is rigid.
    let p = seed()
        .set("drive.speed", 5.0)
        .remove("emergency_stop")
        .remove("machine")
        .build()
        .unwrap();
    assert_eq!(p.drive.speed, 5.0);
    assert!(p.machine.is_none() && p.emergency_stop.is_none());
}

#[test]
fn an_invalid_value_is_an_error_with_its_parts() {
    let e = seed().set("drive.speed", -6.0).build().unwrap_err();
    assert!(e.is_input());
    let fe = &e.field_errors()[0];
    assert_eq!(fe.key, "drive.speed");
    assert_eq!(fe.value, Some(FieldValue::Number(-6.0)));
    assert_eq!(fe.unit.as_deref(), Some("m/s"));
    assert_eq!(fe.rule, "must be positive");
    // The printed message is built from the same parts.
    assert_eq!(fe.message, "-6 m/s: must be positive");
    // A missing key: no value, the unit, the rule.
    let e = seed().remove("drive.speed").build().unwrap_err();
    let fe = e
        .field_errors()
        .iter()
        .find(|f| f.key == "drive.speed")
        .unwrap();
    assert_eq!((fe.value.as_ref(), fe.unit.as_deref()), (None, Some("m/s")));
    assert_eq!(fe.rule, "this key is required");
}

#[test]
fn a_unit_slip_names_value_unit_and_the_likely_slip() {
    // 3 s of rope loss time is outside the possible 0 to 0.2 s; 3 ms = 0.003 s is typical.
    let e = seed()
        .set("damping.rope_loss_time", 3.0)
        .build()
        .unwrap_err();
    let fe = e
        .field_errors()
        .iter()
        .find(|f| f.key == "damping.rope_loss_time")
        .unwrap();
    assert_eq!(fe.value, Some(FieldValue::Number(3.0)));
    assert_eq!(fe.unit.as_deref(), Some("s"));
    assert!(
        fe.rule.starts_with("outside the possible range 0 to 0.2 s"),
        "{}",
        fe.rule
    );
    assert!(
        fe.rule.contains("did you mean 3 ms = 0.003?"),
        "{}",
        fe.rule
    );
}

#[test]
fn without_comfort_the_settings_are_the_defaults() {
    let p = seed().build().unwrap();
    assert_eq!(p.comfort, ComfortSettings::default());
    assert_eq!(api::comfort(&p), ComfortSettings::default());
}

#[test]
fn comfort_keys_set_the_analysis() {
    let p = seed()
        .set("comfort.sample_rate", 4096.0)
        .set("comfort.accel_lowpass", 20.0)
        .set("comfort.jerk_lowpass_order", 4)
        .set("comfort.percentile", 99.0)
        .build()
        .unwrap();
    let c = &p.comfort;
    assert_eq!((c.sample_rate_hz, c.accel_lowpass_hz), (4096.0, 20.0));
    assert_eq!((c.jerk_lowpass_order, c.percentile), (4, 99.0));
    // Untouched keys keep the defaults (5 Hz jerk low-pass, second-order acceleration low-pass).
    assert_eq!((c.jerk_lowpass_hz, c.accel_lowpass_order), (5.0, 2));
}

#[test]
fn comfort_keys_are_checked_with_their_rules_and_ranges() {
    let key_of = |b: ProblemBuilder, key: &str| {
        let e = b.build().unwrap_err();
        e.field_errors()
            .iter()
            .find(|f| f.key == key)
            .cloned()
            .unwrap_or_else(|| panic!("no error for {key}: {e}"))
    };
    // Below the search's 256 Hz analysis rate.
    let fe = key_of(
        seed().set("comfort.sample_rate", 100.0),
        "comfort.sample_rate",
    );
    assert!(fe.rule.contains("at least 256 Hz"), "{}", fe.rule);
    // 2 (kHz meant) is refused with the kHz slip named: 2 kHz = 2000 Hz is typical.
    let fe = key_of(
        seed().set("comfort.sample_rate", 2.0),
        "comfort.sample_rate",
    );
    assert_eq!(fe.unit.as_deref(), Some("Hz"));
    // A low-pass at or above 128 Hz, the Nyquist frequency of 256 Hz.
    let fe = key_of(
        seed().set("comfort.accel_lowpass", 200.0),
        "comfort.accel_lowpass",
    );
    assert!(fe.rule.contains("below 128 Hz"), "{}", fe.rule);
    let fe = key_of(
        seed().set("comfort.accel_lowpass_order", 9),
        "comfort.accel_lowpass_order",
    );
    assert_eq!(fe.rule, "must be between 1 and 8");
    // A percentile written as a fraction: refused (below the possible 50 %), the slip named.
    let fe = key_of(seed().set("comfort.percentile", 0.95), "comfort.percentile");
    assert!(
        fe.rule.contains("did you mean 0.95 as a fraction = 95?"),
        "{}",
        fe.rule
    );
    // An unusual but possible rate is a warning, not an error.
    let p = seed().set("comfort.sample_rate", 512.0).build().unwrap();
    assert!(p.warnings.iter().any(|w| w.key == "comfort.sample_rate"));
}

#[test]
fn with_values_names_the_key_of_an_unknown_assignment() {
    let text = include_str!("../../problems/seed-108m.toml");
    let p = api::load_str(text, "seed").unwrap();
    let e = api::with_values(&p, text, &[("drive.sped".into(), 1.0)]).unwrap_err();
    assert_eq!(e.field_errors()[0].key, "drive.sped");
    let e = api::with_values(&p, text, &[("drive.speed".into(), -1.0)]).unwrap_err();
    let fe = &e.field_errors()[0];
    assert_eq!(
        (fe.key.as_str(), fe.value.clone()),
        ("drive.speed", Some(FieldValue::Number(-1.0)))
    );
}

#[test]
fn the_comfort_percentile_reaches_the_simulated_figures() {
    // With comfort.percentile = 100 the nearest-rank percentile of a set is its largest member, so
    // every "95" figure of a case equals its maximum (docs/checks.md, ride-quality metrics); the
    // report echoes the setting. One case, 4 modes, rigid sheave, one scenario: a short run.
    let p = seed()
        .remove("machine")
        .remove("emergency_stop")
        .remove("uncertainty")
        .set("model.modes", 4)
        .set("cases.load_fractions", vec![1.0])
        .set("cases.directions", vec!["up"])
        .set("comfort.percentile", 100.0)
        .build()
        .unwrap();
    let d = api::design(&p, &api::DesignOverrides::default()).unwrap();
    let sim = api::simulate(&p, &d, &p.model).unwrap();
    let c = &sim.evaluation.cases[0].comfort;
    assert_eq!(c.vibration_pp_a95_mps2, c.vibration_pp_max_mps2);
    assert_eq!(c.accel_a95_mps2, c.accel_max_mps2);
    assert_eq!(sim.summary["comfort_settings"]["percentile"], 100.0);
    // At the default 95 % the A95 lies at or below the maximum.
    let p95 = seed()
        .remove("machine")
        .remove("emergency_stop")
        .remove("uncertainty")
        .set("model.modes", 4)
        .set("cases.load_fractions", vec![1.0])
        .set("cases.directions", vec!["up"])
        .build()
        .unwrap();
    let sim = api::simulate(&p95, &d, &p95.model).unwrap();
    let c = &sim.evaluation.cases[0].comfort;
    assert!(c.vibration_pp_a95_mps2 <= c.vibration_pp_max_mps2);
}

#[test]
fn every_mode_count_from_one_simulates_and_the_sheave_tension_converges() {
    // The batched integrator's matrix envelope is built from the Galerkin entries that are not
    // zero; at small mode counts some integrals vanish exactly by symmetry, and `model.modes = 3`
    // on the seed once ended in a panic instead of a trip. Every count the key admits from 1 to 8
    // simulates, and the largest sheave tension (quasi-static plus the lowest modes) converges
    // with the mode count towards the 8-mode value (Galerkin convergence; observed: 2.7e-4
    // relative with one mode, 1.5e-6 from three modes on; tolerances about 3 times those).
    let trip = |modes: i64| {
        let p = seed()
            .remove("uncertainty")
            .remove("emergency_stop")
            .set("cases.load_fractions", vec![1.0])
            .set("cases.directions", vec!["up"])
            .set("model.modes", modes)
            .build()
            .unwrap();
        let sim = api::simulate(&p, &p.baseline.clone().unwrap(), &p.model).unwrap();
        sim.evaluation.cases[0].max_tension_n
    };
    let reference = trip(8);
    for modes in 1..=7 {
        let t = trip(modes);
        eprintln!("modes {modes}: max sheave tension {t} N against {reference} N");
        let tol = if modes >= 3 { 5e-6 } else { 1e-3 };
        assert!(
            (t - reference).abs() <= tol * reference,
            "modes {modes}: {t} N against {reference} N"
        );
    }
}

#[test]
fn a_refused_design_override_is_an_error_in_parts_named_by_flag_or_key() {
    // EN 81-20 5.5.2.2: at least two ropes; a frame mass must be positive. The parts are fields,
    // the command line's message names its flag, another caller names the override its own way.
    let p = seed().build().unwrap();
    let mut o = api::DesignOverrides::default();
    o.set("rope_count", DesignValue::Count(1)).unwrap();
    let e = api::design(&p, &o).unwrap_err();
    assert!(e.is_input());
    let api::ApiError::Override(oe) = &e else {
        panic!("not an override error: {e}")
    };
    assert_eq!(oe.what.key, "rope_count");
    assert_eq!(oe.value.as_deref(), Some("1"));
    assert_eq!(oe.rule, "at least 2 ropes are required (EN 81-20 5.5.2.2)");
    assert_eq!(
        e.to_string(),
        "--ropes 1: at least 2 ropes are required (EN 81-20 5.5.2.2)"
    );
    assert_eq!(
        oe.message("rope_count"),
        "rope_count 1: at least 2 ropes are required (EN 81-20 5.5.2.2)"
    );
    // Without a [baseline] and without the override: no value, the rule says what to do.
    let p = seed().remove("baseline").build().unwrap();
    let e = api::design(&p, &api::DesignOverrides::default()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "no [baseline] in the problem file and no --frame-mass given: state the design to evaluate"
    );
}
