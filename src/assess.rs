//! The assessment pipeline: evaluation of one design over every load case of the problem. Simulate each
//! case (in parallel, [`crate::sim`]), turn each trip into ride-quality metrics ([`crate::comfort`]),
//! check the rope safety rules ([`crate::rope::standards`]), and list every constraint with its
//! governing (worst) case. `simulate`, `solve` and `sweep` all go through [`evaluate`], so a number in a
//! report always comes from the same chain.
//!
//! Layer: between the physics and the search (`optimize`) and the reports; it builds the
//! physics modules' own parameter types from the validated [`Problem`].

use crate::comfort::{self, ComfortError, ComfortReport, ComfortSettings, RideSignal};
use crate::installation::Installation;
use crate::motion::Profile;
use crate::problem::{Case, Design, Limits, ModelSettings, Objective, Problem, TravelDirection};
use crate::rope::standards::{self, SafetyReport, MIN_D_RATIO, MIN_ROPE_COUNT};
use crate::rope::Rope;
use crate::sim::{self, Response, SimError};
use crate::traction::{self, ConditionResult, TractionInput};
use rayon::prelude::*;
use serde::Serialize;
use std::time::Instant;

pub mod campbell;
pub mod check;
mod constraint;
mod costs;
pub mod facts;
pub mod metric;
mod plant;
pub mod ride;
pub mod sweep;
pub use constraint::{Constraint, ConstraintId, Sense};
pub use costs::{ScenarioCost, SimCosts};
pub use plant::{
    drive_for, model_for, model_in, profile_for, rope_system, rope_system_in, simulate,
    simulate_with_profile,
};

/// The results of one load case.
#[derive(Debug, Clone, Serialize)]
pub struct CaseResult {
    /// Travel direction.
    pub direction: TravelDirection,
    /// Fraction of the rated load [-].
    pub load_fraction: f64,
    /// Case label, e.g. `up-1.00`; with `[uncertainty]` the scenario's number follows, e.g.
    /// `up-1.00-s3` (scenario 3 of [`Evaluation::scenarios`]).
    pub label: String,
    /// Scenario label (`EA×0.85, loss 1 ms, ecc 90°`), with `[uncertainty]` only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scenario: Option<String>,
    /// Suspended car mass per rope (cabin + frame + load) / n \[kg\].
    pub per_rope_mass_kg: f64,
    /// Trip time of the profile \[s\].
    pub flight_time_s: f64,
    /// Smallest integration step actually used (the simulator's step rule may shorten
    /// `model.time_step`; the span-adaptive step follows the spans) \[s\].
    pub time_step_s: f64,
    /// Largest integration step actually used \[s\] (equal to `time_step_s` where the step is uniform).
    pub max_time_step_s: f64,
    /// Integration steps taken [-].
    pub steps: usize,
    /// Peak |car vibration acceleration| (unweighted) [m/s²].
    pub peak_accel_vib_mps2: f64,
    /// Peak |dynamic displacement| of the car \[m\].
    pub peak_disp_dyn_m: f64,
    /// Largest rope tension at the sheave, per rope \[N\].
    pub max_tension_n: f64,
    /// Smallest rope tension at the sheave, per rope \[N\].
    pub min_tension_n: f64,
    /// Smallest rope tension at the car hitch, per rope \[N\].
    pub min_car_tension_n: f64,
    /// Peak |rim displacement| of the coupled drive \[m\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_rim_disp_m: Option<f64>,
    /// Largest counterweight-side rope tension at the sheave, per rope \[N\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_tension_cwt_n: Option<f64>,
    /// Smallest counterweight-side rope tension at the sheave, per rope \[N\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_tension_cwt_n: Option<f64>,
    /// Largest ratio of the two sheave tensions over the trip [-].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_traction_ratio: Option<f64>,
    /// The instant of the trip with the smallest dynamic traction margin, the simulated ratio against
    /// `e^(f α)` at the instantaneous rope speed ([`traction_instant`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub traction_worst: Option<TractionInstant>,
    /// A rope went slack (tension at the sheave or the car below zero) during the case.
    pub slack: bool,
    /// Time during which a sheave tension of either side was at or below zero, so that the traction
    /// ratio is undefined \[s\] (sum of the sample intervals; with a counterweight only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub slack_at_sheave_s: Option<f64>,
    /// Ride-quality metrics and their checks.
    pub comfort: ComfortReport,
}

/// Everything known about one design.
#[derive(Debug, Clone, Serialize)]
pub struct Evaluation {
    /// The design.
    pub design: Design,
    /// Trip time \[s\].
    pub flight_time_s: f64,
    /// Moving mass: frame + hoist ropes (n ρ (l_top + H)) + compensation (n ρ_c (H + l_pit)) \[kg\].
    pub moving_mass_kg: f64,
    /// Per-case results, in the problem's case order; with `[uncertainty]` every case of scenario 1,
    /// then of scenario 2, ...
    pub cases: Vec<CaseResult>,
    /// Scenario labels in order, with `[uncertainty]` only (empty: the one nominal scenario).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub scenarios: Vec<String>,
    /// Rope safety figures.
    pub safety: SafetyReport,
    /// Static traction check (EN 81-50 5.11), when the problem has a counterweight.
    pub traction: Option<TractionReport>,
    /// Every constraint at its governing case.
    pub constraints: Vec<Constraint>,
    /// The objective of the problem (unit depends on `objective.minimize`).
    pub objective: f64,
    /// All constraints hold.
    pub feasible: bool,
    /// The emergency stops checked with the evaluation (`solve`: every stop of `[emergency_stop]`
    /// over every run, a subset over a working set; `stop::with_stops`); empty otherwise.
    #[serde(skip)]
    pub stops: Vec<crate::sim::stop::StopResult>,
}

/// Why a design could not be evaluated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EvalError {
    /// The rope id is not in the catalogue.
    #[error("unknown rope id \"{0}\"")]
    UnknownRope(String),
    /// A simulation failed.
    #[error("case {case}: {source}")]
    Sim {
        /// Case label.
        case: String,
        /// The simulator's error.
        source: SimError,
    },
    /// The traction check could not be made (a groove angle it needs is missing).
    #[error("traction: {0}")]
    Traction(String),
    /// An emergency stop could not be simulated (the message names the key and the reason).
    #[error("emergency stop: {0}")]
    Stop(String),
    /// The ride-quality analysis refused the simulated signal or the settings.
    #[error("case {case}: ride-quality analysis: {source}")]
    Comfort {
        /// Case label.
        case: String,
        /// The analysis error.
        source: ComfortError,
    },
}

/// Positions over the travel at which loading and braking traction are evaluated [-].
pub const TRACTION_POSITIONS: usize = traction::MIN_POSITIONS;

/// The traction check's inputs for a (rope, count, frame mass) of the problem, 1:1 roping, when the
/// problem has a counterweight: [`traction_input_in`] of the problem's installation, with the
/// balance ratio `balance` setting the counterweight when given ([`Installation::with_balance`]).
pub fn traction_input(
    problem: &Problem,
    rope: &Rope,
    rope_count: u32,
    frame_mass: f64,
    balance: Option<f64>,
) -> Option<TractionInput> {
    let inst = problem.installation();
    let inst = match balance {
        Some(q) => inst.with_balance(q),
        None => inst,
    };
    traction_input_in(&inst, problem, rope, rope_count, frame_mass)
}

