//! Output files: atomic writing, CSV time series and JSON documents shared by the commands.

use std::fs;
use std::io::{self, Write};
use std::path::Path;

/// Version of every JSON document this tool writes; bumped when a field changes meaning or is removed.
pub const SCHEMA_VERSION: u32 = 1;
/// The crate version, echoed in every output.
pub const TOOL_VERSION: &str = env!("CARGO_PKG_VERSION");

/// Why a report could not be produced.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// The request is invalid (a sweep specification, a case label, an invalid swept value).
    #[error("{0}")]
    Input(String),
    /// A runtime failure: a file could not be written, a simulation failed.
    #[error("{0}")]
    Runtime(String),
}

/// Create an output directory (and its parents); the error names the directory.
pub fn create_dir(out: &Path) -> Result<(), ReportError> {
    fs::create_dir_all(out)
        .map_err(|e| ReportError::Runtime(format!("cannot create {}: {e}", out.display())))
}

/// [`write_atomic`] a text file; the error names the file.
pub fn write_file(path: &Path, text: &str) -> Result<(), ReportError> {
    write_atomic(path, text.as_bytes())
        .map_err(|e| ReportError::Runtime(format!("cannot write {}: {e}", path.display())))
}

/// Write a whole output set into the directory `out`, replacing the previous run's set.
///
/// The files are written (and flushed) into a fresh hidden staging directory beside `out`; only when
/// every file is written is the staging directory renamed to `out` (the previous `out` is moved
/// aside first and then deleted). So `out` holds exactly one run, whole: a failure while writing
/// (disk full) leaves the previous `out` untouched and removes the staging directory. Entries of the
/// previous `out` for which `is_ours(name)` is false (files this tool never writes) are carried
/// over into the new set.
pub fn publish_set(
    out: &Path,
    files: &[(String, String)],
    is_ours: &dyn Fn(&str) -> bool,
) -> Result<(), ReportError> {
    let runtime = |what: &str, p: &Path, e: io::Error| {
        ReportError::Runtime(format!("cannot {what} {}: {e}", p.display()))
    };
    let out_abs = if out.file_name().is_some() {
        out.to_path_buf()
    } else {
        // `.` or `..`: name the directory itself.
        out.canonicalize().map_err(|e| runtime("resolve", out, e))?
    };
    let parent = out_abs
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
        .to_path_buf();
    let name = out_abs
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    if out_abs.exists() && !out_abs.is_dir() {
        return Err(ReportError::Runtime(format!(
            "cannot write the output set to {}: it exists and is not a directory",
            out_abs.display()
        )));
    }
    fs::create_dir_all(&parent).map_err(|e| runtime("create", &parent, e))?;
    let pid = std::process::id();
    let staging = parent.join(format!(".{name}.staging-{pid}"));
    let old = parent.join(format!(".{name}.old-{pid}"));
    let _ = fs::remove_dir_all(&staging);
    fs::create_dir(&staging).map_err(|e| runtime("create", &staging, e))?;
    let written = (|| {
        for (file, text) in files {
            let p = staging.join(file);
            let mut f =
                fs::File::create(&p).map_err(|e| runtime("write", &out_abs.join(file), e))?;
            f.write_all(text.as_bytes())
                .and_then(|_| f.sync_all())
                .map_err(|e| runtime("write", &out_abs.join(file), e))?;
        }
        if out_abs.is_dir() {
            let entries = fs::read_dir(&out_abs).map_err(|e| runtime("read", &out_abs, e))?;
            for entry in entries.flatten() {
                let n = entry.file_name().to_string_lossy().into_owned();
                if !is_ours(&n) && !files.iter().any(|(f, _)| *f == n) {
                    fs::rename(entry.path(), staging.join(&n))
                        .map_err(|e| runtime("keep", &entry.path(), e))?;
                }
            }
        }
        Ok(())
    })();
    if let Err(e) = written {
        let _ = fs::remove_dir_all(&staging);
        return Err(e);
    }
    let had_old = out_abs.exists();
    if had_old {
        if let Err(e) = fs::rename(&out_abs, &old) {
            let _ = fs::remove_dir_all(&staging);
            return Err(runtime("replace", &out_abs, e));
        }
    }
    if let Err(e) = fs::rename(&staging, &out_abs) {
        if had_old {
            let _ = fs::rename(&old, &out_abs);
        }
        let _ = fs::remove_dir_all(&staging);
        return Err(runtime("create", &out_abs, e));
    }
    if had_old {
        let _ = fs::remove_dir_all(&old);
    }
    Ok(())
}

