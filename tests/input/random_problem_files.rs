//! Seeded property test: random problem files go through `hoistopt check`, and whatever `check`
//! accepts through `hoistopt simulate`. Nothing may panic or abort: `check` exits 0 or 2,
//! `simulate` 0, 2 or 3, and every number of an accepted run's `simulation.json` is finite. The keys
//! of the counterweight, the coupled drive, `[uncertainty]` and `design.balance` get the same test,
//! where an accepted file must also simulate (exit 0 or 2, never a failure: values no lift can have
//! are refused by `check`).

use crate::hardening::Edit;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};
use std::process::Command;

/// The keys mutated, with the value of the small base problem (a 12 m, 2 m/s trip: fast to run).
const KEYS: &[(&str, &str, f64)] = &[
    ("hoistway", "travel", 12.0),
    ("hoistway", "top_span", 4.0),
    ("hoistway", "pit_loop", 1.0),
    ("car", "cabin_mass", 600.0),
    ("car", "rated_load", 600.0),
    ("drive", "speed", 2.0),
    ("drive", "acceleration", 0.8),
    ("drive", "sheave_diameter", 0.52),
    ("compensation", "mass_ratio", 1.0),
    ("compensation", "tension", 1000.0),
    ("damping", "rope_loss_time", 0.003),
    ("damping", "car", 0.0),
    ("baseline", "frame_mass", 500.0),
    ("baseline", "jerk", 1.0),
    ("model", "time_step", 0.002),
    ("model", "tail", 0.3),
];

/// A problem file with `values` (one per key of [`KEYS`]).
fn problem_text(values: &[f64]) -> String {
    let mut tables: Vec<(&str, Vec<String>)> = Vec::new();
    for ((table, key, _), v) in KEYS.iter().zip(values) {
        let line = format!("{key} = {}", toml_number(*v));
        match tables.iter_mut().find(|t| t.0 == *table) {
            Some(t) => t.1.push(line),
            None => tables.push((table, vec![line])),
        }
    }
    let mut s = String::new();
    for (t, lines) in &tables {
        s += &format!("[{t}]\n{}\n", lines.join("\n"));
        if *t == "baseline" {
            s += "rope_count = 4\nrope = \"8x19S-FC-12\"\n";
        }
        s += "\n";
    }
    s += "[design]\nframe_mass = [300.0, 900.0]\nrope_count = [3, 6]\nropes = [\"8x19S-FC-12\"]\njerk = [0.5, 1.5]\n\n";
    s += "[cases]\nload_fractions = [1.0]\ndirections = [\"up\"]\n";
    s
}

/// TOML spelling of a float (`nan`, `inf` included).
fn toml_number(v: f64) -> String {
    if v.is_nan() {
        "nan".into()
    } else if v.is_infinite() {
        if v > 0.0 { "inf" } else { "-inf" }.into()
    } else {
        format!("{v:?}")
    }
}

/// A mutation: scale by a power of ten, scale by a factor in [0.5, 2], negate, zero or non-finite.
#[derive(Debug, Clone)]
enum Mutation {
    Decades(i32),
    Factor(f64),
    Negate,
    Zero,
    Value(f64),
}

impl Mutation {
    fn apply(&self, base: f64) -> f64 {
        match *self {
            Mutation::Decades(k) => base * 10f64.powi(k),
            Mutation::Factor(f) => base * f,
            Mutation::Negate => -base,
            Mutation::Zero => 0.0,
            Mutation::Value(v) => v,
        }
    }
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        4 => (-12i32..=12).prop_map(Mutation::Decades),
        4 => (0.5f64..2.0).prop_map(Mutation::Factor),
        1 => Just(Mutation::Negate),
        1 => Just(Mutation::Zero),
        1 => prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(1e300)].prop_map(Mutation::Value),
    ]
}

/// One to three keys of [`KEYS`] mutated; the others keep their base values.
fn values() -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec((0..KEYS.len(), mutation()), 1..=3).prop_map(|muts| {
        let mut v: Vec<f64> = KEYS.iter().map(|k| k.2).collect();
        for (i, m) in muts {
            v[i] = m.apply(v[i]);
        }
        v
    })
}

