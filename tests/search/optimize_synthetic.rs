//! The search machinery of `hoistopt::optimize` on cheap synthetic problems with known answers:
//! closed-form constrained optima, an oscillatory residual-vibration-like objective checked
//! against a fine grid, determinism, exact bounds, infeasibility and the evaluation budget.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use hoistopt::optimize::explain::ScreenReason;
use hoistopt::optimize::{
    grid, rank_results, search, search_all, Bounds, Combination, Evaluator, FnEvaluator, Method,
    Outcome, SearchResult, SearchSettings, StageStatus, RANK_TIE_REL_TOL,
};

/// Required accuracy of the optimum's location and value on smooth problems [-]: observed at most
/// 4.3e-4 (the product constraint), 2.3x.
const OPTIMUM_REL_TOL: f64 = 1e-3;
/// Active constraints must end within this of the boundary, on the feasible side [-]: the local
/// stage aims at g = -constraint_margin (1e-6) and clarabel solves to ~1e-8 (observed: g from
/// -1.003e-6 to -4.4e-8); 3x.
const BOUNDARY_TOL: f64 = 3e-6;
/// The search must be within this of the fine grid's best objective [-] (a requirement on the
/// search, not a measured figure: the tests count the seeds that meet it).
const GRID_REL_TOL: f64 = 0.01;

