//! `hoistopt solve` end to end: every shipped feasible recommendation, simulated again from scratch,
//! meets every limit; the optimiser agrees with the grid on a small space; the result is
//! deterministic; an infeasible problem exits 1 naming the binding constraints, and its solve from
//! scratch reproduces its shipped recommendation.

use crate::hardening::Edit;
use hoistopt::assess::evaluate;
use hoistopt::comfort::ComfortSettings;
use hoistopt::problem::{Design, Problem};
use hoistopt::rope::standards;
use std::path::{Path, PathBuf};
use std::process::Command;

fn problem_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("problems")
        .join(name)
}

/// Run `solve` into a fresh temp dir; returns (exit code, results.json, dir guard).
fn solve(file: &Path) -> (i32, serde_json::Value, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_hoistopt"))
        .args([
            "solve",
            file.to_str().unwrap(),
            "--out",
            dir.path().to_str().unwrap(),
        ])
        // The report's title-block date (reproducible-build convention): fixed, so that two runs
        // compare byte for byte whatever the day.
        .env("SOURCE_DATE_EPOCH", "0")
        .output()
        .unwrap();
    let code = out.status.code().unwrap();
    let text = std::fs::read_to_string(dir.path().join("results.json")).unwrap_or_else(|_| {
        panic!(
            "no results.json; stderr: {}",
            String::from_utf8_lossy(&out.stderr)
        )
    });
    (code, serde_json::from_str(&text).unwrap(), dir)
}

