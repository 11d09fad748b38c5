//! The emergency stops of a design and their verdicts (docs/model.md §11): one stop per direction of
//! `[cases]` × `emergency_stop.load_fractions` × position, each simulated on the coupled model
//! ([`crate::sim::stop`]) and judged against `[limits]` `stop_deceleration`, `stop_traction` and
//! `stop_slack`.

// Index loops mirror the matrix formulas and walk several parallel series.
#![allow(clippy::needless_range_loop)]

use crate::assess::{
    model_in, profile_for, Constraint, ConstraintId, EvalError, Evaluation, Sense, SimCosts,
};
use crate::comfort::ComfortSettings;
use crate::installation::Installation;
use crate::problem::{Case, Design, ModelSettings, Problem, TravelDirection};
use crate::sim::stop::{
    cruise_positions, jump_height, passing_time, simulate_stop, StopEnd, StopInput, StopRun,
    HOLD_TIME_S, MAX_STOP_DURATION_S,
};
use crate::sim::Response;
use crate::sim::{effective_model_settings, ModeCache, DEFAULT_RHO_INF};
use crate::traction::{friction_factor, Condition};

pub use crate::sim::stop::StopResult;

/// The stop positions of `direction` for `design`: the file's, or the ends of the cruise \[m\].
fn positions(
    problem: &Problem,
    profile: &crate::motion::Profile,
    direction: TravelDirection,
) -> Result<Vec<f64>, String> {
    let es = problem
        .emergency_stop
        .as_ref()
        .ok_or("no [emergency_stop]")?;
    let cruise = cruise_positions(profile, direction);
    match &es.positions {
        Some(p) => {
            if let Some([lo, hi]) = cruise {
                for (i, &z) in p.iter().enumerate() {
                    if z < lo - 1e-9 || z > hi + 1e-9 {
                        return Err(format!(
                            "emergency_stop.positions[{i}]: {z} m: the design's {direction} trip is at rated speed only between {lo:.3} m and {hi:.3} m above the bottom landing"
                        ));
                    }
                }
            }
            Ok(p.clone())
        }
        None => cruise.map(|c| c.to_vec()).ok_or_else(|| {
            format!(
                "emergency_stop.positions: the design's {direction} trip never reaches rated speed; give the positions explicitly [m]"
            )
        }),
    }
}

/// The directions of `[cases]` in their first order.
fn directions(problem: &Problem) -> Vec<TravelDirection> {
    let mut dirs: Vec<TravelDirection> = Vec::new();
    for c in &problem.cases {
        if !dirs.contains(&c.direction) {
            dirs.push(c.direction);
        }
    }
    dirs
}

/// The number of emergency stops of every design [-]: directions of `[cases]` ×
/// `emergency_stop.load_fractions` × positions (the file's, or the two ends of the cruise); zero
/// without `[emergency_stop]`. Stop `k` is the `k`-th of [`stops`]' order (direction, then load
/// fraction, then position).
pub fn stop_count(problem: &Problem) -> usize {
    problem.emergency_stop.as_ref().map_or(0, |es| {
        directions(problem).len()
            * es.load_fractions.len()
            * es.positions.as_ref().map_or(2, Vec::len)
    })
}

/// The installation a stop of `design` runs on: the design's ([`Problem::design_installation`]:
/// with a balance ratio chosen by `solve`, that ratio sets the counterweight, as for the trips),
/// with the sheave inertia `emergency_stop.sheave_inertia` on a stiff speed loop when the problem
/// has no coupled drive ([`Installation::for_stops`]).
pub fn stop_installation(problem: &Problem, design: &Design) -> Installation {
    let inst = problem.design_installation(design);
    match &problem.emergency_stop {
        Some(es) => inst.for_stops(es.sheave_inertia),
        None => inst,
    }
}

/// Simulate every stop of `design` (docs/model.md §11); empty without `[emergency_stop]`.
/// Errors name the key and the reason.
pub fn stops(problem: &Problem, design: &Design) -> Result<Vec<(StopResult, StopRun)>, String> {
    let all: Vec<usize> = (0..stop_count(problem)).collect();
    simulate_stops(problem, design, &all)
}

