//! Parameter sweeps: evaluate the baseline design of a problem for each value of one key (or the grid of
//! two keys), the way the seed paper varies the suspended mass per rope and the rope's linear density.
//!
//! A key is any numeric key path of the problem file (`baseline.frame_mass`, `drive.speed`,
//! `damping.rope_loss_time`, `rope.<id>.linear_density`, ...) or the derived `per_rope_mass`, which sets
//! `baseline.frame_mass` so that the suspended mass per rope (cabin + frame + load) / n takes that value
//! \[kg\] at the load fraction of the swept case. Values are written into the TOML document and the whole
//! file is validated again, so a swept value gets exactly the errors a problem file would.

use crate::problem::{FieldError, Problem, ProblemError};
use toml::Value;

/// The derived key that sets the suspended mass per rope \[kg\].
pub const PER_ROPE_MASS: &str = "per_rope_mass";

/// Whether `key` is an `[uncertainty]` list `--set` accepts (an input of
/// [`crate::problem::UNCERTAIN_INPUTS`]): each point of the sweep sets the list to its one value.
fn is_uncertain_key(key: &str) -> bool {
    crate::problem::uncertain_input(key).is_some()
}

/// One swept key and its values.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepAxis {
    /// Key path, e.g. `rope.seed-13.linear_density`.
    pub key: String,
    /// Values, in the key's SI unit; for a word or true/false key the positions 0, 1, ... of
    /// `choices` (used as the plots' x values).
    pub values: Vec<f64>,
    /// The words or booleans of a non-numeric key (`drive.groove=u-undercut,v`), `None` for numbers.
    pub choices: Option<Vec<SetValue>>,
}

/// A value written into the problem file by `--set`.
#[derive(Debug, Clone, PartialEq)]
pub enum SetValue {
    /// A number, in the key's SI unit.
    Number(f64),
    /// A word (`drive.groove=v`, `drive.stall_protection=safety-device`).
    Text(String),
    /// `true` or `false` (`drive.hardened=true`).
    Bool(bool),
}

impl std::fmt::Display for SetValue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SetValue::Number(x) => write!(f, "{x}"),
            SetValue::Text(s) => f.write_str(s),
            SetValue::Bool(b) => write!(f, "{b}"),
        }
    }
}

impl SweepAxis {
    /// The value written at the axis value `v` (a number, or the choice at position `v`).
    pub fn value(&self, v: f64) -> SetValue {
        match &self.choices {
            Some(c) => c.get(v as usize).cloned().unwrap_or(SetValue::Number(v)),
            None => SetValue::Number(v),
        }
    }

    /// How the axis value `v` is printed in tables and legends.
    pub fn label(&self, v: f64) -> String {
        self.value(v).to_string()
    }
}

/// Why a sweep specification was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SweepError {
    /// `--set` is not `KEY=V1,V2,...` with numbers.
    #[error("--set {0}")]
    Syntax(String),
    /// The key does not name a numeric value of the problem file.
    #[error("--set {key}: {message}")]
    UnknownKey {
        /// The key.
        key: String,
        /// Why.
        message: String,
    },
    /// A swept value makes the problem invalid; the message lists the validation errors (each naming
    /// its key, value, unit and rule), prefixed by the swept assignment when no error names it (a
    /// derived key such as `per_rope_mass`).
    #[error("{message}")]
    Invalid {
        /// The validation errors in one line, as printed.
        message: String,
        /// The same errors with their parts (key, value, unit, rule).
        errors: Vec<FieldError>,
    },
}

/// One shard of a sweep's grid: `index` of `count`, 1-based as written on the command line (`3/8`).
///
/// The grid's points, numbered 0, 1, ... in the order a single run evaluates them (the first key
/// slowest), are dealt round-robin: point k belongs to shard `k % count + 1`. Neighbouring values of a
/// key cost about the same to simulate, so dealing them out balances the shards better than cutting
/// the grid into blocks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This shard, 1 to `count`.
    pub index: usize,
    /// How many shards the grid is split into.
    pub count: usize,
}

impl Shard {
    /// Whether grid point `k` (0-based) belongs to this shard.
    pub fn contains(&self, k: usize) -> bool {
        k % self.count + 1 == self.index
    }
}

