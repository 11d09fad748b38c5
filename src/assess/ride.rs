//! What governs the ride: the governing vibration figure of a design split by the excitation that
//! causes it, and the drive excitation that would bring it to its limit.
//!
//! The governing figure is the one of the two vibration constraints (`vibration_pp`,
//! `vibration_a95`) nearest to its limit (largest value over limit), at its governing case and
//! scenario. That one run is simulated again three times with the drive excitations of the coupled
//! drive (docs/model.md §8) switched on one after the other:
//!
//! 1. `profile`: the motion profile alone (the machine kept, with its inertia and speed loop, but
//!    no sheave runout `e` and no torque ripple),
//! 2. `profile+runout`: plus the runout,
//! 3. `profile+runout+ripple`: plus the ripple, the full model (the figure of the evaluation).
//!
//! The share of a step is its increment of the figure over the full figure. The figures are
//! maxima and percentiles of a signal that is a sum of the three responses, so the increments
//! depend on the order of the steps (the profile first, as the drive excitations come on top of a
//! trip); they add up to the full figure by construction.
//!
//! The car's response is linear in each excitation amplitude (the model is linear in the runout
//! `e` and in the ripple amplitudes, §8.2-8.3), so when a drive excitation gives the largest
//! share, the amplitude that brings the figure to its limit is first estimated by scaling that
//! excitation's increment linearly, then checked by re-simulation and corrected by regula-falsi
//! steps (the Illinois variant) on re-simulations until the figure is within [`TO_LIMIT_REL_TOL`]
//! of the limit. The response is linear, the figure is not: a maximum of p-p values whose pairs
//! change as zero crossings move with the amplitude, it need not be monotone in it (0.173 m/s² at
//! a 0.60 mm runout, 0.149 m/s² at 0.65 mm on one lift), so the search keeps a bracket — an
//! amplitude below the limit and one above, `0` and the problem's own to begin with — and every
//! step stays inside it; an open secant could leave it and end at 0.
//!
//! The profile-alone figure is not the one of a rigid sheave: the speed loop's compliance is part
//! of the system that the profile excites (a problem without `[machine]` has an ideal drive).

use super::{simulate_runs, EvalError, Evaluation};
use crate::comfort::{ComfortReport, ComfortSettings};
use crate::problem::{Design, ModelSettings, Problem};
use serde::Serialize;

/// Relative tolerance on the figure at the amplitude that brings it to its limit [-].
pub const TO_LIMIT_REL_TOL: f64 = 0.005;

/// Most re-simulations of one search for the amplitude at the limit [-].
pub const TO_LIMIT_MAX_SIMULATIONS: usize = 12;

/// The ride figures of one set of excitations.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExcitationStep {
    /// The excitations switched on: `profile`, `profile+runout` or `profile+runout+ripple`.
    pub excitations: &'static str,
    /// Max Wk-weighted peak-to-peak vibration in the constant-acceleration regions [m/s²].
    pub vibration_pp_max_mps2: f64,
    /// A95 of those peak-to-peak values [m/s²].
    pub vibration_pp_a95_mps2: f64,
    /// Number of those peak-to-peak values [-].
    pub vibration_pp_count: usize,
    /// Increment of the governing figure over the previous step (the profile step: its figure)
    /// over the full model's figure [-].
    pub share: f64,
}

/// The drive-excitation amplitude that brings the governing figure to its limit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ToLimit {
    /// `runout` or `ripple`.
    pub excitation: &'static str,
    /// The amplitude found: the runout `e` \[m\], or the factor on every ripple harmonic's
    /// amplitude [-] (1 = the problem's ripple).
    pub amplitude: f64,
    /// Unit of `amplitude` (`m` or `-`).
    pub unit: &'static str,
    /// The problem's value of the same amplitude (runout \[m\] or 1 [-]).
    pub present: f64,
    /// The governing figure re-simulated at `amplitude` [m/s²].
    pub figure_mps2: f64,
    /// Re-simulations of the search [-].
    pub simulations: usize,
    /// `figure_mps2` within [`TO_LIMIT_REL_TOL`] of the limit.
    pub converged: bool,
}

