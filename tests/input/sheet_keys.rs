//! The calculation sheet's problem key `limits.groove_pressure`: parsed, refused with the key named
//! when it is not a boolean, and as a constraint it enters the evaluation, while reported only it
//! is a warning of the recommendation when exceeded.

use crate::hardening::Edit;
use hoistopt::assess::{evaluate, warnings, ConstraintId};
use hoistopt::problem::{Problem, ProblemError};

fn seed_text() -> String {
    crate::hardening::seed_text()
}

fn with_limit(line: &str) -> String {
    seed_text().edit_once("[limits]\n", &format!("[limits]\n{line}\n"))
}

#[test]
fn groove_pressure_key_parses_and_defaults_to_reported_only() {
    let p = Problem::from_toml_str(&seed_text()).unwrap();
    assert!(!p.limits.groove_pressure);
    let p = Problem::from_toml_str(&with_limit("groove_pressure = true")).unwrap();
    assert!(p.limits.groove_pressure);
    match Problem::from_toml_str(&with_limit("groove_pressure = \"yes\"")) {
        Err(ProblemError::Syntax(m)) => assert!(m.contains("groove_pressure"), "{m}"),
        Err(ProblemError::Invalid(v)) => {
            assert!(v.iter().any(|e| e.key.contains("groove_pressure")), "{v:?}")
        }
        Ok(_) => panic!("a string for limits.groove_pressure was accepted"),
    }
}

#[test]
fn groove_pressure_is_a_constraint_or_a_warning() {
    // The seed baseline: 6.42 N/mm² against 5.21 N/mm² at 6 m/s (tests/reference/sheet.rs): exceeded.
    let mut p = Problem::from_toml_str(&seed_text()).unwrap();
    p.uncertainty = None;
    p.cases.truncate(1);
    let b = p.baseline.clone().unwrap();
    let (ev, _) = evaluate(&p, &b, &p.model, &Default::default()).unwrap();
    assert!(ev
        .constraints
        .iter()
        .all(|c| c.name != ConstraintId::GroovePressure));
    let w = warnings(&p, &ev);
    let g = w
        .iter()
        .find(|w| w.check == "groove_pressure")
        .expect("warned");
    assert!(
        (g.value - 6.416).abs() < 0.01 && (g.limit - 5.214).abs() < 0.01,
        "{g:?}"
    );
    assert_eq!(g.constraint_key, "limits.groove_pressure");

    p.limits.groove_pressure = true;
    let (ev, _) = evaluate(&p, &b, &p.model, &Default::default()).unwrap();
    let c = ev
        .constraints
        .iter()
        .find(|c| c.name == ConstraintId::GroovePressure)
        .expect("constraint");
    assert!(!c.pass && !ev.feasible);
    assert!((c.margin - (5.214 - 6.416)).abs() < 0.01, "{c:?}");
    assert!(warnings(&p, &ev)
        .iter()
        .all(|w| w.check != "groove_pressure"));
}
