//! The "Stops" section of the design report: the emergency stops of the recommended design with
//! their verdicts, the plot of the governing stop, the car at the landing and the brake's static
//! check (docs/model.md §11; EN 81-20 5.9.2.2.2.1, 5.12.1.1.4).

use super::plot::{decimate, stacked_charts, Chart, Line};
use crate::optimize::solve::Solution;
use crate::problem::Problem;
use crate::sim::stop::{StopEnd, StopRun};
use crate::stop::{brake_torque_needed, StopResult};
use std::fmt::Write;

/// File name of the governing stop's plot.
pub const STOP_PLOT: &str = "stop.svg";

/// Points per line of the stop plot [-] (a stop is a few seconds at the integration step).
const STOP_PLOT_POINTS: usize = 1500;

/// Time before the command from which the stop plot starts \[s\] (the cruise before it is flat).
pub const STOP_PLOT_LEAD_S: f64 = 0.2;

/// The governing stop: the first that fails, by the smallest traction margin; else the one with
/// the smallest traction margin (the stop nearest to slipping).
pub fn governing(stops: &[(StopResult, StopRun)]) -> Option<usize> {
    let by_margin = |pick: &dyn Fn(&StopResult) -> bool| {
        stops
            .iter()
            .enumerate()
            .filter(|(_, (r, _))| pick(r))
            .min_by(|a, b| a.1 .0.traction_margin.total_cmp(&b.1 .0.traction_margin))
            .map(|(i, _)| i)
    };
    by_margin(&|r| !r.pass).or_else(|| by_margin(&|_| true))
}

/// How a stop ended, in words.
fn end_text(r: &StopResult, run: &StopRun) -> String {
    let at = |t: Option<f64>| {
        t.map(|t| format!(" {:.3} s after the command", t - r.t_command_s))
            .unwrap_or_default()
    };
    match r.end {
        StopEnd::Held => "held".into(),
        StopEnd::Slip => format!("rope slips{}", at(run.t_end_event)),
        StopEnd::Slack => format!(
            "slack rope{}{}",
            at(run.t_end_event),
            r.jump_m
                .map(|j| format!(", jump ≈ {:.0} mm (estimate)", j * 1e3))
                .unwrap_or_default()
        ),
        StopEnd::NotHeld => "not held".into(),
        StopEnd::Overtravel => "overtravels a terminal landing".into(),
    }
}

/// Why a stop fails, in words (empty when it passes).
fn failures(problem: &Problem, r: &StopResult) -> Vec<String> {
    let lim = &problem.limits;
    let mut f = Vec::new();
    if r.slip {
        f.push(if lim.stop_traction {
            "stop_traction".to_string()
        } else {
            "rope slip, reported only".to_string()
        });
    }
    if r.slack {
        f.push(if lim.stop_slack {
            "stop_slack".to_string()
        } else {
            "slack rope, reported only".to_string()
        });
    }
    if r.peak_car_deceleration_mps2 > lim.stop_deceleration {
        f.push(format!(
            "stop_deceleration > {:.2} m/s²",
            lim.stop_deceleration
        ));
    }
    if matches!(r.end, StopEnd::NotHeld | StopEnd::Overtravel) {
        f.push("stop_held".to_string());
    }
    if f.is_empty() && !r.pass {
        f.push("not held".to_string());
    }
    f
}

