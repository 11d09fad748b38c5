//! `[counterweight]`: the counterweight on the other side of the traction sheave (1:1 roping), its
//! mass as a balance ratio `q` in \[0, 1\] \[-\] (counterweight = cabin + frame + q × rated load) or a
//! fixed mass \[kg\] (exactly one of the two), and its top span `l_wtop` \[m\] (required, positive).

use super::car::Car;
use crate::problem::defaults::MAX_BALANCE;
use crate::problem::errors::{fmt_num, Errs};
use crate::problem::plausible::range::{hint_in, Range, MM, PERCENT, TONNE};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// `\[counterweight\]`: the counterweight hanging on the other side of the traction sheave (1:1 roping).
/// Exactly one of `balance` and `mass` is given.
#[derive(Debug, Clone, Default, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawCounterweight {
    /// Balance ratio `q` [-], in `[0, 1]`: counterweight mass = cabin + frame + `q` * rated load.
    #[schemars(extend("x-unit" = "-", "minimum" = 0.0, "maximum" = MAX_BALANCE))]
    pub balance: Option<f64>,
    /// Fixed counterweight mass \[kg\], > 0 (instead of `balance`).
    #[schemars(extend("x-unit" = "kg", "exclusiveMinimum" = 0.0))]
    pub mass: Option<f64>,
    /// `l_wtop` \[m\], > 0: unstretched span from the sheave departure point to the counterweight hitch with
    /// the counterweight at its top (car at the bottom landing).
    #[schemars(required, extend("x-unit" = "m", "exclusiveMinimum" = 0.0))]
    pub top_span: Option<f64>,
}

/// How the counterweight mass is set.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum CounterweightMass {
    /// `M_cwt = cabin + frame + q * rated_load` with the balance ratio `q` [-].
    Balance {
        /// Balance ratio `q` [-], in `[0, 1]`.
        q: f64,
    },
    /// A fixed counterweight mass.
    Fixed {
        /// Counterweight mass \[kg\].
        mass_kg: f64,
    },
}

/// The counterweight on the other side of the traction sheave (1:1 roping, model.md section 8.1).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Counterweight {
    /// Balance ratio or fixed mass.
    pub mass: CounterweightMass,
    /// `l_wtop`: unstretched span from the sheave departure point to the counterweight hitch with the
    /// counterweight at its top (car at the bottom landing) \[m\].
    pub top_span: f64,
}

impl Counterweight {
    /// Counterweight mass `M_cwt` \[kg\] for a car-frame mass \[kg\]: `cabin + frame + q * rated_load`
    /// with the file's balance ratio, or the fixed mass.
    pub fn mass_kg(&self, car: &Car, frame_mass: f64) -> f64 {
        match self.mass {
            CounterweightMass::Balance { q } => self.mass_for_balance(car, frame_mass, q),
            CounterweightMass::Fixed { mass_kg } => mass_kg,
        }
    }

    /// Counterweight mass \[kg\] for a frame mass \[kg\] and a design balance ratio `q` [-]
    /// (`cabin + frame + q * rated_load`, the installation's formula
    /// [`crate::installation::counterweight_for_balance`]), whatever the file sets.
    pub fn mass_for_balance(&self, car: &Car, frame_mass: f64, q: f64) -> f64 {
        crate::installation::counterweight_for_balance(
            car.cabin_mass,
            frame_mass,
            q,
            car.rated_load,
        )
    }

    /// The balance ratio of the file, when the mass is given by one [-].
    pub fn balance(&self) -> Option<f64> {
        match self.mass {
            CounterweightMass::Balance { q } => Some(q),
            CounterweightMass::Fixed { .. } => None,
        }
    }
}

pub(in crate::problem) fn validate_counterweight(
    e: &mut Errs,
    c: &RawCounterweight,
) -> Option<Counterweight> {
    let top_span = e.req("counterweight.top_span", &c.top_span, "m");
    let span_ok = top_span.is_some_and(|x| e.positive("counterweight.top_span", x, "m"));
    let mass = match (c.balance, c.mass) {
        (Some(q), Some(m)) => {
            e.push(
                "counterweight.mass",
                format!(
                    "{} kg: give either counterweight.balance ({}) or counterweight.mass, not both",
                    fmt_num(m),
                    fmt_num(q)
                ),
            );
            None
        }
        (None, None) => {
            e.push(
                "counterweight.balance",
                "missing: give counterweight.balance (q [-], counterweight = cabin + frame + q * rated_load) or counterweight.mass [kg]",
            );
            None
        }
        (Some(q), None) => {
            if !e.finite("counterweight.balance", q, "") {
                None
            } else if !(0.0..=MAX_BALANCE).contains(&q) {
                e.push(
                    "counterweight.balance",
                    format!(
                        "{}: the balance ratio q must lie in [0, {MAX_BALANCE}] (counterweight = cabin + frame + q * rated_load){}",
                        fmt_num(q),
                        hint_in(RANGES, "counterweight.balance", q)
                    ),
                );
                None
            } else {
                Some(CounterweightMass::Balance { q })
            }
        }
        (None, Some(m)) => e
            .positive("counterweight.mass", m, "kg")
            .then_some(CounterweightMass::Fixed { mass_kg: m }),
    };
    let mass = mass?;
    span_ok.then(|| Counterweight {
        mass,
        top_span: top_span.unwrap_or_default(),
    })
}

/// The plausibility ranges of the table's keys ([`crate::problem::plausible`]).
pub const RANGES: &[Range] = &[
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
];

/// The table's numbers for the plausibility screen, with their key paths.
pub fn file_values(c: &RawCounterweight, put: &mut dyn FnMut(&str, Option<f64>)) {
    put("counterweight.balance", c.balance);
    put("counterweight.mass", c.mass);
    put("counterweight.top_span", c.top_span);
}

/// The table's numeric keys that may be absent from a file and still be set by `sweep --set`
/// (their defaults apply when absent).
pub const OPTIONAL_NUMERIC: &[&str] = &[
    "counterweight.balance",
    "counterweight.mass",
    "counterweight.top_span",
];
