//! The discrete items of the sensitivities: a rope count at an end of its range, priced by the best
//! design with one rope more (less) re-optimised by the solve's own search, and the rope type, which
//! is not a bound.

use super::{sig, Fidelity, Kind, PriceStatus, Recommended, Sensitivity};
use crate::assess::Evaluation;
use crate::optimize::space::{design_at, screen, search_outcome_of};
use crate::optimize::{
    search, working, Bounds, FnEvaluator, OptimizeError, Outcome, SearchResult, SearchSettings,
};
use crate::problem::{Design, Problem};

/// The rope count at an end of its range, priced by the best design with one rope more (less), and
/// the rope type, which is not a bound.
pub(super) fn discrete<E>(
    problem: &Problem,
    rec: &Recommended<'_>,
    best: &Evaluation,
    settings: &SearchSettings,
    eval: &E,
    unit: &str,
) -> Vec<Sensitivity>
where
    E: Fn(&Design, Fidelity<'_>) -> Option<Evaluation> + Sync,
{
    let d = &problem.design;
    let design = rec.design;
    let mut out = Vec::new();
    let n = design.rope_count;
    let mut ends = Vec::new();
    if n == d.rope_count[1] {
        ends.push(("design.rope_count (upper bound)", n + 1));
    }
    if n == d.rope_count[0] && n > 1 {
        ends.push(("design.rope_count (lower bound)", n - 1));
    }
    for (name, m) in ends {
        out.push(neighbour(problem, rec, best, settings, eval, unit, name, m));
    }
    if let Some(pos) = d.ropes.iter().position(|r| *r == design.rope) {
        if pos == 0 || pos + 1 == d.ropes.len() {
            let end = if d.ropes.len() == 1 {
                "the only entry"
            } else if pos == 0 {
                "the first entry"
            } else {
                "the last entry"
            };
            out.push(Sensitivity {
                kind: Kind::NotABound,
                name: "design.ropes".into(),
                source: format!("rope {} is {end} of the list", design.rope),
                per_unit: None,
                unit: "-".into(),
                step: 0.0,
                change: None,
                objective_unit: unit.into(),
                status: PriceStatus::NotABound,
                check: None,
                sentence: format!(
                    "The rope type {} is {end} of design.ropes; the list is a set of choices, not an ordered range, so it is not a bound and has no price.",
                    design.rope
                ),
            });
        }
    }
    out
}

/// The best design with `m` ropes of the recommended rope (and balance ratio), re-optimised by the
/// solve's own search, warm-started at the recommended variables.
#[allow(clippy::too_many_arguments)]
fn neighbour<E>(
    problem: &Problem,
    rec: &Recommended<'_>,
    best: &Evaluation,
    settings: &SearchSettings,
    eval: &E,
    unit: &str,
    name: &str,
    m: u32,
) -> Sensitivity
where
    E: Fn(&Design, Fidelity<'_>) -> Option<Evaluation> + Sync,
{
    let design = rec.design;
    let n = design.rope_count;
    let mut p = problem.clone();
    p.design.rope_count = [m, m];
    p.design.ropes = vec![design.rope.clone()];
    p.design.balance = design.balance.map(|q| [q, q]);
    let (combos, _) = screen(&p);
    let more = if m > n { "more" } else { "less" };
    let mut item = Sensitivity {
        kind: Kind::Discrete,
        name: name.into(),
        source: format!(
            "{n} ropes at the {} of design.rope_count [{}, {}]",
            if m > n { "top" } else { "bottom" },
            problem.design.rope_count[0],
            problem.design.rope_count[1]
        ),
        per_unit: None,
        unit: "rope".into(),
        step: 1.0,
        change: None,
        objective_unit: unit.into(),
        status: PriceStatus::NeighbourInfeasible,
        check: None,
        sentence: String::new(),
    };
    let Some(bounds) = combos.first().and_then(|c| c.bounds.clone()) else {
        let why = combos
            .first()
            .and_then(|c| c.screened_reason.clone())
            .unwrap_or_else(|| "no combination".into());
        item.sentence = format!(
            "One rope {more} ({m} x {}) meets no design: {why}.",
            design.rope
        );
        return item;
    };
    let bounds = if rec.x.len() == 5 {
        let j = problem.design.jerk;
        Bounds {
            lo: vec![bounds.lo[0], j[0], j[0], j[0], j[0]],
            hi: vec![bounds.hi[0], j[1], j[1], j[1], j[1]],
        }
    } else {
        bounds
    };
    let start: Vec<f64> = rec
        .x
        .iter()
        .enumerate()
        .map(|(i, v)| v.clamp(bounds.lo[i], bounds.hi[i]))
        .collect();
    let s = SearchSettings {
        initial: vec![start],
        ..settings.clone()
    };
    let q = design.balance;
    let rope = &design.rope;
    let r = working_set_search(&p, &design_at(rope, m, q, &s.initial[0]), &bounds, &s, eval);
    let Ok(r) = r else {
        item.sentence = format!("One rope {more}: the search could not run.");
        return item;
    };
    let Some(ev) = eval(&design_at(rope, m, q, &r.x), Fidelity::Final) else {
        item.sentence = format!("One rope {more}: the final evaluation failed.");
        return item;
    };
    verdict(&mut item, &ev, &r, best, name, unit, more);
    item
}

/// The price and sentence of the neighbouring rope count from its re-optimised best design `r`
/// (evaluated as `ev`, whose design names the rope and the count) against the recommended design's
/// evaluation `best`; `more` is "more" or "less".
fn verdict(
    item: &mut Sensitivity,
    ev: &Evaluation,
    r: &SearchResult,
    best: &Evaluation,
    name: &str,
    unit: &str,
    more: &str,
) {
    let (rope, m) = (&ev.design.rope, ev.design.rope_count);
    let change = ev.objective - best.objective;
    item.change = Some(change);
    item.per_unit = Some(change);
    let found = format!(
        "{m} x {rope}, frame {:.1} kg, jerk {} m/s^3, objective {} {unit}, {} evaluations",
        r.x[0],
        r.x[1..]
            .iter()
            .map(|j| format!("{j:.4}"))
            .collect::<Vec<_>>()
            .join("/"),
        sig(ev.objective),
        r.evaluations
    );
    if ev.feasible && change > 0.0 {
        item.status = PriceStatus::Priced;
        item.sentence = format!(
            "One rope {more} does not help: its best design ({found}) is worse by {} {unit}, so relaxing {name} leaves the recommendation unchanged (best design re-optimised by the solve's search).",
            sig(change)
        );
    } else if ev.feasible {
        item.status = PriceStatus::Priced;
        item.sentence = format!(
            "Relaxing {name} by one rope ({found}) {} the objective by {} {unit} (best design re-optimised by the solve's search).",
            if change < 0.0 { "improves" } else { "changes" },
            sig(change.abs())
        );
    } else {
        let failed: Vec<&str> = ev
            .constraints
            .iter()
            .filter(|c| !c.pass)
            .map(|c| c.name.as_str())
            .collect();
        item.sentence = format!(
            "One rope {more} meets no design: the best found ({found}) violates {}; its objective changes by {} {unit}.",
            failed.join(", "),
            sig(change)
        );
    }
}

/// The search of a neighbouring rope count over a working set of runs (those deciding the start
/// design `start`); it stands when every run agrees with it at its optimum (then it is the optimum
/// over every run too), else the runs that disagree join and it is searched again, the last time
/// over every run.
fn working_set_search<E>(
    p: &Problem,
    start: &Design,
    bounds: &Bounds,
    s: &SearchSettings,
    eval: &E,
) -> Result<SearchResult, OptimizeError>
where
    E: Fn(&Design, Fidelity<'_>) -> Option<Evaluation> + Sync,
{
    let (rope, m, q) = (&start.rope, start.rope_count, start.balance);
    let outcome = |v: &[f64], f: Fidelity<'_>| match eval(&design_at(rope, m, q, v), f) {
        Some(ev) => search_outcome_of(p, &ev, bounds),
        None => Outcome {
            objective: f64::NAN,
            constraints: vec![("simulation".into(), f64::INFINITY)],
        },
    };
    let every = FnEvaluator(|v: &[f64]| outcome(v, Fidelity::Search));
    let mut w = match eval(start, Fidelity::Search) {
        Some(full) => working::working_set(p, start, &full.cases),
        None => return search(&every, bounds, s),
    };
    for _ in 1..working::WORKING_SET_ROUNDS {
        let r = search(
            &FnEvaluator(|v: &[f64]| outcome(v, Fidelity::Runs(&w))),
            bounds,
            s,
        )?;
        let d = design_at(rope, m, q, &r.x);
        let missing = match eval(&d, Fidelity::Search) {
            Some(full) if full.cases.len() == w.len() => return Ok(r),
            Some(full) => working::uncovered_runs(p, &full, &w),
            None => return Ok(r),
        };
        if missing.is_empty() {
            return Ok(r);
        }
        working::grow(&mut w, missing);
    }
    search(&every, bounds, s)
}
