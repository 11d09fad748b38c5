//! `hoistopt sweep`: run a parameter sweep ([`crate::sweep`]) and write `sweep.csv`, `sweep.md` and the
//! overlay plots.

use crate::assess::{evaluate, CaseResult, Evaluation};
use crate::comfort::ComfortSettings;
use crate::problem::Case;
use crate::report::plot::{line_chart, Chart, Line};
use crate::report::{create_dir, write_file, ReportError};
use crate::sim::Response;
use crate::sweep::{apply, check_key, parse_axis, SweepAxis, PER_ROPE_MASS};
use rayon::prelude::*;
use std::fmt::Write as _;
use std::path::Path;

/// One evaluated point of the sweep.
pub struct SweepPoint {
    /// The key values of this point, in axis order.
    pub values: Vec<f64>,
    /// The evaluation of the baseline design with these values.
    pub evaluation: Evaluation,
    /// The simulated responses, in case order.
    pub responses: Vec<Response>,
}

/// Run a sweep over the product of the axes; `case` restricts the problem to one case label.
pub fn sweep_points(
    text: &str,
    axes: &[SweepAxis],
    case: Option<&str>,
) -> Result<(Vec<Case>, Vec<SweepPoint>), ReportError> {
    let input = |e: crate::sweep::SweepError| ReportError::Input(e.to_string());
    for a in axes {
        check_key(text, &a.key).map_err(input)?;
    }
    let base = crate::problem::Problem::from_toml_str(text)
        .map_err(|e| ReportError::Input(format!("the problem file is invalid:\n{e}")))?;
    let cases: Vec<Case> = match case {
        None => base.cases.clone(),
        Some(label) => {
            let found: Vec<Case> = base
                .cases
                .iter()
                .filter(|c| c.label() == label)
                .cloned()
                .collect();
            if found.is_empty() {
                let known: Vec<String> = base.cases.iter().map(|c| c.label()).collect();
                return Err(ReportError::Input(format!(
                    "--case {label}: not a case of this problem (cases: {})",
                    known.join(", ")
                )));
            }
            found
        }
    };
    // per_rope_mass is meant at the heaviest load fraction evaluated.
    let load_fraction = cases.iter().map(|c| c.load_fraction).fold(0.0, f64::max);
    let mut grid: Vec<Vec<f64>> = vec![vec![]];
    for a in axes {
        grid = grid
            .into_iter()
            .flat_map(|prefix| {
                a.values.iter().map(move |&v| {
                    let mut p = prefix.clone();
                    p.push(v);
                    p
                })
            })
            .collect();
    }
    let problems = grid
        .iter()
        .map(|vals| {
            let assignments: Vec<(String, f64)> = axes
                .iter()
                .map(|a| a.key.clone())
                .zip(vals.iter().copied())
                .collect();
            let mut p = apply(text, &assignments, load_fraction).map_err(input)?;
            p.cases = cases.clone();
            if p.baseline.is_none() {
                return Err(ReportError::Input(
                    "sweep evaluates the [baseline] design: the problem file has none".into(),
                ));
            }
            Ok(p)
        })
        .collect::<Result<Vec<_>, _>>()?;
    let comfort = ComfortSettings::default();
    let points = problems
        .par_iter()
        .zip(grid.par_iter())
        .map(|(p, vals)| {
            let design = p.baseline.clone().expect("checked above");
            let (evaluation, responses) = evaluate(p, &design, &p.model, &comfort)
                .map_err(|e| ReportError::Runtime(format!("{vals:?}: simulation failed: {e}")))?;
            Ok(SweepPoint {
                values: vals.clone(),
                evaluation,
                responses,
            })
        })
        .collect::<Result<Vec<_>, ReportError>>()?;
    Ok((cases, points))
}

/// Header of `sweep.csv` after the key columns.
const CSV_COLUMNS: &str = "case,per_rope_mass_kg,frame_mass_kg,flight_time_s,vibration_pp_max_mps2,vibration_pp_a95_mps2,vibration_pp_max_trip_mps2,vibration_pp_a95_trip_mps2,accel_max_mps2,accel_a95_mps2,decel_max_mps2,decel_a95_mps2,jerk_max_mps3,velocity_max_mps,v95_mps,peak_accel_vib_mps2,peak_disp_dyn_m,max_tension_n,min_tension_n,safety_factor,safety_required,slack";

