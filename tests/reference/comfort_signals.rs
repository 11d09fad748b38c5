//! Ride-quality analysis (src/comfort) on synthetic signals with known answers.

use hoistopt::comfort::filters::warped_frequency;
use hoistopt::comfort::*;
use std::f64::consts::PI;

/// Acceptance tolerance for weighted sine amplitudes and tabulated weights: ISO 2631-1's Wk table is
/// given to three digits, and the bilinear filter warps by up to 0.78 % at 80 Hz.
const ONE_PERCENT: f64 = 0.01;

/// Worst deviation of the bilinear (K = 2 fs, no pre-warping) Wk filter from the analog magnitude over
/// the one-third-octave bands 0.5..80 Hz at the default 2048 Hz: 0.78 % at 80 Hz, because the digital
/// filter shows the analog response at f_a = fs/pi tan(pi f/fs) (80 Hz -> 80.4 Hz), where the 100 Hz
/// band limit already rolls off. Computed independently in Python (|Wk(j 2 pi f_a)| / |Wk(j 2 pi f)|).
const WARP_TOL_2048: f64 = 0.01;

/// Rounding-level agreement of two evaluations of the same rational function (observed at most 6.6e-13
/// relative; 3x).
const EXACT_TOL: f64 = 2e-12;

fn limits() -> ComfortLimits {
    ComfortLimits {
        vibration_pp: 0.30,
        vibration_a95: 0.20,
        acceleration: 1.5,
    }
}

/// Seven contiguous phases with the given durations [s], starting at t = 0.
fn phases(d: [f64; 7]) -> [PhaseSpan; 7] {
    let mut out = [PhaseSpan {
        start: 0.0,
        duration: 0.0,
    }; 7];
    let mut t = 0.0;
    for i in 0..7 {
        out[i] = PhaseSpan {
            start: t,
            duration: d[i],
        };
        t += d[i];
    }
    out
}

/// Samples of `f` on `[0, t_end]` at `fs` [Hz].
fn sample(fs: f64, t_end: f64, f: impl Fn(f64) -> f64) -> (Vec<f64>, Vec<f64>) {
    let n = (t_end * fs).round() as usize + 1;
    let t: Vec<f64> = (0..n).map(|k| k as f64 / fs).collect();
    let x = t.iter().map(|&t| f(t)).collect();
    (t, x)
}

/// One-third-octave band centres 0.5..80 Hz (IEC 61260 base-10: 10^(k/10)).
fn third_octaves() -> Vec<f64> {
    (-3..=19).map(|k| 10f64.powf(k as f64 / 10.0)).collect()
}

#[test]
fn digital_wk_matches_analog_at_third_octaves() {
    let wk = WkParameters::default();
    let fs = ComfortSettings::default().sample_rate_hz;
    let dig = wk.digital(fs);
    for f in third_octaves() {
        let a = wk.magnitude_analog(f);
        let d = dig.response(f).norm();
        assert!(
            (d - a).abs() / a < WARP_TOL_2048,
            "f = {f:.2} Hz: digital {d}, analog {a}"
        );
    }
    // The deviation is the bilinear warping and nothing else: at 256 Hz (where it reaches tens of
    // percent near 80 Hz) the digital magnitude equals the analog one at the warped frequency.
    let dig256 = wk.digital(256.0);
    for f in third_octaves() {
        let d = dig256.response(f).norm();
        let a = wk.magnitude_analog(warped_frequency(f, 256.0));
        assert!((d - a).abs() < EXACT_TOL * a, "f = {f}: {d} vs {a}");
    }
}

#[test]
fn wk_reproduces_the_tabulated_weights() {
    // ISO 2631-1:1997 Table 3, Wk: 0.482 @1, 0.531 @2, 1.039 @5, 1.036 @8, 0.768 @16 Hz.
    let dig = WkParameters::default().digital(ComfortSettings::default().sample_rate_hz);
    for (f, w) in [
        (1.0, 0.482),
        (2.0, 0.531),
        (5.0, 1.039),
        (8.0, 1.036),
        (16.0, 0.768),
    ] {
        let a = wk_magnitude_analog(f);
        let d = dig.response(f).norm();
        assert!((a - w).abs() / w < ONE_PERCENT, "analog Wk({f}) = {a}");
        assert!((d - w).abs() / w < ONE_PERCENT, "digital Wk({f}) = {d}");
    }
}

/// Phases for a vibration test: the first 5 s are one jerk phase (start-up transient of the 0.4 Hz
/// high-pass, decaying as exp(-1.78 t): 1e-4 after 5 s), then a 14 s cruise, the only
/// constant-acceleration region.
fn cruise_only() -> [PhaseSpan; 7] {
    phases([5.0, 0.0, 0.0, 14.0, 1.0, 0.0, 0.0])
}

