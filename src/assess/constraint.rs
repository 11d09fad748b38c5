//! The constraints of the design problem: [`ConstraintId`] names each one and declares, once, the
//! properties that depend on which constraint it is (strict or not, simulated or not, priced or not,
//! a stop constraint or a trip constraint); [`Constraint`] is one at its governing case.

use crate::quantity::Kind;
use crate::traction::Condition;
use serde::{Serialize, Serializer};
use std::fmt;

/// Which constraint. Serialised (and displayed) as its name: `safety_factor`, `rope_count`,
/// `d_ratio`, `no_slack`, `pulley_d_ratio`, `vibration_pp`, `vibration_a95`, `acceleration`,
/// `traction:<condition>`, `traction:dynamic`, `groove_pressure`, `flight_time`, `stop_traction`,
/// `stop_slack`, `stop_deceleration`, `stop_held`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConstraintId {
    /// Rope safety factor `S` at least `max(S_min, S_f)` (EN 81-20 5.5.2.2, EN 81-50 5.12).
    SafetyFactor,
    /// At least the minimum number of ropes (EN 81-20 5.5.2.1).
    RopeCount,
    /// Sheave to rope diameter ratio `D/d` at least its minimum.
    DRatio,
    /// No rope goes slack during a trip: the smallest tension strictly above zero.
    NoSlack,
    /// Diverter or suspension pulley to rope diameter ratio at least its minimum.
    PulleyDRatio,
    /// Largest peak-to-peak vibration of the car at most its limit.
    VibrationPp,
    /// 95th-percentile peak-to-peak vibration (A95) at most its limit.
    VibrationA95,
    /// Largest car acceleration or deceleration at most its limit.
    Acceleration,
    /// One static traction condition of EN 81-50 5.11 (`traction:<condition>`).
    Traction(Condition),
    /// The simulated traction ratio at most `e^(f α)` at the worst instant (`traction:dynamic`).
    TractionDynamic,
    /// Specific groove pressure at most its classical limit.
    GroovePressure,
    /// Trip (flight) time at most its limit.
    FlightTime,
    /// Traction held during the emergency stops (margin of the ratio against `e^(f α)`).
    StopTraction,
    /// No rope goes slack during the emergency stops: the smallest tension strictly above zero.
    StopSlack,
    /// Peak car deceleration of the emergency stops at most its limit.
    StopDeceleration,
    /// Every emergency stop ends held (no stop left unheld or overtravelling).
    StopHeld,
}

impl ConstraintId {
    /// The name written in every output (`results.json`, `simulation.json`, the reports, the
    /// printout).
    pub fn as_str(self) -> &'static str {
        match self {
            ConstraintId::SafetyFactor => "safety_factor",
            ConstraintId::RopeCount => "rope_count",
            ConstraintId::DRatio => "d_ratio",
            ConstraintId::NoSlack => "no_slack",
            ConstraintId::PulleyDRatio => "pulley_d_ratio",
            ConstraintId::VibrationPp => "vibration_pp",
            ConstraintId::VibrationA95 => "vibration_a95",
            ConstraintId::Acceleration => "acceleration",
            ConstraintId::Traction(c) => match c {
                Condition::Loading => "traction:loading",
                Condition::BrakingLoadedDown => "traction:braking-loaded-down",
                Condition::BrakingEmptyUp => "traction:braking-empty-up",
                Condition::Stalled => "traction:stalled",
            },
            ConstraintId::TractionDynamic => "traction:dynamic",
            ConstraintId::GroovePressure => "groove_pressure",
            ConstraintId::FlightTime => "flight_time",
            ConstraintId::StopTraction => "stop_traction",
            ConstraintId::StopSlack => "stop_slack",
            ConstraintId::StopDeceleration => "stop_deceleration",
            ConstraintId::StopHeld => "stop_held",
        }
    }

    /// The words of the constraint, for tables and sheets.
    pub fn label(self) -> &'static str {
        match self {
            ConstraintId::SafetyFactor => "Rope safety factor",
            ConstraintId::RopeCount => "Number of ropes",
            ConstraintId::DRatio => "Sheave to rope diameter ratio D_t/d",
            ConstraintId::PulleyDRatio => "Pulley to rope diameter ratio D_p/d",
            ConstraintId::NoSlack => "Smallest rope force, simulated trips",
            ConstraintId::VibrationPp => "Vibration, largest peak-to-peak",
            ConstraintId::VibrationA95 => "Vibration, A95 peak-to-peak",
            ConstraintId::Acceleration => "Car acceleration, largest",
            ConstraintId::FlightTime => "Flight time",
            ConstraintId::GroovePressure => "Specific pressure in the grooves",
            ConstraintId::Traction(c) => match c {
                Condition::Loading => "Traction, car loading (125 % load)",
                Condition::BrakingLoadedDown => {
                    "Traction, emergency braking, loaded car going down"
                }
                Condition::BrakingEmptyUp => "Traction, emergency braking, empty car going up",
                Condition::Stalled => "Traction, counterweight stalled",
            },
            ConstraintId::TractionDynamic => "Traction, simulated trips",
            ConstraintId::StopTraction => "Emergency stops, rope slip",
            ConstraintId::StopSlack => "Emergency stops, smallest rope force",
            ConstraintId::StopDeceleration => "Emergency stops, car retardation",
            ConstraintId::StopHeld => "Emergency stops, car held by the brake",
        }
    }

    /// The label with the name beside it: "Rope safety factor (`safety_factor`)".
    pub fn label_key(self) -> String {
        format!("{} (`{}`)", self.label(), self.as_str())
    }

    /// The display kind of the constraint's value and limit, given in `unit`: a count for
    /// `rope_count`, else the unit's kind.
    pub fn kind(self, unit: &str) -> Kind {
        if self == ConstraintId::RopeCount {
            Kind::Count
        } else {
            Kind::of_unit(unit)
        }
    }

    /// The static traction constraint of the condition named `name` (`loading`,
    /// `braking-loaded-down`, `braking-empty-up`, `stalled`), if it is one.
    pub fn traction(name: &str) -> Option<ConstraintId> {
        Condition::ALL
            .into_iter()
            .find(|c| c.name() == name)
            .map(ConstraintId::Traction)
    }

    /// A minimum that must be exceeded strictly (a tension at zero has gone slack): the constraint
    /// holds when its margin is above zero, not at zero.
    pub fn strict(self) -> bool {
        matches!(self, ConstraintId::NoSlack | ConstraintId::StopSlack)
    }

    /// A vibration check, defined on the constant-acceleration and cruise regions of a trip only
    /// (not evaluated for a trip without them).
    pub fn is_vibration(self) -> bool {
        matches!(self, ConstraintId::VibrationPp | ConstraintId::VibrationA95)
    }

    /// A constraint of the emergency stops (`stop_*`), evaluated over the stops, not the trips.
    pub fn is_stop(self) -> bool {
        matches!(
            self,
            ConstraintId::StopTraction
                | ConstraintId::StopSlack
                | ConstraintId::StopDeceleration
                | ConstraintId::StopHeld
        )
    }

    /// Whether the constraint can bind when it holds. `stop_held` counts unheld stops against 0:
    /// met, it sits at its limit without binding.
    pub fn binds_when_met(self) -> bool {
        self != ConstraintId::StopHeld
    }

    /// Priced as a limit by the sensitivities (a relative relaxation of its limit, the multiplier
    /// of the local problem): the ride-quality limits, the dynamic traction, the flight time and the
    /// stop traction and deceleration. The rope rules and the static traction conditions are exact
    /// frame-mass bounds and priced there; `no_slack` and `stop_slack` have a zero limit, and relaxing
    /// it would admit a slack rope, a state the model does not describe (no relative relaxation);
    /// `stop_held` is a count. The flight-time limit is priced here only when the search did not
    /// make it a jerk bound (the caller decides).
    pub fn priced_as_limit(self) -> bool {
        matches!(
            self,
            ConstraintId::VibrationPp
                | ConstraintId::VibrationA95
                | ConstraintId::Acceleration
                | ConstraintId::TractionDynamic
                | ConstraintId::FlightTime
                | ConstraintId::StopTraction
                | ConstraintId::StopDeceleration
        )
    }
}