/// Parse `I/N` (1 <= I <= N).
pub fn parse_shard(spec: &str) -> Result<Shard, SweepError> {
    let bad = || {
        SweepError::Syntax(format!(
            "--shard {spec}: expected I/N with whole numbers 1 <= I <= N (e.g. 3/8)"
        ))
    };
    let (i, n) = spec.split_once('/').ok_or_else(bad)?;
    let index: usize = i.trim().parse().map_err(|_| bad())?;
    let count: usize = n.trim().parse().map_err(|_| bad())?;
    if count == 0 || index == 0 || index > count {
        return Err(bad());
    }
    Ok(Shard { index, count })
}

/// Keys that take a word or `true`/`false` and may be set by `--set` when the file leaves them out.
pub const OPTIONAL_CHOICE: [&str; 6] = [
    "drive.groove",
    "drive.hardened",
    "drive.stall_protection",
    "limits.dynamic_traction",
    "limits.safety_factor",
    "objective.minimize",
];

/// Parse `KEY=V1,V2,...`: all numbers, or all words / `true` / `false` (a choice axis).
pub fn parse_axis(spec: &str) -> Result<SweepAxis, SweepError> {
    let (key, vals) = spec
        .split_once('=')
        .ok_or_else(|| SweepError::Syntax(format!("{spec}: expected KEY=V1,V2,...")))?;
    let key = key.trim().to_string();
    if key.is_empty() {
        return Err(SweepError::Syntax(format!("{spec}: empty key")));
    }
    let words: Vec<&str> = vals.split(',').map(str::trim).collect();
    if words.iter().all(|w| w.parse::<f64>().is_err()) {
        if let Some(w) = words.iter().find(|w| w.is_empty()) {
            return Err(SweepError::Syntax(format!("{spec}: empty value \"{w}\"")));
        }
        let choices: Vec<SetValue> = words
            .iter()
            .map(|w| match *w {
                "true" => SetValue::Bool(true),
                "false" => SetValue::Bool(false),
                _ => SetValue::Text(w.to_string()),
            })
            .collect();
        return Ok(SweepAxis {
            key,
            values: (0..choices.len()).map(|i| i as f64).collect(),
            choices: Some(choices),
        });
    }
    let mut values = Vec::new();
    for v in vals.split(',') {
        let x: f64 = v.trim().parse().map_err(|_| {
            SweepError::Syntax(format!(
                "{spec}: \"{}\" is not a number (give all numbers, or all words / true / false)",
                v.trim()
            ))
        })?;
        if !x.is_finite() {
            return Err(SweepError::Syntax(format!(
                "{spec}: {x} is not a finite number"
            )));
        }
        values.push(x);
    }
    Ok(SweepAxis {
        key,
        values,
        choices: None,
    })
}

