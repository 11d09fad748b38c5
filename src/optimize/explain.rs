//! The search's explanations as data: why a combination was screened out or lost, what sets each
//! priced bound or limit, what the neighbouring rope count gave, why the knee of a Pareto front is
//! recommended. Each is a value of facts (which rule, bound or constraint; the value, the limit and
//! their units); the report writes the sentences (its `explain` module).
//!
//! The binding list ([`Binding`]) and the priced items ([`Priced`]) are typed: a constraint by its
//! [`ConstraintId`], a bound by its [`BoundItem`]. The one exception to "facts, not words" is the
//! names ([`BoundItem::name`], [`Binding::name`], [`Priced::name`]): a name is the identifier by
//! which `results.json` and the report refer to an item (as a constraint's name is), so it is
//! written here, once.

use crate::assess::{Constraint, ConstraintId};
use crate::problem::ParetoAgainst;
use serde::Serialize;

/// Which side of a box an axis bound is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    /// `x >= lo`: relaxing lowers the bound.
    Lower,
    /// `x <= hi`: relaxing raises the bound.
    Upper,
}

/// Why a combination is dropped before any simulation: the rule, its value and its limit.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ScreenReason {
    /// The traction sheave's `D_t/d` is below `min` (EN 81-20 5.5.2.3.1).
    SheaveRatio {
        /// `D_t/d` [-].
        d_ratio: f64,
        /// Smallest admissible ratio [-].
        min: f64,
    },
    /// The deflector pulleys' `D_p/d` is below `min` (EN 81-20 5.5.2.3).
    PulleyRatio {
        /// `D_p/d` [-].
        d_ratio: f64,
        /// Smallest admissible ratio [-].
        min: f64,
    },
    /// Even the lightest frame misses the required safety factor.
    SafetyFactor {
        /// Safety factor at the lightest frame [-].
        safety: f64,
        /// Required safety factor [-].
        required: f64,
        /// Lightest frame of `design.frame_mass` \[kg\].
        lightest_kg: f64,
        /// Largest frame meeting the required safety factor \[kg\].
        max_frame_kg: f64,
    },
    /// The traction minimum lies above the traction maximum (EN 81-50 5.11).
    TractionWindowEmpty {
        /// The condition setting the minimum.
        min_condition: String,
        /// Traction minimum \[kg\].
        min_kg: f64,
        /// The condition setting the maximum.
        max_condition: String,
        /// Traction maximum \[kg\].
        max_kg: f64,
    },
    /// The traction minimum lies above the rope safety factor's largest frame.
    TractionAboveSafety {
        /// The condition setting the minimum.
        condition: String,
        /// Traction minimum \[kg\].
        min_kg: f64,
        /// Largest frame meeting the required safety factor \[kg\].
        max_frame_kg: f64,
    },
    /// The traction minimum lies above `design.frame_mass`'s upper bound.
    TractionAboveBound {
        /// The condition setting the minimum.
        condition: String,
        /// Traction minimum \[kg\].
        min_kg: f64,
        /// Upper bound of `design.frame_mass` \[kg\].
        bound_kg: f64,
    },
    /// The traction maximum lies below `design.frame_mass`'s lower bound.
    TractionBelowBound {
        /// The condition setting the maximum.
        condition: String,
        /// Traction maximum \[kg\] (NaN when there is none).
        max_kg: f64,
        /// Lower bound of `design.frame_mass` \[kg\].
        bound_kg: f64,
    },
}

/// Why a combination is not the recommended design.
#[derive(Debug, Clone, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum WhyLost {
    /// Its best design was not evaluated.
    NotEvaluated,
    /// Its best design fails these constraints.
    Infeasible(Vec<Constraint>),
    /// It ties on the objective and loses by the tie rule (fewer ropes, then lighter frame).
    Tie {
        /// Its objective (unit `unit`).
        objective: f64,
        /// Unit of the objective.
        unit: &'static str,
        /// Its rope count [-].
        rope_count: u32,
        /// Its frame mass \[kg\].
        frame_mass_kg: f64,
    },
    /// Its objective is worse.
    Worse {
        /// Its objective (unit `unit`).
        objective: f64,
        /// Unit of the objective.
        unit: &'static str,
        /// `(objective - best) / |best|` [-].
        rel: f64,
    },
    /// A Pareto run recommends the knee; this combination's least vibration.
    ParetoFeasible {
        /// Its least worst-case p-p vibration \[m/s²\].
        objective: f64,
        /// Its flight time \[s\].
        flight_time_s: f64,
    },
    /// A Pareto run recommends the knee; this combination's best design fails a limit.
    ParetoInfeasible,
}

