//! `[uncertainty]`: every combination of the listed values is a scenario, every constraint and the
//! objective are the worst over scenario × case, and the report names the governing scenario. The
//! worst-case figures are checked against the same scenarios posed as separate problems (the values
//! written into the file), the physics of the governing scenario against the undamped/damped
//! ordering, and every rule of the table against its error (exit 2, key and rule).

use crate::hardening;
use hardening::*;
use hoistopt::assess::{evaluate, ConstraintId, Evaluation};
use hoistopt::comfort::ComfortSettings;
use hoistopt::problem::Problem;

/// The seed problem reduced to one load case (empty car, up: the case with the largest p-p on the
/// seed baseline) so that every scenario costs one simulation.
fn one_case_seed() -> String {
    let t = set_line(
        &seed_nominal_text(),
        "load_fractions",
        "load_fractions = [0.0]",
    );
    set_line(&t, "directions", "directions = [\"up\"]")
}

fn eval(text: &str) -> Evaluation {
    let p = Problem::from_toml_str(text).unwrap();
    let design = p.baseline.clone().expect("the seed problem has a baseline");
    evaluate(&p, &design, &p.model, &ComfortSettings::default())
        .unwrap()
        .0
}

fn constraint(ev: &Evaluation, name: ConstraintId) -> &hoistopt::assess::Constraint {
    ev.constraints.iter().find(|c| c.name == name).unwrap()
}

/// Relative agreement of two figures that come from identical simulations (same inputs, same
/// arithmetic): equal up to the last bits.
const SAME_RUN_REL: f64 = 1e-12;

fn same(a: f64, b: f64) -> bool {
    (a - b).abs() <= SAME_RUN_REL * a.abs().max(b.abs())
}

#[test]
fn worst_scenario_governs_and_equals_the_separately_simulated_maximum() {
    let factors = [0.85, 1.15];
    let losses = [0.0, 0.005];
    let text = one_case_seed()
        + "\n[uncertainty]\naxial_stiffness_factor = [0.85, 1.15]\nrope_loss_time = [0.0, 0.005]\n";
    let ev = eval(&text);
    // 2 x 2 scenarios, stiffness factor outermost, each simulating the one case.
    assert_eq!(
        ev.scenarios,
        [
            "EA×0.85, loss 0 ms",
            "EA×0.85, loss 5 ms",
            "EA×1.15, loss 0 ms",
            "EA×1.15, loss 5 ms"
        ]
    );
    assert_eq!(ev.cases.len(), 4);

    // Each scenario as its own problem: the seed rope's EA (6.0e6 N) times the factor and the loss
    // time written into the file, no [uncertainty].
    let mut singles = Vec::new();
    for f in factors {
        for eta in losses {
            let t = set_line(
                &one_case_seed(),
                "axial_stiffness",
                &format!("axial_stiffness = {:?}", 6.0e6 * f),
            );
            let t = set_line(&t, "rope_loss_time", &format!("rope_loss_time = {eta:?}"));
            singles.push(eval(&t));
        }
    }
    for name in [
        ConstraintId::VibrationPp,
        ConstraintId::VibrationA95,
        ConstraintId::Acceleration,
        ConstraintId::NoSlack,
    ] {
        let k = constraint(&ev, name);
        let values: Vec<f64> = singles.iter().map(|s| constraint(s, name).value).collect();
        // no_slack is a minimum (smallest tension); the others are maxima.
        let (i, want) = if name == ConstraintId::NoSlack {
            values
                .iter()
                .copied()
                .enumerate()
                .fold((0, f64::INFINITY), |b, x| if x.1 < b.1 { x } else { b })
        } else {
            values
                .iter()
                .copied()
                .enumerate()
                .fold((0, f64::NEG_INFINITY), |b, x| if x.1 > b.1 { x } else { b })
        };
        assert!(
            same(k.value, want),
            "{name}: worst case {} against the separate problems' {values:?}",
            k.value
        );
        assert_eq!(
            k.scenario.as_deref(),
            Some(ev.scenarios[i].as_str()),
            "{name}: governing scenario"
        );
        assert_eq!(
            k.case.as_deref(),
            Some(format!("up-0.00-s{}", i + 1).as_str())
        );
    }
    // The objective (minimize = "vibration") is the worst p-p over scenario x case.
    assert!(same(
        ev.objective,
        constraint(&ev, ConstraintId::VibrationPp).value
    ));

    // Physics: without rope damping the residual vibration is not dissipated, so the undamped
    // scenarios ring more than the 5 ms ones at the same EA (observed on this case: 1.11 against
    // 0.32 m/s^2 at the nominal EA, a factor 3.5). The worst p-p is therefore an undamped scenario.
    let pp = constraint(&ev, ConstraintId::VibrationPp);
    assert!(pp.scenario.as_deref().unwrap().ends_with("loss 0 ms"));
    for (undamped, damped) in [(0, 1), (2, 3)] {
        let (u, d) = (
            ev.cases[undamped].comfort.vibration_pp_max_mps2,
            ev.cases[damped].comfort.vibration_pp_max_mps2,
        );
        // At least 1.2 x: about a third of the observed ratio's excess over 1.
        assert!(u > 1.2 * d, "undamped {u} against damped {d} m/s^2");
    }
}

