//! Raw TOML mirror → validated [`Problem`]. Every failure is collected (not just the first), each with
//! its key path, value, unit and rule.

pub use super::defaults::*;
use super::errors::*;
use super::raw::*;
use super::*;
use crate::rope::standards::MIN_ROPE_COUNT;
use crate::rope::{builtin, Rope};
use crate::traction::{MAX_UNDERCUT_ANGLE_DEG, MIN_BRAKING_DECELERATION, MIN_SEAT_ANGLE_DEG};
use std::collections::{HashMap, HashSet};

mod machine;
use super::tables::uncertainty::validate_uncertainty;
use machine::validate_machine_and_stop;
pub use machine::DEFAULT_SPEED_LOOP_DAMPING;

/// Validate the raw mirror into a [`Problem`], or return every field error found.
pub fn validate(raw: RawProblem) -> Result<Problem, ProblemError> {
    let mut e = Errs(Vec::new());

    // [hoistway]
    let hw = raw.hoistway.clone().unwrap_or_default();
    let travel = e.req("hoistway.travel", &hw.travel, "m");
    let top_span = e.req("hoistway.top_span", &hw.top_span, "m");
    let pit_loop = hw.pit_loop.unwrap_or(0.0);
    travel.map(|x| e.positive("hoistway.travel", x, "m"));
    top_span.map(|x| e.positive("hoistway.top_span", x, "m"));
    e.non_negative("hoistway.pit_loop", pit_loop, "m");

    // [car]
    let car = raw.car.clone().unwrap_or_default();
    let cabin_mass = e.req("car.cabin_mass", &car.cabin_mass, "kg");
    let rated_load = e.req("car.rated_load", &car.rated_load, "kg");
    cabin_mass.map(|x| e.positive("car.cabin_mass", x, "kg"));
    rated_load.map(|x| e.positive("car.rated_load", x, "kg"));
    let travelling_cable = car.travelling_cable.unwrap_or(0.0);
    e.non_negative("car.travelling_cable", travelling_cable, "kg/m");

    // [drive]
    let drive = validate_drive(&mut e, &raw);

    // [compensation], [damping]
    let comp = raw.compensation.clone().unwrap_or_default();
    let mass_ratio = comp.mass_ratio.unwrap_or(0.0);
    let tension = comp.tension.unwrap_or(0.0);
    e.non_negative("compensation.mass_ratio", mass_ratio, "");
    e.non_negative("compensation.tension", tension, "N");
    let counterweight = raw
        .counterweight
        .as_ref()
        .and_then(|c| validate_counterweight(&mut e, c));
    let damp = raw.damping.clone().unwrap_or_default();
    let rope_loss_time = damp.rope_loss_time.unwrap_or(0.0);
    let car_damping = damp.car.unwrap_or(0.0);
    e.non_negative("damping.rope_loss_time", rope_loss_time, "s");
    e.non_negative("damping.car", car_damping, "N s/m");

    // [[rope]]
    let (catalogue, broken_ropes) = validate_ropes(&mut e, &raw.rope);

    // [design]
    let known = KnownRopes {
        catalogue: &catalogue,
        broken: &broken_ropes,
    };
    let design = validate_design(
        &mut e,
        raw.design.as_ref(),
        &known,
        raw.counterweight.as_ref(),
    );

    // [baseline]
    let baseline = raw
        .baseline
        .as_ref()
        .and_then(|b| validate_baseline(&mut e, b, &known));

    // [cases]
    let cases = validate_cases(&mut e, raw.cases.as_ref());

    // [limits]
    let limits = validate_limits(&mut e, &raw);

    // [objective]
    let objective = validate_objective(&mut e, &raw);
    let pareto_against = validate_pareto_against(&mut e, &raw, objective);

    // [machine] and [emergency_stop]
    let (machine, emergency_stop) = validate_machine_and_stop(&mut e, &raw, travel);

    // [uncertainty]
    let eccentric = machine.as_ref().is_some_and(|m| m.eccentricity > 0.0);
    let uncertainty = raw
        .uncertainty
        .as_ref()
        .and_then(|u| validate_uncertainty(&mut e, u, eccentric, plausible::hint));

    // [model]
    let model = validate_model(&mut e, &raw);

    // [comfort]
    let comfort = validate_comfort(&mut e, raw.comfort.as_ref());

    // [solver]
    let solver = validate_solver(&mut e, &raw, objective, design.as_ref());

    // The plausibility ranges of every value the file gives, beside the rules above: a file with
    // four mistakes lists four, whichever rule each breaks. A key another rule refused is not
    // screened again.
    let refused: HashSet<String> = e.0.iter().map(|f| f.key.clone()).collect();
    let skip = |key: &str| {
        let base = key.split('[').next().unwrap_or(key);
        refused.contains(key) || refused.contains(base)
    };
    let (implausible, warnings) = plausible::screen(&raw, &skip);
    e.0.extend(implausible);
    if !e.0.is_empty() {
        return Err(ProblemError::Invalid(condense(e.0)));
    }
    // All `req` keys are present here (otherwise an error was recorded).
    let problem = Problem {
        title: raw.title.clone(),
        project: raw.project.clone(),
        revision: raw.revision.clone(),
        engineer: raw.engineer.clone(),
        hoistway: Hoistway {
            travel: travel.unwrap_or_default(),
            top_span: top_span.unwrap_or_default(),
            pit_loop,
        },
        car: Car {
            cabin_mass: cabin_mass.unwrap_or_default(),
            rated_load: rated_load.unwrap_or_default(),
            travelling_cable,
        },
        drive,
        compensation: Compensation {
            mass_ratio,
            tension,
        },
        counterweight,
        damping: Damping {
            rope_loss_time,
            car: car_damping,
        },
        catalogue,
        design: design.expect("design validated"),
        baseline,
        cases,
        limits,
        objective,
        pareto_against,
        model,
        comfort,
        solver,
        machine,
        emergency_stop,
        uncertainty,
        warnings: condense(warnings),
    };
    Ok(problem)
}

