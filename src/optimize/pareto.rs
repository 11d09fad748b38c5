//! Pareto front of worst-case vibration against flight time or moving mass
//! (`objective.minimize = "pareto"`, `objective.pareto_against`).
//!
//! # Against moving mass
//! With `pareto_against = "moving_mass"` the second objective is the moving mass `M` of
//! `assess::moving_mass` (frame + hoist ropes + compensation). Within one (rope, count) combination
//! it is the frame mass plus a constant (the ropes), linear with slope 1, so `M(x) <= m` is exactly
//! the bound `frame_mass <= m - M_ropes` of that combination ([`LevelBound::FrameAtMost`]); the
//! ladder, warm starts, gap filling, final runs and knee below are the same with the level read as a
//! mass \[kg\] instead of a trip time \[s\], and the levels span the moving masses of the chosen
//! combinations' frame-mass ranges, searched from the heaviest (loosest) level down.
//!
//! # Problem
//! Two objectives, both minimised over the feasible designs (every limit of the problem held, in every
//! scenario and load case): the flight time `T` and the worst-case peak-to-peak vibration `V`
//! (worst over scenario × case). A design is on the front when no other feasible design has both a
//! shorter-or-equal trip and a lower-or-equal vibration, one of them strictly.
//!
//! # Method: epsilon constraint on the flight time
//! With a uniform jerk the trip time depends on the jerk alone and falls strictly with it (the motion
//! profile, `crate::motion`), so `T(x) <= t` is exactly the bound `jerk >= j(t)` (bisection on the
//! monotone trip time, as `solve` does for `limits.flight_time`). The front is traced as a ladder of
//! single-objective problems ([`front_stage`]): for each flight-time level `t_k`,
//! `min V(x)` subject to every limit and `jerk >= j(t_k)`, solved by the ordinary search of this crate
//! (`super::search`: Latin hypercube, box corners, axis scans, Nelder–Mead, SQP) with a smaller budget
//! per level ([`level_settings`]). Every level optimum is a weakly Pareto-optimal design; the
//! non-dominated filter ([`non_dominated`]) keeps the strictly non-dominated ones (Miettinen 1999,
//! *Nonlinear Multiobjective Optimization*, §4.1: the epsilon-constraint method reaches every Pareto
//! optimum, convex part of the front or not, which a weighted sum does not).
//!
//! - **Reuse**: each level searches through the combination's memo of simulated points shared with the
//!   rest of `solve`, and is warm-started (`SearchSettings::initial`) with the best optimum found so far
//!   that meets the level (replayed from the memo at no cost, so a tighter level never ends worse than
//!   a looser level's optimum it admits: the level optima are monotone by construction), the
//!   combination's ordinary optimum when it meets the level, and the optimum of the nearest looser
//!   level, which the search clamps onto the new jerk bound (one new point next to the neighbour's
//!   optimum). The box corners at the largest jerk are the same at every level and replay from the
//!   memo too.
//! - **Budget**: a level gets about a sixth of an ordinary combination's evaluations
//!   ([`level_settings`], at most 18), so the stage costs about 3.5 ordinary searches of its
//!   combinations: on `problems/midrise-60m-pareto.toml` 520 designs for 16 levels × 2 combinations,
//!   against 153 for the ordinary search of the same two.
//! - **Ladder and spread**: [`PARETO_LEVELS`] levels equally spaced in flight time from the fastest
//!   trip of the design space (`design.jerk`'s upper bound) to the slowest admissible one (its lower
//!   bound, raised by `limits.flight_time`), searched from the slowest to the fastest so that each
//!   level starts next to its neighbour's optimum. Then the largest gap between neighbours of the
//!   front, measured in coordinates normalised by the front's ranges, is filled by a level at the
//!   mid flight time of the gap, until the front has [`PARETO_TARGET_POINTS`] points or
//!   [`PARETO_MAX_LEVELS`] levels have run. A gap with a searched level strictly inside it is a true
//!   step of the front (that level's optimum was the gap's faster end) and is not tried again.
//! - **Combinations**: the front is searched over the [`PARETO_COMBINATIONS`] best (rope, count)
//!   combinations of the ordinary vibration search (the others are far from the low-vibration end of
//!   the front and the 60 s budget of a shipped problem does not afford them); the report says so.
//! - **Knee** ([`knee`]): the point of largest distance to the chord through the front's two ends, in
//!   coordinates normalised by the front's ranges (Das 1999, "On characterizing the knee of the Pareto
//!   curve based on normal-boundary intersection", Struct. Optim. 18; Branke et al. 2004, "Finding knees
//!   in multi-objective optimization", PPSN VIII). It is where trading trip time for smoothness stops
//!   paying: the report gives the average slope of the front on each side of it.
//!
//! The recommended design (the knee) is evaluated again from scratch at the report's settings and goes
//! through the same constraint table as any recommendation; so is every point of the front, and a point
//! that fails a limit there or is dominated after the final runs is dropped from the front.

