//! `solve`: the whole design search of a problem.
//!
//! 1. **Screen** every (rope, count) of the design space without simulating: a combination is dropped
//!    when `D_t/d < 40` or when even the lightest frame of the bounds violates the required safety
//!    factor. Otherwise the safety factor becomes the exact upper bound `max_frame_mass` on the frame
//!    mass (S falls linearly with frame mass), and for a uniform jerk a flight-time limit becomes the
//!    exact lower bound on the jerk (the trip time falls monotonically with the jerk). The traction
//!    rules give the exact lower bound of the frame mass. With `design.balance = [lo, hi]` every
//!    (rope, count) is a combination at each of [`BALANCE_GRID_POINTS`] balance ratios `q`, each
//!    with its own traction window; the refinement below then takes [`REFINED_COMBINATIONS`] per `q`.
//!    When the rules close every combination, each is evaluated once at the lightest frame and the
//!    lowest jerk, and the least violating of them is reported as an infeasible result.
//! 2. **Search** in two stages ([`super::search_all`]; or the full grid) with comfort, slack and
//!    flight-time constraints as scaled inequalities `g <= 0`: first the global sample, box corners
//!    and axis scans of every remaining combination, then the full search (Nelder–Mead starts and the
//!    clarabel SQP refinement, same seed, the sample replayed from a memo) of the
//!    [`REFINED_COMBINATIONS`] best. The others keep their first-stage best, which the report marks.
//!    With `jerk_mode = "corners"` those best combinations then search the four corner jerks,
//!    warm-started at their uniform-jerk optimum, so the larger space never does worse.
//!    **Working sets.** A design's evaluation is the worst of its runs (every load case in every
//!    `[uncertainty]` scenario), but few runs decide it: the empty car in the least damped scenario
//!    sets the ride, the full car the rope tension. Each combination is probed once at the centre of
//!    its box over every run, and its searches simulate only the runs that decide the probe
//!    ([`working_set`]: the runs near the worst of the objective, and the worst and the nearby runs
//!    of each constraint near its limit); a memo keeps every simulated run per
//!    design, so a run that joins later is the only one simulated again. Over a subset each item is a
//!    lower bound of the whole evaluation, so the search solves a relaxation; at every refined optimum
//!    all runs are simulated, and where a run outside the set governs the objective or a constraint
//!    near its limit ([`uncovered_runs`]) it
//!    joins and the combination is searched again from that optimum (the last of
//!    [`WORKING_SET_ROUNDS`] rounds over every run). A relaxation's optimum that meets every run is
//!    the optimum of the whole problem (the outer-approximation argument of minimax and
//!    semi-infinite programming: Blankenship & Falk, JOTA 19, 1976). A search resumed over a grown
//!    set starts from its optimum and from the designs already simulated whose working-set outcome
//!    (a lower bound) still ranks above it ([`RESUME_CANDIDATES`]). The refined combinations are
//!    chosen on every run at each combination's first-stage best, and every final run sees every run.
//!    **Emergency stops** (`[emergency_stop]`) are runs too, after the trips (stop `k` is run
//!    `run_count + k`), with their own memo. A stop costs about ten trips, so the probe simulates the
//!    trips only and a working set starts without stops; at each refined optimum every stop is
//!    simulated with every trip ([`uncovered_stops`]: a stop governing a stop constraint within
//!    [`WORKING_SET_ACTIVE`] of its limit joins), and the final runs check every stop of every
//!    combination's best design (from the memo where the verification simulated them: the stops do
//!    not depend on the ride-quality settings). The first stage's re-ranking sees every trip and the
//!    working set's stops; the sensitivities price the trip constraints and bounds, and a binding
//!    `stop_traction` or `stop_deceleration` from evaluations with the stops.
//!    Evaluations use the problem's model settings (the same as the final run), so the constraint
//!    boundary the search lands on is the one the report checks; only the ride-quality analysis runs at the simulator's own sample rate instead of resampling to the report's 2048 Hz
//!    ([`search_comfort`]: about 5x cheaper, metrics within 1e-4 relative of the final run's).
//! 3. **Final**: the best design of every combination is evaluated again from scratch, and the
//!    recommendation is the first of the ranking (feasible first, objective, then fewer ropes, then
//!    lighter frame).
//!
//! The module reads no file; it times its stages and counts the simulations of each scenario, and
//! returns both with the number of designs searched in [`Solution::info`] (a [`SolveInfo`]).

use super::axes::{Axis, Layout, FRAME, JERK};
use super::explain::{BoundItem, ScreenReason, Side, WhyLost};
use super::{
    rank_results, search_all, Bounds, Combination, Method, SearchResult, SearchSettings,
    StageStatus, RANK_TIE_REL_TOL,
};
use crate::assess::{estimate_work, Evaluation, Work};
use crate::comfort::ComfortSettings;
use crate::motion::Jerks;
use crate::problem::{Design, JerkMode, ModelSettings, Objective, Problem, SolverMethod};
use crate::sim::Response;
use serde::Serialize;
use std::sync::atomic::AtomicBool;