/// `[drive]`: the rated motion, the sheave, its groove, the traction inputs and the pulleys (the
/// required keys default to 0 here: their absence is an error already recorded).
fn validate_drive(e: &mut Errs, raw: &RawProblem) -> Drive {
    let dr = raw.drive.clone().unwrap_or_default();
    let speed = e.req("drive.speed", &dr.speed, "m/s");
    let acceleration = e.req("drive.acceleration", &dr.acceleration, "m/s^2");
    let sheave_diameter = e.req("drive.sheave_diameter", &dr.sheave_diameter, "m");
    speed.map(|x| e.positive("drive.speed", x, "m/s"));
    let acc_ok = acceleration.is_some_and(|x| e.positive("drive.acceleration", x, "m/s^2"));
    if let Some(a) = acceleration.filter(|_| acc_ok) {
        if a >= G {
            e.push(
                "drive.acceleration",
                format!(
                    "{} m/s^2: must be below g = {G} m/s^2 (the car would leave the ropes slack)",
                    fmt_num(a)
                ),
            );
        }
    }
    sheave_diameter.map(|x| e.positive("drive.sheave_diameter", x, "m"));
    let has_counterweight = raw.counterweight.is_some();
    let groove = validate_groove(e, &dr, has_counterweight);
    let traction = validate_traction_drive(e, &dr, has_counterweight);
    let simple_bends = count(e, "drive.simple_bends", dr.simple_bends.unwrap_or(0));
    let reverse_bends = count(e, "drive.reverse_bends", dr.reverse_bends.unwrap_or(0));
    let pulley_diameter = dr.pulley_diameter.or(sheave_diameter);
    if let Some(dp) = dr.pulley_diameter {
        e.positive("drive.pulley_diameter", dp, "m");
    }
    let sheave_diameter = sheave_diameter.unwrap_or_default();
    Drive {
        speed: speed.unwrap_or_default(),
        acceleration: acceleration.unwrap_or_default(),
        sheave_diameter,
        groove: groove.unwrap_or(Groove::U {
            seat_angle_deg: None,
        }),
        wrap_angle_deg: traction.wrap_angle_deg,
        braking_deceleration: traction.braking_deceleration,
        stall_protection: traction.stall_protection,
        simple_bends,
        reverse_bends,
        pulley_diameter: pulley_diameter.unwrap_or(sheave_diameter),
    }
}

/// `[limits]`.
fn validate_limits(e: &mut Errs, raw: &RawProblem) -> Limits {
    let lim = raw.limits.clone().unwrap_or_default();
    let vibration_pp = lim.vibration_pp.unwrap_or(DEFAULT_VIBRATION_PP);
    let vibration_a95 = lim.vibration_a95.unwrap_or(DEFAULT_VIBRATION_A95);
    let acc_limit = lim.acceleration.unwrap_or(DEFAULT_ACCELERATION_LIMIT);
    e.positive("limits.vibration_pp", vibration_pp, "m/s^2");
    e.positive("limits.vibration_a95", vibration_a95, "m/s^2");
    e.positive("limits.acceleration", acc_limit, "m/s^2");
    if let Some(ft) = lim.flight_time {
        e.positive("limits.flight_time", ft, "s");
    }
    let dynamic_traction = lim.dynamic_traction.unwrap_or(false);
    if dynamic_traction && raw.counterweight.is_none() {
        e.push(
            "limits.dynamic_traction",
            "true: the simulated traction ratio needs the counterweight side: add a [counterweight] table or set it to false",
        );
    }
    let groove_pressure = lim.groove_pressure.unwrap_or(false);
    let stop_deceleration = lim.stop_deceleration.unwrap_or(G);
    e.positive("limits.stop_deceleration", stop_deceleration, "m/s^2");
    let stop_traction = lim.stop_traction.unwrap_or(true);
    let stop_slack = lim.stop_slack.unwrap_or(true);
    let levelling = lim.levelling.unwrap_or(DEFAULT_LEVELLING_M);
    e.positive("limits.levelling", levelling, "m");
    let safety_factor = match &lim.safety_factor {
        None => SafetyRule::En81,
        Some(RawSafety::Rule(s)) if s.eq_ignore_ascii_case("en81") => SafetyRule::En81,
        Some(RawSafety::Rule(s)) => {
            e.push(
                "limits.safety_factor",
                format!("\"{s}\": must be \"en81\" or a number (the minimum safety factor)"),
            );
            SafetyRule::En81
        }
        Some(RawSafety::Number(x)) => {
            if e.finite("limits.safety_factor", *x, "") && *x < 1.0 {
                e.push(
                    "limits.safety_factor",
                    format!("{}: a safety factor must be at least 1", fmt_num(*x)),
                );
            }
            SafetyRule::Minimum { value: *x }
        }
    };

    Limits {
        vibration_pp,
        vibration_a95,
        acceleration: acc_limit,
        flight_time: lim.flight_time,
        safety_factor,
        dynamic_traction,
        groove_pressure,
        stop_deceleration,
        stop_traction,
        stop_slack,
        levelling,
    }
}