/// The traction check's inputs for a (rope, count, frame mass) of the installation `inst` (the
/// problem's, or a design's perturbation of it), when it has a counterweight: `P` = cabin + frame,
/// `M_cwt` from the installation's counterweight rule, compensation `mass_ratio n rho` per metre,
/// the tension device's whole pull `W` (half on each branch); the wrap angle, rated speed, braking
/// deceleration and stall protection from `problem.drive`.
pub fn traction_input_in(
    inst: &Installation,
    problem: &Problem,
    rope: &Rope,
    rope_count: u32,
    frame_mass: f64,
) -> Option<TractionInput> {
    let cw = inst.counterweight.as_ref()?;
    let wrap = problem.drive.wrap_angle_deg?;
    let (m_cwt, per_frame) = inst.counterweight_mass(frame_mass)?;
    let n = rope_count as f64;
    Some(TractionInput {
        car_mass: inst.cabin_mass + frame_mass,
        rated_load: inst.rated_load,
        counterweight_mass: m_cwt,
        counterweight_per_frame: per_frame,
        rope_count,
        rope_density: rope.linear_density,
        compensation_density: inst.compensation_mass_ratio * n * rope.linear_density,
        branch_pull: inst.branch_pull(),
        travelling_cable_density: inst.travelling_cable,
        travel: inst.travel,
        car_top_span: inst.top_span,
        counterweight_top_span: cw.top_span,
        pit_loop: inst.pit_loop,
        rated_speed: problem.drive.speed,
        roping: inst.roping,
        groove: inst.sheave.groove,
        wrap_angle: wrap.to_radians(),
        braking_deceleration: problem.drive.braking_deceleration,
        stall_protection: problem.drive.stall_protection,
        positions: TRACTION_POSITIONS,
        gravity: crate::problem::G,
    })
}

/// Dynamic traction margin (beyond EN 81): every simulated sheave-tension ratio of every trip against
/// `e^(f α)` at the friction of that instant's rope speed.
///
/// The friction is EN 81-50's `mu = 0.1 / (1 + v/10)` (5.11.2.3.2) of the instantaneous rope speed `v`:
/// its loading value 0.1 with the ropes at rest, its emergency-braking value at the rated speed, and
/// between the two while the car accelerates and slows down. `f` is the groove factor of the braking
/// conditions (5.11.2.3.1; proportional to `mu` for every groove) and `α` the wrap angle. The check is
/// the smallest margin `e^(f α) / ratio − 1` over all instants and cases, reported with where and when
/// it occurs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DynamicTraction {
    /// Simulated ratio at the worst instant [-].
    pub ratio: f64,
    /// `e^(f α)` at the worst instant's rope speed [-].
    pub e_f_alpha: f64,
    /// Friction coefficient at the worst instant's rope speed [-].
    pub mu: f64,
    /// The margin of the worst instant [-] ([`TractionInstant::margin`]: below −1 when a span is
    /// slack there).
    pub margin: f64,
    /// The worst instant has a span slack at the sheave (`ratio` undefined, `null`).
    pub slack: bool,
    /// Longest time any case had a span slack at the sheave \[s\] ([`CaseResult::slack_at_sheave_s`]).
    pub slack_s: f64,
    /// Case of the worst instant.
    pub case: String,
    /// Time of the worst instant from departure \[s\].
    pub time_s: f64,
    /// Car height above the bottom landing at the worst instant \[m\].
    pub car_position_m: f64,
    /// Rope speed at the worst instant [m/s].
    pub speed_mps: f64,
    /// Phase of the trip at the worst instant.
    pub phase: String,
    /// Largest simulated ratio over every case and every instant where it is defined (both sheave
    /// tensions positive) [-] (not necessarily at the worst instant).
    pub max_ratio: f64,
    /// The emergency-braking `e^(f α)` at the rated speed [-] (the static braking conditions' value).
    pub e_f_alpha_rated: f64,
    /// The margin holds at every instant.
    pub pass: bool,
}

/// The instant of one simulated trip with the smallest dynamic traction margin (see
/// [`DynamicTraction`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TractionInstant {
    /// Simulated ratio of the sheave tensions [-].
    pub ratio: f64,
    /// `e^(f α)` at the rope speed of the instant [-].
    pub e_f_alpha: f64,
    /// Friction coefficient `0.1 / (1 + v/10)` [-].
    pub mu: f64,
    /// `e^(f α) T_lo / T_hi − 1` [-] with `T_lo`, `T_hi` the smaller and larger sheave tension:
    /// `e^(f α) / ratio − 1` while both are positive, and below −1 by `e^(f α) |T_lo| / T_hi` while
    /// the lighter side is slack (`T_lo ≤ 0`), so it says how far traction is lost either way.
    pub margin: f64,
    /// The lighter side was slack at the sheave at this instant (`ratio` undefined, `null`).
    pub slack: bool,
    /// Time from departure \[s\].
    pub time_s: f64,
    /// Car height above the bottom landing \[m\].
    pub car_position_m: f64,
    /// Rope speed [m/s].
    pub speed_mps: f64,
    /// Phase of the trip (`constant acceleration`, `cruise`, `at rest after arrival`, ...).
    pub phase: String,
}

/// Name of a phase of the seven-phase profile (index of [`Profile::phase_at`]), or of the rest after
/// arrival.
fn phase_name(phase: Option<usize>) -> &'static str {
    match phase {
        Some(0) => "jerk-in of the acceleration",
        Some(1) => "constant acceleration",
        Some(2) => "jerk-out of the acceleration",
        Some(3) => "cruise",
        Some(4) => "jerk-in of the deceleration",
        Some(5) => "constant deceleration",
        Some(6) => "jerk-out of the deceleration",
        _ => "at rest after arrival",
    }
}

/// The instant of a simulated trip with the smallest dynamic traction margin, `None` without a
/// counterweight side (or without the wrap angle, or a groove angle the friction factor needs). The
/// rope speed is the commanded car speed (1:1 roping). Ties keep the first instant.
pub fn traction_instant(problem: &Problem, response: &Response) -> Option<TractionInstant> {
    let s = &response.series;
    if s.traction_ratio.is_empty() {
        return None;
    }
    let alpha = problem.drive.wrap_angle_deg?.to_radians();
    let braking = traction::Condition::BrakingLoadedDown;
    // f is proportional to mu for every groove: f(mu) = mu f(1).
    let f_per_mu = traction::friction_factor(&problem.drive.groove, 1.0, braking).ok()?;
    let h = problem.hoistway.travel;
    let mut best: Option<TractionInstant> = None;
    for (i, &ratio) in s.traction_ratio.iter().enumerate() {
        let v = s.velocity[i].abs();
        let mu = braking.mu(v);
        let limit = (f_per_mu * mu * alpha).exp();
        let margin = match (s.tension_sheave.get(i), s.tension_cwt.get(i)) {
            (Some(&a), Some(&b)) if !ratio.is_finite() => limit * a.min(b) / a.max(b) - 1.0,
            _ => limit / ratio - 1.0,
        };
        if best.as_ref().is_some_and(|b| margin >= b.margin) {
            continue;
        }
        let t = s.t[i];
        let z = match response.direction {
            TravelDirection::Up => s.travel[i],
            TravelDirection::Down => h - s.travel[i],
        };
        best = Some(TractionInstant {
            ratio,
            e_f_alpha: limit,
            mu,
            margin,
            slack: !ratio.is_finite(),
            time_s: t,
            car_position_m: z,
            speed_mps: v,
            phase: phase_name(response.profile.phase_at(t)).to_string(),
        });
    }
    best
}

