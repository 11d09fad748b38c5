//! Plausibility ranges of the physical keys of the problem file.
//!
//! Each key has two ranges, both in the key's SI unit:
//! - **possible**: outside it the value cannot describe a lift (a 6000 km rope, a 0.5 N axial
//!   stiffness, a 1e300 kg cabin) and validation refuses it (exit 2);
//! - **typical**: the values found in traction lifts (EN 81-20 installations, the seed paper's
//!   108 m / 6 m/s case, supplier rope tables); outside it `check`, `simulate` and `solve` warn.
//!
//! Both messages name the key, the value with its unit and, when the value divided by a common unit
//! factor falls into the typical range, the likely slip ("3 s: did you mean 3 ms = 0.003?").
//! The README's problem-file table lists the same ranges.

use super::raw::{RawJerk, RawProblem, RawSafety};
use super::{FieldError, G};

/// A unit a value is often typed in by mistake: the SI value is `typed * factor`.
#[derive(Debug, Clone, Copy)]
pub struct Slip {
    /// The unit the number was probably meant in, e.g. `ms`.
    pub unit: &'static str,
    /// SI value per unit of `unit`, e.g. 1e-3 for ms → s.
    pub factor: f64,
}

/// The plausibility ranges of one key.
#[derive(Debug, Clone, Copy)]
pub struct Range {
    /// Key path; `rope.*.<field>` stands for every rope id.
    pub key: &'static str,
    /// SI unit of the key (`-` for a ratio or a count).
    pub unit: &'static str,
    /// Closed range of possible values; outside it the file is refused.
    pub possible: [f64; 2],
    /// Closed range of typical values; outside it a warning is given.
    pub typical: [f64; 2],
    /// Likely unit slips, tried in order.
    pub slips: &'static [Slip],
    /// Zero means "none" (no tension device, no runout) and is accepted without a warning even where
    /// it lies outside the typical range.
    pub zero_is_none: bool,
}

const MM: Slip = Slip {
    unit: "mm",
    factor: 1e-3,
};
const MS: Slip = Slip {
    unit: "ms",
    factor: 1e-3,
};
const KN: Slip = Slip {
    unit: "kN",
    factor: 1e3,
};
const MN: Slip = Slip {
    unit: "MN",
    factor: 1e6,
};
const TONNE: Slip = Slip {
    unit: "t",
    factor: 1e3,
};
const G_KG: Slip = Slip {
    unit: "g",
    factor: 1e-3,
};
const M_PER_MIN: Slip = Slip {
    unit: "m/min",
    factor: 1.0 / 60.0,
};
const MM_PER_S3: Slip = Slip {
    unit: "mm/s^3",
    factor: 1e-3,
};
const MM_PER_S2: Slip = Slip {
    unit: "mm/s^2",
    factor: 1e-3,
};
const MIN: Slip = Slip {
    unit: "min",
    factor: 60.0,
};
const KG_PER_KM: Slip = Slip {
    unit: "kg/km",
    factor: 1e-3,
};
const G_PER_M: Slip = Slip {
    unit: "g/m",
    factor: 1e-3,
};
const UM: Slip = Slip {
    unit: "um",
    factor: 1e-6,
};
/// A fraction typed in percent: 45 (%) for 0.45.
const PERCENT: Slip = Slip {
    unit: "%",
    factor: 0.01,
};
/// An angle typed in radians where the key is in degrees: 3.14159 (rad) for 180 deg.
const RAD: Slip = Slip {
    unit: "rad",
    factor: 180.0 / std::f64::consts::PI,
};
/// A force typed as the mass that weighs it: 600 (kg) for 600 kg x g = 5884 N.
const KG_WEIGHT: Slip = Slip {
    unit: "kg (its weight)",
    factor: G,
};
const KN_M: Slip = Slip {
    unit: "kN m",
    factor: 1e3,
};
const KG_CM2: Slip = Slip {
    unit: "kg cm^2",
    factor: 1e-4,
};
const RAD_PER_S: Slip = Slip {
    unit: "rad/s",
    factor: 1.0 / (2.0 * std::f64::consts::PI),
};

