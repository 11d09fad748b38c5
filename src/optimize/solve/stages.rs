//! The stages of [`super::solve`], each a named function over typed records.
//!
//! screen ([`super::screen`]) → [`global`] (working-set probes, the first-stage sample and scans,
//! the first-stage best re-ranked on every run) → [`local`] (the full search of the best
//! combinations and the working-set rounds) → [`corners`] or the Pareto ladder → [`final_runs`] →
//! [`rank`] → [`binding`] → [`prices`] (sensitivities). [`SearchState`] holds what the stages share:
//! one memo of simulated runs and one working set per combination, and the cancel flag. The method
//! of each stage is described in [`super::solve`]'s module documentation.

use super::{
    active_bounds, design_at, grow, outcome_of, pareto_why_lost, search_outcome_of, uncovered_runs,
    uncovered_stops, why_lost, working_set, Candidate, FrameWindow, SearchSummary, SolveError,
    ACTIVE_BOUND_REL_TOL, BINDING_MARGIN_REL, RESUME_CANDIDATES, RESUME_SPREAD, STAGE1_CANDIDATES,
    WORKING_SET_ROUNDS,
};
use crate::assess::{
    aggregate, evaluate_costed, run_count, simulate_runs_costed, CaseResult, ConstraintId,
    EvalError, Evaluation, SimCosts,
};
use crate::comfort::ComfortSettings;
use crate::optimize::axes::{Layout, FRAME};
use crate::optimize::explain::{Binding, BoundItem};
use crate::optimize::tracker::Record;
use crate::optimize::{
    rank_results, search_all, Bounds, Combination, Outcome, SearchResult, SearchSettings,
    RANK_TIE_REL_TOL,
};
use crate::problem::{Design, ModelSettings, Problem};
use crate::sim::Response;
use crate::stop::{simulate_stops, stop_count, with_stops, StopResult};
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

/// A combination's key in the memos and working sets: rope, count, balance ratio (bits).
type MemoKey = (String, u32, Option<u64>);

/// The simulated runs of each design of one combination: (layout, design variables (bits)) → run
/// index → result; `None` when a simulation of that design failed.
type RunMemo<T> = Mutex<BTreeMap<(Layout, Vec<u64>), Option<BTreeMap<usize, T>>>>;

/// The trips of each design of one combination (run index → case result).
type Memo = RunMemo<CaseResult>;

/// The emergency stops of each design of one combination (stop index, [`stop_count`] → stop result).
type StopMemo = RunMemo<StopResult>;

/// The results of the runs `w` of the design `x` (laid out as `layout`) from `memo`, simulating with `simulate` (given
/// the missing run indices, returning their results in that order) only those it lacks and
/// storing them; `None` when the design's simulation failed, now or before.
fn memoised<T: Clone, R, E>(
    memo: &RunMemo<T>,
    layout: Layout,
    x: &[f64],
    w: &[usize],
    simulate: impl FnOnce(&[usize]) -> Result<Vec<(T, R)>, E>,
) -> Option<Vec<T>> {
    let key = (layout, x.iter().map(|v| v.to_bits()).collect::<Vec<u64>>());
    let mut have = match unpoisoned(memo).get(&key) {
        Some(None) => return None,
        Some(Some(m)) => m.clone(),
        None => BTreeMap::new(),
    };
    let missing: Vec<usize> = w
        .iter()
        .copied()
        .filter(|j| !have.contains_key(j))
        .collect();
    if !missing.is_empty() {
        let simulated = simulate(&missing);
        let mut m = unpoisoned(memo);
        let Ok(simulated) = simulated else {
            // A failed simulation is an infeasible point, not a crash.
            m.insert(key, None);
            return None;
        };
        for (&j, (result, _)) in missing.iter().zip(simulated) {
            have.insert(j, result);
        }
        if let Some(Some(stored)) = m.get_mut(&key) {
            stored.extend(have.iter().map(|(j, r)| (*j, r.clone())));
        } else {
            m.insert(key, Some(have.clone()));
        }
    }
    Some(w.iter().map(|j| have[j].clone()).collect())
}

/// A final run: the evaluation of one design and its responses.
pub(super) type FinalRun = (Evaluation, Vec<Response>);

fn memo_key(c: &Combination) -> MemoKey {
    (c.rope.clone(), c.rope_count, c.balance.map(f64::to_bits))
}

