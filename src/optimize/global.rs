//! Global stage: Latin-hypercube sample, then multi-start Nelder–Mead (argmin) from the sample's
//! local minima, on the exact-penalty merit (see the module docs of [`crate::optimize`]).

use argmin::core::{CostFunction, Error, Executor, State, TerminationReason, TerminationStatus};
use argmin::solver::neldermead::NelderMead;

use super::rng::{latin_hypercube, SplitMix64};
use super::tracker::{Scale, Tracker};
use super::{Evaluator, SearchSettings, Space, StageStatus};

/// Penalty per unit of normalised distance outside the box, in scaled merit units [-]: larger
/// than any merit slope inside the box can be offset by, so that Nelder–Mead walks back inside.
const BOX_PENALTY: f64 = 10.0;

/// Largest number of free axes whose `2^n` box corners are added to the global sample [-].
const MAX_CORNER_DIMS: usize = 3;

/// Bounds on the initial simplex edge, fraction of each axis' range [-].
const SIMPLEX_EDGE_MIN: f64 = 0.01;
const SIMPLEX_EDGE_MAX: f64 = 0.25;

/// Nelder–Mead's cost: merit at the point clamped into the unit box plus a distance penalty.
struct Merit<'t, 'a, E: Evaluator + ?Sized> {
    tr: &'t Tracker<'a, E>,
    space: &'t Space,
    scale: Scale,
}

impl<E: Evaluator + ?Sized> CostFunction for Merit<'_, '_, E> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, u: &Vec<f64>) -> Result<f64, Error> {
        let outside: f64 = u
            .iter()
            .map(|&v| {
                if v.is_nan() {
                    1.0
                } else {
                    (-v).max(v - 1.0).max(0.0)
                }
            })
            .sum();
        match self.tr.eval_one(&self.space.to_x(u)) {
            Some(i) => Ok(self.scale.merit(&self.tr.get(i)) + BOX_PENALTY * outside),
            None => Err(Error::msg("evaluation budget exhausted")),
        }
    }
}

/// Median of |f| over finite objectives, 1 if there is none or it is 0.
fn objective_scale(values: &mut [f64]) -> f64 {
    if values.is_empty() {
        return 1.0;
    }
    values.sort_by(f64::total_cmp);
    let m = values[values.len() / 2];
    if m > 0.0 && m.is_finite() {
        m
    } else {
        1.0
    }
}