const KHZ: Slip = Slip {
    unit: "kHz",
    factor: 1e3,
};
/// A percentage written as a fraction (0.95 for 95 %).
const FRACTION: Slip = Slip {
    unit: "as a fraction",
    factor: 100.0,
};
/// Every physical key of the problem file with its ranges.
pub const RANGES: &[Range] = &[
    Range {
        key: "hoistway.travel",
        unit: "m",
        possible: [0.5, 1500.0],
        typical: [3.0, 800.0],
        slips: &[MM],
        zero_is_none: false,
    },
    Range {
        key: "hoistway.top_span",
        unit: "m",
        possible: [0.1, 500.0],
        typical: [0.5, 60.0],
        slips: &[MM],
        zero_is_none: false,
    },
    Range {
        key: "hoistway.pit_loop",
        unit: "m",
        possible: [0.0, 500.0],
        typical: [0.0, 30.0],
        slips: &[MM],
        zero_is_none: false,
    },
    Range {
        key: "car.cabin_mass",
        unit: "kg",
        possible: [10.0, 1.0e5],
        typical: [150.0, 1.0e4],
        slips: &[TONNE, G_KG],
        zero_is_none: false,
    },
    Range {
        key: "car.rated_load",
        unit: "kg",
        possible: [10.0, 1.0e5],
        typical: [100.0, 1.0e4],
        slips: &[TONNE, G_KG],
        zero_is_none: false,
    },
    Range {
        key: "drive.speed",
        unit: "m/s",
        possible: [0.01, 30.0],
        typical: [0.25, 20.0],
        slips: &[M_PER_MIN],
        zero_is_none: false,
    },
    Range {
        key: "drive.acceleration",
        unit: "m/s^2",
        possible: [0.01, 9.81],
        typical: [0.2, 2.5],
        slips: &[MM_PER_S2],
        zero_is_none: false,
    },
    Range {
        key: "drive.sheave_diameter",
        unit: "m",
        possible: [0.02, 10.0],
        typical: [0.1, 2.0],
        slips: &[MM],
        zero_is_none: false,
    },
    Range {
        key: "drive.pulley_diameter",
        unit: "m",
        possible: [0.02, 10.0],
        typical: [0.1, 2.0],
        slips: &[MM],
        zero_is_none: false,
    },
    Range {
        key: "drive.simple_bends",
        unit: "-",
        possible: [0.0, 100.0],
        typical: [0.0, 6.0],
        slips: &[],
        zero_is_none: false,
    },
    Range {
        key: "drive.reverse_bends",
        unit: "-",
        possible: [0.0, 100.0],
        typical: [0.0, 4.0],
        slips: &[],
        zero_is_none: false,
    },
    Range {
        key: "compensation.mass_ratio",
        unit: "-",
        possible: [0.0, 10.0],
        typical: [0.0, 1.5],
        slips: &[PERCENT],
        zero_is_none: false,
    },
    Range {
        key: "compensation.tension",
        unit: "N",
        possible: [0.0, 1.0e7],
        // A tension weight of 100 kg to 20 t; 0 = no tension device.
        typical: [1.0e3, 2.0e5],
        slips: &[KG_WEIGHT, KN],
        zero_is_none: true,
    },
    Range {
        key: "counterweight.balance",
        unit: "-",
        possible: [0.0, 1.0],
        typical: [0.35, 0.6],
        slips: &[PERCENT],
        zero_is_none: false,
    },
    Range {
        key: "counterweight.mass",
        unit: "kg",
        possible: [10.0, 2.0e5],
        typical: [200.0, 2.0e4],
        slips: &[TONNE],
        zero_is_none: false,
    },
    Range {
        key: "counterweight.top_span",
        unit: "m",
        possible: [0.1, 500.0],
        typical: [0.5, 60.0],
        slips: &[MM],
        zero_is_none: false,
    },
    Range {
        key: "damping.rope_loss_time",
        unit: "s",
        // A loss time eta damps mode k by zeta_k = eta omega_k / 2: 0.2 s overdamps every rope mode
        // above 1.6 Hz, which no steel or fibre-core rope does (measured: 0.1 to 10 ms).
        possible: [0.0, 0.2],
        typical: [0.0, 0.05],
        slips: &[MS],
        zero_is_none: false,
    },
    Range {
        key: "damping.car",
        unit: "N s/m",
        possible: [0.0, 1.0e8],
        typical: [0.0, 1.0e6],
        slips: &[],
        zero_is_none: false,
    },
    Range {
        key: "rope.*.diameter",
        unit: "m",
        possible: [0.001, 0.2],
        typical: [0.004, 0.04],
        slips: &[MM],
        zero_is_none: false,
    },
    Range {
        key: "rope.*.linear_density",
        unit: "kg/m",
        possible: [0.005, 100.0],
        typical: [0.03, 8.0],
        slips: &[KG_PER_KM],
        zero_is_none: false,
    },
    Range {
        key: "rope.*.breaking_load",
        unit: "N",
        possible: [500.0, 1.0e8],
        typical: [5.0e3, 5.0e6],
        slips: &[KN],
        zero_is_none: false,
    },
    Range {
        key: "rope.*.axial_stiffness",
        unit: "N",
        possible: [1.0e3, 1.0e10],
        typical: [1.0e5, 1.0e9],
        slips: &[MN, KN],
        zero_is_none: false,
    },
    Range {
        key: "car.travelling_cable",
        unit: "kg/m",
        // Flat and round travelling cables weigh 0.2 to 3 kg/m; 0 = none.
        possible: [0.0, 50.0],
        typical: [0.0, 5.0],
        slips: &[G_PER_M],
        zero_is_none: false,
    },
    Range {
        key: "drive.groove_angle",
        unit: "deg",
        // The EN 81-50 tables: V 35-45 deg, undercut 75-105 deg (each groove's own range is checked
        // by the groove rule).
        possible: [35.0, 105.0],
        typical: [35.0, 105.0],
        slips: &[RAD],
        zero_is_none: false,
    },
    Range {
        key: "drive.wrap_angle",
        unit: "deg",
        // Single wrap 135-180 deg (with or without a deflector), double wrap up to 360 deg; below
        // 60 deg the ropes could not be driven at all.
        possible: [60.0, 360.0],
        typical: [135.0, 360.0],
        slips: &[RAD],
        zero_is_none: false,
    },
    Range {
        key: "drive.seat_angle",
        unit: "deg",
        // EN 81-50 5.11.2.3.1.1 asks for at least 25 deg; grooves are cut at 25-45 deg.
        possible: [25.0, 180.0],
        typical: [25.0, 45.0],
        slips: &[RAD],
        zero_is_none: false,
    },
    Range {
        key: "drive.undercut_angle",
        unit: "deg",
        // EN 81-50 5.11.2.3.1: at most 105 deg; cut at 75-105 deg as the undercut U grooves.
        possible: [0.0, 105.0],
        typical: [75.0, 105.0],
        slips: &[RAD],
        zero_is_none: false,
    },
    Range {
        key: "drive.braking_deceleration",
        unit: "m/s^2",
        // EN 81-50 5.11.2.2.2: at least 0.5 (0.8 with reduced-stroke buffers); brakes and safety
        // gear stop the car at up to 1 g.
        possible: [0.5, 9.81],
        typical: [0.5, 5.0],
        slips: &[MM_PER_S2],
        zero_is_none: false,
    },
    Range {
        key: "cases.load_fractions",
        unit: "-",
        // EN 81-20 tests with 125 % of the rated load.
        possible: [0.0, 1.25],
        typical: [0.0, 1.25],
        slips: &[PERCENT],
        zero_is_none: false,
    },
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
        key: "uncertainty.axial_stiffness_factor",
        unit: "-",
        // Effective rope moduli scatter by about +-30 % between catalogues and measurements.
        possible: [0.01, 10.0],
        typical: [0.5, 2.0],
        slips: &[PERCENT],
        zero_is_none: false,
    },
    Range {
        key: "design.frame_mass",
        unit: "kg",
        possible: [1.0, 1.0e5],
        typical: [50.0, 2.0e4],
        slips: &[TONNE],
        zero_is_none: false,
    },
    Range {
        key: "design.rope_count",
        unit: "-",
        possible: [2.0, 100.0],
        typical: [2.0, 20.0],
        slips: &[],
        zero_is_none: false,
    },
    Range {
        key: "design.jerk",
        unit: "m/s^3",
        possible: [0.01, 1000.0],
        typical: [0.1, 5.0],
        slips: &[MM_PER_S3],
        zero_is_none: false,
    },
    Range {
        key: "baseline.frame_mass",
        unit: "kg",
        possible: [1.0, 1.0e5],
        typical: [50.0, 2.0e4],
        slips: &[TONNE],
        zero_is_none: false,
    },
    Range {
        key: "baseline.rope_count",
        unit: "-",
        possible: [2.0, 100.0],
        typical: [2.0, 20.0],
        slips: &[],
        zero_is_none: false,
    },
    Range {
        key: "baseline.jerk",
        unit: "m/s^3",
        possible: [0.01, 1000.0],
        typical: [0.1, 5.0],
        slips: &[MM_PER_S3],
        zero_is_none: false,
    },
    Range {
        key: "limits.vibration_pp",
        unit: "m/s^2",
        possible: [1.0e-3, 10.0],
        typical: [0.05, 1.0],
        slips: &[MM_PER_S2],
        zero_is_none: false,
    },
    Range {
        key: "limits.vibration_a95",
        unit: "m/s^2",
        possible: [1.0e-3, 10.0],
        typical: [0.03, 1.0],
        slips: &[MM_PER_S2],
        zero_is_none: false,
    },
    Range {
        key: "limits.acceleration",
        unit: "m/s^2",
        possible: [0.01, 9.81],
        typical: [0.3, 3.0],
        slips: &[MM_PER_S2],
        zero_is_none: false,
    },
    Range {
        key: "limits.flight_time",
        unit: "s",
        possible: [0.1, 3600.0],
        typical: [2.0, 300.0],
        slips: &[MIN],
        zero_is_none: false,
    },
    Range {
        key: "limits.safety_factor",
        unit: "-",
        possible: [1.0, 1000.0],
        typical: [8.0, 40.0],
        slips: &[],
        zero_is_none: false,
    },
    Range {
        key: "comfort.sample_rate",
        unit: "Hz",
        // At least the search's 256 Hz; above 64 kHz the resampled trips take gigabytes. ISO 18738-1
        // analyses at 256 Hz or more; 1 to 8 kHz resolves the weighting's corners with margin.
        possible: [256.0, 65536.0],
        typical: [1000.0, 8192.0],
        slips: &[KHZ],
        zero_is_none: false,
    },
    Range {
        key: "comfort.accel_lowpass",
        unit: "Hz",
        // ISO 18738-1 low-passes the acceleration at 10 Hz; the limit is half the search's 256 Hz.
        possible: [0.1, 127.9],
        typical: [5.0, 20.0],
        slips: &[],
        zero_is_none: false,
    },
    Range {
        key: "comfort.jerk_lowpass",
        unit: "Hz",
        // ISO 18738-1 derives jerk after a 5 Hz low-pass.
        possible: [0.1, 127.9],
        typical: [2.0, 10.0],
        slips: &[],
        zero_is_none: false,
    },
    Range {
        key: "comfort.percentile",
        unit: "%",
        // A95 / V95 are 95th percentiles (ISO 18738-1); below the median the figure is no peak
        // measure at all. A fraction (0.95) is the likely slip.
        possible: [50.0, 100.0],
        typical: [90.0, 99.0],
        slips: &[FRACTION],
        zero_is_none: false,
    },
    Range {
        key: "model.time_step",
        unit: "s",
        possible: [1.0e-6, 0.02],
        typical: [1.0e-4, 0.005],
        slips: &[MS],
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
    Range {
        key: "model.tail",
        unit: "s",
        possible: [0.0, 120.0],
        typical: [0.0, 10.0],
        slips: &[MS],
        zero_is_none: false,
    },
];