/// Simulate the stops `which` (indices as in [`stop_count`]) of `design`, in parallel; results in
/// the order of `which`. Errors name the key and the reason.
pub fn simulate_stops(
    problem: &Problem,
    design: &Design,
    which: &[usize],
) -> Result<Vec<(StopResult, StopRun)>, String> {
    use rayon::prelude::*;
    let Some(es) = problem.emergency_stop.as_ref() else {
        return Ok(Vec::new());
    };
    if which.is_empty() {
        return Ok(Vec::new());
    }
    let inst = stop_installation(problem, design);
    let wrap = problem.drive.wrap_angle_deg.ok_or(
        "drive.wrap_angle: missing: the emergency stop's traction check needs the wrap angle [deg]",
    )?;
    let alpha = wrap.to_radians();
    let groove = problem.drive.groove;
    friction_factor(&groove, 0.1, Condition::BrakingLoadedDown)
        .map_err(|e| format!("drive.groove: {e} (emergency stop traction)"))?;
    let limit = move |v: f64| {
        let mu = Condition::BrakingLoadedDown.mu(v);
        friction_factor(&groove, mu, Condition::BrakingLoadedDown)
            .map(|f| (f * alpha).exp())
            .unwrap_or(f64::NAN)
    };
    let profile = profile_for(problem, design.jerks).map_err(|e| format!("motion profile: {e}"))?;
    let mut specs: Vec<(TravelDirection, f64, f64)> = Vec::new();
    for direction in directions(problem) {
        let zs = positions(problem, &profile, direction)?;
        for &load_fraction in &es.load_fractions {
            for &z in &zs {
                specs.push((direction, load_fraction, z));
            }
        }
    }
    which
        .par_iter()
        .map(|&k| {
            let &(direction, load_fraction, z) = specs
                .get(k)
                .ok_or_else(|| format!("emergency stop {k}: no such stop"))?;
            let case = Case {
                direction,
                load_fraction,
            };
            let model = model_in(&inst, problem, design, &case).map_err(|e| e.to_string())?;
            let eff = effective_model_settings(&ModeCache::new(), &model, &profile, &problem.model);
            let t_command = passing_time(&profile, direction, z).ok_or_else(|| {
                format!("emergency_stop.positions: {z} m is not inside the travel")
            })?;
            let run = simulate_stop(&StopInput {
                model: &model,
                profile: &profile,
                direction,
                ropes: design.rope_count as f64,
                brake_torque: es.brake_torque,
                brake_delay: es.brake_delay,
                brake_rise: es.brake_rise,
                t_command,
                modes: eff.modes,
                time_step: eff.time_step,
                rho_inf: DEFAULT_RHO_INF,
                hold_time: HOLD_TIME_S,
                max_duration: MAX_STOP_DURATION_S,
                traction_limit: &limit,
            })
            .map_err(|e| format!("emergency stop {direction} {load_fraction} at {z} m: {e}"))?;
            let label = format!("{direction}-{load_fraction:.2}-z{z:.1}");
            let res = verdict(problem, label, direction, load_fraction, z, &run);
            Ok((res, run))
        })
        .collect()
}