fn unpoisoned<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// What the stages share: one memo per combination (the refinement replays the first stage's seeded
/// sample from it instead of simulating it again) and one working set per combination (the runs,
/// case × scenario, its search simulates: every run unless [`global`] narrows it).
pub(super) struct SearchState<'a> {
    pub problem: &'a Problem,
    pub model: ModelSettings,
    /// The search's ride-quality settings ([`super::search_comfort`]).
    pub fast_comfort: ComfortSettings,
    pub combos: &'a [Combination],
    memos: BTreeMap<MemoKey, Memo>,
    stop_memos: BTreeMap<MemoKey, StopMemo>,
    working: BTreeMap<MemoKey, Mutex<Vec<usize>>>,
    /// Every run index: the trips `0..run_count`, then the emergency stops, stop `k` at
    /// `run_count + k` ([`stop_count`]).
    pub all_runs: Vec<usize>,
    /// The number of trip runs ([`run_count`]); run indices from here on are stops.
    pub trips: usize,
    /// The trip simulations of the whole solve, per scenario (every evaluation of the solve goes
    /// through this state).
    pub costs: SimCosts,
    cancel: &'a AtomicBool,
}

impl<'a> SearchState<'a> {
    pub fn new(
        problem: &'a Problem,
        combos: &'a [Combination],
        fast_comfort: ComfortSettings,
        cancel: &'a AtomicBool,
    ) -> Self {
        let trips = run_count(problem);
        let all_runs: Vec<usize> = (0..trips + stop_count(problem)).collect();
        SearchState {
            problem,
            model: problem.model,
            fast_comfort,
            combos,
            memos: combos
                .iter()
                .map(|c| (memo_key(c), Mutex::new(BTreeMap::new())))
                .collect(),
            stop_memos: combos
                .iter()
                .map(|c| (memo_key(c), Mutex::new(BTreeMap::new())))
                .collect(),
            working: combos
                .iter()
                .map(|c| (memo_key(c), Mutex::new(all_runs.clone())))
                .collect(),
            all_runs,
            trips,
            costs: SimCosts::new(problem.scenarios().len()),
            cancel,
        }
    }

    /// [`crate::stop::evaluate`] of `design` (every trip and every stop) at the ride-quality
    /// settings `comfort`, its trips counted in [`Self::costs`].
    pub fn evaluate(
        &self,
        design: &Design,
        comfort: &ComfortSettings,
    ) -> Result<(Evaluation, Vec<Response>), EvalError> {
        crate::stop::evaluate_costed(self.problem, design, &self.model, comfort, &self.costs)
    }