/// `[objective]`.
fn validate_objective(e: &mut Errs, raw: &RawProblem) -> Objective {
    match raw
        .objective
        .as_ref()
        .and_then(|o| o.minimize.as_deref())
        .unwrap_or("vibration")
    {
        "vibration" => Objective::Vibration,
        "flight_time" => Objective::FlightTime,
        "moving_mass" => Objective::MovingMass,
        "pareto" => Objective::Pareto,
        other => {
            e.push(
                "objective.minimize",
                format!(
                    "\"{other}\": must be one of \"vibration\", \"flight_time\", \"moving_mass\", \"pareto\""
                ),
            );
            Objective::Vibration
        }
    }
}

/// `objective.pareto_against`: the Pareto front's second axis, only with `minimize = "pareto"`.
fn validate_pareto_against(e: &mut Errs, raw: &RawProblem, objective: Objective) -> ParetoAgainst {
    let Some(v) = raw
        .objective
        .as_ref()
        .and_then(|o| o.pareto_against.as_deref())
    else {
        return ParetoAgainst::FlightTime;
    };
    let axis = match v {
        "flight_time" => ParetoAgainst::FlightTime,
        "moving_mass" => ParetoAgainst::MovingMass,
        other => {
            e.push(
                "objective.pareto_against",
                format!("\"{other}\": must be \"flight_time\" or \"moving_mass\""),
            );
            return ParetoAgainst::FlightTime;
        }
    };
    if objective != Objective::Pareto {
        e.push(
            "objective.pareto_against",
            format!("\"{v}\": only with objective.minimize = \"pareto\" (the axis of the front)"),
        );
    }
    axis
}

/// `[model]`.
fn validate_model(e: &mut Errs, raw: &RawProblem) -> ModelSettings {
    let md = raw.model.clone().unwrap_or_default();
    let defaults = ModelSettings::default();
    let modes = md.modes.unwrap_or(defaults.modes as i64);
    if !(1..=MAX_MODES).contains(&modes) {
        e.push(
            "model.modes",
            format!("{modes}: must be between 1 and {MAX_MODES}"),
        );
    }
    let time_step = md.time_step.unwrap_or(defaults.time_step);
    if e.positive("model.time_step", time_step, "s") && time_step > MAX_TIME_STEP_S {
        e.push(
            "model.time_step",
            format!(
                "{} s: must not exceed {MAX_TIME_STEP_S} s (too coarse to resolve the rope's first mode)",
                fmt_num(time_step)
            ),
        );
    }
    let tail = md.tail.unwrap_or(defaults.tail);
    e.non_negative("model.tail", tail, "s");

    ModelSettings {
        modes: modes as usize,
        time_step,
        tail,
    }
}

/// `[solver]`, and the solver and design a Pareto objective needs.
fn validate_solver(
    e: &mut Errs,
    raw: &RawProblem,
    objective: Objective,
    design: Option<&DesignSpace>,
) -> SolverSettings {
    let sv = raw.solver.clone().unwrap_or_default();
    let seed = sv.seed.unwrap_or(DEFAULT_SEED);
    if seed < 0 {
        e.push("solver.seed", format!("{seed}: must not be negative"));
    }
    let method = match sv.method.as_deref().unwrap_or("optimize") {
        "optimize" => SolverMethod::Optimize,
        "grid" => SolverMethod::Grid,
        other => {
            e.push(
                "solver.method",
                format!("\"{other}\": must be \"optimize\" or \"grid\""),
            );
            SolverMethod::Optimize
        }
    };
    let grid_points = sv.grid_points.unwrap_or(DEFAULT_GRID_POINTS);
    if !(MIN_GRID_POINTS..=MAX_GRID_POINTS).contains(&grid_points) {
        e.push(
            "solver.grid_points",
            format!("{grid_points}: must be between {MIN_GRID_POINTS} and {MAX_GRID_POINTS}"),
        );
    }
    if objective == Objective::Pareto {
        // The front's flight-time levels are exact jerk bounds only for a uniform jerk, and the
        // levels are searched, not gridded.
        if method == SolverMethod::Grid {
            e.push(
                "objective.minimize",
                "\"pareto\": needs solver.method = \"optimize\" (the front is searched level by level, not gridded)".to_string(),
            );
        }
        if design.is_some_and(|d| d.jerk_mode == JerkMode::Corners) {
            e.push(
                "objective.minimize",
                "\"pareto\": needs design.jerk_mode = \"uniform\" (the flight time is then a strictly decreasing function of the one jerk)".to_string(),
            );
        }
    }

    SolverSettings {
        seed: seed as u64,
        method,
        grid_points: grid_points as usize,
    }
}

