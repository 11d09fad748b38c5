//! `[uncertainty]`: the uncertain inputs, declared once in [`UNCERTAIN_INPUTS`], each with its key,
//! unit, scenario label, validation rule and perturbation of the installation
//! ([`crate::installation::Installation`]). A scenario ([`Scenario`]) is one combination of the
//! listed values (the first input of the registry outermost, the last innermost); the evaluation
//! simulates every load case on the installation each scenario perturbs
//! ([`Scenario::installation`]). Adding an uncertain input is one entry of [`UNCERTAIN_INPUTS`]
//! plus its field in [`RawUncertainty`] (and the installation's figure it perturbs).

use crate::installation::Installation;
use crate::problem::errors::{fmt_num, Errs};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize, Serializer};
use std::collections::HashMap;

/// `\[uncertainty\]`: lists of values of uncertain inputs (each 1 to 16 values, at most 64
/// combinations); a list not given keeps the nominal value.
#[derive(Debug, Clone, Default, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawUncertainty {
    /// Factors multiplying every rope's EA, each in (0, 10] [-].
    #[schemars(extend("x-unit" = "-", "minItems" = 1, "maxItems" = 16))]
    pub axial_stiffness_factor: Option<Vec<f64>>,
    /// Rope loss times replacing damping.rope_loss_time, each >= 0 \[s\].
    #[schemars(extend("x-unit" = "s", "minItems" = 1, "maxItems" = 16))]
    pub rope_loss_time: Option<Vec<f64>>,
    /// Eccentricity phases replacing machine.eccentricity_phase, each finite; needs a
    /// machine.eccentricity \[deg\].
    #[schemars(extend("x-unit" = "deg", "minItems" = 1, "maxItems" = 16))]
    pub eccentricity_phase: Option<Vec<f64>>,
}

/// Most values accepted in one `[uncertainty]` list [-].
pub const MAX_UNCERTAIN_VALUES: usize = 16;
/// Most scenarios (combinations of the `[uncertainty]` lists) of one problem [-]: each multiplies the
/// simulations of every design.
pub const MAX_SCENARIOS: usize = 64;
/// Largest accepted `uncertainty.axial_stiffness_factor` [-].
pub const MAX_AXIAL_STIFFNESS_FACTOR: f64 = 10.0;

/// One uncertain input: how the file lists it, how a scenario names it, which values are accepted
/// and how a value perturbs the installation.
#[derive(Debug)]
pub struct UncertainInput {
    /// Key path, `uncertainty.<name>`.
    pub key: &'static str,
    /// Unit of the file's values as error messages write it (`""` for a factor, `s`, `deg`).
    pub unit: &'static str,
    /// Unit suffix of the values in the report's inputs table (`""`, `" s"`, `"°"`).
    pub table_unit: &'static str,
    /// The scenario label's text before the number, e.g. `EA×`.
    pub label_before: &'static str,
    /// Factor from the file's value to the number the label shows [-] (1e3: s to ms).
    pub label_scale: f64,
    /// The scenario label's text after the number, e.g. ` ms`.
    pub label_after: &'static str,
    /// The rule a value must hold: `None` when it does, else the rule's words.
    pub rule: fn(f64) -> Option<&'static str>,
    /// Accepted only where `[machine]` gives an eccentricity (`machine.eccentricity > 0`).
    pub needs_eccentricity: bool,
    /// The file's list of this input.
    pub raw: fn(&RawUncertainty) -> Option<&Vec<f64>>,
    /// Put a value (in the file's unit) into the installation.
    pub apply: fn(&mut Installation, f64),
    /// Key of the scenario's value in `simulation.json`'s and `results.json`'s `scenarios`.
    pub json_key: &'static str,
    /// That value, from the scenario's value of this input (file unit; `None` when not listed) and
    /// the unperturbed installation (`None`: written as null).
    pub json_value: fn(Option<f64>, &Installation) -> Option<f64>,
}

impl UncertainInput {
    /// The name within `[uncertainty]`, e.g. `rope_loss_time`.
    pub fn name(&self) -> &'static str {
        self.key.strip_prefix("uncertainty.").unwrap_or(self.key)
    }

    /// The label part of a value, e.g. `loss 1 ms` (the number rounded to 9 significant digits).
    pub fn label(&self, value: f64) -> String {
        format!(
            "{}{}{}",
            self.label_before,
            label_num(value * self.label_scale),
            self.label_after
        )
    }
}