    /// The caller's cancel flag is raised.
    pub fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }

    fn working_of(&self, c: &Combination) -> Vec<usize> {
        unpoisoned(&self.working[&memo_key(c)]).clone()
    }

    /// Every later stage sees every run.
    fn widen_all(&self) {
        for w in self.working.values() {
            *unpoisoned(w) = self.all_runs.clone();
        }
    }

    /// Distinct designs simulated so far, over every combination.
    pub fn simulated_points(&self) -> usize {
        self.memos.values().map(|m| unpoisoned(m).len()).sum()
    }

    /// The case results of the trip runs `w` of a combination's design `x` (laid out as
    /// `layout`), simulating those the memo lacks; `None` when a simulation failed.
    fn trips_at(
        &self,
        c: &Combination,
        layout: Layout,
        x: &[f64],
        w: &[usize],
    ) -> Option<(Design, Vec<CaseResult>)> {
        let design = design_at(layout, &c.rope, c.rope_count, c.balance, x);
        let cases = memoised(&self.memos[&memo_key(c)], layout, x, w, |missing| {
            simulate_runs_costed(
                self.problem,
                &design,
                &self.model,
                &self.fast_comfort,
                missing,
                &self.costs,
            )
        })?;
        Some((design, cases))
    }

    /// The stop results of the stops `w` (stop indices) of a combination's design `x`, simulating
    /// those the memo lacks; `None` when a stop failed.
    fn stops_at(
        &self,
        c: &Combination,
        layout: Layout,
        x: &[f64],
        w: &[usize],
    ) -> Option<Vec<StopResult>> {
        if w.is_empty() {
            return Some(Vec::new());
        }
        memoised(&self.stop_memos[&memo_key(c)], layout, x, w, |missing| {
            let design = design_at(layout, &c.rope, c.rope_count, c.balance, x);
            simulate_stops(self.problem, &design, missing)
        })
    }

    /// The runs `w` (trips and stops, see [`SearchState::all_runs`]) of a combination's design
    /// `x`: its design, the trips' case results and the stops' results.
    fn runs_at(
        &self,
        c: &Combination,
        layout: Layout,
        x: &[f64],
        w: &[usize],
    ) -> Option<(Design, Vec<CaseResult>, Vec<StopResult>)> {
        let (trips, stops) = split_runs(w, self.trips);
        let (design, cases) = self.trips_at(c, layout, x, &trips)?;
        let stops = self.stops_at(c, layout, x, &stops)?;
        Some((design, cases, stops))
    }

    /// The evaluation of a design from its runs' results ([`aggregate`] and [`with_stops`]).
    fn aggregate(
        &self,
        design: &Design,
        cases: Vec<CaseResult>,
        stops: Vec<StopResult>,
    ) -> Option<Evaluation> {
        aggregate(self.problem, design, cases)
            .ok()
            .map(|ev| with_stops(self.problem, ev, stops))
    }

    /// The whole evaluation of a combination's uniform-layout design `x` over the runs `w`.
    fn evaluation_at(&self, c: &Combination, x: &[f64], w: &[usize]) -> Option<Evaluation> {
        self.runs_at(c, Layout::Uniform, x, w)
            .and_then(|(d, cases, stops)| self.aggregate(&d, cases, stops))
    }

    /// Up to `k` uniform-layout designs already simulated for a combination (the global and local
    /// stages' points; the corner stage's are not candidates), best first by their outcome over the
    /// working set `w` (a lower bound), that rank above `above` (when given), one per
    /// [`RESUME_SPREAD`] neighbourhood and none near a point of `taken`.
    fn promising(
        &self,
        c: &Combination,
        w: &[usize],
        above: Option<&Record>,
        k: usize,
        taken: &[Vec<f64>],
    ) -> Vec<Vec<f64>> {
        let Some(b) = c.bounds.as_ref() else {
            return Vec::new();
        };
        let (w_trips, w_stops) = split_runs(w, self.trips);
        let mut better: Vec<Record> = {
            let memo = unpoisoned(&self.memos[&memo_key(c)]);
            let stop_memo = unpoisoned(&self.stop_memos[&memo_key(c)]);
            memo.iter()
                .filter(|((layout, _), _)| *layout == Layout::Uniform)
                .filter_map(|(k, runs)| {
                    let (layout, key) = k;
                    let runs = runs.as_ref()?;
                    let cases = w_trips
                        .iter()
                        .map(|j| runs.get(j).cloned())
                        .collect::<Option<Vec<_>>>()?;
                    let stops = if w_stops.is_empty() {
                        Vec::new()
                    } else {
                        let have = stop_memo.get(k)?.as_ref()?;
                        w_stops
                            .iter()
                            .map(|j| have.get(j).cloned())
                            .collect::<Option<Vec<_>>>()?
                    };
                    let x: Vec<f64> = key.iter().map(|&v| f64::from_bits(v)).collect();
                    let d = design_at(*layout, &c.rope, c.rope_count, c.balance, &x);
                    let ev = self.aggregate(&d, cases, stops)?;
                    let rec = Record::new(x, search_outcome_of(self.problem, &ev, b));
                    above.is_none_or(|a| rec.better_than(a)).then_some(rec)
                })
                .collect()
        };
        better.sort_by(|p, q| {
            if p.better_than(q) {
                std::cmp::Ordering::Less
            } else if q.better_than(p) {
                std::cmp::Ordering::Greater
            } else {
                std::cmp::Ordering::Equal
            }
        });
        // Spread over the box: a cluster of nearly equal points (a converged local search)
        // counts once.
        let near = |p: &[f64], q: &[f64]| {
            p.iter().zip(q).enumerate().all(|(i, (u, v))| {
                (u - v).abs() <= RESUME_SPREAD * (b.hi[i] - b.lo[i]).max(f64::MIN_POSITIVE)
            })
        };
        let mut out: Vec<Vec<f64>> = Vec::new();
        for rec in better {
            if out.len() >= k {
                break;
            }
            if !out.iter().chain(taken).any(|x| near(x, &rec.x)) {
                out.push(rec.x);
            }
        }
        out
    }

    /// The search's evaluator of one combination over its current working set, its variables laid
    /// out as `layout`.
    pub fn make_eval(
        &self,
        c: &Combination,
        layout: Layout,
    ) -> impl crate::optimize::Evaluator + '_ {
        let bounds = c.bounds.clone().expect("searched combinations have bounds");
        let w = self.working_of(c);
        let c = c.clone();
        crate::optimize::FnEvaluator(move |x: &[f64]| {
            if self.cancelled() {
                // Nothing after a cancel is kept: any outcome ends the search quickly.
                return Outcome {
                    objective: f64::NAN,
                    constraints: vec![("cancelled".into(), f64::INFINITY)],
                };
            }
            match self
                .runs_at(&c, layout, x, &w)
                .and_then(|(d, cases, stops)| self.aggregate(&d, cases, stops))
            {
                Some(ev) => search_outcome_of(self.problem, &ev, &bounds),
                _ => Outcome {
                    objective: f64::NAN,
                    constraints: vec![("simulation".into(), f64::INFINITY)],
                },
            }
        })
    }
}

