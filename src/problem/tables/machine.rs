//! `[machine]` and `[emergency_stop]`: the coupled drive (docs/model.md section 8: sheave and rotor
//! inertia `J` \[kg m²\], speed-loop bandwidth \[Hz\] and damping ratio \[-\], sheave eccentricity \[m\]
//! and its phase \[deg\], rated torque \[N m\] and the `[[machine.ripple]]` harmonics: order per
//! revolution \[-\], amplitude as a fraction of the rated torque \[-\], phase \[deg\]) and the
//! emergency stop (docs/model.md §11: brake torque \[N m\], delay and rise \[s\], positions \[m\], load
//! fractions \[-\]). Both need `[counterweight]`; the stop needs the sheave inertia. Each failure is an
//! error naming key, value with unit and rule.

use crate::problem::defaults::{
    DEFAULT_BRAKE_DELAY_S, DEFAULT_BRAKE_RISE_S, DEFAULT_STOP_LOAD_FRACTIONS, MAX_LOAD_FRACTION,
    MAX_STOP_LIST,
};
use crate::problem::errors::{fmt_list, fmt_num, Errs};
use crate::problem::plausible::range::{Range, KG_CM2, KN_M, MM, MS, PERCENT, RAD_PER_S, UM};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// `\[machine\]`: the coupled drive (sheave inertia, speed loop, eccentricity, torque ripple); absent =
/// rigid sheave. Needs `\[counterweight\]`. With `inertia` alone it is the sheave inertia of the
/// emergency stops only: the trips keep the rigid sheave at ideal speed control.
#[derive(Debug, Clone, Default, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawMachine {
    /// `J` \[kg m²\], > 0: sheave + rotor inertia on the sheave shaft (gearless).
    #[schemars(required, extend("x-unit" = "kg m^2", "exclusiveMinimum" = 0.0))]
    pub inertia: Option<f64>,
    /// `f_b` \[Hz\], > 0: speed-loop bandwidth (the rigid-body mode of the system on the loop);
    /// required for the coupled drive, absent only in a table that gives `inertia` alone.
    #[schemars(extend("x-unit" = "Hz", "exclusiveMinimum" = 0.0))]
    pub speed_loop: Option<f64>,
    /// `zeta_b` [-], >= 0: speed-loop damping ratio, default 0.7.
    #[schemars(extend("x-unit" = "-", "minimum" = 0.0, "default" = 0.7))]
    pub speed_loop_damping: Option<f64>,
    /// `e` \[m\], >= 0: sheave eccentricity / radial runout, default 0.
    #[schemars(extend("x-unit" = "m", "minimum" = 0.0, "default" = 0.0))]
    pub eccentricity: Option<f64>,
    /// `phi_e` \[deg\]: phase of the eccentricity, default 0.
    #[schemars(extend("x-unit" = "deg", "default" = 0.0))]
    pub eccentricity_phase: Option<f64>,
    /// `T_rated` \[N m\], > 0: rated motor torque, required when ripple is given.
    #[schemars(extend("x-unit" = "N m", "exclusiveMinimum" = 0.0))]
    pub rated_torque: Option<f64>,
    /// `[[machine.ripple]]`: torque-ripple harmonics, zero or more.
    #[serde(default)]
    pub ripple: Vec<RawRipple>,
}

/// `[[machine.ripple]]`: one torque-ripple harmonic.
#[derive(Debug, Clone, Default, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawRipple {
    /// Harmonic order per sheave revolution [-], > 0.
    #[schemars(required, extend("x-unit" = "-", "exclusiveMinimum" = 0.0))]
    pub order: Option<f64>,
    /// Amplitude as a fraction of the rated torque [-], >= 0.
    #[schemars(required, extend("x-unit" = "-", "minimum" = 0.0))]
    pub amplitude: Option<f64>,
    /// Phase \[deg\], default 0.
    #[schemars(extend("x-unit" = "deg", "default" = 0.0))]
    pub phase: Option<f64>,
}