/// Squared Euclidean distance.
fn dist2(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// Indices of the sample points that are better (lower merit, ties by index) than each of their
/// `k` nearest neighbours, in merit order.
fn sample_minima(u: &[Vec<f64>], merit: &[f64], k: usize) -> Vec<usize> {
    let n = u.len();
    let before = |a: usize, b: usize| merit[a].total_cmp(&merit[b]).then(a.cmp(&b));
    let mut minima: Vec<usize> = (0..n)
        .filter(|&i| {
            let mut others: Vec<usize> = (0..n).filter(|&j| j != i).collect();
            others.sort_by(|&a, &b| {
                dist2(&u[i], &u[a])
                    .total_cmp(&dist2(&u[i], &u[b]))
                    .then(a.cmp(&b))
            });
            others
                .iter()
                .take(k)
                .all(|&j| before(i, j) == std::cmp::Ordering::Less)
        })
        .collect();
    minima.sort_by(|&a, &b| before(a, b));
    minima
}

/// Up to `count` start points: the local minima `minima` (in the given order), then the best
/// other points, each at least `min_dist` (Euclidean, normalised) from every start already
/// chosen.
fn choose_starts(
    u: &[Vec<f64>],
    merit: &[f64],
    minima: &[usize],
    count: usize,
    min_dist: f64,
) -> Vec<usize> {
    let far = |starts: &[usize], i: usize| {
        starts
            .iter()
            .all(|&s| dist2(&u[s], &u[i]) >= min_dist * min_dist)
    };
    let mut starts: Vec<usize> = Vec::new();
    for &i in minima {
        if starts.len() < count && far(&starts, i) {
            starts.push(i);
        }
    }
    let mut rest: Vec<usize> = (0..u.len()).filter(|i| !starts.contains(i)).collect();
    rest.sort_by(|&a, &b| merit[a].total_cmp(&merit[b]).then(a.cmp(&b)));
    for i in rest {
        if starts.len() >= count {
            break;
        }
        if starts
            .iter()
            .all(|&s| dist2(&u[s], &u[i]) >= min_dist * min_dist)
        {
            starts.push(i);
        }
    }
    starts
}

/// The global stage's sample in unit coordinates: a Latin hypercube within the budget, the box
/// corners (up to [`MAX_CORNER_DIMS`] free axes: the smoothest profile and the lightest or heaviest
/// admissible frame often bound the optimum, and a Latin hypercube never reaches a corner) and the
/// settings' initial points.
fn initial_sample<E: Evaluator + ?Sized>(
    tr: &Tracker<'_, E>,
    space: &Space,
    settings: &SearchSettings,
    rng: &mut SplitMix64,
) -> Vec<Vec<f64>> {
    let n = space.dims();
    let sample_size = settings.particles.min(tr.remaining().max(1));
    let mut u_sample = latin_hypercube(sample_size, n, rng);
    if settings.corners && n <= MAX_CORNER_DIMS {
        for mask in 0..(1usize << n) {
            if u_sample.len() >= tr.remaining() {
                break;
            }
            u_sample.push((0..n).map(|k| ((mask >> k) & 1) as f64).collect());
        }
    }
    for x0 in &settings.initial {
        if x0.len() == space.full_dims() && u_sample.len() < tr.remaining() {
            u_sample.push(space.to_u(x0));
        }
    }
    u_sample
}

/// Run the global stage under the tracker's current limit. Returns its status and the merit
/// scale (fixed from the sample, reused by the local stage).
pub(crate) fn run<E: Evaluator + ?Sized>(
    tr: &Tracker<'_, E>,
    space: &Space,
    settings: &SearchSettings,
) -> (StageStatus, Scale) {
    let n = space.dims();
    let mut rng = SplitMix64::new(settings.seed);
    let u_sample = initial_sample(tr, space, settings, &mut rng);
    let x_sample: Vec<Vec<f64>> = u_sample.iter().map(|u| space.to_x(u)).collect();
    let ids = tr.eval_batch(&x_sample);

    let mut finite: Vec<f64> = ids
        .iter()
        .flatten()
        .map(|&i| tr.get(i).outcome.objective.abs())
        .filter(|f| f.is_finite())
        .collect();
    let scale = Scale {
        f_scale: objective_scale(&mut finite),
        rho: settings.penalty,
    };

    // Sample points actually evaluated (the budget may cut the batch).
    let (mut us, mut merits): (Vec<Vec<f64>>, Vec<f64>) = u_sample
        .iter()
        .zip(&ids)
        .filter_map(|(u, id)| id.map(|i| (u.clone(), scale.merit(&tr.get(i)))))
        .unzip();
    let spacing = (us.len().max(1) as f64).powf(-1.0 / n as f64);
    let mut candidates = sample_minima(&us, &merits, 2 * n);

    // 1-D scans along the oscillatory (jerk) axes through the best sample point: every slice at
    // fixed frame mass crosses every valley of the residual vibration, so a stratified scan of
    // `scan_points` values brackets each valley; the scan's discrete local minima become starts.
    let best_sample =
        (0..us.len()).min_by(|&a, &b| merits[a].total_cmp(&merits[b]).then(a.cmp(&b)));
    if let Some(b0) = best_sample {
        let centre = us[b0].clone();
        let npts = settings.scan_points;
        for &axis in &settings.scan_axes {
            // Position of `axis` among the free axes (fixed or absent axes are not scanned).
            let Some(k) = space.free.iter().position(|&f| f == axis) else {
                continue;
            };
            if npts < 3 || tr.remaining() < npts {
                break;
            }
            let mut line: Vec<Vec<f64>> = (0..npts)
                .map(|q| {
                    let mut u = centre.clone();
                    u[k] = (q as f64 + rng.next_f64()) / npts as f64;
                    u
                })
                .collect();
            // The centre itself is a point of the line, in its place.
            line.push(centre.clone());
            line.sort_by(|a, b| a[k].total_cmp(&b[k]));
            let xs: Vec<Vec<f64>> = line.iter().map(|u| space.to_x(u)).collect();
            let ids = tr.eval_batch(&xs);
            let vals: Vec<Option<f64>> = ids
                .iter()
                .map(|id| id.map(|i| scale.merit(&tr.get(i))))
                .collect();
            for q in 0..line.len() {
                let Some(v) = vals[q] else { continue };
                let left = q
                    .checked_sub(1)
                    .and_then(|l| vals[l])
                    .unwrap_or(f64::INFINITY);
                let right = vals.get(q + 1).copied().flatten().unwrap_or(f64::INFINITY);
                if v < left && v <= right {
                    us.push(line[q].clone());
                    merits.push(v);
                    candidates.push(us.len() - 1);
                }
            }
        }
    }
    candidates.sort_by(|&a, &b| merits[a].total_cmp(&merits[b]).then(a.cmp(&b)));
    candidates.dedup();
    let starts = choose_starts(&us, &merits, &candidates, settings.starts, spacing);

    let edge = (0.5 * spacing).clamp(SIMPLEX_EDGE_MIN, SIMPLEX_EDGE_MAX);
    let mut all_converged = settings.iterations > 0 && !starts.is_empty();
    for &s in &starts {
        // Seeded simplex: edge lengths edge·[0.75, 1.25), each pointing into the box.
        let u0 = us[s].clone();
        let mut simplex = vec![u0.clone()];
        for axis in 0..n {
            let len = edge * (0.75 + 0.5 * rng.next_f64());
            let mut v = u0.clone();
            v[axis] += if u0[axis] + len <= 1.0 { len } else { -len };
            simplex.push(v);
        }
        if settings.iterations == 0 || tr.remaining() < n + 2 {
            all_converged = false;
            break;
        }
        // Pre-evaluate the vertices: argmin's Nelder–Mead `init` unwraps the cost, so it must
        // only see cache hits.
        let xs: Vec<Vec<f64>> = simplex.iter().map(|u| space.to_x(u)).collect();
        if tr.eval_batch(&xs).iter().any(Option::is_none) {
            all_converged = false;
            break;
        }
        let solver = match NelderMead::new(simplex).with_sd_tolerance(settings.tol) {
            Ok(s) => s,
            Err(_) => {
                all_converged = false;
                continue;
            }
        };
        let cost = Merit { tr, space, scale };
        let res = Executor::new(cost, solver)
            .configure(|state| state.max_iters(settings.iterations as u64))
            .timer(false)
            .run();
        let converged = match res {
            Ok(r) => matches!(
                r.state().get_termination_status(),
                TerminationStatus::Terminated(TerminationReason::SolverConverged)
            ),
            Err(_) => false, // budget exhausted mid-run
        };
        all_converged &= converged;
    }

    let status = if !tr.best().is_some_and(|i| tr.get(i).feasible) {
        StageStatus::Infeasible
    } else if all_converged {
        StageStatus::Converged
    } else {
        StageStatus::IterationLimit
    };
    (status, scale)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sample_minima_finds_every_discrete_local_minimum_in_1d() {
        // Merit values along a 1-D scan with discrete local minima at 1, 4 and 7.
        let u: Vec<Vec<f64>> = (0..9).map(|k| vec![k as f64 / 8.0]).collect();
        let m = [3.0, 1.0, 2.0, 4.0, 0.5, 5.0, 6.0, 0.9, 1.5];
        assert_eq!(sample_minima(&u, &m, 2), vec![4, 7, 1]);
    }

    #[test]
    fn objective_scale_is_median_of_magnitudes() {
        assert_eq!(objective_scale(&mut [3.0, 1.0, 2.0]), 2.0);
        assert_eq!(objective_scale(&mut []), 1.0);
        assert_eq!(objective_scale(&mut [0.0, 0.0, 0.0]), 1.0);
    }
}
