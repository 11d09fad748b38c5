//! `hoistopt sweep`: run a parameter sweep ([`crate::sweep`]) and write `sweep.csv`, `sweep.md` and the
//! overlay plots; or, with `--shard I/N`, only shard I of the grid into a shard file
//! ([`crate::report::shard`]), which `hoistopt sweep merge` joins into the same report.
//!
//! Both ways go through [`PointRecord`]: a point's rows rendered once and the curves it plots, so the
//! report rendered from merged shards is byte for byte the one a single run writes.

use crate::assess::sweep::{sweep_points, SweepPoint, SweepRun, SweepRunError};
use crate::assess::{metric, CaseResult, Evaluation};
use crate::problem::Case;
use crate::report::plot::{line_chart, Chart, Line};
use crate::report::shard::{decode, encode, ShardHeader};
pub use crate::report::shard::{CaseCurves, PointRecord};
use crate::report::TOOL_VERSION;
use crate::report::{create_dir, note, out_line, publish_set, ReportError};
use crate::sweep::{parse_axis, parse_shard, Shard, SweepAxis, PER_ROPE_MASS};
use std::fmt::Write as _;
use std::path::Path;

impl From<SweepRunError> for ReportError {
    fn from(e: SweepRunError) -> Self {
        match e {
            SweepRunError::Input(m) => ReportError::Input(m),
            SweepRunError::Runtime(m) => ReportError::Runtime(m),
        }
    }
}

/// Header of `sweep.csv` after the key columns: `case`, then the id of every registry metric
/// with a `sweep.csv` column, in its order.
fn csv_columns() -> String {
    let mut o = String::from("case");
    for (m, _) in metric::columns(|c| c.csv) {
        o.push(',');
        o.push_str(m.id);
    }
    o
}

fn csv_row(o: &mut String, vals: &[String], ev: &Evaluation, c: &CaseResult) {
    for v in vals {
        let _ = write!(o, "{v},");
    }
    o.push_str(&c.label);
    for (m, col) in metric::columns(|c| c.csv) {
        o.push(',');
        o.push_str(&m.cell(&col, ev, c));
    }
    o.push('\n');
}

impl PointRecord {
    /// The record of an evaluated point.
    pub fn new(index: usize, p: &SweepPoint) -> PointRecord {
        let mut csv_rows = String::new();
        for c in &p.evaluation.cases {
            csv_row(&mut csv_rows, &p.labels, &p.evaluation, c);
        }
        let cases = p
            .evaluation
            .cases
            .iter()
            .zip(&p.responses)
            .map(|(c, r)| CaseCurves {
                pp_max: c.comfort.vibration_pp_max_mps2,
                peak_vib: c.peak_accel_vib_mps2,
                t: r.series.t.clone(),
                vib: r.series.car_accel_vib.clone(),
                disp: r.series.disp_dyn.clone(),
            })
            .collect();
        PointRecord {
            index,
            values: p.values.clone(),
            csv_rows,
            md_rows: md_rows(p),
            cases,
        }
    }
}

/// Render `sweep.csv`.
pub fn sweep_csv(axes: &[SweepAxis], points: &[PointRecord]) -> String {
    let mut o = String::new();
    for a in axes {
        let _ = write!(o, "{},", a.key);
    }
    o.push_str(&csv_columns());
    o.push('\n');
    for p in points {
        o.push_str(&p.csv_rows);
    }
    o
}