fn outcome(f: f64, constraints: &[(&str, f64)]) -> Outcome {
    Outcome {
        objective: f,
        constraints: constraints
            .iter()
            .map(|(n, g)| (n.to_string(), *g))
            .collect(),
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Records every evaluated point and counts the calls.
struct Logged<E> {
    inner: E,
    points: Mutex<Vec<Vec<f64>>>,
    calls: AtomicUsize,
}

impl<E> Logged<E> {
    fn new(inner: E) -> Self {
        Logged {
            inner,
            points: Mutex::new(Vec::new()),
            calls: AtomicUsize::new(0),
        }
    }
}

impl<E: Evaluator> Evaluator for Logged<E> {
    fn evaluate(&self, x: &[f64]) -> Outcome {
        self.calls.fetch_add(1, Ordering::SeqCst);
        self.points.lock().unwrap().push(x.to_vec());
        self.inner.evaluate(x)
    }
}

// ---------------------------------------------------------------------------------------------
// (1) Smooth problems with closed-form optima on the constraint boundary.

#[test]
fn circle_constraint_optimum_is_the_radial_projection() {
    // min (x0-6)² + (x1-8)²  s.t.  (x0² + x1²)/25 - 1 <= 0 on [0,10]².
    // The unconstrained minimiser (6, 8) is outside the disc of radius 5; the constrained
    // optimum is its radial projection 5·(6,8)/10 = (3, 4), f* = (10 - 5)² = 25.
    let e = FnEvaluator(|x: &[f64]| {
        let g = (x[0] * x[0] + x[1] * x[1]) / 25.0 - 1.0;
        outcome((x[0] - 6.0).powi(2) + (x[1] - 8.0).powi(2), &[("disc", g)])
    });
    let b = Bounds {
        lo: vec![0.0, 0.0],
        hi: vec![10.0, 10.0],
    };
    for seed in 0..32 {
        let settings = SearchSettings {
            seed,
            ..SearchSettings::default()
        };
        let r = search(&e, &b, &settings).unwrap();
        assert!(r.feasible, "{r:?}");
        assert!(rel(r.x[0], 3.0) < OPTIMUM_REL_TOL, "seed {seed}: {:?}", r.x);
        assert!(rel(r.x[1], 4.0) < OPTIMUM_REL_TOL, "seed {seed}: {:?}", r.x);
        assert!(rel(r.outcome.objective, 25.0) < OPTIMUM_REL_TOL);
        let g = r.outcome.constraints[0].1;
        assert!((-BOUNDARY_TOL..=0.0).contains(&g), "seed {seed}: g = {g}");
        assert_eq!(r.local_status, StageStatus::Converged, "seed {seed}");
    }
}

#[test]
fn moving_mass_like_problem_lands_on_the_product_constraint() {
    // Elevator-like scales: frame mass m in [500, 3000] kg, jerk j in [0.4, 2.0] m/s³.
    // min m + b·j  s.t.  m·j >= a  (g = (a - m j)/a <= 0), a = 1500 kg·m/s³, b = 1000 kg·s³/m.
    // By AM–GM the optimum is m = sqrt(ab) = 1224.745 kg, j = sqrt(a/b) = 1.224745 m/s³,
    // f* = 2 sqrt(ab) = 2449.490 kg. A second constraint (j <= 1.8) is inactive.
    let (a, bb) = (1500.0_f64, 1000.0_f64);
    let e = FnEvaluator(|x: &[f64]| {
        outcome(
            x[0] + bb * x[1],
            &[
                ("vibration_pp", (a - x[0] * x[1]) / a),
                ("max_acceleration", (x[1] - 1.8) / 1.8),
            ],
        )
    });
    let b = Bounds {
        lo: vec![500.0, 0.4],
        hi: vec![3000.0, 2.0],
    };
    for seed in 0..32 {
        let settings = SearchSettings {
            seed,
            ..SearchSettings::default()
        };
        let r = search(&e, &b, &settings).unwrap();
        assert!(r.feasible, "{r:?}");
        assert!(
            rel(r.x[0], (a * bb).sqrt()) < OPTIMUM_REL_TOL,
            "seed {seed}: {:?}",
            r.x
        );
        assert!(
            rel(r.x[1], (a / bb).sqrt()) < OPTIMUM_REL_TOL,
            "seed {seed}: {:?}",
            r.x
        );
        assert!(rel(r.outcome.objective, 2.0 * (a * bb).sqrt()) < OPTIMUM_REL_TOL);
        let g = r.outcome.constraints[0].1;
        assert!((-BOUNDARY_TOL..=0.0).contains(&g), "seed {seed}: g = {g}");
        assert!(r.evaluations <= settings.max_evaluations);
    }
}

#[test]
fn safety_bound_on_frame_mass_is_met_exactly_when_active() {
    // Vibration falls with frame mass, so the optimum sits on the safety bound m = hi exactly
    // (no rounding: the bound is the caller's exact linear safety limit); jerk optimum j = 1.
    let e = FnEvaluator(|x: &[f64]| outcome(3000.0 / x[0] + (x[1] - 1.0).powi(2), &[]));
    let hi_mass = 2_345.678_9;
    let b = Bounds {
        lo: vec![800.0, 0.4],
        hi: vec![hi_mass, 2.0],
    };
    let r = search(&e, &b, &SearchSettings::default()).unwrap();
    assert_eq!(r.x[0].to_bits(), hi_mass.to_bits(), "{:?}", r.x);
    assert!((r.x[1] - 1.0).abs() < OPTIMUM_REL_TOL, "{:?}", r.x);
}

#[test]
fn corners_mode_five_variables_reach_the_projection_optimum() {
    // min Σ (x_i - c_i)²  s.t.  (Σ x_i - S)/S <= 0 on [0, 3]^5, c = (1, 1.5, 2, 2.5, 3)·0.8,
    // S = 6. Σc = 8 > S, so the optimum is the projection onto the hyperplane:
    // x* = c - (Σc - S)/5 = c - 0.4 (all inside the box), f* = 5·0.4² = 0.8.
    let c = [0.8, 1.2, 1.6, 2.0, 2.4];
    let e = FnEvaluator(|x: &[f64]| {
        let f = x.iter().zip(&c).map(|(a, b)| (a - b).powi(2)).sum();
        let s: f64 = x.iter().sum();
        outcome(f, &[("sum", (s - 6.0) / 6.0)])
    });
    let b = Bounds {
        lo: vec![0.0; 5],
        hi: vec![3.0; 5],
    };
    let settings = SearchSettings {
        particles: 30,
        max_evaluations: 200,
        local_iterations: 12,
        ..SearchSettings::default()
    };
    let r = search(&e, &b, &settings).unwrap();
    assert!(r.feasible);
    for (xi, ci) in r.x.iter().zip(&c) {
        assert!(rel(*xi, ci - 0.4) < OPTIMUM_REL_TOL, "{:?}", r.x);
    }
    assert!(rel(r.outcome.objective, 0.8) < OPTIMUM_REL_TOL);
    assert!(r.evaluations <= 200);
}

// ---------------------------------------------------------------------------------------------
// (2) Oscillatory objective: residual vibration of a jerk phase.

/// Residual-vibration-like objective. A jerk phase of duration T = a/j excites an undamped mode
/// of period P with residual amplitude ∝ |sinc(T/P)| (zero when T is a whole number of periods;
/// textbook result for a ramp input to an undamped oscillator), smoothed by a floor eps for the
/// other modes; P grows with the frame mass as sqrt(m/m0). A flight-time-like term 0.02·T and a
/// mass term make the zeros of the sinc distinct local minima, the first (T = P) the best.
fn residual_vibration(m: f64, j: f64) -> f64 {
    let (a, p0, m0, eps) = (1.0, 0.8, 1500.0, 0.02);
    let t = a / j;
    let p = p0 * (m / m0).sqrt();
    let z = std::f64::consts::PI * t / p;
    let sinc = z.sin() / z;
    0.05 + 0.5 * (sinc * sinc + eps * eps).sqrt() + 0.02 * t + 0.05 * (m / m0 - 1.0).powi(2)
}

fn oscillatory(x: &[f64]) -> Outcome {
    // A comfort constraint that is active nowhere near the best valley: j <= 1.9 m/s³.
    outcome(
        residual_vibration(x[0], x[1]),
        &[("max_jerk", (x[1] - 1.9) / 1.9)],
    )
}

fn oscillatory_bounds() -> Bounds {
    Bounds {
        lo: vec![800.0, 0.3],
        hi: vec![3000.0, 2.0],
    }
}

#[test]
fn oscillatory_2d_search_is_within_one_percent_of_fine_grid_for_almost_every_seed() {
    let e = FnEvaluator(oscillatory);
    let b = oscillatory_bounds();
    // 301 × 301 grid: spacing 7.3 kg × 0.0057 m/s³, fine against the valleys' width.
    let g = grid(&e, &b, 301).unwrap();
    assert!(g.feasible);
    // The search must not stop in the first local minimum: the second-best valley (T = 2P) is
    // ~20 % worse than the grid's best, so landing there fails the 3 % bound below.
    // Acceptance is statistical because the budget (80 evaluations) is far below what a
    // guarantee on this deliberately narrow, curved valley would need: measured over seeds
    // 0..256 with the defaults, 250 (97.7 %) end within 1 % of the grid and the worst is 2.5 %
    // (the rest end in the right valley, short of its lowest point). Asserted here for 64 seeds:
    // at least 61 within 1 % (95 %), all within 3 %.
    let mut within = 0;
    for seed in 0..64 {
        let settings = SearchSettings {
            seed,
            ..SearchSettings::default()
        };
        let r = search(&e, &b, &settings).unwrap();
        assert!(r.feasible);
        assert!(r.evaluations <= settings.max_evaluations);
        assert!(
            r.outcome.objective <= g.outcome.objective * (1.0 + 3.0 * GRID_REL_TOL),
            "seed {seed}: search {} at {:?} vs grid {} at {:?}",
            r.outcome.objective,
            r.x,
            g.outcome.objective,
            g.x
        );
        if r.outcome.objective <= g.outcome.objective * (1.0 + GRID_REL_TOL) {
            within += 1;
        }
    }
    assert!(within >= 61, "only {within} of 64 seeds within 1 %");
}

#[test]
fn oscillatory_1d_with_fixed_mass_finds_the_best_valley() {
    // Frame mass fixed (lo == hi): a 1-D search in the jerk. P = 0.8 s at m = m0, the valleys are
    // at T = kP, i.e. j = 1/(0.8 k) = 1.25, 0.625, 0.417, 0.3125 m/s³; the first is best.
    let e = FnEvaluator(oscillatory);
    let b = Bounds {
        lo: vec![1500.0, 0.3],
        hi: vec![1500.0, 2.0],
    };
    let g = grid(&e, &b, 4001).unwrap();
    for seed in 0..16 {
        let settings = SearchSettings {
            seed,
            ..SearchSettings::default()
        };
        let r = search(&e, &b, &settings).unwrap();
        assert_eq!(r.x[0], 1500.0);
        assert!(
            r.outcome.objective <= g.outcome.objective * (1.0 + GRID_REL_TOL),
            "seed {seed}: {:?} vs grid {:?}",
            r.x,
            g.x
        );
        // And it is the first valley, j ≈ 1.25 (the smoothing floor shifts it by < 2 %).
        assert!(rel(r.x[1], 1.25) < 0.02, "seed {seed}: {:?}", r.x);
    }
}

// ---------------------------------------------------------------------------------------------
// (3) Determinism.

#[test]
fn same_seed_gives_bit_identical_results() {
    let e = FnEvaluator(oscillatory);
    let b = oscillatory_bounds();
    let settings = SearchSettings {
        seed: 1234,
        ..SearchSettings::default()
    };
    let r1 = search(&e, &b, &settings).unwrap();
    let r2 = search(&e, &b, &settings).unwrap();
    assert_eq!(r1, r2);
    // Debug prints every f64 with round-trip precision, so equal text = equal bits.
    assert_eq!(format!("{r1:?}"), format!("{r2:?}"));
    let bits = |r: &SearchResult| r.x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&r1), bits(&r2));
}

