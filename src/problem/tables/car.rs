//! `[car]`: the cabin mass without frame and load \[kg\], the rated load \[kg\] (both required and
//! positive) and the travelling cable's mass per metre carried by the car \[kg/m\] (default 0 = none,
//! not negative).

use crate::problem::errors::Errs;
use crate::problem::plausible::range::{Range, G_KG, G_PER_M, TONNE};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// `\[car\]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawCar {
    /// Car without frame and load \[kg\].
    #[schemars(required, extend("x-unit" = "kg", "exclusiveMinimum" = 0.0))]
    pub cabin_mass: Option<f64>,
    /// Rated load \[kg\].
    #[schemars(required, extend("x-unit" = "kg", "exclusiveMinimum" = 0.0))]
    pub rated_load: Option<f64>,
    /// Travelling-cable mass per metre carried by the car [kg/m], ≥ 0 (default 0 = none).
    #[schemars(extend("x-unit" = "kg/m", "minimum" = 0.0, "default" = 0.0))]
    pub travelling_cable: Option<f64>,
}

/// The car (cabin without frame, and its rated load).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Car {
    /// Cabin mass without frame and load \[kg\].
    pub cabin_mass: f64,
    /// Rated load \[kg\].
    pub rated_load: f64,
    /// Travelling-cable mass per metre carried by the car [kg/m] (0 = none).
    pub travelling_cable: f64,
}

/// The plausibility ranges of the table's keys ([`crate::problem::plausible`]).
pub const RANGES: &[Range] = &[
    Range {
        key: "car.cabin_mass",
        unit: "kg",
        possible: [10.0, 1.0e5],
        typical: [150.0, 1.0e4],
        slips: &[TONNE, G_KG],
        zero_is_none: false,
    },
    Range {
        key: "car.rated_load",
        unit: "kg",
        possible: [10.0, 1.0e5],
        typical: [100.0, 1.0e4],
        slips: &[TONNE, G_KG],
        zero_is_none: false,
    },
    Range {
        key: "car.travelling_cable",
        unit: "kg/m",
        // Flat and round travelling cables weigh 0.2 to 3 kg/m; 0 = none.
        possible: [0.0, 50.0],
        typical: [0.0, 5.0],
        slips: &[G_PER_M],
        zero_is_none: false,
    },
];

/// The table's numbers for the plausibility screen, with their key paths.
pub fn file_values(c: &RawCar, put: &mut dyn FnMut(&str, Option<f64>)) {
    put("car.cabin_mass", c.cabin_mass);
    put("car.rated_load", c.rated_load);
    put("car.travelling_cable", c.travelling_cable);
}

/// The table's numeric keys that may be absent from a file and still be set by `sweep --set`
/// (their defaults apply when absent).
pub const OPTIONAL_NUMERIC: &[&str] = &["car.travelling_cable"];

/// `[car]` (a missing required key is recorded and taken as 0 here).
pub(in crate::problem) fn validate_car(e: &mut Errs, car: Option<&RawCar>) -> Car {
    let car = car.cloned().unwrap_or_default();
    let cabin_mass = e.req("car.cabin_mass", &car.cabin_mass, "kg");
    let rated_load = e.req("car.rated_load", &car.rated_load, "kg");
    cabin_mass.map(|x| e.positive("car.cabin_mass", x, "kg"));
    rated_load.map(|x| e.positive("car.rated_load", x, "kg"));
    let travelling_cable = car.travelling_cable.unwrap_or(0.0);
    e.non_negative("car.travelling_cable", travelling_cable, "kg/m");
    Car {
        cabin_mass: cabin_mass.unwrap_or_default(),
        rated_load: rated_load.unwrap_or_default(),
        travelling_cable,
    }
}