/// `[comfort]`: the analysis rate at least the search's 256 Hz, each low-pass below that rate's
/// Nyquist frequency (the search analyses every trip at 256 Hz), orders 1 to 8, the percentile in
/// (0, 100] %; the plausible ranges are screened with the other keys.
fn validate_comfort(e: &mut Errs, c: Option<&RawComfort>) -> crate::comfort::ComfortSettings {
    use crate::comfort::{ComfortSettings, MAX_BUTTERWORTH_ORDER, MIN_SAMPLE_RATE_HZ};
    let mut s = ComfortSettings::default();
    let Some(c) = c else {
        return s;
    };
    if let Some(r) = c.sample_rate {
        if e.finite("comfort.sample_rate", r, "Hz") && r < MIN_SAMPLE_RATE_HZ {
            let rule =
                format!("must be at least {MIN_SAMPLE_RATE_HZ} Hz (the search's analysis rate)");
            e.number(
                "comfort.sample_rate",
                format!("{} Hz: {rule}", fmt_num(r)),
                r,
                "Hz",
                &rule,
            );
        }
        s.sample_rate_hz = r;
    }
    for (key, v, field) in [
        (
            "comfort.accel_lowpass",
            c.accel_lowpass,
            &mut s.accel_lowpass_hz,
        ),
        (
            "comfort.jerk_lowpass",
            c.jerk_lowpass,
            &mut s.jerk_lowpass_hz,
        ),
    ] {
        let Some(f) = v else { continue };
        if e.positive(key, f, "Hz") && f >= MAX_COMFORT_LOWPASS_HZ {
            let rule = format!(
                "must be below {MAX_COMFORT_LOWPASS_HZ} Hz, the Nyquist frequency of the search's {MIN_SAMPLE_RATE_HZ} Hz analysis{}",
                plausible::hint(key, f)
            );
            e.number(key, format!("{} Hz: {rule}", fmt_num(f)), f, "Hz", &rule);
        }
        *field = f;
    }
    for (key, v, field) in [
        (
            "comfort.accel_lowpass_order",
            c.accel_lowpass_order,
            &mut s.accel_lowpass_order,
        ),
        (
            "comfort.jerk_lowpass_order",
            c.jerk_lowpass_order,
            &mut s.jerk_lowpass_order,
        ),
    ] {
        let Some(n) = v else { continue };
        if !(1..=i64::from(MAX_BUTTERWORTH_ORDER)).contains(&n) {
            let rule = format!("must be between 1 and {MAX_BUTTERWORTH_ORDER}");
            e.number(key, format!("{n}: {rule}"), n as f64, "", &rule);
            continue;
        }
        *field = n as u32;
    }
    if let Some(q) = c.percentile {
        if e.finite("comfort.percentile", q, "%") && !(q > 0.0 && q <= 100.0) {
            let rule = format!(
                "must lie in (0, 100] %{}",
                plausible::hint("comfort.percentile", q)
            );
            e.number(
                "comfort.percentile",
                format!("{} %: {rule}", fmt_num(q)),
                q,
                "%",
                &rule,
            );
        }
        s.percentile = q;
    }
    if let Some(d) = c.pp_dead_band {
        if e.finite("comfort.pp_dead_band", d, "m/s^2") && d < 0.0 {
            let rule = "must be at least 0 m/s² (0 counts every sign change)";
            e.number(
                "comfort.pp_dead_band",
                format!("{} m/s²: {rule}", fmt_num(d)),
                d,
                "m/s^2",
                rule,
            );
        }
        s.pp_dead_band_mps2 = d;
    }
    s
}

fn validate_counterweight(e: &mut Errs, c: &RawCounterweight) -> Option<Counterweight> {
    let top_span = e.req("counterweight.top_span", &c.top_span, "m");
    let span_ok = top_span.is_some_and(|x| e.positive("counterweight.top_span", x, "m"));
    let mass = match (c.balance, c.mass) {
        (Some(q), Some(m)) => {
            e.push(
                "counterweight.mass",
                format!(
                    "{} kg: give either counterweight.balance ({}) or counterweight.mass, not both",
                    fmt_num(m),
                    fmt_num(q)
                ),
            );
            None
        }
        (None, None) => {
            e.push(
                "counterweight.balance",
                "missing: give counterweight.balance (q [-], counterweight = cabin + frame + q * rated_load) or counterweight.mass [kg]",
            );
            None
        }
        (Some(q), None) => {
            if !e.finite("counterweight.balance", q, "") {
                None
            } else if !(0.0..=MAX_BALANCE).contains(&q) {
                e.push(
                    "counterweight.balance",
                    format!(
                        "{}: the balance ratio q must lie in [0, {MAX_BALANCE}] (counterweight = cabin + frame + q * rated_load){}",
                        fmt_num(q),
                        plausible::hint("counterweight.balance", q)
                    ),
                );
                None
            } else {
                Some(CounterweightMass::Balance { q })
            }
        }
        (None, Some(m)) => e
            .positive("counterweight.mass", m, "kg")
            .then_some(CounterweightMass::Fixed { mass_kg: m }),
    };
    let mass = mass?;
    span_ok.then(|| Counterweight {
        mass,
        top_span: top_span.unwrap_or_default(),
    })
}

fn count(e: &mut Errs, key: &str, n: i64) -> u32 {
    if n < 0 {
        e.push(key, format!("{n}: must not be negative"));
        return 0;
    }
    n as u32
}