#[test]
fn parallel_driver_is_deterministic_and_equals_sequential_searches() {
    // Six combinations whose natural period depends on the rope count, searched in parallel.
    let combos: Vec<Combination> = (2..8)
        .map(|n| Combination {
            rope: "R8".into(),
            rope_count: n,
            balance: None,
            bounds: if n == 7 {
                None
            } else {
                Some(oscillatory_bounds())
            },
            screened_reason: (n == 7).then_some(ScreenReason::SafetyFactor {
                safety: 10.0,
                required: 12.0,
                lightest_kg: 500.0,
                max_frame_kg: 300.0,
            }),
        })
        .collect();
    let make = |c: &Combination| {
        let shift = 1.0 + 0.05 * c.rope_count as f64;
        FnEvaluator(move |x: &[f64]| oscillatory(&[x[0] * shift, x[1]]))
    };
    let settings = SearchSettings::default();
    let calls = AtomicUsize::new(0);
    let progress = |done: usize, best: f64| {
        calls.fetch_add(1, Ordering::SeqCst);
        assert!((1..=5).contains(&done) && best.is_finite());
    };
    let a = search_all(&combos, make, &settings, &progress).unwrap();
    let b = search_all(&combos, make, &settings, &progress).unwrap();
    assert_eq!(a, b);
    assert_eq!(calls.load(Ordering::SeqCst), 10); // 5 searched combinations, twice
    assert!(a[5].is_none());
    for (c, r) in combos.iter().zip(&a) {
        if let Some(bounds) = &c.bounds {
            assert_eq!(
                r.as_ref(),
                Some(&search(&make(c), bounds, &settings).unwrap())
            );
        }
    }
    // Ranking covers exactly the searched combinations, best objective first.
    let order = rank_results(&combos, &a, RANK_TIE_REL_TOL);
    assert_eq!(order.len(), 5);
    let best = a[order[0]].as_ref().unwrap().outcome.objective;
    for r in a.iter().flatten() {
        assert!(best <= r.outcome.objective * (1.0 + RANK_TIE_REL_TOL));
    }
    // Grid method through the same driver.
    let grid_settings = SearchSettings {
        method: Method::Grid { points_per_axis: 5 },
        ..SearchSettings::default()
    };
    let g = search_all(&combos, make, &grid_settings, &|_, _| {}).unwrap();
    assert_eq!(g[0].as_ref().unwrap().evaluations, 25);
}

