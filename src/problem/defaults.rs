//! Defaults and hard limits of the problem file's keys: one home, read by the mirrors (which state
//! them in the JSON Schema) and the rules of the tables ([`super::tables`], [`super::raw`]).

/// Highest number of Galerkin modes the simulator supports [-].
pub const MAX_MODES: i64 = crate::sim::MAX_MODES as i64;
/// Largest accepted integration step \[s\]: coarser steps cannot resolve even the first rope mode of a short
/// span, and the comfort analysis resamples to at least 256 Hz anyway.
pub const MAX_TIME_STEP_S: f64 = 0.02;
/// Highest accepted load fraction [-] (EN 81-20 tests with 125 % of rated load).
pub const MAX_LOAD_FRACTION: f64 = 1.25;
/// EN 81-50 table range of undercut angles \[deg\].
pub const UNDERCUT_ANGLE_RANGE_DEG: [f64; 2] = [75.0, 105.0];
/// EN 81-50:2020 Table 2 range of V-groove angles \[deg\].
pub const V_ANGLE_RANGE_DEG: [f64; 2] = [35.0, 50.0];
/// Default `limits.vibration_pp` [m/s²] (GB/T 10058-2009).
pub const DEFAULT_VIBRATION_PP: f64 = 0.30;
/// Default `limits.vibration_a95` [m/s²] (GB/T 10058-2009).
pub const DEFAULT_VIBRATION_A95: f64 = 0.20;
/// Default `limits.acceleration` [m/s²].
pub const DEFAULT_ACCELERATION_LIMIT: f64 = 1.5;
/// Default `solver.seed` [-].
pub const DEFAULT_SEED: i64 = 1;
/// Default `solver.grid_points` [-].
pub const DEFAULT_GRID_POINTS: i64 = 9;
/// Fewest accepted `solver.grid_points` [-].
pub const MIN_GRID_POINTS: i64 = 2;
/// Most accepted `solver.grid_points` [-].
pub const MAX_GRID_POINTS: i64 = 200;
/// Default `emergency_stop.brake_delay` \[s\].
pub const DEFAULT_BRAKE_DELAY_S: f64 = 0.2;
/// Default `emergency_stop.brake_rise` \[s\]: the torque build-up of a spring-applied disc brake of a
/// gearless machine once its armature has dropped (docs/model.md §11.2).
pub const DEFAULT_BRAKE_RISE_S: f64 = 0.05;
/// Default `limits.levelling` \[m\] (EN 81-20 5.12.1.1.4: ±20 mm levelling accuracy).
pub const DEFAULT_LEVELLING_M: f64 = 0.02;
/// Default `emergency_stop.load_fractions` [-] (empty car up, 125 % down: EN 81-50 5.11.2.2.2's two
/// braking conditions, and EN 81-20 5.9.2.2.2.1's brake test load).
pub const DEFAULT_STOP_LOAD_FRACTIONS: [f64; 2] = [0.0, 1.25];
/// Most positions or load fractions in `\[emergency_stop\]` [-].
pub const MAX_STOP_LIST: usize = 16;

/// Largest accepted balance ratio `q` [-]: a counterweight heavier than the fully loaded car inverts
/// the machine's duty and is outside every source's range (0.4 to 0.5 is usual).
pub const MAX_BALANCE: f64 = 1.0;

/// Upper limit (exclusive) of `comfort.accel_lowpass` and `comfort.jerk_lowpass` \[Hz\]: the Nyquist
/// frequency of the search's analysis rate.
pub const MAX_COMFORT_LOWPASS_HZ: f64 = crate::comfort::MIN_SAMPLE_RATE_HZ / 2.0;