/// The report of a pure vibration with no commanded motion (`a_cmd ≡ 0`): the car acceleration is the
/// vibration itself, so the analyser's figures and the residual ones must be the same numbers.
fn vib_report(t: &[f64], vib: &[f64], ph: &[PhaseSpan; 7]) -> ComfortReport {
    let z = vec![0.0; t.len()];
    let sig = RideSignal {
        t,
        car_accel: vib,
        car_accel_vib: vib,
        velocity: &z,
    };
    let r =
        evaluate_phases(&sig, ph, &limits(), &ComfortSettings::default()).expect("valid signal");
    assert_same_bits(&r);
    r
}

/// With `a_car = a_vib` sample for sample, both chains run the same filter on the same data: every
/// analyser figure equals its residual counterpart bit for bit.
fn assert_same_bits(r: &ComfortReport) {
    for (name, a, b) in [
        (
            "max",
            r.vibration_pp_max_mps2,
            r.vibration_pp_residual_max_mps2,
        ),
        (
            "a95",
            r.vibration_pp_a95_mps2,
            r.vibration_pp_residual_a95_mps2,
        ),
        (
            "max trip",
            r.vibration_pp_max_trip_mps2,
            r.vibration_pp_residual_max_trip_mps2,
        ),
        (
            "a95 trip",
            r.vibration_pp_a95_trip_mps2,
            r.vibration_pp_residual_a95_trip_mps2,
        ),
    ] {
        assert_eq!(a.to_bits(), b.to_bits(), "{name}: {a} vs residual {b}");
    }
}

#[test]
fn pure_sine_gives_twice_amplitude_times_wk() {
    // p-p of a steady sine A sin(2 pi f t) after weighting is 2 A |Wk(f)| (analog |Wk|; the 2048 Hz
    // digital filter differs by < 0.1 % below 16 Hz and the sampled peak by < 1 - cos(pi 16/2048)).
    let a = 0.2;
    for f in [1.0, 2.0, 5.0, 8.0, 16.0] {
        let (t, x) = sample(2048.0, 20.0, |t| a * (2.0 * PI * f * t).sin());
        let r = vib_report(&t, &x, &cruise_only());
        let want = 2.0 * a * wk_magnitude_analog(f);
        for (name, v) in [
            ("max", r.vibration_pp_max_mps2),
            ("a95", r.vibration_pp_a95_mps2),
        ] {
            assert!(
                (v - want).abs() / want < ONE_PERCENT,
                "f {f} Hz {name}: {v} vs {want}"
            );
        }
        // 14 s cruise at f Hz holds about 2 f 14 half-cycles.
        let expect = 28.0 * f;
        assert!((r.vibration_pp_count as f64 - expect).abs() <= 2.0);
        assert_eq!(r.analysis_rate_hz, 2048.0);
    }
}

#[test]
fn coarse_input_is_resampled_and_still_measured_within_one_percent() {
    // 200 Hz input (coarser than 2048 Hz) is interpolated linearly; for a 5 Hz sine the sampled
    // peaks lie within 1 - cos(pi 5/200) = 0.3 % of the true amplitude.
    let a = 0.1;
    let f = 5.0;
    let (t, x) = sample(200.0, 20.0, |t| a * (2.0 * PI * f * t).sin());
    let r = vib_report(&t, &x, &cruise_only());
    let want = 2.0 * a * wk_magnitude_analog(f);
    assert_eq!(r.analysis_rate_hz, 2048.0);
    assert!((r.vibration_pp_max_mps2 - want).abs() / want < ONE_PERCENT);
}

/// A sine burst of amplitude `a` and frequency `f` on `[t0, t1]` with 0.5 s raised-cosine ramps.
fn burst(t: f64, a: f64, f: f64, t0: f64, t1: f64) -> f64 {
    const RAMP: f64 = 0.5;
    if t <= t0 || t >= t1 {
        return 0.0;
    }
    let w = if t < t0 + RAMP {
        0.5 * (1.0 - (PI * (t - t0) / RAMP).cos())
    } else if t > t1 - RAMP {
        0.5 * (1.0 - (PI * (t1 - t) / RAMP).cos())
    } else {
        1.0
    };
    a * w * (2.0 * PI * f * (t - t0)).sin()
}

