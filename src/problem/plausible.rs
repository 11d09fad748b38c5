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

use super::{CounterweightMass, FieldError, Problem, SafetyRule};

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

/// Every physical key of the problem file with its ranges.
pub const RANGES: &[Range] = &[
    Range {
        key: "hoistway.travel",
        unit: "m",
        possible: [0.5, 1500.0],
        typical: [3.0, 800.0],
        slips: &[MM],
    },
    Range {
        key: "hoistway.top_span",
        unit: "m",
        possible: [0.1, 500.0],
        typical: [0.5, 60.0],
        slips: &[MM],
    },
    Range {
        key: "hoistway.pit_loop",
        unit: "m",
        possible: [0.0, 500.0],
        typical: [0.0, 30.0],
        slips: &[MM],
    },
    Range {
        key: "car.cabin_mass",
        unit: "kg",
        possible: [10.0, 1.0e5],
        typical: [150.0, 1.0e4],
        slips: &[TONNE, G_KG],
    },
    Range {
        key: "car.rated_load",
        unit: "kg",
        possible: [10.0, 1.0e5],
        typical: [100.0, 1.0e4],
        slips: &[TONNE, G_KG],
    },
    Range {
        key: "drive.speed",
        unit: "m/s",
        possible: [0.01, 30.0],
        typical: [0.25, 20.0],
        slips: &[M_PER_MIN],
    },
    Range {
        key: "drive.acceleration",
        unit: "m/s^2",
        possible: [0.01, 9.81],
        typical: [0.2, 2.5],
        slips: &[MM_PER_S2],
    },
    Range {
        key: "drive.sheave_diameter",
        unit: "m",
        possible: [0.02, 10.0],
        typical: [0.1, 2.0],
        slips: &[MM],
    },
    Range {
        key: "drive.pulley_diameter",
        unit: "m",
        possible: [0.02, 10.0],
        typical: [0.1, 2.0],
        slips: &[MM],
    },
    Range {
        key: "drive.simple_bends",
        unit: "-",
        possible: [0.0, 100.0],
        typical: [0.0, 6.0],
        slips: &[],
    },
    Range {
        key: "drive.reverse_bends",
        unit: "-",
        possible: [0.0, 100.0],
        typical: [0.0, 4.0],
        slips: &[],
    },
    Range {
        key: "compensation.mass_ratio",
        unit: "-",
        possible: [0.0, 10.0],
        typical: [0.0, 1.5],
        slips: &[],
    },
    Range {
        key: "compensation.tension",
        unit: "N",
        possible: [0.0, 1.0e7],
        typical: [0.0, 2.0e5],
        slips: &[],
    },
    Range {
        key: "counterweight.balance",
        unit: "-",
        possible: [0.0, 1.0],
        typical: [0.35, 0.6],
        slips: &[],
    },
    Range {
        key: "counterweight.mass",
        unit: "kg",
        possible: [10.0, 2.0e5],
        typical: [200.0, 2.0e4],
        slips: &[TONNE],
    },
    Range {
        key: "counterweight.top_span",
        unit: "m",
        possible: [0.1, 500.0],
        typical: [0.5, 60.0],
        slips: &[MM],
    },
    Range {
        key: "damping.rope_loss_time",
        unit: "s",
        possible: [0.0, 10.0],
        typical: [0.0, 0.05],
        slips: &[MS],
    },
    Range {
        key: "damping.car",
        unit: "N s/m",
        possible: [0.0, 1.0e8],
        typical: [0.0, 1.0e6],
        slips: &[],
    },
    Range {
        key: "rope.*.diameter",
        unit: "m",
        possible: [0.001, 0.2],
        typical: [0.004, 0.04],
        slips: &[MM],
    },
    Range {
        key: "rope.*.linear_density",
        unit: "kg/m",
        possible: [0.005, 100.0],
        typical: [0.03, 8.0],
        slips: &[KG_PER_KM],
    },
    Range {
        key: "rope.*.breaking_load",
        unit: "N",
        possible: [500.0, 1.0e8],
        typical: [5.0e3, 5.0e6],
        slips: &[KN],
    },
    Range {
        key: "rope.*.axial_stiffness",
        unit: "N",
        possible: [1.0e3, 1.0e10],
        typical: [1.0e5, 1.0e9],
        slips: &[MN, KN],
    },
    Range {
        key: "design.frame_mass",
        unit: "kg",
        possible: [1.0, 1.0e5],
        typical: [50.0, 2.0e4],
        slips: &[TONNE],
    },
    Range {
        key: "design.rope_count",
        unit: "-",
        possible: [2.0, 100.0],
        typical: [2.0, 20.0],
        slips: &[],
    },
    Range {
        key: "design.jerk",
        unit: "m/s^3",
        possible: [0.01, 1000.0],
        typical: [0.1, 5.0],
        slips: &[MM_PER_S3],
    },
    Range {
        key: "baseline.frame_mass",
        unit: "kg",
        possible: [1.0, 1.0e5],
        typical: [50.0, 2.0e4],
        slips: &[TONNE],
    },
    Range {
        key: "baseline.rope_count",
        unit: "-",
        possible: [2.0, 100.0],
        typical: [2.0, 20.0],
        slips: &[],
    },
    Range {
        key: "baseline.jerk",
        unit: "m/s^3",
        possible: [0.01, 1000.0],
        typical: [0.1, 5.0],
        slips: &[MM_PER_S3],
    },
    Range {
        key: "limits.vibration_pp",
        unit: "m/s^2",
        possible: [1.0e-3, 10.0],
        typical: [0.05, 1.0],
        slips: &[MM_PER_S2],
    },
    Range {
        key: "limits.vibration_a95",
        unit: "m/s^2",
        possible: [1.0e-3, 10.0],
        typical: [0.03, 1.0],
        slips: &[MM_PER_S2],
    },
    Range {
        key: "limits.acceleration",
        unit: "m/s^2",
        possible: [0.01, 9.81],
        typical: [0.3, 3.0],
        slips: &[MM_PER_S2],
    },
    Range {
        key: "limits.flight_time",
        unit: "s",
        possible: [0.1, 3600.0],
        typical: [2.0, 300.0],
        slips: &[MIN],
    },
    Range {
        key: "limits.safety_factor",
        unit: "-",
        possible: [1.0, 1000.0],
        typical: [8.0, 40.0],
        slips: &[],
    },
    Range {
        key: "model.time_step",
        unit: "s",
        possible: [1.0e-6, 0.02],
        typical: [1.0e-4, 0.005],
        slips: &[MS],
    },
    Range {
        key: "model.tail",
        unit: "s",
        possible: [0.0, 120.0],
        typical: [0.0, 10.0],
        slips: &[MS],
    },
];