/// `\[emergency_stop\]`: the machine brake dropped at rated speed (docs/model.md §11).
#[derive(Debug, Clone, Default, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawEmergencyStop {
    /// Total braking torque at the sheave shaft `T_b` \[N m\], > 0.
    #[schemars(required, extend("x-unit" = "N m", "exclusiveMinimum" = 0.0))]
    pub brake_torque: Option<f64>,
    /// Time from the stop command (motor torque cut at once) to the start of the brake torque's
    /// rise (the armature dropped, the linings touching) `t_d` \[s\], >= 0, default 0.2.
    #[schemars(extend("x-unit" = "s", "minimum" = 0.0, "default" = DEFAULT_BRAKE_DELAY_S))]
    pub brake_delay: Option<f64>,
    /// Time over which the brake torque rises linearly from 0 to `brake_torque` after the delay
    /// `t_r` \[s\], >= 0 (0: the full torque at once), default 0.05.
    #[schemars(extend("x-unit" = "s", "minimum" = 0.0, "default" = DEFAULT_BRAKE_RISE_S))]
    pub brake_rise: Option<f64>,
    /// Car positions above the bottom landing where the stop is commanded while cruising \[m\];
    /// default the lowest and the highest position at which the trip is at rated speed.
    #[schemars(extend("x-unit" = "m", "minItems" = 1, "maxItems" = 16))]
    pub positions: Option<Vec<f64>>,
    /// Load fractions of the rated load, each in [0, 1.25], default [0.0, 1.25]; directions are
    /// those of `\[cases\]` [-].
    #[schemars(extend("x-unit" = "-", "minItems" = 1, "maxItems" = 16))]
    pub load_fractions: Option<Vec<f64>>,
}

/// The validated machine is the installation's ([`crate::installation::Machine`]: the file's
/// degrees in radians, the rated torque 0 when no ripple is given); a ripple harmonic is its
/// [`crate::installation::RippleHarmonic`].
pub use crate::installation::{Machine, RippleHarmonic as Ripple};

/// The emergency stop of `\[emergency_stop\]` (docs/model.md §11).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EmergencyStop {
    /// Total braking torque at the sheave shaft `T_b` \[N m\].
    pub brake_torque: f64,
    /// Stop command to the start of the brake torque's rise `t_d` \[s\].
    pub brake_delay: f64,
    /// Linear rise of the brake torque from 0 to `T_b` after the delay `t_r` \[s\] (0: at once).
    pub brake_rise: f64,
    /// Car positions above the bottom landing where the stop is commanded \[m\]; `None`: the lowest
    /// and the highest position of the design's cruise.
    pub positions: Option<Vec<f64>>,
    /// Load fractions of the rated load [-].
    pub load_fractions: Vec<f64>,
    /// Sheave + rotor inertia on the sheave shaft `J` (`machine.inertia`) \[kg m²\].
    pub sheave_inertia: f64,
}

/// `[machine]` and `[emergency_stop]`. A `[machine]` table with `inertia` alone gives the sheave
/// inertia of the emergency stops; the trips keep the rigid sheave at ideal speed control (no
/// coupled drive).
pub(in crate::problem) fn validate_machine_and_stop(
    e: &mut Errs,
    raw_machine: Option<&RawMachine>,
    raw_stop: Option<&RawEmergencyStop>,
    has_counterweight: bool,
    travel: Option<f64>,
) -> (Option<Machine>, Option<EmergencyStop>) {
    let inertia_only = raw_machine.is_some_and(|m| {
        m.speed_loop.is_none()
            && m.speed_loop_damping.is_none()
            && m.eccentricity.is_none()
            && m.eccentricity_phase.is_none()
            && m.rated_torque.is_none()
            && m.ripple.is_empty()
    });
    let machine = raw_machine
        .filter(|_| !inertia_only)
        .and_then(|m| validate_machine(e, m, has_counterweight));
    let sheave_inertia = raw_machine.and_then(|m| m.inertia);
    if inertia_only {
        match sheave_inertia {
            Some(j) => {
                e.positive("machine.inertia", j, "kg m^2");
            }
            None => e.push("machine.inertia", "missing: required in [machine] [kg m^2]"),
        }
    }
    let emergency_stop = raw_stop.and_then(|es| {
        validate_emergency_stop(e, es, has_counterweight, raw_machine.is_some(), travel).map(|s| {
            EmergencyStop {
                sheave_inertia: sheave_inertia.unwrap_or_default(),
                ..s
            }
        })
    });
    (machine, emergency_stop)
}

