//! The assessment pipeline: evaluation of one design over every load case of the problem. Simulate each
//! case (in parallel, [`crate::sim`]), turn each trip into ride-quality metrics ([`crate::comfort`]),
//! check the rope safety rules ([`crate::rope::standards`]), and list every constraint with its
//! governing (worst) case. `simulate`, `solve` and `sweep` all go through [`evaluate`], so a number in a
//! report always comes from the same chain.
//!
//! Layer: between the physics and the search (`optimize`) and the reports; it builds the
//! physics modules' own parameter types from the validated [`Problem`].

use crate::comfort::{self, ComfortError, ComfortReport, ComfortSettings, RideSignal};
use crate::motion::Profile;
use crate::problem::{Case, Design, ModelSettings, Objective, Problem, TravelDirection};
use crate::rope::standards::{self, SafetyReport, MIN_D_RATIO, MIN_ROPE_COUNT};
use crate::sim::{self, Response, SimError};
use rayon::prelude::*;
use serde::Serialize;

/// The results of one load case.
#[derive(Debug, Clone, Serialize)]
pub struct CaseResult {
    /// Travel direction.
    pub direction: TravelDirection,
    /// Fraction of the rated load [-].
    pub load_fraction: f64,
    /// Case label, e.g. `up-1.00`.
    pub label: String,
    /// Suspended car mass per rope (cabin + frame + load) / n \[kg\].
    pub per_rope_mass_kg: f64,
    /// Trip time of the profile \[s\].
    pub flight_time_s: f64,
    /// Integration step actually used (the simulator's step rule may shorten `model.time_step`) \[s\].
    pub time_step_s: f64,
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
    /// A rope went slack (tension at the sheave or the car below zero) during the case.
    pub slack: bool,
    /// Ride-quality metrics and their checks.
    pub comfort: ComfortReport,
}

/// Sense of a constraint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Sense {
    /// `value <= limit`.
    Max,
    /// `value >= limit` (for `no_slack`: strictly above).
    Min,
}

/// One constraint of the design problem, at its governing case.
#[derive(Debug, Clone, Serialize)]
pub struct Constraint {
    /// Constraint name (`safety_factor`, `rope_count`, `d_ratio`, `no_slack`, `vibration_pp`,
    /// `vibration_a95`, `acceleration`, `flight_time`).
    pub name: String,
    /// Governing case label, or `None` for a case-independent constraint.
    pub case: Option<String>,
    /// Value at the governing case (unit in `unit`).
    pub value: f64,
    /// Limit (same unit).
    pub limit: f64,
    /// Margin: `limit - value` for a maximum, `value - limit` for a minimum; negative = violated.
    pub margin: f64,
    /// Whether the constraint holds.
    pub pass: bool,
    /// Unit of value, limit and margin.
    pub unit: &'static str,
    /// Sense of the constraint.
    pub sense: Sense,
}

impl Constraint {
    fn new(
        name: &str,
        case: Option<String>,
        value: f64,
        limit: f64,
        unit: &'static str,
        sense: Sense,
    ) -> Constraint {
        let margin = match sense {
            Sense::Max => limit - value,
            Sense::Min => value - limit,
        };
        let pass = match (sense, name) {
            (Sense::Min, "no_slack") => margin > 0.0,
            _ => margin >= 0.0,
        };
        Constraint {
            name: name.into(),
            case,
            value,
            limit,
            margin,
            pass,
            unit,
            sense,
        }
    }