fn design_of(v: &serde_json::Value) -> Design {
    let j: Vec<f64> = v["jerks"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    Design {
        frame_mass: v["frame_mass"].as_f64().unwrap(),
        rope_count: v["rope_count"].as_u64().unwrap() as u32,
        rope: v["rope"].as_str().unwrap().to_string(),
        jerks: hoistopt::motion::Jerks([j[0], j[1], j[2], j[3]]),
        balance: v["balance"].as_f64(),
    }
}

/// Re-simulate a design from scratch (full settings, no cache) and assert every limit of the problem.
fn assert_meets_every_limit(p: &Problem, d: &Design) {
    let (ev, _) = evaluate(p, d, &p.model, &ComfortSettings::default()).unwrap();
    let lim = &p.limits;
    for c in &ev.cases {
        let m = &c.comfort;
        assert!(
            m.vibration_pp_max_mps2 <= lim.vibration_pp,
            "{}: p-p {}",
            c.label,
            m.vibration_pp_max_mps2
        );
        assert!(
            m.vibration_pp_a95_mps2 <= lim.vibration_a95,
            "{}: A95 {}",
            c.label,
            m.vibration_pp_a95_mps2
        );
        assert!(
            m.accel_max_mps2.max(m.decel_max_mps2) <= lim.acceleration,
            "{}: accel",
            c.label
        );
        assert!(
            !c.slack && c.min_tension_n > 0.0 && c.min_car_tension_n > 0.0,
            "{}: slack",
            c.label
        );
    }
    let rope = p.rope(&d.rope).unwrap();
    let s = standards::safety_factor(&p.rope_safety(), rope, d.rope_count, d.frame_mass);
    let req = standards::requirement(&p.rope_safety(), rope, d.rope_count);
    assert!(s >= req.required, "S {s} < required {}", req.required);
    assert!(req.d_ratio >= standards::MIN_D_RATIO && d.rope_count >= 2);
    if let Some(ft) = lim.flight_time {
        assert!(ev.flight_time_s <= ft);
    }
    assert!(ev.feasible);
}

#[test]
fn every_shipped_feasible_recommendation_meets_every_limit() {
    // A full solve of these takes 30 s to 2 min on two cores (docs/performance.md); their shipped
    // results.json files are what that solve writes (the reports are regenerated from the problems,
    // and the infeasible-tight test below checks that a solve reproduces its shipped recommendation),
    // so each recommendation is re-simulated from scratch here instead.
    for name in [
        "seed-108m",
        "midrise-60m",
        "midrise-60m-fast",
        "highrise-300m",
    ] {
        let path = problem_path(&format!("{name}.toml"));
        let res = shipped_results(name);
        assert_eq!(res["status"], "feasible", "{name}");
        assert_recommendation_meets_every_limit(&path, &res);
    }
}

/// The shipped `reports/<name>/results.json`.
fn shipped_results(name: &str) -> serde_json::Value {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("reports")
        .join(name)
        .join("results.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The recommendation of `res` re-simulated against every limit of the problem at `path`, and every
/// candidate's frame within its exact safety bound.
fn assert_recommendation_meets_every_limit(path: &Path, res: &serde_json::Value) {
    let p = Problem::from_toml_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let d = design_of(&res["recommended"]["design"]);
    assert_meets_every_limit(&p, &d);
    // The safety bound is exact: no candidate's frame exceeds the largest admissible frame mass.
    for c in res["candidates"].as_array().unwrap() {
        if let Some(fm) = c["design"]["frame_mass"].as_f64() {
            assert!(
                fm <= c["max_frame_mass_kg"].as_f64().unwrap(),
                "{}: {c}",
                path.display()
            );
        }
    }
}

#[test]
fn optimiser_is_within_one_percent_of_the_grid_on_a_small_space() {
    // One rope and count, a narrow frame range: the jerk axis (oscillatory objective) decides. The
    // range lies inside the frame window of 6 x seed-13 at the seed's 1.0 m/s^2 braking: traction
    // minimum 678 kg (braking-loaded-down), safety maximum 1438 kg (the shipped seed report's
    // candidates, `frame_window`).
    let text = rigid_nominal(&std::fs::read_to_string(problem_path("seed-108m.toml")).unwrap())
        .edit("rope_count = [4, 8]", "rope_count = [6, 6]")
        .edit(
            "ropes = [\"seed-13\", \"8x19S-FC-12\", \"8x19S-FC-13\"]",
            "ropes = [\"seed-13\"]",
        )
        .edit(
            "frame_mass = [300.0, 1500.0]",
            "frame_mass = [700.0, 800.0]",
        )
        .edit("directions = [\"up\", \"down\"]", "directions = [\"up\"]")
        .edit("load_fractions = [0.0, 1.0]", "load_fractions = [1.0]");
    let dir = tempfile::tempdir().unwrap();
    let opt = dir.path().join("small.toml");
    std::fs::write(&opt, &text).unwrap();
    let grid = dir.path().join("small-grid.toml");
    std::fs::write(
        &grid,
        text.edit("seed = 1", "seed = 1\nmethod = \"grid\"\ngrid_points = 13"),
    )
    .unwrap();
    let (c1, r_opt, _d1) = solve(&opt);
    let (c2, r_grid, _d2) = solve(&grid);
    assert_eq!((c1, c2), (0, 0));
    let f_opt = r_opt["recommended"]["objective"].as_f64().unwrap();
    let f_grid = r_grid["recommended"]["objective"].as_f64().unwrap();
    // The optimiser's accuracy requirement: within 1 % of the grid's best objective (or better).
    assert!(f_opt <= f_grid * 1.01, "optimiser {f_opt} vs grid {f_grid}");
}

#[test]
fn an_infeasible_problem_exits_1_reproduces_its_shipped_recommendation_and_reruns_byte_identical() {
    // One pair of solves of infeasible-tight serves three facts: the same seed gives the same files
    // byte for byte, an infeasible design space is a result (exit 1, the violated constraints), and
    // the search from scratch reproduces the shipped recommendation. The last is the one proof that a
    // solve reproduces a shipped report (reports/ are written by this solve; the same input gives the
    // same files, so a difference means a stale report or lost determinism). infeasible-tight is the
    // cheapest shipped problem for it (one rope type, two counts, one load case, rigid sheave: about
    // 4 s against 30 s for the seed), and its recommendation is a real search result (the frame mass
    // and jerk found by the optimiser over a continuous range, the least violation of the limits).
    let path = problem_path("infeasible-tight.toml");
    let (code, res, d1) = solve(&path);
    let (_, _, d2) = solve(&path);
    let shipped = shipped_results("infeasible-tight");
    assert_eq!(
        res["recommended"]["design"], shipped["recommended"]["design"],
        "the recommendation differs from reports/infeasible-tight/results.json"
    );
    for f in [
        "results.json",
        "report.md",
        "report.html",
        "case-up-1.00.csv",
    ] {
        let a = std::fs::read(d1.path().join(f)).unwrap();
        let b = std::fs::read(d2.path().join(f)).unwrap();
        assert!(a == b, "{f} differs between two runs");
    }
    assert_eq!(code, 1);
    assert_eq!(res["status"], "infeasible");
    let failed: Vec<&str> = res["constraints"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["pass"] == false)
        .map(|c| c["name"].as_str().unwrap())
        .collect();
    // The file asks for a 24.5 s trip (below the 24.67 s minimum at the largest jerk) and a
    // 0.02 m/s^2 ride: both must be reported as violated.
    assert!(failed.contains(&"flight_time"), "{failed:?}");
    assert!(failed.contains(&"vibration_pp"), "{failed:?}");
    let md = std::fs::read_to_string(d1.path().join("report.md")).unwrap();
    assert!(md.contains("No design in the design space meets every constraint"));
    assert!(md.contains("flight_time"));
}

#[test]
fn corner_jerks_never_do_worse_than_one_jerk() {
    // The corner-jerk space contains the uniform-jerk space (j1 = j2 = j3 = j4), and the corner search
    // is warm-started at the uniform optimum: its objective can only be equal or lower. One rope and
    // count: the property holds per combination; four modes instead of eight: it holds for any
    // objective function, so the model's resolution does not enter it.
    let base = rigid_nominal(&std::fs::read_to_string(problem_path("seed-108m.toml")).unwrap())
        .edit(
            "ropes = [\"seed-13\", \"8x19S-FC-12\", \"8x19S-FC-13\"]",
            "ropes = [\"seed-13\"]",
        )
        .edit("rope_count = [4, 8]", "rope_count = [8, 8]")
        .edit("directions = [\"up\", \"down\"]", "directions = [\"up\"]")
        .edit("load_fractions = [0.0, 1.0]", "load_fractions = [1.0]")
        .edit("modes = 8", "modes = 4");
    let dir = tempfile::tempdir().unwrap();
    let uniform = dir.path().join("uniform.toml");
    let corners = dir.path().join("corners.toml");
    std::fs::write(&uniform, &base).unwrap();
    std::fs::write(
        &corners,
        base.edit("jerk_mode = \"uniform\"", "jerk_mode = \"corners\""),
    )
    .unwrap();
    let (c1, r_u, _d1) = solve(&uniform);
    let (c2, r_c, _d2) = solve(&corners);
    assert_eq!((c1, c2), (0, 0));
    let f_u = r_u["recommended"]["objective"].as_f64().unwrap();
    let f_c = r_c["recommended"]["objective"].as_f64().unwrap();
    assert!(f_c <= f_u, "corners {f_c} worse than uniform {f_u}");
}

/// The problem text without its `[machine]` table (and ripple harmonics): the rigid sheave, and
/// without its `[uncertainty]` table: the one nominal scenario. The optimiser's properties tested
/// with it (grid agreement, corner jerks) are about the search over one objective function and do not
/// depend on the drive model or on how many scenarios enter it; the rigid sheave costs about a tenth
/// of the coupled drive per trip (benchmarks), and the seed's two loss-time scenarios are each a
/// simulation of every case.
fn rigid_nominal(text: &str) -> String {
    crate::hardening::without_table(&without_machine(text), "uncertainty")
}

/// The problem text without its `[machine]` table (and ripple harmonics, and the emergency stop
/// that needs the machine's inertia).
fn without_machine(text: &str) -> String {
    let start = text
        .find("\n[machine]")
        .expect("the problem text has a [machine] table");
    let end = start
        + text[start..]
            .find("\n[damping]")
            .expect("[damping] follows [machine] in the problem text");
    format!("{}{}", &text[..start], &text[end..])
}

#[test]
fn a_design_on_a_comfort_limit_stays_feasible_in_the_final_run() {
    // Shortest flight with the analyser p-p limit at 0.12 m/s² on the mid-rise problem, one rope and
    // count, frame fixed at 300 kg: simulated, the worst p-p is 0.065 m/s² at jerk 0.4 m/s³ and
    // 0.227–0.253 at 1.0–1.2, so the fastest admissible profile lies on the limit. The search keeps
    // `SEARCH_COMFORT_MARGIN_REL` (2e-3 relative) from comfort limits, about 3 × the 2–6e-4 by which
    // its analysis rate differs from the final run's (docs/checks.md): the recommendation simulated again at
    // the report's settings must meet every limit, with `vibration_pp` within 1 % of its limit.
    // Without the emergency stops (and the `[machine]` inertia only they use): the fact is about the
    // trips' ride, which the stops do not enter, and the stops are most of this problem's cost.
    let limit = 0.12;
    let mut text = crate::hardening::without_table(
        &crate::hardening::without_table(
            &std::fs::read_to_string(problem_path("midrise-60m.toml")).unwrap(),
            "emergency_stop",
        ),
        "machine",
    );
    for (from, to) in [
        ("minimize = \"moving_mass\"", "minimize = \"flight_time\""),
        ("vibration_pp = 0.30", "vibration_pp = 0.12"),
        (
            "frame_mass = [300.0, 1000.0]",
            "frame_mass = [300.0, 300.0]",
        ),
        ("rope_count = [3, 6]", "rope_count = [6, 6]"),
        (
            "ropes = [\"8x19S-FC-10\", \"8x19S-FC-11\", \"8x19S-FC-12\"]",
            "ropes = [\"8x19S-FC-10\"]",
        ),
    ] {
        assert!(text.contains(from), "midrise-60m.toml no longer has {from}");
        text = text.replace(from, to);
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("comfort-limit.toml");
    std::fs::write(&path, &text).unwrap();
    let (code, res, _out) = solve(&path);
    assert_eq!(code, 0, "a feasible recommendation");
    let p = Problem::from_toml_str(&text).unwrap();
    let d = design_of(&res["recommended"]["design"]);
    assert_meets_every_limit(&p, &d);
    let (ev, _) = evaluate(&p, &d, &p.model, &ComfortSettings::default()).unwrap();
    let worst = ev
        .cases
        .iter()
        .map(|c| c.comfort.vibration_pp_max_mps2)
        .fold(0.0, f64::max);
    assert!(
        worst >= 0.99 * limit && worst <= limit,
        "worst p-p {worst} against the limit {limit}: the optimum should lie on it"
    );
}