/// Most `[[machine.ripple]]` harmonics accepted [-].
pub const MAX_RIPPLE_HARMONICS: usize = 32;

/// Default speed-loop damping ratio `zeta_b` [-] (a well-damped PI loop).
pub const DEFAULT_SPEED_LOOP_DAMPING: f64 = 0.7;

/// `[emergency_stop]`: every key checked (key, value with unit, rule); the stop needs the
/// counterweight side and the sheave inertia `machine.inertia` (docs/model.md §11.2).
fn validate_emergency_stop(
    e: &mut Errs,
    es: &RawEmergencyStop,
    has_counterweight: bool,
    has_machine: bool,
    travel: Option<f64>,
) -> Option<EmergencyStop> {
    let before = e.0.len();
    if !has_counterweight {
        e.push(
            "emergency_stop",
            "given without a counterweight: the stop is simulated on the coupled two-span model; add a [counterweight] table",
        );
    }
    if !has_machine {
        e.push(
            "machine.inertia",
            "missing: an emergency stop needs the sheave inertia; add a [machine] table [kg m^2]",
        );
    }
    if let Some(t) = e.req("emergency_stop.brake_torque", &es.brake_torque, "N m") {
        e.positive("emergency_stop.brake_torque", t, "N m");
    }
    let brake_delay = es.brake_delay.unwrap_or(DEFAULT_BRAKE_DELAY_S);
    e.non_negative("emergency_stop.brake_delay", brake_delay, "s");
    let brake_rise = es.brake_rise.unwrap_or(DEFAULT_BRAKE_RISE_S);
    e.non_negative("emergency_stop.brake_rise", brake_rise, "s");
    if let Some(p) = &es.positions {
        if p.is_empty() || p.len() > MAX_STOP_LIST {
            e.push(
                "emergency_stop.positions",
                format!(
                    "{} m: must list 1 to {MAX_STOP_LIST} positions",
                    fmt_list(p)
                ),
            );
        }
        for (i, &z) in p.iter().enumerate() {
            let key = format!("emergency_stop.positions[{i}]");
            if e.finite(&key, z, "m") {
                if let Some(h) = travel.filter(|h| h.is_finite()) {
                    if !(z > 0.0 && z < h) {
                        e.push(
                            key,
                            format!(
                                "{} m: must lie strictly between the bottom landing (0 m) and the top landing ({} m)",
                                fmt_num(z),
                                fmt_num(h)
                            ),
                        );
                    }
                }
            }
        }
    }
    let load_fractions = es
        .load_fractions
        .clone()
        .unwrap_or_else(|| DEFAULT_STOP_LOAD_FRACTIONS.to_vec());
    if load_fractions.is_empty() || load_fractions.len() > MAX_STOP_LIST {
        e.push(
            "emergency_stop.load_fractions",
            format!(
                "{}: must list 1 to {MAX_STOP_LIST} load fractions",
                fmt_list(&load_fractions)
            ),
        );
    }
    for (i, &f) in load_fractions.iter().enumerate() {
        let key = format!("emergency_stop.load_fractions[{i}]");
        if e.finite(&key, f, "") && !(0.0..=MAX_LOAD_FRACTION).contains(&f) {
            e.push(
                key,
                format!(
                    "{}: must be between 0 and {MAX_LOAD_FRACTION} (EN 81-20 tests with 125 % of rated load)",
                    fmt_num(f)
                ),
            );
        }
    }
    (e.0.len() == before).then(|| EmergencyStop {
        brake_torque: es.brake_torque.unwrap_or_default(),
        brake_delay,
        brake_rise,
        positions: es.positions.clone(),
        load_fractions,
        sheave_inertia: 0.0,
    })
}

