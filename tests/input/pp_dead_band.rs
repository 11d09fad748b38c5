//! `comfort.pp_dead_band`: the dead band of the peak-to-peak analysis' zero crossings [m/s²],
//! 0.5 mm/s² (half of the 1 mm/s² noise floor of the few-peaks flag) when not given, a negative or non-finite value refused with its key, value,
//! unit and rule.

use hoistopt::api::ProblemBuilder;
use hoistopt::problem::FieldValue;

fn seed() -> ProblemBuilder {
    ProblemBuilder::from_toml_str(include_str!("../../problems/seed-108m.toml"))
}

#[test]
fn the_dead_band_defaults_to_half_a_millimetre_and_reaches_the_settings() {
    // The default is PP_DEAD_BAND_MPS2 = PP_NOISE_FLOOR_MPS2 / 2 (src/comfort/mod.rs).
    let p = seed().build().unwrap();
    assert_eq!(p.comfort.pp_dead_band_mps2, 0.5e-3);
    assert_eq!(
        p.comfort.pp_dead_band_mps2,
        hoistopt::comfort::PP_NOISE_FLOOR_MPS2 / 2.0
    );
    let p = seed().set("comfort.pp_dead_band", 0.0).build().unwrap();
    assert_eq!(p.comfort.pp_dead_band_mps2, 0.0);
}

#[test]
fn a_negative_dead_band_is_refused_with_key_value_unit_and_rule() {
    let e = seed()
        .set("comfort.pp_dead_band", -1.0e-3)
        .build()
        .unwrap_err();
    assert!(e.is_input());
    let fe = e
        .field_errors()
        .iter()
        .find(|f| f.key == "comfort.pp_dead_band")
        .expect("the key is named");
    assert_eq!(fe.value, Some(FieldValue::Number(-1.0e-3)));
    assert_eq!(fe.unit.as_deref(), Some("m/s^2"));
    assert!(fe.rule.contains("at least 0"), "{}", fe.rule);
    assert!(fe.message.contains("-0.001 m/s²"), "{}", fe.message);
}