#[test]
fn vibration_regions_follow_the_profile_phases() {
    // Seven 4 s phases. Bursts: 0.05 @4 Hz in phase 1, 0.1 @4 Hz in phase 3 (cruise), 0.5 @5 Hz in
    // phase 2 (a jerk phase). Constant-acceleration regions (1, 3, 5) see at most 2 * 0.1 |Wk(4)|; the
    // whole trip sees 2 * 0.5 |Wk(5)|. The 2 s flat tops let the weighting settle (its slowest pole
    // above 1 Hz decays by exp(-11.6 t)); the settling and the sampled-peak error leave at most
    // 1.8e-3 relative (observed); 3x.
    const REGION_TOL: f64 = 5.5e-3;
    let ph = phases([4.0; 7]);
    let sig = |big_in: (f64, f64)| {
        move |t: f64| {
            burst(t, 0.05, 4.0, 4.5, 7.5)
                + burst(t, 0.1, 4.0, 12.5, 15.5)
                + burst(t, 0.5, 5.0, big_in.0, big_in.1)
        }
    };
    let (t, x) = sample(2048.0, 28.0, sig((8.5, 11.5)));
    let r = vib_report(&t, &x, &ph);
    let want_const = 2.0 * 0.1 * wk_magnitude_analog(4.0);
    let want_trip = 2.0 * 0.5 * wk_magnitude_analog(5.0);
    assert!(
        (r.vibration_pp_max_mps2 - want_const).abs() / want_const < REGION_TOL,
        "{} vs {want_const}",
        r.vibration_pp_max_mps2
    );
    assert!((r.vibration_pp_max_trip_mps2 - want_trip).abs() / want_trip < REGION_TOL);
    // The checks use the constant-region figures.
    let c = &r.checks[0];
    assert_eq!(c.name, "vibration_pp");
    assert_eq!(c.value, r.vibration_pp_max_mps2);
    assert!(c.pass && (c.margin - (0.30 - c.value)).abs() < 1e-15);
    // Move the big burst into phase 5 (constant deceleration): now the constant regions see it.
    let (t, x) = sample(2048.0, 28.0, sig((20.5, 23.5)));
    let r = vib_report(&t, &x, &ph);
    assert!((r.vibration_pp_max_mps2 - want_trip).abs() / want_trip < REGION_TOL);
    assert!(!r.checks[0].pass && r.checks[0].margin < 0.0);
    // A zero-duration phase 5 removes that region again (only phases with duration > 0 count).
    let ph_short = phases([4.0, 4.0, 4.0, 4.0, 4.0, 0.0, 8.0]);
    let r = vib_report(&t, &x, &ph_short);
    assert!((r.vibration_pp_max_mps2 - want_const).abs() / want_const < REGION_TOL);
}

/// A smooth up-trip acceleration: raised-cosine ramps (4 s) to +1.0 (plateau 4 s), cruise 4 s, ramps
/// to -0.8 (plateau 6 s). Phases 4, 4, 4, 4, 4, 6, 4 s; the velocity rises to 8 m/s and returns to 0.
fn trip_accel(t: f64) -> f64 {
    let ramp = |tau: f64| 0.5 * (1.0 - (PI * tau / 4.0).cos());
    match t {
        t if t < 4.0 => ramp(t),
        t if t < 8.0 => 1.0,
        t if t < 12.0 => 1.0 - ramp(t - 8.0),
        t if t < 16.0 => 0.0,
        t if t < 20.0 => -0.8 * ramp(t - 16.0),
        t if t < 26.0 => -0.8,
        t if t < 30.0 => -0.8 * (1.0 - ramp(t - 26.0)),
        _ => 0.0,
    }
}

fn motion_report(sign: f64) -> ComfortReport {
    let fs = 500.0;
    let (t, a) = sample(fs, 31.0, |t| sign * trip_accel(t));
    // Commanded velocity by trapezoidal integration of the acceleration.
    let mut v = vec![0.0; t.len()];
    for i in 1..t.len() {
        v[i] = v[i - 1] + 0.5 * (a[i] + a[i - 1]) / fs;
    }
    let z = vec![0.0; t.len()];
    let sig = RideSignal {
        t: &t,
        car_accel: &a,
        car_accel_vib: &z,
        velocity: &v,
    };
    let ph = phases([4.0, 4.0, 4.0, 4.0, 4.0, 6.0, 4.0]);
    evaluate_phases(&sig, &ph, &limits(), &ComfortSettings::default()).unwrap()
}

#[test]
fn motion_metrics_follow_phases_and_ignore_direction() {
    // Plateaus: 1.0 in acceleration, 0.8 in deceleration; the 10 Hz low-pass passes these
    // 0.125 Hz shapes with gain 1 - 1e-8, so max and A95 (the plateau holds 33 % / 43 % of its
    // phase's samples, more than 5 %) are the plateau values within 1e-3.
    // Jerk of a raised-cosine ramp of height h over d: (pi h / 2d) sin(pi tau / d), peak pi/8 for
    // h = 1, d = 4; both low-passes pass it unattenuated (gain 1 - 1e-7 at 0.125 Hz) -> 0.1 %.
    // Velocity: 8 m/s over the 4 s cruise (13 % of the flight), so V95 = v_max.
    // Observed: at most 1.6e-5 (accel max; decel max 1.3e-5, the A95s and v_max at rounding level),
    // jerk 4.4e-7 relative; 3x each.
    const PLATEAU_TOL: f64 = 5e-5;
    const JERK_REL_TOL: f64 = 1.5e-6;
    for sign in [1.0, -1.0] {
        let r = motion_report(sign);
        assert!(
            (r.accel_max_mps2 - 1.0).abs() < PLATEAU_TOL,
            "{}",
            r.accel_max_mps2
        );
        assert!((r.accel_a95_mps2 - 1.0).abs() < PLATEAU_TOL);
        assert!((r.decel_max_mps2 - 0.8).abs() < PLATEAU_TOL);
        assert!((r.decel_a95_mps2 - 0.8).abs() < PLATEAU_TOL);
        assert!(
            (r.jerk_max_mps3 - PI / 8.0).abs() / (PI / 8.0) < JERK_REL_TOL,
            "{}",
            r.jerk_max_mps3
        );
        assert!((r.velocity_max_mps - 8.0).abs() < PLATEAU_TOL);
        assert!((r.v95_mps - r.velocity_max_mps).abs() < 1e-6);
        let acc = &r.checks[2];
        assert_eq!(acc.name, "acceleration");
        assert_eq!(acc.value, r.accel_max_mps2.max(r.decel_max_mps2));
        assert!(acc.pass);
    }
    // Direction independence: the down trip gives the same numbers (to rounding).
    let (up, down) = (motion_report(1.0), motion_report(-1.0));
    assert!((up.accel_max_mps2 - down.accel_max_mps2).abs() < 1e-12);
    assert!((up.decel_a95_mps2 - down.decel_a95_mps2).abs() < 1e-12);
}