/// Every physical number the file gives, with its key path (`rope.<id>.<field>`,
/// `cases.load_fractions[i]`, `machine.ripple[i].order`, `uncertainty.<list>[i]`); keys the file
/// leaves out take defaults that are typical.
pub fn file_values(raw: &RawProblem) -> Vec<(String, f64)> {
    let mut v: Vec<(String, f64)> = Vec::new();
    let mut put = |key: &str, x: Option<f64>| {
        if let Some(x) = x {
            v.push((key.to_string(), x));
        }
    };
    let int = |n: Option<i64>| n.map(|n| n as f64);
    if let Some(h) = &raw.hoistway {
        put("hoistway.travel", h.travel);
        put("hoistway.top_span", h.top_span);
        put("hoistway.pit_loop", h.pit_loop);
    }
    if let Some(c) = &raw.car {
        put("car.cabin_mass", c.cabin_mass);
        put("car.rated_load", c.rated_load);
        put("car.travelling_cable", c.travelling_cable);
    }
    if let Some(d) = &raw.drive {
        put("drive.speed", d.speed);
        put("drive.acceleration", d.acceleration);
        put("drive.sheave_diameter", d.sheave_diameter);
        put("drive.pulley_diameter", d.pulley_diameter);
        put("drive.simple_bends", int(d.simple_bends));
        put("drive.reverse_bends", int(d.reverse_bends));
        put("drive.groove_angle", d.groove_angle);
        put("drive.wrap_angle", d.wrap_angle);
        put("drive.seat_angle", d.seat_angle);
        put("drive.undercut_angle", d.undercut_angle);
        put("drive.braking_deceleration", d.braking_deceleration);
    }
    if let Some(c) = &raw.compensation {
        put("compensation.mass_ratio", c.mass_ratio);
        put("compensation.tension", c.tension);
    }
    if let Some(c) = &raw.counterweight {
        put("counterweight.balance", c.balance);
        put("counterweight.mass", c.mass);
        put("counterweight.top_span", c.top_span);
    }
    if let Some(d) = &raw.damping {
        put("damping.rope_loss_time", d.rope_loss_time);
        put("damping.car", d.car);
    }
    for r in &raw.rope {
        let k = |f: &str| format!("rope.{}.{f}", r.id);
        put(&k("diameter"), r.diameter);
        put(&k("linear_density"), r.linear_density);
        put(&k("breaking_load"), r.breaking_load);
        put(&k("axial_stiffness"), r.axial_stiffness);
    }
    let each = |put: &mut dyn FnMut(&str, Option<f64>), key: &str, xs: Option<&Vec<f64>>| {
        let mut xs = xs.cloned().unwrap_or_default();
        xs.dedup();
        for x in xs {
            put(key, Some(x));
        }
    };
    if let Some(d) = &raw.design {
        each(&mut put, "design.frame_mass", d.frame_mass.as_ref());
        let counts = d
            .rope_count
            .as_ref()
            .map(|v| v.iter().map(|&n| n as f64).collect());
        each(&mut put, "design.rope_count", counts.as_ref());
        each(&mut put, "design.jerk", d.jerk.as_ref());
        each(&mut put, "design.balance", d.balance.as_ref());
    }
    if let Some(b) = &raw.baseline {
        put("baseline.frame_mass", b.frame_mass);
        put("baseline.rope_count", int(b.rope_count));
        let jerks = match &b.jerk {
            Some(RawJerk::One(x)) => vec![*x],
            Some(RawJerk::Four(v)) => v.clone(),
            None => Vec::new(),
        };
        each(&mut put, "baseline.jerk", Some(&jerks));
    }
    let indexed = |put: &mut dyn FnMut(&str, Option<f64>), key: &str, xs: Option<&Vec<f64>>| {
        for (i, &x) in xs.into_iter().flatten().enumerate() {
            put(&format!("{key}[{i}]"), Some(x));
        }
    };
    if let Some(c) = &raw.cases {
        indexed(&mut put, "cases.load_fractions", c.load_fractions.as_ref());
    }
    if let Some(l) = &raw.limits {
        put("limits.vibration_pp", l.vibration_pp);
        put("limits.vibration_a95", l.vibration_a95);
        put("limits.acceleration", l.acceleration);
        put("limits.flight_time", l.flight_time);
        if let Some(RawSafety::Number(x)) = l.safety_factor {
            put("limits.safety_factor", Some(x));
        }
    }
    if let Some(es) = &raw.emergency_stop {
        put("emergency_stop.brake_rise", es.brake_rise);
    }
    if let Some(m) = &raw.model {
        put("model.time_step", m.time_step);
        put("model.tail", m.tail);
    }
    if let Some(c) = &raw.comfort {
        put("comfort.sample_rate", c.sample_rate);
        put("comfort.accel_lowpass", c.accel_lowpass);
        put("comfort.jerk_lowpass", c.jerk_lowpass);
        put("comfort.percentile", c.percentile);
    }
    if let Some(m) = &raw.machine {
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
    if let Some(u) = &raw.uncertainty {
        for input in &super::tables::uncertainty::UNCERTAIN_INPUTS {
            indexed(&mut put, input.key, (input.raw)(u));
        }
    }
    v
}

/// Keys that share another key's ranges: the list of a scalar key and the design bounds of a
/// file value.
pub const SAME_RANGES_AS: &[(&str, &str)] = &[
    ("uncertainty.rope_loss_time", "damping.rope_loss_time"),
    (
        "uncertainty.eccentricity_phase",
        "machine.eccentricity_phase",
    ),
    ("design.balance", "counterweight.balance"),
];

/// The ranges of a key path: `rope.<id>.<field>` matches `rope.*.<field>`, list indices are dropped
/// (`machine.ripple[2].order` is `machine.ripple.order`), and a key of [`SAME_RANGES_AS`] takes its
/// partner's ranges.
pub fn range_of(key: &str) -> Option<&'static Range> {
    let k = if let Some(rest) = key.strip_prefix("rope.") {
        let field = rest.rsplit('.').next().unwrap_or(rest);
        format!("rope.*.{field}")
    } else {
        let mut out = String::with_capacity(key.len());
        let mut depth = 0;
        for c in key.chars() {
            match c {
                '[' => depth += 1,
                ']' => depth -= 1,
                _ if depth == 0 => out.push(c),
                _ => {}
            }
        }
        out
    };
    let k = SAME_RANGES_AS
        .iter()
        .find(|(alias, _)| *alias == k)
        .map_or(k.as_str(), |(_, home)| home);
    RANGES.iter().find(|r| r.key == k)
}

