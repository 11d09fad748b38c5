//! A parameter sweep's evaluations: the baseline design of a problem evaluated at every point of the
//! grid of one or two swept keys ([`crate::sweep`]: the values written into the file and the whole
//! file validated again), in parallel, after the refusals a sweep gets before anything runs (a key
//! given twice, a case that is not there, the work of the grid over the limit). `report::sweep`
//! writes `sweep.csv`, `sweep.md`, the plots and the shard files from the points.

use super::{estimate_work, evaluate, judge_run, Evaluation, Work, WorkVerdict};
use crate::problem::Case;
use crate::sim::Response;
use crate::sweep::{
    apply_values, check_choice_key, check_key, SetValue, Shard, SweepAxis, PER_ROPE_MASS,
};
use rayon::prelude::*;

/// Why a sweep did not run.
#[derive(Debug, thiserror::Error)]
pub enum SweepRunError {
    /// The request is invalid (the sweep specification, a case label, a swept value, the work).
    #[error("{0}")]
    Input(String),
    /// A simulation failed.
    #[error("{0}")]
    Runtime(String),
}

/// One evaluated point of the sweep.
pub struct SweepPoint {
    /// The key values of this point, in axis order.
    pub values: Vec<f64>,
    /// The key values as printed (the word of a choice axis), in axis order.
    pub labels: Vec<String>,
    /// The evaluation of the baseline design with these values.
    pub evaluation: Evaluation,
    /// The simulated responses, in case order.
    pub responses: Vec<Response>,
}

/// The evaluated points of a sweep (or of one shard of it).
pub struct SweepRun {
    /// The evaluated cases.
    pub cases: Vec<Case>,
    /// Points in the whole grid.
    pub grid_len: usize,
    /// The evaluated points with their grid index, in grid order.
    pub points: Vec<(usize, SweepPoint)>,
}

/// Run a sweep over the product of the axes; `case` restricts the problem to one case label, `shard`
/// to the grid points of one shard (every point is still validated, so each shard refuses a bad sweep
/// alike). `warn` receives the warning on the whole sweep's work, before any point is simulated.
pub fn sweep_points(
    text: &str,
    axes: &[SweepAxis],
    case: Option<&str>,
    shard: Option<Shard>,
    warn: &dyn Fn(&str),
) -> Result<SweepRun, SweepRunError> {
    let input = |e: crate::sweep::SweepError| SweepRunError::Input(e.to_string());
    check_axes(text, axes, shard)?;
    let base = crate::problem::Problem::from_toml_str(text)
        .map_err(|e| SweepRunError::Input(format!("the problem file is invalid:\n{e}")))?;
    let cases = select_cases(&base, case)?;
    // per_rope_mass is meant at the heaviest load fraction evaluated.
    let load_fraction = cases.iter().map(|c| c.load_fraction).fold(0.0, f64::max);
    let grid = grid_of(axes);
    if let Some(s) = shard {
        if s.count > grid.len() {
            return Err(SweepRunError::Input(format!(
                "--shard {}/{}: the grid has {} point(s), so at most {} shards (each shard holds \
                 at least one point)",
                s.index,
                s.count,
                grid.len(),
                grid.len()
            )));
        }
    }
    let build = |vals: &Vec<f64>| {
        let assignments: Vec<(String, SetValue)> = axes
            .iter()
            .zip(vals)
            .map(|(a, &v)| (a.key.clone(), a.value(v)))
            .collect();
        let (mut p, _) = apply_values(text, &assignments, load_fraction).map_err(input)?;
        p.cases = cases.clone();
        if p.baseline.is_none() {
            return Err(SweepRunError::Input(
                "sweep evaluates the [baseline] design: the problem file has none".into(),
            ));
        }
        Ok(p)
    };
    check_cheapest_corner(axes, grid.len(), &base, &build)?;
    let problems = grid.iter().map(build).collect::<Result<Vec<_>, _>>()?;
    check_total_work(&problems, cases.len(), warn)?;
    let selected: Vec<usize> = (0..grid.len())
        .filter(|&k| shard.is_none_or(|s| s.contains(k)))
        .collect();
    let points = selected
        .par_iter()
        .map(|&k| {
            let (p, vals) = (&problems[k], &grid[k]);
            let design = p.baseline.clone().expect("checked above");
            let (evaluation, responses) = evaluate(p, &design, &p.model, &p.comfort)
                .map_err(|e| SweepRunError::Runtime(format!("{vals:?}: simulation failed: {e}")))?;
            Ok((
                k,
                SweepPoint {
                    values: vals.clone(),
                    labels: axes.iter().zip(vals).map(|(a, &v)| a.label(v)).collect(),
                    evaluation,
                    responses,
                },
            ))
        })
        .collect::<Result<Vec<_>, SweepRunError>>()?;
    Ok(SweepRun {
        cases,
        grid_len: grid.len(),
        points,
    })
}