#[test]
fn a95_of_a_uniform_ramp_is_its_95_percent_point() {
    // |a| rising linearly 0 -> 1 over the whole 10 s acceleration phase is uniform on [0, 1], so the
    // nearest-rank 95th percentile is 0.95; the 10 Hz Butterworth lags a ramp by sqrt(2)/(2 pi 10 Hz)
    // = 0.0225 s, i.e. 0.00225 in value, and the drop after the phase cannot reach back (causal filter).
    // So A95 = 0.95 - lag and the maximum (at the phase's end) 1 - lag; observed residuals 1.9e-13
    // (the ramp response's transient has decayed long before); 3x.
    const LAG_TOL: f64 = 6e-13;
    let lag = 2f64.sqrt() / (2.0 * PI * 10.0) * 0.1;
    let (t, a) = sample(2048.0, 12.0, |t| if t <= 10.0 { t / 10.0 } else { 0.0 });
    let z = vec![0.0; t.len()];
    let sig = RideSignal {
        t: &t,
        car_accel: &a,
        car_accel_vib: &z,
        velocity: &z,
    };
    let ph = phases([10.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0]);
    let r = evaluate_phases(&sig, &ph, &limits(), &ComfortSettings::default()).unwrap();
    assert!(
        (r.accel_a95_mps2 - (0.95 - lag)).abs() < LAG_TOL,
        "{}",
        r.accel_a95_mps2
    );
    assert!((r.accel_max_mps2 - (1.0 - lag)).abs() < LAG_TOL);
}

#[test]
fn report_serialises_with_the_issue_field_names() {
    // The `comfort` object of docs/outputs.md: these keys must appear in it.
    let r = motion_report(1.0);
    let j = serde_json::to_value(&r).unwrap();
    for key in [
        "vibration_pp_max_mps2",
        "vibration_pp_a95_mps2",
        "accel_max_mps2",
        "accel_a95_mps2",
        "decel_max_mps2",
        "decel_a95_mps2",
        "jerk_max_mps3",
        "velocity_max_mps",
        "v95_mps",
        "checks",
        "settings",
    ] {
        assert!(j.get(key).is_some(), "missing {key}");
    }
    let c = &j["checks"][0];
    for key in ["name", "value", "limit", "margin", "pass"] {
        assert!(c.get(key).is_some(), "missing checks[].{key}");
    }
    assert_eq!(j["settings"]["sample_rate_hz"], 2048.0);
    assert_eq!(j["settings"]["percentile_convention"], "nearest-rank");
}

