//! The sentences of the search's explanations ([`crate::optimize::explain`]): why a combination was
//! screened out or lost, what sets a priced item, the priced statement of each sensitivity, why the
//! knee of a Pareto front is recommended. The optimiser returns the facts; this module writes them
//! for a reader (`report.md`, and the strings `results.json` carries).

use crate::optimize::explain::{
    Binding, BoundItem, Discrete, KneeReason, ListEnd, ScreenReason, Source, WhyLost,
};
use crate::optimize::sensitivity::{
    Kind, PriceStatus, Sensitivity, STATIONARITY_TOL, STEP_AGREEMENT_TOL,
};
use crate::problem::ParetoAgainst;

/// A number with about four significant digits, trailing zeros dropped.
pub fn sig(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let digits = (3 - v.abs().log10().floor() as i32).max(0) as usize;
    let t = format!("{v:.digits$}");
    if t.contains('.') {
        t.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        t
    }
}

/// Why a combination was dropped before simulating: the rule, its value and its limit.
pub fn screen_reason(r: &ScreenReason) -> String {
    match r {
        ScreenReason::SheaveRatio { d_ratio, min } => {
            format!("D_t/d = {d_ratio:.1} is below {min} (EN 81-20 5.5.2.3.1)")
        }
        ScreenReason::PulleyRatio { d_ratio, min } => format!(
            "D_p/d = {d_ratio:.1} of the deflector pulleys is below {min} (EN 81-20 5.5.2.3)"
        ),
        ScreenReason::SafetyFactor {
            safety,
            required,
            lightest_kg,
            max_frame_kg,
        } => format!(
            "safety factor {safety:.2} < required {required:.2} even at the lightest frame {lightest_kg:.0} kg (largest admissible frame {max_frame_kg:.0} kg)"
        ),
        ScreenReason::TractionWindowEmpty {
            min_condition,
            min_kg,
            max_condition,
            max_kg,
        } => format!(
            "no frame mass passes every traction condition (EN 81-50 5.11): {min_condition} needs at least {min_kg:.0} kg, {max_condition} allows at most {max_kg:.0} kg"
        ),
        ScreenReason::TractionAboveSafety {
            condition,
            min_kg,
            max_frame_kg,
        } => format!(
            "traction ({condition}, EN 81-50 5.11) needs a frame of at least {min_kg:.0} kg, but the rope safety factor allows at most {max_frame_kg:.0} kg"
        ),
        ScreenReason::TractionAboveBound {
            condition,
            min_kg,
            bound_kg,
        } => format!(
            "traction ({condition}, EN 81-50 5.11) needs a frame of at least {min_kg:.0} kg, above design.frame_mass's upper bound {bound_kg:.0} kg"
        ),
        ScreenReason::TractionBelowBound {
            condition,
            max_kg,
            bound_kg,
        } => format!(
            "traction ({condition}, EN 81-50 5.11) allows at most {max_kg:.0} kg, below design.frame_mass's lower bound {bound_kg:.0} kg"
        ),
    }
}

/// Why a candidate is not the recommended design, in one sentence.
pub fn why_lost(w: &WhyLost) -> String {
    match w {
        WhyLost::NotEvaluated => "not evaluated".into(),
        WhyLost::Infeasible(failed) => {
            let failed: Vec<String> = failed
                .iter()
                .map(|k| {
                    format!(
                        "{} {:.4} vs limit {:.4} {}{}",
                        k.name,
                        k.value,
                        k.limit,
                        crate::quantity::unit(k.unit),
                        k.case
                            .as_ref()
                            .map(|c| format!(" ({c})"))
                            .unwrap_or_default()
                    )
                })
                .collect();
            format!("infeasible: {}", failed.join("; "))
        }
        WhyLost::Tie {
            objective,
            unit,
            rope_count,
            frame_mass_kg,
        } => format!(
            "ties on the objective ({objective:.4} {}) but has {rope_count} ropes / a {frame_mass_kg:.0} kg frame (fewer ropes, then lighter frame win ties)",
            crate::quantity::unit(unit)
        ),
        WhyLost::Worse {
            objective,
            unit,
            rel,
        } => format!(
            "objective {objective:.4} {} is {:.1} % worse",
            crate::quantity::unit(unit),
            100.0 * rel
        ),
        WhyLost::ParetoFeasible {
            objective,
            flight_time_s,
        } => format!(
            "Pareto run: the knee of the front is recommended; this combination's least vibration is {objective:.4} m/s² p-p at a {flight_time_s:.2} s trip"
        ),
        WhyLost::ParetoInfeasible => "Pareto run: the knee of the front is recommended; this combination's best design fails a limit".into(),
    }
}