/// Combinations that get the full search (Nelder–Mead and SQP refinement) after every combination's
/// global sample and scans [-]: only the best few can win, so the refinement budget goes to them.
pub const REFINED_COMBINATIONS: usize = 3;

/// Combinations refined per stage: [`REFINED_COMBINATIONS`] per searched balance ratio, so that each
/// value of `q` gets the refinement budget of a problem with that `q` fixed [-].
pub(super) fn refined_count(problem: &Problem) -> usize {
    REFINED_COMBINATIONS * balance_values(problem).len()
}

/// The first stage of a search: the global sample, box corners and axis scans only.
pub(super) fn first_stage_settings(full: &SearchSettings) -> SearchSettings {
    SearchSettings {
        starts: 0,
        local_iterations: 0,
        ..full.clone()
    }
}

/// Designs already simulated, besides the optimum, that a search resumed over a grown working set
/// starts from [-]: the best of those whose working-set outcome ranks above the optimum's outcome
/// over every run (the others cannot beat it), at most one per [`RESUME_SPREAD`] neighbourhood.
pub const RESUME_CANDIDATES: usize = 8;
/// Designs of each combination's first stage evaluated over every run before the refined
/// combinations are chosen [-]: its best and the next best over its working set (one per
/// [`RESUME_SPREAD`] neighbourhood); the best of them over every run is its first-stage result.
pub const STAGE1_CANDIDATES: usize = 3;
/// Two candidate designs closer than this fraction of every axis' range are one [-].
pub const RESUME_SPREAD: f64 = 0.05;

/// The search that resumes a combination once its working set has grown, from its optimum and the
/// designs that may still beat it (`from`): no global sample beyond one point, no scans or corners;
/// Nelder–Mead from the best two and the SQP refinement.
pub(super) fn resume_settings(full: &SearchSettings, from: Vec<Vec<f64>>) -> SearchSettings {
    SearchSettings {
        particles: 1,
        corners: false,
        scan_points: 0,
        starts: 2,
        initial: from,
        ..full.clone()
    }
}

/// One (rope, count) combination after the search.
#[derive(Debug, Clone, Serialize)]
pub struct Candidate {
    /// Rope id.
    pub rope: String,
    /// Rope count.
    pub rope_count: u32,
    /// Counterweight balance ratio `q` of the combination (`design.balance`), absent for the file's
    /// counterweight [-].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub balance: Option<f64>,
    /// Largest frame mass meeting the required safety factor \[kg\].
    pub max_frame_mass_kg: f64,
    /// The frame-mass window `[traction minimum, safety maximum]` of the combination.
    pub frame_window: FrameWindow,
    /// Why the combination was dropped before simulating, if it was.
    pub screened_reason: Option<ScreenReason>,
    /// Search statistics (absent for a screened combination).
    pub search: Option<SearchSummary>,
    /// Final evaluation of its best design at the full model settings.
    #[serde(skip)]
    pub evaluation: Option<Evaluation>,
    /// Position in the ranking (1 = recommended), absent when screened.
    pub rank: Option<usize>,
    /// Why it lost to the recommended design (absent for the winner and screened ones).
    pub why_lost: Option<WhyLost>,
}

/// What the report shows of one combination's search.
#[derive(Debug, Clone, Serialize)]
pub struct SearchSummary {
    /// Distinct evaluations.
    pub evaluations: usize,
    /// Global stage status.
    pub global_status: StageStatus,
    /// Local stage status.
    pub local_status: StageStatus,
    /// Best objective found during the search, and whether that point was feasible.
    pub objective: f64,
    /// Feasible at the end of the search.
    pub feasible: bool,
    /// `(evaluations, best penalised objective)` convergence history.
    pub history: Vec<(usize, f64)>,
    /// Whether the combination got the full search (refinement) or only the global sample and scans.
    pub refined: bool,
}

/// Overall outcome.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SolveStatus {
    /// A design meets every constraint.
    Feasible,
    /// Nothing meets every constraint; the least-violating design is recommended.
    Infeasible,
}

/// The result of `solve`.
#[derive(Debug, Clone)]
pub struct Solution {
    /// Feasible or not.
    pub status: SolveStatus,
    /// Index into `candidates` of the recommended design.
    pub recommended: usize,
    /// Responses of the recommended design per case (for CSVs and plots).
    pub recommended_responses: Vec<Response>,
    /// Every combination, in design-space order (ropes as listed, then counts ascending).
    pub candidates: Vec<Candidate>,
    /// Baseline evaluation and responses, when the problem has a baseline.
    pub baseline: Option<(Evaluation, Vec<Response>)>,
    /// Settings the search used.
    pub search_settings: SearchSettings,
    /// What the solve spent: designs searched, stage wall times, simulations per scenario.
    pub info: SolveInfo,
    /// The items that bind at the recommended design: constraints with a margin below 1 % of the
    /// limit or violated, the bounds the design sits on, each item once (a bound set by a binding
    /// constraint joins it).
    pub binding: Vec<super::explain::Binding>,
    /// The front of vibration against flight time (`objective.minimize = "pareto"` only); its knee
    /// is the recommended design.
    pub pareto: Option<super::pareto::ParetoFront>,
    /// What each binding bound and limit of the recommended design costs
    /// ([`super::sensitivity`]); empty when the recommendation is infeasible.
    pub sensitivities: Vec<super::sensitivity::Sensitivity>,
    /// The emergency stops of the recommended design with their time series (for the report's
    /// plot and the stop CSVs); empty without `[emergency_stop]`.
    pub recommended_stops: Vec<(crate::stop::StopResult, crate::sim::stop::StopRun)>,
    /// The landing figures of the recommended design (docs/model.md §11.4); `None` when they
    /// cannot be computed (no counterweight, or a failed ring-down).
    pub recommended_landing: Option<crate::landing::Landing>,
}

