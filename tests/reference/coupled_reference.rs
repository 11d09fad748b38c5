//! Verification of the coupled two-span simulator against the checks of docs/model.md §8.7: the
//! fixed-length frequency equation, the locked-sheave limit, static tensions, eccentricity as a base
//! excitation and energy conservation.

use hoistopt::motion::{Jerks, Profile};
use hoistopt::problem::{ModelSettings, TravelDirection, G};
use hoistopt::sim::assembly::{self, span_coefficients, symmetric_frequencies};
use hoistopt::sim::drive::coupled_coefficients;
use hoistopt::sim::*;
use std::f64::consts::PI;

/// The seed-like car side (108 m, l_top 5 m, 390 kg per rope, 0.58 kg/m, 6 MN, 3 ms loss time).
fn car(eta: f64) -> RopeSystem {
    RopeSystem {
        m: 390.0,
        rho: 0.58,
        ea: 6e6,
        eta,
        rho_c: 0.58,
        travel: 108.0,
        l_top: 5.0,
        l_pit: 2.0,
        f: 500.0,
        c_car: 0.0,
    }
}

/// A drive of `m_s` 61 kg per rope with a PI loop of bandwidth `f_b` \[Hz\], damping 0.7, on the
/// departure masses `m_tot` \[kg\], 0.32 m radius, eccentricity `e` \[m\].
fn drive(f_b: f64, m_tot: f64, e: f64) -> PiDrive {
    let w = 2.0 * PI * f_b;
    PiDrive {
        m_s: 61.0,
        k_p: 2.0 * 0.7 * m_tot * w,
        k_i: m_tot * w * w,
        radius: 0.32,
        eccentricity: e,
        eccentricity_phase: 0.0,
        ripple: vec![],
    }
}

fn seed_profile() -> Profile {
    Profile::new(108.0, 6.0, 1.0, Jerks::uniform(0.5)).unwrap()
}

/// Total reflected mass at an up-trip departure (car at the bottom, counterweight at the top).
fn m_tot_up(c: &RopeSystem, w: &RopeSystem, m_s: f64) -> f64 {
    let (l0, lw0) = (c.l_bottom(), w.l_top);
    m_s + c.m_e(l0) + c.rho * l0 + w.m_e(lw0) + w.rho * lw0
}

/// Top impedance of a string with an end mass, model.md §8.7 check 2:
/// `Z(ω; l, m) = EA k (EA k tan kl + m ω²) / (EA k − m ω² tan kl)`, `k = ω √(rho/EA)`.
fn impedance(w: f64, l: f64, m: f64, ea: f64, rho: f64) -> f64 {
    let k = w * (rho / ea).sqrt();
    let t = (k * l).tan();
    ea * k * (ea * k * t + m * w * w) / (ea * k - m * w * w * t)
}