#[test]
fn a_single_nominal_scenario_reproduces_the_problem_without_uncertainty() {
    // [uncertainty] listing only the file's own loss time (3 ms) is the nominal problem, labelled.
    let plain = eval(&one_case_seed());
    let listed = eval(&(one_case_seed() + "\n[uncertainty]\nrope_loss_time = [0.003]\n"));
    assert!(plain.scenarios.is_empty());
    assert_eq!(listed.scenarios, ["loss 3 ms"]);
    for (a, b) in plain.constraints.iter().zip(&listed.constraints) {
        assert_eq!(a.name, b.name);
        assert_eq!(a.value, b.value, "{}", a.name);
        assert_eq!(a.scenario, None);
    }
    assert_eq!(plain.cases[0].label, "up-0.00");
    assert_eq!(listed.cases[0].label, "up-0.00-s1");
}

#[test]
fn simulate_writes_the_scenarios_and_the_governing_scenario() {
    let dir = tempfile::tempdir().unwrap();
    let text = one_case_seed() + "\n[uncertainty]\neccentricity_phase = [0.0, 180.0]\n";
    let f = write(dir.path(), &text);
    let out = dir.path().join("out");
    let o = run_out("simulate", &f, &out);
    assert_eq!(o.status.code(), Some(0), "{}", text_of(&o));
    assert!(out.join("case-up-0.00-s1.csv").exists());
    assert!(out.join("case-up-0.00-s2.csv").exists());
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("simulation.json")).unwrap())
            .unwrap();
    let scenarios = json["scenarios"].as_array().unwrap();
    assert_eq!(scenarios.len(), 2);
    assert_eq!(scenarios[1]["label"], "ecc 180°");
    assert_eq!(scenarios[1]["eccentricity_phase_deg"], 180.0);
    let pp = json["constraints"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == "vibration_pp")
        .unwrap();
    let gov = pp["governing_scenario"].as_str().unwrap();
    assert!(gov == "ecc 0°" || gov == "ecc 180°", "{gov}");
}

fn text_of(o: &std::process::Output) -> String {
    hardening::text(o)
}

