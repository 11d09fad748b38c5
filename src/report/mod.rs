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

/// A simulated trip as CSV with the columns of [`SERIES_HEADER`], one row per integration step.
/// Precision: 1 µs, 1 µm, 1 µm/s, 1 µm/s², 1 nm, 1 mN — far below any effect the model resolves.
pub fn series_csv(series: &crate::sim::Series) -> String {
    let mut o = String::with_capacity(series.t.len() * 96 + 128);
    o.push_str(SERIES_HEADER);
    o.push('\n');
    for i in 0..series.t.len() {
        let _ = writeln!(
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
