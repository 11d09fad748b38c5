//! Working sets of the design search: the runs (load case × scenario) that decide a design.
//!
//! A design's evaluation is the worst of its runs, but few runs decide it: the empty car in the
//! least damped scenario sets the ride, the full car the rope tension. [`working_set`] picks, at a
//! probe design, the runs near the worst of the objective and the worst and nearby runs of each
//! constraint near its limit; over a subset every item is a lower bound of the whole evaluation, so
//! a search over it solves a relaxation. [`uncovered_runs`] finds, at the relaxation's optimum, the
//! runs outside the set that govern; they join ([`grow`]) and the search resumes. A relaxation's
//! optimum that meets every run is the optimum of the whole problem (outer approximation of minimax
//! and semi-infinite programming: Blankenship & Falk, JOTA 19, 1976).

use crate::assess::{aggregate, CaseResult, ConstraintId, Evaluation};
use crate::problem::{Design, Problem};
use std::collections::BTreeMap;

/// Band of the working set, in scaled constraint units (fraction of the limit) [-]: besides the
/// worst run of every nearly active constraint ([`WORKING_SET_ACTIVE`]), a run joins a combination's
/// working set when its value of such a constraint lies within this of the worst run's at the
/// probe design, so a run that may take over nearby is simulated from the start.
pub const WORKING_SET_BAND: f64 = 0.05;

/// A constraint is nearly active when its worst scaled value is above `-this`, i.e. within 20 % of
/// its limit [-]; the others pick no runs into a working set and are not checked against it.
pub const WORKING_SET_ACTIVE: f64 = 0.2;

/// The same band for the objective, relative to the worst run's objective [-].
pub const WORKING_SET_OBJECTIVE_BAND_REL: f64 = 0.10;

/// Rounds of working-set growth after the refinement; after the last the working set is every run [-].
pub const WORKING_SET_ROUNDS: usize = 3;

/// The runs ([`crate::assess::run_count`]) that decide a design's evaluation at the probe: for the objective and
/// every nearly active constraint ([`WORKING_SET_ACTIVE`]) whose value differs between runs, the
/// worst run and every run within [`WORKING_SET_OBJECTIVE_BAND_REL`] of it for the objective and
/// within [`WORKING_SET_BAND`] for a constraint; ascending.
pub fn working_set(problem: &Problem, design: &Design, cases: &[CaseResult]) -> Vec<usize> {
    let singles: Vec<Evaluation> = cases
        .iter()
        .filter_map(|c| aggregate(problem, design, vec![c.clone()]).ok())
        .collect();
    if singles.len() != cases.len() || singles.is_empty() {
        return (0..cases.len()).collect();
    }
    let mut chosen = std::collections::BTreeSet::new();
    let mut pick = |values: &[f64], band: f64| {
        let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
        if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
            // The same in every run (or not finite): no run is more telling than another.
            return;
        }
        for (j, &v) in values.iter().enumerate() {
            if v >= hi - band || v.is_nan() {
                chosen.insert(j);
            }
        }
    };

    let objectives: Vec<f64> = singles.iter().map(|e| e.objective).collect();
    let worst = objectives.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    pick(&objectives, WORKING_SET_OBJECTIVE_BAND_REL * worst.abs());
    for k in 0..singles[0].constraints.len() {
        let g: Vec<f64> = singles
            .iter()
            .map(|e| e.constraints.get(k).map_or(f64::NAN, |c| c.scaled()))
            .collect();
        // A constraint far from its limit at the probe decides nothing there: none of its runs
        // joins (the check at the optimum brings one in if it comes near its limit).
        let hi = g.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if hi >= -WORKING_SET_ACTIVE || hi.is_nan() {
            pick(&g, WORKING_SET_BAND);
        }
    }
    if chosen.is_empty() {
        chosen.insert(0);
    }
    chosen.into_iter().collect()
}