#[test]
fn a_real_profile_drives_the_regions() {
    // Seed case profile (108 m, 6 m/s, 1 m/s^2, 0.5 m/s^3: 26 s, phases 2/4/2/10/2/4/2 s). The car
    // follows the command exactly (a_car = commanded acceleration, z up for an up trip) plus a 0.05
    // m/s^2, 3 Hz vibration during the cruise only. Expected: accel/decel max = a_max = 1, jerk max
    // from the vibration (below), v_max = V95 = 6, and the cruise p-p
    // 2 * 0.05 |Wk(3)| within 2 % (settling of the burst's ramps, see vibration_regions test).
    use hoistopt::motion::{Jerks, Profile};
    let prof = Profile::new(108.0, 6.0, 1.0, Jerks::uniform(0.5)).unwrap();
    let ph = PhaseSpan::of_profile(&prof);
    assert!((ph[3].duration - 10.0).abs() < 1e-9);
    let fs = 500.0;
    let (t, a) = sample(fs, 28.0, |t| prof.state(t).a);
    let v: Vec<f64> = t.iter().map(|&t| prof.state(t).v).collect();
    let vib: Vec<f64> = t
        .iter()
        .map(|&t| burst(t, 0.05, 3.0, ph[3].start, ph[3].end()))
        .collect();
    let car: Vec<f64> = a.iter().zip(&vib).map(|(a, w)| a + w).collect();
    let sig = RideSignal {
        t: &t,
        car_accel: &car,
        car_accel_vib: &vib,
        velocity: &v,
    };
    let r = evaluate(&sig, &prof, &limits(), &ComfortSettings::default()).unwrap();
    // The 3 Hz vibration rides on the cruise, not on the acceleration plateaus: 0.1 % for the
    // plateau values (10 Hz low-pass passes the profile shape; the vibration is outside the phases).
    assert!(
        (r.accel_max_mps2 - 1.0).abs() < 1e-3,
        "{}",
        r.accel_max_mps2
    );
    assert!(
        (r.decel_max_mps2 - 1.0).abs() < 1e-3,
        "{}",
        r.decel_max_mps2
    );
    // The largest jerk is the vibration's: 2 pi f A through the 10 Hz and 5 Hz second-order
    // Butterworth magnitudes 1/sqrt(1 + (f/fc)^4) = 0.99596 and 0.94029 at 3 Hz: 0.88268 m/s^3, larger
    // than the profile's 0.5 (plus < 10 % filter overshoot). 1 %: digital vs analog filters and the
    // central difference differ by < 1e-4 at 3 Hz, the burst ramps by less (flat top 9 s).
    let h = |fc: f64| 1.0 / (1.0 + (3.0f64 / fc).powi(4)).sqrt();
    let want_jerk = 2.0 * PI * 3.0 * 0.05 * h(10.0) * h(5.0);
    assert!(
        (r.jerk_max_mps3 - want_jerk).abs() / want_jerk < ONE_PERCENT,
        "{} vs {want_jerk}",
        r.jerk_max_mps3
    );
    assert!((r.velocity_max_mps - 6.0).abs() < 1e-9);
    assert!((r.v95_mps - 6.0).abs() < 1e-9);
    // The residual (a_vib alone) is the burst's: 2 * 0.05 |Wk(3)| within 2 % (settling of the burst's
    // ramps, see the region test).
    let want = 2.0 * 0.05 * wk_magnitude_analog(3.0);
    assert!(
        (r.vibration_pp_residual_max_mps2 - want).abs() / want < 0.02,
        "{} vs {want}",
        r.vibration_pp_residual_max_mps2
    );
    // The analyser's figure weights a_car: the burst plus the jerk corners' Wk transients that ride into
    // the cruise, so it is larger (observed 0.0880 against 0.0765) and equals the independent analog
    // Wk + RK4 reference of the same continuous a_car (see the next test).
    // The reference runs at the 2048 Hz analysis rate on the continuous signal; the crate sees the
    // 500 Hz samples interpolated linearly to 2048 Hz, an error of at most h^2/8 |a''| = 8.9e-6 m/s^2
    // for the 3 Hz burst (1e-4 of the figure): observed 9.7e-5 relative; 3x.
    const RESAMPLED_REF_TOL: f64 = 3e-4;
    let (_, regions) = seed_profile();
    let fa = r.analysis_rate_hz;
    let n = (28.0 * fa).round() as usize + 1;
    let y = wk_analog_response(fa, n, |t| {
        prof.state(t).a + burst(t, 0.05, 3.0, ph[3].start, ph[3].end())
    });
    let (want_car, _) = region_pp(&y, fa, &regions);
    assert!(r.vibration_pp_max_mps2 > r.vibration_pp_residual_max_mps2);
    assert!(
        (r.vibration_pp_max_mps2 - want_car).abs() / want_car < RESAMPLED_REF_TOL,
        "{} vs {want_car}",
        r.vibration_pp_max_mps2
    );
    assert!(r.checks.iter().all(|c| c.pass));
}

/// Agreement of the crate's digital `Wk` chain with the analog RK4 reference on a smooth trip signal
/// (relative): the bilinear transform warps the sub-10 Hz content that dominates by
/// (pi f/fs)^2/3 < 1e-4 at 2048 Hz, RK4 at h = 1/(16 fs) is far more accurate, and the input is sampled
/// at the same instants. Observed 3.9e-7 (the seed profile alone, max and A95); 3x.
const REF_TOL: f64 = 1.2e-6;

/// One analog second-order section `(b2 s² + b1 s + b0) / (s² + a1 s + a0)` in controllable canonical
/// form: state `(x1, x2)`, `x1' = x2`, `x2' = u − a0 x1 − a1 x2`,
/// `y = (b0 − b2 a0) x1 + (b1 − b2 a1) x2 + b2 u`.
#[derive(Clone, Copy)]
struct Section {
    b: [f64; 3],
    a: [f64; 2],
}