fn validate_groove(e: &mut Errs, dr: &RawDrive, has_counterweight: bool) -> Option<Groove> {
    let kind = dr.groove.as_deref().unwrap_or("u");
    // The seat angle γ of a U groove: required by the traction check (with a counterweight).
    let seat = |e: &mut Errs, undercut: f64| -> Result<Option<f64>, ()> {
        let Some(g) = dr.seat_angle else {
            if has_counterweight {
                e.push(
                    "drive.seat_angle",
                    format!("missing [deg]: the seat angle gamma of the \"{kind}\" groove is required by the traction check (with [counterweight])"),
                );
                return Err(());
            }
            return Ok(None);
        };
        if !e.finite("drive.seat_angle", g, "deg") {
            return Err(());
        }
        if !(MIN_SEAT_ANGLE_DEG..180.0).contains(&g) {
            e.push(
                "drive.seat_angle",
                format!(
                    "{} deg: the seat angle gamma must be at least {MIN_SEAT_ANGLE_DEG} deg (EN 81-50 5.11.2.3.1.1) and below 180 deg{}",
                    fmt_num(g),
                    plausible::hint("drive.seat_angle", g)
                ),
            );
            return Err(());
        }
        if g + undercut >= 180.0 {
            e.push(
                "drive.seat_angle",
                format!(
                    "{} deg: seat angle plus undercut angle ({} deg) must stay below 180 deg (the groove would have no friction factor)",
                    fmt_num(g),
                    fmt_num(undercut)
                ),
            );
            return Err(());
        }
        Ok(Some(g))
    };
    let not_for_u = |e: &mut Errs| {
        if let Some(h) = dr.hardened {
            e.push(
                "drive.hardened",
                format!("{h}: applies to V grooves only (drive.groove = \"{kind}\")"),
            );
        }
        if let Some(b) = dr.undercut_angle {
            e.push(
                "drive.undercut_angle",
                format!(
                    "{} deg: the undercut of an unhardened V groove; a U groove's undercut is drive.groove_angle with groove = \"u-undercut\"",
                    fmt_num(b)
                ),
            );
        }
    };
    match kind {
        "u" => {
            not_for_u(e);
            seat(e, 0.0).ok().map(|s| Groove::U { seat_angle_deg: s })
        }
        "u-undercut" => {
            not_for_u(e);
            let a = groove_angle(e, dr, kind, UNDERCUT_ANGLE_RANGE_DEG);
            let s = seat(e, a.unwrap_or(0.0)).ok();
            Some(Groove::UUndercut {
                angle_deg: a?,
                seat_angle_deg: s?,
            })
        }
        "v" => v_groove(e, dr, has_counterweight),
        other => {
            e.push(
                "drive.groove",
                format!("\"{other}\": must be \"u\", \"u-undercut\" or \"v\""),
            );
            None
        }
    }
}

/// `drive.groove_angle` of a `kind` groove, inside the EN 81-50 table's `range` [deg].
fn groove_angle(e: &mut Errs, dr: &RawDrive, kind: &str, range: [f64; 2]) -> Option<f64> {
    let a = e.req("drive.groove_angle", &dr.groove_angle, "deg")?;
    if !e.finite("drive.groove_angle", a, "deg") {
        return None;
    }
    if a < range[0] || a > range[1] {
        e.push(
            "drive.groove_angle",
            format!(
                "{} deg: outside the EN 81-50 table for a \"{kind}\" groove ({} to {} deg){}",
                fmt_num(a),
                range[0],
                range[1],
                plausible::hint("drive.groove_angle", a)
            ),
        );
        return None;
    }
    Some(a)
}

/// A V groove: its angle, hardened or undercut (EN 81-50 5.11.2.3.1).
fn v_groove(e: &mut Errs, dr: &RawDrive, has_counterweight: bool) -> Option<Groove> {
    if let Some(g) = dr.seat_angle {
        e.push(
            "drive.seat_angle",
            format!(
                "{} deg: the seat angle belongs to U grooves; a V groove's angle is drive.groove_angle",
                fmt_num(g)
            ),
        );
    }
    let a = groove_angle(e, dr, "v", V_ANGLE_RANGE_DEG);
    let hardened = dr.hardened.unwrap_or(false);
    let undercut = match (hardened, dr.undercut_angle) {
        (true, Some(b)) => {
            e.push(
                "drive.undercut_angle",
                format!(
                    "{} deg: applies to an unhardened V groove only (a hardened V groove uses mu / sin(gamma/2))",
                    fmt_num(b)
                ),
            );
            return None;
        }
        (true, None) => None,
        (false, None) if has_counterweight => {
            e.push(
                "drive.undercut_angle",
                "missing [deg]: an unhardened V groove must be undercut (EN 81-50 5.11.2.3.1.2); give its undercut angle beta, or drive.hardened = true",
            );
            return None;
        }
        (false, None) => None,
        (false, Some(b)) => {
            if !e.finite("drive.undercut_angle", b, "deg") {
                return None;
            }
            if !(b > 0.0 && b <= MAX_UNDERCUT_ANGLE_DEG) {
                e.push(
                    "drive.undercut_angle",
                    format!(
                        "{} deg: the undercut angle beta must lie in (0, {MAX_UNDERCUT_ANGLE_DEG}] deg (EN 81-50 5.11.2.3.1){}",
                        fmt_num(b),
                        plausible::hint("drive.undercut_angle", b)
                    ),
                );
                return None;
            }
            Some(b)
        }
    };
    a.map(|a| Groove::V {
        angle_deg: a,
        hardened,
        undercut_angle_deg: undercut,
    })
}