impl Solution {
    /// The recommended candidate's evaluation.
    pub fn recommended_evaluation(&self) -> &Evaluation {
        self.candidates[self.recommended]
            .evaluation
            .as_ref()
            .expect("the recommended candidate is evaluated")
    }
}

/// What a solve spent, returned with its [`Solution`]: the count of designs searched (in the report)
/// and the wall-clock split (shown only when asked: it differs run to run).
#[derive(Debug, Clone)]
pub struct SolveInfo {
    /// Distinct designs simulated by the search (every case each; final runs not counted) [-].
    pub evaluations: usize,
    /// Wall time of each stage and the simulation cost of each scenario.
    pub timing: Timing,
}

/// Wall-clock split of a solve, reported only when asked (`--timing`): timings differ run to run and
/// would break the byte-for-byte determinism of the report.
#[derive(Debug, Clone, Serialize)]
pub struct Timing {
    /// Screening, search (global + local) and final runs together \[s\].
    pub total_s: f64,
    /// Screening by the rope rules \[s\].
    pub screening_s: f64,
    /// Global sample and scans of every combination (or the grid) \[s\].
    pub global_s: f64,
    /// Refinement of the best combinations \[s\].
    pub local_s: f64,
    /// Corner-jerk search of the best combinations (`corners` mode) \[s\].
    pub corners_s: f64,
    /// Flight-time ladder of the Pareto front (`objective.minimize = "pareto"`) \[s\].
    pub pareto_s: f64,
    /// Final runs, ranking and baseline \[s\].
    pub final_s: f64,
    /// Simulation cost of each scenario (one entry without `[uncertainty]`): case simulations and
    /// their wall time summed over the threads.
    pub scenarios: Vec<crate::assess::ScenarioCost>,
}

/// The moments the stages of one solve ended, from its start \[s\].
struct StageClock {
    start: std::time::Instant,
    marks: std::cell::RefCell<Vec<(SolveStage, f64)>>,
}

impl StageClock {
    fn start() -> Self {
        StageClock {
            start: std::time::Instant::now(),
            marks: std::cell::RefCell::new(Vec::new()),
        }
    }

    /// Stage `s` has just ended.
    fn mark(&self, s: SolveStage) {
        let at = self.start.elapsed().as_secs_f64();
        self.marks.borrow_mut().push((s, at));
    }

    /// The caller's `stage` callback with each stage's end marked first.
    fn relay<'a>(&'a self, stage: &'a dyn Fn(SolveStage)) -> impl Fn(SolveStage) + 'a {
        move |s| {
            self.mark(s);
            stage(s)
        }
    }

    /// The wall time of each stage and of the whole solve so far, with the scenarios' costs.
    fn timing(&self, scenarios: Vec<crate::assess::ScenarioCost>) -> Timing {
        let marks = self.marks.borrow();
        let at = |s: SolveStage| marks.iter().find(|m| m.0 == s).map_or(0.0, |m| m.1);
        let (sc, gl, lo, co, pa, fi) = (
            at(SolveStage::Screening),
            at(SolveStage::Global),
            at(SolveStage::Local),
            at(SolveStage::Corners),
            at(SolveStage::Pareto),
            at(SolveStage::Final),
        );
        // Stages that did not run (grid: no local stage; uniform: no corner stage; no Pareto
        // front) take no time.
        let lo = lo.max(gl);
        let co = co.max(lo);
        let pa = pa.max(co);
        Timing {
            total_s: self.start.elapsed().as_secs_f64(),
            screening_s: sc,
            global_s: gl - sc,
            local_s: lo - gl,
            corners_s: co - lo,
            pareto_s: pa - co,
            final_s: fi - pa,
            scenarios,
        }
    }
}

/// Why `solve` could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolveError {
    /// The search was set up wrongly (a bug, reported as a value).
    #[error("optimiser: {0}")]
    Optimizer(String),
    /// The final evaluation of a design failed.
    #[error("final evaluation: {0}")]
    Evaluation(String),
    /// The caller's cancel flag was raised ([`solve_cancellable`]); no result.
    #[error("cancelled")]
    Cancelled,
}