/// The `traction` object of reports: the four static conditions, the exact smallest frame mass that
/// passes all of them, and the dynamic margin (when simulated with a counterweight side).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TractionReport {
    /// `loading`, `braking-loaded-down`, `braking-empty-up`, `stalled`, each at its worst position.
    pub conditions: Vec<ConditionResult>,
    /// Smallest frame mass passing every traction condition \[kg\] (0 when any frame passes; `null`
    /// when none does).
    pub min_frame_mass_kg: Option<f64>,
    /// Dynamic margin, when simulated with a counterweight side.
    pub dynamic: Option<DynamicTraction>,
    /// Every applicable static condition holds.
    pub pass: bool,
}

/// The exact traction window of frame masses `[lo, hi]` \[kg\] for a (rope, count) (and balance ratio),
/// with the conditions that set each end; `None` without a counterweight.
pub fn traction_window(
    problem: &Problem,
    rope: &Rope,
    rope_count: u32,
    balance: Option<f64>,
) -> Option<Result<traction::FrameWindow, traction::TractionError>> {
    traction_input(problem, rope, rope_count, 0.0, balance).map(|t| traction::frame_window(&t))
}

/// The static traction report of a design on its installation ([`Problem::design_installation`]),
/// `None` without a counterweight.
pub fn traction_report(
    problem: &Problem,
    rope: &Rope,
    design: &Design,
) -> Option<Result<TractionReport, traction::TractionError>> {
    let inst = problem.design_installation(design);
    let input = traction_input_in(&inst, problem, rope, design.rope_count, design.frame_mass)?;
    let run = || {
        let check = traction::check(&input)?;
        let window = traction::frame_window(
            &traction_input_in(&inst, problem, rope, design.rope_count, 0.0)
                .expect("same counterweight"),
        )?;
        let min_frame = if window.lo > window.hi {
            None
        } else {
            Some(window.lo.max(0.0))
        };
        Ok(TractionReport {
            conditions: check.conditions,
            min_frame_mass_kg: min_frame,
            dynamic: None,
            pass: check.pass,
        })
    };
    Some(run())
}

/// Moving mass of a design \[kg\]: frame, hoist ropes over the longest car-side span, compensation ropes.
pub fn moving_mass(problem: &Problem, design: &Design, rho: f64) -> f64 {
    let n = design.rope_count as f64;
    let h = &problem.hoistway;
    let hoist = n * rho * (h.top_span + h.travel);
    let comp = n * problem.compensation.mass_ratio * rho * (h.travel + h.pit_loop);
    design.frame_mass + hoist + comp
}

/// Simulate one case and compute its metrics.
pub fn evaluate_case(
    problem: &Problem,
    design: &Design,
    case: &Case,
    settings: &ModelSettings,
    comfort_settings: &ComfortSettings,
) -> Result<(CaseResult, Response), EvalError> {
    let profile = profile_for(problem, design.jerks).map_err(|e| EvalError::Sim {
        case: case.label(),
        source: SimError::Motion(e),
    })?;
    let cache = sim::ModeCache::new();
    evaluate_case_with_profile(
        DesignRuns {
            cache: &cache,
            profile: &profile,
        },
        &problem.design_installation(design),
        problem,
        design,
        case,
        settings,
        comfort_settings,
    )
}

/// What every run of one design shares: the Galerkin arrays and the design's motion profile.
#[derive(Clone, Copy)]
struct DesignRuns<'a> {
    /// The Galerkin arrays.
    cache: &'a sim::ModeCache,
    /// The design's motion profile.
    profile: &'a Profile,
}

/// [`evaluate_case`] on the installation `inst` (the problem's or a scenario's), with the design's
/// motion profile already built (shared by the scenarios).
fn evaluate_case_with_profile(
    shared: DesignRuns,
    inst: &Installation,
    problem: &Problem,
    design: &Design,
    case: &Case,
    settings: &ModelSettings,
    comfort_settings: &ComfortSettings,
) -> Result<(CaseResult, Response), EvalError> {
    let DesignRuns { cache, profile } = shared;
    let response = simulate_with_profile(cache, inst, problem, design, case, profile, settings)
        .map_err(|source| EvalError::Sim {
            case: case.label(),
            source,
        })?;
    let s = &response.series;
    let signal = RideSignal {
        t: &s.t,
        car_accel: &s.car_accel,
        car_accel_vib: &s.car_accel_vib,
        velocity: &s.velocity,
    };
    let mut comfort = comfort::evaluate(
        &signal,
        &response.profile,
        &problem.limits.comfort(),
        comfort_settings,
    )
    .map_err(|source| EvalError::Comfort {
        case: case.label(),
        source,
    })?;
    comfort.arrival_d_dyn_max_m = Some(arrival_d_dyn_max(
        &s.t,
        &s.disp_dyn,
        response.profile.flight_time(),
    ));
    let sm = &response.summary;
    let result = CaseResult {
        direction: case.direction,
        load_fraction: case.load_fraction,
        label: case.label(),
        scenario: None,
        per_rope_mass_kg: problem.per_rope_mass(
            design.frame_mass,
            design.rope_count,
            case.load_fraction,
        ),
        flight_time_s: sm.flight_time,
        time_step_s: sm.time_step,
        max_time_step_s: sm.max_time_step,
        steps: sm.steps,
        peak_accel_vib_mps2: sm.peak_accel_vib,
        peak_disp_dyn_m: sm.peak_disp_dyn,
        max_tension_n: sm.max_tension,
        min_tension_n: sm.min_tension,
        min_car_tension_n: sm.min_car_tension,
        peak_rim_disp_m: sm.peak_rim_disp,
        max_tension_cwt_n: sm.max_tension_cwt,
        min_tension_cwt_n: sm.min_tension_cwt,
        max_traction_ratio: sm.max_traction_ratio,
        traction_worst: traction_instant(problem, &response),
        slack: sm.slack,
        slack_at_sheave_s: slack_at_sheave(&response.series),
        comfort,
    };
    Ok((result, response))
}

/// Time with a sheave tension of either side at or below zero \[s\]: the sample intervals that end
/// at such a sample; `None` without a counterweight side.
pub fn slack_at_sheave(s: &sim::Series) -> Option<f64> {
    if s.tension_cwt.is_empty() {
        return None;
    }
    Some(
        (1..s
            .t
            .len()
            .min(s.tension_cwt.len())
            .min(s.tension_sheave.len()))
            .filter(|&i| s.tension_sheave[i] <= 0.0 || s.tension_cwt[i] <= 0.0)
            .map(|i| s.t[i] - s.t[i - 1])
            .sum(),
    )
}

/// Largest `|d_dyn|` \[m\] of the samples in the [`comfort::ARRIVAL_WINDOW_S`] after `arrival` \[s\]
/// (0 when none lies there).
pub fn arrival_d_dyn_max(t: &[f64], d_dyn: &[f64], arrival: f64) -> f64 {
    t.iter()
        .zip(d_dyn)
        .filter(|(&tk, _)| tk >= arrival && tk <= arrival + comfort::ARRIVAL_WINDOW_S)
        .fold(0.0f64, |m, (_, d)| m.max(d.abs()))
}