/// ISO 2631-1:1997 Annex A `Wk` written out from the standard's formulas with its Table A.2 values,
/// each factor multiplied through to monic form (an independent transcription, not the crate's):
/// `H_h = s²/(s² + ω1/Q1 s + ω1²)`, `H_l = ω2²/(s² + ω2/Q2 s + ω2²)`,
/// `H_t = (ω4²/ω3 s + ω4²)/(s² + ω4/Q4 s + ω4²)`, `H_s = (s² + ω5/Q5 s + ω5²)/(s² + ω6/Q6 s + ω6²)`.
fn wk_sections_iso() -> [Section; 4] {
    let w = |f: f64| 2.0 * PI * f;
    let (w1, w2, w3, w4, w5, w6) = (w(0.4), w(100.0), w(12.5), w(12.5), w(2.37), w(3.35));
    let q12 = 1.0 / 2f64.sqrt();
    let (q4, q5, q6) = (0.63, 0.91, 0.91);
    [
        Section {
            b: [1.0, 0.0, 0.0],
            a: [w1 / q12, w1 * w1],
        },
        Section {
            b: [0.0, 0.0, w2 * w2],
            a: [w2 / q12, w2 * w2],
        },
        Section {
            b: [0.0, w4 * w4 / w3, w4 * w4],
            a: [w4 / q4, w4 * w4],
        },
        Section {
            b: [1.0, w5 / q5, w5 * w5],
            a: [w6 / q6, w6 * w6],
        },
    ]
}

/// State derivative of the analog `Wk` cascade (8 states) for input `u`, and its output.
fn wk_rates(secs: &[Section; 4], x: &[f64; 8], u: f64) -> ([f64; 8], f64) {
    let mut dx = [0.0; 8];
    let mut y = u;
    for (k, s) in secs.iter().enumerate() {
        let (x1, x2) = (x[2 * k], x[2 * k + 1]);
        let [b2, b1, b0] = s.b;
        let [a1, a0] = s.a;
        dx[2 * k] = x2;
        dx[2 * k + 1] = y - a0 * x1 - a1 * x2;
        y = (b0 - b2 * a0) * x1 + (b1 - b2 * a1) * x2 + b2 * y;
    }
    (dx, y)
}