/// Search settings from the problem's `[solver]` table and jerk mode.
pub fn search_settings(problem: &Problem) -> SearchSettings {
    let mut s = SearchSettings {
        seed: problem.solver.seed,
        // The vibration objective oscillates in the frame mass too (it moves the natural frequency
        // against the jerk-phase duration), and the optimum often sits on a bound (smoothest
        // profile, lightest frame): scan the frame axis after the jerk axes and sample the corners.
        // A 21 x 21 grid of every combination of the seed problem finds nothing better than this.
        scan_axes: vec![1, 2, 3, 4, 0],
        corners: true,
        particles: 10,
        scan_points: 10,
        max_evaluations: 100,
        ..SearchSettings::default()
    };
    if problem.solver.method == SolverMethod::Grid {
        s.method = Method::Grid {
            points_per_axis: problem.solver.grid_points,
        };
    }
    s
}

/// An upper estimate of the number of designs `solve` simulates (every case each) [-]: the search
/// budget of every searched combination (grid: every grid point), plus the corner-jerk stage of the
/// refined combinations, plus the Pareto ladder (every level of its combinations, and a final run
/// per level optimum), plus one final run per combination and the baseline.
pub fn estimated_evaluations(problem: &Problem) -> usize {
    let (combos, _) = screen(problem);
    let searched = combos.iter().filter(|c| c.bounds.is_some()).count();
    let settings = search_settings(problem);
    let per_combination = match problem.solver.method {
        SolverMethod::Grid => {
            let axes = match problem.design.jerk_mode {
                JerkMode::Uniform => 2,
                JerkMode::Corners => 5,
            };
            problem.solver.grid_points.saturating_pow(axes)
        }
        SolverMethod::Optimize => settings.max_evaluations,
    };
    let corners = match (problem.solver.method, problem.design.jerk_mode) {
        (SolverMethod::Optimize, JerkMode::Corners) => {
            searched.min(refined_count(problem))
                * corner_settings(&settings, &[0.0, 0.0]).max_evaluations
        }
        _ => 0,
    };
    // The Pareto ladder: every level of the best combinations, and one final run per level optimum.
    let pareto = match problem.objective {
        Objective::Pareto => {
            let per_level =
                super::pareto::level_settings(&settings, Vec::new()).max_evaluations + 1;
            searched.min(super::pareto::PARETO_COMBINATIONS)
                * super::pareto::PARETO_MAX_LEVELS
                * per_level
        }
        _ => 0,
    };
    searched
        .saturating_mul(per_combination)
        .saturating_add(corners)
        .saturating_add(pareto)
        .saturating_add(combos.len() + 1)
}

/// The design of the design space whose simulation takes the most steps: the lowest jerk (longest
/// trip), the lightest frame and the most ropes (highest rope frequencies, shortest automatic step),
/// for each rope type; `None` when no design can be built.
pub fn costliest_design(problem: &Problem, settings: &ModelSettings) -> Option<(Design, Work)> {
    let d = &problem.design;
    d.ropes
        .iter()
        .filter_map(|rope| {
            let design = Design {
                frame_mass: d.frame_mass[0],
                rope_count: d.rope_count[1],
                rope: rope.clone(),
                jerks: Jerks::uniform(d.jerk[0]),
                balance: None,
            };
            estimate_work(problem, &design, settings)
                .ok()
                .map(|w| (design, w))
        })
        .max_by(|a, b| a.1.steps.total_cmp(&b.1.steps))
}

/// Settings of the corner-jerk stage (five variables: a larger sample and budget, see the optimiser's
/// module docs), warm-started at the uniform-jerk optimum `x_uniform` (`[frame, jerk]`).
pub(super) fn corner_settings(uniform: &SearchSettings, x_uniform: &[f64]) -> SearchSettings {
    SearchSettings {
        particles: 30,
        max_evaluations: 200,
        // The uniform optimum's frame and its jerk at every corner.
        initial: vec![Layout::Corners.encode(&Layout::Uniform.decode("", 0, None, x_uniform))],
        ..uniform.clone()
    }
}

/// The corner-jerk bounds of a combination from its uniform-jerk bounds: same frame-mass bounds (the
/// safety bound), each corner jerk within `design.jerk` (a flight-time limit stays a constraint, since
/// one soft corner can be bought with harder others).
pub(super) fn corner_bounds(problem: &Problem, uniform: &Bounds) -> Bounds {
    Layout::Corners.bounds_from_uniform(uniform, problem.design.jerk)
}

/// A stage of [`solve`] that has just ended (reported to the caller's `stage` callback as it ends;
/// the solve times them itself in [`SolveInfo::timing`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SolveStage {
    /// Screening by the rope rules (no simulation).
    Screening,
    /// Global sample, corners and scans of every combination (or the whole grid).
    Global,
    /// Full search of the best combinations.
    Local,
    /// Corner-jerk search of the best combinations (`jerk_mode = "corners"` only).
    Corners,
    /// The flight-time ladder of the Pareto front (`objective.minimize = "pareto"` only).
    Pareto,
    /// Final runs at full settings, ranking and the baseline.
    Final,
}

