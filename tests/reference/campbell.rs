//! Reference physics of the frozen-system frequencies of the Campbell diagram
//! (`hoistopt::sim::modes`, docs/model.md §8.9): closed forms of the fixed-length span, a hand-solved
//! three-mass model of the drive, the two-span frequency equation of model.md §8.7.2, and the trend
//! along the travel.

use hoistopt::sim::modes::{campbell, frozen_frequencies};
use hoistopt::sim::{DriveModel, Model, PiDrive, RippleForce, RopeSystem};
use std::f64::consts::PI;

/// Seed-like per-rope system (108 m travel, l_top 5 m, 390 kg, 0.58 kg/m, 6 MN, compensation of
/// the hoist rope's density, so the end mass `m_e` changes with the position).
fn seed() -> RopeSystem {
    RopeSystem {
        m: 390.0,
        rho: 0.58,
        ea: 6e6,
        eta: 0.003,
        rho_c: 0.58,
        travel: 108.0,
        l_top: 5.0,
        l_pit: 5.0,
        f: 500.0,
        c_car: 1500.0,
    }
}

/// Root `β` of `β tan β = r` in `(k π, k π + π/2)` by bisection on `β sin β − r cos β` (no pole),
/// independent of the simulator.
fn beta_root(r: f64, k: usize) -> f64 {
    let g = |b: f64| b * b.sin() - r * b.cos();
    let (mut lo, mut hi) = (k as f64 * PI, k as f64 * PI + PI / 2.0);
    let glo = g(lo);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if (g(mid) > 0.0) == (glo > 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn one_span_frequencies_match_the_taut_string_with_an_end_mass() {
    // Closed form (model.md §6.1): a string of length l, density rho, stiffness EA, fixed at the
    // sheave and carrying the end mass m_e, vibrates at ω = β c / l with c = √(EA / rho) and
    // β tan β = rho l / m_e, the k-th root in (kπ, kπ + π/2). Observed (N = 8 Galerkin modes,
    // Rayleigh–Ritz, so from above): 2.0e-7, 4.4e-7, 4.7e-7 relative at worst over the travel for
    // modes 1, 2, 3; tolerances about 3× those.
    const TOL: [f64; 3] = [6e-7, 1.5e-6, 1.5e-6];
    let sys = seed();
    let z: Vec<f64> = (0..=12).map(|i| 9.0 * i as f64).collect();
    let f = frozen_frequencies(
        &hoistopt::sim::ModeCache::new(),
        &Model::car_only(&sys),
        8,
        &z,
    )
    .unwrap();
    let c = (sys.ea / sys.rho).sqrt();
    let mut worst = [0.0f64; 3];
    for (zi, fi) in z.iter().zip(&f) {
        let l = sys.l_top + sys.travel - zi;
        let r = sys.rho * l / sys.m_e(l);
        assert_eq!(fi.len(), 3);
        for k in 0..3 {
            let exact = beta_root(r, k) * c / (2.0 * PI * l);
            let rel = (fi[k] - exact) / exact;
            assert!(
                rel > -1e-12,
                "Galerkin converges from above: z {zi} mode {k}: {rel:e}"
            );
            worst[k] = worst[k].max(rel.abs());
            assert!(
                rel.abs() < TOL[k],
                "z {zi} m mode {}: {} Hz vs closed form {exact} Hz ({rel:e})",
                k + 1,
                fi[k]
            );
        }
    }
    eprintln!("worst relative error per mode: {worst:?}");
}

#[test]
fn first_frequency_falls_as_the_car_side_span_lengthens() {
    // A longer span on the same end mass is a softer spring (EA / l) carrying more rope: the first
    // frequency falls monotonically as the car goes down (z falls, l = l_top + H − z grows).
    let sys = seed();
    let z: Vec<f64> = (0..=54).map(|i| 2.0 * i as f64).collect();
    let one = frozen_frequencies(
        &hoistopt::sim::ModeCache::new(),
        &Model::car_only(&sys),
        8,
        &z,
    )
    .unwrap();
    for w in one.windows(2) {
        assert!(w[1][0] > w[0][0], "{} then {}", w[0][0], w[1][0]);
    }
    // Seed magnitudes (model.md §7): about 1.6 Hz at the bottom, about 7 Hz near the top.
    assert!((1.2..2.0).contains(&one[0][0]), "{}", one[0][0]);
    assert!(one[54][0] > 5.0, "{}", one[54][0]);
}

#[test]
fn rigid_two_spans_are_the_union_of_the_two_spectra() {
    // On a rigid sheave the two spans do not interact: the lowest three frequencies are the lowest
    // three of the car span's and the counterweight span's own spectra together (exact, same
    // eigensolver; rounding only).
    let car = seed();
    let cwt = car.counterweight_side(330.0, 4.0);
    let both = Model {
        car: car.clone(),
        cwt: Some(cwt.clone()),
        drive: DriveModel::Rigid,
    };
    let z = [0.0, 40.0, 108.0];
    let f = frozen_frequencies(&hoistopt::sim::ModeCache::new(), &both, 8, &z).unwrap();
    let fc = frozen_frequencies(
        &hoistopt::sim::ModeCache::new(),
        &Model::car_only(&car),
        8,
        &z,
    )
    .unwrap();
    let cwt_alone = RopeSystem {
        l_top: cwt.l_top,
        ..cwt.clone()
    };
    for (i, &zi) in z.iter().enumerate() {
        // The counterweight span at car position z is l_wtop + z; as a car-only system its
        // position is the one giving that span: l_top + H − z' = l_wtop + z.
        let zw = cwt_alone.travel - zi;
        let fw = frozen_frequencies(
            &hoistopt::sim::ModeCache::new(),
            &Model::car_only(&cwt_alone),
            8,
            &[zw],
        )
        .unwrap();
        let mut all: Vec<f64> = fc[i].iter().chain(&fw[0]).copied().collect();
        all.sort_by(|a, b| a.total_cmp(b));
        for k in 0..3 {
            assert!(
                (f[i][k] - all[k]).abs() < 1e-12 * all[k],
                "z {zi} mode {k}: {} vs {}",
                f[i][k],
                all[k]
            );
        }
    }
}

/// A per-rope span system with no compensation (constant end mass `m`).
fn span(m: f64, rho: f64, l_top: f64) -> RopeSystem {
    RopeSystem {
        m,
        rho,
        ea: 6e6,
        eta: 0.003,
        rho_c: 0.0,
        travel: 108.0,
        l_top,
        l_pit: 5.0,
        f: 0.0,
        c_car: 1500.0,
    }
}

fn drive(m_s: f64, k_i: f64) -> PiDrive {
    PiDrive {
        m_s,
        k_p: 4000.0,
        k_i,
        radius: 0.32,
        eccentricity: 5e-5,
        eccentricity_phase: 0.0,
        ripple: vec![RippleForce {
            order: 6.0,
            amplitude: 10.0,
            phase: 0.0,
        }],
    }
}

#[test]
fn coupled_sheave_on_the_static_rope_stiffness_matches_the_three_mass_model() {
    // With (almost) massless ropes and one Galerkin mode per span (φ_1 = ξ, exact for a massless
    // rope) each span is its static spring k = EA / l, and the frozen coupled system is three masses
    // on springs: car m_c and counterweight m_w each on k to the rim m_s, the rim on the loop spring
    // K_i (K_p is a damper and drops out). Hand solution for m_c = m_w = m = 400 kg, m_s = 50 kg,
    // k = 6 MN / 60 m = 1e5 N/m on both sides, K_i = 2e5 N/m: the antisymmetric mode (car against
    // counterweight, rim still) has λ = k / m; the symmetric ones solve
    // (k − m λ)(2k + K_i − m_s λ) = 2 k², i.e. m m_s λ² − (m (2k + K_i) + m_s k) λ + k K_i = 0:
    // λ² − 8250 λ + 1e6 = 0, f = 1.7655, 2.5165 (antisymmetric) and 14.348 Hz (the sheave mode).
    // Observed relative error 4e-8, 3e-8, 3.8e-7 (the 6e-5 kg of rope left on each span so that M
    // stays definite loads the rim); tolerance 1.2e-6.
    let rho = 1e-6;
    let car = span(400.0, rho, 5.0);
    let cwt = span(400.0, rho, 7.0);
    let (m, m_s, k, k_i) = (400.0, 50.0, 6e6 / 60.0, 2e5);
    let model = Model {
        car,
        cwt: Some(cwt),
        drive: DriveModel::SpeedLoop(drive(m_s, k_i)),
    };
    // Car at z = 53 m: l = 5 + 108 − 53 = 60 m, l_w = 7 + 53 = 60 m.
    let f = frozen_frequencies(&hoistopt::sim::ModeCache::new(), &model, 1, &[53.0]).unwrap();
    let a = m * m_s;
    let b = m * (2.0 * k + k_i) + m_s * k;
    let c = k * k_i;
    let disc = (b * b - 4.0 * a * c).sqrt();
    let hz = |lam: f64| lam.sqrt() / (2.0 * PI);
    let exact = [
        hz((b - disc) / (2.0 * a)),
        hz(k / m),
        hz((b + disc) / (2.0 * a)),
    ];
    eprintln!("three-mass: {exact:?}, model: {:?}", f[0]);
    for i in 0..3 {
        let rel = (f[0][i] - exact[i]).abs() / exact[i];
        assert!(
            rel < 1.2e-6,
            "mode {}: {} vs {} ({rel:e})",
            i + 1,
            f[0][i],
            exact[i]
        );
    }
    assert!((exact[2] - 14.348).abs() < 1e-3, "hand value {}", exact[2]);
}

/// The roots [Hz] below `f_max` of the two-span frequency equation of model.md §8.7.2,
/// `m_s ω² − K_i + Z(ω; l, m) + Z(ω; l_w, m_w) = 0`, `Z = EA k (EA k tan kl + m ω²) / (EA k − m ω² tan kl)`,
/// `k = ω √(rho / EA)`, multiplied through by both denominators (times `cos kl`) so that it has no
/// poles, by a scan in 1 mHz steps and bisection (independent of the simulator).
fn two_span_roots(
    ea: f64,
    rho: f64,
    spans: [(f64, f64); 2],
    m_s: f64,
    k_i: f64,
    f_max: f64,
) -> Vec<f64> {
    let g = |f: f64| {
        let w = 2.0 * PI * f;
        let k = w * (rho / ea).sqrt();
        let nd = |(l, m): (f64, f64)| {
            let (s, c) = (k * l).sin_cos();
            (
                ea * k * (ea * k * s + m * w * w * c),
                ea * k * c - m * w * w * s,
            )
        };
        let ((n1, d1), (n2, d2)) = (nd(spans[0]), nd(spans[1]));
        (m_s * w * w - k_i) * d1 * d2 + n1 * d2 + n2 * d1
    };
    let mut roots = Vec::new();
    let step = 1e-3;
    let mut f0 = step;
    while f0 < f_max {
        let f1 = f0 + step;
        if (g(f0) > 0.0) != (g(f1) > 0.0) {
            let (mut lo, mut hi) = (f0, f1);
            for _ in 0..100 {
                let mid = 0.5 * (lo + hi);
                if (g(mid) > 0.0) == (g(lo) > 0.0) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            roots.push(0.5 * (lo + hi));
        }
        f0 = f1;
    }
    roots
}

#[test]
fn coupled_frequencies_match_the_two_span_frequency_equation() {
    // model.md §8.7.2: EA 6 MN, rho 0.58 kg/m, l 60 and 56 m, end masses 420 and 360 kg, m_s 61 kg,
    // K_i 5e5 N/m: the roots of the frequency equation (two_span_roots; model.md quotes 2.10464,
    // 2.59521, 14.382 Hz, also checked by the two-chain lumped model in tests/reference/lumped_reference.rs).
    // Observed with N = 8 Galerkin modes per span (from above): 3.7e-8, 5.8e-8, 1.54e-5 relative
    // (the rim mode converges slowest: the series must represent the rope strain next to the
    // moving rim); tolerances about 3× those.
    // Car at z = 53 m: l = 5 + 108 − 53 = 60 m, l_w = 3 + 53 = 56 m.
    let model = Model {
        car: span(420.0, 0.58, 5.0),
        cwt: Some(span(360.0, 0.58, 3.0)),
        drive: DriveModel::SpeedLoop(drive(61.0, 5e5)),
    };
    let f = frozen_frequencies(&hoistopt::sim::ModeCache::new(), &model, 8, &[53.0]).unwrap();
    let exact = two_span_roots(6e6, 0.58, [(60.0, 420.0), (56.0, 360.0)], 61.0, 5e5, 20.0);
    eprintln!("model: {:?}, frequency equation: {exact:?}", f[0]);
    assert!(exact.len() >= 3, "{exact:?}");
    for (i, r) in [2.10464, 2.59521, 14.382].iter().enumerate() {
        assert!(
            (exact[i] - r).abs() < 1e-3 * r,
            "reference root {i}: {}",
            exact[i]
        );
    }
    const TOL: [f64; 3] = [1.2e-7, 1.8e-7, 5e-5];
    for i in 0..3 {
        let rel = (f[0][i] - exact[i]) / exact[i];
        assert!(
            rel.abs() < TOL[i],
            "mode {}: {} vs {} ({rel:e})",
            i + 1,
            f[0][i],
            exact[i]
        );
    }
}

#[test]
fn campbell_lines_and_crossings() {
    // The rotation line is v / (π D) (6 m/s on a 0.64 m sheave: 2.984 Hz) and a ripple of order 6
    // is 6 × that. Each listed crossing lies between two positions where the mode is on either side
    // of the line, and the mode interpolated linearly there equals the line (construction).
    let car = seed();
    let cwt = car.counterweight_side(330.0, 4.0);
    let model = Model {
        car,
        cwt: Some(cwt),
        drive: DriveModel::SpeedLoop(drive(61.0, 3e5)),
    };
    let z: Vec<f64> = (0..=54).map(|i| 2.0 * i as f64).collect();
    let c = campbell(
        &hoistopt::sim::ModeCache::new(),
        &model,
        8,
        &z,
        6.0 / (PI * 0.64),
    )
    .unwrap();
    let f_rot = 6.0 / (PI * 0.64);
    assert!((c.rotation_hz - f_rot).abs() < 1e-12);
    assert_eq!(c.excitations.len(), 2);
    assert_eq!(c.excitations[0].source, "eccentricity");
    assert!((c.excitations[1].frequency_hz - 6.0 * f_rot).abs() < 1e-12);
    assert!(
        !c.crossings.is_empty(),
        "the seed first mode sweeps 1.6–7 Hz across 3 Hz"
    );
    for x in &c.crossings {
        let j = z.iter().rposition(|&p| p <= x.position_m).unwrap();
        let j = j.min(z.len() - 2);
        let (f0, f1) = (
            c.frequencies_hz[j][x.mode - 1],
            c.frequencies_hz[j + 1][x.mode - 1],
        );
        let t = (x.position_m - z[j]) / (z[j + 1] - z[j]);
        let interp = f0 + t * (f1 - f0);
        assert!(
            (interp - x.frequency_hz).abs() < 1e-9 * x.frequency_hz,
            "{x:?}: {interp}"
        );
    }
    // The first mode crosses the rotation line exactly once (it rises monotonically along z).
    // Car side alone: its first mode rises monotonically with z (1.6 to 7 Hz), so it crosses the
    // rotation line exactly once, where the closed form (β tan β = rho l / m_e) gives f_rot up to
    // the linear interpolation over 2 m (observed 1.9e-4 relative; tolerance 6e-4).
    let one = Model::car_only(&seed());
    let c = campbell(
        &hoistopt::sim::ModeCache::new(),
        &one,
        8,
        &z,
        6.0 / (PI * 0.64),
    )
    .unwrap();
    assert_eq!(c.excitations.len(), 1);
    assert_eq!(c.excitations[0].source, "rotation");
    let first: Vec<_> = c.crossings.iter().filter(|x| x.mode == 1).collect();
    assert_eq!(first.len(), 1, "{:?}", c.crossings);
    let sys = seed();
    let l = sys.l_top + sys.travel - first[0].position_m;
    let exact = beta_root(sys.rho * l / sys.m_e(l), 0) * (sys.ea / sys.rho).sqrt() / (2.0 * PI * l);
    let rel = (exact - f_rot) / f_rot;
    eprintln!(
        "crossing at z = {} m: closed form {exact} Hz vs line {f_rot} Hz ({rel:e})",
        first[0].position_m
    );
    assert!(rel.abs() < 6e-4, "{rel:e}");
}
