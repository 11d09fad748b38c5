//! The signal the report's vibration plots draw, `comfort::weighted_car_accel`, is the one the
//! vibration checks evaluate: its peak-to-peak values over its regions give the checked figures, and
//! on a steady sine its amplitude is the ISO 2631-1 Wk weight of that frequency.

use hoistopt::comfort::peaks::{peak_to_peak, region_peaks};
use hoistopt::comfort::*;
use hoistopt::motion::{Jerks, Profile};
use std::f64::consts::PI;

/// Frequency of the superposed car vibration [Hz] and its amplitude [m/s²].
const F_VIB: f64 = 1.5;
const A_VIB: f64 = 0.1;

/// A 40 m, 2 m/s, 1 m/s², 1 m/s³ trip with a steady 1.5 Hz, 0.1 m/s² vibration on the commanded
/// acceleration, sampled at 1 kHz (t, car acceleration, vibration, velocity).
fn trip() -> (Profile, [Vec<f64>; 4]) {
    let p = Profile::new(40.0, 2.0, 1.0, Jerks::uniform(1.0)).unwrap();
    let n = (p.flight_time() * 1000.0) as usize + 2000;
    let t: Vec<f64> = (0..n).map(|i| i as f64 * 1e-3).collect();
    let vib: Vec<f64> = t
        .iter()
        .map(|&t| A_VIB * (2.0 * PI * F_VIB * t).sin())
        .collect();
    let a: Vec<f64> = t.iter().zip(&vib).map(|(&t, v)| p.state(t).a + v).collect();
    let v: Vec<f64> = t.iter().map(|&t| p.state(t).v).collect();
    (p, [t, a, vib, v])
}

#[test]
fn the_plotted_signal_gives_the_checked_figures() {
    let (p, [t, a, vib, v]) = trip();
    let signal = RideSignal {
        t: &t,
        car_accel: &a,
        car_accel_vib: &vib,
        velocity: &v,
    };
    let settings = ComfortSettings::default();
    let limits = ComfortLimits {
        vibration_pp: 0.30,
        vibration_a95: 0.20,
        acceleration: 1.5,
    };
    let report = evaluate(&signal, &p, &limits, &settings).unwrap();
    let (tw, aw, regions) = weighted_car_accel(&signal, &p, &settings).unwrap();
    // The regions are the profile's constant-acceleration, cruise and constant-deceleration phases.
    let phases = PhaseSpan::of_profile(&p);
    let want: Vec<(f64, f64)> = CONSTANT_REGION_PHASES
        .iter()
        .map(|&i| (phases[i].start, phases[i].end()))
        .collect();
    assert_eq!(regions, want);
    // Same chain, same numbers: the largest peak-to-peak value over the regions is the checked one.
    let band = settings.pp_dead_band_mps2;
    let pp: Vec<f64> = regions
        .iter()
        .flat_map(|&(a, b)| peak_to_peak(&region_peaks(&aw, &tw, a, b, band)))
        .collect();
    let max = pp.iter().copied().fold(0.0, f64::max);
    assert!(
        (max - report.vibration_pp_max_mps2).abs() <= 1e-12,
        "{max} vs {}",
        report.vibration_pp_max_mps2
    );
    // In the cruise (long after the last jerk corner's transient) the weighted sine's peak-to-peak
    // is 2 A |Wk(1.5 Hz)| (ISO 2631-1 Wk, analog magnitude; the bilinear filter at 2048 Hz is within
    // 1e-4 of it at 1.5 Hz): observed within 0.5 %, asserted within 1.5 %.
    let (c0, c1) = regions[1];
    let mid = peak_to_peak(&region_peaks(&aw, &tw, c0 + 0.5 * (c1 - c0), c1, band));
    let want = 2.0 * A_VIB * wk_magnitude_analog(F_VIB);
    let got = mid.iter().copied().fold(0.0, f64::max);
    assert!((got / want - 1.0).abs() < 0.015, "{got} vs {want}");
}
