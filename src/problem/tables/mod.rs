//! One home per table of the problem file: each file holds, for its table, the serde mirror (`Raw…`,
//! whose doc comments and `schemars` attributes make the JSON Schema), the validated form (SI units,
//! each field's unit in its doc comment), the validation (every failure an error naming key, value
//! with unit and rule), the plausibility ranges of its keys (`RANGES`, read by
//! [`super::plausible`]), the numbers the plausibility screen reads (`file_values`) and the optional
//! numeric keys `sweep --set` may set (`OPTIONAL_NUMERIC`).
//!
//! [`super::raw::RawProblem`] holds the tables, [`super::validate()`] calls their validations in the
//! file's order, and [`super::Problem`] holds their validated forms; the types are re-exported there.

pub mod car;
pub mod cases;
pub mod comfort;
pub mod compensation;
pub mod counterweight;
pub mod damping;
pub mod drive;
pub mod hoistway;
pub mod limits;
pub mod machine;
pub mod model;
pub mod objective;
pub mod ropes;
pub mod solver;

pub use car::{Car, RawCar};
pub use cases::{Case, RawCases};
pub use comfort::RawComfort;
pub use compensation::{Compensation, RawCompensation};
pub use counterweight::{Counterweight, CounterweightMass, RawCounterweight};
pub use damping::{Damping, RawDamping};
pub use drive::{Drive, RawDrive, MAX_WRAP_ANGLE_DEG};
pub use hoistway::{Hoistway, RawHoistway};
pub use limits::{Limits, RawLimits, RawSafety};
pub use machine::{
    EmergencyStop, Machine, RawEmergencyStop, RawMachine, RawRipple, Ripple,
    DEFAULT_SPEED_LOOP_DAMPING, MAX_RIPPLE_HARMONICS,
};
pub use model::RawModel;
pub use objective::{Objective, ParetoAgainst, RawObjective};
pub use ropes::RawRope;
pub use solver::{RawSolver, SolverMethod, SolverSettings};

/// Whether `key` is a numeric key of some table that a file may leave out and `sweep --set` may
/// still set (its default applies when absent): the union of the tables' `OPTIONAL_NUMERIC`.
pub fn is_optional_numeric(key: &str) -> bool {
    [
        hoistway::OPTIONAL_NUMERIC,
        car::OPTIONAL_NUMERIC,
        drive::OPTIONAL_NUMERIC,
        compensation::OPTIONAL_NUMERIC,
        counterweight::OPTIONAL_NUMERIC,
        damping::OPTIONAL_NUMERIC,
        ropes::OPTIONAL_NUMERIC,
        cases::OPTIONAL_NUMERIC,
        limits::OPTIONAL_NUMERIC,
        machine::OPTIONAL_NUMERIC,
        model::OPTIONAL_NUMERIC,
        comfort::OPTIONAL_NUMERIC,
        solver::OPTIONAL_NUMERIC,
    ]
    .iter()
    .any(|keys| keys.contains(&key))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::schema::json_schema;

    /// Each table's ranges, by the table's name.
    fn ranges_by_table() -> Vec<(&'static str, &'static [crate::problem::plausible::Range])> {
        vec![
            ("hoistway", hoistway::RANGES),
            ("car", car::RANGES),
            ("drive", drive::RANGES),
            ("compensation", compensation::RANGES),
            ("counterweight", counterweight::RANGES),
            ("damping", damping::RANGES),
            ("rope", ropes::RANGES),
            ("cases", cases::RANGES),
            ("limits", limits::RANGES),
            ("machine", machine::RANGES),
            ("model", model::RANGES),
            ("comfort", comfort::RANGES),
        ]
    }

    #[test]
    fn each_table_states_the_ranges_of_its_own_keys_only() {
        // `[emergency_stop]` shares machine.rs (the stop needs the machine's inertia).
        for (table, ranges) in ranges_by_table() {
            for r in ranges {
                let head = r.key.split('.').next().unwrap_or_default();
                let own = head == table || (table == "machine" && head == "emergency_stop");
                assert!(own, "{} is in the ranges of [{table}]", r.key);
            }
        }
    }

    #[test]
    fn optional_numeric_keys_are_optional_numbers_of_the_schema() {
        // The keys `sweep --set` may add to a file that omits them: each a number of the problem
        // file's schema that its table does not require (else the file would already hold it).
        let schema = json_schema();
        let all = [
            hoistway::OPTIONAL_NUMERIC,
            car::OPTIONAL_NUMERIC,
            drive::OPTIONAL_NUMERIC,
            compensation::OPTIONAL_NUMERIC,
            counterweight::OPTIONAL_NUMERIC,
            damping::OPTIONAL_NUMERIC,
            limits::OPTIONAL_NUMERIC,
            model::OPTIONAL_NUMERIC,
            solver::OPTIONAL_NUMERIC,
        ]
        .concat();
        // The 22 keys sweep.rs listed before each table declared its own.
        assert_eq!(all.len(), 22);
        for key in &all {
            assert!(is_optional_numeric(key), "{key}");
            let (table, name) = key.split_once('.').unwrap();
            let t = &schema["properties"][table];
            let ty = t["properties"][name]["type"].as_str().unwrap_or_default();
            assert!(ty == "number" || ty == "integer", "{key}: {ty}");
            let required = t["required"].as_array().cloned().unwrap_or_default();
            let is_required = required.iter().any(|r| r == name);
            // counterweight.top_span is required once [counterweight] is given, but the table
            // itself is optional: `sweep --set` may add it with the table.
            assert!(!is_required || *key == "counterweight.top_span", "{key}");
        }
        assert!(!is_optional_numeric("drive.speed"));
        assert!(!is_optional_numeric("hoistway.travel"));
    }
}