/// The uncertain inputs, in the order their combinations are taken (the first outermost).
pub static UNCERTAIN_INPUTS: [UncertainInput; 3] = [
    UncertainInput {
        key: "uncertainty.axial_stiffness_factor",
        unit: "",
        table_unit: "",
        label_before: "EA×",
        label_scale: 1.0,
        label_after: "",
        rule: |x| {
            (!(x.is_finite() && x > 0.0 && x <= MAX_AXIAL_STIFFNESS_FACTOR))
                .then_some("must be a finite number in (0, 10]")
        },
        needs_eccentricity: false,
        raw: |u| u.axial_stiffness_factor.as_ref(),
        apply: |inst, x| inst.axial_stiffness_factor = x,
        json_key: "axial_stiffness_factor",
        json_value: |v, inst| Some(v.unwrap_or(inst.axial_stiffness_factor)),
    },
    UncertainInput {
        key: "uncertainty.rope_loss_time",
        unit: "s",
        table_unit: " s",
        label_before: "loss ",
        label_scale: 1e3,
        label_after: " ms",
        rule: |x| (!(x.is_finite() && x >= 0.0)).then_some("must be a finite number >= 0"),
        needs_eccentricity: false,
        raw: |u| u.rope_loss_time.as_ref(),
        apply: |inst, x| inst.rope_loss_time = x,
        json_key: "rope_loss_time_s",
        json_value: |v, inst| Some(v.unwrap_or(inst.rope_loss_time)),
    },
    UncertainInput {
        key: "uncertainty.eccentricity_phase",
        unit: "deg",
        table_unit: "°",
        label_before: "ecc ",
        label_scale: 1.0,
        label_after: "°",
        rule: |x| (!x.is_finite()).then_some("must be a finite number"),
        needs_eccentricity: true,
        raw: |u| u.eccentricity_phase.as_ref(),
        apply: |inst, x| {
            if let Some(m) = inst.machine.as_mut() {
                m.eccentricity_phase = x.to_radians();
            }
        },
        json_key: "eccentricity_phase_deg",
        // The phase the simulation used, in degrees again; null where the machine's own holds.
        json_value: |v, _| v.map(|x| x.to_radians().to_degrees()),
    },
];

/// The uncertain input of a key path `uncertainty.<name>`.
pub fn uncertain_input(key: &str) -> Option<&'static UncertainInput> {
    UNCERTAIN_INPUTS.iter().find(|i| i.key == key)
}

/// One listed uncertain input and its values (file units).
#[derive(Debug, Clone)]
pub struct UncertainList {
    /// The input.
    pub input: &'static UncertainInput,
    /// Its values, in the file's unit ([`UncertainInput::unit`]).
    pub values: Vec<f64>,
}

/// Uncertain inputs (`[uncertainty]`): every combination of the listed values is a scenario, and every
/// constraint and the objective are taken at the worst scenario × load case. A list not given keeps
/// the nominal value of the problem.
#[derive(Debug, Clone, Default)]
pub struct Uncertainty {
    /// The listed inputs, in the order of [`UNCERTAIN_INPUTS`].
    pub lists: Vec<UncertainList>,
}

impl Uncertainty {
    /// The values listed for the input of `key` (`uncertainty.<name>`), file units.
    pub fn values(&self, key: &str) -> Option<&[f64]> {
        self.lists
            .iter()
            .find(|l| l.input.key == key)
            .map(|l| l.values.as_slice())
    }

    /// The scenarios: every combination of the lists, the first list outermost.
    pub fn scenarios(&self) -> Vec<Scenario> {
        let mut out = vec![Vec::new()];
        for l in &self.lists {
            out = out
                .into_iter()
                .flat_map(|head: Vec<(&'static UncertainInput, f64)>| {
                    l.values.iter().map(move |&x| {
                        let mut s = head.clone();
                        s.push((l.input, x));
                        s
                    })
                })
                .collect();
        }
        out.into_iter().map(Scenario::new).collect()
    }
}

impl PartialEq for Uncertainty {
    fn eq(&self, other: &Self) -> bool {
        self.lists.len() == other.lists.len()
            && self
                .lists
                .iter()
                .zip(&other.lists)
                .all(|(a, b)| a.input.key == b.input.key && a.values == b.values)
    }
}

impl Serialize for Uncertainty {
    /// As the file's table: `{ "<name>": [values], ... }`.
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = s.serialize_map(Some(self.lists.len()))?;
        for l in &self.lists {
            m.serialize_entry(l.input.name(), &l.values)?;
        }
        m.end()
    }
}

/// One combination of the uncertain inputs: a list of (input, value) perturbations of the
/// installation.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// Label, e.g. `EA×0.85, loss 1 ms, ecc 90°` (only the uncertain inputs; `nominal` without
    /// `[uncertainty]`).
    pub label: String,
    /// The perturbations, in the order of [`UNCERTAIN_INPUTS`], values in the file's unit.
    pub values: Vec<(&'static UncertainInput, f64)>,
}