use rayon::prelude::*;
use serde::Serialize;
use std::collections::BTreeSet;

use crate::assess::Evaluation;
use crate::problem::{Design, ParetoAgainst};

use super::axes::{FRAME, JERK};
use super::explain::KneeReason;
use super::{search, Bounds, Combination, Evaluator, OptimizeError, SearchResult, SearchSettings};

/// Flight-time levels of the initial ladder, ends included [-]: 14 levels give 13 equal steps, so a
/// front whose every level gives its own point reaches the 12-point minimum before gap filling.
pub const PARETO_LEVELS: usize = 14;
/// Front size at which gap filling stops [-] (above the 12 points a front must have, so that a point
/// lost to the final runs' re-check still leaves 12).
pub const PARETO_TARGET_POINTS: usize = 15;
/// Largest number of levels searched in all (initial ladder plus gap filling) [-]: bounds the stage's
/// cost at 1.5 times the initial ladder's.
pub const PARETO_MAX_LEVELS: usize = 21;
/// Combinations whose fronts are traced: the best of the ordinary vibration ranking [-].
pub const PARETO_COMBINATIONS: usize = 2;
/// Relative difference below which two flight times or vibrations count as equal when levels are
/// compared (far below the search's tolerance of 1e-4 of an axis) [-].
const SAME_REL_TOL: f64 = 1e-9;

/// Settings of one level's search: the solve's settings with about a sixth of an ordinary
/// combination's budget, since the warm starts already sit near the level's optimum: 3 sample points,
/// the 4 box corners (the two on the jerk bound are where a level's optimum usually sits, the two at
/// the largest jerk are the same at every level and replay from the memo), a 5-point scan of the frame
/// mass (which tunes the natural frequency against the jerk phases) through the best point, one
/// Nelder–Mead start of 4 iterations and 3 SQP iterations, at most 18 evaluations.
pub fn level_settings(base: &SearchSettings, initial: Vec<Vec<f64>>) -> SearchSettings {
    SearchSettings {
        particles: 3,
        corners: true,
        scan_axes: vec![0],
        scan_points: 5,
        starts: 1,
        iterations: 4,
        local_iterations: 3,
        max_evaluations: 18,
        initial,
        ..base.clone()
    }
}

/// Indices of the non-dominated points of `points` = `(a, b)` pairs, both minimised, sorted by `a`
/// ascending (so `b` strictly descends along the result). A point is dropped when another has
/// `a' <= a` and `b' <= b` with one strict; of exact duplicates the first index is kept. Points with
/// a NaN coordinate are dropped.
pub fn non_dominated(points: &[(f64, f64)]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..points.len())
        .filter(|&i| !points[i].0.is_nan() && !points[i].1.is_nan())
        .collect();
    // By a ascending, then b ascending, then index: the first of each run of equal a is its best.
    idx.sort_by(|&i, &j| {
        points[i]
            .0
            .total_cmp(&points[j].0)
            .then(points[i].1.total_cmp(&points[j].1))
            .then(i.cmp(&j))
    });
    let mut front = Vec::new();
    let mut best_b = f64::INFINITY;
    for i in idx {
        if points[i].1 < best_b {
            best_b = points[i].1;
            front.push(i);
        }
    }
    front
}