/// The case (of any scenario) with the largest value of `f`, as (value, case label, scenario label);
/// the first such case on ties.
fn worst<F: Fn(&CaseResult) -> f64>(
    cases: &[CaseResult],
    f: F,
) -> (f64, Option<String>, Option<String>) {
    cases
        .iter()
        .map(|c| (f(c), Some(c.label.clone()), c.scenario.clone()))
        .fold((f64::NEG_INFINITY, None, None), |best, x| {
            if x.0 > best.0 {
                x
            } else {
                best
            }
        })
}

/// The number of simulated runs of one evaluation: every case of every scenario [-]. Run `j` is
/// case `j % cases` of scenario `j / cases` (the order of [`Evaluation::cases`]).
pub fn run_count(problem: &Problem) -> usize {
    problem.scenarios().len() * problem.cases.len()
}

/// The design's motion profile (shared by every run), or the error of every case.
fn design_profile(problem: &Problem, design: &Design) -> Result<Profile, EvalError> {
    profile_for(problem, design.jerks).map_err(|e| EvalError::Sim {
        case: "all".into(),
        source: SimError::Motion(e),
    })
}

/// Evaluate a design over every case of the problem (cases in parallel); also return the responses.
pub fn evaluate(
    problem: &Problem,
    design: &Design,
    settings: &ModelSettings,
    comfort_settings: &ComfortSettings,
) -> Result<(Evaluation, Vec<Response>), EvalError> {
    evaluate_costed(
        problem,
        design,
        settings,
        comfort_settings,
        &SimCosts::default(),
    )
}

/// [`evaluate`] with the simulations counted in `costs`.
pub fn evaluate_costed(
    problem: &Problem,
    design: &Design,
    settings: &ModelSettings,
    comfort_settings: &ComfortSettings,
    costs: &SimCosts,
) -> Result<(Evaluation, Vec<Response>), EvalError> {
    let all: Vec<usize> = (0..run_count(problem)).collect();
    let runs = simulate_runs_costed(problem, design, settings, comfort_settings, &all, costs)?;
    let (cases, responses): (Vec<CaseResult>, Vec<Response>) = runs.into_iter().unzip();
    Ok((aggregate(problem, design, cases)?, responses))
}

/// Simulate the runs `runs` (indices as in [`run_count`]) of a design, in parallel, each with its
/// ride-quality analysis; results in the order of `runs`.
pub fn simulate_runs(
    problem: &Problem,
    design: &Design,
    settings: &ModelSettings,
    comfort_settings: &ComfortSettings,
    runs: &[usize],
) -> Result<Vec<(CaseResult, Response)>, EvalError> {
    let none = SimCosts::default();
    simulate_runs_costed(problem, design, settings, comfort_settings, runs, &none)
}

/// [`simulate_runs`] with each simulation counted in `costs` under its scenario.
pub fn simulate_runs_costed(
    problem: &Problem,
    design: &Design,
    settings: &ModelSettings,
    comfort_settings: &ComfortSettings,
    runs: &[usize],
    costs: &SimCosts,
) -> Result<Vec<(CaseResult, Response)>, EvalError> {
    // What does not depend on the scenario is built once: the profile, and the Galerkin arrays in
    // one cache shared by the runs.
    let profile = design_profile(problem, design)?;
    let cache = sim::ModeCache::new();
    let scenarios = problem.scenarios();
    let labelled = problem.uncertainty.is_some();
    // Each scenario is its perturbation of the design's installation (the balance ratio of
    // `design` in).
    let installations = problem.scenario_installations_of(&problem.design_installation(design));
    let n_cases = problem.cases.len();
    let results: Vec<Result<(CaseResult, Response), EvalError>> = runs
        .par_iter()
        .map(|&j| {
            let (s, c) = (j / n_cases, &problem.cases[j % n_cases]);
            let start = Instant::now();
            let r = evaluate_case_with_profile(
                DesignRuns {
                    cache: &cache,
                    profile: &profile,
                },
                &installations[s],
                problem,
                design,
                c,
                settings,
                comfort_settings,
            )
            .map(|(mut res, resp)| {
                if labelled {
                    res.label = format!("{}-s{}", res.label, s + 1);
                    res.scenario = Some(scenarios[s].label.clone());
                }
                (res, resp)
            })
            .map_err(|e| match e {
                EvalError::Sim { case, source } if labelled => EvalError::Sim {
                    case: format!("{case}, scenario {}", scenarios[s].label),
                    source,
                },
                EvalError::Comfort { case, source } if labelled => EvalError::Comfort {
                    case: format!("{case}, scenario {}", scenarios[s].label),
                    source,
                },
                other => other,
            });
            costs.add(s, start.elapsed());
            r
        })
        .collect();
    results.into_iter().collect()
}

/// The evaluation of a design from its simulated cases: every constraint and the objective at the
/// worst of `cases`, plus the static rope and traction checks. `cases` is every run of
/// [`run_count`] for a full evaluation, or a subset of them (a search's working set: then each
/// item is the worst over the subset, a lower bound of the full evaluation's).
pub fn aggregate(
    problem: &Problem,
    design: &Design,
    cases: Vec<CaseResult>,
) -> Result<Evaluation, EvalError> {
    let rope = problem
        .rope(&design.rope)
        .ok_or_else(|| EvalError::UnknownRope(design.rope.clone()))?;
    let profile = design_profile(problem, design)?;
    let scenarios = problem.scenarios();
    let labelled = problem.uncertainty.is_some();
    let flight_time_s = profile.flight_time();

    let max_tension = worst(&cases, |c| c.max_tension_n).0;
    let (neg_min, min_case, min_scenario) =
        worst(&cases, |c| -c.min_tension_n.min(c.min_car_tension_n));
    let min_tension = -neg_min;
    let safety = standards::assess(
        &problem.rope_safety_in(problem.design_installation(design)),
        rope,
        design.rope_count,
        design.frame_mass,
        Some(max_tension),
        Some(min_tension),
    );

    let mut traction = traction_report(problem, rope, design)
        .transpose()
        .map_err(|e| EvalError::Traction(e.to_string()))?;
    if let Some(t) = traction.as_mut() {
        t.dynamic = dynamic_traction(t, &cases);
    }

    let lim = &problem.limits;
    let mut constraints = vec![
        Constraint::new(
            ConstraintId::SafetyFactor,
            None,
            safety.factor,
            safety.required,
            "-",
            Sense::Min,
        ),
        Constraint::new(
            ConstraintId::RopeCount,
            None,
            design.rope_count as f64,
            f64::from(MIN_ROPE_COUNT),
            "-",
            Sense::Min,
        ),
        Constraint::new(
            ConstraintId::DRatio,
            None,
            safety.d_ratio,
            MIN_D_RATIO,
            "-",
            Sense::Min,
        ),
        Constraint::new(
            ConstraintId::NoSlack,
            min_case,
            min_tension,
            0.0,
            "N",
            Sense::Min,
        )
        .in_scenario(min_scenario),
    ];
    if let Some(r) = safety.pulley_d_ratio {
        constraints.push(Constraint::new(
            ConstraintId::PulleyDRatio,
            None,
            r,
            MIN_D_RATIO,
            "-",
            Sense::Min,
        ));
    }
    constraints.extend(ride_constraints(&cases, lim));
    if let Some(t) = &traction {
        constraints.extend(traction_constraints(t));
        if lim.dynamic_traction {
            if let Some(d) = &t.dynamic {
                let scenario = cases
                    .iter()
                    .find(|c| c.label == d.case)
                    .and_then(|c| c.scenario.clone());
                constraints.push(dynamic_traction_constraint(d).in_scenario(scenario));
            }
        }
    }
    if lim.groove_pressure {
        let (p, p_lim) = groove_pressure(problem, rope, design);
        constraints.push(Constraint::new(
            ConstraintId::GroovePressure,
            None,
            p,
            p_lim,
            GROOVE_PRESSURE_UNIT,
            Sense::Max,
        ));
    }
    if let Some(ft) = lim.flight_time {
        constraints.push(Constraint::new(
            ConstraintId::FlightTime,
            None,
            flight_time_s,
            ft,
            "s",
            Sense::Max,
        ));
    }
    if !has_constant_region(&profile) {
        for c in constraints.iter_mut().filter(|c| c.name.is_vibration()) {
            c.evaluated = false;
            c.pass = true;
        }
    }
    let feasible = constraints.iter().all(|c| c.pass);
    let moving_mass_kg = moving_mass(problem, design, rope.linear_density);
    let objective = match problem.objective {
        // A Pareto run scores a design by its vibration; the flight time is the front's other axis.
        Objective::Vibration | Objective::Pareto => {
            worst(&cases, |c| c.comfort.vibration_pp_max_mps2).0
        }
        Objective::FlightTime => flight_time_s,
        Objective::MovingMass => moving_mass_kg,
    };
    Ok(Evaluation {
        design: design.clone(),
        flight_time_s,
        moving_mass_kg,
        cases,
        scenarios: if labelled {
            scenarios.into_iter().map(|s| s.label).collect()
        } else {
            Vec::new()
        },
        safety,
        traction,
        constraints,
        objective,
        feasible,
        stops: Vec::new(),
    })
}