// ---------------------------------------------------------------------------------------------
// (4) Bounds are respected exactly by every evaluated point.

#[test]
fn every_evaluated_point_is_inside_the_bounds() {
    // Objectives whose unconstrained minima lie outside the box (in every direction, by seed),
    // so that every stage pushes against the bounds. The optimum is then the box corner nearest
    // the outside minimiser, exactly.
    for seed in 0..8u64 {
        let sx = if seed & 1 == 0 { 1.0 } else { -1.0 };
        let sy = if seed & 2 == 0 { 1.0 } else { -1.0 };
        let lo = vec![612.5, 0.35];
        let hi = vec![2987.25, 1.95];
        let target = [1800.0 + sx * 5000.0, 1.15 + sy * 3.0];
        let e = Logged::new(FnEvaluator(move |x: &[f64]| {
            outcome(
                ((x[0] - target[0]) / 1000.0).powi(2) + (x[1] - target[1]).powi(2),
                &[],
            )
        }));
        let b = Bounds {
            lo: lo.clone(),
            hi: hi.clone(),
        };
        let settings = SearchSettings {
            seed,
            ..SearchSettings::default()
        };
        let r = search(&e, &b, &settings).unwrap();
        for p in e.points.lock().unwrap().iter() {
            for i in 0..2 {
                assert!(lo[i] <= p[i] && p[i] <= hi[i], "seed {seed}: {p:?}");
            }
        }
        let corner = [
            if sx > 0.0 { hi[0] } else { lo[0] },
            if sy > 0.0 { hi[1] } else { lo[1] },
        ];
        assert_eq!(r.x, corner.to_vec(), "seed {seed}");
    }
}

// ---------------------------------------------------------------------------------------------
// (5) Infeasible problems.