fn optimizer_error(e: impl std::fmt::Display) -> SolveError {
    SolveError::Optimizer(e.to_string())
}

/// The global stage: each combination's working set from a probe at the centre of its box (every
/// run simulated; only with more than one run), the first-stage sample and scans of every
/// combination, and each combination's first-stage best re-chosen on every run among its best
/// [`STAGE1_CANDIDATES`] designs over the working set (a working set's outcome is a lower bound,
/// tighter for some combinations than for others, so the ranking that picks the refined
/// combinations is made on whole evaluations).
pub(super) fn global(
    s: &SearchState<'_>,
    first: &SearchSettings,
    progress: &(dyn Fn(usize, f64) + Sync),
) -> Result<Vec<Option<SearchResult>>, SolveError> {
    let problem = s.problem;
    if s.all_runs.len() > 1 {
        s.combos.par_iter().for_each(|c| {
            let Some(b) = &c.bounds else { return };
            let x: Vec<f64> = b.lo.iter().zip(&b.hi).map(|(l, h)| 0.5 * (l + h)).collect();
            // The trips only: a stop costs about ten trips (it is simulated from the departure
            // on the dense coupled model), so the stops join a working set only where the
            // verification over every run finds one governing a stop constraint near its limit.
            let trips: Vec<usize> = (0..s.trips).collect();
            if let Some((d, cases, _)) = s.runs_at(c, Layout::Uniform, &x, &trips) {
                *unpoisoned(&s.working[&memo_key(c)]) = working_set(problem, &d, &cases);
            }
        });
    }
    let mut stage1 = search_all(
        s.combos,
        |c| s.make_eval(c, Layout::Uniform),
        first,
        progress,
    )
    .map_err(optimizer_error)?;
    if s.cancelled() {
        return Err(SolveError::Cancelled);
    }
    if s.all_runs.len() > 1 {
        stage1
            .par_iter_mut()
            .zip(s.combos.par_iter())
            .for_each(|(r, c)| {
                let (Some(r), Some(b)) = (r.as_mut(), c.bounds.as_ref()) else {
                    return;
                };
                let w = s.working_of(c);
                // Every trip and the working set's stops (the stops are verified on the final
                // runs; a stop outside the set that fails there ranks the combination down).
                let ranked: Vec<usize> = (0..s.trips)
                    .chain(w.iter().copied().filter(|&j| j >= s.trips))
                    .collect();
                let mut from = vec![r.x.clone()];
                from.extend(s.promising(
                    c,
                    &w,
                    None,
                    STAGE1_CANDIDATES - 1,
                    std::slice::from_ref(&r.x),
                ));
                let mut best: Option<Record> = None;
                for x in from {
                    if let Some(ev) = s
                        .runs_at(c, Layout::Uniform, &x, &ranked)
                        .and_then(|(d, cases, stops)| s.aggregate(&d, cases, stops))
                    {
                        let rec = Record::new(x, search_outcome_of(problem, &ev, b));
                        if best.as_ref().is_none_or(|q| rec.better_than(q)) {
                            best = Some(rec);
                        }
                    }
                }
                if let Some(best) = best {
                    r.x = best.x;
                    r.feasible = best.feasible;
                    r.violation = best.violation;
                    r.outcome = best.outcome;
                }
            });
    }
    Ok(stage1)
}