fn point_label(axes: &[SweepAxis], vals: &[f64]) -> String {
    axes.iter()
        .zip(vals)
        .map(|(a, &v)| format!("{} = {}", short_key(&a.key), a.label(v)))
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

/// Run `hoistopt sweep`: the whole grid into the report, or with `shard` one shard into its shard file.
pub fn run(
    file: &Path,
    sets: &[String],
    case: Option<&str>,
    shard: Option<&str>,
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
    let shard = shard
        .map(|s| parse_shard(s).map_err(|e| ReportError::Input(e.to_string())))
        .transpose()?;
    let text = std::fs::read_to_string(file)
        .map_err(|e| ReportError::Input(format!("cannot read {}: {e}", file.display())))?;
    let SweepRun {
        cases,
        grid_len,
        points,
    } = sweep_points(&text, &axes, case, shard, &|m| {
        note(&format!("warning: {m}"))
    })?;
    let records: Vec<PointRecord> = points
        .iter()
        .map(|(k, p)| PointRecord::new(*k, p))
        .collect();
    // The evaluated cases: with `[uncertainty]` every case of every scenario (`up-1.00-s2`), as the
    // points' curves are ordered.
    let labels: Vec<String> = match points.first() {
        Some((_, p)) => p.evaluation.cases.iter().map(|c| c.label.clone()).collect(),
        None => cases.iter().map(Case::label).collect(),
    };
    let file_label = file.display().to_string();
    let Some(shard) = shard else {
        publish_set(out, &render(&file_label, &axes, &labels, &records))?;
        out_line(&format!(
            "{} point(s) x {} case(s): wrote sweep.csv, sweep.md and plots to {}",
            records.len(),
            cases.len(),
            out.display()
        ))?;
        return Ok(0);
    };
    let header = ShardHeader {
        tool_version: TOOL_VERSION.to_string(),
        file_label,
        problem_text: text,
        axes,
        case_labels: labels,
        index: shard.index,
        count: shard.count,
        grid_len,
    };
    let name = shard_file_name(shard.index, shard.count);
    create_dir(out)?;
    crate::report::write_atomic(&out.join(&name), &encode(&header, &records)).map_err(|e| {
        ReportError::Runtime(format!("cannot write {}: {e}", out.join(&name).display()))
    })?;
    out_line(&format!(
        "shard {}/{}: {} of {} point(s) x {} case(s): wrote {}",
        shard.index,
        shard.count,
        records.len(),
        grid_len,
        cases.len(),
        out.join(&name).display()
    ))?;
    Ok(0)
}

/// How many missing shards a merge's error names (then the count) [-].
const MISSING_SHOWN: usize = 8;

/// The key values of grid point `k` (0-based): the product of the axes in order, the last axis
/// varying fastest, as [`crate::assess::sweep::sweep_points`] builds the grid.
fn grid_values(axes: &[SweepAxis], k: usize) -> Vec<f64> {
    let mut rest = k;
    let mut v: Vec<f64> = axes
        .iter()
        .rev()
        .map(|a| {
            let n = a.values.len().max(1);
            let x = a.values.get(rest % n).copied().unwrap_or(f64::NAN);
            rest /= n;
            x
        })
        .collect();
    v.reverse();
    v
}

/// Name of the file shard `index` of `count` writes in its output directory.
pub fn shard_file_name(index: usize, count: usize) -> String {
    format!("sweep-shard-{index}-of-{count}.bin")
}

/// Run `hoistopt sweep merge DIR... --out DIR`: read every shard file in the directories, check they
/// are the shards of one sweep, each once and none missing, and write the report a single run writes.
pub fn merge(dirs: &[std::path::PathBuf], out: &Path) -> Result<u8, ReportError> {
    let input = ReportError::Input;
    let files = shard_files(dirs)?;
    let mut first: Option<(std::path::PathBuf, ShardHeader)> = None;
    let mut seen: Vec<Option<std::path::PathBuf>> = Vec::new();
    let mut records = Vec::new();
    for f in &files {
        let bytes =
            std::fs::read(f).map_err(|e| input(format!("cannot read {}: {e}", f.display())))?;
        let (h, recs) = decode(&bytes).map_err(|m| input(format!("{}: {m}", f.display())))?;
        match &first {
            None => {
                check_first_header(f, &h)?;
                seen = vec![None; h.count];
                first = Some((f.clone(), h.clone()));
            }
            Some((f0, h0)) => check_same_sweep(f0, h0, f, &h)?,
        }
        let slot = &mut seen[h.index - 1];
        if let Some(other) = slot {
            return Err(input(format!(
                "shard {}/{} given twice: {} and {}",
                h.index,
                h.count,
                other.display(),
                f.display()
            )));
        }
        *slot = Some(f.clone());
        check_points(f, &h, &recs)?;
        records.extend(recs);
    }
    let (_, h) = first.expect("at least one shard file");
    check_complete(&seen, &h, &mut records)?;
    publish_set(
        out,
        &render(&h.file_label, &h.axes, &h.case_labels, &records),
    )?;
    out_line(&format!(
        "merged {} shard(s): {} point(s) x {} case(s): wrote sweep.csv, sweep.md and plots to {}",
        h.count,
        records.len(),
        h.case_labels.len(),
        out.display()
    ))?;
    Ok(0)
}

/// The shard files (`sweep-shard-I-of-N.bin`) in the directories, sorted within each; refused when
/// there is none.
fn shard_files(dirs: &[std::path::PathBuf]) -> Result<Vec<std::path::PathBuf>, ReportError> {
    let input = ReportError::Input;
    let mut files = Vec::new();
    for d in dirs {
        let entries = std::fs::read_dir(d)
            .map_err(|e| input(format!("cannot read directory {}: {e}", d.display())))?;
        let mut found: Vec<std::path::PathBuf> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| n.starts_with("sweep-shard-") && n.ends_with(".bin"))
            })
            .collect();
        found.sort();
        files.extend(found);
    }
    if files.is_empty() {
        return Err(input(format!(
            "no shard files (sweep-shard-I-of-N.bin) in {}",
            dirs.iter()
                .map(|d| d.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        )));
    }
    Ok(files)
}

