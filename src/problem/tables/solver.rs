//! `[solver]`: the optimiser's settings, the seed of every random choice \[-\] (not negative), the
//! method (`"optimize"`: global search and local refinement, or `"grid"`) and the grid's points per
//! continuous axis \[-\] (2 to 200). A Pareto objective needs the optimize method and a uniform jerk.

use super::objective::Objective;
use crate::problem::defaults::{
    DEFAULT_GRID_POINTS, DEFAULT_SEED, MAX_GRID_POINTS, MIN_GRID_POINTS,
};
use crate::problem::errors::Errs;
use crate::problem::{DesignSpace, JerkMode};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// `\[solver\]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawSolver {
    /// Seed of every random choice of the optimiser [-].
    #[schemars(extend("x-unit" = "-", "minimum" = 0, "default" = DEFAULT_SEED))]
    pub seed: Option<i64>,
    /// "optimize" (global search and local refinement) or "grid" (full grid).
    #[schemars(extend("x-unit" = "-", "default" = "optimize", "enum" = ["optimize", "grid"]))]
    pub method: Option<String>,
    /// Points per continuous axis for the grid method [-].
    #[schemars(extend(
        "x-unit" = "-",
        "minimum" = MIN_GRID_POINTS,
        "maximum" = MAX_GRID_POINTS,
        "default" = DEFAULT_GRID_POINTS
    ))]
    pub grid_points: Option<i64>,
}

/// Optimiser method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum SolverMethod {
    /// Global search (argmin) then clarabel-based local refinement.
    Optimize,
    /// Full grid of the design space.
    Grid,
}

/// Optimiser settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SolverSettings {
    /// Seed of every random choice [-].
    pub seed: u64,
    /// Search method.
    pub method: SolverMethod,
    /// Points per continuous axis for the grid method [-].
    pub grid_points: usize,
}

/// `[solver]`, and the solver and design a Pareto objective needs.
pub(in crate::problem) fn validate_solver(
    e: &mut Errs,
    sv: Option<&RawSolver>,
    objective: Objective,
    design: Option<&DesignSpace>,
) -> SolverSettings {
    let sv = sv.cloned().unwrap_or_default();
    let seed = sv.seed.unwrap_or(DEFAULT_SEED);
    if seed < 0 {
        e.push("solver.seed", format!("{seed}: must not be negative"));
    }
    let method = match sv.method.as_deref().unwrap_or("optimize") {
        "optimize" => SolverMethod::Optimize,
        "grid" => SolverMethod::Grid,
        other => {
            e.push(
                "solver.method",
                format!("\"{other}\": must be \"optimize\" or \"grid\""),
            );
            SolverMethod::Optimize
        }
    };
    let grid_points = sv.grid_points.unwrap_or(DEFAULT_GRID_POINTS);
    if !(MIN_GRID_POINTS..=MAX_GRID_POINTS).contains(&grid_points) {
        e.push(
            "solver.grid_points",
            format!("{grid_points}: must be between {MIN_GRID_POINTS} and {MAX_GRID_POINTS}"),
        );
    }
    if objective == Objective::Pareto {
        // The front's flight-time levels are exact jerk bounds only for a uniform jerk, and the
        // levels are searched, not gridded.
        if method == SolverMethod::Grid {
            e.push(
                "objective.minimize",
                "\"pareto\": needs solver.method = \"optimize\" (the front is searched level by level, not gridded)".to_string(),
            );
        }
        if design.is_some_and(|d| d.jerk_mode == JerkMode::Corners) {
            e.push(
                "objective.minimize",
                "\"pareto\": needs design.jerk_mode = \"uniform\" (the flight time is then a strictly decreasing function of the one jerk)".to_string(),
            );
        }
    }

    SolverSettings {
        seed: seed as u64,
        method,
        grid_points: grid_points as usize,
    }
}

/// The table's numeric keys that may be absent from a file and still be set by `sweep --set`
/// (their defaults apply when absent).
pub const OPTIONAL_NUMERIC: &[&str] = &["solver.seed"];
