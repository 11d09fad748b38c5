//! End-to-end runs of the `hoistopt` binary in temporary directories: exit codes, messages and files.

use crate::hardening;
use crate::hardening::Edit;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_hoistopt"))
}

fn problem(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("problems")
        .join(name)
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("binary runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn check_accepts_every_shipped_problem() {
    for name in [
        "seed-108m.toml",
        "highrise-300m.toml",
        "midrise-60m.toml",
        "midrise-60m-fast.toml",
        "infeasible-tight.toml",
    ] {
        let o = run(&["check", problem(name).to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(0), "{name}: {}", stderr(&o));
        assert!(stdout(&o).starts_with("valid:"), "{name}: {}", stdout(&o));
    }
}

#[test]
fn check_reports_every_error_and_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    let text = std::fs::read_to_string(problem("seed-108m.toml"))
        .unwrap()
        .edit("travel = 108.0", "travel = -108.0")
        .edit("jerk = [0.3, 1.5]", "jerk = [1.5, 0.3]");
    std::fs::write(&bad, text).unwrap();
    let o = run(&["check", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(err.contains("2 problems"), "{err}");
    assert!(
        err.contains("hoistway.travel = -108 m: must be positive"),
        "{err}"
    );
    assert!(
        err.contains("design.jerk = [1.5, 0.3] m/s^3: lower bound above upper bound"),
        "{err}"
    );

    // The JSON form lists the same errors with their keys, still exit 2.
    let o = run(&["check", bad.to_str().unwrap(), "--json"]);
    assert_eq!(o.status.code(), Some(2));
    let doc: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(doc["valid"], false);
    assert_eq!(doc["errors"][0]["key"], "hoistway.travel");
    assert_eq!(doc["errors"][1]["key"], "design.jerk");
}

#[test]
fn check_of_a_missing_file_exits_2_naming_it() {
    let o = run(&["check", "/nonexistent/problem.toml"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("/nonexistent/problem.toml"));
}

#[test]
fn profile_json_of_the_seed_case_is_the_26_s_trip() {
    let o = run(&[
        "profile",
        problem("seed-108m.toml").to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let doc: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    // Seed paper: 108 m, 6 m/s, 1 m/s^2, 0.5 m/s^3 => T = H/v + v/a + a/j = 18 + 6 + 2 = 26 s.
    let t = doc["flight_time_s"].as_f64().unwrap();
    assert!((t - 26.0).abs() < 1e-9, "{t}");
    assert_eq!(doc["schema_version"], 1);
    assert_eq!(doc["phases"].as_array().unwrap().len(), 7);
    assert!((doc["peak_velocity_mps"].as_f64().unwrap() - 6.0).abs() < 1e-12);
}

#[test]
fn profile_csv_ends_at_the_travel_and_corner_jerks_are_accepted() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("p.csv");
    let o = run(&[
        "profile",
        problem("seed-108m.toml").to_str().unwrap(),
        "--jerk",
        "0.5,1.0,0.8,0.6",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "t_s,travel_m,velocity_mps,accel_mps2,jerk_mps3"
    );
    let last: Vec<f64> = text
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    // Rest-to-rest: the last sample is at the top of the travel (108 m) at rest (CSV printed to 1e-9).
    assert!(
        (last[1] - 108.0).abs() < 1e-8 && last[2].abs() < 1e-8,
        "{last:?}"
    );
}

#[test]
fn bad_jerk_flag_exits_2() {
    let o = run(&[
        "profile",
        problem("seed-108m.toml").to_str().unwrap(),
        "--jerk",
        "0.5,-1,1,1",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("positive"), "{}", stderr(&o));
}

#[test]
fn ropes_lists_the_catalogue_and_the_problem_file_ropes() {
    let o = run(&["ropes"]);
    assert_eq!(o.status.code(), Some(0));
    assert!(stdout(&o).contains("8x19S-FC-13"));
    assert!(stdout(&o).contains("supplier"));
    let o = run(&[
        "ropes",
        problem("seed-108m.toml").to_str().unwrap(),
        "--json",
    ]);
    let doc: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let ids: Vec<&str> = doc["ropes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["id"].as_str().unwrap())
        .collect();
    assert!(ids.contains(&"seed-13") && ids.contains(&"8x19S-IWRC-16"));
}

#[test]
fn check_warns_about_an_undamped_rope_and_an_unreachable_rated_speed() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("short.toml");
    // 10 m of travel cannot reach 4 m/s at 1 m/s^2: even without jerk limits it needs v^2/a = 16 m.
    std::fs::write(
        &f,
        "[hoistway]\ntravel = 10.0\ntop_span = 3.0\n[car]\ncabin_mass = 500.0\nrated_load = 500.0\n\
         [drive]\nspeed = 4.0\nacceleration = 1.0\nsheave_diameter = 0.5\n\
         [design]\nframe_mass = [300.0, 600.0]\nrope_count = [3, 5]\nropes = [\"8x19S-FC-10\"]\njerk = [0.5, 1.0]\n",
    )
    .unwrap();
    let o = run(&["check", f.to_str().unwrap(), "--json"]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "valid, only warned: {}",
        stderr(&o)
    );
    let doc: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let w: Vec<&str> = doc["summary"]["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_str().unwrap())
        .collect();
    assert_eq!(w.len(), 2, "{w:?}");
    assert!(w[0].contains("no damping given"));
    assert!(w[1].contains("too short to reach the rated speed"));
    // The seed problem has damping and reaches 6 m/s: no warning.
    let o = run(&[
        "check",
        problem("seed-108m.toml").to_str().unwrap(),
        "--json",
    ]);
    let doc: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(doc["summary"]["warnings"].as_array().unwrap().len(), 0);
}

#[test]
fn simulate_writes_one_csv_per_case_and_the_summary_json() {
    // The `simulate` contract of docs/outputs.md on the seed problem with every override flag: the four case files with
    // exactly the specified columns, simulation.json with the design, settings and per-case
    // summary, a table line per case on stdout, and no input warning for this damped problem.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sim");
    // The seed's one nominal scenario: four runs, one per case.
    let seed = dir.path().join("seed.toml");
    std::fs::write(&seed, hardening::seed_nominal_text()).unwrap();
    let o = run(&[
        "simulate",
        seed.to_str().unwrap(),
        "--frame-mass",
        "600",
        "--ropes",
        "7",
        "--jerk",
        "0.6",
        "--modes",
        "4",
        "--time-step",
        "0.004",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(!stderr(&o).contains("warning:"), "{}", stderr(&o));
    let table = stdout(&o);
    for label in ["up-0.00", "up-1.00", "down-0.00", "down-1.00"] {
        assert_eq!(
            table.lines().filter(|l| l.starts_with(label)).count(),
            1,
            "{table}"
        );
        let csv = std::fs::read_to_string(out.join(format!("case-{label}.csv"))).unwrap();
        let mut lines = csv.lines();
        // The seed problem has a counterweight and a machine (the coupled drive), so the rim
        // displacement, the counterweight-side tension and the traction ratio follow the nine
        // columns every model has.
        assert_eq!(
            lines.next().unwrap(),
            "t_s,travel_m,span_m,velocity_mps,accel_cmd_mps2,car_accel_mps2,car_accel_vib_mps2,car_disp_dyn_m,tension_sheave_n,rim_disp_m,tension_cwt_n,traction_ratio"
        );
        let rows: Vec<Vec<f64>> = lines
            .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
            .collect();
        // Starts at rest at the first landing, ends at rest at the other after the 2 s tail; the
        // travel is the seed's 108 m (printed to 1e-6 m).
        let (first, last) = (&rows[0], &rows[rows.len() - 1]);
        assert_eq!((first[0], first[1], first[3]), (0.0, 0.0, 0.0));
        assert!((last[1] - 108.0).abs() < 1e-6 && last[3] == 0.0, "{last:?}");
        assert!(last[0] >= 25.666 + 2.0 - 0.004, "{last:?}");
    }
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("simulation.json")).unwrap())
            .unwrap();
    for key in ["schema_version", "tool_version", "design", "model", "cases"] {
        assert!(doc.get(key).is_some(), "{key}");
    }
    assert_eq!(doc["design"]["rope_count"], 7);
    assert_eq!(doc["design"]["frame_mass"], 600.0);
    assert_eq!(doc["model"]["modes"], 4);
    let cases = doc["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 4);
    for c in cases {
        // Per-rope mass (800 kg cabin + 600 kg frame + load fraction x 1000 kg) / 7 ropes; flight
        // time H/v + v/a + a/j = 18 + 6 + 1/0.6 s for a profile that reaches the rated speed.
        let lf = c["load_fraction"].as_f64().unwrap();
        let m = c["per_rope_mass_kg"].as_f64().unwrap();
        assert!((m - (1400.0 + 1000.0 * lf) / 7.0).abs() < 1e-9, "{c}");
        let t = c["flight_time_s"].as_f64().unwrap();
        assert!((t - (24.0 + 1.0 / 0.6)).abs() < 1e-9, "{c}");
        for key in [
            "direction",
            "peak_accel_vib_mps2",
            "peak_disp_dyn_m",
            "max_tension_n",
            "min_tension_n",
            "peak_rim_disp_m",
            "max_tension_cwt_n",
            "min_tension_cwt_n",
            "max_traction_ratio",
        ] {
            assert!(c.get(key).is_some(), "{key} in {c}");
        }
        assert_eq!(c["slack"], false);
        // Traction ratio: larger over smaller sheave tension, at least 1.
        assert!(c["max_traction_ratio"].as_f64().unwrap() >= 1.0);
    }
    assert_eq!(doc["drive"], "coupled");
    for key in ["inertia_kg_m2", "speed_loop_hz", "m_s_kg", "per_case"] {
        assert!(doc["machine"].get(key).is_some(), "machine.{key}");
    }
    // m_s = J / (n R²) = 60 / (7 × 0.32²) kg per rope (docs/model.md 8.1).
    let m_s = doc["machine"]["m_s_kg"].as_f64().unwrap();
    assert!(
        (m_s - 60.0 / (7.0 * 0.32 * 0.32)).abs() < 1e-9 * m_s,
        "{m_s}"
    );
}

#[test]
fn simulate_warns_about_an_undamped_rope() {
    // The warning `check` gives (no damping) also reaches `simulate`'s stderr; the run still
    // succeeds (exit 0): the input is valid, only doubtful. The seed's nominal scenario without its
    // emergency stops: the warning is about `damping.rope_loss_time` alone, and the undamped stops
    // and the loss-time scenarios were 97 % of this run's cost.
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("undamped.toml");
    let text = hardening::without_table(&hardening::seed_nominal_text(), "emergency_stop");
    assert!(text.contains("rope_loss_time = 0.003"));
    let text = text.edit("rope_loss_time = 0.003", "rope_loss_time = 0.0");
    std::fs::write(&f, text).unwrap();
    let out = dir.path().join("sim");
    let o = run(&[
        "simulate",
        f.to_str().unwrap(),
        "--modes",
        "4",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("warning: no damping given"),
        "{}",
        stderr(&o)
    );
    assert!(out.join("simulation.json").exists());
}

#[test]
fn simulate_csvs_are_decimated_unless_full_rate_is_asked() {
    // The CSV contract of docs/outputs.md: by default the case CSVs hold the initial state, then the latest
    // step at most 1 / CSV_RATE_HZ after the last row kept, and the last step, each column to
    // 1e-4 of its range (CSV_RESOLUTION_REL); with --full-rate-csv every step, at the fixed
    // full-rate decimals. Each decimated row is a full-rate row, rounded, and simulation.json
    // (computed from the full-rate signal) is the same file either way.
    use hoistopt::report::{CSV_RATE_HZ, CSV_RESOLUTION_REL};
    let dir = tempfile::tempdir().unwrap();
    let (dec, full) = (dir.path().join("dec"), dir.path().join("full"));
    // The seed's nominal scenario (3 ms loss time): its step (at least 1.4 ms) is over twice the
    // time column's rounding (0.5 ms), so each decimated row's full-rate row is the nearest in
    // time. The 1 ms scenario steps below 1 ms near the short spans, where the nearest printed
    // time is ambiguous.
    let file = dir.path().join("seed.toml");
    std::fs::write(&file, hardening::seed_nominal_text()).unwrap();
    for (out, flag) in [(&dec, None), (&full, Some("--full-rate-csv"))] {
        let mut args = vec![
            "simulate",
            file.to_str().unwrap(),
            "--modes",
            "4",
            "--time-step",
            "0.004",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend(flag);
        let o = run(&args);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    }
    let json = |d: &Path| std::fs::read_to_string(d.join("simulation.json")).unwrap();
    assert_eq!(json(&dec), json(&full));
    let doc: serde_json::Value = serde_json::from_str(&json(&full)).unwrap();
    let parse = |text: &str| -> Vec<Vec<f64>> {
        text.lines()
            .skip(1)
            .map(|r| r.split(',').map(|c| c.parse().unwrap()).collect())
            .collect()
    };
    for case in doc["cases"].as_array().unwrap() {
        let label = case["label"].as_str().unwrap();
        let h = case["time_step_s"].as_f64().unwrap();
        let read = |d: &Path| std::fs::read_to_string(d.join(format!("case-{label}.csv"))).unwrap();
        let (d_text, f_text) = (read(&dec), read(&full));
        assert_eq!(
            d_text.lines().next(),
            f_text.lines().next(),
            "{label}: header"
        );
        let (d_rows, f_rows) = (parse(&d_text), parse(&f_text));
        assert!(h > 0.0, "{label}: step {h}");
        // A decimated cell is within half its resolution (at most 1e-4 of the column's range) of
        // the sample, a full-rate cell within half a unit of its last decimal; the tolerance is the
        // sum, with 0.1 % on the first and a whole unit for the second (the range itself is read
        // from rounded cells), plus 1e-9 of the range for the decimal parsing.
        let columns = f_rows[0].len();
        let range: Vec<f64> = (0..columns)
            .map(|k| {
                let v = f_rows.iter().map(|r| r[k]);
                v.clone().fold(f64::NEG_INFINITY, f64::max) - v.fold(f64::INFINITY, f64::min)
            })
            .collect();
        let full_decimals: Vec<usize> = f_text
            .lines()
            .nth(1)
            .unwrap()
            .split(',')
            .map(|c| c.split_once('.').map_or(0, |(_, f)| f.len()))
            .collect();
        let tol: Vec<f64> = (0..columns)
            .map(|k| {
                0.5 * CSV_RESOLUTION_REL * range[k] * 1.001
                    + 10f64.powi(-(full_decimals[k] as i32))
                    + 1e-9 * range[k]
            })
            .collect();
        let same = |d: &[f64], f: &[f64]| (0..columns).all(|k| (d[k] - f[k]).abs() <= tol[k]);
        // Each decimated row is a full-rate row, in order, from the first (the one nearest in
        // time: the time's rounding, 0.5 ms at 1 ms resolution on a 28 s trip, is below half the
        // step); the row after each kept one would lie more than 1 / CSV_RATE_HZ after it (the
        // latest one is kept), and kept rows are at most 1 / CSV_RATE_HZ apart unless they are
        // neighbours (the printed full-rate times: 1e-6 s slack).
        let gap = 1.0 / CSV_RATE_HZ;
        let mut at = 0;
        assert!(
            same(&d_rows[0], &f_rows[0]),
            "{label}: starts at the initial state"
        );
        assert!(d_rows.len() < f_rows.len() / 2, "{label}: decimated");
        for pair in d_rows.windows(2) {
            let t = pair[1][0];
            let next = (at + 1..f_rows.len())
                .take_while(|&k| f_rows[k][0] <= t + tol[0])
                .min_by(|&a, &b| {
                    (f_rows[a][0] - t)
                        .abs()
                        .total_cmp(&(f_rows[b][0] - t).abs())
                })
                .unwrap();
            assert!(
                same(&pair[1], &f_rows[next]),
                "{label}: row at {}",
                pair[1][0]
            );
            let (t0, t1) = (f_rows[at][0], f_rows[next][0]);
            assert!(
                next == at + 1 || t1 - t0 <= gap + 2e-6,
                "{label}: rows {at}..{next}: {t0} {t1}"
            );
            if next + 1 < f_rows.len() {
                assert!(
                    f_rows[next + 1][0] - t0 > gap - 2e-6,
                    "{label}: row {next} is the latest"
                );
            }
            at = next;
        }
        assert_eq!(at, f_rows.len() - 1, "{label}: ends at the last step");
    }
}
