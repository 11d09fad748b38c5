//! The design space of `solve`: the combinations (rope, count, balance ratio), the continuous
//! variables of each (`x = [frame mass [kg], jerk [m/s³]]`, or the four corner jerks) and their
//! exact bounds from the rope rules.
//!
//! **Screening** drops a combination when `D_t/d < 40` (EN 81-20 5.5.2.3.1), when its deflector
//! pulleys are too small, or when even the lightest frame violates the required safety factor;
//! otherwise the safety factor is the exact upper bound of the frame mass (S falls linearly with the
//! frame mass, [`crate::rope::standards::max_frame_mass`]) and the traction rules (EN 81-50 5.11)
//! give its exact lower bound ([`frame_window`]). A flight-time limit is the exact lower bound of a
//! uniform jerk (the trip time falls monotonically with the jerk, [`min_jerk_for_flight_time`]).

use super::axes::{Layout, FRAME};
use super::explain::ScreenReason;
use super::{Bounds, Combination, Outcome, SearchResult, StageStatus};
use crate::assess::Evaluation;
use crate::comfort::ComfortSettings;
use crate::motion::Jerks;
use crate::problem::{Design, Objective, Problem};
use crate::rope::standards::{self, MIN_D_RATIO};

/// Values of the balance ratio `q` searched over `design.balance = [lo, hi]`, evenly spaced, ends included
/// [-]: each value is its own combination with its exact frame window (the traction minimum depends on
/// `q`), so the traction bound stays exact; 0.025 steps over the usual 0.40 to 0.50.
pub const BALANCE_GRID_POINTS: usize = 5;

/// The balance ratios `solve` searches: `[None]` (the file's counterweight) without `design.balance`,
/// else [`BALANCE_GRID_POINTS`] values over its bounds (one when they are equal).
pub fn balance_values(problem: &Problem) -> Vec<Option<f64>> {
    match problem.design.balance {
        None => vec![None],
        Some([lo, hi]) if lo == hi => vec![Some(lo)],
        Some([lo, hi]) => {
            let k = BALANCE_GRID_POINTS - 1;
            (0..=k)
                .map(|i| {
                    Some(if i == k {
                        hi
                    } else {
                        lo + (hi - lo) * i as f64 / k as f64
                    })
                })
                .collect()
        }
    }
}

/// Relative width of the bisection bracket for the flight-time jerk bound [-].
const JERK_BOUND_REL_TOL: f64 = 1e-12;

/// The design of a combination at the variables `x` laid out as `layout` (`[frame, jerk]` or
/// `[frame, j1, j2, j3, j4]`), with the combination's balance ratio.
pub fn design_at(
    layout: Layout,
    rope: &str,
    rope_count: u32,
    balance: Option<f64>,
    x: &[f64],
) -> Design {
    layout.decode(rope, rope_count, balance, x)
}

/// The smallest uniform jerk in `[lo, hi]` whose trip meets `limit` \[s\], if any (bisection on the
/// monotone flight time).
pub(crate) fn min_jerk_for_flight_time(
    problem: &Problem,
    lo: f64,
    hi: f64,
    limit: f64,
) -> Option<f64> {
    let t = |j: f64| {
        crate::assess::profile_for(problem, Jerks::uniform(j))
            .map(|p| p.flight_time())
            .unwrap_or(f64::INFINITY)
    };
    if t(hi) > limit {
        return None;
    }
    if t(lo) <= limit {
        return Some(lo);
    }
    let (mut a, mut b) = (lo, hi);
    while (b - a) > JERK_BOUND_REL_TOL * b {
        let m = 0.5 * (a + b);
        if t(m) <= limit {
            b = m;
        } else {
            a = m;
        }
    }
    Some(b)
}

pub use super::axes::{FrameWindow, TRACTION_BOUND_SLACK_KG};

/// The traction and rope-safety window of a (rope, count, balance ratio): the rope safety factor reads
/// the car side only, the traction minimum depends on the counterweight too.
pub fn frame_window(
    problem: &Problem,
    rope: &crate::rope::Rope,
    n: u32,
    balance: Option<f64>,
) -> FrameWindow {
    let safety_max_kg = standards::max_frame_mass(&problem.rope_safety(), rope, n);
    // Validation guarantees the groove angles the traction check needs when a counterweight is given.
    let tw = crate::assess::traction_window(problem, rope, n, balance).and_then(Result::ok);
    let (min, min_c, max, max_c) = match tw {
        None => (None, None, None, None),
        Some(w) => (
            Some(w.lo.max(0.0)),
            w.lo_condition.map(str::to_string),
            w.hi.is_finite().then_some(w.hi),
            w.hi_condition.map(str::to_string),
        ),
    };
    FrameWindow {
        traction_min_kg: min,
        traction_min_condition: min_c,
        traction_max_kg: max,
        traction_max_condition: max_c,
        safety_max_kg,
    }
}