/// One working-set round over the refined combinations `chosen`: every run at each optimum; where a
/// run outside the working set governs a constraint or the objective ([`uncovered_runs`]), it joins
/// (every run in the last round) and the combination is returned with the points to resume from:
/// its optimum and the designs already simulated that may still beat it (those whose working-set
/// outcome, a lower bound, ranks above its outcome over every run; the others cannot, and are
/// dropped).
fn grow_working_sets(
    s: &SearchState<'_>,
    chosen: &[usize],
    results: &[Option<SearchResult>],
    last_round: bool,
) -> Vec<(usize, Vec<Vec<f64>>)> {
    let mut redo = Vec::new();
    for &i in chosen {
        let Some(r) = &results[i] else { continue };
        let c = &s.combos[i];
        let mut w = unpoisoned(&s.working[&memo_key(c)]);
        if w.len() == s.all_runs.len() {
            continue;
        }
        let b = c.bounds.as_ref().expect("refined combinations have bounds");
        let full = s.evaluation_at(c, &r.x, &s.all_runs);
        let missing = match &full {
            Some(full) => {
                let (w_trips, w_stops) = split_runs(&w, s.trips);
                let mut m = uncovered_runs(s.problem, full, &w_trips);
                m.extend(
                    uncovered_stops(s.problem, full, &w_stops)
                        .into_iter()
                        .map(|k| s.trips + k),
                );
                m
            }
            None => s.all_runs.clone(),
        };
        if missing.is_empty() {
            continue;
        }
        let mut from = vec![r.x.clone()];
        if let Some(full) = &full {
            let best = Record::new(r.x.clone(), search_outcome_of(s.problem, full, b));
            from.extend(s.promising(
                c,
                &w,
                Some(&best),
                RESUME_CANDIDATES,
                std::slice::from_ref(&r.x),
            ));
        }
        if last_round {
            *w = s.all_runs.clone();
        } else {
            grow(&mut w, missing);
        }
        redo.push((i, from));
    }
    redo
}

/// The local stage: the full search (same seed: the sample replays from the memo) of the combinations
/// `chosen`, then up to [`WORKING_SET_ROUNDS`] working-set rounds ([`grow_working_sets`]), each
/// resuming the search from the previous optimum and from the designs that may still beat it. The
/// optimum of the working set is a lower bound of the true problem; once every run agrees with it at
/// that optimum, it is the true problem's optimum too. Returns each combination's result (`None`
/// when not refined); afterwards every working set is every run.
pub(super) fn local(
    s: &SearchState<'_>,
    settings: &SearchSettings,
    chosen: &[usize],
    progress: &(dyn Fn(usize, f64) + Sync),
) -> Result<Vec<Option<SearchResult>>, SolveError> {
    let only: Vec<Combination> = s
        .combos
        .iter()
        .enumerate()
        .map(|(i, c)| Combination {
            bounds: if chosen.contains(&i) {
                c.bounds.clone()
            } else {
                None
            },
            ..c.clone()
        })
        .collect();
    let mut stage2 = search_all(
        &only,
        |c| s.make_eval(c, Layout::Uniform),
        settings,
        progress,
    )
    .map_err(optimizer_error)?;
    for round in 0..WORKING_SET_ROUNDS {
        if s.cancelled() || s.all_runs.len() < 2 {
            break;
        }
        let redo = grow_working_sets(s, chosen, &stage2, round + 1 == WORKING_SET_ROUNDS);
        if redo.is_empty() {
            break;
        }
        let again: Vec<(usize, Result<SearchResult, SolveError>)> = redo
            .into_par_iter()
            .map(|(i, from)| {
                let c = &s.combos[i];
                let b = c.bounds.as_ref().expect("refined combinations have bounds");
                let r = crate::optimize::search(
                    &s.make_eval(c, Layout::Uniform),
                    b,
                    &super::resume_settings(settings, from),
                )
                .map_err(optimizer_error);
                (i, r)
            })
            .collect();
        for (i, r) in again {
            stage2[i] = Some(r?);
        }
    }
    s.widen_all();
    Ok(stage2)
}