/// The stop constraints of `[limits]` at the worst of `stops` (each at its governing stop, the
/// stop's label as the case): `stop_traction` (largest `ratio / e^(f α)`, at most 1; with
/// `limits.stop_traction`), `stop_slack` (smallest rope force of either side, above 0 N; with
/// `limits.stop_slack`), `stop_deceleration` (largest car retardation against
/// `limits.stop_deceleration`) and `stop_held` (stops in which the brake neither held the rim nor
/// ended on a slip or a slack: the car overtravelled a terminal landing or was not held within the
/// longest duration; at most 0; when none is but a run ended on a slip or a slack before any hold,
/// the hold is not evaluated: `evaluated` false, the case that stop). Empty when `stops` is. Over a subset of the stops each value is a
/// bound of the whole set's in the constraint's own sense.
pub fn stop_constraints(problem: &Problem, stops: &[StopResult]) -> Vec<Constraint> {
    if stops.is_empty() {
        return Vec::new();
    }
    let lim = &problem.limits;
    let worst = |f: &dyn Fn(&StopResult) -> f64| {
        let mut best: Option<(f64, &StopResult)> = None;
        for s in stops {
            let v = f(s);
            if best.is_none_or(|(b, _)| v > b || v.is_nan()) {
                best = Some((v, s));
            }
        }
        best.map(|(v, s)| (v, Some(s.label.clone())))
            .unwrap_or((f64::NAN, None))
    };
    let mut out = Vec::new();
    if lim.stop_traction {
        let (v, case) = worst(&|s| 1.0 - s.traction_margin);
        out.push(Constraint::new(
            ConstraintId::StopTraction,
            case,
            v,
            1.0,
            "-",
            Sense::Max,
        ));
    }
    if lim.stop_slack {
        let (neg, case) = worst(&|s| -s.min_tension_car_n.min(s.min_tension_cwt_n));
        // A span at zero tension has gone slack: strictly above zero, as `no_slack`
        // (`ConstraintId::strict`).
        out.push(Constraint::new(
            ConstraintId::StopSlack,
            case,
            -neg,
            0.0,
            "N",
            Sense::Min,
        ));
    }
    let (v, case) = worst(&|s| s.peak_car_deceleration_mps2);
    out.push(Constraint::new(
        ConstraintId::StopDeceleration,
        case,
        v,
        lim.stop_deceleration,
        "m/s^2",
        Sense::Max,
    ));
    let unheld = |s: &StopResult| matches!(s.end, StopEnd::NotHeld | StopEnd::Overtravel);
    let cut = |s: &StopResult| matches!(s.end, StopEnd::Slip | StopEnd::Slack);
    let n_unheld = stops.iter().filter(|s| unheld(s)).count();
    let first_cut = stops.iter().find(|s| cut(s));
    let mut held = Constraint::new(
        ConstraintId::StopHeld,
        stops
            .iter()
            .find(|s| unheld(s))
            .or(first_cut)
            .map(|s| s.label.clone()),
        n_unheld as f64,
        0.0,
        "-",
        Sense::Max,
    );
    // A run ended by a slip or a slack never reached the hold: with no stop shown unheld, the
    // hold is not evaluated there (not a pass); the slip and the slack are judged by stop_traction
    // and stop_slack.
    if n_unheld == 0 && first_cut.is_some() {
        held.evaluated = false;
        held.pass = true;
    }
    out.push(held);
    out
}

/// `ev` with the stops `stops` (a subset of [`stop_count`]'s, or every one) and their constraints
/// ([`stop_constraints`]) added; its feasibility then includes them.
pub fn with_stops(problem: &Problem, mut ev: Evaluation, stops: Vec<StopResult>) -> Evaluation {
    ev.constraints.extend(stop_constraints(problem, &stops));
    ev.feasible = ev.constraints.iter().all(|c| c.pass);
    ev.stops = stops;
    ev
}

/// [`crate::assess::evaluate`] with every emergency stop of the design simulated and checked
/// ([`with_stops`]): the evaluation `solve` gives a design over every run.
pub fn evaluate(
    problem: &Problem,
    design: &Design,
    settings: &ModelSettings,
    comfort: &ComfortSettings,
) -> Result<(Evaluation, Vec<Response>), EvalError> {
    evaluate_costed(problem, design, settings, comfort, &SimCosts::default())
}

/// [`evaluate`] with the trips' simulations counted in `costs` ([`crate::assess::evaluate_costed`]).
pub fn evaluate_costed(
    problem: &Problem,
    design: &Design,
    settings: &ModelSettings,
    comfort: &ComfortSettings,
    costs: &SimCosts,
) -> Result<(Evaluation, Vec<Response>), EvalError> {
    let (ev, responses) =
        crate::assess::evaluate_costed(problem, design, settings, comfort, costs)?;
    let stops = stops(problem, design).map_err(EvalError::Stop)?;
    let ev = with_stops(problem, ev, stops.into_iter().map(|(r, _)| r).collect());
    Ok((ev, responses))
}