/// The knee of a front sorted by `a` ascending (as [`non_dominated`] returns it): the index of the
/// point farthest below the chord through the two ends, both coordinates normalised to `[0, 1]` by
/// the front's ranges. `None` for fewer than three points (no interior point) or a degenerate range.
/// The signed distance to the chord `a' + b' = 1` is `(1 - a' - b')/√2`; only its maximum matters.
pub fn knee(front: &[(f64, f64)]) -> Option<usize> {
    if front.len() < 3 {
        return None;
    }
    let (a0, a1) = (front[0].0, front[front.len() - 1].0);
    let (b0, b1) = (front[front.len() - 1].1, front[0].1);
    if !(a1 > a0 && b1 > b0) {
        return None;
    }
    (1..front.len() - 1)
        .map(|i| {
            let a = (front[i].0 - a0) / (a1 - a0);
            let b = (front[i].1 - b0) / (b1 - b0);
            (i, 1.0 - a - b)
        })
        .max_by(|x, y| x.1.total_cmp(&y.1).then(y.0.cmp(&x.0)))
        .map(|(i, _)| i)
}

/// `n` levels equally spaced over `[lo, hi]`, ends included exactly, in descending order (slowest
/// first); one level when `n <= 1` or `lo >= hi`.
pub fn ladder(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if n <= 1 || lo >= hi {
        return vec![hi];
    }
    (0..n)
        .map(|i| {
            if i == 0 {
                hi
            } else if i == n - 1 {
                lo
            } else {
                hi - (hi - lo) * i as f64 / (n - 1) as f64
            }
        })
        .collect()
}

/// Gaps between neighbours of a front sorted by `a` ascending, in coordinates normalised by the
/// front's ranges: entry `i` is the Euclidean distance between points `i` and `i + 1` [-].
pub fn normalised_gaps(front: &[(f64, f64)]) -> Vec<f64> {
    if front.len() < 2 {
        return Vec::new();
    }
    let span = |f: fn(&(f64, f64)) -> f64| {
        let (lo, hi) = front
            .iter()
            .map(f)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
                (l.min(v), h.max(v))
            });
        (hi - lo).max(f64::MIN_POSITIVE)
    };
    let (sa, sb) = (span(|p| p.0), span(|p| p.1));
    front
        .windows(2)
        .map(|w| ((w[1].0 - w[0].0) / sa).hypot((w[1].1 - w[0].1) / sb))
        .collect()
}

/// The bound on the design variables that one level of the ladder puts on one combination.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LevelBound {
    /// `jerk >= j` [m/s³]: a flight-time level (the trip time falls strictly with the jerk).
    JerkAtLeast(f64),
    /// `frame_mass <= m` \[kg\]: a moving-mass level (the moving mass is the frame plus the
    /// combination's ropes).
    FrameAtMost(f64),
}

impl LevelBound {
    /// `bounds` (the uniform [`crate::optimize::axes::Layout`]) narrowed to the level, or `None` when the level leaves no
    /// design of the box.
    pub fn narrow(&self, bounds: &Bounds) -> Option<Bounds> {
        let mut b = bounds.clone();
        match *self {
            LevelBound::JerkAtLeast(j) => {
                if j > b.hi[JERK] {
                    return None;
                }
                b.lo[JERK] = j.max(b.lo[JERK]);
            }
            LevelBound::FrameAtMost(m) => {
                if m < b.lo[FRAME] {
                    return None;
                }
                b.hi[FRAME] = m.min(b.hi[FRAME]);
            }
        }
        Some(b)
    }

    /// How far `x` lies outside the level's bound, in the bounded variable's unit (0 inside).
    fn violation(&self, x: &[f64]) -> f64 {
        match *self {
            LevelBound::JerkAtLeast(j) => (j - x[JERK]).max(0.0),
            LevelBound::FrameAtMost(m) => (x[FRAME] - m).max(0.0),
        }
    }
}

/// One level optimum of one combination, as the search found it.
#[derive(Debug, Clone, PartialEq)]
pub struct LevelPoint {
    /// Index of the combination in the caller's list.
    pub combination: usize,
    /// Design variables `[frame_mass, jerk]` (frame mass \[kg\], jerk [m/s³]).
    pub x: Vec<f64>,
    /// The level it was found at (flight time \[s\] or moving mass \[kg\]).
    pub level: f64,
    /// Its value on the front's second axis (flight time \[s\] or moving mass \[kg\]).
    pub axis: f64,
    /// Its objective (worst-case peak-to-peak vibration) at the search's settings \[m/s²\].
    pub vibration_pp_mps2: f64,
}

/// What [`front_stage`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct FrontSearch {
    /// The non-dominated level optima, by flight time ascending.
    pub front: Vec<LevelPoint>,
    /// Every level searched, in the order searched (flight time \[s\] or moving mass \[kg\]).
    pub levels: Vec<f64>,
    /// Distinct evaluations spent by the level searches (memo hits of earlier stages included) [-].
    pub evaluations: usize,
}

