//! The discrete items of the sensitivities: a rope count at an end of its range, priced by the best
//! design with one rope more (less) re-optimised by the solve's own search, and the rope type, which
//! is not a bound.

use super::{Fidelity, Kind, PriceStatus, Recommended, Sensitivity};
use crate::assess::Evaluation;
use crate::optimize::axes::{Layout, FRAME};
use crate::optimize::explain::{BoundItem, Discrete, ListEnd, Priced, Side, Source};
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
        ends.push((Side::Upper, n + 1));
    }
    if n == d.rope_count[0] && n > 1 {
        ends.push((Side::Lower, n - 1));
    }
    for (side, m) in ends {
        let item = Priced::Bound(BoundItem::Typed {
            key: "rope_count",
            corner: None,
            side,
        });
        out.push(neighbour(problem, rec, best, settings, eval, unit, item, m));
    }
    if let Some(pos) = d.ropes.iter().position(|r| *r == design.rope) {
        if pos == 0 || pos + 1 == d.ropes.len() {
            let end = if d.ropes.len() == 1 {
                ListEnd::Only
            } else if pos == 0 {
                ListEnd::First
            } else {
                ListEnd::Last
            };
            out.push(Sensitivity {
                kind: Kind::NotABound,
                item: Priced::RopeTypes,
                source: Source::RopeListEnd {
                    rope: design.rope.clone(),
                    end,
                },
                per_unit: None,
                unit: "-".into(),
                step: 0.0,
                change: None,
                objective_unit: unit.into(),
                status: PriceStatus::NotABound,
                check: None,
                discrete: Some(Discrete::RopeListEnd {
                    rope: design.rope.clone(),
                    end,
                }),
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
    priced: Priced,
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
    let more = m > n;
    let mut item = Sensitivity {
        kind: Kind::Discrete,
        item: priced,
        source: Source::RopeCountEnd {
            n,
            top: more,
            range: problem.design.rope_count,
        },
        per_unit: None,
        unit: "rope".into(),
        step: 1.0,
        change: None,
        objective_unit: unit.into(),
        status: PriceStatus::NeighbourInfeasible,
        check: None,
        discrete: None,
    };
    let Some(bounds) = combos.first().and_then(|c| c.bounds.clone()) else {
        item.discrete = Some(Discrete::NoCombination {
            more,
            rope_count: m,
            rope: design.rope.clone(),
            why: combos.first().and_then(|c| c.screened_reason.clone()),
        });
        return item;
    };
    // The screen gives the uniform box; the recommendation's layout may be the corners'.
    let layout = rec.layout;
    let bounds = layout.bounds_from_uniform(&bounds, problem.design.jerk);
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
    let start = design_at(layout, rope, m, q, &s.initial[0]);
    let r = working_set_search(&p, &start, layout, &bounds, &s, eval);
    let Ok(r) = r else {
        item.discrete = Some(Discrete::SearchFailed { more });
        return item;
    };
    let Some(ev) = eval(&design_at(layout, rope, m, q, &r.x), Fidelity::Final) else {
        item.discrete = Some(Discrete::EvaluationFailed { more });
        return item;
    };
    verdict(&mut item, &ev, layout, &r, best, unit, more);
    item
}

/// The price of the neighbouring rope count from its re-optimised best design `r` (laid out as
/// `layout`, evaluated as `ev`, whose design names the rope and the count) against the recommended
/// design's evaluation `best`; `more`: one rope more (else less).
fn verdict(
    item: &mut Sensitivity,
    ev: &Evaluation,
    layout: Layout,
    r: &SearchResult,
    best: &Evaluation,
    unit: &str,
    more: bool,
) {
    let change = ev.objective - best.objective;
    item.change = Some(change);
    item.per_unit = Some(change);
    if ev.feasible {
        item.status = PriceStatus::Priced;
    }
    item.discrete = Some(Discrete::Found {
        more,
        rope_count: ev.design.rope_count,
        rope: ev.design.rope.clone(),
        frame_kg: r.x[FRAME],
        jerks: layout
            .axes()
            .iter()
            .zip(&r.x)
            .filter(|(a, _)| a.is_jerk())
            .map(|(_, &j)| j)
            .collect(),
        objective: ev.objective,
        unit: unit.into(),
        evaluations: r.evaluations,
        feasible: ev.feasible,
        failed: ev
            .constraints
            .iter()
            .filter(|c| !c.pass)
            .map(|c| c.name.as_str())
            .collect(),
    });
}

/// The search of a neighbouring rope count over a working set of runs (those deciding the start
/// design `start`, its variables laid out as `layout`); it stands when every run agrees with it at its optimum (then it is the optimum
/// over every run too), else the runs that disagree join and it is searched again, the last time
/// over every run.
fn working_set_search<E>(
    p: &Problem,
    start: &Design,
    layout: Layout,
    bounds: &Bounds,
    s: &SearchSettings,
    eval: &E,
) -> Result<SearchResult, OptimizeError>
where
    E: Fn(&Design, Fidelity<'_>) -> Option<Evaluation> + Sync,
{
    let (rope, m, q) = (&start.rope, start.rope_count, start.balance);
    let outcome = |v: &[f64], f: Fidelity<'_>| match eval(&design_at(layout, rope, m, q, v), f) {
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
        let d = design_at(layout, rope, m, q, &r.x);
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
