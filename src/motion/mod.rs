//! Jerk-limited rest-to-rest motion profile (seven phases), docs/model.md §2.
//!
//! # Equation
//!
//! The drive commands the travel `s(t)`, `0 ≤ s ≤ H` (docs/model.md §2), as a piecewise-cubic polynomial
//! whose third derivative, the jerk, is piecewise constant over seven phases:
//!
//! | phase | jerk  | what happens                              |
//! |-------|-------|-------------------------------------------|
//! | 0     | `+j1` | acceleration rises from 0 to `a_p`        |
//! | 1     | `0`   | constant acceleration `a_p`               |
//! | 2     | `-j2` | acceleration falls from `a_p` to 0        |
//! | 3     | `0`   | cruise at the peak velocity `v_p`         |
//! | 4     | `-j3` | deceleration rises from 0 to `a_d`        |
//! | 5     | `0`   | constant deceleration `a_d`               |
//! | 6     | `+j4` | deceleration falls from `a_d` to 0        |
//!
//! Inside a phase starting at `t_k` with state `(s_k, v_k, a_k)` and jerk `j_k`, with `τ = t − t_k`:
//! `s = s_k + v_k τ + a_k τ²/2 + j_k τ³/6`, `v = v_k + a_k τ + j_k τ²/2`, `a = a_k + j_k τ`.
//!
//! # Time-optimal peaks
//!
//! For a peak velocity `v_p`, the acceleration half is fastest with the largest admissible peak
//! acceleration `a_p = min(a_max, sqrt(2 v_p j1 j2 / (j1 + j2)))` (the square root is the peak at
//! which the two jerk ramps alone gain `v_p`, i.e. no constant-acceleration phase). Its duration is
//! `T_a = v_p/a_p + a_p (1/j1 + 1/j2)/2`. The deceleration half is the time reverse of an
//! acceleration with jerks `(j4, j3)`, so `a_d = min(a_max, sqrt(2 v_p j3 j4 / (j3 + j4)))`.
//! The distance `D(v_p)` used by both halves is strictly increasing in `v_p`; if `D(v_max) ≤ H` the
//! profile cruises at `v_max` for `(H − D(v_max))/v_max`, otherwise `v_p < v_max` solves
//! `D(v_p) = H` (no cruise). With uniform jerk `j` this has closed forms:
//!
//! * both limits reached (`v ≥ a²/j`, `H ≥ v (v/a + a/j)`): `T = H/v + v/a + a/j`;
//! * `a_max` reached, `v_max` not (`2a³/j² ≤ H`): `v_p = (a/2)(sqrt(a²/j² + 4H/a) − a/j)`,
//!   `T = 2 (v_p/a + a/j)`;
//! * neither reached: `v_p = (H sqrt(j)/2)^(2/3)`, `T = 4 (H/(2j))^(1/3)`;
//! * `v_max` reached, `a_max` not (`v < a²/j`): `T = H/v + 2 sqrt(v/j)`.
//!
//! With four different corner jerks `D(v_p) = H` is solved by bisection (monotone 1-D solve). The
//! solution kept is always the lower bracket (`D(v_p) ≤ H`), and the remaining `H − D(v_p)` (a few
//! rounding units) goes into the cruise phase, so the profile ends at `H` up to floating-point
//! rounding of the phase accumulation ([`END_DISTANCE_TOL_M`]).
//!
//! # Coordinates and assumptions
//!
//! `s` is measured along the travel from the start landing (0) to the destination (H) whatever the
//! direction; the simulator applies the direction. Rest-to-rest: `s = v = a = 0` at `t ≤ 0` and
//! `s = H, v = a = 0` at `t ≥ T`. The same `a_max` bounds acceleration and deceleration
//! (`drive.acceleration` of the problem file). Source: docs/model.md §2, seed paper (26 s trip
//! for 108 m, 6 m/s, 1 m/s², 0.5 m/s³).

use serde::Serialize;

/// Corner jerks of the profile [m/s³]: `[j1, j2, j3, j4]` — j1 starts the acceleration, j2 ends it,
/// j3 starts the deceleration, j4 ends it. All strictly positive (magnitudes).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Jerks(pub [f64; 4]);

impl Jerks {
    /// The same jerk at all four corners [m/s³].
    pub fn uniform(j: f64) -> Jerks {
        Jerks([j; 4])
    }

    /// True when all four corner jerks are equal.
    pub fn is_uniform(&self) -> bool {
        self.0.iter().all(|&j| j == self.0[0])
    }