/// Set `key` to `value` in a parsed problem document. `per_rope_mass` needs the rope count, cabin mass,
/// rated load and load fraction to turn into a frame mass, so it is handled by [`apply`].
fn set_key(doc: &mut Value, key: &str, value: &SetValue) -> Result<(), String> {
    let value = match value {
        SetValue::Number(x) => *x,
        other => return set_choice(doc, key, other),
    };
    let parts: Vec<&str> = key.split('.').collect();
    if parts[0] == "rope" {
        // rope.<id>.<field>: the id may itself contain dots, the field is the last part.
        if parts.len() < 3 {
            return Err("rope keys are rope.<id>.<field>".into());
        }
        let field = parts[parts.len() - 1];
        let id = parts[1..parts.len() - 1].join(".");
        if ![
            "diameter",
            "linear_density",
            "breaking_load",
            "axial_stiffness",
        ]
        .contains(&field)
        {
            return Err(format!(
                "\"{field}\" is not a numeric rope field (diameter, linear_density, breaking_load, axial_stiffness)"
            ));
        }
        let table = doc.as_table_mut().ok_or("the problem is not a table")?;
        let ropes = table
            .entry("rope")
            .or_insert_with(|| Value::Array(Vec::new()))
            .as_array_mut()
            .ok_or("`rope` is not an array of tables")?;
        let pos = ropes
            .iter()
            .position(|r| r.get("id").and_then(Value::as_str) == Some(id.as_str()));
        let entry = match pos {
            Some(i) => &mut ropes[i],
            None => {
                // A built-in rope not yet overridden in the file: add an override entry.
                if !crate::rope::builtin().contains_key(&id) {
                    return Err(format!(
                        "no rope \"{id}\" in the file or the built-in catalogue"
                    ));
                }
                let mut t = toml::map::Map::new();
                t.insert("id".into(), Value::String(id.clone()));
                ropes.push(Value::Table(t));
                ropes.last_mut().expect("just pushed")
            }
        };
        entry
            .as_table_mut()
            .ok_or("rope entry is not a table")?
            .insert(field.into(), Value::Float(value));
        return Ok(());
    }
    if parts.len() == 2 && is_uncertain_key(key) {
        // uncertainty.<list>: each point sets the list to its one value (one scenario per point).
        let table = doc
            .as_table_mut()
            .ok_or("the problem is not a table")?
            .entry("uncertainty")
            .or_insert_with(|| Value::Table(toml::map::Map::new()))
            .as_table_mut()
            .ok_or("`uncertainty` is not a table")?;
        table.insert(parts[1].into(), Value::Array(vec![Value::Float(value)]));
        return Ok(());
    }
    if parts.len() == 4 && parts[0] == "machine" && parts[1] == "ripple" {
        // machine.ripple.<index>.<field>: a harmonic of [[machine.ripple]] (index from 0).
        let field = parts[3];
        if !["order", "amplitude", "phase"].contains(&field) {
            return Err(format!(
                "\"{field}\" is not a ripple field (order, amplitude, phase)"
            ));
        }
        let i: usize = parts[2]
            .parse()
            .map_err(|_| format!("\"{}\": the ripple index must be a whole number", parts[2]))?;
        let list = doc
            .get_mut("machine")
            .and_then(|m| m.get_mut("ripple"))
            .and_then(Value::as_array_mut)
            .ok_or("the file has no [[machine.ripple]]")?;
        let n = list.len();
        let entry = list
            .get_mut(i)
            .and_then(Value::as_table_mut)
            .ok_or_else(|| format!("ripple index {i}: the file has {n} harmonics"))?;
        entry.insert(field.into(), Value::Float(value));
        return Ok(());
    }
    let (last, parents) = parts.split_last().expect("split always yields one part");
    let mut cur = doc;
    for (i, p) in parents.iter().enumerate() {
        cur = cur
            .as_table_mut()
            .ok_or_else(|| format!("\"{}\" is not a table", parts[..i].join(".")))?
            .entry(*p)
            .or_insert_with(|| Value::Table(toml::map::Map::new()));
    }
    let table = cur
        .as_table_mut()
        .ok_or_else(|| format!("\"{}\" is not a table", parents.join(".")))?;
    let v = match table.get(*last) {
        Some(Value::Array(a)) if a.iter().all(|x| x.is_float() || x.is_integer()) => {
            return Err("is a list; sweep a scalar key".into())
        }
        Some(Value::Float(_)) | Some(Value::Integer(_)) | None => {
            // Integer keys stay integers when the value is whole (rope_count, modes, ...).
            if matches!(table.get(*last), Some(Value::Integer(_))) && value.fract() == 0.0 {
                Value::Integer(value as i64)
            } else if is_integer_key(key) {
                if value.fract() != 0.0 {
                    return Err(format!("{value}: must be a whole number"));
                }
                Value::Integer(value as i64)
            } else {
                Value::Float(value)
            }
        }
        Some(_) => return Err("is not a numeric key".into()),
    };
    table.insert((*last).into(), v);
    // `counterweight.balance` and `counterweight.mass` exclude each other: setting one replaces the other.
    if parents == ["counterweight"] {
        match *last {
            "balance" => table.remove("mass"),
            "mass" => table.remove("balance"),
            _ => None,
        };
    }
    Ok(())
}