/// Run the whole design search. `progress(done, best)` is called as combination searches finish,
/// `stage(s)` when a stage ends.
pub fn solve(
    problem: &Problem,
    comfort: &ComfortSettings,
    progress: &(dyn Fn(usize, f64) + Sync),
    stage: &dyn Fn(SolveStage),
) -> Result<Solution, SolveError> {
    solve_cancellable(problem, comfort, progress, stage, &AtomicBool::new(false))
}

/// [`solve`] with a cancel hook: once `cancel` is raised (from another thread, e.g. a Ctrl-C handler)
/// every further evaluation returns at once without simulating, the running searches wind down, and
/// the call returns [`SolveError::Cancelled`] instead of a result. A flag that is never raised changes
/// nothing: the checks only read it.
pub fn solve_cancellable(
    problem: &Problem,
    comfort: &ComfortSettings,
    progress: &(dyn Fn(usize, f64) + Sync),
    stage: &dyn Fn(SolveStage),
    cancel: &AtomicBool,
) -> Result<Solution, SolveError> {
    let clock = StageClock::start();
    let stage = clock.relay(stage);
    let settings = search_settings(problem);
    let (combos, windows) = screen(problem);
    // When the rope rules close every combination there is nothing to search: each combination is
    // evaluated once at its least-violating point instead, and the result is infeasible.
    let all_screened = combos.iter().all(|c| c.bounds.is_none());
    stage(SolveStage::Screening);
    let s = stages::SearchState::new(problem, &combos, search_comfort(comfort), cancel);
    let mut searched_bounds: Vec<Option<Bounds>> =
        combos.iter().map(|c| c.bounds.clone()).collect();
    let (mut results, mut refined) = match settings.method {
        _ if all_screened => {
            let (points, bounds) = screened_points(problem, &combos);
            searched_bounds = bounds;
            (points, vec![false; combos.len()])
        }
        _ => searched(&s, &settings, progress, &stage)?,
    };
    // The layout of each combination's result, and the uniform-jerk optimum of each
    // corner-searched combination as a corner-jerk point.
    let searched_state = (&mut results[..], &mut refined[..], &mut searched_bounds[..]);
    let (uniform_x, mut layouts) =
        corner_stage(&s, &settings, all_screened, &stage, searched_state)?;
    let front_search = if problem.objective == Objective::Pareto && !all_screened {
        let cancelled = || s.cancelled();
        let make_eval = |c: &Combination| s.make_eval(c, Layout::Uniform);
        let f = pareto_stage(problem, &combos, &results, make_eval, &settings, &cancelled)?;
        stage(SolveStage::Pareto);
        Some(f)
    } else {
        None
    };
    if s.cancelled() {
        return Err(SolveError::Cancelled);
    }
    let evaluations = s.simulated_points();
    let mut finals = stages::final_runs(&s, comfort, &combos, &mut results, &layouts, &uniform_x)?;
    // Pareto: every level optimum evaluated from scratch; the knee replaces its combination's best.
    let (pareto, knee_combination) = match &front_search {
        Some(f) => {
            let (front, knee) = pareto_finals(&s, comfort, &combos, f)?;
            let combination = knee.map(|(i, x, run)| {
                if let Some(r) = results[i].as_mut() {
                    r.x = x;
                    // The front's levels search the uniform layout.
                    layouts[i] = Layout::Uniform;
                }
                finals[i] = Some(run);
                i
            });
            (Some(front), combination)
        }
        None => (None, None),
    };
    let order = stages::rank(
        problem,
        &combos,
        &results,
        &finals,
        &searched_bounds,
        knee_combination,
    );
    let best = order[0];
    let (best_ev, best_responses) = finals[best]
        .clone()
        .expect("ranked candidates are evaluated");
    let status = if best_ev.feasible && !all_screened {
        SolveStatus::Feasible
    } else {
        SolveStatus::Infeasible
    };
    let candidates = stages::candidates(
        problem,
        &combos,
        &results,
        &finals,
        &windows,
        &refined,
        all_screened,
        &order,
        knee_combination.is_some(),
    );
    let best_x = results[best]
        .as_ref()
        .map(|r| (layouts[best], r.x.as_slice()));
    let binding = stages::binding(
        problem,
        &best_ev,
        searched_bounds[best].as_ref().filter(|_| !all_screened),
        &windows[best],
        best_x,
        pareto.as_ref(),
    );
    let baseline = baseline_run(&s, comfort)?;
    // The price of every binding item of a feasible recommendation (infeasible: no multipliers; a
    // Pareto run has two objectives and its knee is not a constrained optimum of either).
    let sensitivities = match (&searched_bounds[best], best_x, status) {
        (Some(bounds), Some((layout, x)), SolveStatus::Feasible) if knee_combination.is_none() => {
            let rec = super::sensitivity::Recommended {
                design: &best_ev.design,
                layout,
                x,
                bounds,
                window: &windows[best],
            };
            stages::prices(&s, comfort, &rec, &best_ev, &settings)
        }
        _ => Vec::new(),
    };
    if s.cancelled() {
        return Err(SolveError::Cancelled);
    }
    let recommended_stops = crate::stop::stops(problem, &best_ev.design)
        .map_err(|e| SolveError::Evaluation(format!("emergency stop: {e}")))?;
    let recommended_landing = crate::landing::landing(problem, &best_ev.design).ok();
    stage(SolveStage::Final);
    Ok(Solution {
        status,
        recommended: best,
        recommended_responses: best_responses,
        candidates,
        baseline,
        search_settings: settings,
        info: SolveInfo {
            evaluations,
            timing: clock.timing(s.costs.totals()),
        },
        binding,
        pareto,
        sensitivities,
        recommended_stops,
        recommended_landing,
    })
}