/// The likely-slip hint for `x` at `key` (`": did you mean 45 % = 0.45?"`), or an empty string:
/// for the messages of the rules that refuse a value before its ranges are looked at.
pub fn hint(key: &str, x: f64) -> String {
    match range_of(key) {
        Some(r) if x.is_finite() && !inside(x, r.typical) => slip_hint(r, x),
        _ => String::new(),
    }
}

/// Refusals (values outside the possible range) and warnings (outside the typical range) of the
/// file's values ([`file_values`]), one per key and value; keys in `skip` (already refused by
/// another rule, with or without a list index) and non-finite values are left out.
pub fn screen(raw: &RawProblem, skip: &dyn Fn(&str) -> bool) -> (Vec<FieldError>, Vec<FieldError>) {
    let mut errors = Vec::new();
    let mut warnings = Vec::new();
    for (key, x) in file_values(raw) {
        if !x.is_finite() || skip(&key) {
            continue;
        }
        if let Some(m) = impossible(&key, x) {
            errors.push(ranged_error(key, x, m));
        } else if let Some(m) = unusual(&key, x) {
            warnings.push(ranged_error(key, x, m));
        }
    }
    (errors, warnings)
}

/// The error of [`impossible`] or [`unusual`] with its parts: the message starts with the value and
/// its unit suffix, `"<value><unit>: "`, and the rest is the rule.
fn ranged_error(key: String, x: f64, message: String) -> FieldError {
    let r = range_of(&key);
    let unit = r.map(unit_suffix).unwrap_or_default();
    let head = format!("{}{unit}: ", num(x));
    let rule = message.strip_prefix(&head).unwrap_or(&message).to_string();
    FieldError {
        key,
        value: Some(super::FieldValue::Number(x)),
        unit: (!unit.is_empty()).then(|| unit.trim().to_string()),
        rule,
        message,
    }
}