/// Why the knee of a Pareto front is recommended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum KneeReason {
    /// The knee: the front's average slopes before and after it.
    Knee {
        /// The front's second axis.
        against: ParetoAgainst,
        /// Average drop of the p-p from the first point to the knee per unit of the second axis
        /// (m/s² per s, or per kg).
        fast: f64,
        /// Average drop beyond the knee per unit of the second axis (m/s² per s, or per kg).
        slow: f64,
    },
    /// No feasible design: the front is empty.
    Empty,
    /// Too few points for a knee.
    TooFew {
        /// Points of the front [-].
        points: usize,
    },
}

/// What sets a priced bound or limit.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Source {
    /// The typed `design.frame_mass` bound, and the traction minimum below it if there is one.
    FrameTyped {
        /// The bound \[kg\].
        bound_kg: f64,
        /// The traction minimum \[kg\].
        traction_min_kg: Option<f64>,
    },
    /// The traction minimum (below it the ropes slip).
    TractionMin {
        /// The bound \[kg\].
        kg: f64,
    },
    /// The traction maximum (above it the ropes slip).
    TractionMax {
        /// The bound \[kg\].
        kg: f64,
    },
    /// The rope safety factor's largest frame.
    SafetyMax {
        /// The bound \[kg\].
        kg: f64,
    },
    /// A typed `design.jerk` bound.
    JerkTyped {
        /// The bound \[m/s³\].
        value: f64,
    },
    /// The smallest jerk meeting `limits.flight_time`.
    FlightTimeJerk {
        /// The bound \[m/s³\].
        jerk: f64,
    },
    /// A typed `design.balance` bound.
    BalanceTyped {
        /// The bound [-].
        value: f64,
    },
    /// A limit of the problem.
    Limit {
        /// The limit (unit `unit`).
        limit: f64,
        /// Its unit.
        unit: String,
    },
    /// The flight-time limit, priced through the jerk bound it sets.
    FlightTimeLimit {
        /// The limit \[s\].
        limit: f64,
        /// `dT/dj` at the bound \[s per m/s³\].
        dtdj: f64,
    },
    /// The rope count at an end of `design.rope_count`.
    RopeCountEnd {
        /// The rope count [-].
        n: u32,
        /// At the top (else the bottom) of the range.
        top: bool,
        /// The range `[lo, hi]` [-].
        range: [u32; 2],
    },
    /// The rope type at an end of `design.ropes`.
    RopeListEnd {
        /// The rope id.
        rope: String,
        /// Which end.
        end: ListEnd,
    },
}

/// Where an entry sits in a list.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ListEnd {
    /// The list has one entry.
    Only,
    /// The first entry.
    First,
    /// The last entry.
    Last,
}

/// What pricing the neighbouring rope count (or the rope type) found.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Discrete {
    /// The rope type is at an end of `design.ropes`: not a bound.
    RopeListEnd {
        /// The rope id.
        rope: String,
        /// Which end.
        end: ListEnd,
    },
    /// The neighbouring count meets no combination (screened out).
    NoCombination {
        /// One rope more (else less).
        more: bool,
        /// The neighbouring count [-].
        rope_count: u32,
        /// The rope id.
        rope: String,
        /// Why it was screened out.
        why: Option<ScreenReason>,
    },
    /// The neighbouring count's search could not run.
    SearchFailed {
        /// One rope more (else less).
        more: bool,
    },
    /// Its best design's final evaluation failed.
    EvaluationFailed {
        /// One rope more (else less).
        more: bool,
    },
    /// Its best design, re-optimised by the solve's search.
    Found {
        /// One rope more (else less).
        more: bool,
        /// Its rope count [-].
        rope_count: u32,
        /// The rope id.
        rope: String,
        /// Its frame mass \[kg\].
        frame_kg: f64,
        /// Its jerks \[m/s³\].
        jerks: Vec<f64>,
        /// Its objective (unit `unit`).
        objective: f64,
        /// Unit of the objective.
        unit: String,
        /// Distinct evaluations of its search [-].
        evaluations: usize,
        /// Whether it meets every constraint.
        feasible: bool,
        /// The constraints it fails (names).
        failed: Vec<&'static str>,
    },
}

