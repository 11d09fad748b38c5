//! Evaluation cache and bookkeeping of one sub-problem search.
//!
//! Every distinct point is evaluated once: the cache key is `x` quantised per axis to
//! [`KEY_REL_QUANTUM`] times the axis' magnitude, kept in a `BTreeMap` (deterministic, no hash
//! order). Records are kept in evaluation order; the best record follows the ranking of
//! [`Record::better_than`] (feasible beats infeasible, then objective, or violation for two
//! infeasible points), ties keep the earlier record.

use std::cell::{Cell, RefCell};
use std::collections::BTreeMap;

use rayon::prelude::*;

use super::{Evaluator, Outcome};

/// Relative size of the cache's quantisation step [-]: two points closer than this fraction of
/// the axis magnitude on every axis are the same design (far below any physical resolution of
/// frame mass or jerk, far above f64 rounding).
pub(crate) const KEY_REL_QUANTUM: f64 = 1e-9;

/// Cap on the penalised merit [-] so that direct-search arithmetic never meets inf/NaN.
pub(crate) const MERIT_CAP: f64 = 1e12;

/// One evaluated design.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Record {
    /// Design variables.
    pub x: Vec<f64>,
    /// What the evaluator returned.
    pub outcome: Outcome,
    /// Sum of positive constraint values, +inf for NaN/inf objective or constraint [-].
    pub violation: f64,
    /// All constraints <= 0 and a finite objective.
    pub feasible: bool,
}

impl Record {
    pub(crate) fn new(x: Vec<f64>, outcome: Outcome) -> Record {
        let violation = outcome.violation();
        let feasible = outcome.is_feasible();
        Record {
            x,
            outcome,
            violation,
            feasible,
        }
    }

    /// Strict ranking: feasible beats infeasible; two feasible by objective; two infeasible by
    /// violation, then objective.
    pub(crate) fn better_than(&self, other: &Record) -> bool {
        match (self.feasible, other.feasible) {
            (true, false) => true,
            (false, true) => false,
            (true, true) => self.outcome.objective < other.outcome.objective,
            (false, false) => {
                if self.violation != other.violation {
                    self.violation < other.violation
                } else {
                    // NaN objectives compare false both ways: never "better".
                    self.outcome.objective < other.outcome.objective
                }
            }
        }
    }
}

/// Scales of the penalised merit `f/f_scale + rho * violation`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Scale {
    /// Objective scale [objective unit]: median |f| of the first sample.
    pub f_scale: f64,
    /// Penalty weight on the summed relative violation [-].
    pub rho: f64,
}

impl Scale {
    /// Penalised merit of a record in scaled units, capped at [`MERIT_CAP`].
    pub(crate) fn merit(&self, r: &Record) -> f64 {
        let f = r.outcome.objective;
        if !f.is_finite() || !r.violation.is_finite() {
            return MERIT_CAP;
        }
        (f / self.f_scale + self.rho * r.violation).min(MERIT_CAP)
    }

    /// Penalised objective in the objective's own unit (for the convergence history).
    pub(crate) fn penalised(&self, r: &Record) -> f64 {
        if !r.outcome.objective.is_finite() || !r.violation.is_finite() {
            return f64::INFINITY;
        }
        r.outcome.objective + self.rho * self.f_scale * r.violation
    }
}

/// Cache + records + budget of one search.
pub(crate) struct Tracker<'a, E: Evaluator + ?Sized> {
    eval: &'a E,
    lo: Vec<f64>,
    hi: Vec<f64>,
    quantum: Vec<f64>,
    index: RefCell<BTreeMap<Vec<i64>, usize>>,
    records: RefCell<Vec<Record>>,
    best: Cell<Option<usize>>,
    limit: Cell<usize>,
}