/// The drive's traction inputs other than the groove.
struct TractionDrive {
    wrap_angle_deg: Option<f64>,
    braking_deceleration: f64,
    stall_protection: StallProtection,
}

/// Largest wrap angle: a double wrap [deg].
pub const MAX_WRAP_ANGLE_DEG: f64 = 360.0;

fn validate_traction_drive(e: &mut Errs, dr: &RawDrive, has_counterweight: bool) -> TractionDrive {
    let wrap_angle_deg = match dr.wrap_angle {
        None => {
            if has_counterweight {
                e.push(
                    "drive.wrap_angle",
                    "missing [deg]: the wrap angle on the traction sheave is required with [counterweight] (no default: it moves the traction verdict both ways); single wrap <= 180, double wrap <= 360",
                );
            }
            None
        }
        Some(a) => {
            if e.finite("drive.wrap_angle", a, "deg") && !(a > 0.0 && a <= MAX_WRAP_ANGLE_DEG) {
                e.push(
                    "drive.wrap_angle",
                    format!(
                        "{} deg: the wrap angle must lie in (0, {MAX_WRAP_ANGLE_DEG}] deg (single wrap <= 180, double wrap <= 360){}",
                        fmt_num(a),
                        plausible::hint("drive.wrap_angle", a)
                    ),
                );
            }
            Some(a)
        }
    };
    let braking_deceleration = dr.braking_deceleration.unwrap_or(MIN_BRAKING_DECELERATION);
    if e.finite("drive.braking_deceleration", braking_deceleration, "m/s^2") {
        if braking_deceleration < MIN_BRAKING_DECELERATION {
            e.push(
                "drive.braking_deceleration",
                format!(
                    "{} m/s^2: must be at least {MIN_BRAKING_DECELERATION} m/s^2 (EN 81-50 5.11.2.2.2; 0.8 with reduced-stroke buffers)",
                    fmt_num(braking_deceleration)
                ),
            );
        } else if braking_deceleration >= G {
            e.push(
                "drive.braking_deceleration",
                format!(
                    "{} m/s^2: must be below g = {G} m/s^2 (the ropes would go slack)",
                    fmt_num(braking_deceleration)
                ),
            );
        }
    }
    let stall_protection = match dr.stall_protection.as_deref().unwrap_or("rope-slip") {
        "rope-slip" => StallProtection::RopeSlip,
        "safety-device" => StallProtection::SafetyDevice,
        other => {
            e.push(
                "drive.stall_protection",
                format!(
                    "\"{other}\": must be \"rope-slip\" or \"safety-device\" (EN 81-20 5.5.3 c))"
                ),
            );
            StallProtection::RopeSlip
        }
    };
    TractionDrive {
        wrap_angle_deg,
        braking_deceleration,
        stall_protection,
    }
}

/// Rope ids that references may use: the catalogue, and the file's entries that failed validation
/// (already reported once; a reference to them is not a second, misleading "unknown id").
struct KnownRopes<'a> {
    catalogue: &'a Catalogue,
    broken: &'a HashSet<String>,
}

fn validate_ropes(e: &mut Errs, entries: &[RawRope]) -> (Catalogue, HashSet<String>) {
    let mut cat = builtin();
    let mut broken = HashSet::new();
    let builtin_ids: HashSet<String> = cat.keys().cloned().collect();
    let mut seen: HashSet<&str> = HashSet::new();
    for r in entries {
        let base = format!("rope.{}", r.id);
        if r.id.trim().is_empty() {
            e.push("rope.id", "\"\": a rope id must not be empty");
            continue;
        }
        if !seen.insert(r.id.as_str()) {
            e.push(
                format!("{base}.id"),
                format!("\"{}\": defined twice in this file", r.id),
            );
            continue;
        }
        let prior = cat.get(&r.id).cloned();
        let is_builtin = builtin_ids.contains(&r.id);
        let field = |e: &mut Errs, name: &str, v: Option<f64>, old: Option<f64>, unit: &str| {
            let key = format!("{base}.{name}");
            match v.or(old) {
                None => {
                    e.push(
                        key,
                        format!("missing [{unit}]: required for a rope that is not in the built-in catalogue"),
                    );
                    None
                }
                Some(x) => e.positive(&key, x, unit).then_some(x),
            }
        };
        let d = field(
            e,
            "diameter",
            r.diameter,
            prior.as_ref().map(|p| p.diameter),
            "m",
        );
        let rho = field(
            e,
            "linear_density",
            r.linear_density,
            prior.as_ref().map(|p| p.linear_density),
            "kg/m",
        );
        let mbl = field(
            e,
            "breaking_load",
            r.breaking_load,
            prior.as_ref().map(|p| p.breaking_load),
            "N",
        );
        let ea = field(
            e,
            "axial_stiffness",
            r.axial_stiffness,
            prior.as_ref().map(|p| p.axial_stiffness),
            "N",
        );
        let Some((d, rho, mbl, ea)) = d
            .zip(rho)
            .zip(mbl)
            .zip(ea)
            .map(|(((d, r), m), a)| (d, r, m, a))
        else {
            broken.insert(r.id.clone());
            continue;
        };
        let source = if is_builtin {
            "built-in figures overridden by the problem file".to_string()
        } else {
            "problem file".to_string()
        };
        cat.insert(
            r.id.clone(),
            Rope {
                id: r.id.clone(),
                diameter: d,
                linear_density: rho,
                breaking_load: mbl,
                axial_stiffness: ea,
                source,
            },
        );
    }
    (cat, broken)
}