/// The corner-jerk stage ([`stages::corners`]) of the best combinations, with
/// `design.jerk_mode = "corners"` and the search method (not when `all_screened`): each one's
/// result, searched bounds and layout become the corner search's, and it counts as refined
/// (`searched`: results, refined flags, searched bounds); `stage` is told when it ends. Returns,
/// per combination, its uniform-jerk optimum as a corner-jerk point (`None` when not
/// corner-searched) and the layout of its result.
#[allow(clippy::type_complexity)]
fn corner_stage(
    s: &stages::SearchState<'_>,
    settings: &SearchSettings,
    all_screened: bool,
    stage: &dyn Fn(SolveStage),
    (results, refined, searched_bounds): (
        &mut [Option<SearchResult>],
        &mut [bool],
        &mut [Option<Bounds>],
    ),
) -> Result<(Vec<Option<Vec<f64>>>, Vec<Layout>), SolveError> {
    let n = s.combos.len();
    let mut uniform_x: Vec<Option<Vec<f64>>> = vec![None; n];
    let mut layouts = vec![Layout::Uniform; n];
    if s.problem.design.jerk_mode != JerkMode::Corners
        || settings.method != Method::Search
        || all_screened
    {
        return Ok((uniform_x, layouts));
    }
    let order = rank_results(s.combos, results, RANK_TIE_REL_TOL);
    let chosen: Vec<usize> = order.into_iter().take(refined_count(s.problem)).collect();
    for (i, r, b) in stages::corners(s, settings, &chosen, results) {
        let x_u = &results[i]
            .as_ref()
            .expect("ranked combinations have results")
            .x;
        // The uniform optimum as a corner-jerk point (the same jerk at every corner).
        let uniform = Layout::Uniform.decode("", 0, None, x_u);
        uniform_x[i] = Some(Layout::Corners.encode(&uniform));
        results[i] = Some(r?);
        layouts[i] = Layout::Corners;
        refined[i] = true;
        searched_bounds[i] = Some(b);
    }
    stage(SolveStage::Corners);
    Ok((uniform_x, layouts))
}

/// The `[baseline]` design with its stops at the final settings, when the problem has one.
fn baseline_run(
    s: &stages::SearchState<'_>,
    comfort: &ComfortSettings,
) -> Result<Option<(Evaluation, Vec<Response>)>, SolveError> {
    match &s.problem.baseline {
        Some(b) => {
            Ok(Some(s.evaluate(b, comfort).map_err(|e| {
                SolveError::Evaluation(format!("baseline: {e}"))
            })?))
        }
        None => Ok(None),
    }
}

pub use super::space::{
    balance_values, design_at, frame_window, screen, FrameWindow, BALANCE_GRID_POINTS,
    TRACTION_BOUND_SLACK_KG,
};
pub(crate) use super::space::{lowest_jerk, min_jerk_for_flight_time, screened_points};
pub use super::space::{
    outcome_of, search_comfort, search_outcome_of, ACTIVE_BOUND_REL_TOL, BINDING_MARGIN_REL,
    SEARCH_COMFORT_MARGIN_REL,
};
pub(crate) use super::working::grow;
pub use super::working::{
    stop_working_set, uncovered_runs, uncovered_stops, working_set, WORKING_SET_ACTIVE,
    WORKING_SET_BAND, WORKING_SET_OBJECTIVE_BAND_REL, WORKING_SET_ROUNDS,
};
mod stages;
use stages::FinalRun;

/// The grid, or the global and local stages of the search ([`stages::global`], [`stages::local`]):
/// each combination's result and whether it was refined.
fn searched(
    s: &stages::SearchState<'_>,
    settings: &SearchSettings,
    progress: &(dyn Fn(usize, f64) + Sync),
    stage: &dyn Fn(SolveStage),
) -> Result<(Vec<Option<SearchResult>>, Vec<bool>), SolveError> {
    let (problem, combos) = (s.problem, s.combos);
    Ok(match settings.method {
        Method::Grid { .. } => {
            let r = search_all(
                combos,
                |c| s.make_eval(c, Layout::Uniform),
                settings,
                progress,
            )
            .map_err(|e| SolveError::Optimizer(e.to_string()))?;
            if s.cancelled() {
                return Err(SolveError::Cancelled);
            }
            let refined = r.iter().map(Option::is_some).collect();
            stage(SolveStage::Global);
            (r, refined)
        }
        Method::Search => {
            let stage1 = stages::global(s, &first_stage_settings(settings), progress)?;
            stage(SolveStage::Global);
            let order = rank_results(combos, &stage1, RANK_TIE_REL_TOL);
            let chosen: Vec<usize> = order.into_iter().take(refined_count(problem)).collect();
            let searched = combos.iter().filter(|c| c.bounds.is_some()).count();
            let offset = |done: usize, best: f64| progress(searched + done, best);
            let stage2 = stages::local(s, settings, &chosen, &offset)?;
            let refined: Vec<bool> = stage2.iter().map(Option::is_some).collect();
            stage(SolveStage::Local);
            let merged = stage1
                .into_iter()
                .zip(stage2)
                .map(|(a, b)| b.or(a))
                .collect();
            (merged, refined)
        }
    })
}