fn csv_row(o: &mut String, vals: &[f64], ev: &Evaluation, c: &CaseResult) {
    for v in vals {
        let _ = write!(o, "{v},");
    }
    let m = &c.comfort;
    let _ = writeln!(
        o,
        "{},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.9},{:.3},{:.3},{:.4},{:.4},{}",
        c.label,
        c.per_rope_mass_kg,
        ev.design.frame_mass,
        c.flight_time_s,
        m.vibration_pp_max_mps2,
        m.vibration_pp_a95_mps2,
        m.vibration_pp_max_trip_mps2,
        m.vibration_pp_a95_trip_mps2,
        m.accel_max_mps2,
        m.accel_a95_mps2,
        m.decel_max_mps2,
        m.decel_a95_mps2,
        m.jerk_max_mps3,
        m.velocity_max_mps,
        m.v95_mps,
        c.peak_accel_vib_mps2,
        c.peak_disp_dyn_m,
        c.max_tension_n,
        c.min_tension_n,
        ev.safety.factor,
        ev.safety.required,
        c.slack
    );
}

/// Render `sweep.csv`.
pub fn sweep_csv(axes: &[SweepAxis], points: &[SweepPoint]) -> String {
    let mut o = String::new();
    for a in axes {
        let _ = write!(o, "{},", a.key);
    }
    o.push_str(CSV_COLUMNS);
    o.push('\n');
    for p in points {
        for c in &p.evaluation.cases {
            csv_row(&mut o, &p.values, &p.evaluation, c);
        }
    }
    o
}

fn point_label(axes: &[SweepAxis], vals: &[f64]) -> String {
    axes.iter()
        .zip(vals)
        .map(|(a, v)| format!("{} = {v}", short_key(&a.key)))
        .collect::<Vec<_>>()
        .join(", ")
}

fn short_key(key: &str) -> &str {
    key.rsplit('.').next().unwrap_or(key)
}

/// Unit of a sweep key (for axis labels).
pub fn key_unit(key: &str) -> &'static str {
    let last = short_key(key);
    match last {
        PER_ROPE_MASS | "frame_mass" | "cabin_mass" | "rated_load" => "kg",
        "linear_density" => "kg/m",
        "breaking_load" | "axial_stiffness" | "tension" => "N",
        "speed" => "m/s",
        "acceleration" => "m/s^2",
        "jerk" => "m/s^3",
        "rope_loss_time" | "time_step" | "tail" | "flight_time" => "s",
        "car" => "N s/m",
        "travel" | "top_span" | "pit_loop" | "sheave_diameter" | "pulley_diameter" | "diameter" => {
            "m"
        }
        "groove_angle" => "deg",
        _ => "-",
    }
}

/// Run `hoistopt sweep`.
pub fn run(
    file: &Path,
    sets: &[String],
    case: Option<&str>,
    out: &Path,
) -> Result<u8, ReportError> {
    if sets.len() > 2 {
        return Err(ReportError::Input(format!(
            "--set given {} times: a sweep varies one key or a grid of two",
            sets.len()
        )));
    }
    let axes: Vec<SweepAxis> = sets
        .iter()
        .map(|s| parse_axis(s).map_err(|e| ReportError::Input(e.to_string())))
        .collect::<Result<_, _>>()?;
    let text = std::fs::read_to_string(file)
        .map_err(|e| ReportError::Input(format!("cannot read {}: {e}", file.display())))?;
    let (cases, points) = sweep_points(&text, &axes, case)?;
    create_dir(out)?;
    write_file(&out.join("sweep.csv"), &sweep_csv(&axes, &points))?;
    let mut images = Vec::new();
    for (ci, c) in cases.iter().enumerate() {
        let label = c.label();
        let labels: Vec<String> = points
            .iter()
            .map(|p| point_label(&axes, &p.values))
            .collect();
        let vib = line_chart(&Chart {
            title: format!("Car vibration acceleration, case {label}"),
            x_label: "t [s]".into(),
            y_label: "a_vib [m/s^2]".into(),
            lines: points
                .iter()
                .zip(&labels)
                .map(|(p, l)| Line {
                    label: l.clone(),
                    x: &p.responses[ci].series.t,
                    y: &p.responses[ci].series.car_accel_vib,
                    dashed: false,
                })
                .collect(),
            width: 900,
            height: 420,
        });
        let disp_mm: Vec<Vec<f64>> = points
            .iter()
            .map(|p| {
                p.responses[ci]
                    .series
                    .disp_dyn
                    .iter()
                    .map(|d| d * 1e3)
                    .collect()
            })
            .collect();
        let disp = line_chart(&Chart {
            title: format!("Car dynamic displacement, case {label}"),
            x_label: "t [s]".into(),
            y_label: "d_dyn [mm]".into(),
            lines: points
                .iter()
                .zip(&labels)
                .zip(&disp_mm)
                .map(|((p, l), d)| Line {
                    label: l.clone(),
                    x: &p.responses[ci].series.t,
                    y: d,
                    dashed: false,
                })
                .collect(),
            width: 900,
            height: 420,
        });
        let vib_name = format!("vibration-{label}.svg");
        let disp_name = format!("displacement-{label}.svg");
        write_file(&out.join(&vib_name), &vib)?;
        write_file(&out.join(&disp_name), &disp)?;
        images.push((label.clone(), vib_name, disp_name));
    }
    // Metric against the first key (one line per case, and per value of a second key).
    let metrics_name = "metrics.svg".to_string();
    let x_key = &axes[0].key;
    let mut series: Vec<(String, Vec<f64>, Vec<f64>)> = Vec::new();
    let second: Vec<Option<f64>> = match axes.get(1) {
        Some(a) => a.values.iter().map(|&v| Some(v)).collect(),
        None => vec![None],
    };
    for (ci, c) in cases.iter().enumerate() {
        for s in &second {
            let pts: Vec<&SweepPoint> = points
                .iter()
                .filter(|p| s.is_none_or(|v| p.values[1] == v))
                .collect();
            series.push((
                series_name(c, "p-p max", s, axes.get(1)),
                pts.iter().map(|p| p.values[0]).collect(),
                pts.iter()
                    .map(|p| p.evaluation.cases[ci].comfort.vibration_pp_max_mps2)
                    .collect(),
            ));
            series.push((
                series_name(c, "peak |a_vib| (unweighted)", s, axes.get(1)),
                pts.iter().map(|p| p.values[0]).collect(),
                pts.iter()
                    .map(|p| p.evaluation.cases[ci].peak_accel_vib_mps2)
                    .collect(),
            ));
        }
    }
    let metrics = line_chart(&Chart {
        title: format!("Vibration against {x_key}"),
        x_label: format!("{x_key} [{}]", key_unit(x_key)),
        y_label: "[m/s^2]".into(),
        lines: series
            .iter()
            .enumerate()
            .map(|(i, (l, x, y))| Line {
                label: l.clone(),
                x,
                y,
                dashed: i % 2 == 1,
            })
            .collect(),
        width: 900,
        height: 420,
    });
    write_file(&out.join(&metrics_name), &metrics)?;
    write_file(
        &out.join("sweep.md"),
        &sweep_md(file, &axes, &points, &images, &metrics_name),
    )?;
    println!(
        "{} point(s) x {} case(s): wrote sweep.csv, sweep.md and plots to {}",
        points.len(),
        cases.len(),
        out.display()
    );
    Ok(0)
}