/// A bound of the design space named in the binding list and the sensitivities.
#[derive(Debug, Clone, PartialEq)]
pub enum BoundItem {
    /// A typed bound of `design.<key>`; `corner` is the jerk corner (1 to 4) of a corner search.
    Typed {
        /// The key under `design.` (`frame_mass`, `jerk`, `balance`, `rope_count`).
        key: &'static str,
        /// The jerk corner, when each corner is a variable.
        corner: Option<usize>,
        /// Which side.
        side: Side,
    },
    /// The frame at the traction minimum set by `condition`.
    TractionMin {
        /// The condition.
        condition: String,
    },
    /// The frame at the traction maximum set by `condition`.
    TractionMax {
        /// The condition.
        condition: String,
    },
    /// The frame at the rope safety factor's largest admissible value.
    SafetyMax,
    /// The jerk at the smallest value meeting the flight-time limit.
    FlightTimeJerk {
        /// The jerk corner, when each corner is a variable.
        corner: Option<usize>,
    },
    /// The knee at its Pareto level (flight time \[s\] or moving mass \[kg\]).
    ParetoLevel {
        /// The front's second axis.
        against: ParetoAgainst,
        /// The level (s or kg).
        level: f64,
    },
}

impl BoundItem {
    /// The item's name, as `Solution::binding` and the sensitivities list it.
    pub fn name(&self) -> String {
        let corner = |c: &Option<usize>| c.map_or(String::new(), |i| format!(" j{i}"));
        match self {
            BoundItem::Typed { key, corner: c, side } => {
                let side = match side {
                    Side::Lower => "lower",
                    Side::Upper => "upper",
                };
                format!("design.{key}{} ({side} bound)", corner(c))
            }
            BoundItem::TractionMin { condition } => format!(
                "traction:{condition} (frame mass at the smallest value passing it, EN 81-50 5.11)"
            ),
            BoundItem::TractionMax { condition } => format!(
                "traction:{condition} (frame mass at the largest value passing it, EN 81-50 5.11)"
            ),
            BoundItem::SafetyMax => {
                "safety_factor (frame mass at the largest admissible value)".into()
            }
            BoundItem::FlightTimeJerk { corner: c } => format!(
                "flight_time (jerk{} at the smallest jerk meeting the limit)",
                corner(c)
            ),
            BoundItem::ParetoLevel { against, level } => match against {
                ParetoAgainst::FlightTime => format!(
                    "flight_time <= {level:.3} s (the knee's Pareto level: its jerk is the smallest meeting it)"
                ),
                ParetoAgainst::MovingMass => format!(
                    "moving_mass <= {level:.0} kg (the knee's Pareto level: its frame is the heaviest meeting it)"
                ),
            },
        }
    }

    /// The constraint that sets this bound, when one does: the static traction condition behind a
    /// traction minimum or maximum of the frame, the rope safety factor behind its largest value,
    /// the flight-time limit behind the smallest jerk meeting it.
    pub fn set_by(&self) -> Option<ConstraintId> {
        match self {
            BoundItem::TractionMin { condition } | BoundItem::TractionMax { condition } => {
                ConstraintId::traction(condition)
            }
            BoundItem::SafetyMax => Some(ConstraintId::SafetyFactor),
            BoundItem::FlightTimeJerk { .. } => Some(ConstraintId::FlightTime),
            BoundItem::Typed { .. } | BoundItem::ParetoLevel { .. } => None,
        }
    }
}

/// One item of the binding list of the recommended design.
#[derive(Debug, Clone, PartialEq)]
pub enum Binding {
    /// A constraint violated or within the binding margin of its limit.
    Constraint(ConstraintId),
    /// A bound of the design space the design sits on, set by no constraint of the list.
    Bound(BoundItem),
    /// A binding constraint that also sets the bound the design sits on (the frame at the traction
    /// minimum of `traction:<condition>`, at the safety factor's largest frame, the jerk at the
    /// flight-time limit): one item, not the constraint and its bound apart.
    SetsBound {
        /// The constraint.
        constraint: ConstraintId,
        /// The bound it sets ([`BoundItem::set_by`] is `constraint`).
        bound: BoundItem,
    },
}