fn rope_known(e: &mut Errs, key: &str, id: &str, known: &KnownRopes) -> bool {
    if known.catalogue.contains_key(id) {
        return true;
    }
    if known.broken.contains(id) {
        return false;
    }
    e.push(
        key,
        format!("\"{id}\": unknown rope id (see `hoistopt ropes`, or add a [[rope]] entry)"),
    );
    false
}

/// `design.balance = [lo, hi]`: `0 <= lo <= hi <= MAX_BALANCE`, with a `[counterweight]` that is not a
/// fixed `mass`.
fn validate_balance_bounds(
    e: &mut Errs,
    v: &[f64],
    cw: Option<&RawCounterweight>,
) -> Option<[f64; 2]> {
    let key = "design.balance";
    match cw {
        None => {
            e.push(
                key,
                format!(
                    "{}: the balance ratio needs a counterweight: add a [counterweight] table (top_span, no mass)",
                    fmt_list(v)
                ),
            );
            return None;
        }
        Some(c) if c.mass.is_some() => {
            e.push(
                key,
                format!(
                    "{}: a fixed counterweight.mass leaves no balance ratio to choose: remove counterweight.mass (or design.balance)",
                    fmt_list(v)
                ),
            );
            return None;
        }
        Some(_) => {}
    }
    let ok = v.len() == 2
        && v.iter()
            .all(|x| x.is_finite() && (0.0..=MAX_BALANCE).contains(x))
        && v[0] <= v[1];
    if !ok {
        let slip = v
            .iter()
            .map(|&x| plausible::hint(key, x))
            .find(|h| !h.is_empty())
            .unwrap_or_default();
        e.push(
            key,
            format!(
                "{}: must be a pair [lower, upper] with 0 <= lower <= upper <= {MAX_BALANCE} (counterweight = cabin + frame + q * rated_load){slip}",
                fmt_list(v)
            ),
        );
        return None;
    }
    if v[0] == v[1] {
        e.push(
            key,
            format!(
                "{}: lower and upper bound are the same balance ratio, nothing to choose: give counterweight.balance = {} and remove design.balance",
                fmt_list(v),
                fmt_num(v[0])
            ),
        );
        return None;
    }
    Some([v[0], v[1]])
}

fn validate_design(
    e: &mut Errs,
    d: Option<&RawDesign>,
    cat: &KnownRopes,
    cw: Option<&RawCounterweight>,
) -> Option<DesignSpace> {
    let Some(d) = d else {
        e.push("design", "missing: the [design] table is required");
        return None;
    };
    let frame_mass = e
        .req("design.frame_mass", &d.frame_mass, "kg")
        .and_then(|v| e.bounds("design.frame_mass", &v, "kg"));
    let jerk = e
        .req("design.jerk", &d.jerk, "m/s^3")
        .and_then(|v| e.bounds("design.jerk", &v, "m/s^3"));
    let rope_count = e.req("design.rope_count", &d.rope_count, "").and_then(|v| {
        if v.len() != 2 {
            e.push(
                "design.rope_count",
                format!("{}: must be a pair [lower, upper]", fmt_ints(&v)),
            );
            return None;
        }
        if v[0] < i64::from(MIN_ROPE_COUNT) {
            e.push(
                "design.rope_count",
                format!(
                    "{}: at least {MIN_ROPE_COUNT} ropes are required (EN 81-20 5.5.2.2)",
                    fmt_ints(&v)
                ),
            );
            return None;
        }
        if v[0] > v[1] {
            e.push(
                "design.rope_count",
                format!("{}: lower bound above upper bound", fmt_ints(&v)),
            );
            return None;
        }
        if v[1] > 64 {
            e.push(
                "design.rope_count",
                format!(
                    "{}: more than 64 ropes is outside any traction sheave",
                    fmt_ints(&v)
                ),
            );
            return None;
        }
        Some([v[0] as u32, v[1] as u32])
    });
    let ropes = e.req("design.ropes", &d.ropes, "").and_then(|v| {
        if v.is_empty() {
            e.push("design.ropes", "[]: at least one rope type is required");
            return None;
        }
        let ok = v.iter().enumerate().fold(true, |ok, (i, id)| {
            rope_known(e, &format!("design.ropes[{i}]"), id, cat) && ok
        });
        ok.then_some(v)
    });
    let jerk_mode = match d.jerk_mode.as_deref().unwrap_or("uniform") {
        "uniform" => Some(JerkMode::Uniform),
        "corners" => Some(JerkMode::Corners),
        other => {
            e.push(
                "design.jerk_mode",
                format!("\"{other}\": must be \"uniform\" or \"corners\""),
            );
            None
        }
    };
    let balance = match &d.balance {
        None => Some(None),
        Some(v) => validate_balance_bounds(e, v, cw).map(Some),
    };
    Some(DesignSpace {
        frame_mass: frame_mass?,
        rope_count: rope_count?,
        ropes: ropes?,
        jerk: jerk?,
        jerk_mode: jerk_mode?,
        balance: balance?,
    })
}