/// Every number in a JSON value (recursively).
fn numbers(v: &serde_json::Value, out: &mut Vec<f64>) {
    match v {
        serde_json::Value::Number(n) => out.push(n.as_f64().unwrap_or(f64::NAN)),
        serde_json::Value::Array(a) => a.iter().for_each(|x| numbers(x, out)),
        serde_json::Value::Object(o) => o.values().for_each(|x| numbers(x, out)),
        _ => {}
    }
}

/// The keys of the counterweight, the coupled drive, `[uncertainty]` and `design.balance`, mutated in
/// [`coupled_text`], with the values of its base problem (the trip of [`KEYS`] on a counterweight and
/// a machine: the seed's machine figures, the usual traction angles).
const COUPLED_KEYS: &[(&str, f64)] = &[
    ("drive.wrap_angle", 180.0),
    ("drive.seat_angle", 30.0),
    ("drive.braking_deceleration", 0.5),
    ("car.travelling_cable", 1.0),
    ("counterweight.balance", 0.45),
    ("counterweight.top_span", 4.0),
    ("machine.inertia", 60.0),
    ("machine.speed_loop", 3.0),
    ("machine.speed_loop_damping", 0.7),
    ("machine.eccentricity", 5.0e-5),
    ("machine.eccentricity_phase", 30.0),
    ("machine.rated_torque", 3500.0),
    ("machine.ripple.order", 6.0),
    ("machine.ripple.amplitude", 0.01),
    ("uncertainty.rope_loss_time", 0.003),
    ("uncertainty.axial_stiffness_factor", 0.9),
    ("design.balance", 0.4),
];

/// The base problem of [`KEYS`] with a counterweight and a machine, `values` one per key of
/// [`COUPLED_KEYS`] (the lists hold the value once, `design.balance` is `[v, v + 0.1]`).
fn coupled_text(values: &[f64]) -> String {
    let base: Vec<f64> = KEYS.iter().map(|k| k.2).collect();
    let v = |i: usize| toml_number(values[i]);
    let text = problem_text(&base).edit(
        "sheave_diameter = 0.52",
        &format!(
            "sheave_diameter = 0.52\ngroove = \"u-undercut\"\ngroove_angle = 95.0\nwrap_angle = {}\nseat_angle = {}\nbraking_deceleration = {}",
            v(0), v(1), v(2)
        ),
    );
    let text = text.edit(
        "rated_load = 600.0",
        &format!("rated_load = 600.0\ntravelling_cable = {}", v(3)),
    );
    let text = text.edit(
        "jerk = [0.5, 1.5]",
        &format!(
            "jerk = [0.5, 1.5]\nbalance = [{}, {}]",
            v(16),
            toml_number(values[16] + 0.1)
        ),
    );
    text + &format!(
        "\n[counterweight]\nbalance = {}\ntop_span = {}\n\n[machine]\ninertia = {}\nspeed_loop = {}\n\
         speed_loop_damping = {}\neccentricity = {}\neccentricity_phase = {}\nrated_torque = {}\n\n\
         [[machine.ripple]]\norder = {}\namplitude = {}\n\n[uncertainty]\nrope_loss_time = [{}]\n\
         axial_stiffness_factor = [{}]\n",
        v(4), v(5), v(6), v(7), v(8), v(9), v(10), v(11), v(12), v(13), v(14), v(15)
    )
}

/// One to three keys of [`COUPLED_KEYS`] mutated.
fn coupled_values() -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec((0..COUPLED_KEYS.len(), mutation()), 1..=3).prop_map(|muts| {
        let mut v: Vec<f64> = COUPLED_KEYS.iter().map(|k| k.1).collect();
        for (i, m) in muts {
            v[i] = m.apply(v[i]);
        }
        v
    })
}