/// The Pareto stage ([`super::pareto::front_stage`]) over the [`super::pareto::PARETO_COMBINATIONS`]
/// best combinations of the vibration search, warm-started at their optima; the flight-time levels
/// span the design space's trips, from `design.jerk`'s upper bound to the lowest admissible jerk.
fn pareto_stage<E, F>(
    problem: &Problem,
    combos: &[Combination],
    results: &[Option<SearchResult>],
    make_eval: F,
    settings: &SearchSettings,
    cancelled: &(dyn Fn() -> bool + Sync),
) -> Result<super::pareto::FrontSearch, SolveError>
where
    E: super::Evaluator,
    F: Fn(&Combination) -> E + Sync,
{
    let d = &problem.design;
    let order = rank_results(combos, results, RANK_TIE_REL_TOL);
    let chosen: Vec<usize> = order
        .into_iter()
        .take(super::pareto::PARETO_COMBINATIONS)
        .collect();
    let warm: Vec<Vec<Vec<f64>>> = chosen
        .iter()
        .map(|&i| results[i].iter().map(|r| r.x.clone()).collect())
        .collect();
    let trip = |j: f64| {
        crate::assess::profile_for(problem, Jerks::uniform(j))
            .map(|p| p.flight_time())
            .unwrap_or(f64::INFINITY)
    };
    let (j_lo, j_hi) = (lowest_jerk(problem), d.jerk[1]);
    let run = |axis: &(dyn Fn(&Combination, &[f64]) -> f64 + Sync),
               bound: &(dyn Fn(&Combination, f64) -> Option<super::pareto::LevelBound> + Sync),
               range: (f64, f64)| {
        super::pareto::front_stage(
            combos, &chosen, &warm, &make_eval, settings, axis, bound, range, cancelled,
        )
        .map_err(|e| SolveError::Optimizer(e.to_string()))
    };
    match problem.pareto_against {
        crate::problem::ParetoAgainst::FlightTime => run(
            &|_, x| trip(x[JERK]),
            &|_, t| {
                min_jerk_for_flight_time(problem, j_lo, j_hi, t)
                    .map(super::pareto::LevelBound::JerkAtLeast)
            },
            (trip(j_hi), trip(j_lo)),
        ),
        crate::problem::ParetoAgainst::MovingMass => {
            // The moving mass is the frame plus the combination's ropes (slope 1 in the frame).
            let mass = |c: &Combination, x: &[f64]| {
                let rho = problem.rope(&c.rope).map_or(0.0, |r| r.linear_density);
                crate::assess::moving_mass(
                    problem,
                    &design_at(Layout::Uniform, &c.rope, c.rope_count, c.balance, x),
                    rho,
                )
            };
            let ropes = |c: &Combination| {
                let mut x = vec![0.0; Layout::Uniform.len()];
                x[JERK] = j_hi;
                mass(c, &x)
            };
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for c in chosen.iter().map(|&i| &combos[i]) {
                if let Some(b) = &c.bounds {
                    lo = lo.min(ropes(c) + b.lo[FRAME]);
                    hi = hi.max(ropes(c) + b.hi[FRAME]);
                }
            }
            run(
                &mass,
                &|c, m| Some(super::pareto::LevelBound::FrameAtMost(m - ropes(c))),
                (lo, hi),
            )
        }
    }
}

/// The Pareto front's final runs: every level optimum evaluated from scratch at the report's settings
/// (in parallel), then [`super::pareto::finalise`]. Returns the front and, for the recommended point,
/// its combination, variables and final run.
#[allow(clippy::type_complexity)]
fn pareto_finals(
    s: &stages::SearchState<'_>,
    comfort: &ComfortSettings,
    combos: &[Combination],
    search: &super::pareto::FrontSearch,
) -> Result<
    (
        super::pareto::ParetoFront,
        Option<(usize, Vec<f64>, FinalRun)>,
    ),
    SolveError,
