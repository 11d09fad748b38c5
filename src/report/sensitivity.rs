//! The sensitivity section of the design report and its `results.json` list: what each binding bound
//! or limit of the recommended design costs ([`crate::optimize::sensitivity`]).

use crate::optimize::sensitivity::{
    Check, Kind, PriceStatus, Sensitivity, CHECK_REL_TOL, STATIONARITY_TOL, STEP_AGREEMENT_TOL,
};
use crate::optimize::solve::{Solution, SolveStatus};
use crate::report::explain;
use crate::report::plot::fmt_sig;
use serde::Serialize;
use std::fmt::Write as _;

/// One sensitivity as `results.json` lists it: the optimiser's facts, with what sets the item and
/// the priced statement written out ([`explain::source`], [`explain::sentence`]).
#[derive(Debug, Serialize)]
pub struct SensitivityRecord<'a> {
    /// Kind of item.
    pub kind: Kind,
    /// Item name ([`crate::optimize::explain::Priced::name`]).
    pub name: String,
    /// What sets it.
    pub source: String,
    /// Change of the optimal objective per unit of relaxation (objective unit per `unit`).
    pub per_unit: Option<f64>,
    /// Unit of the relaxation.
    pub unit: &'a str,
    /// The relaxation of the sentence (unit `unit`).
    pub step: f64,
    /// Change of the objective over `step` (objective unit).
    pub change: Option<f64>,
    /// Unit of the objective.
    pub objective_unit: &'a str,
    /// Whether a price could be computed.
    pub status: PriceStatus,
    /// The finite-difference check.
    pub check: Option<&'a Check>,
    /// The priced statement for a reader.
    pub sentence: String,
}

/// The `results.json` records of the sensitivities, in the solution's order.
pub fn records(list: &[Sensitivity]) -> Vec<SensitivityRecord<'_>> {
    list.iter()
        .map(|s| SensitivityRecord {
            kind: s.kind,
            name: s.item.name(),
            source: explain::source(&s.source),
            per_unit: s.per_unit,
            unit: &s.unit,
            step: s.step,
            change: s.change,
            objective_unit: &s.objective_unit,
            status: s.status,
            check: s.check.as_ref(),
            sentence: explain::sentence(s),
        })
        .collect()
}

/// The `## Sensitivities` section (Markdown).
pub fn sensitivities_md(sol: &Solution, objective_unit: &str) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "## Sensitivities of the recommended design\n");
    if sol.status == SolveStatus::Infeasible {
        let _ = writeln!(
            o,
            "Not computed: the recommended design violates a constraint, so it is no optimum and has no \
             multipliers. Relax the violated limits first.\n"
        );
        return o;
    }
    if sol.pareto.is_some() {
        let _ = writeln!(
            o,
            "Not computed for a Pareto run: it has two objectives, and the recommended knee is a \
             trade-off between them, not a constrained optimum of either. The front itself shows \
             what trip time costs in vibration.\n"
        );
        return o;
    }
    if sol.sensitivities.is_empty() {
        let _ = writeln!(
            o,
            "Nothing binds: no bound or limit is active at the recommended design.\n"
        );
        return o;
    }
    let _ = writeln!(
        o,
        "The change of the optimal objective ({objective_unit}) when one binding item is relaxed, \
         the other variables re-optimised: **negative = relaxing improves** (lowers) the objective. \
         Bounds and limits are priced to first order from the multipliers of the active set \
         (finite-difference gradients at two steps, Richardson-combined; the table gives the steps' \
         relative disagreement), and each price is checked by one evaluation at the relaxed design \
         (1 % of the axis' range or of the limit; it passes within {:.0} %, with the two steps \
         agreeing within {:.0} % and the free variables at a stationary point within {:.0} % of the \
         gradient). A discrete bound is priced by the best design one step beyond it, re-optimised \
         by the same search.\n",
        100.0 * CHECK_REL_TOL,
        100.0 * STEP_AGREEMENT_TOL,
        100.0 * STATIONARITY_TOL
    );
    let _ = writeln!(
        o,
        "| item | set by | relaxation | change of the objective | check (steps agree; predicted / evaluated over 1 %) |\n|---|---|---|---|---|"
    );
    for s in &sol.sensitivities {
        let relax = match s.kind {
            Kind::Limit => format!(
                "+1 % ({} {})",
                fmt_sig(s.step, 3),
                crate::quantity::unit(&s.unit)
            ),
            Kind::Discrete => "one rope".to_string(),
            Kind::NotABound => "-".to_string(),
            Kind::Bound if s.unit == "-" => fmt_sig(s.step, 3),
            Kind::Bound => format!("{} {}", fmt_sig(s.step, 3), crate::quantity::unit(&s.unit)),
        };
        let change = match (s.status, s.change) {
            (PriceStatus::NotABound, _) => "not a bound".to_string(),
            (PriceStatus::NotDetermined, _) => "not determined (degenerate vertex)".to_string(),
            (PriceStatus::RelaxationInfeasible, Some(c)) => {
                format!("infeasible to relax (tightening: +{})", fmt_sig(-c, 4))
            }
            (PriceStatus::NeighbourInfeasible, Some(c)) => {
                format!("no feasible design ({})", fmt_sig(c, 4))
            }
            (PriceStatus::NeighbourInfeasible, None) => "no feasible design".to_string(),
            (_, Some(c)) => fmt_sig(c, 4),
            (_, None) => "-".to_string(),
        };
        let check = match &s.check {
            Some(c) => format!(
                "{:.1e}; {} / {}: {}",
                c.step_agreement_rel,
                fmt_sig(c.predicted_change, 4),
                fmt_sig(c.evaluated_change, 4),
                if c.passed { "pass" } else { "**differs**" }
            ),
            None if s.kind == Kind::Discrete => "direct evaluation".to_string(),
            None => "-".to_string(),
        };
        let _ = writeln!(
            o,
            "| {} | {} | {relax} | {change} | {check} |",
            s.item.name(),
            explain::source(&s.source)
        );
    }
    let _ = writeln!(o);
    for s in &sol.sensitivities {
        let _ = writeln!(o, "- {}", explain::sentence(s));
    }
    let _ = writeln!(o);
    o
}
