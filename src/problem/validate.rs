//! Raw TOML mirror → validated [`Problem`]. Every failure is collected (not just the first), each with
//! its key path, value, unit and rule.

pub use super::defaults::*;
use super::errors::*;
use super::raw::*;
use super::tables::car::validate_car;
use super::tables::cases::validate_cases;
use super::tables::comfort::validate_comfort;
use super::tables::compensation::validate_compensation;
use super::tables::counterweight::validate_counterweight;
use super::tables::damping::validate_damping;
use super::tables::design::{validate_baseline, validate_design};
use super::tables::drive::validate_drive;
use super::tables::hoistway::validate_hoistway;
use super::tables::limits::validate_limits;
use super::tables::machine::validate_machine_and_stop;
use super::tables::model::validate_model;
use super::tables::objective::{validate_objective, validate_pareto_against};
use super::tables::ropes::{validate_ropes, KnownRopes};
use super::tables::solver::validate_solver;
use super::*;
use std::collections::HashSet;

use super::tables::uncertainty::validate_uncertainty;
/// Validate the raw mirror into a [`Problem`], or return every field error found.
pub fn validate(raw: RawProblem) -> Result<Problem, ProblemError> {
    let mut e = Errs(Vec::new());

    // [hoistway]
    let (hoistway, travel) = validate_hoistway(&mut e, raw.hoistway.as_ref());

    // [car]
    let car = validate_car(&mut e, raw.car.as_ref());

    // [drive]
    let has_counterweight = raw.counterweight.is_some();
    let drive = validate_drive(&mut e, raw.drive.as_ref(), has_counterweight);

    // [compensation], [counterweight], [damping]
    let compensation = validate_compensation(&mut e, raw.compensation.as_ref());
    let counterweight = raw
        .counterweight
        .as_ref()
        .and_then(|c| validate_counterweight(&mut e, c));
    let damping = validate_damping(&mut e, raw.damping.as_ref());

    // [[rope]]
    let (catalogue, broken_ropes) = validate_ropes(&mut e, &raw.rope);

    // [design]
    let known = KnownRopes {
        catalogue: &catalogue,
        broken: &broken_ropes,
    };
    let design = validate_design(
        &mut e,
        raw.design.as_ref(),
        &known,
        raw.counterweight.as_ref(),
    );

    // [baseline]
    let baseline = raw
        .baseline
        .as_ref()
        .and_then(|b| validate_baseline(&mut e, b, &known));

    // [cases]
    let cases = validate_cases(&mut e, raw.cases.as_ref());

    // [limits]
    let limits = validate_limits(&mut e, raw.limits.as_ref(), has_counterweight);

    // [objective]
    let objective = validate_objective(&mut e, raw.objective.as_ref());
    let pareto_against = validate_pareto_against(&mut e, raw.objective.as_ref(), objective);

    // [machine] and [emergency_stop]
    let (machine, emergency_stop) = validate_machine_and_stop(
        &mut e,
        raw.machine.as_ref(),
        raw.emergency_stop.as_ref(),
        has_counterweight,
        travel,
    );

    // [uncertainty]
    let eccentric = machine.as_ref().is_some_and(|m| m.eccentricity > 0.0);
    let uncertainty = raw
        .uncertainty
        .as_ref()
        .and_then(|u| validate_uncertainty(&mut e, u, eccentric, plausible::hint));

    // [model]
    let model = validate_model(&mut e, raw.model.as_ref());

    // [comfort]
    let comfort = validate_comfort(&mut e, raw.comfort.as_ref());

    // [solver]
    let solver = validate_solver(&mut e, raw.solver.as_ref(), objective, design.as_ref());

    // The plausibility ranges of every value the file gives, beside the rules above: a file with
    // four mistakes lists four, whichever rule each breaks. A key another rule refused is not
    // screened again.
    let refused: HashSet<String> = e.0.iter().map(|f| f.key.clone()).collect();
    let skip = |key: &str| {
        let base = key.split('[').next().unwrap_or(key);
        refused.contains(key) || refused.contains(base)
    };
    let (implausible, warnings) = plausible::screen(&raw, &skip);
    e.0.extend(implausible);
    if !e.0.is_empty() {
        return Err(ProblemError::Invalid(condense(e.0)));
    }
    // All `req` keys are present here (otherwise an error was recorded).
    let problem = Problem {
        title: raw.title.clone(),
        project: raw.project.clone(),
        revision: raw.revision.clone(),
        engineer: raw.engineer.clone(),
        hoistway,
        car,
        drive,
        compensation,
        counterweight,
        damping,
        catalogue,
        design: design.expect("design validated"),
        baseline,
        cases,
        limits,
        objective,
        pareto_against,
        model,
        comfort,
        solver,
        machine,
        emergency_stop,
        uncertainty,
        warnings: condense(warnings),
    };
    Ok(problem)
}