/// Set a word or boolean key (`drive.groove`, `drive.hardened`, ...): the file's value there, if any,
/// must not be a number or a table.
fn set_choice(doc: &mut Value, key: &str, value: &SetValue) -> Result<(), String> {
    let parts: Vec<&str> = key.split('.').collect();
    if parts[0] == "rope" || parts[0] == "machine" && parts.get(1) == Some(&"ripple") {
        return Err(format!("\"{value}\": this key takes numbers"));
    }
    let (last, parents) = parts.split_last().expect("split always yields one part");
    let mut cur = doc;
    for (i, p) in parents.iter().enumerate() {
        cur = cur
            .as_table_mut()
            .ok_or_else(|| format!("\"{}\" is not a table", parts[..i].join(".")))?
            .entry(*p)
            .or_insert_with(|| Value::Table(toml::map::Map::new()));
    }
    let table = cur
        .as_table_mut()
        .ok_or_else(|| format!("\"{}\" is not a table", parents.join(".")))?;
    match table.get(*last) {
        Some(Value::Float(_)) | Some(Value::Integer(_)) if key != "limits.safety_factor" => {
            return Err(format!("\"{value}\": this key takes numbers"))
        }
        Some(Value::Table(_)) | Some(Value::Array(_)) => {
            return Err("is a table or list; sweep a scalar key".into())
        }
        _ => {}
    }
    let v = match value {
        SetValue::Text(s) => Value::String(s.clone()),
        SetValue::Bool(b) => Value::Boolean(*b),
        SetValue::Number(x) => Value::Float(*x),
    };
    table.insert((*last).into(), v);
    Ok(())
}

/// Keys whose values are counts.
fn is_integer_key(key: &str) -> bool {
    matches!(
        key,
        "baseline.rope_count"
            | "drive.simple_bends"
            | "drive.reverse_bends"
            | "model.modes"
            | "solver.seed"
            | "solver.grid_points"
    )
}

/// Build the problem with `assignments` applied to the document `text`, validated. `load_fraction` is
/// the load fraction at which `per_rope_mass` is meant.
pub fn apply(
    text: &str,
    assignments: &[(String, f64)],
    load_fraction: f64,
) -> Result<Problem, SweepError> {
    apply_with_text(text, assignments, load_fraction).map(|(p, _)| p)
}

/// [`apply`], also returning the problem document with the assignments written in (TOML), so that
/// further assignments can start from it.
pub fn apply_with_text(
    text: &str,
    assignments: &[(String, f64)],
    load_fraction: f64,
) -> Result<(Problem, String), SweepError> {
    let a: Vec<(String, SetValue)> = assignments
        .iter()
        .map(|(k, v)| (k.clone(), SetValue::Number(*v)))
        .collect();
    apply_values(text, &a, load_fraction)
}

/// [`apply_with_text`] with numbers, words or booleans.
pub fn apply_values(
    text: &str,
    assignments: &[(String, SetValue)],
    load_fraction: f64,
) -> Result<(Problem, String), SweepError> {
    let mut doc: Value = toml::from_str(text).map_err(|e| SweepError::Syntax(e.to_string()))?;
    let mut per_rope = None;
    for (key, value) in assignments {
        if key == PER_ROPE_MASS {
            match value {
                SetValue::Number(x) => per_rope = Some(*x),
                other => return Err(unknown(key, format!("\"{other}\": must be a number [kg]"))),
            }
            continue;
        }
        set_key(&mut doc, key, value).map_err(|m| unknown(key, m))?;
    }
    let text2 = toml::to_string(&doc).map_err(|e| SweepError::Syntax(e.to_string()))?;
    let problem = Problem::from_toml_str(&text2).map_err(|e| invalid(assignments, e))?;
    let Some(m) = per_rope else {
        return Ok((problem, text2));
    };
    let b = problem.baseline.as_ref().ok_or_else(|| {
        unknown(
            PER_ROPE_MASS,
            "needs a [baseline] (rope count) to turn into a frame mass".into(),
        )
    })?;
    let frame = problem.frame_mass_for_per_rope_mass(m, b.rope_count, load_fraction);
    set_key(&mut doc, "baseline.frame_mass", &SetValue::Number(frame))
        .map_err(|msg| unknown(PER_ROPE_MASS, msg))?;
    let text3 = toml::to_string(&doc).map_err(|e| SweepError::Syntax(e.to_string()))?;
    let problem = Problem::from_toml_str(&text3)
        .map_err(|e| invalid(&[(PER_ROPE_MASS.to_string(), SetValue::Number(m))], e))?;
    Ok((problem, text3))
}