/// Every physical value of a validated problem with its key path.
pub fn physical_values(p: &Problem) -> Vec<(String, f64)> {
    let mut v: Vec<(String, f64)> = vec![
        ("hoistway.travel".into(), p.hoistway.travel),
        ("hoistway.top_span".into(), p.hoistway.top_span),
        ("hoistway.pit_loop".into(), p.hoistway.pit_loop),
        ("car.cabin_mass".into(), p.car.cabin_mass),
        ("car.rated_load".into(), p.car.rated_load),
        ("drive.speed".into(), p.drive.speed),
        ("drive.acceleration".into(), p.drive.acceleration),
        ("drive.sheave_diameter".into(), p.drive.sheave_diameter),
        ("drive.pulley_diameter".into(), p.drive.pulley_diameter),
        ("drive.simple_bends".into(), f64::from(p.drive.simple_bends)),
        (
            "drive.reverse_bends".into(),
            f64::from(p.drive.reverse_bends),
        ),
        ("compensation.mass_ratio".into(), p.compensation.mass_ratio),
        ("compensation.tension".into(), p.compensation.tension),
        ("damping.rope_loss_time".into(), p.damping.rope_loss_time),
        ("damping.car".into(), p.damping.car),
    ];
    if let Some(cw) = &p.counterweight {
        match cw.mass {
            CounterweightMass::Balance { q } => v.push(("counterweight.balance".into(), q)),
            CounterweightMass::Fixed { mass_kg } => v.push(("counterweight.mass".into(), mass_kg)),
        }
        v.push(("counterweight.top_span".into(), cw.top_span));
    }
    for r in p.catalogue.values() {
        let k = |f: &str| format!("rope.{}.{f}", r.id);
        v.push((k("diameter"), r.diameter));
        v.push((k("linear_density"), r.linear_density));
        v.push((k("breaking_load"), r.breaking_load));
        v.push((k("axial_stiffness"), r.axial_stiffness));
    }
    let d = &p.design;
    for x in d.frame_mass {
        v.push(("design.frame_mass".into(), x));
    }
    for n in d.rope_count {
        v.push(("design.rope_count".into(), f64::from(n)));
    }
    for x in d.jerk {
        v.push(("design.jerk".into(), x));
    }
    if let Some(b) = &p.baseline {
        v.push(("baseline.frame_mass".into(), b.frame_mass));
        v.push(("baseline.rope_count".into(), f64::from(b.rope_count)));
        let mut jerks = b.jerks.0.to_vec();
        jerks.dedup();
        for x in jerks {
            v.push(("baseline.jerk".into(), x));
        }
    }
    let l = &p.limits;
    v.push(("limits.vibration_pp".into(), l.vibration_pp));
    v.push(("limits.vibration_a95".into(), l.vibration_a95));
    v.push(("limits.acceleration".into(), l.acceleration));
    if let Some(ft) = l.flight_time {
        v.push(("limits.flight_time".into(), ft));
    }
    if let SafetyRule::Minimum { value } = l.safety_factor {
        v.push(("limits.safety_factor".into(), value));
    }
    v.push(("model.time_step".into(), p.model.time_step));
    v.push(("model.tail".into(), p.model.tail));
    v
}

/// Refusals (values outside the possible range) and warnings (outside the typical range) of a
/// validated problem, one per key and value.
pub fn screen(p: &Problem) -> (Vec<FieldError>, Vec<FieldError>) {
    let mut errors = Vec::new();
    let mut warnings = Vec::new();
    for (key, x) in physical_values(p) {
        if let Some(m) = impossible(&key, x) {
            errors.push(FieldError { key, message: m });
        } else if let Some(m) = unusual(&key, x) {
            warnings.push(FieldError { key, message: m });
        }
    }
    (errors, warnings)
}

/// The ranges of a key path (`rope.<id>.<field>` matches `rope.*.<field>`).
pub fn range_of(key: &str) -> Option<&'static Range> {
    let generic;
    let k = if let Some(rest) = key.strip_prefix("rope.") {
        let field = rest.rsplit('.').next().unwrap_or(rest);
        generic = format!("rope.*.{field}");
        generic.as_str()
    } else {
        key
    };
    RANGES.iter().find(|r| r.key == k)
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
    if inside(x, r.typical) || !inside(x, r.possible) {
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
    }

    #[test]
    fn the_millisecond_slip_is_named() {
        let w = unusual("damping.rope_loss_time", 3.0).unwrap();
        assert!(w.contains("did you mean 3 ms = 0.003?"), "{w}");
        assert!(unusual("damping.rope_loss_time", 0.003).is_none());
    }
}