/// The governing vibration figure split by excitation ([`excitation_shares`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RideExcitation {
    /// The governing constraint, `vibration_pp` or `vibration_a95`.
    pub constraint: String,
    /// Its governing case label.
    pub case: String,
    /// Its governing scenario label (with `[uncertainty]` only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scenario: Option<String>,
    /// Its limit [m/s²].
    pub limit_mps2: f64,
    /// The figure of the evaluation [m/s²].
    pub figure_mps2: f64,
    /// The model has a drive excitation (a `[machine]` with a runout or a ripple harmonic); when
    /// false the motion profile alone excites the ride and `steps` holds the one profile step.
    pub drive_excitations: bool,
    /// The sheave runout of the problem `e` \[m\] (0 without a coupled drive).
    pub runout_m: f64,
    /// The figures of each set of excitations, in order.
    pub steps: Vec<ExcitationStep>,
    /// The excitation with the largest share: `profile`, `runout` or `ripple`.
    pub governing_excitation: &'static str,
    /// When a drive excitation governs: its amplitude at the limit, or `None` when no amplitude of
    /// it can reach the limit (the figure without it is already above the limit).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub to_limit: Option<ToLimit>,
    /// The cases (of every scenario) whose A95 rests on too few p-p values
    /// ([`ComfortReport::vibration_pp_few_peaks`]).
    pub few_peaks_cases: Vec<String>,
    /// The figure with the governing drive excitation removed, when one governs [m/s²].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub without_governing_mps2: Option<f64>,
}

/// The figure of a constraint in a case's ride report [m/s²].
fn figure(constraint: &str, c: &ComfortReport) -> f64 {
    if constraint == "vibration_a95" {
        c.vibration_pp_a95_mps2
    } else {
        c.vibration_pp_max_mps2
    }
}

/// The drive excitations of a problem's machine set: runout `e` \[m\] and every ripple harmonic's
/// amplitude times `ripple_scale` [-].
fn with_excitations(problem: &Problem, runout: f64, ripple_scale: f64) -> Problem {
    let mut p = problem.clone();
    if let Some(m) = p.machine.as_mut() {
        m.eccentricity = runout;
        for r in &mut m.ripple {
            r.amplitude *= ripple_scale;
        }
    }
    p
}