impl Binding {
    /// The binding list of `constraints` (those that bind, in their order) and `bounds` (those the
    /// design sits on, in theirs): a bound set by a listed constraint joins it
    /// ([`Binding::SetsBound`], at the constraint's place); the other bounds follow. No item is
    /// listed twice.
    pub fn list(constraints: &[ConstraintId], bounds: Vec<BoundItem>) -> Vec<Binding> {
        let mut out: Vec<Binding> = constraints
            .iter()
            .map(|&c| Binding::Constraint(c))
            .collect();
        for bound in bounds {
            let at = bound.set_by().and_then(|c| {
                out.iter()
                    .position(|b| *b == Binding::Constraint(c))
                    .map(|i| (i, c))
            });
            match at {
                Some((i, constraint)) => out[i] = Binding::SetsBound { constraint, bound },
                None if !out.iter().any(|b| b.bound() == Some(&bound)) => {
                    out.push(Binding::Bound(bound))
                }
                None => {}
            }
        }
        out
    }

    /// The constraint of the item, if it is one.
    pub fn constraint(&self) -> Option<ConstraintId> {
        match self {
            Binding::Constraint(c) | Binding::SetsBound { constraint: c, .. } => Some(*c),
            Binding::Bound(_) => None,
        }
    }

    /// The bound of the item, if it is or sets one.
    pub fn bound(&self) -> Option<&BoundItem> {
        match self {
            Binding::Bound(b) | Binding::SetsBound { bound: b, .. } => Some(b),
            Binding::Constraint(_) => None,
        }
    }

    /// The item's identifier in `results.json`: a constraint's name (also for one that sets a
    /// bound, so that it joins `constraints[].name`), else the bound's name.
    pub fn name(&self) -> String {
        match self {
            Binding::Constraint(c) | Binding::SetsBound { constraint: c, .. } => c.to_string(),
            Binding::Bound(b) => b.name(),
        }
    }
}

impl Serialize for Binding {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.name())
    }
}

/// What a sensitivity prices.
#[derive(Debug, Clone, PartialEq)]
pub enum Priced {
    /// A bound of a continuous variable, or the rope count at an end of its range.
    Bound(BoundItem),
    /// The limit of a constraint.
    Limit(ConstraintId),
    /// The list of rope types `design.ropes` (a set of choices, not a bound).
    RopeTypes,
}

impl Priced {
    /// The item's name, as the report's sensitivity table and `results.json` list it.
    pub fn name(&self) -> String {
        match self {
            Priced::Bound(b) => b.name(),
            Priced::Limit(c) => c.to_string(),
            Priced::RopeTypes => "design.ropes".into(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::traction::Condition;

    /// Every item of a binding list once: a bound set by a listed constraint ([`BoundItem::set_by`])
    /// joins it at its place, a bound whose constraint is not listed stays a bound, a bound given
    /// twice is listed once; the names (the `results.json` identifiers) are distinct.
    #[test]
    fn the_binding_list_names_no_item_twice() {
        let empty_up = ConstraintId::Traction(Condition::BrakingEmptyUp);
        let jerk_lower = BoundItem::Typed {
            key: "jerk",
            corner: None,
            side: Side::Lower,
        };
        let list = Binding::list(
            &[ConstraintId::VibrationPp, empty_up],
            vec![
                BoundItem::TractionMin {
                    condition: "braking-empty-up".into(),
                },
                BoundItem::TractionMax {
                    condition: "stalled".into(),
                },
                jerk_lower.clone(),
                jerk_lower.clone(),
            ],
        );
        assert_eq!(
            list,
            vec![
                Binding::Constraint(ConstraintId::VibrationPp),
                Binding::SetsBound {
                    constraint: empty_up,
                    bound: BoundItem::TractionMin {
                        condition: "braking-empty-up".into()
                    },
                },
                Binding::Bound(BoundItem::TractionMax {
                    condition: "stalled".into()
                }),
                Binding::Bound(jerk_lower),
            ]
        );
        let names: Vec<String> = list.iter().map(Binding::name).collect();
        let mut distinct = names.clone();
        distinct.sort();
        distinct.dedup();
        assert_eq!(distinct.len(), names.len(), "{names:?}");
        assert_eq!(names[1], "traction:braking-empty-up");
    }
}