fn inside(x: f64, r: [f64; 2]) -> bool {
    x >= r[0] && x <= r[1]
}

/// Render `x` compactly, rounded to 6 significant digits (`0.013`, `75000`, `9.2e18`).
fn num(x: f64) -> String {
    let r: f64 = format!("{x:.5e}").parse().unwrap_or(x);
    let s = format!("{r}");
    if s.len() <= 10 {
        return s;
    }
    let e = format!("{r:.5e}");
    match e.split_once('e') {
        Some((m, exp)) => {
            let m = m.trim_end_matches('0').trim_end_matches('.');
            format!("{m}e{exp}")
        }
        None => e,
    }
}

/// " did you mean …?" when `x` typed in one of the slip units lands in the typical range.
fn slip_hint(r: &Range, x: f64) -> String {
    for s in r.slips {
        let si = x * s.factor;
        if inside(si, r.typical) {
            return format!(": did you mean {} {} = {}?", num(x), s.unit, num(si));
        }
    }
    String::new()
}

fn unit_suffix(r: &Range) -> String {
    if r.unit == "-" {
        String::new()
    } else {
        format!(" {}", r.unit)
    }
}

/// The refusal message for a value outside the possible range (`None` inside it or for a key
/// without ranges). Assumes a finite value.
pub fn impossible(key: &str, x: f64) -> Option<String> {
    let r = range_of(key)?;
    if inside(x, r.possible) {
        return None;
    }
    let u = unit_suffix(r);
    Some(format!(
        "{}{u}: outside the possible range {} to {}{u}{}",
        num(x),
        num(r.possible[0]),
        num(r.possible[1]),
        slip_hint(r, x)
    ))
}