/// The corner-jerk stage: the combinations `chosen` search the five-variable space from their
/// uniform-jerk optimum `results[i]` (so the larger space never does worse than the one it contains).
/// Returns, per chosen combination, its index, the search result and the corner bounds.
pub(super) fn corners(
    s: &SearchState<'_>,
    settings: &SearchSettings,
    chosen: &[usize],
    results: &[Option<SearchResult>],
) -> Vec<(usize, Result<SearchResult, SolveError>, Bounds)> {
    chosen
        .par_iter()
        .map(|&i| {
            let c = &s.combos[i];
            let uniform = c.bounds.as_ref().expect("ranked combinations have bounds");
            let bounds = super::corner_bounds(s.problem, uniform);
            let x_u = &results[i]
                .as_ref()
                .expect("ranked combinations have results")
                .x;
            let s5 = super::corner_settings(settings, x_u);
            let c5 = Combination {
                bounds: Some(bounds.clone()),
                ..c.clone()
            };
            let r = crate::optimize::search(&s.make_eval(&c5, Layout::Corners), &bounds, &s5)
                .map_err(optimizer_error);
            (i, r, bounds)
        })
        .collect()
}

/// Final runs of every combination's best design, from scratch at the report's settings. The search
/// ranks at the search's analysis rate, the final run at the report's: the two differ by a few 1e-6
/// of the objective, so a corner-jerk winner can lose to its own warm start `uniform_x` at the final
/// settings. Both are run and the better one kept (its variables written into `results`), so the
/// corner space never does worse than the uniform one it holds. `layouts[i]` is the layout of
/// `results[i]`'s variables; each `uniform_x` is laid out as [`Layout::Corners`].
pub(super) fn final_runs(
    s: &SearchState<'_>,
    comfort: &ComfortSettings,
    combos: &[Combination],
    results: &mut [Option<SearchResult>],
    layouts: &[Layout],
    uniform_x: &[Option<Vec<f64>>],
) -> Result<Vec<Option<FinalRun>>, SolveError> {
    let problem = s.problem;
    let model = problem.model;
    let every_stop: Vec<usize> = (0..s.all_runs.len() - s.trips).collect();
    // The trips from scratch at the report's settings; the stops, which do not depend on the
    // ride-quality settings, from the search's memo where the verification simulated them.
    let run = |c: &Combination, layout: Layout, x: &[f64]| {
        let design = design_at(layout, &c.rope, c.rope_count, c.balance, x);
        let (ev, responses) = evaluate_costed(problem, &design, &model, comfort, &s.costs)
            .map_err(|e| SolveError::Evaluation(e.to_string()))?;
        let stops = match s.stops_at(c, layout, x, &every_stop) {
            Some(st) => st,
            None => crate::stop::stops(problem, &design)
                .map_err(|e| SolveError::Evaluation(format!("emergency stop: {e}")))?
                .into_iter()
                .map(|(r, _)| r)
                .collect(),
        };
        Ok::<FinalRun, SolveError>((with_stops(problem, ev, stops), responses))
    };
    // The design as a drawing states it: the frame mass rounded, re-verified by its own run; when
    // the rounded design fails where the exact one passes, the exact one is kept.
    let drawing = |c: &Combination, layout: Layout, x: &[f64]| {
        let xr = drawing_frame(x, c.bounds.as_ref());
        let rounded = run(c, layout, &xr)?;
        if xr == x || rounded.0.feasible {
            return Ok::<_, SolveError>((rounded, xr));
        }
        let exact = run(c, layout, x)?;
        Ok(if exact.0.feasible {
            (exact, x.to_vec())
        } else {
            (rounded, xr)
        })
    };
    let runs: Vec<Option<(FinalRun, Option<Vec<f64>>)>> = combos
        .par_iter()
        .zip(results.par_iter())
        .zip(layouts.par_iter())
        .zip(uniform_x.par_iter())
        .map(|(((c, r), &layout), u)| {
            let Some(r) = r else { return Ok(None) };
            let (corner, xc) = drawing(c, layout, &r.x)?;
            let Some(u) = u else {
                return Ok(Some((corner, Some(xc))));
            };
            let (uniform, xu) = drawing(c, Layout::Corners, u)?;
            // The search's own ranking (feasible first, then objective; violation first when
            // both are infeasible), on the combination's uniform-jerk bounds for both.
            let uniform_better = c.bounds.as_ref().is_some_and(|b| {
                let record = |x: &[f64], ev: &Evaluation| {
                    Record::new(x.to_vec(), outcome_of(problem, ev, b))
                };
                record(&xu, &uniform.0).better_than(&record(&xc, &corner.0))
            });
            Ok(Some(if uniform_better {
                (uniform, Some(xu))
            } else {
                (corner, Some(xc))
            }))
        })
        .collect::<Result<Vec<_>, SolveError>>()?;
    Ok(runs
        .into_iter()
        .zip(results.iter_mut())
        .map(|(run, r)| {
            run.map(|(f, x)| {
                if let (Some(x), Some(r)) = (x, r.as_mut()) {
                    r.x = x;
                }
                f
            })
        })
        .collect())
}