impl fmt::Display for ConstraintId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl Serialize for ConstraintId {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.as_str())
    }
}

/// Sense of a constraint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Sense {
    /// `value <= limit`.
    Max,
    /// `value >= limit` (strictly above for a [`ConstraintId::strict`] one).
    Min,
}

/// One constraint of the design problem, at its governing case.
#[derive(Debug, Clone, Serialize)]
pub struct Constraint {
    /// Which constraint (serialised as its name, [`ConstraintId::as_str`]).
    pub name: ConstraintId,
    /// Governing case label, or `None` for a case-independent constraint.
    pub case: Option<String>,
    /// Governing scenario label, with `[uncertainty]` and a case-dependent constraint only.
    #[serde(rename = "governing_scenario", skip_serializing_if = "Option::is_none")]
    pub scenario: Option<String>,
    /// Value at the governing case (unit in `unit`).
    pub value: f64,
    /// Limit (same unit).
    pub limit: f64,
    /// Margin: `limit - value` for a maximum, `value - limit` for a minimum; negative = violated.
    pub margin: f64,
    /// Whether the constraint holds (true for a constraint that is not evaluated, so that it does
    /// not bind).
    pub pass: bool,
    /// False when the constraint cannot be evaluated: the vibration checks of a trip with no
    /// constant-acceleration or cruise region (the regions they are defined on); reports say
    /// "not evaluated" instead of a pass at 0.
    pub evaluated: bool,
    /// Unit of value, limit and margin.
    pub unit: &'static str,
    /// Sense of the constraint.
    pub sense: Sense,
}

impl Constraint {
    pub(crate) fn new(
        name: ConstraintId,
        case: Option<String>,
        value: f64,
        limit: f64,
        unit: &'static str,
        sense: Sense,
    ) -> Constraint {
        let margin = match sense {
            Sense::Max => limit - value,
            Sense::Min => value - limit,
        };
        let pass = if sense == Sense::Min && name.strict() {
            margin > 0.0
        } else {
            margin >= 0.0
        };
        Constraint {
            evaluated: true,
            name,
            case,
            scenario: None,
            value,
            limit,
            margin,
            pass,
            unit,
            sense,
        }
    }

    /// The same constraint with its governing scenario.
    pub(crate) fn in_scenario(mut self, scenario: Option<String>) -> Constraint {
        self.scenario = scenario;
        self
    }

    /// Scaled violation for the optimiser: `g <= 0` is feasible, `g = -margin / |limit|` (or the raw
    /// negative margin over a unit scale when the limit is zero, as for `no_slack`).
    pub fn scaled(&self) -> f64 {
        let scale = if self.limit.abs() > 0.0 {
            self.limit.abs()
        } else {
            1.0e3 // no_slack: tension in N, scaled by 1 kN
        };
        -self.margin / scale
    }
}