/// The analog `Wk` response to the continuous input `u(t)`, started at rest (`u(0) = 0`), by classical
/// RK4 with `SUBSTEPS` steps per output sample; returned at `t_k = k / fs`, `k = 0..n`. RK4 with
/// h = 1/(16 fs) puts h |λ| ≤ 0.02 for the fastest (100 Hz) pole: its error is far below the
/// tolerances below.
fn wk_analog_response(fs: f64, n: usize, u: impl Fn(f64) -> f64) -> Vec<f64> {
    const SUBSTEPS: usize = 16;
    let secs = wk_sections_iso();
    let h = 1.0 / (fs * SUBSTEPS as f64);
    let mut x = [0.0; 8];
    let mut out = Vec::with_capacity(n);
    let add = |x: &[f64; 8], d: &[f64; 8], c: f64| {
        let mut r = *x;
        for i in 0..8 {
            r[i] += c * d[i];
        }
        r
    };
    for k in 0..n {
        let t0 = k as f64 / fs;
        out.push(wk_rates(&secs, &x, u(t0)).1);
        for m in 0..SUBSTEPS {
            let t = t0 + m as f64 * h;
            let (k1, _) = wk_rates(&secs, &x, u(t));
            let (k2, _) = wk_rates(&secs, &add(&x, &k1, h / 2.0), u(t + h / 2.0));
            let (k3, _) = wk_rates(&secs, &add(&x, &k2, h / 2.0), u(t + h / 2.0));
            let (k4, _) = wk_rates(&secs, &add(&x, &k3, h), u(t + h));
            for i in 0..8 {
                x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
    }
    out
}

/// Max and nearest-rank A95 of the half-cycle p-p values of `y` (samples at `k / fs`) over the
/// `regions` [s, s]: the definition in docs/checks.md ("peaks" and "regions" rows), written out
/// directly. Each region's samples, with the signal at its two ends linearly interpolated, are a
/// record of their own; a sample with `|y| ≤ d` (the default
/// dead band `d` = 0.5 mm/s²) belongs to no segment, a segment runs while the samples beyond the band
/// keep one sign, its peak is its largest `|y|`, and the first and last segment of the record count
/// (clipped to the region).
fn region_pp(y: &[f64], fs: f64, regions: &[(f64, f64)]) -> (f64, f64) {
    let d = ComfortSettings::default().pp_dead_band_mps2;
    let mut pp: Vec<f64> = Vec::new();
    for &(a, b) in regions {
        // The signed peak of each segment of the region's record, in time order.
        let mut peaks: Vec<f64> = Vec::new();
        // The signal at the region's ends, linearly interpolated, then its samples inside.
        let at = |tq: f64| {
            let k = ((tq * fs).floor() as usize).min(y.len() - 2);
            let w = tq * fs - k as f64;
            y[k] + w * (y[k + 1] - y[k])
        };
        let inside = y
            .iter()
            .enumerate()
            .filter(|&(i, _)| (a..=b).contains(&(i as f64 / fs)))
            .map(|(_, &v)| v);
        let record: Vec<f64> = std::iter::once(at(a))
            .chain(inside)
            .chain(std::iter::once(at(b)))
            .collect();
        for v in record {
            if v.abs() <= d {
                continue;
            }
            match peaks.last_mut() {
                Some(p) if p.signum() == v.signum() => {
                    if v.abs() > p.abs() {
                        *p = v;
                    }
                }
                _ => peaks.push(v),
            }
        }
        pp.extend(peaks.windows(2).map(|w| w[0].abs() + w[1].abs()));
    }
    pp.sort_by(|a, b| a.total_cmp(b));
    let max = pp.last().copied().unwrap_or(0.0);
    let rank = ((95.0 * pp.len() as f64) / 100.0).ceil() as usize;
    let a95 = if pp.is_empty() {
        0.0
    } else {
        pp[rank.clamp(1, pp.len()) - 1]
    };
    (max, a95)
}

/// The seed trip (108 m, 6 m/s, 1 m/s², jerk 0.5 m/s³: phases 2/4/2/10/2/4/2 s) and its zero-jerk
/// regions.
fn seed_profile() -> (hoistopt::motion::Profile, Vec<(f64, f64)>) {
    use hoistopt::motion::{Jerks, Profile};
    let prof = Profile::new(108.0, 6.0, 1.0, Jerks::uniform(0.5)).unwrap();
    let ph = PhaseSpan::of_profile(&prof);
    let regions = [1usize, 3, 5]
        .iter()
        .map(|&i| (ph[i].start, ph[i].end()))
        .collect();
    (prof, regions)
}

#[test]
fn the_vibration_metric_weights_the_car_acceleration_not_the_residual() {
    // A car that follows its command exactly: a_car = a_cmd, a_vib ≡ 0. An analyser on the car floor
    // sees the profile itself through Wk: each jerk corner starts a transient of the 0.4 Hz high-pass
    // (the ramp j t through s²/(s² + √2 ω1 s + ω1²) leaves j/ω_d e^(−ζ ω1 t) sin(ω_d t), peak
    // ≈ 0.46 j/ω_d ≈ 0.13 m/s² before the other factors) that reaches into the constant regions, so
    // vibration_pp > 0, while the residual has nothing to weight and is exactly 0.
    // Expected value: the analog Wk (transcribed from ISO 2631-1 Annex A) integrated by RK4 on the
    // continuous profile acceleration, peaks and regions counted by a separate direct implementation.
    // Tolerance: REF_TOL (observed 3.9e-7 relative for both max and A95).
    let (prof, regions) = seed_profile();
    let fs = 2048.0;
    let (t, a) = sample(fs, 28.0, |t| prof.state(t).a);
    let v: Vec<f64> = t.iter().map(|&t| prof.state(t).v).collect();
    let z = vec![0.0; t.len()];
    let sig = RideSignal {
        t: &t,
        car_accel: &a,
        car_accel_vib: &z,
        velocity: &v,
    };
    let r = evaluate(&sig, &prof, &limits(), &ComfortSettings::default()).unwrap();
    let y = wk_analog_response(fs, t.len(), |t| prof.state(t).a);
    let (want_max, want_a95) = region_pp(&y, fs, &regions);
    // The transients leave few half-cycles beyond the 0.5 mm/s² band in the regions (observed three
    // p-p values, six without the band): the A95 of so few values by nearest rank is the maximum.
    assert_eq!(r.vibration_pp_count, 3);
    // Order of magnitude: 0.13 m/s^2 from the high-pass times the 0.5 low-frequency gain of the upward
    // step, less the part of the swing before the corner: a few hundredths (observed 0.0488).
    assert!(
        want_max > 0.02,
        "the reference sees the jerk transients: {want_max}"
    );
    assert!(
        (r.vibration_pp_max_mps2 - want_max).abs() / want_max < REF_TOL,
        "{} vs {want_max}",
        r.vibration_pp_max_mps2
    );
    assert!(
        (r.vibration_pp_a95_mps2 - want_a95).abs() / want_a95 < REF_TOL,
        "{} vs {want_a95}",
        r.vibration_pp_a95_mps2
    );
    // The check and the residual: the check uses the analyser's figure; the residual is exactly 0.
    assert_eq!(r.checks[0].value, r.vibration_pp_max_mps2);
    assert_eq!(r.checks[1].value, r.vibration_pp_a95_mps2);
    for x in [
        r.vibration_pp_residual_max_mps2,
        r.vibration_pp_residual_a95_mps2,
        r.vibration_pp_residual_max_trip_mps2,
        r.vibration_pp_residual_a95_trip_mps2,
    ] {
        assert_eq!(x, 0.0);
    }
}

#[test]
fn a_constant_velocity_signal_gives_the_same_figure_in_both_metrics() {
    // Cruise only (a_cmd ≡ 0): a_car = a_vib, a 0.08 m/s^2 burst at 4 Hz. Both metrics run the same
    // chain on the same samples and agree bit for bit; the figure is the steady-sine value
    // 2 A |Wk(4 Hz)| within the burst's settling and sampled-peak error (as in the region test: 0.5 s
    // raised-cosine ramps, 12 s flat top; observed 6.3e-4 relative; 3x).
    const SINE_TOL: f64 = 1.9e-3;
    let (t, x) = sample(2048.0, 20.0, |t| burst(t, 0.08, 4.0, 5.5, 18.5));
    let r = vib_report(&t, &x, &cruise_only());
    assert_same_bits(&r);
    let want = 2.0 * 0.08 * wk_magnitude_analog(4.0);
    assert!(
        (r.vibration_pp_max_mps2 - want).abs() / want < SINE_TOL,
        "{} vs {want}",
        r.vibration_pp_max_mps2
    );
}

#[test]
fn arrival_vibration_is_the_weighted_ring_down_after_arrival() {
    // A car ringing freely at the landing: a_car = A e^(−ζ ω (t − t0)) sin(ω (t − t0)) from t0 = 17 s,
    // 3 s before arrival (the end of the last phase, 20 s: the Wk filter's start-up transient of the
    // ring is then gone), and a small 0.02 m/s² sine before t0. A lightly damped sine through the
    // linear Wk filter keeps its frequency and envelope, so the weighted signal's max − min in the
    // 2 s after arrival is that of its first peak and trough, 2 A |Wk(f)| e^(−ζ ω (t_p − t0)) with
    // t_p within a half-period after arrival (analog |Wk|, as in the pure-sine test). f = 2 Hz,
    // ζ = 0.002: the envelope changes by 0.6 % over that half-period; observed 0.23 % below the
    // envelope at arrival + a quarter period; tolerance 0.7 %.
    let (a, f, zeta, t0) = (0.2, 2.0, 0.002, 17.0);
    let w = 2.0 * PI * f;
    let ring = |t: f64| {
        if t < t0 {
            0.02 * (w * (t - t0)).sin()
        } else {
            a * (-zeta * w * (t - t0)).exp() * (w * (t - t0)).sin()
        }
    };
    let ph = cruise_only();
    let arrival = ph[6].start + ph[6].duration;
    assert_eq!(arrival, 20.0);
    let (t, x) = sample(2048.0, 25.0, ring);
    let r = vib_report(&t, &x, &ph);
    let want = 2.0 * a * wk_magnitude_analog(f) * (-zeta * w * (arrival + 0.25 / f - t0)).exp();
    eprintln!(
        "arrival p-p {} against {want} m/s²",
        r.arrival_vibration_pp_mps2
    );
    assert!(
        (r.arrival_vibration_pp_mps2 / want - 1.0).abs() < 0.007,
        "{} against {want} m/s²",
        r.arrival_vibration_pp_mps2
    );
    assert_eq!(r.arrival_window_s, ARRIVAL_WINDOW_S);
    // A signal that ends 1 s after arrival covers only that second, and says so.
    let (t, x) = sample(2048.0, 21.0, ring);
    let r = vib_report(&t, &x, &ph);
    assert!(
        (r.arrival_window_s - 1.0).abs() < 1e-9,
        "{}",
        r.arrival_window_s
    );
    assert!((r.arrival_vibration_pp_mps2 / want - 1.0).abs() < 0.007);
    // Without a ring after arrival the figure is the small sine's (0.02 m/s² continued).
    let (t, x) = sample(2048.0, 25.0, |t| 0.02 * (w * t).sin());
    let r = vib_report(&t, &x, &ph);
    let small = 2.0 * 0.02 * wk_magnitude_analog(f);
    assert!((r.arrival_vibration_pp_mps2 / small - 1.0).abs() < 0.01);
}

#[test]
fn simulated_trips_report_the_arrival_figures_over_the_whole_tail() {
    // Every shipped problem simulates 2 s of tail at rest after arrival (`[model] tail`, default
    // 2 s), so the arrival window is covered in full; the d_dyn figure is the largest |d_dyn| of
    // the simulated samples from the flight time to 2 s later (recomputed here from the series),
    // and the car, ringing on its rope at the landing, shows both a displacement and a vibration.
    use hoistopt::assess::{evaluate_case, simulate};
    use hoistopt::problem::Problem;
    let p = Problem::from_toml_str(&crate::hardening::seed_nominal_text()).unwrap();
    let d = p.baseline.clone().unwrap();
    let case = &p.cases[0];
    let (res, _) = evaluate_case(&p, &d, case, &p.model, &ComfortSettings::default()).unwrap();
    let r = simulate(&p, &d, case, &p.model).unwrap();
    let s = &r.series;
    let t_arr = r.profile.flight_time();
    assert!(s.t[s.t.len() - 1] >= t_arr + ARRIVAL_WINDOW_S - 1e-9);
    assert!((res.comfort.arrival_window_s - ARRIVAL_WINDOW_S).abs() < 1e-9);
    let want =
        s.t.iter()
            .zip(&s.disp_dyn)
            .filter(|(&t, _)| t >= t_arr && t <= t_arr + ARRIVAL_WINDOW_S)
            .fold(0.0f64, |m, (_, d)| m.max(d.abs()));
    assert_eq!(res.comfort.arrival_d_dyn_max_m, Some(want));
    assert!(want > 0.0 && res.comfort.arrival_vibration_pp_mps2 > 0.0);
    eprintln!(
        "seed {}: arrival d_dyn {want} m, p-p {} m/s²",
        case.label(),
        res.comfort.arrival_vibration_pp_mps2
    );
}