/// `check` then, when it accepts, `simulate` of one problem text: the exit codes the property
/// allows, and every number of an accepted run finite. Returns whether `check` accepted it.
fn check_then_simulate(text: &str) -> Result<bool, TestCaseError> {
    let bin = env!("CARGO_BIN_EXE_hoistopt");
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("p.toml");
    std::fs::write(&file, text).unwrap();
    let check = Command::new(bin).arg("check").arg(&file).output().unwrap();
    let code = check.status.code();
    prop_assert!(
        matches!(code, Some(0) | Some(2)),
        "check exit {code:?}: {}",
        String::from_utf8_lossy(&check.stderr)
    );
    if code != Some(0) {
        return Ok(false);
    }
    let out = dir.path().join("out");
    let sim = Command::new(bin)
        .arg("simulate")
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let code = sim.status.code();
    // A value inside the possible ranges describes a lift: the simulation of it must not fail.
    prop_assert!(
        matches!(code, Some(0) | Some(2)),
        "simulate exit {code:?}: {}\n{text}",
        String::from_utf8_lossy(&sim.stderr)
    );
    if code == Some(0) {
        let doc: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("simulation.json")).unwrap())
                .unwrap();
        let mut xs = Vec::new();
        numbers(&doc["cases"], &mut xs);
        prop_assert!(!xs.is_empty());
        prop_assert!(xs.iter().all(|x| x.is_finite()), "non-finite output");
    }
    Ok(true)
}

#[test]
fn random_coupled_files_with_the_new_keys_are_checked_then_simulated() {
    let config = Config {
        cases: 24,
        failure_persistence: None,
        ..Config::default()
    };
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &[29; 32]);
    let mut runner = TestRunner::new_with_rng(config, rng);
    // The base file itself is valid.
    let base: Vec<f64> = COUPLED_KEYS.iter().map(|k| k.1).collect();
    assert!(check_then_simulate(&coupled_text(&base)).unwrap());
    let accepted = std::sync::atomic::AtomicUsize::new(0);
    runner
        .run(&coupled_values(), |values| {
            if check_then_simulate(&coupled_text(&values))? {
                accepted.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            }
            Ok(())
        })
        .unwrap();
    let n = accepted.load(std::sync::atomic::Ordering::Relaxed);
    assert!(n >= 4, "only {n} of 24 random files passed check");
}

#[test]
fn random_files_are_checked_then_simulated_without_abort() {
    let config = Config {
        cases: 32,
        failure_persistence: None,
        ..Config::default()
    };
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &[13; 32]);
    let mut runner = TestRunner::new_with_rng(config, rng);
    let bin = env!("CARGO_BIN_EXE_hoistopt");
    let accepted = std::sync::atomic::AtomicUsize::new(0);
    runner
        .run(&values(), |values| {
            let dir = tempfile::tempdir().unwrap();
            let file = dir.path().join("p.toml");
            std::fs::write(&file, problem_text(&values)).unwrap();
            let check = Command::new(bin).arg("check").arg(&file).output().unwrap();
            let code = check.status.code();
            prop_assert!(
                matches!(code, Some(0) | Some(2)),
                "check exit {code:?}: {}",
                String::from_utf8_lossy(&check.stderr)
            );
            if code != Some(0) {
                return Ok(());
            }
            accepted.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            let out = dir.path().join("out");
            let sim = Command::new(bin)
                .arg("simulate")
                .arg(&file)
                .arg("--out")
                .arg(&out)
                .output()
                .unwrap();
            let code = sim.status.code();
            prop_assert!(
                matches!(code, Some(0) | Some(2) | Some(3)),
                "simulate exit {code:?}: {}",
                String::from_utf8_lossy(&sim.stderr)
            );
            if code == Some(0) {
                let doc: serde_json::Value = serde_json::from_str(
                    &std::fs::read_to_string(out.join("simulation.json")).unwrap(),
                )
                .unwrap();
                let mut xs = Vec::new();
                numbers(&doc["cases"], &mut xs);
                prop_assert!(!xs.is_empty());
                prop_assert!(xs.iter().all(|x| x.is_finite()), "non-finite output");
            }
            Ok(())
        })
        .unwrap();
    // The generator must reach the simulator, or the property says nothing about it.
    let n = accepted.load(std::sync::atomic::Ordering::Relaxed);
    assert!(n >= 4, "only {n} of 32 random files passed check");
}