/// The epsilon-constraint ladder (module docs) over the combinations `chosen` (indices into
/// `combos`, each with bounds `[frame_mass, jerk]`). `axis(c, x)` is a design's value on the
/// second axis (trip time \[s\] or moving mass \[kg\]; cheap, no simulation), `level_bound(c, t)`
/// the bound on combination `c` that makes `axis <= t` (`None` when no design of the bounds meets
/// it), `[t_lo, t_hi]` the axis' range over the design space.
/// `warm[i]` are starting designs of combination `chosen[i]` (its ordinary optimum). Deterministic:
/// levels run in a fixed order and combinations are collected in index order.
#[allow(clippy::too_many_arguments)]
pub fn front_stage<E, F>(
    combos: &[Combination],
    chosen: &[usize],
    warm: &[Vec<Vec<f64>>],
    make_eval: F,
    base: &SearchSettings,
    axis: &(dyn Fn(&Combination, &[f64]) -> f64 + Sync),
    level_bound: &(dyn Fn(&Combination, f64) -> Option<LevelBound> + Sync),
    t_range: (f64, f64),
    cancelled: &(dyn Fn() -> bool + Sync),
) -> Result<FrontSearch, OptimizeError>
where
    E: Evaluator,
    F: Fn(&Combination) -> E + Sync,
{
    let (t_fast, t_slow) = t_range;
    // Optima found so far, per chosen combination (warm starts first).
    let mut found: Vec<Vec<LevelPoint>> = vec![Vec::new(); chosen.len()];
    let mut levels: Vec<f64> = Vec::new();
    let mut evaluations = 0;
    let run_level = |t: f64,
                     found: &mut Vec<Vec<LevelPoint>>,
                     levels: &mut Vec<f64>,
                     evaluations: &mut usize|
     -> Result<(), OptimizeError> {
        levels.push(t);
        let results: Vec<Option<Result<SearchResult, OptimizeError>>> = chosen
            .par_iter()
            .enumerate()
            .map(|(k, &ci)| {
                let c = &combos[ci];
                let level = level_bound(c, t)?;
                let bounds = level.narrow(c.bounds.as_ref()?)?;
                // Warm starts: the best optimum so far that meets this level (replayed from the
                // memo: the level never ends worse than it) and the optimum of the nearest looser
                // level, which the search clamps onto the new bound (one new point).
                let admissible = |x: &[f64]| level.violation(x) == 0.0;
                let mut initial: Vec<Vec<f64>> = Vec::new();
                let candidates = warm[k].iter().chain(found[k].iter().map(|p| &p.x));
                if let Some(best) = found[k]
                    .iter()
                    .filter(|p| admissible(&p.x))
                    .min_by(|a, b| a.vibration_pp_mps2.total_cmp(&b.vibration_pp_mps2))
                {
                    initial.push(best.x.clone());
                }
                initial.extend(warm[k].iter().filter(|x| admissible(x)).cloned());
                if let Some(near) = candidates
                    .filter(|x| !admissible(x))
                    .min_by(|a, b| level.violation(a).total_cmp(&level.violation(b)))
                {
                    initial.push(near.clone());
                }
                let settings = level_settings(base, initial);
                let level_combo = Combination {
                    bounds: Some(bounds.clone()),
                    ..c.clone()
                };
                Some(search(&make_eval(&level_combo), &bounds, &settings))
            })
            .collect();
        for (k, r) in results.into_iter().enumerate() {
            let Some(r) = r.transpose()? else { continue };
            *evaluations += r.evaluations;
            if !r.feasible || cancelled() {
                continue;
            }
            let point = LevelPoint {
                combination: chosen[k],
                axis: axis(&combos[chosen[k]], &r.x),
                vibration_pp_mps2: r.outcome.objective,
                x: r.x,
                level: t,
            };
            if !found[k].iter().any(|p| p.x == point.x) {
                found[k].push(point);
            }
        }
        Ok(())
    };
    for t in ladder(t_fast, t_slow, PARETO_LEVELS) {
        if cancelled() {
            break;
        }
        run_level(t, &mut found, &mut levels, &mut evaluations)?;
    }
    // Gap filling: the largest normalised gap of the current front, at its mid flight time.
    let mut tried: BTreeSet<(u64, u64)> = BTreeSet::new();
    loop {
        let front = current_front(&found);
        if front.len() >= PARETO_TARGET_POINTS || levels.len() >= PARETO_MAX_LEVELS || cancelled() {
            break;
        }
        let pts: Vec<(f64, f64)> = front
            .iter()
            .map(|p| (p.axis, p.vibration_pp_mps2))
            .collect();
        let gaps = normalised_gaps(&pts);
        let next = gaps
            .iter()
            .enumerate()
            .filter(|(i, _)| {
                // A level already searched inside the gap returned its faster end: the gap is a
                // step of the front, not a hole in the search.
                let (a, b) = (pts[*i].0, pts[*i + 1].0);
                !tried.contains(&(a.to_bits(), b.to_bits()))
                    && !levels
                        .iter()
                        .any(|&l| l > a * (1.0 + SAME_REL_TOL) && l < b * (1.0 - SAME_REL_TOL))
            })
            .max_by(|a, b| a.1.total_cmp(b.1).then(b.0.cmp(&a.0)));
        let Some((i, _)) = next else { break };
        tried.insert((pts[i].0.to_bits(), pts[i + 1].0.to_bits()));
        let mid = 0.5 * (pts[i].0 + pts[i + 1].0);
        run_level(mid, &mut found, &mut levels, &mut evaluations)?;
    }
    Ok(FrontSearch {
        front: current_front(&found),
        levels,
        evaluations,
    })
}