impl Scenario {
    /// The scenario of these perturbations, labelled by their parts (`nominal` for none).
    pub fn new(values: Vec<(&'static UncertainInput, f64)>) -> Scenario {
        let label = if values.is_empty() {
            "nominal".to_string()
        } else {
            let parts: Vec<String> = values.iter().map(|(i, x)| i.label(*x)).collect();
            parts.join(", ")
        };
        Scenario { label, values }
    }

    /// The one scenario of a problem without `[uncertainty]`.
    pub fn nominal() -> Scenario {
        Scenario::new(Vec::new())
    }

    /// The value of the input of `key` in this scenario (file unit), when it is listed.
    pub fn value(&self, key: &str) -> Option<f64> {
        self.values
            .iter()
            .find(|(i, _)| i.key == key)
            .map(|&(_, x)| x)
    }

    /// `base` with this scenario's perturbations applied.
    pub fn installation(&self, base: &Installation) -> Installation {
        let mut inst = base.clone();
        for (input, x) in &self.values {
            (input.apply)(&mut inst, *x);
        }
        inst
    }

    /// The scenario's values as `simulation.json` lists them, one key per registry entry, from the
    /// unperturbed installation `base` for inputs not listed.
    pub fn json_values(&self, base: &Installation) -> Vec<(&'static str, Option<f64>)> {
        UNCERTAIN_INPUTS
            .iter()
            .map(|i| (i.json_key, (i.json_value)(self.value(i.key), base)))
            .collect()
    }
}

/// A number as a label shows it: rounded to 9 significant digits, no trailing zeros.
pub(crate) fn label_num(x: f64) -> String {
    let s = format!("{:.9e}", x);
    let v: f64 = s.parse().unwrap_or(x);
    format!("{v}")
}

/// `[uncertainty]`: each list 1 to [`MAX_UNCERTAIN_VALUES`] values holding its input's rule, no two
/// with the same label, at most [`MAX_SCENARIOS`] combinations; an input that needs an eccentricity
/// only where `[machine]` gives one (`eccentric`). `hint` is the plausibility screen's unit-slip
/// hint of a key and value (`problem::plausible::hint`), appended to a broken rule's message.
pub(in crate::problem) fn validate_uncertainty(
    e: &mut Errs,
    u: &RawUncertainty,
    eccentric: bool,
    hint: fn(&str, f64) -> String,
) -> Option<Uncertainty> {
    let before = e.0.len();
    let mut lists = Vec::new();
    for input in &UNCERTAIN_INPUTS {
        let Some(v) = (input.raw)(u) else {
            continue;
        };
        validate_list(e, input, v, hint);
        if input.needs_eccentricity && !eccentric {
            e.push(
                input.key,
                "given without an eccentricity: needs [machine] with machine.eccentricity > 0 [m]",
            );
        }
        lists.push(UncertainList {
            input,
            values: v.clone(),
        });
    }
    let n = lists
        .iter()
        .map(|l| l.values.len().max(1))
        .product::<usize>();
    if n > MAX_SCENARIOS {
        e.push(
            "uncertainty",
            format!(
                "{n} scenarios (every combination of the lists): must be at most {MAX_SCENARIOS}"
            ),
        );
    }
    (e.0.len() == before).then_some(Uncertainty { lists })
}

/// One `[uncertainty]` list: its length, each value's rule and no label twice.
fn validate_list(e: &mut Errs, input: &UncertainInput, v: &[f64], hint: fn(&str, f64) -> String) {
    let key = input.key;
    // "0.5 s", or "0.5" for a factor (no unit).
    let with_unit = |x: String| {
        if input.unit.is_empty() {
            x
        } else {
            format!("{x} {}", input.unit)
        }
    };
    if v.is_empty() {
        e.push(
            key,
            format!("{}: must list at least one value", with_unit("[]".into())),
        );
    } else if v.len() > MAX_UNCERTAIN_VALUES {
        e.push(
            key,
            format!(
                "{} values: must list at most {MAX_UNCERTAIN_VALUES}",
                v.len()
            ),
        );
    }
    // Two values with the same scenario label are the same scenario simulated twice.
    let mut seen: HashMap<String, usize> = HashMap::new();
    for (i, &x) in v.iter().enumerate() {
        let k = format!("{key}[{i}]");
        if let Some(why) = (input.rule)(x) {
            let slip = hint(key, x);
            e.push(k, format!("{}: {why}{slip}", with_unit(fmt_num(x))));
            continue;
        }
        let label = label_num(x * input.label_scale);
        if let Some(j) = seen.get(&label) {
            e.push(
                k,
                format!(
                    "{}: the same value as {key}[{j}] (one scenario listed twice, simulated twice): give each value once",
                    with_unit(fmt_num(x))
                ),
            );
            continue;
        }
        seen.insert(label, i);
    }
}