/// The smallest uniform jerk of the search: `design.jerk`'s lower bound, raised to the smallest jerk
/// meeting `limits.flight_time` when one does (otherwise the limit stays a penalty and the
/// least-violating design is reported).
pub(crate) fn lowest_jerk(problem: &Problem) -> f64 {
    let d = &problem.design;
    problem
        .limits
        .flight_time
        .and_then(|limit| min_jerk_for_flight_time(problem, d.jerk[0], d.jerk[1], limit))
        .unwrap_or(d.jerk[0])
}

/// The point at which a combination closed by the rope rules is evaluated when every combination is:
/// the lightest frame of the design space (the highest safety factor, the rule that closes most
/// combinations) and the lowest admissible uniform jerk. Returns one unsearched result per
/// combination (outcome filled in by the final run) and the point as degenerate bounds.
pub(crate) fn screened_points(
    problem: &Problem,
    combos: &[Combination],
) -> (Vec<Option<SearchResult>>, Vec<Option<Bounds>>) {
    let x = vec![problem.design.frame_mass[0], lowest_jerk(problem)];
    combos
        .iter()
        .map(|_| {
            let r = SearchResult {
                x: x.clone(),
                outcome: Outcome {
                    objective: f64::NAN,
                    constraints: Vec::new(),
                },
                feasible: false,
                violation: f64::INFINITY,
                violated: Vec::new(),
                evaluations: 0,
                global_status: StageStatus::Skipped,
                local_status: StageStatus::Skipped,
                history: Vec::new(),
            };
            let b = Bounds {
                lo: x.clone(),
                hi: x.clone(),
            };
            (Some(r), Some(b))
        })
        .unzip()
}

/// Screen the design space: one combination per (rope, count), with exact uniform-jerk bounds
/// `[frame, jerk]` or a reason. The frame bounds are the design bounds cut to the traction window
/// (minimum from EN 81-50 5.11) and the rope-safety maximum.
pub fn screen(problem: &Problem) -> (Vec<Combination>, Vec<FrameWindow>) {
    let d = &problem.design;
    let jerk_lo = lowest_jerk(problem);
    let inst = problem.rope_safety();
    let mut combos = Vec::new();
    let mut windows = Vec::new();
    let balances = balance_values(problem);
    for rope_id in &d.ropes {
        let rope = problem.rope(rope_id).expect("validated rope id");
        for (n, balance) in
            (d.rope_count[0]..=d.rope_count[1]).flat_map(|n| balances.iter().map(move |&q| (n, q)))
        {
            let w = frame_window(problem, rope, n, balance);
            let max_frame = w.safety_max_kg;
            let req = standards::requirement(&inst, rope, n);
            let t_min = w.traction_min_kg.map(|m| m + TRACTION_BOUND_SLACK_KG);
            let fm_lo = t_min.map_or(d.frame_mass[0], |m| m.max(d.frame_mass[0]));
            let fm_hi = w
                .traction_max_kg
                .map_or(max_frame, |m| m.min(max_frame))
                .min(d.frame_mass[1]);
            let tmin_name = w.traction_min_condition.as_deref().unwrap_or("traction");
            let p_ratio = standards::pulley_d_ratio(&inst.installation.sheave, rope);
            let reason = if req.d_ratio < MIN_D_RATIO {
                Some(ScreenReason::SheaveRatio {
                    d_ratio: req.d_ratio,
                    min: MIN_D_RATIO,
                })
            } else if let Some(r) = p_ratio.filter(|&r| r < MIN_D_RATIO) {
                Some(ScreenReason::PulleyRatio {
                    d_ratio: r,
                    min: MIN_D_RATIO,
                })
            } else if max_frame < d.frame_mass[0] {
                Some(ScreenReason::SafetyFactor {
                    safety: standards::safety_factor(&inst, rope, n, d.frame_mass[0]),
                    required: req.required,
                    lightest_kg: d.frame_mass[0],
                    max_frame_kg: max_frame,
                })
            } else if let (Some(tm), true) = (w.traction_min_kg, fm_lo > fm_hi) {
                let tmax_name = w.traction_max_condition.as_deref().unwrap_or("traction");
                if w.traction_max_kg.is_some_and(|m| m < tm) {
                    Some(ScreenReason::TractionWindowEmpty {
                        min_condition: tmin_name.into(),
                        min_kg: tm,
                        max_condition: tmax_name.into(),
                        max_kg: w.traction_max_kg.unwrap_or(f64::NAN),
                    })
                } else if tm > max_frame {
                    Some(ScreenReason::TractionAboveSafety {
                        condition: tmin_name.into(),
                        min_kg: tm,
                        max_frame_kg: max_frame,
                    })
                } else if tm > d.frame_mass[1] {
                    Some(ScreenReason::TractionAboveBound {
                        condition: tmin_name.into(),
                        min_kg: tm,
                        bound_kg: d.frame_mass[1],
                    })
                } else {
                    Some(ScreenReason::TractionBelowBound {
                        condition: tmax_name.into(),
                        max_kg: w.traction_max_kg.unwrap_or(f64::NAN),
                        bound_kg: d.frame_mass[0],
                    })
                }
            } else {
                None
            };
            let bounds = reason.is_none().then(|| Bounds {
                lo: vec![fm_lo, jerk_lo],
                hi: vec![fm_hi, d.jerk[1]],
            });
            combos.push(Combination {
                rope: rope_id.clone(),
                rope_count: n,
                balance,
                bounds,
                screened_reason: reason,
            });
            windows.push(w);
        }
    }
    (combos, windows)
}
/// Weight of the frame-mass tie-break added to a flight-time objective (relative to 1 s) [-]: the trip
/// time does not depend on the frame mass, and among equal trips the lighter frame is preferred.
const FLIGHT_TIME_TIE_BREAK_S: f64 = 1e-6;