/// The ride-quality constraints at the worst of `cases`: `vibration_pp`, `vibration_a95` and
/// `acceleration` (the larger of the acceleration and the deceleration), each with its governing
/// case and scenario.
fn ride_constraints(cases: &[CaseResult], lim: &Limits) -> Vec<Constraint> {
    // The registry's metrics with a limit, each at its worst case over the runs.
    metric::CASE_METRICS
        .iter()
        .filter_map(|m| {
            let l = m.limit?;
            let sign = match m.sense {
                Sense::Max => 1.0,
                Sense::Min => -1.0,
            };
            let (v, c, sc) = worst(cases, |c| sign * m.case_value(c).unwrap_or(f64::NAN));
            Some(
                Constraint::new(l.constraint, c, sign * v, (l.of)(lim), m.unit, m.sense)
                    .in_scenario(sc),
            )
        })
        .collect()
}

/// Largest number of simulated time steps of one run, summed over its cases (`simulate`: one
/// design; `sweep`: every point, whose responses are held together) [-]. A step keeps about
/// [`SERIES_BYTES_PER_STEP`] bytes of time series in memory and writes about
/// [`CSV_BYTES_PER_STEP`] bytes of case CSV, so the limit is about 1.9 GB of memory and 2.6 GB of CSV.
pub const MAX_RUN_STEPS: f64 = 2.0e7;
/// Above this many steps per run a warning is given [-] (about 130 MB of CSV; the seed problem's
/// four cases take 6.6e4 steps: the step rule shortens the 2 ms default near the short spans).
pub const WARN_RUN_STEPS: f64 = 1.0e6;
/// Largest estimated number of simulated steps of a whole `solve` [-]: at roughly 1e7 steps per
/// second and core, about 1.5 h on two cores.
pub const MAX_SOLVE_STEPS: f64 = 1.0e11;
/// Above this estimated number of `solve` steps a warning is given [-] (a few minutes).
pub const WARN_SOLVE_STEPS: f64 = 5.0e9;
/// Time-series memory per step and case \[B\]: at most twelve `f64` columns (the coupled drive's).
pub const SERIES_BYTES_PER_STEP: f64 = 96.0;
/// Case-CSV bytes per step and case \[B\]: at most twelve formatted columns.
pub const CSV_BYTES_PER_STEP: f64 = 128.0;

/// The estimated work of simulating one design in every case of a problem.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Work {
    /// Time steps summed over the cases [-].
    pub steps: f64,
    /// Number of cases [-].
    pub cases: usize,
    /// Simulated time per case: flight time plus `model.tail` (longest case) \[s\].
    pub duration_s: f64,
    /// Smallest integration step of the cases (the step rule may shorten `model.time_step`) \[s\].
    pub time_step_s: f64,
}

/// Whether an estimated amount of work may run.
#[derive(Debug, Clone, PartialEq)]
pub enum WorkVerdict {
    /// Within the warning threshold.
    Fine,
    /// Runs, but the message says how much it costs.
    Warn(String),
    /// Exceeds a documented limit: refused before simulating (exit 2).
    Refuse(String),
}

/// Estimate the steps of simulating `design` in every case (no simulation: the profile and the
/// span-adaptive steps of [`sim::step_schedule`] only, exactly the steps `simulate` takes).
pub fn estimate_work(
    problem: &Problem,
    design: &Design,
    settings: &ModelSettings,
) -> Result<Work, EvalError> {
    let profile = profile_for(problem, design.jerks).map_err(|e| EvalError::Sim {
        case: "all".into(),
        source: SimError::Motion(e),
    })?;
    let duration_s = profile.flight_time() + settings.tail;
    let mut steps = 0.0;
    let mut time_step_s = settings.time_step;
    // Every scenario simulates every case again, with its own step rule (an undamped scenario takes
    // smaller steps).
    let installations = problem.scenario_installations_of(&problem.design_installation(design));
    let cache = sim::ModeCache::new();
    for inst in &installations {
        for case in &problem.cases {
            let model = model_in(inst, problem, design, case).map_err(|source| EvalError::Sim {
                case: case.label(),
                source,
            })?;
            let schedule = sim::step_schedule(&cache, &model, &profile, case.direction, settings);
            time_step_s = time_step_s.min(schedule.min_step());
            steps += schedule.steps() as f64 + 1.0;
        }
    }
    Ok(Work {
        steps,
        cases: problem.cases.len() * installations.len(),
        duration_s,
        time_step_s,
    })
}

/// `what` runs `work` `repeats` times (1 for `simulate`, the number of points for `sweep`): refuse
/// above [`MAX_RUN_STEPS`], warn above [`WARN_RUN_STEPS`]. The message names the keys that set
/// the work and the limit.
pub fn judge_run(what: &str, work: &Work, repeats: usize, settings: &ModelSettings) -> WorkVerdict {
    let total = work.steps * repeats as f64;
    let detail = format!(
        "{what} would simulate {total:.3e} time steps ({} x {} case(s) of {:.3} s of trip + model.tail, \
         steps down to {:.3e} s; model.time_step = {} s, model.tail = {} s): about {:.2} GB of time \
         series in memory and {:.2} GB of case CSV",
        repeats,
        work.cases,
        work.duration_s,
        work.time_step_s,
        settings.time_step,
        settings.tail,
        total * SERIES_BYTES_PER_STEP / 1e9,
        total * CSV_BYTES_PER_STEP / 1e9,
    );
    if total.is_nan() || total > MAX_RUN_STEPS {
        WorkVerdict::Refuse(format!(
            "{detail}, above the limit of {MAX_RUN_STEPS:.0e} steps: raise model.time_step, shorten \
             model.tail or the trip (hoistway.travel, drive.speed, drive.acceleration, jerk)"
        ))
    } else if total > WARN_RUN_STEPS {
        WorkVerdict::Warn(format!(
            "{detail} (warning above {WARN_RUN_STEPS:.0e} steps)"
        ))
    } else {
        WorkVerdict::Fine
    }
}