/// Write `bytes` to `path` atomically: a temporary file in the same directory, flushed to disk, then
/// renamed over the target. A crash leaves either the old file or the new one, never half of one.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path.file_name().ok_or_else(|| {
        io::Error::new(io::ErrorKind::InvalidInput, "output path has no file name")
    })?;
    let tmp = dir.join(format!(
        ".{}.tmp-{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_content_and_leaves_no_temp_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.txt");
        write_atomic(&p, b"first").unwrap();
        write_atomic(&p, b"second").unwrap();
        assert_eq!(fs::read_to_string(&p).unwrap(), "second");
        let names: Vec<_> = fs::read_dir(dir.path()).unwrap().collect();
        assert_eq!(names.len(), 1, "only the target file remains");
    }
}

pub mod check;
pub mod design;
pub mod html;
pub mod plot;
pub mod sweep;

use crate::motion::Profile;
use std::fmt::Write as _;

/// The motion profile sampled every `dt` seconds (and at the end) as CSV:
/// `t_s, travel_m, velocity_mps, accel_mps2, jerk_mps3` along the travel.
pub fn profile_csv(profile: &Profile, dt: f64) -> String {
    let mut o = String::from("t_s,travel_m,velocity_mps,accel_mps2,jerk_mps3\n");
    let t_end = profile.flight_time();
    let n = (t_end / dt).ceil() as usize;
    for i in 0..=n {
        let t = (i as f64 * dt).min(t_end);
        let k = profile.state(t);
        let _ = writeln!(o, "{t:.6},{:.9},{:.9},{:.9},{:.9}", k.s, k.v, k.a, k.j);
    }
    o
}

/// The phase table of a profile as text.
pub fn profile_table(profile: &Profile) -> String {
    const NAMES: [&str; 7] = [
        "jerk up (j1)",
        "constant acceleration",
        "jerk down (j2)",
        "cruise",
        "jerk down (j3)",
        "constant deceleration",
        "jerk up (j4)",
    ];
    let mut o = String::new();
    let _ = writeln!(
        o,
        "{:<3} {:<22} {:>9} {:>11} {:>10}",
        "#", "phase", "start_s", "duration_s", "jerk_mps3"
    );
    for (i, (p, name)) in profile.phases().iter().zip(NAMES).enumerate() {
        let _ = writeln!(
            o,
            "{:<3} {:<22} {:>9.4} {:>11.4} {:>10.4}",
            i + 1,
            name,
            p.start,
            p.duration,
            p.jerk
        );
    }
    let _ = writeln!(
        o,
        "flight time {:.4} s, peak velocity {:.4} m/s, peak acceleration {:.4} m/s^2, peak deceleration {:.4} m/s^2",
        profile.flight_time(),
        profile.peak_velocity(),
        profile.peak_acceleration(),
        profile.peak_deceleration()
    );
    o
}

/// Column header of every time-series CSV (SI units, z up).
pub const SERIES_HEADER: &str = "t_s,travel_m,span_m,velocity_mps,accel_cmd_mps2,car_accel_mps2,car_accel_vib_mps2,car_disp_dyn_m,tension_sheave_n";