/// One point of the final front: a design evaluated from scratch at the report's settings.
#[derive(Debug, Clone, Serialize)]
pub struct ParetoPoint {
    /// The design (rope, count, frame mass, uniform jerk).
    pub design: Design,
    /// Trip time \[s\].
    pub flight_time_s: f64,
    /// Worst-case peak-to-peak vibration, worst over scenario × load case \[m/s²\].
    pub vibration_pp_mps2: f64,
    /// Moving mass (frame + hoist ropes + compensation) \[kg\].
    pub moving_mass_kg: f64,
    /// The level whose search found it (flight time \[s\] or moving mass \[kg\], as
    /// [`ParetoFront::against`]).
    pub level: f64,
}

impl ParetoPoint {
    /// The point's value on the front's second axis \[s\] or \[kg\].
    pub fn axis(&self, against: ParetoAgainst) -> f64 {
        match against {
            ParetoAgainst::FlightTime => self.flight_time_s,
            ParetoAgainst::MovingMass => self.moving_mass_kg,
        }
    }
}

/// The front of a Pareto run as the report shows it.
#[derive(Debug, Clone, Serialize)]
pub struct ParetoFront {
    /// The second axis of the front.
    pub against: ParetoAgainst,
    /// The non-dominated feasible designs, by the second axis ascending (vibration strictly
    /// descending).
    pub points: Vec<ParetoPoint>,
    /// Index into `points` of the knee (the recommendation); `None` with fewer than three points.
    pub knee: Option<usize>,
    /// Why the knee is recommended: the front's slopes on either side of it.
    pub knee_reason: KneeReason,
    /// Levels searched, in the order searched (flight time \[s\] or moving mass \[kg\]).
    pub levels: Vec<f64>,
    /// The (rope, count) combinations whose fronts were traced, e.g. `6 × 8x19S-FC-11`.
    pub combinations: Vec<String>,
    /// Distinct evaluations spent by the level searches [-].
    pub evaluations: usize,
    /// Level optima dropped by the final runs (a limit failed, or dominated at the report's settings) [-].
    pub dropped_in_final: usize,
    /// Largest gap between neighbours, in coordinates normalised by the front's ranges [-].
    pub largest_gap: f64,
}