/// The governing vibration figure of `ev` (an evaluation of `design` over every run of
/// `problem`) split by excitation (module doc). `settings` and `comfort` must be those of the
/// evaluation, so that the full model's step reproduces its figure.
pub fn excitation_shares(
    problem: &Problem,
    design: &Design,
    ev: &Evaluation,
    settings: &ModelSettings,
    comfort: &ComfortSettings,
) -> Result<Option<RideExcitation>, EvalError> {
    let Some(gov) = ev
        .constraints
        .iter()
        .filter(|c| c.name.is_vibration() && c.evaluated && c.limit > 0.0)
        .max_by(|a, b| (a.value / a.limit).total_cmp(&(b.value / b.limit)))
    else {
        return Ok(None);
    };
    let Some(run) = ev
        .cases
        .iter()
        .position(|c| Some(&c.label) == gov.case.as_ref())
    else {
        return Ok(None);
    };
    let name = gov.name.as_str();
    let step = |excitations, c: &ComfortReport| ExcitationStep {
        excitations,
        vibration_pp_max_mps2: c.vibration_pp_max_mps2,
        vibration_pp_a95_mps2: c.vibration_pp_a95_mps2,
        vibration_pp_count: c.vibration_pp_count,
        share: 0.0,
    };
    let full = &ev.cases[run].comfort;
    let (runout, ripple) = problem.machine.as_ref().map_or((0.0, false), |m| {
        (
            m.eccentricity,
            m.ripple.iter().any(|r| r.amplitude != 0.0) && m.rated_torque > 0.0,
        )
    });
    let mut out = RideExcitation {
        constraint: gov.name.to_string(),
        case: ev.cases[run].label.clone(),
        scenario: ev.cases[run].scenario.clone(),
        limit_mps2: gov.limit,
        figure_mps2: figure(name, full),
        drive_excitations: runout > 0.0 || ripple,
        runout_m: runout,
        steps: Vec::new(),
        governing_excitation: "profile",
        to_limit: None,
        few_peaks_cases: ev
            .cases
            .iter()
            .filter(|c| c.comfort.vibration_pp_few_peaks)
            .map(|c| c.label.clone())
            .collect(),
        without_governing_mps2: None,
    };
    if !out.drive_excitations {
        let mut s = step("profile", full);
        s.share = 1.0;
        out.steps.push(s);
        return Ok(Some(out));
    }
    let sim = |runout: f64, ripple_scale: f64| -> Result<ComfortReport, EvalError> {
        let p = with_excitations(problem, runout, ripple_scale);
        let mut r = simulate_runs(&p, design, settings, comfort, &[run])?;
        Ok(r.remove(0).0.comfort)
    };
    let profile = sim(0.0, 0.0)?;
    let with_runout = sim(runout, 0.0)?;
    let mut steps = vec![
        step("profile", &profile),
        step("profile+runout", &with_runout),
        step("profile+runout+ripple", full),
    ];
    let total = out.figure_mps2;
    let mut prev = 0.0;
    for s in &mut steps {
        let f = if name == "vibration_a95" {
            s.vibration_pp_a95_mps2
        } else {
            s.vibration_pp_max_mps2
        };
        s.share = if total > 0.0 { (f - prev) / total } else { 0.0 };
        prev = f;
    }
    let (i_max, _) = steps
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.share.total_cmp(&b.1.share))
        .expect("three steps");
    out.governing_excitation = ["profile", "runout", "ripple"][i_max];
    out.steps = steps;
    if i_max == 0 {
        return Ok(Some(out));
    }
    // The governing drive excitation as a function of its amplitude x, the other one as given.
    let (excitation, present, unit) = if i_max == 1 {
        ("runout", runout, "m")
    } else {
        ("ripple", 1.0, "-")
    };
    let at = |x: f64| -> Result<f64, EvalError> {
        let c = if i_max == 1 {
            sim(x, 1.0)?
        } else {
            sim(runout, x)?
        };
        Ok(figure(name, &c))
    };
    let f0 = at(0.0)?;
    out.without_governing_mps2 = Some(f0);
    let limit = gov.limit;
    if f0 >= limit {
        return Ok(Some(out));
    }
    let (amplitude, figure_mps2, simulations, converged) =
        amplitude_at_limit(at, (f0, present, total), limit)?;
    out.to_limit = Some(ToLimit {
        excitation,
        amplitude,
        unit,
        present,
        figure_mps2,
        simulations,
        converged,
    });
    Ok(Some(out))
}

/// The amplitude `x` at which `at(x)`, the governing figure re-simulated [m/s²], reaches `limit`:
/// from `f0 = at(0) < limit` and `total = at(present) > limit`, the linear estimate, then Illinois
/// regula-falsi steps inside the bracket [below the limit, above it] until the figure is within
/// [`TO_LIMIT_REL_TOL`] of the limit or [`TO_LIMIT_MAX_SIMULATIONS`] are spent. Returns the last
/// amplitude tried, its figure, the simulations counted (the one at `present` included) and
/// whether it converged.
fn amplitude_at_limit(
    mut at: impl FnMut(f64) -> Result<f64, EvalError>,
    (f0, present, total): (f64, f64, f64),
    limit: f64,
) -> Result<(f64, f64, usize, bool), EvalError> {
    let (mut xa, mut fa) = (0.0, f0);
    let (mut xb, mut fb) = (present, total);
    let (mut x, mut f) = (xb, fb);
    let mut simulations = 1;
    let mut converged = (f - limit).abs() <= TO_LIMIT_REL_TOL * limit;
    // Whether the previous step replaced the end below the limit; when the same end is replaced
    // twice in a row, the other end's residual is halved (the Illinois rule), so that a stale end
    // does not hold the steps to one side.
    let mut last_below: Option<bool> = None;
    while !converged && simulations < TO_LIMIT_MAX_SIMULATIONS && fb != fa {
        x = xa + (limit - fa) * (xb - xa) / (fb - fa);
        f = at(x)?;
        simulations += 1;
        converged = (f - limit).abs() <= TO_LIMIT_REL_TOL * limit;
        let below = f < limit;
        if below {
            (xa, fa) = (x, f);
            if last_below == Some(true) {
                fb = limit + 0.5 * (fb - limit);
            }
        } else {
            (xb, fb) = (x, f);
            if last_below == Some(false) {
                fa = limit + 0.5 * (fa - limit);
            }
        }
        last_below = Some(below);
    }
    Ok((x, f, simulations, converged))
}
