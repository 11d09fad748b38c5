//! The figures of the design report (SVG through [`crate::report::plot`]): the motion profile, the
//! weighted vibration of each case, the Campbell diagram, displacement and tension of the governing
//! case, the design-space map and the search's convergence.

use crate::assess::objective_unit;
use crate::comfort::ComfortSettings;
use crate::optimize::solve::Solution;
use crate::problem::Problem;
use crate::report::fmt::{self, Kind};
use crate::report::plot::{heatmap, line_chart, stacked_charts, Chart, Line};
use crate::sim::Response;

/// The motion profile: position, velocity, acceleration and jerk against time.
pub(crate) fn profile_plot(p: &crate::motion::Profile) -> String {
    let n = 1000;
    let t_end = p.flight_time();
    let t: Vec<f64> = (0..=n).map(|i| t_end * i as f64 / n as f64).collect();
    let k: Vec<_> = t.iter().map(|&ti| p.state(ti)).collect();
    let s: Vec<f64> = k.iter().map(|x| x.s).collect();
    let v: Vec<f64> = k.iter().map(|x| x.v).collect();
    let a: Vec<f64> = k.iter().map(|x| x.a).collect();
    let j: Vec<f64> = k.iter().map(|x| x.j).collect();
    fn mk<'a>(title: &str, y_label: &str, t: &'a [f64], y: &'a [f64]) -> Chart<'a> {
        Chart {
            title: title.into(),
            x_label: "t [s]".into(),
            y_label: y_label.into(),
            lines: vec![Line {
                label: title.into(),
                x: t,
                y,
                dashed: false,
            }],
            width: 900,
            height: 220,
        }
    }
    stacked_charts(
        "Motion profile of the recommended design (along the travel)",
        &[
            mk("travel", "s [m]", &t, &s),
            mk("velocity", "v [m/s]", &t, &v),
            mk("acceleration", "a [m/s²]", &t, &a),
            mk("jerk", "j [m/s³]", &t, &j),
        ],
    )
}

/// `Wk(a_car)` of a response, the signal the vibration checks evaluate, with the regions they read;
/// `None` when the comfort chain refuses the response (its own error is reported by the case table).
fn weighted(r: &Response, comfort: &ComfortSettings) -> Option<crate::comfort::WeightedSignal> {
    let s = &r.series;
    let signal = crate::comfort::RideSignal {
        t: &s.t,
        car_accel: &s.car_accel,
        car_accel_vib: &s.car_accel_vib,
        velocity: &s.velocity,
    };
    crate::comfort::weighted_car_accel(&signal, &r.profile, comfort).ok()
}

/// The vibration plot of one case: `Wk(a_car)` of the recommended design (and of the baseline,
/// dashed), the peak-to-peak limit as the band ±limit/2 (a signal inside the band everywhere has
/// every peak-to-peak value within the limit), and the regions the checks evaluate shaded.
pub(crate) fn vibration_plot(
    label: &str,
    rec: &Response,
    base: Option<&Response>,
    comfort: &ComfortSettings,
    limit_pp: f64,
) -> String {
    let w_rec = weighted(rec, comfort);
    let w_base = base.and_then(|b| weighted(b, comfort));
    let empty: (Vec<f64>, Vec<f64>, Vec<(f64, f64)>) = Default::default();
    let (t, a, regions) = w_rec.as_ref().unwrap_or(&empty);
    let (t0, t1) = (
        t.first().copied().unwrap_or(0.0),
        t.last().copied().unwrap_or(1.0),
    );
    // The band as one open outline (+limit/2 forwards, down the right edge, −limit/2 back): one
    // colour, one legend entry.
    let band_x = [t0, t1, t1, t0];
    let band_y = [
        0.5 * limit_pp,
        0.5 * limit_pp,
        -0.5 * limit_pp,
        -0.5 * limit_pp,
    ];
    let mut lines = vec![Line {
        label: "recommended".into(),
        x: t,
        y: a,
        dashed: false,
    }];
    if let Some((tb, ab, _)) = &w_base {
        lines.push(Line {
            label: "baseline".into(),
            x: tb,
            y: ab,
            dashed: true,
        });
    }
    lines.push(Line {
        label: format!("±limit/2 = ±{}", fmt::qty(Kind::Accel, 0.5 * limit_pp)),
        x: &band_x,
        y: &band_y,
        dashed: true,
    });
    crate::report::plot::line_chart_with_regions(
        &Chart {
            title: format!("Weighted car acceleration Wk(a_car), case {label}"),
            x_label: "t [s] (shaded: the regions the vibration checks evaluate)".into(),
            y_label: "Wk(a_car) [m/s²]".into(),
            lines,
            width: 900,
            height: 400,
        },
        regions,
    )
}