/// The runs of `full` (a whole evaluation) whose items the working set `w` misses: for the objective
/// and each constraint within [`WORKING_SET_ACTIVE`] of its limit (or beyond it) in `full` whose
/// worst over `w` differs from the worst over every run, the run that governs it in `full`. Empty
/// when `w` decides the objective and every constraint that can bind: a working-set optimum with no
/// uncovered run is feasible over every run with the same objective, hence optimal over every run.
pub fn uncovered_runs(problem: &Problem, full: &Evaluation, w: &[usize]) -> Vec<usize> {
    let label_run: BTreeMap<&str, usize> = full
        .cases
        .iter()
        .enumerate()
        .map(|(j, c)| (c.label.as_str(), j))
        .collect();
    let sub: Vec<CaseResult> = w
        .iter()
        .filter_map(|&j| full.cases.get(j).cloned())
        .collect();
    let Ok(part) = aggregate(problem, &full.design, sub) else {
        return (0..full.cases.len()).filter(|j| !w.contains(j)).collect();
    };
    let mut missing = std::collections::BTreeSet::new();
    let governing = |name: ConstraintId| {
        full.constraints
            .iter()
            .find(|c| c.name == name)
            .and_then(|c| c.case.as_deref())
            .and_then(|l| label_run.get(l).copied())
    };
    for (a, b) in part.constraints.iter().zip(&full.constraints) {
        // Only a constraint near or beyond its limit can change which design is optimal.
        let g = b.scaled();
        if a.value.to_bits() != b.value.to_bits() && (g >= -WORKING_SET_ACTIVE || g.is_nan()) {
            match governing(b.name) {
                Some(j) => {
                    missing.insert(j);
                }
                None => missing.extend((0..full.cases.len()).filter(|j| !w.contains(j))),
            }
        }
    }
    // An objective that differs between runs is the worst p-p (vibration and Pareto objectives),
    // the value of the vibration_pp constraint, wherever that constraint stands to its limit.
    if part.objective.to_bits() != full.objective.to_bits() {
        match governing(ConstraintId::VibrationPp) {
            Some(j) if !w.contains(&j) => {
                missing.insert(j);
            }
            _ => missing.extend((0..full.cases.len()).filter(|j| !w.contains(j))),
        }
    }
    missing.retain(|j| !w.contains(j));
    missing.into_iter().collect()
}

/// Add the runs `missing` to the working set `w`, keeping it ascending and without repeats.
pub(crate) fn grow(w: &mut Vec<usize>, missing: Vec<usize>) {
    w.extend(missing);
    w.sort_unstable();
    w.dedup();
}

/// The emergency stops (indices into `ev.stops`, an evaluation over every stop) that decide the
/// stop constraints at the probe: for each stop constraint ([`crate::stop::stop_constraints`])
/// within [`WORKING_SET_ACTIVE`] of its limit or beyond it, the worst stop and every stop within
/// [`WORKING_SET_BAND`] of it; none for a constraint equal over every stop that holds. Ascending.
pub fn stop_working_set(problem: &Problem, ev: &Evaluation) -> Vec<usize> {
    let singles: Vec<Vec<crate::assess::Constraint>> = ev
        .stops
        .iter()
        .map(|s| crate::stop::stop_constraints(problem, std::slice::from_ref(s)))
        .collect();
    let mut chosen = std::collections::BTreeSet::new();
    let Some(first) = singles.first() else {
        return Vec::new();
    };
    for k in 0..first.len() {
        let g: Vec<f64> = singles
            .iter()
            .map(|c| c.get(k).map_or(f64::NAN, |c| c.scaled()))
            .collect();
        let hi = g.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let lo = g.iter().copied().fold(f64::INFINITY, f64::min);
        if !(hi >= -WORKING_SET_ACTIVE || hi.is_nan()) {
            continue;
        }
        let fails = singles.iter().any(|c| c.get(k).is_some_and(|c| !c.pass));
        if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
            // The same at every stop: one of them tells, and only if it fails.
            if fails {
                chosen.insert(0);
            }
            continue;
        }
        for (j, &v) in g.iter().enumerate() {
            if v >= hi - WORKING_SET_BAND || v.is_nan() {
                chosen.insert(j);
            }
        }
    }
    chosen.into_iter().collect()
}

/// The emergency stops (indices into `full.stops`, an evaluation over every stop) that the stop
/// working set `w` misses: for each stop constraint within [`WORKING_SET_ACTIVE`] of its limit or
/// beyond it in `full` whose value over `w` differs from the value over every stop, the stop that
/// governs it in `full` (none for `stop_held` when no stop is unheld). Empty when `w` decides every
/// stop constraint that can bind.
pub fn uncovered_stops(problem: &Problem, full: &Evaluation, w: &[usize]) -> Vec<usize> {
    let sub: Vec<crate::stop::StopResult> = w
        .iter()
        .filter_map(|&k| full.stops.get(k).cloned())
        .collect();
    let part = crate::stop::stop_constraints(problem, &sub);
    let mut missing = std::collections::BTreeSet::new();
    for b in crate::stop::stop_constraints(problem, &full.stops) {
        // A met constraint that cannot bind (`stop_held` at 0) or one not evaluated (`stop_held`
        // when a run ended on a slip: its case names that stop) governs nothing.
        if b.pass && (!b.evaluated || !b.name.binds_when_met()) {
            continue;
        }
        let g = b.scaled();
        if !(g >= -WORKING_SET_ACTIVE || g.is_nan()) {
            continue;
        }
        let same = part
            .iter()
            .find(|a| a.name == b.name)
            .is_some_and(|a| a.value.to_bits() == b.value.to_bits());
        if same {
            continue;
        }
        // No governing stop (`stop_held` with no stop unheld: at its best value, 0): nothing to add.
        if let Some(k) = b
            .case
            .as_deref()
            .and_then(|l| full.stops.iter().position(|s| s.label == l))
        {
            missing.insert(k);
        }
    }
    missing.retain(|k| !w.contains(k));
    missing.into_iter().collect()
}