/// Why the knee of a Pareto front is recommended, with the front's slopes on either side of it.
pub fn knee_reason(r: &KneeReason) -> String {
    match r {
        KneeReason::Knee {
            against: ParetoAgainst::FlightTime,
            fast,
            slow,
        } => format!(
            "the knee is the point of the front farthest from the line through its two ends (both axes normalised by the front's ranges; Das 1999): from the fastest trip to the knee each second of trip time lowers the worst-case p-p by {fast:.4} m/s² on average, beyond it 1 s of trip time buys only {slow:.4} m/s² p-p"
        ),
        KneeReason::Knee {
            against: ParetoAgainst::MovingMass,
            fast,
            slow,
        } => format!(
            "the knee is the point of the front farthest from the line through its two ends (both axes normalised by the front's ranges; Das 1999): from the lightest design to the knee each 100 kg of moving mass lowers the worst-case p-p by {:.4} m/s² on average, beyond it 100 kg buys only {:.4} m/s² p-p",
            100.0 * fast,
            100.0 * slow
        ),
        KneeReason::Empty => "no feasible design: the front is empty".to_string(),
        KneeReason::TooFew { points } => format!(
            "the front has {points} point(s), too few for a knee: the design of least vibration is recommended"
        ),
    }
}

/// What sets a priced item.
pub fn source(s: &Source) -> String {
    match s {
        Source::FrameTyped {
            bound_kg,
            traction_min_kg: Some(t),
        } => format!("typed bound {bound_kg:.0} kg (traction minimum {t:.1} kg below it)"),
        Source::FrameTyped {
            bound_kg,
            traction_min_kg: None,
        } => format!("typed bound {bound_kg:.0} kg"),
        Source::TractionMin { kg } => {
            format!("traction minimum {kg:.1} kg (below it the ropes slip)")
        }
        Source::TractionMax { kg } => {
            format!("traction maximum {kg:.1} kg (above it the ropes slip)")
        }
        Source::SafetyMax { kg } => format!(
            "rope safety-factor maximum {kg:.1} kg (a heavier frame needs a lower required safety factor)"
        ),
        Source::JerkTyped { value } => format!("typed bound {value} m/s³"),
        Source::FlightTimeJerk { jerk } => {
            format!("the smallest jerk {jerk:.4} m/s³ meeting limits.flight_time")
        }
        Source::BalanceTyped { value } => format!("typed bound {value}"),
        Source::Limit { limit, unit } => format!("limit {limit} {}", crate::quantity::unit(unit)),
        Source::FlightTimeLimit { limit, dtdj } => format!(
            "limit {limit} s, through the jerk bound it sets (dT/dj = {} s per m/s³)",
            sig(*dtdj)
        ),
        Source::RopeCountEnd { n, top, range } => format!(
            "{n} ropes at the {} of design.rope_count [{}, {}]",
            if *top { "top" } else { "bottom" },
            range[0],
            range[1]
        ),
        Source::RopeListEnd { rope, end } => format!("rope {rope} is {} of the list", list_end(*end)),
    }
}

fn list_end(end: ListEnd) -> &'static str {
    match end {
        ListEnd::Only => "the only entry",
        ListEnd::First => "the first entry",
        ListEnd::Last => "the last entry",
    }
}

fn more_less(more: bool) -> &'static str {
    if more {
        "more"
    } else {
        "less"
    }
}

/// One item of the binding list as the report writes it: a constraint or a bound by its name; a
/// constraint that sets the bound the design sits on once, saying both (e.g.
/// "traction:braking-empty-up (sets the frame mass's lower bound, EN 81-50 5.11)").
pub fn binding(b: &Binding) -> String {
    match b {
        Binding::Constraint(c) => c.to_string(),
        Binding::Bound(bound) => bound.name(),
        Binding::SetsBound { constraint, bound } => {
            let sets = match bound {
                BoundItem::TractionMin { .. } => {
                    "the frame mass's lower bound, EN 81-50 5.11".to_string()
                }
                BoundItem::TractionMax { .. } => {
                    "the frame mass's upper bound, EN 81-50 5.11".to_string()
                }
                BoundItem::SafetyMax => "the frame mass's upper bound".to_string(),
                BoundItem::FlightTimeJerk { corner: None } => "the jerk's lower bound".to_string(),
                BoundItem::FlightTimeJerk { corner: Some(i) } => {
                    format!("the lower bound of jerk j{i}")
                }
                BoundItem::Typed { .. } | BoundItem::ParetoLevel { .. } => bound.name(),
            };
            format!("{constraint} (sets {sets})")
        }
    }
}

