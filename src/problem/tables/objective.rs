//! `[objective]`: what `solve` minimises (`"vibration"`, `"flight_time"`, `"moving_mass"` or
//! `"pareto"`) and, for a Pareto front, its second axis (`"flight_time"` \[s\] or `"moving_mass"`
//! \[kg\]). No numeric keys.

use crate::problem::errors::Errs;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// `\[objective\]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawObjective {
    /// What `solve` minimises: "vibration", "flight_time", "moving_mass" or "pareto" (the front of
    /// worst-case vibration against flight time, knee recommended).
    #[schemars(extend(
        "x-unit" = "-",
        "default" = "vibration",
        "enum" = ["vibration", "flight_time", "moving_mass", "pareto"]
    ))]
    pub minimize: Option<String>,
    /// The second axis of the Pareto front (with `minimize = "pareto"` only): "flight_time" (trip
    /// time, s) or "moving_mass" (frame + hoist ropes + compensation, kg).
    #[schemars(extend(
        "x-unit" = "-",
        "default" = "flight_time",
        "enum" = ["flight_time", "moving_mass"]
    ))]
    pub pareto_against: Option<String>,
}

/// What `solve` minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Objective {
    /// Worst-case max peak-to-peak vibration.
    Vibration,
    /// Trip time subject to all limits.
    FlightTime,
    /// Car frame + hoist ropes + compensation mass subject to all limits.
    MovingMass,
    /// The front of worst-case vibration against flight time or moving mass
    /// ([`ParetoAgainst`]; every other limit held); the knee of the front is recommended
    /// (`optimize::pareto`).
    Pareto,
}

/// The second axis of the Pareto front (`objective.pareto_against`), against the worst-case
/// vibration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ParetoAgainst {
    /// Trip time \[s\]: each level is a lower bound on the uniform jerk.
    #[default]
    FlightTime,
    /// Moving mass (frame + hoist ropes + compensation, `assess::moving_mass`) \[kg\]: within a
    /// (rope, count) combination it is the frame mass plus a constant, so each level is an upper
    /// bound on the frame mass.
    MovingMass,
}

/// `[objective]`.
pub(in crate::problem) fn validate_objective(e: &mut Errs, o: Option<&RawObjective>) -> Objective {
    match o.and_then(|o| o.minimize.as_deref()).unwrap_or("vibration") {
        "vibration" => Objective::Vibration,
        "flight_time" => Objective::FlightTime,
        "moving_mass" => Objective::MovingMass,
        "pareto" => Objective::Pareto,
        other => {
            e.push(
                "objective.minimize",
                format!(
                    "\"{other}\": must be one of \"vibration\", \"flight_time\", \"moving_mass\", \"pareto\""
                ),
            );
            Objective::Vibration
        }
    }
}

/// `objective.pareto_against`: the Pareto front's second axis, only with `minimize = "pareto"`.
pub(in crate::problem) fn validate_pareto_against(
    e: &mut Errs,
    o: Option<&RawObjective>,
    objective: Objective,
) -> ParetoAgainst {
    let Some(v) = o.and_then(|o| o.pareto_against.as_deref()) else {
        return ParetoAgainst::FlightTime;
    };
    let axis = match v {
        "flight_time" => ParetoAgainst::FlightTime,
        "moving_mass" => ParetoAgainst::MovingMass,
        other => {
            e.push(
                "objective.pareto_against",
                format!("\"{other}\": must be \"flight_time\" or \"moving_mass\""),
            );
            return ParetoAgainst::FlightTime;
        }
    };
    if objective != Objective::Pareto {
        e.push(
            "objective.pareto_against",
            format!("\"{v}\": only with objective.minimize = \"pareto\" (the axis of the front)"),
        );
    }
    axis
}