/// The final front from the level optima and their evaluations from scratch (`finals[i]` of
/// `search.front[i]`, `None` when it failed): infeasible points dropped, the non-dominated filter
/// applied again on the final numbers, then the knee. Returns the front and, for the knee (or, with
/// fewer than three points, the point of least vibration), its index into `search.front`.
pub fn finalise(
    search: &FrontSearch,
    finals: &[Option<&Evaluation>],
    combinations: Vec<String>,
    against: ParetoAgainst,
) -> (ParetoFront, Option<usize>) {
    let axis_of = |e: &Evaluation| match against {
        ParetoAgainst::FlightTime => e.flight_time_s,
        ParetoAgainst::MovingMass => e.moving_mass_kg,
    };
    let kept: Vec<usize> = (0..search.front.len())
        .filter(|&i| finals[i].is_some_and(|e| e.feasible))
        .collect();
    let pts: Vec<(f64, f64)> = kept
        .iter()
        .map(|&i| {
            let e = finals[i].expect("kept points are evaluated");
            (axis_of(e), e.objective)
        })
        .collect();
    let nd: Vec<usize> = non_dominated(&pts).into_iter().map(|k| kept[k]).collect();
    let points: Vec<ParetoPoint> = nd
        .iter()
        .map(|&i| {
            let e = finals[i].expect("kept points are evaluated");
            ParetoPoint {
                design: e.design.clone(),
                flight_time_s: e.flight_time_s,
                vibration_pp_mps2: e.objective,
                moving_mass_kg: e.moving_mass_kg,
                level: search.front[i].level,
            }
        })
        .collect();
    let tv: Vec<(f64, f64)> = points
        .iter()
        .map(|p| (p.axis(against), p.vibration_pp_mps2))
        .collect();
    let k = knee(&tv);
    let knee_reason = match k {
        Some(k) => {
            let (first, last) = (tv[0], tv[tv.len() - 1]);
            KneeReason::Knee {
                against,
                fast: (first.1 - tv[k].1) / (tv[k].0 - first.0),
                slow: (tv[k].1 - last.1) / (last.0 - tv[k].0),
            }
        }
        None if tv.is_empty() => KneeReason::Empty,
        None => KneeReason::TooFew { points: tv.len() },
    };
    let chosen = match k {
        Some(k) => Some(nd[k]),
        None => nd.last().copied(),
    };
    let largest_gap = normalised_gaps(&tv).into_iter().fold(0.0, f64::max);
    (
        ParetoFront {
            against,
            points,
            knee: k,
            knee_reason,
            levels: search.levels.clone(),
            combinations,
            evaluations: search.evaluations,
            dropped_in_final: search.front.len() - nd.len(),
            largest_gap,
        },
        chosen,
    )
}

