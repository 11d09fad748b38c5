//! The figures of a recommended design that its report shows beyond the evaluation itself, each
//! computed here once so that the report only writes them: the Campbell diagram of the governing
//! vibration case (docs/model.md §8.9, [`super::campbell`]), the calculation sheet with the
//! simulated peaks ([`super::calculation_sheet`], docs/model.md §11), the cost of mass on the car
//! (two more evaluations at ±[`MASS_STEP_KG`], [`super::mass_cost`]) and the governing ride figure
//! split by excitation ([`super::ride::excitation_shares`], more simulations).

use super::ride::RideExcitation;
use super::{calculation_sheet, mass_cost, sheet_runs, EvalError, Evaluation, MassCost};
use crate::comfort::ComfortSettings;
use crate::problem::Problem;
use crate::sheet::Sheet;
use crate::sim::{Campbell, Response};

/// Frame mass added and removed to price the mass on the car \[kg\].
pub const MASS_STEP_KG: f64 = 100.0;

/// What the report of one recommended design shows besides its evaluation.
pub struct DesignFacts {
    /// The Campbell diagram of the governing vibration case; `None` when its frozen system cannot
    /// be solved.
    pub campbell: Option<Campbell>,
    /// The calculation sheet, with a counterweight.
    pub sheet: Option<Sheet>,
    /// The cost of mass, or why it could not be evaluated.
    pub cost: Result<MassCost, String>,
    /// The governing ride figure split by excitation; `None` when no vibration limit is evaluated.
    pub ride: Result<Option<RideExcitation>, EvalError>,
}

impl DesignFacts {
    /// The facts of the design of `ev` (its evaluation over every run of `problem`, with
    /// `responses` in the order of `ev.cases`; non-empty), analysed with `comfort`.
    pub fn of(
        problem: &Problem,
        ev: &Evaluation,
        responses: &[Response],
        comfort: &ComfortSettings,
    ) -> DesignFacts {
        let gov = super::campbell::governing_vibration_case(ev).unwrap_or(0);
        let campbell = responses
            .get(gov)
            .and_then(|r| super::campbell::campbell_of(problem, r, problem.model.modes));
        let runs = sheet_runs(ev, responses);
        DesignFacts {
            campbell,
            sheet: calculation_sheet(problem, &ev.design, &runs),
            cost: mass_cost(problem, ev, responses, MASS_STEP_KG, comfort)
                .map_err(|e| e.to_string()),
            ride: super::ride::excitation_shares(problem, &ev.design, ev, &problem.model, comfort),
        }
    }
}