    /// The largest corner jerk magnitude [m/s³].
    pub fn max(&self) -> f64 {
        self.0.iter().copied().fold(f64::NEG_INFINITY, f64::max)
    }
}

/// Bound on `|s(T⁻) − H|` \[m\]: the polynomial end position differs from `H` only by rounding in the
/// accumulation of seven phase states (a few ulps of `H`, far below 1 nm for lift travels ≤ 10 km).
/// [`Profile::state`] returns exactly `H` for `t ≥ T`.
pub const END_DISTANCE_TOL_M: f64 = 1e-9;

/// Why a profile cannot be built: a non-positive or non-finite input.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MotionError {
    /// Travel `H` not positive and finite.
    #[error("travel = {0} m: must be positive and finite")]
    Travel(f64),
    /// Speed limit `v_max` not positive and finite.
    #[error("v_max = {0} m/s: must be positive and finite")]
    Speed(f64),
    /// Acceleration limit `a_max` not positive and finite.
    #[error("a_max = {0} m/s^2: must be positive and finite")]
    Acceleration(f64),
    /// Corner jerk `j{corner}` (1..=4) not positive and finite.
    #[error("j{corner} = {value} m/s^3: must be positive and finite")]
    Jerk {
        /// Corner number, 1..=4 (j1 starts the acceleration ... j4 ends the deceleration).
        corner: usize,
        /// The offending value [m/s³].
        value: f64,
    },
    /// The inputs are valid but so extreme that the profile overflows or underflows `f64`.
    #[error(
        "travel = {travel} m, v_max = {v_max} m/s, a_max = {a_max} m/s^2: profile not representable in f64"
    )]
    Degenerate {
        /// Travel \[m\].
        travel: f64,
        /// Speed limit [m/s].
        v_max: f64,
        /// Acceleration limit [m/s²].
        a_max: f64,
    },
}

/// One phase of the profile.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Phase {
    /// Start time \[s\] from departure.
    pub start: f64,
    /// Duration \[s\], ≥ 0 (0 when the phase is absent, e.g. no cruise on a short trip).
    pub duration: f64,
    /// Jerk during the phase [m/s³], signed.
    pub jerk: f64,
}

/// Commanded kinematics at one instant, along the travel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Kinematics {
    /// Travel from the start landing \[m\], in `0..=H`.
    pub s: f64,
    /// Velocity along the travel [m/s], ≥ 0.
    pub v: f64,
    /// Acceleration along the travel [m/s²].
    pub a: f64,
    /// Jerk along the travel [m/s³].
    pub j: f64,
}

impl Kinematics {
    const fn rest(s: f64) -> Kinematics {
        Kinematics {
            s,
            v: 0.0,
            a: 0.0,
            j: 0.0,
        }
    }
}

/// A time-optimal jerk-limited rest-to-rest profile (see the module documentation).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Profile {
    /// Travel H \[m\].
    travel: f64,
    /// Speed limit [m/s].
    v_max: f64,
    /// Acceleration/deceleration limit [m/s²].
    a_max: f64,
    /// Corner jerks [m/s³].
    jerks: Jerks,
    /// The seven phases.
    phases: [Phase; 7],
    /// State `(s [m], v [m/s], a [m/s²])` at the start of each phase.
    #[serde(skip)]
    starts: [[f64; 3]; 7],
    /// Flight time T \[s\].
    flight_time: f64,
    /// Peak velocity v_p [m/s].
    peak_velocity: f64,
    /// Peak acceleration a_p [m/s²].
    peak_acceleration: f64,
    /// Peak deceleration magnitude a_d [m/s²].
    peak_deceleration: f64,
}

/// One half of the profile written as an acceleration from rest to `v_p`: a jerk ramp `j_rise` up to
/// `a_peak`, a constant-acceleration stretch, a ramp `j_fall` back to zero.
#[derive(Debug, Clone, Copy)]
struct Half {
    /// Peak acceleration [m/s²].
    a_peak: f64,
    /// Duration of the rising ramp \[s\].
    t_rise: f64,
    /// Duration of the constant-acceleration stretch \[s\].
    t_const: f64,
    /// Duration of the falling ramp \[s\].
    t_fall: f64,
}