/// The binding list as the report writes it: its items' words ([`binding`]), comma-separated,
/// or "none".
pub fn binding_list(list: &[Binding]) -> String {
    if list.is_empty() {
        return "none".into();
    }
    list.iter().map(binding).collect::<Vec<_>>().join(", ")
}

/// The priced statement of one sensitivity for a reader.
pub fn sentence(s: &Sensitivity) -> String {
    match &s.discrete {
        Some(d) => discrete(s, d),
        None if s.status == PriceStatus::NotDetermined => format!(
            "{}: not determined (more binding items than free variables: the prices at this vertex are not unique).",
            s.item.name()
        ),
        None => priced(s),
    }
}

/// The statement of a discrete item: the neighbouring rope count's best design, or the rope type.
fn discrete(s: &Sensitivity, d: &Discrete) -> String {
    let name = s.item.name();
    match d {
        Discrete::RopeListEnd { rope, end } => format!(
            "The rope type {rope} is {} of design.ropes; the list is a set of choices, not an ordered range, so it is not a bound and has no price.",
            list_end(*end)
        ),
        Discrete::NoCombination {
            more,
            rope_count,
            rope,
            why,
        } => format!(
            "One rope {} ({rope_count} x {rope}) meets no design: {}.",
            more_less(*more),
            why.as_ref()
                .map_or_else(|| "no combination".to_string(), screen_reason)
        ),
        Discrete::SearchFailed { more } => {
            format!("One rope {}: the search could not run.", more_less(*more))
        }
        Discrete::EvaluationFailed { more } => {
            format!("One rope {}: the final evaluation failed.", more_less(*more))
        }
        Discrete::Found {
            more,
            rope_count,
            rope,
            frame_kg,
            jerks,
            objective,
            unit,
            evaluations,
            feasible,
            failed,
        } => {
            let more = more_less(*more);
            let unit = crate::quantity::unit(unit);
            let change = s.change.unwrap_or(f64::NAN);
            let found = format!(
                "{rope_count} x {rope}, frame {frame_kg:.1} kg, jerk {} m/s³, objective {} {unit}, {evaluations} evaluations",
                jerks
                    .iter()
                    .map(|j| format!("{j:.4}"))
                    .collect::<Vec<_>>()
                    .join("/"),
                sig(*objective),
            );
            if *feasible && change > 0.0 {
                format!(
                    "One rope {more} does not help: its best design ({found}) is worse by {} {unit}, so relaxing {name} leaves the recommendation unchanged (best design re-optimised by the solve's search).",
                    sig(change)
                )
            } else if *feasible {
                format!(
                    "Relaxing {name} by one rope ({found}) {} the objective by {} {unit} (best design re-optimised by the solve's search).",
                    if change < 0.0 { "improves" } else { "changes" },
                    sig(change.abs())
                )
            } else {
                format!(
                    "One rope {more} meets no design: the best found ({found}) violates {}; its objective changes by {} {unit}.",
                    failed.join(", "),
                    sig(change)
                )
            }
        }
    }
}