/// Step of the recommended frame mass \[kg\]: the final designs state it to 1 kg, as a drawing does.
pub const FRAME_MASS_STEP_KG: f64 = 1.0;

/// `x` with the frame mass (entry [`FRAME`]) rounded to [`FRAME_MASS_STEP_KG`], inside the combination's
/// bounds (the rope-safety maximum rounds down, the traction minimum up); unchanged when no step lies
/// inside the bounds.
pub(super) fn drawing_frame(x: &[f64], bounds: Option<&crate::optimize::Bounds>) -> Vec<f64> {
    let mut out = x.to_vec();
    let step = FRAME_MASS_STEP_KG;
    let mut m = (x[FRAME] / step).round() * step;
    if let Some(b) = bounds {
        let (lo, hi) = (b.lo[FRAME], b.hi[FRAME]);
        if m > hi {
            m = (hi / step).floor() * step;
        }
        if m < lo {
            m = (lo / step).ceil() * step;
        }
        if m < lo || m > hi {
            m = x[FRAME];
        }
    }
    out[FRAME] = m;
    out
}

/// The ranking on the final evaluations (identical settings, so identical to the search's numbers),
/// with the Pareto knee's combination first whatever its vibration rank.
pub(super) fn rank(
    problem: &Problem,
    combos: &[Combination],
    results: &[Option<SearchResult>],
    finals: &[Option<FinalRun>],
    searched_bounds: &[Option<Bounds>],
    knee_combination: Option<usize>,
) -> Vec<usize> {
    let final_results: Vec<Option<SearchResult>> = results
        .iter()
        .zip(finals)
        .zip(searched_bounds)
        .map(|((r, f), b)| match (r, f) {
            (Some(r), Some((ev, _))) => {
                let mut r = r.clone();
                r.outcome = outcome_of(problem, ev, b.as_ref().expect("searched"));
                r.feasible = ev.feasible;
                r.violation = r.outcome.violation();
                Some(r)
            }
            _ => None,
        })
        .collect();
    let mut order = rank_results(combos, &final_results, RANK_TIE_REL_TOL);
    if let Some(k) = knee_combination {
        order.retain(|&i| i != k);
        order.insert(0, k);
    }
    order
}

/// The record of every combination after the search, in design-space order, with its rank and,
/// for each that lost, why.
#[allow(clippy::too_many_arguments)]
pub(super) fn candidates(
    problem: &Problem,
    combos: &[Combination],
    results: &[Option<SearchResult>],
    finals: &[Option<FinalRun>],
    windows: &[FrameWindow],
    refined: &[bool],
    all_screened: bool,
    order: &[usize],
    pareto_knee: bool,
) -> Vec<Candidate> {
    let best = order[0];
    let mut candidates: Vec<Candidate> = combos
        .iter()
        .zip(results)
        .zip(finals)
        .zip(windows)
        .zip(refined)
        .map(|((((c, r), f), w), &refined)| Candidate {
            rope: c.rope.clone(),
            rope_count: c.rope_count,
            balance: c.balance,
            max_frame_mass_kg: w.safety_max_kg,
            frame_window: w.clone(),
            screened_reason: c.screened_reason.clone(),
            search: r.as_ref().filter(|_| !all_screened).map(|r| SearchSummary {
                evaluations: r.evaluations,
                global_status: r.global_status,
                local_status: r.local_status,
                objective: r.outcome.objective,
                feasible: r.feasible,
                history: r.history.clone(),
                refined,
            }),
            evaluation: f.as_ref().map(|(ev, _)| ev.clone()),
            rank: None,
            why_lost: None,
        })
        .collect();
    let best_ev = finals[best]
        .as_ref()
        .map(|(ev, _)| ev.clone())
        .expect("ranked candidates are evaluated");
    for (pos, &i) in order.iter().enumerate() {
        candidates[i].rank = Some(pos + 1);
        if i != best {
            candidates[i].why_lost = Some(if pareto_knee {
                pareto_why_lost(&candidates[i])
            } else {
                why_lost(problem, &candidates[i], &best_ev)
            });
        }
    }
    candidates
}