#[test]
fn bad_uncertainty_tables_are_refused_naming_key_and_rule() {
    let seventeen = format!("rope_loss_time = [{}]", vec!["0.001"; 17].join(", "));
    let cases: Vec<(String, &str, &str)> = vec![
        (
            "axial_stiffness_factor = []".into(),
            "uncertainty.axial_stiffness_factor",
            "at least one value",
        ),
        (
            "axial_stiffness_factor = [0.0]".into(),
            "uncertainty.axial_stiffness_factor[0]",
            "in (0, 10]",
        ),
        (
            "axial_stiffness_factor = [1.0, 10.5]".into(),
            "uncertainty.axial_stiffness_factor[1] = 10.5",
            "in (0, 10]",
        ),
        (
            "rope_loss_time = [-0.001]".into(),
            "uncertainty.rope_loss_time[0] = -0.001 s",
            ">= 0",
        ),
        (seventeen, "uncertainty.rope_loss_time", "at most 16"),
        (
            "eccentricity_phase = [nan]".into(),
            "uncertainty.eccentricity_phase[0] = NaN deg",
            "finite",
        ),
        (
            // 5 x 5 x 3 = 75 combinations.
            "axial_stiffness_factor = [0.8, 0.9, 1.0, 1.1, 1.2]\nrope_loss_time = [0.0, 0.001, 0.002, 0.003, 0.004]\neccentricity_phase = [0.0, 120.0, 240.0]".into(),
            "uncertainty",
            "75 scenarios",
        ),
        ("rope_los_time = [0.001]".into(), "rope_los_time", "unknown field"),
    ];
    for (table, key, rule) in cases {
        let dir = tempfile::tempdir().unwrap();
        let f = write(
            dir.path(),
            &(seed_nominal_text() + "\n[uncertainty]\n" + &table + "\n"),
        );
        let o = run(&["check".as_ref(), f.as_os_str()]);
        let out = text_of(&o);
        assert_eq!(o.status.code(), Some(2), "{table}: {out}");
        assert!(out.contains(key) && out.contains(rule), "{table}: {out}");
    }
    // Phases need an eccentricity to act on.
    let dir = tempfile::tempdir().unwrap();
    let t = set_line(&seed_nominal_text(), "eccentricity =", "eccentricity = 0.0");
    let f = write(
        dir.path(),
        &(t + "\n[uncertainty]\neccentricity_phase = [0.0, 90.0]\n"),
    );
    let o = run(&["check".as_ref(), f.as_os_str()]);
    let out = text_of(&o);
    assert_eq!(o.status.code(), Some(2), "{out}");
    assert!(
        out.contains("uncertainty.eccentricity_phase") && out.contains("machine.eccentricity > 0"),
        "{out}"
    );
}