/// The statement of a bound or limit priced to first order, with its check.
fn priced(s: &Sensitivity) -> String {
    let Some(change) = s.change else {
        return format!("{}: not priced.", s.item.name());
    };
    let amount = if s.kind == Kind::Limit {
        format!(
            "by 1 % ({} {})",
            sig(s.step),
            crate::quantity::unit(&s.unit)
        )
    } else if s.unit == "-" {
        format!("by {}", sig(s.step))
    } else {
        format!("by {} {}", sig(s.step), crate::quantity::unit(&s.unit))
    };
    let verb = if change < 0.0 {
        "improves the objective by"
    } else if change > 0.0 {
        "worsens the objective by"
    } else {
        "changes the objective by"
    };
    let check = s.check.as_ref().map_or(String::new(), |c| {
        format!(
            " (first order; checked: two steps agree within {:.1e}, a 1 % relaxation predicts {} and evaluates to {} {}, {})",
            c.step_agreement_rel,
            sig(c.predicted_change),
            sig(c.evaluated_change),
            crate::quantity::unit(&s.objective_unit),
            if c.passed {
                "agreeing".to_string()
            } else if c.step_agreement_rel > STEP_AGREEMENT_TOL {
                "NOT confirmed: the two steps disagree, a kink of the worst case lies within them".to_string()
            } else if c.stationarity_rel > STATIONARITY_TOL {
                format!(
                    "NOT confirmed: the free variables are not at a smooth stationary point (residual {:.2} of the gradient)",
                    c.stationarity_rel
                )
            } else {
                "NOT confirmed: the change is not linear over 1 %".to_string()
            }
        )
    });
    match s.status {
        PriceStatus::RelaxationInfeasible => format!(
            "{} is a physical bound and cannot be relaxed; tightening it {amount} costs {} {}{check}.",
            s.item.name(),
            sig(-change),
            crate::quantity::unit(&s.objective_unit)
        ),
        _ => format!(
            "Relaxing {} {amount} {verb} {} {}{check}.",
            s.item.name(),
            sig(change.abs()),
            crate::quantity::unit(&s.objective_unit)
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::assess::ConstraintId;
    use crate::optimize::explain::Priced;
    use crate::traction::Condition;

    /// Four significant digits: 1234.5678 rounds to 1235, 0.0123456 to 0.01235, and 2.5000 loses
    /// its zeros (rounding to four digits by hand).
    #[test]
    fn sig_keeps_four_significant_digits() {
        assert_eq!(sig(1234.5678), "1235");
        assert_eq!(sig(0.0123456), "0.01235");
        assert_eq!(sig(2.5), "2.5");
        assert_eq!(sig(-40.0), "-40");
        assert_eq!(sig(0.0), "0");
    }

    /// The sign convention of the module docs of `optimize::sensitivity`: a negative change of the
    /// objective is an improvement; the relaxation of a limit is 1 % of it (here 0.01 of 1.2 m/s²).
    #[test]
    fn a_negative_change_reads_as_an_improvement() {
        let s = Sensitivity {
            kind: Kind::Limit,
            item: Priced::Limit(ConstraintId::VibrationPp),
            source: Source::Limit {
                limit: 1.2,
                unit: "m/s^2".into(),
            },
            per_unit: Some(-2.0),
            unit: "m/s^2".into(),
            step: 0.012,
            change: Some(-0.024),
            objective_unit: "s".into(),
            status: PriceStatus::Priced,
            check: None,
            discrete: None,
        };
        assert_eq!(
            sentence(&s),
            "Relaxing vibration_pp by 1 % (0.012 m/s²) improves the objective by 0.024 s."
        );
        assert_eq!(source(&s.source), "limit 1.2 m/s²");
    }

    /// A static traction condition that sets the frame's lower bound (the frame at the smallest
    /// mass passing it, EN 81-50 5.11) is written once, saying both; a bound set by no listed
    /// constraint keeps its own name.
    #[test]
    fn a_constraint_setting_a_bound_is_written_once_with_both_facts() {
        let condition = "braking-empty-up".to_string();
        let list = Binding::list(
            &[ConstraintId::Traction(Condition::BrakingEmptyUp)],
            vec![
                BoundItem::TractionMin { condition },
                BoundItem::ParetoLevel {
                    against: ParetoAgainst::FlightTime,
                    level: 28.51,
                },
            ],
        );
        assert_eq!(
            binding_list(&list),
            "traction:braking-empty-up (sets the frame mass's lower bound, EN 81-50 5.11), \
             flight_time <= 28.510 s (the knee's Pareto level: its jerk is the smallest meeting it)"
        );
        let list = Binding::list(
            &[ConstraintId::SafetyFactor],
            vec![
                BoundItem::SafetyMax,
                BoundItem::FlightTimeJerk { corner: Some(2) },
            ],
        );
        assert_eq!(
            binding_list(&list),
            "safety_factor (sets the frame mass's upper bound), \
             flight_time (jerk j2 at the smallest jerk meeting the limit)"
        );
        assert_eq!(binding_list(&[]), "none");
    }

    /// A screened combination names its rule, value and limit (EN 81-20 5.5.2.3.1: D/d >= 40).
    #[test]
    fn a_screen_reason_names_rule_value_and_limit() {
        let r = ScreenReason::SheaveRatio {
            d_ratio: 36.36,
            min: 40.0,
        };
        assert_eq!(
            screen_reason(&r),
            "D_t/d = 36.4 is below 40 (EN 81-20 5.5.2.3.1)"
        );
    }
}
