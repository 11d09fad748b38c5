//! The registry of a design's named fields (`DESIGN_FIELDS`): every key set and read back, the
//! generic overrides of the library and of `simulate --design KEY=VALUE` checked against each
//! field's rule with the key, the value, its unit and the rule as parts.

use hoistopt::api::{self, ApiError, ProblemBuilder};
use hoistopt::motion::Jerks;
use hoistopt::problem::{DesignField, DesignForm, DesignValue, DESIGN_FIELDS};
use std::process::Command;

fn seed() -> ProblemBuilder {
    ProblemBuilder::from_toml_str(include_str!("../../problems/seed-108m.toml"))
}

/// A value of `field`'s form other than the seed's `[baseline]` (rope seed-13, 6 ropes, 540 kg,
/// jerk 0.5 m/s³, the file's balance 0.45), inside the field's rule.
fn other_value(field: &DesignField) -> DesignValue {
    match (field.form, field.key) {
        (DesignForm::Id, _) => DesignValue::Id("seed-13".into()),
        (DesignForm::Count, _) => DesignValue::Count(7),
        (DesignForm::Number, "balance") => DesignValue::Number(0.47),
        (DesignForm::Number, _) => DesignValue::Number(612.5),
        (DesignForm::Jerks, _) => DesignValue::Jerks(Jerks([0.8, 0.9, 1.0, 1.1])),
    }
}

#[test]
fn every_registered_key_is_set_and_read_back() {
    // Keys are unique, and `of` finds each; every field set on the baseline through the overrides
    // reads back exactly (set then get is the identity: no unit change, no rounding).
    let p = seed().build().unwrap();
    for (i, f) in DESIGN_FIELDS.iter().enumerate() {
        assert!(
            DESIGN_FIELDS[..i].iter().all(|g| g.key != f.key),
            "{}",
            f.key
        );
        assert_eq!(DesignField::of(f.key).unwrap().key, f.key);
    }
    assert!(DesignField::of("sheave_diameter").is_none());
    let mut o = api::DesignOverrides::default();
    for f in DESIGN_FIELDS {
        o.set(f.key, other_value(f)).unwrap();
    }
    let d = api::design(&p, &o).unwrap();
    for f in DESIGN_FIELDS {
        assert_eq!((f.get)(&d), Some(other_value(f)), "{}", f.key);
        // And directly on a design: set then get.
        let mut e = p.baseline.clone().unwrap();
        (f.set)(&mut e, other_value(f));
        assert_eq!((f.get)(&e), Some(other_value(f)), "{}", f.key);
    }
    // Without an override the baseline's values stand (the seed file: 540 kg, 6 ropes, 0.5 m/s³),
    // and a design keeps the file's counterweight (no balance of its own).
    let b = api::design(&p, &api::DesignOverrides::default()).unwrap();
    assert_eq!(b, p.baseline.clone().unwrap());
    assert_eq!(b.balance, None);
}

#[test]
fn a_generic_override_out_of_bounds_is_refused_with_its_parts() {
    let p = seed().build().unwrap();
    let refused = |key: &str, v: DesignValue| {
        let mut o = api::DesignOverrides::default();
        o.set(key, v).unwrap();
        match api::design(&p, &o).unwrap_err() {
            ApiError::Override(e) => e,
            e => panic!("not an override error: {e}"),
        }
    };
    // A frame mass must be positive [kg].
    let e = refused("frame_mass", DesignValue::Number(-5.0));
    assert_eq!(
        (e.what.key, e.value.as_deref(), e.unit, e.rule.as_str()),
        ("frame_mass", Some("-5"), "kg", "must be positive")
    );
    assert_eq!(e.to_string(), "--frame-mass -5 kg: must be positive");
    // The balance ratio q of `counterweight = cabin + frame + q * rated load` lies in [0, 1]
    // (the rule of design.balance and counterweight.balance); it has no flag of its own.
    let e = refused("balance", DesignValue::Number(1.5));
    assert_eq!((e.what.key, e.value.as_deref()), ("balance", Some("1.5")));
    assert_eq!(
        e.rule,
        "must lie in [0, 1] (counterweight = cabin + frame + q * rated_load)"
    );
    assert_eq!(
        e.to_string(),
        "--design balance 1.5: must lie in [0, 1] (counterweight = cabin + frame + q * rated_load)"
    );
    // Without a counterweight there is no balance ratio to set.
    let bare = seed()
        .remove("counterweight")
        .remove("machine")
        .remove("emergency_stop")
        .build()
        .unwrap();
    let mut o = api::DesignOverrides::default();
    o.set("balance", DesignValue::Number(0.45)).unwrap();
    let e = api::design(&bare, &o).unwrap_err();
    assert!(e.to_string().contains("needs a counterweight"), "{e}");
    // An unknown key and a value of another form are refused when set.
    let mut o = api::DesignOverrides::default();
    let e = o.set("sheave", DesignValue::Number(0.64)).unwrap_err();
    assert!(
        matches!(e, ApiError::Input(_)) && e.to_string().contains("frame_mass [kg]"),
        "{e}"
    );
    let e = o
        .set("frame_mass", DesignValue::Id("heavy".into()))
        .unwrap_err();
    assert_eq!(e.to_string(), "--frame-mass \"heavy\" kg: must be a number");
}

#[test]
fn simulate_takes_any_registered_key_as_design_key_value() {
    // The command line: a refused `--design` value exits 2 naming `--design KEY`, its value with
    // the unit and the rule (EN 81-20 5.5.2.2 for the rope count; [0, 1] for q).
    let dir = std::env::temp_dir().join(format!("hoistopt-design-fields-{}", std::process::id()));
    let run = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_hoistopt"))
            .arg("simulate")
            .arg(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/problems/seed-108m.toml"
            ))
            .args(args)
            .arg("--out")
            .arg(&dir)
            .output()
            .unwrap()
    };
    let cases: &[(&[&str], &str)] = &[
        (
            &["--design", "balance=1.5"],
            "--design balance 1.5: must lie in [0, 1] (counterweight = cabin + frame + q * rated_load)",
        ),
        (
            &["--design", "rope_count=1"],
            "--design rope_count 1: at least 2 ropes are required (EN 81-20 5.5.2.2)",
        ),
        (
            &["--design", "frame_mass=heavy"],
            "--design frame_mass heavy kg: must be a number",
        ),
        (&["--design", "sheave=0.64"], "unknown design key \"sheave\""),
        (
            &["--frame-mass", "600", "--design", "frame_mass=610"],
            "frame_mass is given twice",
        ),
    ];
    for (args, message) in cases {
        let o = run(args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(message), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    assert!(!dir.exists(), "a refused run writes nothing");
}