#[test]
fn sweep_plots_and_rows_cover_every_scenario() {
    // Two scenarios of one case, two points: four rows and one vibration plot per scenario x case,
    // named by the scenario-numbered label (the plot of scenario 2 once carried scenario 1's name).
    let dir = tempfile::tempdir().unwrap();
    let text = one_case_seed() + "\n[uncertainty]\nrope_loss_time = [0.0, 0.005]\n";
    let f = write(dir.path(), &text);
    let out = dir.path().join("out");
    let o = run(&[
        "sweep".as_ref(),
        f.as_os_str(),
        "--set".as_ref(),
        "baseline.frame_mass=400,600".as_ref(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text_of(&o));
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(rows.len(), 4, "{csv}");
    assert_eq!(
        rows.iter().filter(|r| r.contains(",up-0.00-s2,")).count(),
        2
    );
    for s in ["s1", "s2"] {
        assert!(out.join(format!("vibration-up-0.00-{s}.svg")).exists());
    }
}

#[test]
fn the_work_estimate_sums_the_scenarios_own_step_rules() {
    // The undamped scenario takes many more steps than a damped one (the simulator's step rule;
    // observed on the seed's four cases: 2.5e5 steps undamped against 6.6e4 at 3 ms, a factor 3.8,
    // asserted above 2); the two-scenario estimate is the sum of the two problems' estimates.
    let est = |text: &str| {
        let p = Problem::from_toml_str(text).unwrap();
        let d = p.baseline.clone().unwrap();
        hoistopt::assess::estimate_work(&p, &d, &p.model).unwrap()
    };
    let both = est(&(one_case_seed() + "\n[uncertainty]\nrope_loss_time = [0.0, 0.005]\n"));
    let single = |eta: f64| {
        est(&set_line(
            &one_case_seed(),
            "rope_loss_time",
            &format!("rope_loss_time = {eta:?}"),
        ))
    };
    let (undamped, damped) = (single(0.0), single(0.005));
    assert_eq!(both.steps, undamped.steps + damped.steps);
    assert_eq!(both.cases, 2);
    assert!(
        undamped.steps > 2.0 * damped.steps,
        "{undamped:?} {damped:?}"
    );
}

#[test]
fn each_scenario_is_its_perturbations_of_the_installation() {
    use hoistopt::assess::rope_system_in;
    use hoistopt::problem::UNCERTAIN_INPUTS;
    // The seed problem has a machine with a runout, so all three inputs may be listed.
    let text = one_case_seed()
        + "\n[uncertainty]\naxial_stiffness_factor = [0.85, 1.15]\nrope_loss_time = [0.001, 0.005]\neccentricity_phase = [0.0, 90.0]\n";
    let p = Problem::from_toml_str(&text).unwrap();
    let base = p.installation();
    let design = p.baseline.clone().unwrap();
    let rope = p.rope(&design.rope).unwrap();
    let scenarios = p.scenarios();
    let installations = p.scenario_installations();
    // 2 x 2 x 2 combinations, the registry's first input outermost and its last innermost.
    assert_eq!(scenarios.len(), 8);
    assert_eq!(scenarios[0].label, "EA×0.85, loss 1 ms, ecc 0°");
    assert_eq!(scenarios[1].label, "EA×0.85, loss 1 ms, ecc 90°");
    assert_eq!(scenarios[2].label, "EA×0.85, loss 5 ms, ecc 0°");
    assert_eq!(scenarios[7].label, "EA×1.15, loss 5 ms, ecc 90°");
    for (k, (s, inst)) in scenarios.iter().zip(&installations).enumerate() {
        let (f, eta, phi) = (
            [0.85, 1.15][k / 4],
            [0.001, 0.005][k / 2 % 2],
            [0.0, 90.0][k % 2],
        );
        // Each listed value is put in its figure of the installation (the phase in radians) ...
        assert_eq!(inst.axial_stiffness_factor, f);
        assert_eq!(inst.rope_loss_time, eta);
        let m = inst.machine.as_ref().unwrap();
        assert_eq!(m.eccentricity_phase, f64::to_radians(phi));
        // ... and nothing else changes: with those three figures put back it is the nominal one.
        let mut back = inst.clone();
        back.axial_stiffness_factor = 1.0;
        back.rope_loss_time = base.rope_loss_time;
        back.machine.as_mut().unwrap().eccentricity_phase =
            base.machine.as_ref().unwrap().eccentricity_phase;
        assert_eq!(back, base, "scenario {}", s.label);
        // The simulator's per-rope system reads them: EA is the catalogue's times the factor (the
        // same product the file's value would give), eta the scenario's loss time.
        let sys = rope_system_in(inst, &p, &design, &p.cases[0]).unwrap();
        assert_eq!(sys.ea, rope.axial_stiffness * f);
        assert_eq!(sys.eta, eta);
    }
    // The registry covers the table: one entry per key of `[uncertainty]`, in the file's order.
    let raw: hoistopt::problem::raw::RawUncertainty = toml::from_str(
        "axial_stiffness_factor = [1.0]\nrope_loss_time = [0.0]\neccentricity_phase = [0.0]",
    )
    .unwrap();
    let keys: Vec<String> = serde_json::to_value(&raw)
        .unwrap()
        .as_object()
        .unwrap()
        .keys()
        .map(|k| format!("uncertainty.{k}"))
        .collect();
    let mut registry: Vec<String> = UNCERTAIN_INPUTS.iter().map(|i| i.key.to_string()).collect();
    registry.sort();
    assert_eq!(keys, registry);
}