impl<'a, E: Evaluator + ?Sized> Tracker<'a, E> {
    /// A tracker over the box `lo..=hi` with at most `limit` distinct evaluations.
    pub(crate) fn new(eval: &'a E, lo: &[f64], hi: &[f64], limit: usize) -> Self {
        let quantum = lo
            .iter()
            .zip(hi)
            .map(|(l, h)| KEY_REL_QUANTUM * l.abs().max(h.abs()).max(f64::MIN_POSITIVE))
            .collect();
        Tracker {
            eval,
            lo: lo.to_vec(),
            hi: hi.to_vec(),
            quantum,
            index: RefCell::new(BTreeMap::new()),
            records: RefCell::new(Vec::new()),
            best: Cell::new(None),
            limit: Cell::new(limit),
        }
    }

    /// Change the evaluation limit (the global stage runs under a lower one).
    pub(crate) fn set_limit(&self, limit: usize) {
        self.limit.set(limit);
    }

    /// Distinct evaluations so far.
    pub(crate) fn count(&self) -> usize {
        self.records.borrow().len()
    }

    /// Evaluations left under the current limit.
    pub(crate) fn remaining(&self) -> usize {
        self.limit.get().saturating_sub(self.count())
    }

    /// Index of the best record so far.
    pub(crate) fn best(&self) -> Option<usize> {
        self.best.get()
    }

    /// A copy of record `i`.
    pub(crate) fn get(&self, i: usize) -> Record {
        self.records.borrow()[i].clone()
    }

    /// Run `f` over all records in evaluation order.
    pub(crate) fn with_records<R>(&self, f: impl FnOnce(&[Record]) -> R) -> R {
        f(&self.records.borrow())
    }

    /// Clamp into the box (NaN coordinates go to the lower bound).
    fn clamp(&self, x: &[f64]) -> Vec<f64> {
        x.iter()
            .zip(self.lo.iter().zip(&self.hi))
            .map(|(&v, (&l, &h))| if v.is_nan() { l } else { v.clamp(l, h) })
            .collect()
    }

    fn key(&self, x: &[f64]) -> Vec<i64> {
        // `as i64` saturates; in-box values are at most 1/KEY_REL_QUANTUM quanta from 0.
        x.iter()
            .zip(&self.quantum)
            .map(|(v, q)| (v / q).round() as i64)
            .collect()
    }

    fn insert(&self, key: Vec<i64>, record: Record) -> usize {
        let mut records = self.records.borrow_mut();
        let i = records.len();
        let better = match self.best.get() {
            None => true,
            Some(b) => record.better_than(&records[b]),
        };
        records.push(record);
        if better {
            self.best.set(Some(i));
        }
        self.index.borrow_mut().insert(key, i);
        i
    }

    /// Evaluate one point (clamped into the box); `None` when it is not cached and the budget is
    /// spent.
    pub(crate) fn eval_one(&self, x: &[f64]) -> Option<usize> {
        let x = self.clamp(x);
        let key = self.key(&x);
        if let Some(&i) = self.index.borrow().get(&key) {
            return Some(i);
        }
        if self.remaining() == 0 {
            return None;
        }
        let outcome = self.eval.evaluate(&x);
        Some(self.insert(key, Record::new(x, outcome)))
    }