/// `solve` simulates about `evaluations` designs of `work` each: refuse above
/// [`MAX_SOLVE_STEPS`] in total or [`MAX_RUN_STEPS`] per design, warn above [`WARN_SOLVE_STEPS`].
pub fn judge_solve(work: &Work, evaluations: usize, settings: &ModelSettings) -> WorkVerdict {
    if let WorkVerdict::Refuse(m) = judge_run("each design of solve", work, 1, settings) {
        return WorkVerdict::Refuse(m);
    }
    let total = work.steps * evaluations as f64;
    let detail = format!(
        "solve would simulate about {total:.3e} time steps ({evaluations} designs x {:.3e} steps; \
         model.time_step = {} s, model.tail = {} s, solver.grid_points and the design space set \
         the number of designs)",
        work.steps, settings.time_step, settings.tail
    );
    if total.is_nan() || total > MAX_SOLVE_STEPS {
        WorkVerdict::Refuse(format!(
            "{detail}, above the limit of {MAX_SOLVE_STEPS:.0e} steps"
        ))
    } else if total > WARN_SOLVE_STEPS {
        WorkVerdict::Warn(format!(
            "{detail} (warning above {WARN_SOLVE_STEPS:.0e} steps)"
        ))
    } else {
        WorkVerdict::Fine
    }
}

/// Whether a profile has a constant-acceleration, cruise or constant-deceleration phase (phases 1, 3
/// and 5 of positive duration), the regions the vibration checks are defined on.
pub fn has_constant_region(profile: &Profile) -> bool {
    comfort::CONSTANT_REGION_PHASES
        .iter()
        .any(|&i| profile.phases()[i].duration > 0.0)
}

/// One constraint per applicable traction condition, named `traction:<condition>`: the worst ratio
/// against `e^(f α)` (at most for loading and braking, at least for stalled).
pub fn traction_constraints(t: &TractionReport) -> Vec<Constraint> {
    t.conditions
        .iter()
        .filter(|c| c.applicable)
        // Every result's name is a `Condition::name`, so none is left out.
        .filter_map(|c| ConstraintId::traction(c.name).map(|id| (c, id)))
        .map(|(c, id)| {
            let sense = match c.sense {
                traction::Rule::AtMost => Sense::Max,
                traction::Rule::AtLeast => Sense::Min,
            };
            let mut k = Constraint::new(id, None, c.ratio, c.e_f_alpha, "-", sense);
            // An infinite ratio (a slack side) fails with a finite scaled violation.
            if !k.margin.is_finite() {
                k.margin = -k.limit.abs();
                k.pass = false;
            }
            k
        })
        .collect()
}

/// The dynamic traction margin of simulated cases: the smallest margin of their worst instants
/// ([`CaseResult::traction_worst`]) against the friction at the instant's rope speed
/// ([`DynamicTraction`]); `None` when no case simulated the counterweight side or the report has no
/// braking condition. A slack side fails with a margin below −1 ([`TractionInstant::margin`]). Ties
/// keep the first case.
pub fn dynamic_traction(t: &TractionReport, cases: &[CaseResult]) -> Option<DynamicTraction> {
    let braking = traction::Condition::BrakingLoadedDown.name();
    let e_f_alpha_rated = t.conditions.iter().find(|c| c.name == braking)?.e_f_alpha;
    let max_ratio = cases
        .iter()
        .filter_map(|c| c.max_traction_ratio)
        .fold(None::<f64>, |m, r| Some(m.map_or(r, |m| m.max(r))))?;
    let (w, case) = cases
        .iter()
        .filter_map(|c| c.traction_worst.as_ref().map(|w| (w, &c.label)))
        .fold(None::<(&TractionInstant, &String)>, |best, x| match best {
            Some(b) if x.0.margin >= b.0.margin => Some(b),
            _ => Some(x),
        })?;
    let slack_s = cases
        .iter()
        .filter_map(|c| c.slack_at_sheave_s)
        .fold(0.0f64, f64::max);
    Some(DynamicTraction {
        ratio: w.ratio,
        e_f_alpha: w.e_f_alpha,
        mu: w.mu,
        margin: w.margin,
        slack: w.slack,
        slack_s,
        case: case.clone(),
        time_s: w.time_s,
        car_position_m: w.car_position_m,
        speed_mps: w.speed_mps,
        phase: w.phase.clone(),
        max_ratio,
        e_f_alpha_rated,
        pass: w.ratio <= w.e_f_alpha,
    })
}

/// Full-stroke buffer stroke per squared rated speed: the gravity stopping distance from 115 % of the
/// rated speed, `(1.15 v)^2 / (2 g) = 0.0674 v^2` (EN 81-20 5.8.2.2) \[s²/m\].
pub const FULL_STROKE_PER_V2: f64 = 0.0674;

/// Full-stroke buffer stroke above which this tool takes reduced-stroke buffers (EN 81-20 5.8.2.2.2,
/// with the speed monitoring of 5.12.1.3) to be likely: a pit that deep is rarely built \[m\]. A
/// judgement of the usual practice, not a rule of the standard; it reaches 1 m at 3.85 m/s.
pub const REDUCED_STROKE_LIKELY_M: f64 = 1.0;

/// EN 81-50 5.11.2.2.2: emergency-braking deceleration with reduced-stroke buffers, at least
/// [m/s²].
pub const REDUCED_STROKE_BRAKING: f64 = 0.8;

/// Warnings on `drive.braking_deceleration`, the deceleration of the emergency-braking traction
/// conditions: below the service deceleration of the profile (an emergency stop is not milder than a
/// normal stop, so the check would be milder than normal service), and below
/// [`REDUCED_STROKE_BRAKING`] where the rated speed makes reduced-stroke buffers likely (a full-stroke
/// buffer would need [`FULL_STROKE_PER_V2`] `v²` of stroke, more than [`REDUCED_STROKE_LIKELY_M`]).
/// Empty without a counterweight (no traction check).
pub fn braking_warnings(problem: &Problem) -> Vec<String> {
    let mut out = Vec::new();
    if problem.counterweight.is_none() {
        return out;
    }
    let a = problem.drive.braking_deceleration;
    let service = problem.drive.acceleration;
    if a < service {
        out.push(format!(
            "drive.braking_deceleration = {a} m/s² is below the service deceleration drive.acceleration = {service} m/s²: \
             the emergency-braking traction check is milder than a normal stop; give the deceleration of the brake \
             (at least the service value)"
        ));
    }
    let v = problem.drive.speed;
    let stroke = FULL_STROKE_PER_V2 * v * v;
    if stroke > REDUCED_STROKE_LIKELY_M && a < REDUCED_STROKE_BRAKING {
        out.push(format!(
            "drive.braking_deceleration = {a} m/s² is below {REDUCED_STROKE_BRAKING} m/s², the EN 81-50 5.11.2.2.2 value for \
             reduced-stroke buffers, which are likely at drive.speed = {v} m/s: a full-stroke buffer would need \
             0.0674 v² = {stroke:.2} m of stroke (EN 81-20 5.8.2.2)"
        ));
    }
    out
}

