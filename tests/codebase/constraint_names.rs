//! The constraints' names in every output are the ones docs/outputs.md lists (`constraints` of
//! `simulation.json` and `results.json`): `ConstraintId` serialises and displays as them, and
//! each has its own words (`label`).

use hoistopt::assess::ConstraintId;
use hoistopt::quantity::Kind;
use hoistopt::traction::Condition;

#[test]
fn every_constraint_id_serialises_to_its_documented_name() {
    // The names of docs/outputs.md (`traction:<condition>` with EN 81-50 5.11.2.2's four
    // conditions as `traction::Condition::name` writes them) and of the stop constraints.
    let expected = [
        (ConstraintId::SafetyFactor, "safety_factor"),
        (ConstraintId::RopeCount, "rope_count"),
        (ConstraintId::DRatio, "d_ratio"),
        (ConstraintId::NoSlack, "no_slack"),
        (ConstraintId::PulleyDRatio, "pulley_d_ratio"),
        (ConstraintId::VibrationPp, "vibration_pp"),
        (ConstraintId::VibrationA95, "vibration_a95"),
        (ConstraintId::Acceleration, "acceleration"),
        (
            ConstraintId::Traction(Condition::Loading),
            "traction:loading",
        ),
        (
            ConstraintId::Traction(Condition::BrakingLoadedDown),
            "traction:braking-loaded-down",
        ),
        (
            ConstraintId::Traction(Condition::BrakingEmptyUp),
            "traction:braking-empty-up",
        ),
        (
            ConstraintId::Traction(Condition::Stalled),
            "traction:stalled",
        ),
        (ConstraintId::TractionDynamic, "traction:dynamic"),
        (ConstraintId::GroovePressure, "groove_pressure"),
        (ConstraintId::FlightTime, "flight_time"),
        (ConstraintId::StopTraction, "stop_traction"),
        (ConstraintId::StopSlack, "stop_slack"),
        (ConstraintId::StopDeceleration, "stop_deceleration"),
        (ConstraintId::StopHeld, "stop_held"),
    ];
    for (id, name) in expected {
        assert_eq!(serde_json::to_string(&id).unwrap(), format!("\"{name}\""));
        assert_eq!(id.to_string(), name);
        // Every constraint has its own words, and the label with its key names it.
        assert_eq!(id.label_key(), format!("{} (`{name}`)", id.label()));
    }
    let mut labels: Vec<&str> = expected.iter().map(|(id, _)| id.label()).collect();
    labels.sort_unstable();
    labels.dedup();
    assert_eq!(labels.len(), expected.len(), "labels are distinct");
    assert_eq!(
        ConstraintId::SafetyFactor.label_key(),
        "Rope safety factor (`safety_factor`)"
    );
    // A rope count is a count whatever its unit string; the others take their unit's kind.
    assert_eq!(ConstraintId::RopeCount.kind("-"), Kind::Count);
    assert_eq!(ConstraintId::SafetyFactor.kind("-"), Kind::of_unit("-"));
    for c in Condition::ALL {
        assert_eq!(
            ConstraintId::traction(c.name()),
            Some(ConstraintId::Traction(c))
        );
    }
    // Strict minima (a tension at zero has gone slack) are the two slack constraints.
    let strict: Vec<&str> = expected
        .iter()
        .filter(|(id, _)| id.strict())
        .map(|(_, n)| *n)
        .collect();
    assert_eq!(strict, ["no_slack", "stop_slack"]);
}