#[test]
fn fixed_length_frequencies_match_the_frequency_equation() {
    // model.md §8.7 check 2, its worked example: EA 6 MN, rho 0.58 kg/m, spans 60 and 56 m, end
    // masses 420 and 360 kg, m_s 61 kg, K_i 5e5 N/m, K_p = 0, v = a = 0, undamped. The spec's roots
    // are 2.10464 Hz, 2.59521 Hz and 14.382 Hz; the Galerkin system's generalised eigenvalues
    // (M, K of the coupled family at rest) must match them at N = 16 per span (observed: -6.4e-7,
    // -1.6e-6, +7.6e-6 against the quoted digits). The quoted roots are rounded, so
    // the tolerance per mode is one unit of the last quoted digit (4.8e-6, 3.9e-6, 7.0e-5 relative):
    // no comparison with them can be tighter than their rounding (3x the observed error would be).
    // The frequency equation itself is also solved here by bisection between its poles, as an
    // independent check of the quoted digits.
    let spec = [2.10464, 2.59521, 14.382];
    let last_digit = [1e-5, 1e-5, 1e-3];
    let freq_tol = |k: usize| last_digit[k] / spec[k];
    let (ea, rho) = (6e6, 0.58);
    let side = |m: f64, l: f64| RopeSystem {
        m,
        rho,
        ea,
        eta: 0.0,
        rho_c: 0.0,
        travel: 10.0,
        l_top: l,
        l_pit: 0.0,
        f: 0.0,
        c_car: 0.0,
    };
    let (c, w) = (side(420.0, 60.0), side(360.0, 56.0));
    let d = PiDrive {
        m_s: 61.0,
        k_p: 0.0,
        k_i: 5e5,
        radius: 0.32,
        eccentricity: 0.0,
        eccentricity_phase: 0.0,
        ripple: vec![],
    };
    let char_eq = |om: f64| {
        61.0 * om * om - 5e5
            + impedance(om, 60.0, 420.0, ea, rho)
            + impedance(om, 56.0, 360.0, ea, rho)
    };
    // Bisection on a fine grid of sign changes that are roots (not poles: |f| small on both sides).
    let mut roots = Vec::new();
    let mut prev = char_eq(2.0 * PI * 0.5);
    let df = 1e-3;
    let mut f = 0.5 + df;
    while f < 16.0 && roots.len() < 3 {
        let cur = char_eq(2.0 * PI * f);
        if prev.signum() != cur.signum() && (prev.abs() + cur.abs()) < 1e7 {
            let (mut lo, mut hi) = (f - df, f);
            for _ in 0..100 {
                let mid = 0.5 * (lo + hi);
                if char_eq(2.0 * PI * mid).signum() == char_eq(2.0 * PI * lo).signum() {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            roots.push(0.5 * (lo + hi));
        }
        prev = cur;
        f += df;
    }
    for (k, (r, s)) in roots.iter().zip(spec).enumerate() {
        assert!(
            ((r - s) / s).abs() < freq_tol(k),
            "frequency equation root {r} Hz vs {s} Hz"
        );
    }
    let n = 16;
    let g = Galerkin::new(n);
    let mut co = Coefficients::default();
    coupled_coefficients(
        &c,
        SpanState::at_rest(60.0),
        &w,
        SpanState::at_rest(56.0),
        &DriveModel::SpeedLoop(d),
        Excitation::default(),
        0.0,
        &mut co,
    );
    let asm = g.coupled_family().assemble(&co);
    let hz: Vec<f64> = symmetric_frequencies(2 * n + 1, &asm.m, &asm.k)
        .unwrap()
        .iter()
        .map(|w| w / (2.0 * PI))
        .collect();
    for (k, s) in spec.iter().enumerate() {
        let e = (hz[k] - s) / s;
        eprintln!("mode {k}: {} Hz vs {s} Hz ({e:+.2e})", hz[k]);
        assert!(e.abs() < freq_tol(k), "mode {k}: {} Hz vs {s} Hz", hz[k]);
    }
}

#[test]
fn locked_sheave_reproduces_the_rigid_car_side() {
    // model.md §8.7 check 1: with the speed loop far above the rope modes (f_b = 200 Hz against a
    // first mode of 1.8–9 Hz), no eccentricity and no ripple, the coupled model's car side is the
    // rigid-sheave model of §§1–7: peak a_vib and the a_vib history agree to 1 % (observed:
    // 0.06 % peak, 0.3 % history on the seed up trip at N = 8, h = 1 ms; the residual is the loop's
    // finite stiffness, ∝ (f_1 / f_b)²).
    let c = car(0.003);
    let w = c.counterweight_side(390.0 - 0.55 * 1000.0 / 6.0, 4.0);
    let m_tot = m_tot_up(&c, &w, 61.0);
    let set = ModelSettings {
        modes: 8,
        time_step: 0.001,
        tail: 2.0,
    };
    let rigid = simulate_system(
        &hoistopt::sim::ModeCache::new(),
        &c,
        &seed_profile(),
        TravelDirection::Up,
        &set,
        DEFAULT_RHO_INF,
    )
    .unwrap();
    let model = Model {
        car: c.clone(),
        cwt: Some(w),
        drive: DriveModel::SpeedLoop(drive(200.0, m_tot, 0.0)),
    };
    let locked = simulate_model(
        &hoistopt::sim::ModeCache::new(),
        &model,
        &seed_profile(),
        TravelDirection::Up,
        &set,
        DEFAULT_RHO_INF,
    )
    .unwrap();
    let (p0, p1) = (rigid.summary.peak_accel_vib, locked.summary.peak_accel_vib);
    let hist = rigid
        .series
        .car_accel_vib
        .iter()
        .zip(&locked.series.car_accel_vib)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
        / p0;
    eprintln!(
        "locked sheave: peak a_vib {p1} vs rigid {p0} ({:+.2e}), history {hist:.2e}",
        (p1 - p0) / p0
    );
    assert!(((p1 - p0) / p0).abs() < 0.01);
    assert!(hist < 0.01);
    // The rim barely moves: below a micrometre.
    assert!(locked.summary.peak_rim_disp.unwrap() < 1e-6);
}

#[test]
fn static_tensions_are_exact() {
    // model.md §8.7 check 3: at rest q(0), p(0) are each side's static stretch, N_c(0) − N_w(0) + F_ff
    // = 0 and N_c(0) = (m_e + rho l) g + F, N_w(0) = (m_ew + rho l_w) g + F_w, to 1e-9 relative
    // (observed ~1e-16: the equilibrium form of §8.5 is exact in statics); the rigid model with a
    // counterweight and the coupled model alike.
    let c = car(0.003);
    let w = c.counterweight_side(400.0, 4.0);
    let m_tot = m_tot_up(&c, &w, 61.0);
    let set = ModelSettings {
        modes: 8,
        time_step: 0.002,
        tail: 0.0,
    };
    for drive in [
        DriveModel::Rigid,
        DriveModel::SpeedLoop(drive(3.0, m_tot, 0.0)),
    ] {
        let model = Model {
            car: c.clone(),
            cwt: Some(w.clone()),
            drive,
        };
        let r = simulate_model(
            &hoistopt::sim::ModeCache::new(),
            &model,
            &seed_profile(),
            TravelDirection::Up,
            &set,
            DEFAULT_RHO_INF,
        )
        .unwrap();
        let (l, lw) = (c.l_bottom(), w.l_top);
        let nc = (c.m_e(l) + c.rho * l) * G + c.f;
        let nw = (w.m_e(lw) + w.rho * lw) * G + w.f;
        let (tc, tw) = (r.series.tension_sheave[0], r.series.tension_cwt[0]);
        assert!(((tc - nc) / nc).abs() < 1e-9, "{tc} vs {nc}");
        assert!(((tw - nw) / nw).abs() < 1e-9, "{tw} vs {nw}");
        let ff = -nc + nw;
        assert!((tc - tw + ff).abs() < 1e-9 * nc);
        assert!(r.series.car_accel_vib[0].abs() < 1e-9);
        let ratio = r.series.traction_ratio[0];
        assert!((ratio - nc.max(nw) / nc.min(nw)).abs() < 1e-12 * ratio);
    }
}

#[test]
fn eccentricity_with_a_locked_sheave_is_a_base_excitation() {
    // model.md §8.7 check 4. A rigid (locked) sheave with eccentricity moves the departure point by
    // δ = e sin Ω t. A one-mode span (N = 1, light rope) is a spring-mass base-excited oscillator:
    // steady state a_vib = −(δ̈ + q̈_1) with amplitude e Ω² / (1 − r²), r = Ω / ω_1, and relative
    // stretch amplitude e r² / (1 − r²). Started on the steady solution, integrated with the
    // trapezoidal rule at 400 steps per forcing period (amplitude error (Ω h)²/12 ≈ 2e-5): at r = 0.1
    // the car follows the base (a_vib ≈ δ̈ = e Ω², no strain); at r = 0.8 it is amplified 2.78×.
    // Both to 1e-3 relative (observed: 3e-5, 1e-4).
    let sys = RopeSystem {
        m: 400.0,
        rho: 1e-6,
        ea: 6e6,
        eta: 0.0,
        rho_c: 0.0,
        travel: 10.0,
        l_top: 50.0,
        l_pit: 0.0,
        f: 0.0,
        c_car: 0.0,
    };
    let l = 50.0;
    let st = SpanState::at_rest(l);
    let om1 = (sys.ea / (l * (sys.m_e(l) + sys.rho * l / 3.0))).sqrt();
    let e = 5e-5;
    for r in [0.1, 0.8] {
        let om = r * om1;
        let h = 2.0 * PI / om / 400.0;
        let g = Galerkin::new(1);
        let coeff = |t: f64| {
            let exc = Excitation {
                disp: e * (om * t).sin(),
                vel: e * om * (om * t).cos(),
                acc: -e * om * om * (om * t).sin(),
            };
            let mut co = Coefficients::default();
            span_coefficients(&sys, st, exc, 0, &mut co);
            (co, exc)
        };
        let mut it = Solver::new(g.single_family(), h, GenAlpha::chung_hulbert(1.0).unwrap());
        it.set_static(&coeff(0.0).0).unwrap();
        let qs = it.q()[0];
        let amp_rel = e * r * r / (1.0 - r * r);
        it.set_state(&coeff(0.0).0, &[qs], &[amp_rel * om]).unwrap();
        let (mut peak_a, mut peak_x) = (0.0f64, 0.0f64);
        for k in 1..=4000 {
            let (co, exc) = coeff(k as f64 * h);
            it.step(&co).unwrap();
            peak_a = peak_a.max((exc.acc + it.qdd()[0]).abs());
            peak_x = peak_x.max((it.q()[0] - qs).abs());
        }
        let expect = e * om * om / (1.0 - r * r);
        let err = (peak_a - expect) / expect;
        eprintln!("r = {r}: a_vib peak {peak_a:.6e} vs {expect:.6e} ({err:+.1e}); stretch {peak_x:.3e} vs {amp_rel:.3e}");
        assert!(err.abs() < 1e-3);
        assert!(((peak_x - amp_rel) / amp_rel).abs() < 1e-3);
    }
}

#[test]
fn energy_of_both_sides_the_sheave_and_the_loop_spring_is_conserved() {
    // model.md §8.7 check 5: fixed lengths, no rope damping, no loop damping (K_p = 0), no
    // excitation: the total energy ½ ẋᵀ M ẋ + ½ (x − x_s)ᵀ K (x − x_s) of both spans, the sheave and
    // the loop spring K_i is a constant of the motion, and the trapezoidal rule (rho_inf = 1)
    // conserves it exactly for a linear time-invariant system. Released from a rim offset of 1 mm
    // and a rope offset, over 20 000 steps of 1 ms (the fast modes ring throughout): drift below
    // 1e-9 relative (observed ~1e-14, rounding).
    let n = 8;
    let c = RopeSystem {
        eta: 0.0,
        ..car(0.0)
    };
    let w = c.counterweight_side(400.0, 4.0);
    let (cst, wst) = (SpanState::at_rest(60.0), SpanState::at_rest(56.0));
    let d = PiDrive {
        k_p: 0.0,
        ..drive(3.0, 1000.0, 0.0)
    };
    let mut co = Coefficients::default();
    coupled_coefficients(
        &c,
        cst,
        &w,
        wst,
        &DriveModel::SpeedLoop(d),
        Excitation::default(),
        0.0,
        &mut co,
    );
    let fam = Galerkin::new(n).coupled_family();
    let asm = fam.assemble(&co);
    let dim = 2 * n + 1;
    let mut it = Solver::new(fam, 0.001, GenAlpha::chung_hulbert(1.0).unwrap());
    it.set_static(&co).unwrap();
    let xs = it.q().to_vec();
    let mut x0 = xs.clone();
    x0[n] += 1e-3;
    x0[1] += 2e-4;
    x0[n + 2] -= 1e-4;
    it.set_state(&co, &x0, &vec![0.0; dim]).unwrap();
    let energy = |x: &[f64], xd: &[f64]| {
        let mut e = 0.0;
        for j in 0..dim {
            for i in 0..dim {
                e += 0.5 * xd[j] * asm.m[j * dim + i] * xd[i]
                    + 0.5 * (x[j] - xs[j]) * asm.k[j * dim + i] * (x[i] - xs[i]);
            }
        }
        e
    };
    let e0 = energy(it.q(), it.qd());
    let mut worst = 0.0f64;
    for _ in 0..20_000 {
        it.step(&co).unwrap();
        worst = worst.max(((energy(it.q(), it.qd()) - e0) / e0).abs());
    }
    eprintln!("energy drift {worst:.2e} of {e0:.4e} J");
    assert!(worst < 1e-9);
}

#[test]
fn coupled_rigid_and_car_only_models_share_the_car_side_when_the_sheave_is_rigid() {
    // With a counterweight and a rigid sheave the two sides are independent (model.md §8, §§1–7):
    // the car-side series must be exactly the car-only model's (bit for bit: the same solver on the
    // same coefficients), and the traction ratio is the ratio of the two sheave tensions.
    let c = car(0.003);
    let w = c.counterweight_side(400.0, 4.0);
    let set = ModelSettings::default();
    let a = simulate_system(
        &hoistopt::sim::ModeCache::new(),
        &c,
        &seed_profile(),
        TravelDirection::Down,
        &set,
        DEFAULT_RHO_INF,
    )
    .unwrap();
    let model = Model {
        car: c.clone(),
        cwt: Some(w),
        drive: DriveModel::Rigid,
    };
    let b = simulate_model(
        &hoistopt::sim::ModeCache::new(),
        &model,
        &seed_profile(),
        TravelDirection::Down,
        &set,
        DEFAULT_RHO_INF,
    )
    .unwrap();
    assert_eq!(a.series.car_accel_vib, b.series.car_accel_vib);
    assert_eq!(a.series.tension_sheave, b.series.tension_sheave);
    assert!(a.series.tension_cwt.is_empty() && a.series.rim_disp.is_empty());
    assert!(b.series.rim_disp.is_empty());
    for ((t, tw), r) in b
        .series
        .tension_sheave
        .iter()
        .zip(&b.series.tension_cwt)
        .zip(&b.series.traction_ratio)
    {
        assert!((r - t.max(*tw) / t.min(*tw)).abs() < 1e-12 * r);
    }
    let max_r = b.series.traction_ratio.iter().cloned().fold(0.0, f64::max);
    assert_eq!(b.summary.max_traction_ratio, Some(max_r));
    let _ = assembly::quasi_static_load(&c, SpanState::at_rest(5.0));
}
