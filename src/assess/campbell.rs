//! The Campbell diagram of a simulated case: the natural frequencies of its frozen system (car side,
//! counterweight side and drive as simulated; spans fixed at each car position, v = a = 0, no
//! damping) along the travel against the sheave's excitation lines (docs/model.md §8.9,
//! [`crate::sim::modes::campbell`]), and the case whose diagram the outputs show: the one
//! with the largest constant-region p-p vibration.

/// Index of the case with the largest constant-region p-p vibration (the first of equals); `None`
/// without cases.
pub fn governing_vibration_case(ev: &crate::assess::Evaluation) -> Option<usize> {
    let mut best: Option<usize> = None;
    for (i, c) in ev.cases.iter().enumerate() {
        if best.is_none_or(|b| {
            c.comfort.vibration_pp_max_mps2 > ev.cases[b].comfort.vibration_pp_max_mps2
        }) {
            best = Some(i);
        }
    }
    best
}

/// The Campbell diagram of a simulated case (its car side, counterweight side and drive as
/// simulated, [`crate::sim::modes::campbell`]) at [`crate::sim::modes::CAMPBELL_POSITIONS`] car
/// positions over the travel, with `modes` Galerkin modes per span, the rated speed and the
/// sheave diameter of `problem.drive`. `None` if the frozen system cannot be solved (a mass matrix
/// that is not positive definite; not reached by a validated problem).
pub fn campbell_of(
    problem: &crate::problem::Problem,
    r: &crate::sim::Response,
    modes: usize,
) -> Option<crate::sim::Campbell> {
    use crate::sim::modes::{campbell, travel_positions, CAMPBELL_POSITIONS};
    let model = crate::sim::Model {
        car: r.system.clone(),
        cwt: r.counterweight.clone(),
        drive: r.drive.clone(),
    };
    campbell(
        &crate::sim::ModeCache::new(),
        &model,
        modes,
        &travel_positions(problem.hoistway.travel, CAMPBELL_POSITIONS),
        problem
            .installation()
            .sheave_rotation_hz(problem.drive.speed),
    )
    .ok()
}