/// Validate one jerk or four corner jerks at `key`.
pub(crate) fn validate_jerks(j: &RawJerk) -> Result<Jerks, String> {
    let v: Vec<f64> = match j {
        RawJerk::One(x) => vec![*x; 4],
        RawJerk::Four(v) => v.clone(),
    };
    let shown = match j {
        RawJerk::One(x) => format!("{} m/s^3", fmt_num(*x)),
        RawJerk::Four(v) => format!("{} m/s^3", fmt_list(v)),
    };
    if v.len() != 4 {
        return Err(format!(
            "{shown}: give one jerk or four corner jerks [j1, j2, j3, j4]"
        ));
    }
    if v.iter().any(|x| !x.is_finite() || *x <= 0.0) {
        return Err(format!(
            "{shown}: every jerk must be a positive finite number"
        ));
    }
    Ok(Jerks([v[0], v[1], v[2], v[3]]))
}

fn validate_baseline(e: &mut Errs, b: &RawBaseline, cat: &KnownRopes) -> Option<Design> {
    let frame_mass = e.req("baseline.frame_mass", &b.frame_mass, "kg");
    let rope_count = e.req("baseline.rope_count", &b.rope_count, "");
    let rope = e.req("baseline.rope", &b.rope, "");
    let jerk = e.req("baseline.jerk", &b.jerk, "m/s^3");
    let fm_ok = frame_mass.is_some_and(|x| e.positive("baseline.frame_mass", x, "kg"));
    let n_ok = rope_count.is_some_and(|n| {
        if n < i64::from(MIN_ROPE_COUNT) {
            e.push(
                "baseline.rope_count",
                format!("{n}: at least {MIN_ROPE_COUNT} ropes are required (EN 81-20 5.5.2.2)"),
            );
            false
        } else {
            true
        }
    });
    let rope_ok = rope
        .as_deref()
        .is_some_and(|id| rope_known(e, "baseline.rope", id, cat));
    let jerks = jerk.and_then(|j| match validate_jerks(&j) {
        Ok(j) => Some(j),
        Err(m) => {
            e.push("baseline.jerk", m);
            None
        }
    });
    if fm_ok && n_ok && rope_ok {
        Some(Design {
            frame_mass: frame_mass?,
            rope_count: rope_count? as u32,
            rope: rope?,
            jerks: jerks?,
            balance: None,
        })
    } else {
        None
    }
}

fn validate_cases(e: &mut Errs, c: Option<&RawCases>) -> Vec<Case> {
    let fractions = c
        .and_then(|c| c.load_fractions.clone())
        .unwrap_or_else(|| vec![0.0, 1.0]);
    let directions = c
        .and_then(|c| c.directions.clone())
        .unwrap_or_else(|| vec!["up".into(), "down".into()]);
    if fractions.is_empty() {
        e.push(
            "cases.load_fractions",
            "[]: at least one load fraction is required",
        );
    }
    if directions.is_empty() {
        e.push("cases.directions", "[]: at least one direction is required");
    }
    let mut fr_ok = Vec::new();
    let mut labels: HashMap<String, f64> = HashMap::new();
    for (i, &f) in fractions.iter().enumerate() {
        let key = format!("cases.load_fractions[{i}]");
        if !e.finite(&key, f, "") {
            continue;
        }
        if !(0.0..=MAX_LOAD_FRACTION).contains(&f) {
            e.push(
                key,
                format!(
                    "{}: a load fraction must lie in [0, {MAX_LOAD_FRACTION}]{}",
                    fmt_num(f),
                    plausible::hint("cases.load_fractions", f)
                ),
            );
            continue;
        }
        // Case labels (file names, tables) show two decimals: two fractions with the same label
        // would overwrite each other's outputs.
        let label = format!("{f:.2}");
        if let Some(&other) = labels.get(&label) {
            if other == f {
                e.push(key, format!("{}: listed twice", fmt_num(f)));
                continue;
            }
            e.push(
                key,
                format!(
                    "{}: same case label as {} (labels show two decimals, e.g. up-{}): give load \
                     fractions at least 0.01 apart",
                    fmt_num(f),
                    fmt_num(other),
                    label
                ),
            );
            continue;
        }
        labels.insert(label, f);
        fr_ok.push(f);
    }
    let mut dirs = Vec::new();
    for (i, d) in directions.iter().enumerate() {
        let key = format!("cases.directions[{i}]");
        let dir = match d.as_str() {
            "up" => TravelDirection::Up,
            "down" => TravelDirection::Down,
            other => {
                e.push(key, format!("\"{other}\": must be \"up\" or \"down\""));
                continue;
            }
        };
        if dirs.contains(&dir) {
            e.push(key, format!("\"{d}\": listed twice"));
            continue;
        }
        dirs.push(dir);
    }
    let mut cases = Vec::new();
    for &direction in &dirs {
        for &load_fraction in &fr_ok {
            cases.push(Case {
                direction,
                load_fraction,
            });
        }
    }
    cases
}