/// `[machine]`: every key checked (key, value with unit, rule).
fn validate_machine(e: &mut Errs, m: &RawMachine, has_counterweight: bool) -> Option<Machine> {
    let before = e.0.len();
    if !has_counterweight {
        e.push(
            "machine",
            "the coupled drive needs the counterweight side: add a [counterweight] table",
        );
    }
    let inertia = e.req("machine.inertia", &m.inertia, "kg m^2");
    if let Some(j) = inertia {
        e.positive("machine.inertia", j, "kg m^2");
    }
    let f_b = e.req("machine.speed_loop", &m.speed_loop, "Hz");
    if let Some(f) = f_b {
        e.positive("machine.speed_loop", f, "Hz");
    }
    let zeta = m.speed_loop_damping.unwrap_or(DEFAULT_SPEED_LOOP_DAMPING);
    e.non_negative("machine.speed_loop_damping", zeta, "");
    let ecc = m.eccentricity.unwrap_or(0.0);
    e.non_negative("machine.eccentricity", ecc, "m");
    let phase = m.eccentricity_phase.unwrap_or(0.0);
    e.finite("machine.eccentricity_phase", phase, "deg");
    let rated = m.rated_torque.unwrap_or(0.0);
    if let Some(t) = m.rated_torque {
        e.positive("machine.rated_torque", t, "N m");
    } else if !m.ripple.is_empty() {
        e.push(
            "machine.rated_torque",
            "missing: required when [[machine.ripple]] is given [N m]",
        );
    }
    if m.ripple.len() > MAX_RIPPLE_HARMONICS {
        e.push(
            "machine.ripple",
            format!(
                "{} harmonics: give at most {MAX_RIPPLE_HARMONICS} (each order once)",
                m.ripple.len()
            ),
        );
    }
    let mut ripple = Vec::new();
    let mut orders: HashMap<u64, usize> = HashMap::new();
    for (i, r) in m.ripple.iter().enumerate() {
        let key = |k: &str| format!("machine.ripple[{i}].{k}");
        let order = e.req(&key("order"), &r.order, "");
        if let Some(o) = order {
            if e.positive(&key("order"), o, "per revolution") {
                if let Some(j) = orders.get(&o.to_bits()) {
                    e.push(
                        key("order"),
                        format!(
                            "{}: the same harmonic as machine.ripple[{j}] (one order listed twice): give each order once, with the amplitude and phase of their sum",
                            fmt_num(o)
                        ),
                    );
                } else {
                    orders.insert(o.to_bits(), i);
                }
            }
        }
        let amp = e.req(&key("amplitude"), &r.amplitude, "");
        if let Some(a) = amp {
            e.non_negative(&key("amplitude"), a, "of rated torque");
        }
        let ph = r.phase.unwrap_or(0.0);
        e.finite(&key("phase"), ph, "deg");
        ripple.push(Ripple {
            order: order.unwrap_or(0.0),
            amplitude: amp.unwrap_or(0.0),
            phase: ph.to_radians(),
        });
    }
    (e.0.len() == before).then(|| Machine {
        inertia: inertia.unwrap_or_default(),
        speed_loop: f_b.unwrap_or_default(),
        speed_loop_damping: zeta,
        eccentricity: ecc,
        eccentricity_phase: phase.to_radians(),
        rated_torque: rated,
        ripple,
    })
}

