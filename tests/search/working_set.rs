//! Working sets of the design search: the runs (case × scenario) a combination's search simulates.
//! The facts checked follow from the definitions (src/optimize/solve.rs): every item of an
//! evaluation is the worst over its runs, so a working set that holds each item's governing run
//! reproduces the whole evaluation exactly, and one that misses a governing run is caught.

use crate::hardening;
use hardening::*;
use hoistopt::assess::{aggregate, evaluate, run_count, ConstraintId};
use hoistopt::comfort::ComfortSettings;
use hoistopt::optimize::solve::{search_comfort, uncovered_runs, working_set, WORKING_SET_ACTIVE};
use hoistopt::problem::Problem;

/// The shipped seed problem (two rope-loss scenarios × four cases = eight runs) at its baseline.
fn seed() -> (Problem, hoistopt::problem::Design) {
    let p = Problem::from_toml_str(&seed_text()).unwrap();
    let d = p.baseline.clone().expect("the seed problem has a baseline");
    (p, d)
}

#[test]
fn the_working_set_of_the_seed_baseline_reproduces_its_whole_evaluation() {
    let (p, d) = seed();
    let comfort = search_comfort(&ComfortSettings::default());
    let (full, _) = evaluate(&p, &d, &p.model, &comfort).unwrap();
    assert_eq!(run_count(&p), 8, "two scenarios x four cases");
    let w = working_set(&p, &d, &full.cases);
    // Fewer runs than all: the full car never sets the ride and the 5 ms scenario is smoother
    // (observed: 1 of 8 runs at this probe, the empty car going up in the 1 ms scenario).
    assert!(!w.is_empty() && w.len() < 8, "{w:?}");
    // The items that can decide the design: the objective and every constraint within
    // WORKING_SET_ACTIVE of its limit. Each one's governing run is in the set ...
    let deciding: Vec<&str> = full
        .constraints
        .iter()
        .filter(|c| c.case.is_some() && c.scaled() >= -WORKING_SET_ACTIVE)
        .map(|c| c.name.as_str())
        .chain(["vibration_pp"])
        .collect();
    for c in full
        .constraints
        .iter()
        .filter(|c| deciding.contains(&c.name.as_str()))
    {
        let j = full
            .cases
            .iter()
            .position(|r| Some(&r.label) == c.case.as_ref())
            .unwrap();
        assert!(w.contains(&j), "{} governed by run {j}, set {w:?}", c.name);
    }
    // ... so over the set those items equal the whole evaluation's to the bit, and every other
    // item is a lower bound (the worst over fewer runs).
    let sub = w.iter().map(|&j| full.cases[j].clone()).collect();
    let part = aggregate(&p, &d, sub).unwrap();
    assert_eq!(part.objective.to_bits(), full.objective.to_bits());
    for (a, b) in part.constraints.iter().zip(&full.constraints) {
        if deciding.contains(&b.name.as_str()) {
            assert_eq!(a.value.to_bits(), b.value.to_bits(), "{}", a.name);
        } else {
            assert!(
                a.scaled() <= b.scaled(),
                "{}: {} > {}",
                a.name,
                a.scaled(),
                b.scaled()
            );
        }
    }
    assert!(uncovered_runs(&p, &full, &w).is_empty());
}

#[test]
fn a_working_set_missing_the_governing_run_is_caught() {
    let (p, d) = seed();
    let comfort = search_comfort(&ComfortSettings::default());
    let (full, _) = evaluate(&p, &d, &p.model, &comfort).unwrap();
    let vib = full
        .constraints
        .iter()
        .find(|c| c.name == ConstraintId::VibrationPp)
        .unwrap();
    let j = full
        .cases
        .iter()
        .position(|r| Some(&r.label) == vib.case.as_ref())
        .unwrap();
    // Every run but the one that governs the ride: the set's worst p-p is lower, so the check must
    // name that run (and only runs outside the set).
    let w: Vec<usize> = (0..full.cases.len()).filter(|&k| k != j).collect();
    let missing = uncovered_runs(&p, &full, &w);
    assert!(missing.contains(&j), "{missing:?}");
    assert!(missing.iter().all(|k| !w.contains(k)));
}