/// A reported-only check that fails: a figure the report gives a verdict to although the problem does
/// not make it a constraint (so it cannot make the design infeasible). Reports name every one in their
/// recommendation and list them in `results.json` `warnings`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Warning {
    /// Check name (`traction:dynamic`).
    pub check: String,
    /// The check in words.
    pub description: String,
    /// Value at the governing case (unit in `unit`).
    pub value: f64,
    /// Limit (same unit).
    pub limit: f64,
    /// Margin as reported beside the check (negative: failed): `e^(f α) / ratio − 1` [-] for
    /// `traction:dynamic`, `limit − value` (unit in `unit`) for `groove_pressure`.
    pub margin: f64,
    /// Unit of value and limit.
    pub unit: &'static str,
    /// Sense of the check.
    pub sense: Sense,
    /// Governing case label.
    pub case: Option<String>,
    /// The problem key that would make the check a constraint.
    pub constraint_key: String,
}

impl Warning {
    /// The warning in one line: name, value against limit, margin and case.
    pub fn text(&self) -> String {
        let rule = match self.sense {
            Sense::Max => "<=",
            Sense::Min => ">=",
        };
        use crate::quantity as fmt;
        let kind = fmt::Kind::of_unit(self.unit);
        let rule = if rule == "<=" { "≤" } else { "≥" };
        format!(
            "{} ({}): {} against {rule} {}, margin {}{}",
            self.check,
            self.description,
            fmt::of_unit(self.value, self.unit),
            fmt::of_unit(self.limit, self.unit),
            fmt::signed(kind, self.margin),
            self.case
                .as_ref()
                .map(|c| format!(", case {c}"))
                .unwrap_or_default()
        )
    }
}

/// Every failing reported-only check of an evaluation, in a fixed order: the dynamic traction margin
/// when `limits.dynamic_traction` does not make it a constraint, then the groove pressure when
/// `limits.groove_pressure` does not, then the emergency stops' slip and slack when
/// `limits.stop_traction` and `limits.stop_slack` do not.
pub fn warnings(problem: &Problem, ev: &Evaluation) -> Vec<Warning> {
    let mut out = Vec::new();
    if !problem.limits.dynamic_traction {
        if let Some(d) = ev.traction.as_ref().and_then(|t| t.dynamic.as_ref()) {
            if !d.pass {
                out.push(Warning {
                    check: "traction:dynamic".into(),
                    description: format!(
                        "dynamic traction, beyond EN 81: simulated ratio of the sheave tensions against \
                         e^(fα) at the rope speed, worst at t = {:.2} s, car at {:.1} m, {:.2} m/s, {}",
                        d.time_s, d.car_position_m, d.speed_mps, d.phase
                    ),
                    value: d.ratio,
                    limit: d.e_f_alpha,
                    margin: d.margin,
                    unit: "-",
                    sense: Sense::Max,
                    case: Some(d.case.clone()),
                    constraint_key: "limits.dynamic_traction".into(),
                });
            }
        }
    }
    if !problem.limits.groove_pressure {
        if let Some(rope) = problem.rope(&ev.design.rope) {
            let (p, p_lim) = groove_pressure(problem, rope, &ev.design);
            if p > p_lim {
                out.push(Warning {
                    check: ConstraintId::GroovePressure.as_str().into(),
                    description: "specific pressure of the ropes in the grooves, car at the bottom landing with \
                                  rated load, against the classical (12.5 + 4 v)/(1 + v) of EN 81-1:1998 (informative)"
                        .into(),
                    value: p,
                    limit: p_lim,
                    margin: p_lim - p,
                    unit: GROOVE_PRESSURE_UNIT,
                    sense: Sense::Max,
                    case: None,
                    constraint_key: "limits.groove_pressure".into(),
                });
            }
        }
    }
    out.extend(stop_warnings(problem, &ev.stops));
    out
}

/// The failing emergency-stop checks that `[limits]` keeps reported-only: rope slip when
/// `limits.stop_traction = false` (the stop whose ratio came closest to, or went furthest past,
/// `e^(f α)`), a slack span when `limits.stop_slack = false` (the stop with the smallest rope force).
fn stop_warnings(problem: &Problem, stops: &[crate::sim::stop::StopResult]) -> Vec<Warning> {
    let mut out = Vec::new();
    let slipping: Vec<_> = stops.iter().filter(|s| s.slip).collect();
    if !problem.limits.stop_traction {
        if let Some(w) = slipping
            .iter()
            .min_by(|a, b| a.traction_margin.total_cmp(&b.traction_margin))
        {
            out.push(Warning {
                check: "stop_traction".into(),
                description: format!(
                    "emergency stop, beyond EN 81: the ropes slip on the sheave in {} of {} stops (simulated \
                     ratio of the sheave tensions against e^(fα) at the rim speed; the run ends at the slip)",
                    slipping.len(),
                    stops.len()
                ),
                value: w.max_traction_ratio,
                limit: w.e_f_alpha_at_worst,
                margin: w.traction_margin,
                unit: "-",
                sense: Sense::Max,
                case: Some(w.label.clone()),
                constraint_key: "limits.stop_traction".into(),
            });
        }
    }
    let slack: Vec<_> = stops.iter().filter(|s| s.slack).collect();
    if !problem.limits.stop_slack {
        if let Some(w) = slack.iter().min_by(|a, b| {
            let (ma, mb) = (
                a.min_tension_car_n.min(a.min_tension_cwt_n),
                b.min_tension_car_n.min(b.min_tension_cwt_n),
            );
            ma.total_cmp(&mb)
        }) {
            let t = w.min_tension_car_n.min(w.min_tension_cwt_n);
            out.push(Warning {
                check: "stop_slack".into(),
                description: format!(
                    "emergency stop: a rope span goes slack in {} of {} stops (smallest rope force)",
                    slack.len(),
                    stops.len()
                ),
                value: t,
                limit: 0.0,
                margin: t,
                unit: "N",
                sense: Sense::Min,
                case: Some(w.label.clone()),
                constraint_key: "limits.stop_slack".into(),
            });
        }
    }
    out
}

/// Unit of the groove-pressure constraint and warning.
pub const GROOVE_PRESSURE_UNIT: &str = "N/mm²";

/// The specific pressure of the ropes in the grooves of a design and its classical limit, both
/// [N/mm²] ([`crate::sheet`]): `T` is the static force of the car-side ropes with the car at the
/// bottom landing carrying the rated load on the design's installation, `n` times the rope-safety
/// module's [`standards::static_rope_force`]; the limit is at the rope speed of 1:1 roping.
pub fn groove_pressure(problem: &Problem, rope: &Rope, design: &Design) -> (f64, f64) {
    let n = design.rope_count;
    let safety = problem.rope_safety_in(problem.design_installation(design));
    let t = f64::from(n) * standards::static_rope_force(&safety, rope, n, design.frame_mass);
    let p = crate::sheet::groove_pressure(
        &problem.drive.groove,
        t,
        n,
        rope.diameter,
        problem.drive.sheave_diameter,
    );
    (
        p * 1e-6,
        crate::sheet::groove_pressure_limit(problem.drive.speed) * 1e-6,
    )
}