/// Legend of one metric line: case, metric and, in a two-key grid, the second key's value.
fn series_name(c: &Case, metric: &str, s: &Option<f64>, second: Option<&SweepAxis>) -> String {
    match (s, second) {
        (Some(v), Some(a)) => format!("{} {metric}, {} = {v}", c.label(), short_key(&a.key)),
        _ => format!("{} {metric}", c.label()),
    }
}

fn sweep_md(
    file: &Path,
    axes: &[SweepAxis],
    points: &[SweepPoint],
    images: &[(String, String, String)],
    metrics: &str,
) -> String {
    let mut o = String::new();
    let keys: Vec<&str> = axes.iter().map(|a| a.key.as_str()).collect();
    let _ = writeln!(o, "# Sweep of {} ({})\n", keys.join(" x "), file.display());
    let _ = writeln!(
        o,
        "Baseline design evaluated for each value; every other input as in the problem file. \
         p-p values are ISO 2631-1 Wk-weighted peak-to-peak vibration over the constant-acceleration \
         regions; peak |a_vib| is the unweighted peak vibration acceleration.\n"
    );
    let mut header = String::from("|");
    for a in axes {
        let _ = write!(header, " {} [{}] |", a.key, key_unit(&a.key));
    }
    header.push_str(" case | m/rope [kg] | p-p max [m/s^2] | A95 [m/s^2] | peak a_vib [m/s^2] | peak d_dyn [mm] | T_max [kN] | S [-] |");
    let _ = writeln!(o, "{header}");
    let cols = header.matches('|').count() - 1;
    let _ = writeln!(o, "|{}", "---|".repeat(cols));
    for p in points {
        for c in &p.evaluation.cases {
            let mut row = String::from("|");
            for v in &p.values {
                let _ = write!(row, " {v} |");
            }
            let _ = writeln!(
                o,
                "{row} {} | {:.1} | {:.4} | {:.4} | {:.4} | {:.3} | {:.3} | {:.2} |",
                c.label,
                c.per_rope_mass_kg,
                c.comfort.vibration_pp_max_mps2,
                c.comfort.vibration_pp_a95_mps2,
                c.peak_accel_vib_mps2,
                c.peak_disp_dyn_m * 1e3,
                c.max_tension_n * 1e-3,
                p.evaluation.safety.factor
            );
        }
    }
    let _ = writeln!(o, "\n![Vibration against the swept key]({metrics})\n");
    for (label, vib, disp) in images {
        let _ = writeln!(o, "## Case {label}\n");
        let _ = writeln!(o, "![Vibration acceleration, {label}]({vib})\n");
        let _ = writeln!(o, "![Dynamic displacement, {label}]({disp})\n");
    }
    o
}