impl Half {
    /// The fastest half reaching `v_p` from rest with `|a| ≤ a_max` and the two ramp jerks.
    fn new(v_p: f64, a_max: f64, j_rise: f64, j_fall: f64) -> Half {
        // Peak acceleration at which the two ramps alone gain v_p: a²/(2 j_rise) + a²/(2 j_fall) = v_p.
        let a_ramps = (v_p * 2.0 * j_rise * j_fall / (j_rise + j_fall)).sqrt();
        let (a_peak, t_const) = if a_ramps <= a_max {
            (a_ramps, 0.0)
        } else {
            let t = v_p / a_max - 0.5 * a_max * (1.0 / j_rise + 1.0 / j_fall);
            (a_max, t.max(0.0))
        };
        Half {
            a_peak,
            t_rise: a_peak / j_rise,
            t_const,
            t_fall: a_peak / j_fall,
        }
    }

    /// Distance covered \[m\] (integrates the three phases with [`advance`]).
    fn distance(&self, j_rise: f64, j_fall: f64) -> f64 {
        let mut x = [0.0; 3];
        x = advance(x, j_rise, self.t_rise);
        x = advance(x, 0.0, self.t_const);
        x = advance(x, -j_fall, self.t_fall);
        x[0]
    }
}

/// Exact cubic step of the state `(s, v, a)` under constant jerk `j` for `dt` \[s\].
fn advance([s, v, a]: [f64; 3], j: f64, dt: f64) -> [f64; 3] {
    [
        s + dt * (v + dt * (a / 2.0 + dt * j / 6.0)),
        v + dt * (a + dt * j / 2.0),
        a + dt * j,
    ]
}

/// Distance \[m\] of both halves at peak velocity `v_p` (no cruise); strictly increasing in `v_p`.
fn both_halves_distance(v_p: f64, a_max: f64, [j1, j2, j3, j4]: [f64; 4]) -> f64 {
    // The deceleration half is the time reverse of an acceleration with ramps j4 then j3.
    Half::new(v_p, a_max, j1, j2).distance(j1, j2) + Half::new(v_p, a_max, j4, j3).distance(j4, j3)
}

/// Closed-form peak velocity of a short trip (`D(v_max) > H`) with uniform jerk `j` [m/s].
fn uniform_short_trip_peak(travel: f64, a_max: f64, j: f64) -> f64 {
    if travel >= 2.0 * a_max.powi(3) / (j * j) {
        // a_max reached: H = v (v/a + a/j)  ⇒  v = (a/2)(sqrt(a²/j² + 4H/a) − a/j).
        let r = a_max / j;
        0.5 * a_max * ((r * r + 4.0 * travel / a_max).sqrt() - r)
    } else {
        // a_max not reached: H = 2 v^(3/2)/sqrt(j)  ⇒  v = (H sqrt(j)/2)^(2/3).
        (travel * j.sqrt() / 2.0).powf(2.0 / 3.0)
    }
}