/// The axes refused before anything is built: a key given twice, both frame-mass keys, a key the
/// file does not have, a word or true/false key with `--shard`.
fn check_axes(text: &str, axes: &[SweepAxis], shard: Option<Shard>) -> Result<(), SweepRunError> {
    let input = |e: crate::sweep::SweepError| SweepRunError::Input(e.to_string());
    if let [a, b] = axes {
        if a.key == b.key {
            return Err(SweepRunError::Input(format!(
                "--set {} given twice: a sweep varies each key once; give all its values in one \
                 --set {}=V1,V2,...",
                a.key, a.key
            )));
        }
        let frame = |k: &str| k == PER_ROPE_MASS || k == "baseline.frame_mass";
        if frame(&a.key) && frame(&b.key) {
            return Err(SweepRunError::Input(format!(
                "--set {} and --set {} both set the frame mass ({PER_ROPE_MASS} sets \
                 baseline.frame_mass from the mass per rope): sweep one of them",
                a.key, b.key
            )));
        }
    }
    for a in axes {
        match a.choices {
            Some(_) => check_choice_key(text, &a.key).map_err(input)?,
            None => check_key(text, &a.key).map_err(input)?,
        }
    }
    if shard.is_some() && axes.iter().any(|a| a.choices.is_some()) {
        return Err(SweepRunError::Input(
            "--shard: shard files hold numeric keys only; sweep a word or true/false key without --shard"
                .into(),
        ));
    }
    Ok(())
}

/// The cases a sweep evaluates: every case of the problem, or the one labelled `case`.
fn select_cases(
    base: &crate::problem::Problem,
    case: Option<&str>,
) -> Result<Vec<Case>, SweepRunError> {
    Ok(match case {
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
                return Err(SweepRunError::Input(format!(
                    "--case {label}: not a case of this problem (cases: {})",
                    known.join(", ")
                )));
            }
            found
        }
    })
}

/// The grid points: the product of the axes' values in order, the last axis varying fastest.
fn grid_of(axes: &[SweepAxis]) -> Vec<Vec<f64>> {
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
    grid
}

/// Refuse a sweep whose point count times the work of its cheapest corner is over the limit.
fn check_cheapest_corner(
    axes: &[SweepAxis],
    points: usize,
    base: &crate::problem::Problem,
    build: &dyn Fn(&Vec<f64>) -> Result<crate::problem::Problem, SweepRunError>,
) -> Result<(), SweepRunError> {
    // From the count first: the point count times the work of the grid's cheapest corner (the
    // smallest and largest value of each axis) is a lower bound of the sweep's work wherever a key
    // changes the work monotonically, and costs at most four points to estimate.
    let mut cheapest: Option<Work> = None;
    for m in 0..1usize << axes.len() {
        let corner: Vec<f64> = axes
            .iter()
            .enumerate()
            .map(|(i, a)| {
                let far = (m >> i) & 1 == 1;
                let v = if far {
                    a.values.last()
                } else {
                    a.values.first()
                };
                v.copied().unwrap_or(f64::NAN)
            })
            .collect();
        let p = build(&corner)?;
        let design = p.baseline.as_ref().expect("checked by build");
        let w =
            estimate_work(&p, design, &p.model).map_err(|e| SweepRunError::Input(e.to_string()))?;
        if cheapest.as_ref().is_none_or(|c| w.steps < c.steps) {
            cheapest = Some(w);
        }
    }
    if let Some(w) = &cheapest {
        let what = format!("sweep ({points} points)");
        if let WorkVerdict::Refuse(m) = judge_run(&what, w, points, &base.model) {
            return Err(SweepRunError::Input(format!(
                "{m} (estimated from the point count and the cheapest corner of the grid)"
            )));
        }
    }
    Ok(())
}

/// The work of every point summed: refused over the limit, a warning over the threshold.
fn check_total_work(
    problems: &[crate::problem::Problem],
    cases: usize,
    warn: &dyn Fn(&str),
) -> Result<(), SweepRunError> {
    let mut total = Work {
        steps: 0.0,
        cases,
        duration_s: 0.0,
        time_step_s: f64::INFINITY,
    };
    for p in problems {
        let design = p.baseline.as_ref().expect("checked above");
        let w =
            estimate_work(p, design, &p.model).map_err(|e| SweepRunError::Input(e.to_string()))?;
        total.steps += w.steps;
        total.duration_s = total.duration_s.max(w.duration_s);
        total.time_step_s = total.time_step_s.min(w.time_step_s);
    }
    let what = format!("sweep ({} points)", problems.len());
    match judge_run(&what, &total, 1, &problems[0].model) {
        WorkVerdict::Fine => {}
        WorkVerdict::Warn(m) => warn(&m),
        WorkVerdict::Refuse(m) => return Err(SweepRunError::Input(m)),
    }
    Ok(())
}