/// The items that bind at the recommended design: constraints violated or within
/// [`BINDING_MARGIN_REL`] of their limit, the design-space bounds it sits on ([`active_bounds`]),
/// and the Pareto knee's flight-time level when its jerk is the smallest meeting it; a bound set by a
/// binding constraint is one item with it ([`Binding::list`]).
pub(super) fn binding(
    problem: &Problem,
    best_ev: &Evaluation,
    bounds: Option<&Bounds>,
    window: &FrameWindow,
    x: Option<(Layout, &[f64])>,
    pareto: Option<&crate::optimize::pareto::ParetoFront>,
) -> Vec<Binding> {
    let constraints: Vec<ConstraintId> = best_ev
        .constraints
        .iter()
        .filter(|c| !c.pass || c.name.binds_when_met())
        .filter(|c| !c.pass || c.margin.abs() <= BINDING_MARGIN_REL * c.limit.abs().max(1e-12))
        .map(|c| c.name)
        .collect();
    let mut on: Vec<BoundItem> = match (bounds, x) {
        (Some(b), Some((layout, x))) => active_bounds(problem, window, b, layout, x),
        _ => Vec::new(),
    };
    if let Some((p, a)) = pareto.and_then(|f| {
        let a = f.against;
        let span = f.points.last()?.axis(a) - f.points.first()?.axis(a);
        f.knee
            .map(|k| &f.points[k])
            .filter(|p| (p.level - p.axis(a)).abs() <= ACTIVE_BOUND_REL_TOL * span)
            .map(|p| (p, a))
    }) {
        on.push(BoundItem::ParetoLevel {
            against: a,
            level: p.level,
        });
    }
    Binding::list(&constraints, on)
}

/// The price of every binding item of the recommended design ([`super::sensitivity`]), evaluated at
/// the fidelity each step asks for; `None` evaluations after a cancel.
pub(super) fn prices(
    s: &SearchState<'_>,
    comfort: &ComfortSettings,
    rec: &crate::optimize::sensitivity::Recommended<'_>,
    best_ev: &Evaluation,
    settings: &SearchSettings,
) -> Vec<crate::optimize::sensitivity::Sensitivity> {
    use crate::optimize::sensitivity::{sensitivities, Fidelity};
    let (problem, model) = (s.problem, s.model);
    let eval = |d: &Design, f: Fidelity<'_>| {
        if s.cancelled() {
            return None;
        }
        match f {
            Fidelity::Runs(w) => {
                simulate_runs_costed(problem, d, &model, &s.fast_comfort, w, &s.costs)
                    .ok()
                    .and_then(|r| {
                        aggregate(problem, d, r.into_iter().map(|(c, _)| c).collect()).ok()
                    })
            }
            // The trips only (a stop costs about ten trips): the neighbouring rope count's search.
            Fidelity::Search => evaluate_costed(problem, d, &model, &s.fast_comfort, &s.costs)
                .ok()
                .map(|(e, _)| e),
            Fidelity::Final => evaluate_costed(problem, d, &model, comfort, &s.costs)
                .ok()
                .map(|(e, _)| e),
            Fidelity::FinalWithStops => s.evaluate(d, comfort).ok().map(|(e, _)| e),
        }
    };
    sensitivities(problem, rec, best_ev, settings, eval)
}

/// The trip runs (below `trips`) and the stop indices (the runs from `trips` on, less `trips`) of
/// the runs `w`.
fn split_runs(w: &[usize], trips: usize) -> (Vec<usize>, Vec<usize>) {
    let (t, st): (Vec<usize>, Vec<usize>) = w.iter().partition(|&&j| j < trips);
    (t, st.into_iter().map(|j| j - trips).collect())
}