/// The figures and verdict of one run.
fn verdict(
    problem: &Problem,
    label: String,
    direction: TravelDirection,
    load_fraction: f64,
    position_m: f64,
    run: &StopRun,
) -> StopResult {
    let s = &run.series;
    let k0 = run.command_index;
    let last = s.t.len() - 1;
    // Car moving up (z) on an up trip: retardation is −a_car; down trip +a_car.
    let u = match direction {
        TravelDirection::Up => 1.0,
        TravelDirection::Down => -1.0,
    };
    let range = k0..=last;
    let fold_max =
        |f: &dyn Fn(usize) -> f64| range.clone().map(f).fold(f64::NEG_INFINITY, f64::max);
    let fold_min = |f: &dyn Fn(usize) -> f64| range.clone().map(f).fold(f64::INFINITY, f64::min);
    let peak_dec = fold_max(&|k| -u * s.car_accel[k]);
    let min_car = fold_min(&|k| s.tension_car[k].min(s.tension_car_end[k]));
    let min_cwt = fold_min(&|k| s.tension_cwt[k].min(s.tension_cwt_end[k]));
    let max_t = fold_max(&|k| s.tension_car[k].max(s.tension_cwt[k]));
    let max_ratio = fold_max(&|k| s.ratio[k]);
    let worst = range
        .clone()
        .max_by(|&a, &b| {
            (s.ratio[a] / s.ratio_limit[a]).total_cmp(&(s.ratio[b] / s.ratio_limit[b]))
        })
        .unwrap_or(k0);
    let k_hold = run
        .t_hold
        .and_then(|th| s.t.iter().position(|&t| t >= th))
        .unwrap_or(last);
    // Car travel in the trip's sense: the rim's plus the change of the car's stretch.
    let d = -u;
    let car_travel =
        (s.rim_travel[k_hold] - s.rim_travel[k0]) + d * (s.car_disp[k_hold] - s.car_disp[k0]);
    let slip = run.end == StopEnd::Slip;
    let slack = run.end == StopEnd::Slack;
    let held = run.end == StopEnd::Held;
    let lim = &problem.limits;
    let pass = held
        && peak_dec <= lim.stop_deceleration
        && !(lim.stop_traction && slip)
        && !(lim.stop_slack && slack);
    StopResult {
        label,
        direction,
        load_fraction,
        position_m,
        t_command_s: run.t_command,
        t_hold_s: run.t_hold,
        rim_travel_m: run.rim_travel,
        car_travel_m: car_travel.abs(),
        peak_car_deceleration_mps2: peak_dec,
        min_tension_car_n: min_car,
        min_tension_cwt_n: min_cwt,
        max_tension_n: max_t,
        max_traction_ratio: max_ratio,
        e_f_alpha_at_worst: s.ratio_limit[worst],
        traction_margin: 1.0 - s.ratio[worst] / s.ratio_limit[worst],
        slip,
        slack,
        jump_m: run.slack_speed.map(jump_height),
        held,
        pass,
        end: run.end,
    }
}

/// Lowest spacing of the rows of a stop CSV \[s\].
pub const STOP_CSV_SPACING_S: f64 = 0.002;

/// Time before the command from which a stop CSV starts \[s\]: the cruise just before it, as on the
/// report's stop plot, which starts 0.2 s before the command too.
pub const STOP_CSV_LEAD_S: f64 = 0.2;

/// `stop-<label>.csv`: from [`STOP_CSV_LEAD_S`] before the command to the end of the run, rows at
/// least [`STOP_CSV_SPACING_S`] apart; SI units, z up for the car.
pub fn stop_csv(run: &StopRun) -> String {
    use std::fmt::Write;
    let s = &run.series;
    let mut o = String::from(
        "t_s,rim_travel_m,rim_speed_mps,car_speed_mps,car_accel_mps2,tension_car_n,tension_cwt_n,tension_car_end_n,tension_cwt_end_n,traction_ratio,e_f_alpha\n",
    );
    let start = run.t_command - STOP_CSV_LEAD_S;
    let mut next = f64::NEG_INFINITY;
    for k in 0..s.t.len() {
        let t = s.t[k];
        if t < start - 1e-12 || (t < next - 1e-12 && k + 1 != s.t.len()) {
            continue;
        }
        next = t + STOP_CSV_SPACING_S;
        let _ = writeln!(
            o,
            "{:.5},{:.6},{:.6},{:.6},{:.5},{:.2},{:.2},{:.2},{:.2},{:.6},{:.6}",
            t,
            s.rim_travel[k],
            s.rim_speed[k],
            s.car_speed[k],
            s.car_accel[k],
            s.tension_car[k],
            s.tension_cwt[k],
            s.tension_car_end[k],
            s.tension_cwt_end[k],
            if s.ratio[k].is_finite() {
                s.ratio[k]
            } else {
                -1.0
            },
            s.ratio_limit[k]
        );
    }
    o
}

