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
pub mod design;
pub mod drive;
pub mod hoistway;
pub mod limits;
pub mod machine;
pub mod model;
pub mod objective;
pub mod ropes;
pub mod solver;
pub mod uncertainty;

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