/// The non-dominated points among every combination's level optima, by the second axis ascending.
fn current_front(found: &[Vec<LevelPoint>]) -> Vec<LevelPoint> {
    let all: Vec<&LevelPoint> = found.iter().flatten().collect();
    let pts: Vec<(f64, f64)> = all.iter().map(|p| (p.axis, p.vibration_pp_mps2)).collect();
    non_dominated(&pts)
        .into_iter()
        .map(|i| all[i].clone())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optimize::{FnEvaluator, Outcome};

    /// Points `(1 - cos θ, 1 - sin θ)` of the quarter circle about (1, 1): a convex front whose
    /// farthest point from the chord `a + b = 1` is at θ = 45° (closed form: the chord's normal
    /// through the centre meets the arc there).
    fn quadrant(thetas_deg: &[f64], sa: f64, sb: f64) -> Vec<(f64, f64)> {
        thetas_deg
            .iter()
            .map(|&d| {
                let t = d.to_radians();
                (10.0 + sa * (1.0 - t.cos()), 0.05 + sb * (1.0 - t.sin()))
            })
            .collect()
    }

    #[test]
    fn knee_of_a_circle_quadrant_is_at_45_degrees() {
        // Uneven spacing, and axes of different units and ranges: normalisation makes the answer
        // independent of both.
        let thetas = [
            0.0, 3.0, 11.0, 20.0, 31.0, 44.0, 45.0, 46.0, 58.0, 70.0, 83.0, 90.0,
        ];
        let front = quadrant(&thetas, 25.0, 0.2);
        assert_eq!(non_dominated(&front), (0..thetas.len()).collect::<Vec<_>>());
        let k = knee(&front).unwrap();
        assert_eq!(thetas[k], 45.0);
        // A dense arc: the knee's angle is within half a sample spacing (0.5°) of 45°.
        let dense: Vec<f64> = (0..=90).map(f64::from).collect();
        let k = knee(&quadrant(&dense, 3.0, 7.0)).unwrap();
        assert!((dense[k] - 45.0).abs() <= 0.5);
    }

    #[test]
    fn knee_needs_an_interior_point() {
        assert_eq!(knee(&[(0.0, 1.0), (1.0, 0.0)]), None);
        // A straight front: every interior point is on the chord (distance 0); the first wins.
        let line = [(0.0, 1.0), (0.25, 0.75), (0.5, 0.5), (1.0, 0.0)];
        assert_eq!(knee(&line), Some(1));
    }

    #[test]
    fn non_dominated_keeps_exactly_the_staircase() {
        // The front b = 1/a for a = 1..8, hidden among dominated points above it (b + 0.1, shifted
        // right) and exact duplicates; known answer: the eight hyperbola points, a ascending.
        let mut pts: Vec<(f64, f64)> = Vec::new();
        for k in 1..=8 {
            let a = f64::from(k);
            pts.push((a + 0.5, 1.0 / a + 0.1)); // dominated by (a, 1/a)
            pts.push((a, 1.0 / a));
            pts.push((a, 1.0 / a + 0.3)); // same a, worse b: dominated
        }
        pts.push((3.0, 1.0 / 3.0)); // duplicate of index 7: the first is kept
        pts.push((f64::NAN, 0.0));
        let f = non_dominated(&pts);
        let want: Vec<usize> = (0..8).map(|k| 3 * k + 1).collect();
        assert_eq!(f, want);
        for w in f.windows(2) {
            assert!(pts[w[0]].0 < pts[w[1]].0 && pts[w[0]].1 > pts[w[1]].1);
        }
        // A point equal in a but better in b dominates: weak dominance removes the worse one.
        assert_eq!(non_dominated(&[(1.0, 2.0), (1.0, 1.0)]), vec![1]);
    }

    #[test]
    fn ladder_is_even_with_exact_ends() {
        let l = ladder(20.0, 33.0, 14);
        assert_eq!((l[0], l[13]), (33.0, 20.0));
        for w in l.windows(2) {
            assert!((w[0] - w[1] - 1.0).abs() < 1e-12); // 13 s in 13 steps
        }
        assert_eq!(ladder(5.0, 5.0, 14), vec![5.0]);
    }

    #[test]
    fn gaps_are_normalised() {
        let g = normalised_gaps(&[(0.0, 10.0), (1.0, 0.0), (4.0, 0.0)]);
        // Ranges 4 and 10: (0.25, 1) and (0.75, 0).
        assert!((g[0] - 0.25f64.hypot(1.0)).abs() < 1e-15);
        assert!((g[1] - 0.75).abs() < 1e-15);
    }

    /// A synthetic two-objective problem with a closed-form front: x = [m, j] in [0, 1] × [1, 3],
    /// "flight time" T = 10/j, "vibration" V = (m - 0.3)² + 0.1·j², so for T <= t the optimum is
    /// m = 0.3, j = 10/t and the front is V = 0.1·(10/T)², T in [10/3, 10].
    #[test]
    fn front_stage_traces_a_closed_form_front() {
        let eval = |_: &Combination| {
            FnEvaluator(|x: &[f64]| Outcome {
                objective: (x[0] - 0.3).powi(2) + 0.1 * x[1] * x[1],
                constraints: vec![],
            })
        };
        let combos = vec![Combination {
            rope: "r".into(),
            rope_count: 1,
            balance: None,
            bounds: Some(Bounds {
                lo: vec![0.0, 1.0],
                hi: vec![1.0, 3.0],
            }),
            screened_reason: None,
        }];
        let t = |_: &Combination, x: &[f64]| 10.0 / x[1];
        let jb = |_: &Combination, t: f64| {
            (10.0 / t <= 3.0).then_some(LevelBound::JerkAtLeast((10.0 / t).max(1.0)))
        };
        let r = front_stage(
            &combos,
            &[0],
            &[vec![]],
            eval,
            &SearchSettings::default(),
            &t,
            &jb,
            (10.0 / 3.0, 10.0),
            &|| false,
        )
        .unwrap();
        assert!(r.front.len() >= 12, "{} points", r.front.len());
        for p in &r.front {
            // On the closed-form front to within the search's tolerance: V - 0.1(10/T)² is the
            // frame-mass error (m - 0.3)², below 1e-6 for |m - 0.3| < 1e-3 (observed ~1e-9).
            let exact = 0.1 * (10.0 / p.axis).powi(2);
            assert!(
                (p.vibration_pp_mps2 - exact).abs() < 1e-6,
                "{p:?} vs {exact}"
            );
        }
        for w in r.front.windows(2) {
            assert!(w[0].axis < w[1].axis);
            assert!(w[0].vibration_pp_mps2 > w[1].vibration_pp_mps2);
        }
    }
}