/// The "Stops" section of `report.md` (empty without `[emergency_stop]` and landing figures).
pub fn md(problem: &Problem, sol: &Solution) -> String {
    let mut o = String::new();
    let stops = &sol.recommended_stops;
    let es = problem.emergency_stop.as_ref();
    if es.is_none() && sol.recommended_landing.is_none() {
        return o;
    }
    let _ = writeln!(o, "## Stops\n");
    if let Some(es) = es {
        let _ = writeln!(
            o,
            "Emergency stops of the recommended design (docs/model.md §11): the drive is switched off at rated speed \
             as the car passes the position, the brake's {:.2} kN m reach the sheave {:.2} s later. The traction ratio \
             is the larger sheave tension over the smaller, against e^(fα) at the rim's speed (EN 81-50 5.11.2.2.2's \
             friction); a stop ends at the first slip or slack rope. Limits: no slip ({}), no slack rope ({}), car \
             retardation at most {:.2} m/s², the car held by the brake.\n",
            es.brake_torque * 1e-3,
            es.brake_delay,
            if problem.limits.stop_traction { "constraint" } else { "reported only" },
            if problem.limits.stop_slack { "constraint" } else { "reported only" },
            problem.limits.stop_deceleration,
        );
        let _ = writeln!(
            o,
            "| stop | command at | stop after | rim travel | car travel | peak retardation | min tension car / cwt | ratio / e^(fα) | end | verdict |\n|---|---|---|---|---|---|---|---|---|---|"
        );
        for (r, run) in stops {
            let after = r
                .t_hold_s
                .map_or("–".to_string(), |t| format!("{:.2} s", t - r.t_command_s));
            let f = failures(problem, r);
            let _ = writeln!(
                o,
                "| {} | {:.2} s | {} | {:.2} m | {:.2} m | {:.2} m/s² | {:.1} / {:.1} kN | {:.3} | {} | {} |",
                r.label,
                r.t_command_s,
                after,
                r.rim_travel_m,
                r.car_travel_m,
                r.peak_car_deceleration_mps2,
                r.min_tension_car_n * 1e-3,
                r.min_tension_cwt_n * 1e-3,
                1.0 - r.traction_margin,
                end_text(r, run),
                if r.pass && f.is_empty() {
                    "pass".to_string()
                } else {
                    format!("**FAIL** ({})", f.join(", "))
                }
            );
        }
        let _ = writeln!(
            o,
            "\nRatio / e^(fα) is the traction ratio as a fraction of its limit at the instant it came closest \
             (above 1: the rope slips); tensions are the whole rope set's at the sheave or the end mass.\n"
        );
        if let Some(g) = governing(stops) {
            let (r, _) = &stops[g];
            let _ = writeln!(
                o,
                "Governing stop {} (traction ratio {:.3} against e^(fα) = {:.3}, margin {:.1} %):\n\n![Governing emergency stop]({STOP_PLOT})\n",
                r.label,
                r.max_traction_ratio,
                r.e_f_alpha_at_worst,
                100.0 * r.traction_margin
            );
        }
        // The brake's static check.
        if let Some(t125) = brake_torque_needed(problem, &sol.recommended_evaluation().design) {
            let ok = es.brake_torque > t125;
            let _ = writeln!(
                o,
                "Brake (EN 81-20 5.9.2.2.2.1: it must stop and hold the car going down with 125 % of the rated load): \
                 holding the car with 125 % load against the counterweight at the bottom landing takes {:.2} kN m at \
                 the sheave; the brake gives {:.2} kN m, {:.2} × that: **{}**.{}\n",
                t125 * 1e-3,
                es.brake_torque * 1e-3,
                es.brake_torque / t125.max(f64::MIN_POSITIVE),
                if ok { "pass" } else { "FAIL" },
                stops
                    .iter()
                    .find(|(r, _)| {
                        r.direction == crate::problem::TravelDirection::Down
                            && (r.load_fraction - 1.25).abs() < 1e-9
                    })
                    .map(|(r, run)| format!(
                        " The stop {} going down with 125 % load: {}.",
                        r.label,
                        end_text(r, run)
                    ))
                    .unwrap_or_default()
            );
        }
    }
    if let Some(l) = &sol.recommended_landing {
        let _ = writeln!(
            o,
            "Car at the landing (docs/model.md §11.4; the brake holds the sheave):\n\n| item | value |\n|---|---|"
        );
        let _ = writeln!(
            o,
            "| static sink, rated load entering at the bottom landing | {:.1} mm |",
            l.sink_bottom_m * 1e3
        );
        let _ = writeln!(
            o,
            "| static rise, rated load leaving at the top landing | {:.1} mm |",
            l.rise_top_m * 1e3
        );
        let _ = writeln!(
            o,
            "| re-levelling needed (limit ±{:.0} mm, EN 81-20 5.12.1.1.4) | {} |",
            problem.limits.levelling * 1e3,
            if l.relevelling_needed { "yes" } else { "no" }
        );
        let _ = writeln!(
            o,
            "| bounce: peak displacement after the rated load steps in | {:.1} mm |",
            l.bounce_peak_m * 1e3
        );
        let _ = writeln!(
            o,
            "| bounce: first natural frequency at the bottom landing | {:.2} Hz |",
            l.bounce_frequency_hz
        );
        let _ = writeln!(
            o,
            "| bounce: settled within 2 mm after | {} |\n",
            l.settle_time_s
                .map_or("not within the simulated span".to_string(), |t| format!(
                    "{t:.2} s"
                ))
        );
    }
    o
}