    /// Scaled violation for the optimiser: `g <= 0` is feasible, `g = -margin / |limit|` (or the raw
    /// negative margin over a unit scale when the limit is zero, as for `no_slack`).
    pub fn scaled(&self) -> f64 {
        let scale = if self.limit.abs() > 0.0 {
            self.limit.abs()
        } else {
            1.0e3 // no_slack: tension in N, scaled by 1 kN
        };
        -self.margin / scale
    }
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
    /// Per-case results, in the problem's case order.
    pub cases: Vec<CaseResult>,
    /// Rope safety figures.
    pub safety: SafetyReport,
    /// Every constraint at its governing case.
    pub constraints: Vec<Constraint>,
    /// The objective of the problem (unit depends on `objective.minimize`).
    pub objective: f64,
    /// All constraints hold.
    pub feasible: bool,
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
    /// The ride-quality analysis refused the simulated signal or the settings.
    #[error("case {case}: ride-quality analysis: {source}")]
    Comfort {
        /// Case label.
        case: String,
        /// The analysis error.
        source: ComfortError,
    },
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
    let response =
        sim::simulate(problem, design, case, settings).map_err(|source| EvalError::Sim {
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
    let comfort = comfort::evaluate(
        &signal,
        &response.profile,
        &problem.limits.comfort(),
        comfort_settings,
    )
    .map_err(|source| EvalError::Comfort {
        case: case.label(),
        source,
    })?;
    let sm = &response.summary;
    let result = CaseResult {
        direction: case.direction,
        load_fraction: case.load_fraction,
        label: case.label(),
        per_rope_mass_kg: problem.per_rope_mass(
            design.frame_mass,
            design.rope_count,
            case.load_fraction,
        ),
        flight_time_s: sm.flight_time,
        time_step_s: sim::effective_settings(&response.system, &response.profile, settings)
            .time_step,
        peak_accel_vib_mps2: sm.peak_accel_vib,
        peak_disp_dyn_m: sm.peak_disp_dyn,
        max_tension_n: sm.max_tension,
        min_tension_n: sm.min_tension,
        min_car_tension_n: sm.min_car_tension,
        slack: sm.slack,
        comfort,
    };
    Ok((result, response))
}

/// The case with the largest value of `f`, as (value, label).
fn worst<F: Fn(&CaseResult) -> f64>(cases: &[CaseResult], f: F) -> (f64, Option<String>) {
    cases.iter().map(|c| (f(c), Some(c.label.clone()))).fold(
        (f64::NEG_INFINITY, None),
        |best, x| if x.0 > best.0 { x } else { best },
    )
}

/// Evaluate a design over every case of the problem (cases in parallel); also return the responses.
pub fn evaluate(
    problem: &Problem,
    design: &Design,
    settings: &ModelSettings,
    comfort_settings: &ComfortSettings,
) -> Result<(Evaluation, Vec<Response>), EvalError> {
    let rope = problem
        .rope(&design.rope)
        .ok_or_else(|| EvalError::UnknownRope(design.rope.clone()))?;
    let results: Vec<Result<(CaseResult, Response), EvalError>> = problem
        .cases
        .par_iter()
        .map(|c| evaluate_case(problem, design, c, settings, comfort_settings))
        .collect();
    let mut cases = Vec::with_capacity(results.len());
    let mut responses = Vec::with_capacity(results.len());
    for r in results {
        let (c, resp) = r?;
        cases.push(c);
        responses.push(resp);
    }
    let flight_time_s = responses
        .first()
        .map(|r| r.profile.flight_time())
        .unwrap_or(0.0);

    let max_tension = worst(&cases, |c| c.max_tension_n).0;
    let (neg_min, min_case) = worst(&cases, |c| -c.min_tension_n.min(c.min_car_tension_n));
    let min_tension = -neg_min;
    let safety = standards::assess(
        &problem.installation(),
        rope,
        design.rope_count,
        design.frame_mass,
        Some(max_tension),
        Some(min_tension),
    );

    let lim = &problem.limits;
    let mut constraints = vec![
        Constraint::new(
            "safety_factor",
            None,
            safety.factor,
            safety.required,
            "-",
            Sense::Min,
        ),
        Constraint::new(
            "rope_count",
            None,
            design.rope_count as f64,
            f64::from(MIN_ROPE_COUNT),
            "-",
            Sense::Min,
        ),
        Constraint::new(
            "d_ratio",
            None,
            safety.d_ratio,
            MIN_D_RATIO,
            "-",
            Sense::Min,
        ),
        Constraint::new("no_slack", min_case, min_tension, 0.0, "N", Sense::Min),
    ];
    let (v, c) = worst(&cases, |c| c.comfort.vibration_pp_max_mps2);
    constraints.push(Constraint::new(
        "vibration_pp",
        c,
        v,
        lim.vibration_pp,
        "m/s^2",
        Sense::Max,
    ));
    let (v, c) = worst(&cases, |c| c.comfort.vibration_pp_a95_mps2);
    constraints.push(Constraint::new(
        "vibration_a95",
        c,
        v,
        lim.vibration_a95,
        "m/s^2",
        Sense::Max,
    ));
    let (v, c) = worst(&cases, |c| {
        c.comfort.accel_max_mps2.max(c.comfort.decel_max_mps2)
    });
    constraints.push(Constraint::new(
        "acceleration",
        c,
        v,
        lim.acceleration,
        "m/s^2",
        Sense::Max,
    ));
    if let Some(ft) = lim.flight_time {
        constraints.push(Constraint::new(
            "flight_time",
            None,
            flight_time_s,
            ft,
            "s",
            Sense::Max,
        ));
    }
    let feasible = constraints.iter().all(|c| c.pass);
    let moving_mass_kg = moving_mass(problem, design, rope.linear_density);
    let objective = match problem.objective {
        Objective::Vibration => worst(&cases, |c| c.comfort.vibration_pp_max_mps2).0,
        Objective::FlightTime => flight_time_s,
        Objective::MovingMass => moving_mass_kg,
    };
    Ok((
        Evaluation {
            design: design.clone(),
            flight_time_s,
            moving_mass_kg,
            cases,
            safety,
            constraints,
            objective,
            feasible,
        },
        responses,
    ))
}

/// Unit of the objective of a problem.
pub fn objective_unit(objective: Objective) -> &'static str {
    match objective {
        Objective::Vibration => "m/s^2",
        Objective::FlightTime => "s",
        Objective::MovingMass => "kg",
    }
}

/// Flight time of a jerk choice without simulating \[s\] (cheap; used for screening).
pub fn flight_time(problem: &Problem, design: &Design) -> Option<f64> {
    Profile::new(
        problem.hoistway.travel,
        problem.drive.speed,
        problem.drive.acceleration,
        design.jerks,
    )
    .ok()
    .map(|p| p.flight_time())
}