    /// Evaluate a batch in parallel (rayon); records are inserted in the batch's index order,
    /// so the result does not depend on thread scheduling. Points past the budget give `None`.
    pub(crate) fn eval_batch(&self, xs: &[Vec<f64>]) -> Vec<Option<usize>> {
        let clamped: Vec<Vec<f64>> = xs.iter().map(|x| self.clamp(x)).collect();
        let keys: Vec<Vec<i64>> = clamped.iter().map(|x| self.key(x)).collect();
        // First occurrence of every uncached key, in order, up to the budget.
        let mut todo: Vec<usize> = Vec::new();
        {
            let index = self.index.borrow();
            let mut seen: BTreeMap<&[i64], ()> = BTreeMap::new();
            let mut left = self.remaining();
            for (k, key) in keys.iter().enumerate() {
                if left == 0 {
                    break;
                }
                if index.contains_key(key) || seen.contains_key(key.as_slice()) {
                    continue;
                }
                seen.insert(key.as_slice(), ());
                todo.push(k);
                left -= 1;
            }
        }
        let eval = self.eval;
        let outcomes: Vec<Outcome> = todo
            .par_iter()
            .map(|&k| eval.evaluate(&clamped[k]))
            .collect();
        for (&k, outcome) in todo.iter().zip(outcomes) {
            self.insert(keys[k].clone(), Record::new(clamped[k].clone(), outcome));
        }
        let index = self.index.borrow();
        keys.iter().map(|key| index.get(key).copied()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optimize::FnEvaluator;
    use std::sync::atomic::{AtomicUsize, Ordering};

    fn outcome(f: f64, g: f64) -> Outcome {
        Outcome {
            objective: f,
            constraints: vec![("c".into(), g)],
        }
    }

    #[test]
    fn repeated_and_near_identical_points_are_evaluated_once() {
        let calls = AtomicUsize::new(0);
        let e = FnEvaluator(|x: &[f64]| {
            calls.fetch_add(1, Ordering::SeqCst);
            outcome(x[0], -1.0)
        });
        let t = Tracker::new(&e, &[0.0], &[10.0], 100);
        let a = t.eval_one(&[3.0]).unwrap();
        // 1e-12 relative is well inside the 1e-9 quantum: same key.
        let b = t.eval_one(&[3.0 + 1e-11]).unwrap();
        assert_eq!(a, b);
        let batch = t.eval_batch(&[vec![3.0], vec![4.0], vec![4.0], vec![5.0]]);
        assert_eq!(batch, vec![Some(0), Some(1), Some(1), Some(2)]);
        assert_eq!(calls.load(Ordering::SeqCst), 3);
        assert_eq!(t.count(), 3);
    }

    #[test]
    fn budget_stops_new_evaluations_but_not_cache_hits() {
        let e = FnEvaluator(|x: &[f64]| outcome(x[0], -1.0));
        let t = Tracker::new(&e, &[0.0], &[10.0], 2);
        assert!(t.eval_one(&[1.0]).is_some());
        let batch = t.eval_batch(&[vec![2.0], vec![3.0]]);
        assert_eq!(batch, vec![Some(1), None]);
        assert_eq!(t.eval_one(&[1.0]), Some(0));
        assert_eq!(t.eval_one(&[9.0]), None);
    }

    #[test]
    fn points_are_clamped_into_the_box_exactly() {
        let e = FnEvaluator(|x: &[f64]| outcome(x[0], -1.0));
        let t = Tracker::new(&e, &[0.1], &[0.7], 10);
        let i = t.eval_one(&[0.7000001]).unwrap();
        assert_eq!(t.get(i).x, vec![0.7]);
        let j = t.eval_one(&[f64::NAN]).unwrap();
        assert_eq!(t.get(j).x, vec![0.1]);
    }

    #[test]
    fn feasible_beats_infeasible_and_nan_is_never_best() {
        let e = FnEvaluator(|x: &[f64]| {
            if x[0] < 1.0 {
                outcome(f64::NAN, -1.0)
            } else if x[0] < 5.0 {
                outcome(-100.0, 0.5) // very low objective but infeasible
            } else {
                outcome(x[0], -0.1)
            }
        });
        let t = Tracker::new(&e, &[0.0], &[10.0], 10);
        t.eval_one(&[0.5]);
        t.eval_one(&[2.0]);
        assert_eq!(t.best(), Some(1)); // violation 0.5 < inf of the NaN point
        t.eval_one(&[8.0]);
        t.eval_one(&[6.0]);
        assert_eq!(t.best(), Some(3));
        assert!(t.get(0).violation.is_infinite());
    }
}