/// The brake's static check of EN 81-20 5.9.2.2.2.1: the torque that holds the car with 125 % of the
/// rated load against the counterweight at the bottom landing (the longest car-side rope) \[N m\],
/// from the rigid static sheave forces of the design's installation
/// ([`Installation::static_sheave_forces_at_bottom`]) times the sheave's pitch radius.
pub fn brake_torque_needed(problem: &Problem, design: &Design) -> Option<f64> {
    let inst = problem.design_installation(design);
    let rope = problem.rope(&design.rope)?;
    let (t_car, t_cwt) =
        inst.static_sheave_forces_at_bottom(rope, design.rope_count, design.frame_mass, 1.25)?;
    Some((t_car - t_cwt).abs() * inst.sheave.sheave_diameter / 2.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A stop of the given end with figures inside every limit of the seed problem.
    fn stop(label: &str, end: StopEnd) -> StopResult {
        StopResult {
            label: label.into(),
            direction: TravelDirection::Down,
            load_fraction: 1.0,
            position_m: 50.0,
            t_command_s: 10.0,
            t_hold_s: (end == StopEnd::Held).then_some(11.0),
            rim_travel_m: 2.0,
            car_travel_m: 2.0,
            peak_car_deceleration_mps2: 2.0,
            min_tension_car_n: 1.0e4,
            min_tension_cwt_n: 1.0e4,
            max_tension_n: 3.0e4,
            max_traction_ratio: 1.3,
            e_f_alpha_at_worst: 1.5,
            traction_margin: 1.0 - 1.3 / 1.5,
            slip: end == StopEnd::Slip,
            slack: end == StopEnd::Slack,
            jump_m: None,
            held: end == StopEnd::Held,
            pass: end == StopEnd::Held,
            end,
        }
    }

    fn held_constraint(stops: &[StopResult]) -> Constraint {
        let p = Problem::from_toml_str(include_str!("../problems/seed-108m.toml")).unwrap();
        stop_constraints(&p, stops)
            .into_iter()
            .find(|c| c.name == ConstraintId::StopHeld)
            .unwrap()
    }

    #[test]
    fn a_stop_ended_by_slip_or_slack_is_not_passed_as_held() {
        // Every stop held: evaluated, 0 unheld, a pass.
        let c = held_constraint(&[stop("a", StopEnd::Held), stop("b", StopEnd::Held)]);
        assert!(
            c.evaluated && c.pass && c.value == 0.0 && c.case.is_none(),
            "{c:?}"
        );
        // A slip (or a slack) ends the run before any hold: the hold is not evaluated there, and
        // the constraint names that stop instead of passing it.
        for end in [StopEnd::Slip, StopEnd::Slack] {
            let c = held_constraint(&[stop("a", StopEnd::Held), stop("b", end)]);
            assert!(!c.evaluated, "{end:?}: {c:?}");
            assert_eq!(c.case.as_deref(), Some("b"), "{end:?}");
        }
        // A stop shown unheld (overtravel, or not held in time) fails whatever else ended early.
        for end in [StopEnd::Overtravel, StopEnd::NotHeld] {
            let c = held_constraint(&[stop("a", StopEnd::Slip), stop("b", end)]);
            assert!(c.evaluated && !c.pass && c.value == 1.0, "{end:?}: {c:?}");
            assert_eq!(c.case.as_deref(), Some("b"), "{end:?}");
        }
    }
}
