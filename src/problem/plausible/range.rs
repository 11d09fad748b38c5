//! The form of a plausibility range ([`Range`]: the possible and the typical values of one key, the
//! unit slips to name) and the unit slips shared by the tables' ranges. Each table's file
//! (`problem::tables`) states its keys' ranges; [`super::RANGES`] is their concatenation.

use crate::consts::G;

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

pub const MM: Slip = Slip {
    unit: "mm",
    factor: 1e-3,
};
pub const MS: Slip = Slip {
    unit: "ms",
    factor: 1e-3,
};
pub const KN: Slip = Slip {
    unit: "kN",
    factor: 1e3,
};
pub const MN: Slip = Slip {
    unit: "MN",
    factor: 1e6,
};
pub const TONNE: Slip = Slip {
    unit: "t",
    factor: 1e3,
};
pub const G_KG: Slip = Slip {
    unit: "g",
    factor: 1e-3,
};
pub const M_PER_MIN: Slip = Slip {
    unit: "m/min",
    factor: 1.0 / 60.0,
};
pub const MM_PER_S3: Slip = Slip {
    unit: "mm/s^3",
    factor: 1e-3,
};
pub const MM_PER_S2: Slip = Slip {
    unit: "mm/s^2",
    factor: 1e-3,
};
pub const MIN: Slip = Slip {
    unit: "min",
    factor: 60.0,
};
pub const KG_PER_KM: Slip = Slip {
    unit: "kg/km",
    factor: 1e-3,
};
pub const G_PER_M: Slip = Slip {
    unit: "g/m",
    factor: 1e-3,
};
pub const UM: Slip = Slip {
    unit: "um",
    factor: 1e-6,
};
/// A fraction typed in percent: 45 (%) for 0.45.
pub const PERCENT: Slip = Slip {
    unit: "%",
    factor: 0.01,
};
/// An angle typed in radians where the key is in degrees: 3.14159 (rad) for 180 deg.
pub const RAD: Slip = Slip {
    unit: "rad",
    factor: 180.0 / std::f64::consts::PI,
};
/// A force typed as the mass that weighs it: 600 (kg) for 600 kg x g = 5884 N.
pub const KG_WEIGHT: Slip = Slip {
    unit: "kg (its weight)",
    factor: G,
};
pub const KN_M: Slip = Slip {
    unit: "kN m",
    factor: 1e3,
};
pub const KG_CM2: Slip = Slip {
    unit: "kg cm^2",
    factor: 1e-4,
};
pub const RAD_PER_S: Slip = Slip {
    unit: "rad/s",
    factor: 1.0 / (2.0 * std::f64::consts::PI),
};

pub const KHZ: Slip = Slip {
    unit: "kHz",
    factor: 1e3,
};
/// A percentage written as a fraction (0.95 for 95 %).
pub const FRACTION: Slip = Slip {
    unit: "as a fraction",
    factor: 100.0,
};

pub(in crate::problem) fn inside(x: f64, r: [f64; 2]) -> bool {
    x >= r[0] && x <= r[1]
}

/// Render `x` compactly, rounded to 6 significant digits (`0.013`, `75000`, `9.2e18`).
pub(in crate::problem) fn num(x: f64) -> String {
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
pub(in crate::problem) fn slip_hint(r: &Range, x: f64) -> String {
    for s in r.slips {
        let si = x * s.factor;
        if inside(si, r.typical) {
            return format!(": did you mean {} {} = {}?", num(x), s.unit, num(si));
        }
    }
    String::new()
}

pub(in crate::problem) fn unit_suffix(r: &Range) -> String {
    if r.unit == "-" {
        String::new()
    } else {
        format!(" {}", r.unit)
    }
}

/// The likely-slip hint for `x` at the key of `r` (`": did you mean 45 % = 0.45?"`), or an empty
/// string inside the typical range or for a non-finite `x`.
pub fn hint_for(r: &Range, x: f64) -> String {
    if x.is_finite() && !inside(x, r.typical) {
        slip_hint(r, x)
    } else {
        String::new()
    }
}

/// [`hint_for`] with the range of `key` (a plain key path, no list index) in a table's `ranges`: what
/// the table's rules add to a refusal before the ranges are screened.
pub fn hint_in(ranges: &[Range], key: &str, x: f64) -> String {
    ranges
        .iter()
        .find(|r| r.key == key)
        .map_or_else(String::new, |r| hint_for(r, x))
}