/// The first shard's header against itself: a grid that is the product of its axes, a case, and a
/// shard index within a count of at most one shard per point.
fn check_first_header(f: &Path, h: &ShardHeader) -> Result<(), ReportError> {
    let input = ReportError::Input;
    let grid: usize = h.axes.iter().map(|a| a.values.len()).product();
    if h.axes.is_empty() || h.case_labels.is_empty() || grid != h.grid_len {
        return Err(input(format!(
                "{}: corrupt (its grid of {} point(s) is not the product of its {} axis                          value list(s), or it has no case)",
                f.display(),
                h.grid_len,
                h.axes.len()
            )));
    }
    // A shard count above the number of points leaves shards without one; it is
    // refused when sharding, so a file with one is corrupt (and never a reason to
    // allocate for it).
    if h.count == 0 || h.index == 0 || h.index > h.count || h.count > h.grid_len {
        return Err(input(format!(
            "{}: corrupt (shard {}/{} of a {}-point grid: 1 <= I <= N <= points)",
            f.display(),
            h.index,
            h.count,
            h.grid_len
        )));
    }
    Ok(())
}

/// Another shard's header against the first's (`f0`, `h0`): the same tool version, problem, axes,
/// cases and shard count, and an index within the count.
fn check_same_sweep(
    f0: &Path,
    h0: &ShardHeader,
    f: &Path,
    h: &ShardHeader,
) -> Result<(), ReportError> {
    let input = ReportError::Input;
    let same = |what: &str, ok: bool| {
        if ok {
            Ok(())
        } else {
            Err(input(format!(
                "{} and {} are not shards of the same sweep: their {what} differ",
                f0.display(),
                f.display()
            )))
        }
    };
    same("hoistopt versions", h.tool_version == h0.tool_version)?;
    same(
        "problem files",
        h.file_label == h0.file_label && h.problem_text == h0.problem_text,
    )?;
    same("--set keys and values", h.axes == h0.axes)?;
    same("cases", h.case_labels == h0.case_labels)?;
    same(
        "shard counts",
        h.count == h0.count && h.grid_len == h0.grid_len,
    )?;
    if h.index == 0 || h.index > h.count {
        return Err(input(format!(
            "{}: corrupt (shard {}/{})",
            f.display(),
            h.index,
            h.count
        )));
    }
    Ok(())
}

/// A shard's points against its header: each inside the shard and the grid, its key values the
/// grid's at its index (bit for bit), one result per case.
fn check_points(f: &Path, h: &ShardHeader, recs: &[PointRecord]) -> Result<(), ReportError> {
    let input = ReportError::Input;
    let shard = Shard {
        index: h.index,
        count: h.count,
    };
    if recs
        .iter()
        .any(|r| r.index >= h.grid_len || !shard.contains(r.index))
    {
        return Err(input(format!(
            "{}: corrupt (a point outside its shard)",
            f.display()
        )));
    }
    // Each point against the grid it claims: its key values are the grid's at its index
    // (bit for bit), and it has one result per case.
    if let Some(r) = recs.iter().find(|r| {
        let want = grid_values(&h.axes, r.index);
        r.values.len() != want.len()
            || r.values
                .iter()
                .zip(&want)
                .any(|(a, b)| a.to_bits() != b.to_bits())
            || r.cases.len() != h.case_labels.len()
    }) {
        return Err(input(format!(
            "{}: corrupt (point {} does not match the grid and cases of its header)",
            f.display(),
            r.index + 1
        )));
    }
    Ok(())
}

/// Every shard of the count seen once and every grid point present: `records` sorted by index.
fn check_complete(
    seen: &[Option<std::path::PathBuf>],
    h: &ShardHeader,
    records: &mut [PointRecord],
) -> Result<(), ReportError> {
    let input = ReportError::Input;
    let missing: Vec<String> = seen
        .iter()
        .enumerate()
        .filter(|(_, s)| s.is_none())
        .map(|(i, _)| format!("{}/{}", i + 1, h.count))
        .collect();
    if !missing.is_empty() {
        // The first few, and how many.
        let shown = missing.len().min(MISSING_SHOWN);
        let more = if missing.len() > shown {
            format!(", ... ({} missing in all)", missing.len())
        } else {
            String::new()
        };
        return Err(input(format!(
            "missing shard(s) {}{more}: run them, or give the directories that hold them",
            missing[..shown].join(", ")
        )));
    }
    records.sort_by_key(|r| r.index);
    if records.len() != h.grid_len || records.iter().enumerate().any(|(i, r)| r.index != i) {
        return Err(input(format!(
            "the shards hold {} point(s) of a {}-point grid",
            records.len(),
            h.grid_len
        )));
    }
    Ok(())
}