/// The validation errors of a swept problem; when none of them names a swept key, the assignments
/// are named first so the user sees which value caused them.
fn invalid(assignments: &[(String, SetValue)], e: ProblemError) -> SweepError {
    let errs = e.field_errors();
    let list = errs
        .iter()
        .map(FieldError::to_string)
        .collect::<Vec<_>>()
        .join("; ");
    let named = errs
        .iter()
        .any(|fe| assignments.iter().any(|(k, _)| fe.key == *k));
    let message = if named {
        list
    } else {
        let set: Vec<String> = assignments
            .iter()
            .map(|(k, v)| format!("{k} = {v}"))
            .collect();
        format!("{}: {list}", set.join(", "))
    };
    SweepError::Invalid {
        message,
        errors: errs,
    }
}

fn unknown(key: &str, message: String) -> SweepError {
    SweepError::UnknownKey {
        key: key.into(),
        message,
    }
}

/// Check that a key names a word or true/false value of this problem file (or one of
/// [`OPTIONAL_CHOICE`]), before running a choice axis.
pub fn check_choice_key(text: &str, key: &str) -> Result<(), SweepError> {
    let doc: Value = toml::from_str(text).map_err(|e| SweepError::Syntax(e.to_string()))?;
    let mut cur = &doc;
    for p in key.split('.') {
        match cur.get(p) {
            Some(v) => cur = v,
            None if OPTIONAL_CHOICE.contains(&key) => return Ok(()),
            None => {
                return Err(unknown(
                    key,
                    format!(
                        "not a word or true/false key of this problem file (such as {})",
                        OPTIONAL_CHOICE.join(", ")
                    ),
                ))
            }
        }
    }
    match cur {
        Value::String(_) | Value::Boolean(_) => Ok(()),
        _ if key == "limits.safety_factor" => Ok(()),
        _ => Err(unknown(key, "takes numbers, not words".into())),
    }
}