/// The Campbell diagram: the frozen-system frequencies against car position and the excitation
/// lines (dashed, horizontal) at rated speed.
pub(crate) fn campbell_plot(label: &str, model: &str, c: &crate::sim::Campbell) -> String {
    let count = c.frequencies_hz.iter().map(Vec::len).min().unwrap_or(0);
    let modes: Vec<Vec<f64>> = (0..count)
        .map(|k| c.frequencies_hz.iter().map(|f| f[k]).collect())
        .collect();
    let ends = [
        c.positions_m.first().copied().unwrap_or(0.0),
        c.positions_m.last().copied().unwrap_or(0.0),
    ];
    let levels: Vec<[f64; 2]> = c.excitations.iter().map(|e| [e.frequency_hz; 2]).collect();
    let mut lines: Vec<Line> = modes
        .iter()
        .enumerate()
        .map(|(k, y)| Line {
            label: format!("mode {}", k + 1),
            x: &c.positions_m,
            y,
            dashed: false,
        })
        .collect();
    for (e, y) in c.excitations.iter().zip(&levels) {
        lines.push(Line {
            label: format!("{} {}x ({:.2} Hz)", e.source, e.order, e.frequency_hz),
            x: &ends,
            y,
            dashed: true,
        });
    }
    line_chart(&Chart {
        title: format!("Campbell diagram, case {label} ({model})"),
        x_label: "car position above the bottom landing [m]".into(),
        y_label: "f [Hz]".into(),
        lines,
        width: 900,
        height: 420,
    })
}

/// The governing case's dynamic displacement and rope tensions against time.
pub(crate) fn disp_tension_plot(label: &str, r: &Response) -> String {
    let d_mm: Vec<f64> = r.series.disp_dyn.iter().map(|d| d * 1e3).collect();
    let t_kn: Vec<f64> = r.series.tension_sheave.iter().map(|t| t * 1e-3).collect();
    stacked_charts(
        &format!("Governing case {label}"),
        &[
            Chart {
                title: "dynamic displacement of the car".into(),
                x_label: "t [s]".into(),
                y_label: "d_dyn [mm]".into(),
                lines: vec![Line {
                    label: "d_dyn".into(),
                    x: &r.series.t,
                    y: &d_mm,
                    dashed: false,
                }],
                width: 900,
                height: 260,
            },
            Chart {
                title: "rope tension at the sheave, per rope".into(),
                x_label: "t [s]".into(),
                y_label: "N(0,t) [kN]".into(),
                lines: vec![Line {
                    label: "tension".into(),
                    x: &r.series.t,
                    y: &t_kn,
                    dashed: false,
                }],
                width: 900,
                height: 260,
            },
        ],
    )
}

/// The design-space map: the best feasible objective (named `objective` on the colour scale) of
/// every (rope, count) combination.
pub(crate) fn design_space_plot(problem: &Problem, sol: &Solution, objective: &str) -> String {
    let d = &problem.design;
    let counts: Vec<u32> = (d.rope_count[0]..=d.rope_count[1]).collect();
    let x_labels: Vec<String> = counts.iter().map(|n| format!("{n} ropes")).collect();
    let y_labels: Vec<String> = d.ropes.clone();
    let values: Vec<Vec<Option<f64>>> = d
        .ropes
        .iter()
        .map(|r| {
            counts
                .iter()
                .map(|&n| {
                    // The best over the balance ratios of the combination.
                    sol.candidates
                        .iter()
                        .filter(|c| &c.rope == r && c.rope_count == n)
                        .filter_map(|c| c.evaluation.as_ref())
                        .filter(|e| e.feasible)
                        .map(|e| e.objective)
                        .reduce(f64::min)
                })
                .collect()
        })
        .collect();
    let unit = fmt::unit(objective_unit(problem.objective));
    heatmap(
        &format!("Best feasible objective per combination [{unit}]"),
        &x_labels,
        &y_labels,
        &values,
        &format!("{objective} [{unit}]"),
    )
}

/// Ranked combinations the convergence plot draws (the recommended one and the runners-up) \[-\].
const CONVERGENCE_LINES: usize = 5;

/// The convergence plot: the best-so-far penalised objective of the [`CONVERGENCE_LINES`] best-ranked
/// combinations (rank 1, the recommended one, first), with the y axis cut at 3 times the largest
/// final value shown, so that the early penalised values do not flatten the lines that matter.
pub(crate) fn convergence_plot(sol: &Solution) -> String {
    let mut ranked: Vec<&crate::optimize::solve::Candidate> = sol
        .candidates
        .iter()
        .filter(|c| c.rank.is_some() && c.search.is_some())
        .collect();
    ranked.sort_by_key(|c| c.rank);
    ranked.truncate(CONVERGENCE_LINES);
    let finals: Vec<f64> = ranked
        .iter()
        .filter_map(|c| c.search.as_ref()?.history.last().map(|h| h.1))
        .filter(|v| v.is_finite())
        .collect();
    let lo = finals.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = finals.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let cap = if lo > 0.0 { 3.0 * hi } else { f64::INFINITY };
    let hist: Vec<(String, Vec<f64>, Vec<f64>)> = ranked
        .iter()
        .filter_map(|c| {
            c.search.as_ref().map(|s| {
                let rank = c.rank.unwrap_or(0);
                (
                    format!(
                        "{rank}: {} x {}{}",
                        c.rope_count,
                        c.rope,
                        if rank == 1 { " (recommended)" } else { "" }
                    ),
                    s.history.iter().map(|h| h.0 as f64).collect(),
                    s.history
                        .iter()
                        .map(|h| if h.1 <= cap { h.1 } else { f64::NAN })
                        .collect(),
                )
            })
        })
        .collect();
    line_chart(&Chart {
        title: format!(
            "Optimiser convergence: best-so-far penalised objective, the {} best combinations",
            hist.len()
        ),
        x_label: "evaluations of the combination".into(),
        y_label: "penalised objective".into(),
        lines: hist
            .iter()
            .map(|(l, x, y)| Line {
                label: l.clone(),
                x,
                y,
                dashed: false,
            })
            .collect(),
        width: 900,
        height: 440,
    })
}