/// The optimiser's view of an evaluation: objective and scaled constraints `g <= 0`.
pub fn outcome_of(problem: &Problem, ev: &Evaluation, bounds: &Bounds) -> Outcome {
    let mut objective = ev.objective;
    if problem.objective == Objective::FlightTime {
        let span = (bounds.hi[FRAME] - bounds.lo[FRAME]).max(f64::MIN_POSITIVE);
        objective += FLIGHT_TIME_TIE_BREAK_S * (ev.design.frame_mass - bounds.lo[FRAME]) / span;
    }
    Outcome {
        objective,
        constraints: ev
            .constraints
            .iter()
            .map(|c| (c.name.to_string(), c.scaled()))
            .collect(),
    }
}

/// Margin the search keeps from the ride-quality limits, relative to each limit [-]. The search
/// analyses comfort at 256 Hz ([`search_comfort`]), the final runs at the report's rate; on the seed
/// baseline's four cases the two differ by 2–6e-4 relative (README, ride-quality metrics), so about
/// 3 × that keeps a design the search settles on a comfort limit feasible in its final run.
pub const SEARCH_COMFORT_MARGIN_REL: f64 = 2e-3;

/// [`outcome_of`] as the search sees it: the ride-quality constraints (the checks of the cases'
/// comfort reports) tightened by [`SEARCH_COMFORT_MARGIN_REL`].
pub fn search_outcome_of(problem: &Problem, ev: &Evaluation, bounds: &Bounds) -> Outcome {
    let mut o = outcome_of(problem, ev, bounds);
    let comfort: std::collections::BTreeSet<&str> = ev
        .cases
        .iter()
        .flat_map(|c| c.comfort.checks.iter().map(|k| k.name.as_str()))
        .collect();
    for (name, g) in &mut o.constraints {
        if comfort.contains(name.as_str()) {
            *g += SEARCH_COMFORT_MARGIN_REL;
        }
    }
    o
}

/// The ride-quality settings used during the search: the report's settings at the lowest admissible
/// analysis rate, so a simulated signal (500 Hz at the default step) is analysed as it is, unresampled.
pub fn search_comfort(report: &ComfortSettings) -> ComfortSettings {
    ComfortSettings {
        sample_rate_hz: crate::comfort::MIN_SAMPLE_RATE_HZ,
        ..report.clone()
    }
}

/// Distance to a bound, as a fraction of the axis' range, below which a variable counts as sitting on
/// it [-]: 1 %, the same share as [`BINDING_MARGIN_REL`] for a limit. The local stage stops within a
/// few 1e-4 of each axis' range, but a flat objective leaves the optimum a few 1e-3 off a bound it
/// presses on (a jerk of 0.801 m/s³ on a 0.8 m/s³ bound): it is on the bound, the binding list names
/// it and the sensitivities price it.
pub const ACTIVE_BOUND_REL_TOL: f64 = 1e-2;

/// A constraint binds when its margin is below this fraction of its limit (or it is violated) [-].
pub const BINDING_MARGIN_REL: f64 = 0.01;