/// Largest `v` in `(0, hi)` with `D(v) ≤ H` by bisection, given `D(hi) > H` [m/s].
fn bisect_peak(travel: f64, a_max: f64, j: [f64; 4], hi: f64) -> f64 {
    let (mut lo, mut hi) = (0.0_f64, hi);
    // 1100 halvings reach the ulp of any finite bracket; the loop stops earlier when mid stalls.
    for _ in 0..1100 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if both_halves_distance(mid, a_max, j) <= travel {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

impl Profile {
    /// The time-optimal profile over `travel` \[m\] with speed limit `v_max` [m/s], acceleration and
    /// deceleration limit `a_max` [m/s²] and corner jerks `jerks` [m/s³].
    pub fn new(travel: f64, v_max: f64, a_max: f64, jerks: Jerks) -> Result<Profile, MotionError> {
        let ok = |x: f64| x.is_finite() && x > 0.0;
        if !ok(travel) {
            return Err(MotionError::Travel(travel));
        }
        if !ok(v_max) {
            return Err(MotionError::Speed(v_max));
        }
        if !ok(a_max) {
            return Err(MotionError::Acceleration(a_max));
        }
        if let Some(i) = jerks.0.iter().position(|&j| !ok(j)) {
            return Err(MotionError::Jerk {
                corner: i + 1,
                value: jerks.0[i],
            });
        }
        let degenerate = MotionError::Degenerate {
            travel,
            v_max,
            a_max,
        };
        let j = jerks.0;

        let v_p = if both_halves_distance(v_max, a_max, j) <= travel {
            v_max
        } else if jerks.is_uniform() {
            // Closed form, then nudged down (a few ulps at most) until it does not overshoot H.
            let mut v = uniform_short_trip_peak(travel, a_max, j[0]).min(v_max);
            let mut tries = 0;
            while both_halves_distance(v, a_max, j) > travel && tries < 16 {
                v *= 1.0 - 4.0 * f64::EPSILON;
                tries += 1;
            }
            if both_halves_distance(v, a_max, j) > travel {
                bisect_peak(travel, a_max, j, v_max)
            } else {
                v
            }
        } else {
            bisect_peak(travel, a_max, j, v_max)
        };
        if !ok(v_p) {
            return Err(degenerate);
        }

        let acc = Half::new(v_p, a_max, j[0], j[1]);
        let dec = Half::new(v_p, a_max, j[3], j[2]);
        let t_cruise =
            ((travel - acc.distance(j[0], j[1]) - dec.distance(j[3], j[2])) / v_p).max(0.0);
        let spec = [
            (acc.t_rise, j[0]),
            (acc.t_const, 0.0),
            (acc.t_fall, -j[1]),
            (t_cruise, 0.0),
            (dec.t_fall, -j[2]),
            (dec.t_const, 0.0),
            (dec.t_rise, j[3]),
        ];

        let mut phases = [Phase {
            start: 0.0,
            duration: 0.0,
            jerk: 0.0,
        }; 7];
        let mut starts = [[0.0; 3]; 7];
        let (mut t, mut x) = (0.0, [0.0; 3]);
        // Acceleration at each phase start is known exactly; snapping to it stops a rounding-level
        // residual (~1e-17 m/s²) from growing as a·τ²/2 over a long cruise. Likewise the cruise
        // starts at exactly v_p, the speed its duration was computed with.
        let a_start = [
            0.0,
            acc.a_peak,
            acc.a_peak,
            0.0,
            0.0,
            -dec.a_peak,
            -dec.a_peak,
        ];
        for (k, &(duration, jerk)) in spec.iter().enumerate() {
            phases[k] = Phase {
                start: t,
                duration,
                jerk,
            };
            x[2] = a_start[k];
            if k == 3 {
                x[1] = v_p;
            }
            starts[k] = x;
            x = advance(x, jerk, duration);
            t += duration;
        }
        if !(t.is_finite() && x.iter().all(|c| c.is_finite())) {
            return Err(degenerate);
        }

        Ok(Profile {
            travel,
            v_max,
            a_max,
            jerks,
            phases,
            starts,
            flight_time: t,
            peak_velocity: v_p,
            peak_acceleration: acc.a_peak,
            peak_deceleration: dec.a_peak,
        })
    }

    /// Travel H \[m\].
    pub fn travel(&self) -> f64 {
        self.travel
    }

    /// Speed limit the profile was built for [m/s].
    pub fn v_max(&self) -> f64 {
        self.v_max
    }

    /// Acceleration/deceleration limit the profile was built for [m/s²].
    pub fn a_max(&self) -> f64 {
        self.a_max
    }

    /// Corner jerks [m/s³].
    pub fn jerks(&self) -> Jerks {
        self.jerks
    }

    /// Flight time T \[s\]: departure at rest to arrival at rest.
    pub fn flight_time(&self) -> f64 {
        self.flight_time
    }

    /// The seven phases `(+j1, 0, −j2, cruise, −j3, 0, +j4)`; absent phases have duration 0.
    pub fn phases(&self) -> &[Phase; 7] {
        &self.phases
    }

    /// Peak velocity v_p [m/s] (`v_max` unless the trip is too short to reach it).
    pub fn peak_velocity(&self) -> f64 {
        self.peak_velocity
    }

    /// Peak acceleration magnitude reached in the acceleration phase [m/s²].
    pub fn peak_acceleration(&self) -> f64 {
        self.peak_acceleration
    }

    /// Peak deceleration magnitude reached in the deceleration phase [m/s²].
    pub fn peak_deceleration(&self) -> f64 {
        self.peak_deceleration
    }

    /// Index (0..7) of the phase containing `t` \[s\]; `None` outside `[0, T)` (and for NaN).
    /// Zero-duration phases are never returned.
    pub fn phase_at(&self, t: f64) -> Option<usize> {
        if !(t >= 0.0 && t < self.flight_time) {
            return None;
        }
        // Last phase with positive duration that starts at or before t (start times are monotone).
        (0..7)
            .rev()
            .find(|&k| self.phases[k].duration > 0.0 && self.phases[k].start <= t)
    }

    /// Commanded kinematics at time `t` \[s\]: the exact piecewise cubic inside `[0, T)`, rest at
    /// `s = 0` before (and for NaN), rest at exactly `s = H` from `T` on. `s` is clamped to `[0, H]`
    /// and `v` to `≥ 0` to remove rounding-level excursions (≤ [`END_DISTANCE_TOL_M`]).
    pub fn state(&self, t: f64) -> Kinematics {
        if t >= self.flight_time {
            return Kinematics::rest(self.travel);
        }
        let Some(k) = self.phase_at(t) else {
            return Kinematics::rest(0.0);
        };
        let phase = &self.phases[k];
        let [s, v, a] = advance(self.starts[k], phase.jerk, t - phase.start);
        Kinematics {
            s: s.clamp(0.0, self.travel),
            v: v.max(0.0),
            a,
            j: phase.jerk,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Relative tolerance of closed form vs. bisection: both are exact up to rounding (~1e-15).
    const REL_TOL: f64 = 1e-12;

    #[test]
    fn seed_case_is_26_s() {
        // Seed paper / model.md: 108 m, 6 m/s, 1 m/s², 0.5 m/s³ ⇒ T = 108/6 + 6/1 + 1/0.5 = 26 s.
        let p = Profile::new(108.0, 6.0, 1.0, Jerks::uniform(0.5)).unwrap();
        assert!(
            (p.flight_time() - 26.0).abs() < 1e-12,
            "{}",
            p.flight_time()
        );
        assert_eq!(p.peak_velocity(), 6.0);
        assert_eq!(p.peak_acceleration(), 1.0);
        // Ramp durations a/j = 2 s, constant acceleration (v − a²/j)/a = 4 s, cruise 108/6 − 8 = 10 s.
        let d: Vec<f64> = p.phases().iter().map(|ph| ph.duration).collect();
        let expect = [2.0, 4.0, 2.0, 10.0, 2.0, 4.0, 2.0];
        for (got, want) in d.iter().zip(expect) {
            assert!((got - want).abs() < 1e-12, "{d:?}");
        }
    }

    #[test]
    fn uniform_closed_form_matches_bisection() {
        // The closed forms of the module doc and the generic bisection solve the same D(v_p) = H.
        for &(h, v, a, j) in &[
            (3.0, 6.0, 1.0, 0.5),   // a_max not reached (H < 2a³/j² = 8 m)
            (20.0, 6.0, 1.0, 0.5),  // a_max reached, v_max not
            (50.0, 10.0, 1.2, 0.9), // a_max reached, v_max not
            (0.01, 2.0, 0.8, 1.5),  // tiny trip
        ] {
            let closed = uniform_short_trip_peak(h, a, j);
            let bis = bisect_peak(h, a, [j; 4], v);
            assert!((closed - bis).abs() <= REL_TOL * bis, "{h} {closed} {bis}");
        }
    }

    #[test]
    fn rejects_bad_inputs_naming_them() {
        let e = Profile::new(-1.0, 6.0, 1.0, Jerks::uniform(0.5)).unwrap_err();
        assert_eq!(e, MotionError::Travel(-1.0));
        assert_eq!(e.to_string(), "travel = -1 m: must be positive and finite");
        assert_eq!(
            Profile::new(1.0, f64::NAN, 1.0, Jerks::uniform(0.5))
                .unwrap_err()
                .to_string(),
            "v_max = NaN m/s: must be positive and finite"
        );
        assert_eq!(
            Profile::new(1.0, 1.0, 0.0, Jerks::uniform(0.5)).unwrap_err(),
            MotionError::Acceleration(0.0)
        );
        assert_eq!(
            Profile::new(1.0, 1.0, 1.0, Jerks([0.5, 0.5, f64::INFINITY, 0.5])).unwrap_err(),
            MotionError::Jerk {
                corner: 3,
                value: f64::INFINITY
            }
        );
    }

    #[test]
    fn phase_at_and_outside_states() {
        // Seed case phase table: starts 0, 2, 6, 8, 18, 20, 24 s.
        let p = Profile::new(108.0, 6.0, 1.0, Jerks::uniform(0.5)).unwrap();
        assert_eq!(p.phase_at(-0.1), None);
        assert_eq!(p.phase_at(0.0), Some(0));
        assert_eq!(p.phase_at(7.0), Some(2));
        assert_eq!(p.phase_at(25.9), Some(6));
        assert_eq!(p.phase_at(26.0), None);
        assert_eq!(p.state(-1.0), Kinematics::rest(0.0));
        assert_eq!(p.state(30.0), Kinematics::rest(108.0));
        // Mid-cruise at t = 13 s: s = D_acc + 6·5 = 24 + 30 = 54 m (half the travel, by symmetry).
        let k = p.state(13.0);
        assert!((k.s - 54.0).abs() < 1e-12 && (k.v - 6.0).abs() < 1e-12 && k.a.abs() < 1e-12);
    }
}