/// The plausibility ranges of the table's keys ([`crate::problem::plausible`]).
pub const RANGES: &[Range] = &[
    Range {
        key: "machine.inertia",
        unit: "kg m^2",
        // Gearless machines: sheave and rotor 5-500 kg m^2 (the seed's 60 kg m^2).
        possible: [0.01, 1.0e5],
        typical: [1.0, 2000.0],
        slips: &[KG_CM2],
        zero_is_none: false,
    },
    Range {
        key: "machine.speed_loop",
        unit: "Hz",
        // Lift drives tune the speed loop to 1-10 Hz; above 500 Hz is beyond any inverter's
        // current loop, below 0.05 Hz the car would not follow the profile.
        possible: [0.05, 500.0],
        typical: [0.5, 50.0],
        slips: &[RAD_PER_S],
        zero_is_none: false,
    },
    Range {
        key: "machine.speed_loop_damping",
        unit: "-",
        possible: [0.0, 10.0],
        typical: [0.3, 2.0],
        slips: &[PERCENT],
        zero_is_none: false,
    },
    Range {
        key: "machine.eccentricity",
        unit: "m",
        // Radial runout of a turned and grooved sheave: 0.02-0.1 mm; 5 mm is a wrecked sheave.
        possible: [0.0, 5.0e-3],
        typical: [0.0, 3.0e-4],
        slips: &[MM, UM],
        zero_is_none: false,
    },
    Range {
        key: "machine.eccentricity_phase",
        unit: "deg",
        // A phase: one turn either way says everything.
        possible: [-360.0, 360.0],
        typical: [-360.0, 360.0],
        slips: &[],
        zero_is_none: false,
    },
    Range {
        key: "machine.rated_torque",
        unit: "N m",
        // Gearless lift machines: 100 N m (small MRL) to 60 kN m (high-rise, heavy duty).
        possible: [1.0, 1.0e6],
        typical: [50.0, 1.0e5],
        slips: &[KN_M],
        zero_is_none: false,
    },
    Range {
        key: "machine.ripple.order",
        unit: "-",
        // Per sheave revolution: pole-pair and slot harmonics of PM machines, 1 to a few hundred.
        possible: [0.01, 1000.0],
        typical: [1.0, 200.0],
        slips: &[],
        zero_is_none: false,
    },
    Range {
        key: "machine.ripple.amplitude",
        unit: "-",
        // A fraction of the rated torque: PM lift machines ripple by 0.5-5 %.
        possible: [0.0, 1.0],
        typical: [0.0, 0.1],
        slips: &[PERCENT],
        zero_is_none: false,
    },
    Range {
        key: "machine.ripple.phase",
        unit: "deg",
        possible: [-360.0, 360.0],
        typical: [-360.0, 360.0],
        slips: &[],
        zero_is_none: false,
    },
    Range {
        key: "emergency_stop.brake_rise",
        unit: "s",
        // Spring-applied disc and drum brakes of gearless machines build their torque over
        // 0.02-0.3 s once the armature has dropped; above 2 s the brake would hardly act within a
        // stop; 0 is the idealised step (accepted without a warning).
        possible: [0.0, 2.0],
        typical: [0.02, 0.3],
        slips: &[MS],
        zero_is_none: true,
    },
];

/// The `[machine]` table's numbers for the plausibility screen, with their key paths
/// (`machine.ripple[i].order`).
pub fn file_values(m: &RawMachine, put: &mut dyn FnMut(&str, Option<f64>)) {
    put("machine.inertia", m.inertia);
    put("machine.speed_loop", m.speed_loop);
    put("machine.speed_loop_damping", m.speed_loop_damping);
    put("machine.eccentricity", m.eccentricity);
    put("machine.eccentricity_phase", m.eccentricity_phase);
    put("machine.rated_torque", m.rated_torque);
    for (i, r) in m.ripple.iter().enumerate() {
        let k = |f: &str| format!("machine.ripple[{i}].{f}");
        put(&k("order"), r.order);
        put(&k("amplitude"), r.amplitude);
        put(&k("phase"), r.phase);
    }
}

/// The `[emergency_stop]` table's numbers for the plausibility screen, with their key paths.
pub fn stop_file_values(es: &RawEmergencyStop, put: &mut dyn FnMut(&str, Option<f64>)) {
    put("emergency_stop.brake_rise", es.brake_rise);
}

/// The table's numeric keys that may be absent from a file and still be set by `sweep --set`
/// (their defaults apply when absent).
pub const OPTIONAL_NUMERIC: &[&str] = &[];