> {
    use rayon::prelude::*;
    let problem = s.problem;
    let runs: Vec<FinalRun> = search
        .front
        .par_iter()
        .map(|p| {
            let c = &combos[p.combination];
            // The front's points are of the uniform layout (the levels search it).
            let design = design_at(Layout::Uniform, &c.rope, c.rope_count, c.balance, &p.x);
            s.evaluate(&design, comfort)
                .map_err(|e| SolveError::Evaluation(e.to_string()))
        })
        .collect::<Result<_, _>>()?;
    let evs: Vec<Option<&Evaluation>> = runs.iter().map(|r| Some(&r.0)).collect();
    let mut names: Vec<String> = search
        .front
        .iter()
        .map(|p| p.combination)
        .collect::<std::collections::BTreeSet<_>>()
        .into_iter()
        .map(|i| format!("{} × {}", combos[i].rope_count, combos[i].rope))
        .collect();
    names.dedup();
    let (mut front, chosen) = super::pareto::finalise(search, &evs, names, problem.pareto_against);
    let Some(i) = chosen else {
        return Ok((front, None));
    };
    // The recommended point as a drawing states it, the same rule as an ordinary solve's
    // recommendation: the frame mass rounded and re-verified by its own run; when the rounded
    // design fails, the exact one is kept. The front shows the design recommended.
    let p = &search.front[i];
    let c = &combos[p.combination];
    let xr = stages::drawing_frame(&p.x, c.bounds.as_ref());
    let rounded = if xr == p.x {
        None
    } else {
        let design = design_at(Layout::Uniform, &c.rope, c.rope_count, c.balance, &xr);
        let run = s
            .evaluate(&design, comfort)
            .map_err(|e| SolveError::Evaluation(e.to_string()))?;
        run.0.feasible.then_some((xr, run))
    };
    let (x, run) = rounded.unwrap_or_else(|| (p.x.clone(), runs[i].clone()));
    let shown = front.knee.or_else(|| front.points.len().checked_sub(1));
    if let Some(point) = shown.and_then(|k| front.points.get_mut(k)) {
        point.design = run.0.design.clone();
        point.flight_time_s = run.0.flight_time_s;
        point.vibration_pp_mps2 = run.0.objective;
        point.moving_mass_kg = run.0.moving_mass_kg;
    }
    Ok((front, Some((p.combination, x, run))))
}

/// Why a combination is not the recommendation of a Pareto run.
pub(super) fn pareto_why_lost(c: &Candidate) -> WhyLost {
    match &c.evaluation {
        Some(ev) if ev.feasible => WhyLost::ParetoFeasible {
            objective: ev.objective,
            flight_time_s: ev.flight_time_s,
        },
        Some(_) => WhyLost::ParetoInfeasible,
        None => WhyLost::NotEvaluated,
    }
}

/// The design-space bounds the variables `x` (laid out as `layout`) sit on, e.g.
/// `design.jerk (lower bound)`.
pub(super) fn active_bounds(
    problem: &Problem,
    w: &FrameWindow,
    b: &Bounds,
    layout: Layout,
    x: &[f64],
) -> Vec<BoundItem> {
    let mut out = Vec::new();
    for (i, (&axis, &xi)) in layout.axes().iter().zip(x).enumerate() {
        let span = (b.hi[i] - b.lo[i]).abs().max(f64::MIN_POSITIVE);
        let [design_lo, design_hi] = axis.typed_bounds(problem).unwrap_or([b.lo[i], b.hi[i]]);
        let (key, corner) = (axis.key(), axis.corner());
        let typed = |side| BoundItem::Typed { key, corner, side };
        let frame = axis == Axis::FrameMass;
        if (xi - b.lo[i]).abs() <= ACTIVE_BOUND_REL_TOL * span {
            if axis.is_jerk() && b.lo[i] > design_lo {
                out.push(BoundItem::FlightTimeJerk { corner });
            } else if frame && b.lo[i] > design_lo {
                out.push(BoundItem::TractionMin {
                    condition: w
                        .traction_min_condition
                        .as_deref()
                        .unwrap_or("traction")
                        .into(),
                });
            } else {
                out.push(typed(Side::Lower));
            }
        } else if (xi - b.hi[i]).abs() <= ACTIVE_BOUND_REL_TOL * span {
            if frame && b.hi[i] < design_hi {
                if w.traction_max_kg.is_some_and(|t| t < w.safety_max_kg) {
                    out.push(BoundItem::TractionMax {
                        condition: w
                            .traction_max_condition
                            .as_deref()
                            .unwrap_or("traction")
                            .into(),
                    });
                } else {
                    out.push(BoundItem::SafetyMax);
                }
            } else {
                out.push(typed(Side::Upper));
            }
        }
    }
    out
}

/// Why a candidate lost to the recommended design.
pub(super) fn why_lost(problem: &Problem, c: &Candidate, best: &Evaluation) -> WhyLost {
    let Some(ev) = &c.evaluation else {
        return WhyLost::NotEvaluated;
    };
    if !ev.feasible {
        return WhyLost::Infeasible(ev.constraints.iter().filter(|k| !k.pass).cloned().collect());
    }
    let unit = crate::assess::objective_unit(problem.objective);
    let rel = (ev.objective - best.objective) / best.objective.abs().max(1e-300);
    if rel.abs() <= RANK_TIE_REL_TOL {
        WhyLost::Tie {
            objective: ev.objective,
            unit,
            rope_count: ev.design.rope_count,
            frame_mass_kg: ev.design.frame_mass,
        }
    } else {
        WhyLost::Worse {
            objective: ev.objective,
            unit,
            rel,
        }
    }
}