/// `stop-<label>.csv` of every stop of the recommended design ([`crate::stop::stop_csv`], the files
/// `simulate` writes), in the stops' order; empty without stops.
pub fn csv_files(sol: &Solution) -> Vec<(String, String)> {
    sol.recommended_stops
        .iter()
        .map(|(r, run)| (format!("stop-{}.csv", r.label), crate::stop::stop_csv(run)))
        .collect()
}

/// The plot of the governing stop: rim and car speed, both sheave tensions, the traction ratio
/// against e^(fα), from [`STOP_PLOT_LEAD_S`] before the command; `None` without stops.
pub fn svg(sol: &Solution) -> Option<String> {
    let (r, run) = &sol.recommended_stops[governing(&sol.recommended_stops)?];
    let s = &run.series;
    let k0 =
        s.t.iter()
            .position(|&t| t >= run.t_command - STOP_PLOT_LEAD_S - 1e-9)
            .unwrap_or(0);
    let t: Vec<f64> = s.t[k0..].iter().map(|t| t - run.t_command).collect();
    let abs = |v: &[f64]| -> Vec<f64> { v[k0..].iter().map(|x| x.abs()).collect() };
    let kn = |v: &[f64]| -> Vec<f64> { v[k0..].iter().map(|x| x * 1e-3).collect() };
    let finite = |v: &[f64]| -> Vec<f64> {
        v[k0..]
            .iter()
            .map(|&x| if x.is_finite() { x } else { f64::NAN })
            .collect()
    };
    let d = |y: Vec<f64>| decimate(&t, &y, STOP_PLOT_POINTS);
    let (t1, rim) = d(abs(&s.rim_speed));
    let (t2, car) = d(abs(&s.car_speed));
    let (t3, tc) = d(kn(&s.tension_car));
    let (t4, tw) = d(kn(&s.tension_cwt));
    let (t5, ratio) = d(finite(&s.ratio));
    let (t6, lim) = d(finite(&s.ratio_limit));
    let charts = [
        Chart {
            title: "speed (magnitude)".into(),
            x_label: "t − t_command [s]".into(),
            y_label: "v [m/s]".into(),
            lines: vec![
                Line {
                    label: "rim".into(),
                    x: &t1,
                    y: &rim,
                    dashed: false,
                },
                Line {
                    label: "car".into(),
                    x: &t2,
                    y: &car,
                    dashed: true,
                },
            ],
            width: 900,
            height: 240,
        },
        Chart {
            title: "rope tension at the sheave, all ropes".into(),
            x_label: "t − t_command [s]".into(),
            y_label: "T [kN]".into(),
            lines: vec![
                Line {
                    label: "car side".into(),
                    x: &t3,
                    y: &tc,
                    dashed: false,
                },
                Line {
                    label: "counterweight side".into(),
                    x: &t4,
                    y: &tw,
                    dashed: false,
                },
            ],
            width: 900,
            height: 240,
        },
        Chart {
            title: "traction ratio against e^(fα)".into(),
            x_label: "t − t_command [s]".into(),
            y_label: "ratio [-]".into(),
            lines: vec![
                Line {
                    label: "T_larger / T_smaller".into(),
                    x: &t5,
                    y: &ratio,
                    dashed: false,
                },
                Line {
                    label: "e^(fα)".into(),
                    x: &t6,
                    y: &lim,
                    dashed: true,
                },
            ],
            width: 900,
            height: 240,
        },
    ];
    Some(stacked_charts(
        &format!("Emergency stop {} ({})", r.label, end_text(r, run)),
        &charts,
    ))
}