/// Check that a key names a numeric value of this problem file (or a derived key), before running.
pub fn check_key(text: &str, key: &str) -> Result<(), SweepError> {
    if key == PER_ROPE_MASS {
        return Ok(());
    }
    let doc: Value = toml::from_str(text).map_err(|e| SweepError::Syntax(e.to_string()))?;
    let parts: Vec<&str> = key.split('.').collect();
    if parts[0] == "rope" || is_uncertain_key(key) {
        let mut d = doc.clone();
        return set_key(&mut d, key, &SetValue::Number(1.0)).map_err(|m| unknown(key, m));
    }
    // The key must exist in the file or be a documented optional numeric key.
    let mut cur = &doc;
    for p in &parts {
        match cur.get(p) {
            Some(v) => cur = v,
            None if crate::problem::tables::is_optional_numeric(key) => return Ok(()),
            None => {
                return Err(unknown(
                    key,
                    "not a key of this problem file (use a numeric key path such as baseline.frame_mass, drive.speed, rope.<id>.linear_density, or per_rope_mass)".into(),
                ))
            }
        }
    }
    match cur {
        Value::Float(_) | Value::Integer(_) => Ok(()),
        _ => Err(unknown(key, "is not a numeric key".into())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SEED: &str = include_str!("../problems/seed-108m.toml");

    #[test]
    fn per_rope_mass_sets_the_frame_mass() {
        // 6 ropes at 390 kg per rope with 800 kg cabin and 1000 kg load: frame = 6*390 - 800 - 1000 = 540 kg.
        let p = apply(SEED, &[(PER_ROPE_MASS.into(), 320.0)], 1.0).unwrap();
        let b = p.baseline.clone().unwrap();
        assert!((b.frame_mass - (6.0 * 320.0 - 1800.0)).abs() < 1e-9);
        assert!((p.per_rope_mass(b.frame_mass, b.rope_count, 1.0) - 320.0).abs() < 1e-9);
    }

    #[test]
    fn rope_field_of_a_file_rope_and_of_a_builtin_rope() {
        let p = apply(SEED, &[("rope.seed-13.linear_density".into(), 0.75)], 1.0).unwrap();
        assert_eq!(p.rope("seed-13").unwrap().linear_density, 0.75);
        let p = apply(
            SEED,
            &[("rope.8x19S-FC-13.axial_stiffness".into(), 7.0e6)],
            1.0,
        )
        .unwrap();
        assert_eq!(p.rope("8x19S-FC-13").unwrap().axial_stiffness, 7.0e6);
    }

    #[test]
    fn invalid_value_gets_the_problem_file_error() {
        let e = apply(SEED, &[("drive.speed".into(), -1.0)], 1.0).unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains("drive.speed = -1 m/s: must be positive"),
            "{msg}"
        );
    }

    #[test]
    fn shards_deal_the_grid_round_robin_and_cover_it_once() {
        // 10 points over 4 shards: shard 1 gets 0, 4, 8; every point belongs to exactly one shard.
        let shards: Vec<Shard> = (1..=4)
            .map(|i| parse_shard(&format!("{i}/4")).unwrap())
            .collect();
        let first: Vec<usize> = (0..10).filter(|&k| shards[0].contains(k)).collect();
        assert_eq!(first, vec![0, 4, 8]);
        for k in 0..10 {
            assert_eq!(shards.iter().filter(|s| s.contains(k)).count(), 1);
        }
        for bad in ["0/4", "5/4", "1/0", "x/4", "3", "-1/4"] {
            assert!(parse_shard(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn bad_keys_and_values_are_refused() {
        assert!(matches!(
            check_key(SEED, "drive.sped"),
            Err(SweepError::UnknownKey { .. })
        ));
        assert!(matches!(
            check_key(SEED, "design.ropes"),
            Err(SweepError::UnknownKey { .. })
        ));
        assert!(matches!(
            check_key(SEED, "rope.nope.diameter"),
            Err(SweepError::UnknownKey { .. })
        ));
        assert!(check_key(SEED, "damping.car").is_ok());
        assert!(matches!(
            parse_axis("drive.speed=1,x"),
            Err(SweepError::Syntax(_))
        ));
        assert_eq!(
            parse_axis("drive.speed=1,2.5").unwrap().values,
            vec![1.0, 2.5]
        );
    }

    #[test]
    fn an_uncertain_list_is_set_to_the_swept_value() {
        // The seed file has no [uncertainty]: the point's value becomes the one-value list.
        let p = apply(SEED, &[("uncertainty.rope_loss_time".into(), 0.001)], 1.0).unwrap();
        let u = p.uncertainty.as_ref().unwrap();
        assert_eq!(u.values("uncertainty.rope_loss_time"), Some(&[0.001][..]));
        assert_eq!(p.scenarios().len(), 1);
        assert_eq!(p.scenario_installations()[0].rope_loss_time, 0.001);
        // And it is validated like the file's list.
        assert!(apply(
            SEED,
            &[("uncertainty.axial_stiffness_factor".into(), 0.0)],
            1.0
        )
        .is_err());
    }

    #[test]
    fn counterweight_balance_replaces_a_fixed_mass() {
        // balance and mass exclude each other; setting one drops the other, so the sweep stays valid.
        let mut doc: Value = toml::from_str(SEED).unwrap();
        let cw: Value = toml::from_str("mass = 2300.0\ntop_span = 4.0").unwrap();
        doc.as_table_mut()
            .unwrap()
            .insert("counterweight".into(), cw);
        let text = toml::to_string(&doc).unwrap();
        assert!(check_key(&text, "counterweight.balance").is_ok());
        let p = apply(&text, &[("counterweight.balance".into(), 0.4)], 1.0).unwrap();
        assert_eq!(p.counterweight.unwrap().balance(), Some(0.4));
        let p = apply(&text, &[("counterweight.mass".into(), 2100.0)], 1.0).unwrap();
        assert_eq!(p.counterweight.unwrap().mass_kg(&p.car, 0.0), 2100.0);
    }
}