#[test]
fn infeasible_problem_returns_least_violating_point_and_names() {
    // On [0, 0.5]² the constraint x0 + x1 >= 1.5 cannot hold; its relative violation
    // (1.5 - x0 - x1)/1.5 is least, 1/3, at the corner (0.5, 0.5). "a95" (x0 <= 0.9) holds.
    let e = FnEvaluator(|x: &[f64]| {
        outcome(
            x[0] + x[1],
            &[
                ("vibration_pp", (1.5 - x[0] - x[1]) / 1.5),
                ("a95", (x[0] - 0.9) / 0.9),
            ],
        )
    });
    let b = Bounds {
        lo: vec![0.0, 0.0],
        hi: vec![0.5, 0.5],
    };
    let r = search(&e, &b, &SearchSettings::default()).unwrap();
    assert!(!r.feasible);
    assert_eq!(r.x, vec![0.5, 0.5]);
    assert!((r.violation - 1.0 / 3.0).abs() < 1e-12);
    assert_eq!(r.violated, vec!["vibration_pp".to_string()]);
    assert_eq!(r.global_status, StageStatus::Infeasible);
    assert_eq!(r.local_status, StageStatus::Infeasible);
    // Grid agrees.
    let g = grid(&e, &b, 11).unwrap();
    assert_eq!(g.x, vec![0.5, 0.5]);
    assert_eq!(g.global_status, StageStatus::Infeasible);
}

#[test]
fn nan_objectives_are_never_chosen_and_never_panic() {
    // The "simulation" fails (NaN) for light frames m < 1200 kg, where the objective would
    // otherwise be best; the true optimum over the valid region is m = 1200 kg, j = 1.
    let e = FnEvaluator(|x: &[f64]| {
        if x[0] < 1200.0 {
            outcome(f64::NAN, &[("c", f64::NAN)])
        } else {
            outcome(x[0] / 1000.0 + (x[1] - 1.0).powi(2), &[("c", -0.5)])
        }
    });
    let b = Bounds {
        lo: vec![500.0, 0.4],
        hi: vec![3000.0, 2.0],
    };
    let r = search(&e, &b, &SearchSettings::default()).unwrap();
    assert!(r.feasible && r.outcome.objective.is_finite());
    // The NaN edge is found by direct search only: within 1 % of the valid region's optimum.
    assert!(r.outcome.objective <= 1.2 * 1.01, "{r:?}");
    // Everything NaN: a value, not a panic.
    let all_nan = FnEvaluator(|_: &[f64]| outcome(f64::NAN, &[]));
    let r = search(&all_nan, &b, &SearchSettings::default()).unwrap();
    assert!(!r.feasible);
    assert_eq!(r.violated, vec!["objective".to_string()]);
    assert_eq!(r.global_status, StageStatus::Infeasible);
}

// ---------------------------------------------------------------------------------------------
// (6) Evaluation budget.

#[test]
fn evaluation_budget_is_never_exceeded() {
    for max in [1usize, 2, 5, 17, 40, 80, 150] {
        let e = Logged::new(FnEvaluator(oscillatory));
        let settings = SearchSettings {
            max_evaluations: max,
            ..SearchSettings::default()
        };
        let r = search(&e, &oscillatory_bounds(), &settings).unwrap();
        let calls = e.calls.load(Ordering::SeqCst);
        assert!(calls <= max, "max {max}: {calls} calls");
        // The cache means each counted evaluation is one call of the evaluator.
        assert_eq!(r.evaluations, calls);
        assert_eq!(r.history.last().map(|h| h.0), Some(calls));
        if max < 40 {
            assert_ne!(r.global_status, StageStatus::Converged, "max {max}");
        }
    }
}

#[test]
fn with_corners_a_corner_optimum_is_found_exactly() {
    // f = x0 + x1 on a box: the minimum is the lower corner (closed form). With `corners` the corner
    // is part of the global sample, so the result is that corner bit for bit, whatever the seed.
    let e = FnEvaluator(|x: &[f64]| outcome(x[0] / 1000.0 + x[1], &[]));
    let b = Bounds {
        lo: vec![300.0, 0.3],
        hi: vec![1500.0, 1.5],
    };
    for seed in 0..8 {
        let settings = SearchSettings {
            seed,
            corners: true,
            ..SearchSettings::default()
        };
        let r = search(&e, &b, &settings).unwrap();
        assert_eq!(r.x, vec![300.0, 0.3], "seed {seed}");
    }
}