/// Columns added after [`SERIES_HEADER`] when the model has them: the rim displacement (coupled
/// drive), the counterweight-side sheave tension and the traction ratio (with a counterweight).
pub const SERIES_EXTRA_COLUMNS: [&str; 3] = ["rim_disp_m", "tension_cwt_n", "traction_ratio"];

/// A simulated trip as CSV with the columns of [`SERIES_HEADER`], then those of
/// [`SERIES_EXTRA_COLUMNS`] the series has, one row per integration step.
/// Precision: 1 µs, 1 µm, 1 µm/s, 1 µm/s², 1 nm, 1 mN, 1e-9 of the ratio — far below any effect the
/// model resolves.
pub fn series_csv(series: &crate::sim::Series) -> String {
    let extra: Vec<(&str, &[f64], usize)> = [
        (SERIES_EXTRA_COLUMNS[0], &series.rim_disp[..], 12),
        (SERIES_EXTRA_COLUMNS[1], &series.tension_cwt[..], 3),
        (SERIES_EXTRA_COLUMNS[2], &series.traction_ratio[..], 9),
    ]
    .into_iter()
    .filter(|(_, v, _)| !v.is_empty())
    .collect();
    let mut o = String::with_capacity(series.t.len() * (96 + 24 * extra.len()) + 160);
    o.push_str(SERIES_HEADER);
    for (name, _, _) in &extra {
        o.push(',');
        o.push_str(name);
    }
    o.push('\n');
    for i in 0..series.t.len() {
        let _ = write!(
            o,
            "{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.9},{:.3}",
            series.t[i],
            series.travel[i],
            series.span[i],
            series.velocity[i],
            series.accel_cmd[i],
            series.car_accel[i],
            series.car_accel_vib[i],
            series.disp_dyn[i],
            series.tension_sheave[i]
        );
        for (_, v, digits) in &extra {
            let _ = write!(o, ",{:.*}", *digits, v[i]);
        }
        o.push('\n');
    }
    o
}

/// The one-line-per-case summary table printed by `simulate` (and echoed in reports).
pub fn case_table(ev: &crate::assess::Evaluation) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "{:<10} {:>8} {:>7} {:>9} {:>8} {:>8} {:>8} {:>7} {:>8} {:>8} {:>5} {:>7}",
        "case",
        "m/rope",
        "T_s",
        "a_vib_pk",
        "d_dyn_mm",
        "pp_max",
        "pp_A95",
        "a_max",
        "Tmax_kN",
        "Tmin_kN",
        "slack",
        "comfort"
    );
    for c in &ev.cases {
        let ok = c.comfort.checks.iter().all(|k| k.pass);
        let _ = writeln!(
            o,
            "{:<10} {:>8.1} {:>7.3} {:>9.4} {:>8.3} {:>8.4} {:>8.4} {:>7.3} {:>8.3} {:>8.3} {:>5} {:>7}",
            c.label,
            c.per_rope_mass_kg,
            c.flight_time_s,
            c.peak_accel_vib_mps2,
            c.peak_disp_dyn_m * 1e3,
            c.comfort.vibration_pp_max_mps2,
            c.comfort.vibration_pp_a95_mps2,
            c.comfort.accel_max_mps2.max(c.comfort.decel_max_mps2),
            c.max_tension_n * 1e-3,
            c.min_tension_n * 1e-3,
            if c.slack { "YES" } else { "no" },
            if ok { "pass" } else { "FAIL" }
        );
    }
    let s = &ev.safety;
    let _ = writeln!(
        o,
        "safety: S = {:.2} (required {:.2} = max(S_min {:.0}, S_f {:.2}); N_equiv {:.2}, D_t/d {:.1}), dynamic MBL/T_max {:.2}: {}",
        s.factor,
        s.required,
        s.s_min,
        s.s_f,
        s.n_equiv,
        s.d_ratio,
        s.dynamic_factor.unwrap_or(f64::NAN),
        if s.pass { "pass" } else { "FAIL" }
    );
    o
}