/// The warning for a possible but unusual value (`None` inside the typical range).
pub fn unusual(key: &str, x: f64) -> Option<String> {
    let r = range_of(key)?;
    if inside(x, r.typical) || !inside(x, r.possible) || (r.zero_is_none && x == 0.0) {
        return None;
    }
    let u = unit_suffix(r);
    Some(format!(
        "{}{u}: outside the usual {} to {}{u}{}",
        num(x),
        num(r.typical[0]),
        num(r.typical[1]),
        slip_hint(r, x)
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_are_ordered_and_typical_inside_possible() {
        for r in RANGES {
            assert!(r.possible[0] <= r.possible[1], "{}", r.key);
            assert!(r.typical[0] <= r.typical[1], "{}", r.key);
            assert!(
                r.typical[0] >= r.possible[0] && r.typical[1] <= r.possible[1],
                "{}",
                r.key
            );
        }
    }

    #[test]
    fn rope_keys_match_the_generic_entry() {
        assert_eq!(
            range_of("rope.seed-13.diameter").unwrap().key,
            "rope.*.diameter"
        );
        assert_eq!(range_of("rope.a.b.c.axial_stiffness").unwrap().unit, "N");
        assert!(range_of("solver.seed").is_none());
        assert_eq!(
            range_of("machine.ripple[3].amplitude").unwrap().key,
            "machine.ripple.amplitude"
        );
        assert_eq!(
            range_of("uncertainty.rope_loss_time[0]").unwrap().key,
            "damping.rope_loss_time"
        );
    }

    #[test]
    fn the_millisecond_slip_is_named() {
        let w = impossible("damping.rope_loss_time", 3.0).unwrap();
        assert!(w.contains("did you mean 3 ms = 0.003?"), "{w}");
        assert!(unusual("damping.rope_loss_time", 0.003).is_none());
    }

    #[test]
    fn percent_radian_and_weight_slips_are_named() {
        // 45 % = 0.45, 2.5 rad = 2.5 x 180 / pi = 143.2394 deg (143.239 to 6 digits), 600 kg x 9.81 m/s^2 (the G of the model) = 5886 N.
        assert!(hint("counterweight.balance", 45.0).contains("45 % = 0.45"));
        assert!(hint("drive.wrap_angle", 2.5).contains("2.5 rad = 143.239?"));
        let w = unusual("compensation.tension", 600.0).unwrap();
        assert!(w.contains("600 kg (its weight) = 5886"), "{w}");
        // No tension device is not unusual.
        assert!(unusual("compensation.tension", 0.0).is_none());
    }
}