/// The calculation sheet of a design ([`crate::sheet`]): its static figures, and the simulated peaks
/// of `runs` when given (the design's simulated cases with their labels). `None` without a
/// counterweight (or a wrap angle), or for a rope not in the catalogue.
pub fn calculation_sheet(
    problem: &Problem,
    design: &Design,
    runs: &[crate::sheet::Run],
) -> Option<crate::sheet::Sheet> {
    let rope = problem.rope(&design.rope)?;
    let inst = problem.design_installation(design);
    let input = traction_input_in(&inst, problem, rope, design.rope_count, design.frame_mass)?;
    let n = design.rope_count;
    let groove_force = f64::from(n)
        * standards::static_rope_force(&problem.rope_safety_in(inst), rope, n, design.frame_mass);
    Some(crate::sheet::sheet(
        &crate::sheet::SheetInput {
            traction: &input,
            rope_diameter: rope.diameter,
            sheave_diameter: problem.drive.sheave_diameter,
            groove_force,
        },
        runs,
    ))
}

/// What mass on the car frame buys and costs: the design evaluated with `delta_kg` less and more
/// frame mass (everything else equal, the counterweight following the frame where a balance ratio
/// sets it), each figure at the three frame masses `[frame − Δ, frame, frame + Δ]` (the lower end
/// not below zero). Ride figures are the worst over the cases (of every scenario).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MassCost {
    /// The three frame masses \[kg\].
    pub frame_mass_kg: [f64; 3],
    /// Worst peak-to-peak vibration [m/s²].
    pub vibration_pp_mps2: [f64; 3],
    /// Worst A95 of the peak-to-peak vibration [m/s²].
    pub vibration_a95_mps2: [f64; 3],
    /// Moving mass \[kg\] ([`Evaluation::moving_mass_kg`]).
    pub moving_mass_kg: [f64; 3],
    /// Counterweight mass \[kg\], with a counterweight.
    pub counterweight_mass_kg: Option<[f64; 3]>,
    /// Peak rim torque of the simulated trips \[N·m\] ([`crate::sheet::Sheet::peak_torque_nm`]), when
    /// simulated with the counterweight side.
    pub peak_torque_nm: Option<[f64; 3]>,
    /// Whether each design meets every constraint.
    pub feasible: [bool; 3],
    /// The constraints each design fails.
    pub failed: [Vec<String>; 3],
}

impl MassCost {
    /// Change of a figure per `per_kg` kilograms of frame, by the difference of the two ends
    /// (central where both lie `Δ` from the design).
    pub fn per(&self, figure: [f64; 3], per_kg: f64) -> f64 {
        let dx = self.frame_mass_kg[2] - self.frame_mass_kg[0];
        (figure[2] - figure[0]) / dx * per_kg
    }
}

/// [`MassCost`] of a design already evaluated (`ev` with its `responses`): two more evaluations, at
/// `delta_kg` \[kg\] less and more frame mass, at the full model settings.
pub fn mass_cost(
    problem: &Problem,
    ev: &Evaluation,
    responses: &[Response],
    delta_kg: f64,
    comfort_settings: &ComfortSettings,
) -> Result<MassCost, EvalError> {
    let d0 = &ev.design;
    let at = |frame: f64| Design {
        frame_mass: frame,
        ..d0.clone()
    };
    let lo = at((d0.frame_mass - delta_kg).max(0.0));
    let hi = at(d0.frame_mass + delta_kg);
    let (ev_lo, r_lo) = evaluate(problem, &lo, &problem.model, comfort_settings)?;
    let (ev_hi, r_hi) = evaluate(problem, &hi, &problem.model, comfort_settings)?;
    let trio = [(&ev_lo, &r_lo[..]), (ev, responses), (&ev_hi, &r_hi[..])];
    let worst_of = |e: &Evaluation, f: fn(&CaseResult) -> f64| {
        e.cases.iter().map(f).fold(f64::NEG_INFINITY, f64::max)
    };
    let sheets: Vec<Option<crate::sheet::Sheet>> = trio
        .iter()
        .map(|(e, r)| calculation_sheet(problem, &e.design, &sheet_runs(e, r)))
        .collect();
    let all = |f: &dyn Fn(&crate::sheet::Sheet) -> Option<f64>| -> Option<[f64; 3]> {
        let v: Vec<f64> = sheets
            .iter()
            .map(|s| s.as_ref().and_then(f))
            .collect::<Option<_>>()?;
        Some([v[0], v[1], v[2]])
    };
    Ok(MassCost {
        frame_mass_kg: trio.map(|(e, _)| e.design.frame_mass),
        vibration_pp_mps2: trio.map(|(e, _)| worst_of(e, |c| c.comfort.vibration_pp_max_mps2)),
        vibration_a95_mps2: trio.map(|(e, _)| worst_of(e, |c| c.comfort.vibration_pp_a95_mps2)),
        moving_mass_kg: trio.map(|(e, _)| e.moving_mass_kg),
        counterweight_mass_kg: all(&|s| Some(s.counterweight_mass_kg)),
        peak_torque_nm: all(&|s| s.peak_torque_nm),
        feasible: trio.map(|(e, _)| e.feasible),
        failed: trio.map(|(e, _)| {
            e.constraints
                .iter()
                .filter(|k| !k.pass)
                .map(|k| k.name.to_string())
                .collect()
        }),
    })
}

/// The labelled runs of an evaluation for [`calculation_sheet`]: each case with its response.
pub fn sheet_runs<'a>(ev: &'a Evaluation, responses: &'a [Response]) -> Vec<crate::sheet::Run<'a>> {
    ev.cases
        .iter()
        .zip(responses)
        .map(|(c, r)| crate::sheet::Run {
            label: &c.label,
            response: r,
        })
        .collect()
}

/// The optional constraint `traction:dynamic` (`limits.dynamic_traction`): the simulated ratio at most
/// `e^(f α)` at the rope speed of the worst instant, at its governing case.
pub fn dynamic_traction_constraint(d: &DynamicTraction) -> Constraint {
    let mut k = Constraint::new(
        ConstraintId::TractionDynamic,
        Some(d.case.clone()),
        d.ratio,
        d.e_f_alpha,
        "-",
        Sense::Max,
    );
    // A span slack at the sheave at the worst instant: the ratio is undefined (`value` infinite,
    // `null` in JSON); the margin is the traction margin's, in the constraint's unit,
    // `e^(f α) (e^(f α) T_lo / T_hi − 1)`: below −e^(f α) and deeper the deeper the slack, so the
    // scaled violation is `−margin / e^(f α)` = 1 + e^(f α) |T_lo| / T_hi, continuous through it.
    if !k.margin.is_finite() || d.slack {
        k.margin = k.limit.abs() * d.margin;
        k.pass = false;
    }
    k
}

/// Unit of the objective of a problem.
pub fn objective_unit(objective: Objective) -> &'static str {
    match objective {
        Objective::Vibration | Objective::Pareto => "m/s^2",
        Objective::FlightTime => "s",
        Objective::MovingMass => "kg",
    }
}

/// Flight time of a jerk choice without simulating \[s\] (cheap; used for screening).
pub fn flight_time(problem: &Problem, design: &Design) -> Option<f64> {
    profile_for(problem, design.jerks)
        .ok()
        .map(|p| p.flight_time())
}