/// `sweep.csv`, the plots and `sweep.md` of a sweep's points (in grid order), as (file name, text).
fn render(
    file_label: &str,
    axes: &[SweepAxis],
    cases: &[String],
    points: &[PointRecord],
) -> Vec<(String, String)> {
    let mut files = vec![("sweep.csv".to_string(), sweep_csv(axes, points))];
    let mut images = Vec::new();
    for (ci, label) in cases.iter().enumerate() {
        let labels: Vec<String> = points
            .iter()
            .map(|p| point_label(axes, &p.values))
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
                    x: &p.cases[ci].t,
                    y: &p.cases[ci].vib,
                    dashed: false,
                })
                .collect(),
            width: 900,
            height: 420,
        });
        let disp_mm: Vec<Vec<f64>> = points
            .iter()
            .map(|p| p.cases[ci].disp.iter().map(|d| d * 1e3).collect())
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
                    x: &p.cases[ci].t,
                    y: d,
                    dashed: false,
                })
                .collect(),
            width: 900,
            height: 420,
        });
        let vib_name = format!("vibration-{label}.svg");
        let disp_name = format!("displacement-{label}.svg");
        files.push((vib_name.clone(), vib));
        files.push((disp_name.clone(), disp));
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
            let pts: Vec<&PointRecord> = points
                .iter()
                .filter(|p| s.is_none_or(|v| p.values[1] == v))
                .collect();
            series.push((
                series_name(c, "p-p max", s, axes.get(1)),
                pts.iter().map(|p| p.values[0]).collect(),
                pts.iter().map(|p| p.cases[ci].pp_max).collect(),
            ));
            series.push((
                series_name(c, "peak |a_vib| (unweighted)", s, axes.get(1)),
                pts.iter().map(|p| p.values[0]).collect(),
                pts.iter().map(|p| p.cases[ci].peak_vib).collect(),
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
    let md = sweep_md(file_label, axes, points, &images, &metrics_name);
    files.push((metrics_name, metrics));
    files.push(("sweep.md".to_string(), md));
    files
}

/// Legend of one metric line: case, metric and, in a two-key grid, the second key's value.
fn series_name(case: &str, metric: &str, s: &Option<f64>, second: Option<&SweepAxis>) -> String {
    match (s, second) {
        (Some(v), Some(a)) => format!("{case} {metric}, {} = {}", short_key(&a.key), a.label(*v)),
        _ => format!("{case} {metric}"),
    }
}

fn sweep_md(
    file_label: &str,
    axes: &[SweepAxis],
    points: &[PointRecord],
    images: &[(String, String, String)],
    metrics: &str,
) -> String {
    let mut o = String::new();
    let keys: Vec<&str> = axes.iter().map(|a| a.key.as_str()).collect();
    let _ = writeln!(o, "# Sweep of {} ({file_label})\n", keys.join(" x "));
    let _ = writeln!(
        o,
        "Baseline design evaluated for each value; every other input as in the problem file. \
         p-p values are ISO 2631-1 Wk-weighted peak-to-peak car acceleration over the \
         constant-acceleration regions (what an analyser measures); residual p-p is the same for the \
         vibration a_vib = a_car - a_cmd alone (diagnosis); peak |a_vib| is the unweighted peak \
         vibration acceleration.\n"
    );
    let mut header = String::from("|");
    for a in axes {
        let _ = write!(header, " {} [{}] |", a.key, key_unit(&a.key));
    }
    header.push_str(" case |");
    for (_, col) in metric::columns(|c| c.sweep_md) {
        let _ = write!(header, " {} |", col.header);
    }
    let _ = writeln!(o, "{header}");
    let cols = header.matches('|').count() - 1;
    let _ = writeln!(o, "|{}", "---|".repeat(cols));
    for p in points {
        o.push_str(&p.md_rows);
    }
    let _ = writeln!(o, "\n![Vibration against the swept key]({metrics})\n");
    for (label, vib, disp) in images {
        let _ = writeln!(o, "## Case {label}\n");
        let _ = writeln!(o, "![Vibration acceleration, {label}]({vib})\n");
        let _ = writeln!(o, "![Dynamic displacement, {label}]({disp})\n");
    }
    o
}

/// The rows of one point in the table of `sweep.md`.
fn md_rows(p: &SweepPoint) -> String {
    let cols = metric::columns(|c| c.sweep_md);
    let mut o = String::new();
    for c in &p.evaluation.cases {
        let mut row = String::from("|");
        for v in &p.labels {
            let _ = write!(row, " {v} |");
        }
        let _ = write!(o, "{row} {} |", c.label);
        for (m, col) in &cols {
            let _ = write!(o, " {} |", m.cell(col, &p.evaluation, c));
        }
        o.push('\n');
    }
    o
}
