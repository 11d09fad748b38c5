//! The problem file: a serde mirror of the TOML ([`raw`]) and its validated form ([`Problem`]). Each
//! table of the file has one module in [`tables`] (mirror, validated form, rules, plausibility
//! ranges); its types are re-exported here and in [`raw`].
//!
//! Everything inside [`Problem`] is in SI units (m, kg, s, N, rad only where stated). Units change only
//! here, at the edge: the TOML file is already SI except `drive.groove_angle`, which is in degrees and is
//! kept in degrees because the EN 81-50 tables are tabulated in degrees.
//!
//! [`Problem::from_toml_str`] parses and validates in one go and returns every problem found in the file
//! at once ([`ProblemError::Invalid`]), each naming its TOML key path, the offending value with its unit
//! and the rule it breaks.

mod defaults;
mod errors;
pub mod plausible;
pub mod raw;
pub mod schema;
pub mod tables;
mod validate;

pub use tables::uncertainty::{
    uncertain_input, Scenario, UncertainInput, UncertainList, Uncertainty,
    MAX_AXIAL_STIFFNESS_FACTOR, MAX_SCENARIOS, MAX_UNCERTAIN_VALUES, UNCERTAIN_INPUTS,
};

use crate::installation::{CounterweightRule, CounterweightSide, Installation};
use crate::rope::standards::RopeSafety;
use crate::rope::{Catalogue, Rope};
pub use crate::traction::StallProtection;
use serde::Serialize;
use std::fmt;

pub(crate) use tables::design::validate_jerks;
pub use tables::design::{
    Design, DesignField, DesignForm, DesignSpace, DesignValue, JerkMode, DESIGN_FIELDS,
};
pub use tables::{
    Car, Case, Compensation, Counterweight, CounterweightMass, Damping, Drive, EmergencyStop,
    Hoistway, Limits, Machine, Objective, ParetoAgainst, Ripple, SolverMethod, SolverSettings,
    DEFAULT_SPEED_LOOP_DAMPING,
};
pub use validate::{validate, MAX_LOAD_FRACTION, MAX_MODES, MAX_TIME_STEP_S};

pub use crate::consts::G;
pub use crate::rope::standards::{Groove, SafetyRule};
pub use crate::sim::{ModelSettings, TravelDirection};

/// One validation failure: the TOML key path, a message stating value, unit and rule, and the same
/// three parts as fields of their own (for callers that show or test them separately: the Python
/// package's exception attributes).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FieldError {
    /// TOML key path, e.g. `design.jerk`.
    pub key: String,
    /// What is wrong, e.g. `[1.5, 0.3] m/s^3: lower bound above upper bound`.
    pub message: String,
    /// The offending value (`None` for a missing key or a whole-file message).
    #[serde(skip)]
    pub value: Option<FieldValue>,
    /// The value's unit (`m/s^3`; `None` for a dimensionless value, a word or a flag).
    #[serde(skip)]
    pub unit: Option<String>,
    /// The rule the value breaks, e.g. `lower bound above upper bound`.
    #[serde(skip)]
    pub rule: String,
}

/// The value a [`FieldError`] names.
#[derive(Debug, Clone, PartialEq)]
pub enum FieldValue {
    /// A number, in the unit of [`FieldError::unit`].
    Number(f64),
    /// Anything else as the file gives it: a list (`[1.5, 0.3]`), a word without its quotes, `true`.
    Text(String),
}

impl fmt::Display for FieldValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FieldValue::Number(x) => write!(f, "{}", errors::fmt_num(*x)),
            FieldValue::Text(t) => write!(f, "{t}"),
        }
    }
}

impl FieldError {
    /// An error from its parts: the message is `<value> <unit>: <rule>` (`<value>: <rule>` without a
    /// unit, `missing [<unit>]: <rule>` without a value).
    pub fn new(
        key: impl Into<String>,
        value: Option<FieldValue>,
        unit: &str,
        rule: impl Into<String>,
    ) -> Self {
        let rule = rule.into();
        let message = match (&value, unit.is_empty()) {
            (Some(v), true) => format!("{v}: {rule}"),
            (Some(v), false) => format!("{v} {unit}: {rule}"),
            (None, true) => format!("missing: {rule}"),
            (None, false) => format!("missing [{unit}]: {rule}"),
        };
        FieldError {
            key: key.into(),
            message,
            value,
            unit: (!unit.is_empty()).then(|| unit.to_string()),
            rule,
        }
    }

    /// An error whose message was written as one sentence (`"<value> <unit>: <rule>"`,
    /// `"missing [<unit>]: <rule>"`, `"<word>: <rule>"`); its parts are read from the message's
    /// head, the text before the first `": "`.
    pub fn from_message(key: impl Into<String>, message: impl Into<String>) -> Self {
        let message = message.into();
        let (value, unit, rule) = split_message(&message);
        FieldError {
            key: key.into(),
            value,
            unit,
            rule,
            message,
        }
    }
}

/// The value, unit and rule of a message `"<value> <unit>: <rule>"`.
fn split_message(message: &str) -> (Option<FieldValue>, Option<String>, String) {
    let Some((head, rule)) = message.split_once(": ") else {
        return (None, None, message.trim().to_string());
    };
    let head = head.trim();
    if let Some(rest) = head.strip_prefix("missing") {
        let unit = rest.trim().trim_start_matches('[').trim_end_matches(']');
        let unit = (!unit.is_empty()).then(|| unit.to_string());
        return (None, unit, rule.trim().to_string());
    }
    let end = match head.chars().next() {
        Some('[') => head.find(']').map(|i| i + 1),
        Some('"') => head[1..].find('"').map(|i| i + 2),
        _ => head.find(' '),
    }
    .unwrap_or(head.len());
    let (v, u) = (head[..end].trim(), head[end..].trim());
    let value = match v.parse::<f64>() {
        _ if v.is_empty() => None,
        Ok(x) => Some(FieldValue::Number(x)),
        Err(_) => Some(FieldValue::Text(v.trim_matches('"').to_string())),
    };
    let unit = (!u.is_empty()).then(|| u.to_string());
    (value, unit, rule.trim().to_string())
}

impl fmt::Display for FieldError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} = {}", self.key, self.message)
    }
}

/// Why a problem file could not be turned into a [`Problem`].
#[derive(Debug, thiserror::Error)]
pub enum ProblemError {
    /// The file is not valid TOML or does not match the schema (unknown key, wrong type).
    #[error("{0}")]
    Syntax(String),
    /// The file parsed but some values are impossible; all of them are listed.
    #[error("{}", .0.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("\n"))]
    Invalid(Vec<FieldError>),
}

impl ProblemError {
    /// The list of field errors (a syntax error becomes one entry with key `toml`).
    pub fn field_errors(&self) -> Vec<FieldError> {
        match self {
            ProblemError::Syntax(msg) => vec![FieldError {
                key: "toml".into(),
                message: msg.clone(),
                value: None,
                unit: None,
                rule: msg.clone(),
            }],
            ProblemError::Invalid(v) => v.clone(),
        }
    }
}

/// A validated problem, SI units throughout.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Problem {
    /// Optional title.
    pub title: Option<String>,
    /// Project name or number of the title block (optional).
    pub project: Option<String>,
    /// Revision of the calculation, for the title block (optional).
    pub revision: Option<String>,
    /// Engineer responsible, for the title block (optional).
    pub engineer: Option<String>,
    /// Hoistway geometry.
    pub hoistway: Hoistway,
    /// Car.
    pub car: Car,
    /// Drive and sheave.
    pub drive: Drive,
    /// Compensation rope and tension device.
    pub compensation: Compensation,
    /// Counterweight, when the file has a `[counterweight]` table.
    pub counterweight: Option<Counterweight>,
    /// Damping.
    pub damping: Damping,
    /// Rope catalogue: built-ins plus the file's `[\[rope\]]` entries.
    #[serde(skip)]
    pub catalogue: Catalogue,
    /// Design space for `solve`.
    pub design: DesignSpace,
    /// Optional reference design.
    pub baseline: Option<Design>,
    /// Load cases: every direction × every load fraction, directions first.
    pub cases: Vec<Case>,
    /// Limits.
    pub limits: Limits,
    /// Objective.
    pub objective: Objective,
    /// The Pareto front's second axis (used with [`Objective::Pareto`] only).
    pub pareto_against: ParetoAgainst,
    /// Simulator settings.
    pub model: ModelSettings,
    /// Ride-quality analysis settings (`[comfort]`; the defaults without it). The report echoes
    /// them as `comfort_settings`.
    #[serde(skip)]
    pub comfort: crate::comfort::ComfortSettings,
    /// Optimiser settings.
    pub solver: SolverSettings,
    /// Valid but unusual values ([`plausible`]): key and a message naming the value, its unit, the
    /// usual range and the likely unit slip. `check`, `simulate` and `solve` print them.
    #[serde(skip)]
    pub warnings: Vec<FieldError>,
    /// The traction machine of the coupled drive, when the file has a `[machine]` table (model.md
    /// section 8; absent: rigid sheave).
    pub machine: Option<Machine>,
    /// The emergency stop, when the file has an `\[emergency_stop\]` table (docs/model.md §11).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub emergency_stop: Option<EmergencyStop>,
    /// Uncertain inputs, when the file has an `[uncertainty]` table (absent: one nominal scenario).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub uncertainty: Option<Uncertainty>,
}

impl Problem {
    /// The scenarios: every combination of the `[uncertainty]` lists (in the order of
    /// [`UNCERTAIN_INPUTS`]: stiffness factor outermost, then loss time, then eccentricity phase),
    /// or the one nominal scenario without `[uncertainty]`. Each perturbs the installation
    /// ([`Scenario::installation`]).
    pub fn scenarios(&self) -> Vec<Scenario> {
        match &self.uncertainty {
            Some(u) => u.scenarios(),
            None => vec![Scenario::nominal()],
        }
    }

    /// The installation of every scenario ([`Problem::scenarios`] applied to
    /// [`Problem::installation`]), in the same order.
    pub fn scenario_installations(&self) -> Vec<Installation> {
        self.scenario_installations_of(&self.installation())
    }

    /// The installation of every scenario ([`Problem::scenarios`]) applied to `base` (this
    /// problem's installation, perhaps perturbed by a design: [`Problem::design_installation`]),
    /// in the same order.
    pub fn scenario_installations_of(&self, base: &Installation) -> Vec<Installation> {
        self.scenarios()
            .iter()
            .map(|s| s.installation(base))
            .collect()
    }

    /// The installation a design sees: [`Problem::installation`] with the design's balance ratio,
    /// when it chooses one, setting the counterweight ([`Installation::with_balance`]).
    pub fn design_installation(&self, design: &Design) -> Installation {
        let inst = self.installation();
        match design.balance {
            Some(q) => inst.with_balance(q),
            None => inst,
        }
    }

    /// Parse and validate a problem file's text.
    pub fn from_toml_str(text: &str) -> Result<Problem, ProblemError> {
        if let Some(m) = stray_control(text) {
            return Err(ProblemError::Syntax(m));
        }
        let raw: raw::RawProblem =
            toml::from_str(text).map_err(|e| ProblemError::Syntax(format_toml_error(text, &e)))?;
        validate(raw)
    }

    /// Look up a rope by id in this problem's catalogue.
    pub fn rope(&self, id: &str) -> Option<&Rope> {
        self.catalogue.get(id)
    }

    /// Suspended car mass (cabin + frame + load) per rope \[kg\], `m` of docs/model.md §1
    /// ([`Installation::mass_per_fall`]).
    pub fn per_rope_mass(&self, frame_mass: f64, rope_count: u32, load_fraction: f64) -> f64 {
        self.installation()
            .mass_per_fall(frame_mass, rope_count, load_fraction)
    }

    /// The installation of this problem (1:1 roping): car side, counterweight side,
    /// compensation, travelling cable, sheave and pulleys, machine and damping
    /// ([`crate::installation`]), unperturbed (axial stiffness factor 1).
    pub fn installation(&self) -> Installation {
        Installation {
            roping: self.drive.roping(),
            cabin_mass: self.car.cabin_mass,
            rated_load: self.car.rated_load,
            travelling_cable: self.car.travelling_cable,
            travel: self.hoistway.travel,
            top_span: self.hoistway.top_span,
            pit_loop: self.hoistway.pit_loop,
            compensation_mass_ratio: self.compensation.mass_ratio,
            compensation_tension: self.compensation.tension,
            counterweight: self.counterweight.as_ref().map(|c| CounterweightSide {
                mass: match c.mass {
                    CounterweightMass::Balance { q } => CounterweightRule::Balance { q },
                    CounterweightMass::Fixed { mass_kg } => CounterweightRule::Fixed { mass_kg },
                },
                top_span: c.top_span,
            }),
            sheave: self.drive.sheave(),
            rope_loss_time: self.damping.rope_loss_time,
            car_damper: self.damping.car,
            axial_stiffness_factor: 1.0,
            machine: self.machine.clone(),
        }
    }

    /// The rope-safety parameters of this problem ([`crate::rope::standards`]): the installation
    /// and the required-factor rule.
    pub fn rope_safety(&self) -> RopeSafety {
        self.rope_safety_in(self.installation())
    }

    /// The rope-safety parameters of `installation` (this problem's, perhaps perturbed) with this
    /// problem's required-factor rule.
    pub fn rope_safety_in(&self, installation: Installation) -> RopeSafety {
        RopeSafety {
            installation,
            rule: self.limits.safety_factor,
        }
    }

    /// The frame mass that makes the suspended mass per rope equal `m` \[kg\] (inverse of
    /// [`Problem::per_rope_mass`]).
    pub fn frame_mass_for_per_rope_mass(&self, m: f64, rope_count: u32, load_fraction: f64) -> f64 {
        self.installation()
            .frame_mass_for_mass_per_fall(m, rope_count, load_fraction)
    }
}

/// The first byte no problem file can hold, as a syntax error naming its line and column: a NUL
/// (a binary or UTF-16 file) or a carriage return without a line feed (old Mac line ends). TOML
/// refuses both, and the parser's own message for them does not say what the character is.
fn stray_control(text: &str) -> Option<String> {
    let bytes = text.as_bytes();
    let at = bytes
        .iter()
        .enumerate()
        .position(|(i, &b)| b == 0 || (b == b'\r' && bytes.get(i + 1) != Some(&b'\n')))?;
    let (line, col) = line_col(text, at);
    Some(if bytes[at] == 0 {
        format!(
            "line {line}, column {col}: a NUL byte (0x00): a problem file is UTF-8 text; this one is binary or UTF-16"
        )
    } else {
        format!(
            "line {line}, column {col}: a carriage return (CR) without a line feed: save the file with LF or CRLF line ends"
        )
    })
}

/// Render a toml parse error with line and column (1-based), the key path it is at, and for a type
/// error what the key holds and in which unit (from the problem file's schema).
fn format_toml_error(text: &str, e: &toml::de::Error) -> String {
    let msg = plain_message(e.message().trim());
    let Some(span) = e.span() else {
        return msg;
    };
    let (line, col) = line_col(text, span.start);
    let unknown = msg
        .strip_prefix("unknown field `")
        .and_then(|r| r.split('`').next())
        .map(str::to_string);
    let tree = toml::from_str::<spans::Node>(text).ok();
    let path = tree.as_ref().and_then(|t| match &unknown {
        Some(name) => spans::key_after(t, span.start, name),
        None => spans::key_at(t, span.start),
    });
    let schema = schema::json_schema();
    let detail = match (&unknown, &path) {
        (Some(name), Some(p)) => home_of(&schema, &p[..p.len().saturating_sub(1)], name),
        (None, Some(p)) => spans::schema_at(&schema, p)
            .map(|s| {
                let (noun, numeric) = what(s);
                let unit = spans::unit_at(&schema, p);
                let unit = if numeric && unit != "-" {
                    format!(" in {unit}, without the unit")
                } else {
                    String::new()
                };
                format!(" ({} is {noun}{unit})", spans::show(p))
            })
            .unwrap_or_default(),
        _ => String::new(),
    };
    let at = match (&unknown, &path) {
        (None, Some(p)) => format!("{}: ", spans::show(p)),
        _ => String::new(),
    };
    format!("line {line}, column {col}: {at}{msg}{detail}")
}

/// The parser's message without Rust type names (`f64`, `i64`, `a sequence`, `untagged enum`).
fn plain_message(m: &str) -> String {
    let mut m = m
        .replace("expected f64", "expected a number")
        .replace("expected i64", "expected a whole number")
        .replace("expected u64", "expected a whole number")
        .replace("expected u32", "expected a whole number")
        .replace("expected usize", "expected a whole number")
        .replace("expected a sequence", "expected a list [...]")
        .replace("expected a map", "expected a table")
        .replace("expected a boolean", "expected true or false")
        .replace("floating point `", "number `");
    if let Some(i) = m.find("data did not match any variant of untagged enum") {
        m.replace_range(i.., "a value of the wrong kind");
    }
    m
}

/// What a key of the schema holds, in words (`a number`, `a pair [lower, upper]`, `one of "u",
/// "v"`), and whether it is numeric (then its unit follows).
fn what(s: &serde_json::Value) -> (String, bool) {
    if let Some(alts) = s.get("anyOf").and_then(|a| a.as_array()) {
        let ws: Vec<(String, bool)> = alts.iter().map(what).collect();
        let numeric = ws.iter().any(|w| w.1);
        let nouns: Vec<String> = ws.into_iter().map(|w| w.0).collect();
        return (nouns.join(", or "), numeric);
    }
    let noun = |w: &str| (w.to_string(), true);
    match s.get("type").and_then(|t| t.as_str()) {
        Some("number") => noun("a number"),
        Some("integer") => noun("a whole number"),
        Some("boolean") => ("true or false".into(), false),
        Some("string") => {
            let w = match s.get("enum").and_then(|e| e.as_array()) {
                Some(v) if v.len() > 1 => format!(
                    "one of {}",
                    v.iter()
                        .map(|x| x.to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
                Some(v) if v.len() == 1 => format!("the text {}", v[0]),
                _ => "a quoted text".into(),
            };
            (w, false)
        }
        Some("array") => {
            let n = |k: &str| s.get(k).and_then(|x| x.as_u64());
            let items = s.get("items");
            let item_type = items.and_then(|i| i.get("type")).and_then(|t| t.as_str());
            match (n("minItems"), n("maxItems"), item_type) {
                (Some(2), Some(2), _) => noun("a pair [lower, upper]"),
                (Some(k), Some(m), Some("number")) if k == m => {
                    noun(&format!("a list of {k} numbers"))
                }
                (_, _, Some("number")) => noun("a list of numbers [x1, x2, ...]"),
                (_, _, Some("string")) => {
                    ("a list of quoted texts [\"a\", \"b\", ...]".into(), false)
                }
                (_, _, Some("object")) => ("a list of tables ([[...]] entries)".into(), false),
                _ => ("a list [...]".into(), false),
            }
        }
        Some("object") => ("a table".into(), false),
        _ => noun("a value"),
    }
}

/// "; <name> is a key of [design] and [baseline]" for a key given in a table that does not have
/// it; a key of a layout that is not modelled (`tables::drive::UNMODELLED_KEYS`) says so.
fn home_of(schema: &serde_json::Value, table: &[spans::Seg], name: &str) -> String {
    if let Some((_, why)) = tables::drive::UNMODELLED_KEYS
        .iter()
        .find(|(k, _)| *k == name)
    {
        return format!("; {why}");
    }
    let mut homes = Vec::new();
    spans::tables_with(schema, name, &mut Vec::new(), &mut homes);
    let here = spans::show(table);
    homes.retain(|h| *h != here);
    if homes.is_empty() {
        return String::new();
    }
    let shown: Vec<String> = homes
        .iter()
        .map(|h| {
            if h.is_empty() {
                "the top level".to_string()
            } else {
                format!("[{h}]")
            }
        })
        .collect();
    let where_ = if here.is_empty() {
        "the top level".to_string()
    } else {
        format!("[{here}]")
    };
    format!(
        "; {name} is a key of {}, not of {where_}",
        shown.join(" and ")
    )
}

/// Key paths of a TOML text by byte span, to name the key a parser error points at.
mod spans {
    use serde::de::{Deserialize, Deserializer, MapAccess, SeqAccess, Visitor};
    use serde_json::Value;
    use std::fmt;
    use toml::Spanned;

    /// One step of a key path: a key or a list index.
    #[derive(Debug, Clone, PartialEq)]
    pub enum Seg {
        Key(String),
        Index(usize),
    }

    /// A TOML value with the byte spans of everything inside it.
    pub enum Node {
        Table(Vec<(String, Spanned<Node>)>),
        Array(Vec<Spanned<Node>>),
        Leaf,
    }

    impl<'de> Deserialize<'de> for Node {
        fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Node, D::Error> {
            d.deserialize_any(NodeVisitor)
        }
    }

    struct NodeVisitor;

    macro_rules! leaf {
        ($($f:ident: $t:ty),*) => {
            $(fn $f<E>(self, _: $t) -> Result<Node, E> { Ok(Node::Leaf) })*
        };
    }

    impl<'de> Visitor<'de> for NodeVisitor {
        type Value = Node;
        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            f.write_str("a TOML value")
        }
        leaf!(visit_bool: bool, visit_i64: i64, visit_u64: u64, visit_f64: f64, visit_str: &str);
        fn visit_map<A: MapAccess<'de>>(self, mut m: A) -> Result<Node, A::Error> {
            let mut v = Vec::new();
            while let Some((k, x)) = m.next_entry::<String, Spanned<Node>>()? {
                v.push((k, x));
            }
            Ok(Node::Table(v))
        }
        fn visit_seq<A: SeqAccess<'de>>(self, mut s: A) -> Result<Node, A::Error> {
            let mut v = Vec::new();
            while let Some(x) = s.next_element::<Spanned<Node>>()? {
                v.push(x);
            }
            Ok(Node::Array(v))
        }
    }

    /// Every value of the tree with its path and span, in file order.
    fn walk(n: &Node, path: &mut Vec<Seg>, out: &mut Vec<(Vec<Seg>, usize, usize)>) {
        let mut visit = |seg: Seg, x: &Spanned<Node>, out: &mut Vec<_>| {
            path.push(seg);
            out.push((path.clone(), x.span().start, x.span().end));
            walk(x.get_ref(), path, out);
            path.pop();
        };
        match n {
            Node::Table(v) => v
                .iter()
                .for_each(|(k, x)| visit(Seg::Key(k.clone()), x, out)),
            Node::Array(v) => v
                .iter()
                .enumerate()
                .for_each(|(i, x)| visit(Seg::Index(i), x, out)),
            Node::Leaf => {}
        }
    }

    /// The deepest key whose value spans byte `at`.
    pub fn key_at(tree: &Node, at: usize) -> Option<Vec<Seg>> {
        let mut all = Vec::new();
        walk(tree, &mut Vec::new(), &mut all);
        all.into_iter()
            .filter(|(_, s, e)| *s <= at && at < (*e).max(*s + 1))
            .max_by_key(|(p, _, _)| p.len())
            .map(|(p, _, _)| p)
    }

    /// The key `name` whose value comes first after byte `at` (a parser points an unknown key's
    /// error at the key, before its value).
    pub fn key_after(tree: &Node, at: usize, name: &str) -> Option<Vec<Seg>> {
        let mut all = Vec::new();
        walk(tree, &mut Vec::new(), &mut all);
        all.into_iter()
            .filter(|(p, s, _)| *s >= at && p.last() == Some(&Seg::Key(name.to_string())))
            .min_by_key(|(_, s, _)| *s)
            .map(|(p, _, _)| p)
    }

    /// `design.jerk`, `machine.ripple[0].order`.
    pub fn show(path: &[Seg]) -> String {
        let mut s = String::new();
        for seg in path {
            match seg {
                Seg::Key(k) => {
                    if !s.is_empty() {
                        s.push('.');
                    }
                    s.push_str(k);
                }
                Seg::Index(i) => s.push_str(&format!("[{i}]")),
            }
        }
        s
    }

    /// The schema entry of a key path (`properties` for keys, `items` for indices).
    pub fn schema_at<'a>(schema: &'a Value, path: &[Seg]) -> Option<&'a Value> {
        path.iter().try_fold(schema, |s, seg| match seg {
            Seg::Key(k) => s.get("properties")?.get(k),
            Seg::Index(_) => s.get("items"),
        })
    }

    /// The unit of a key path: the `x-unit` of the deepest entry along it that states one (a list's
    /// items take the list's unit), `-` when none does.
    pub fn unit_at<'a>(schema: &'a Value, path: &[Seg]) -> &'a str {
        (0..=path.len())
            .rev()
            .filter_map(|n| schema_at(schema, &path[..n]))
            .find_map(|s| s.get("x-unit").and_then(|u| u.as_str()))
            .unwrap_or("-")
    }

    /// The tables (as `a.b`, the root as "") whose keys include `name`.
    pub fn tables_with(schema: &Value, name: &str, path: &mut Vec<String>, out: &mut Vec<String>) {
        let Some(props) = schema.get("properties").and_then(|p| p.as_object()) else {
            if let Some(items) = schema.get("items") {
                tables_with(items, name, path, out);
            }
            return;
        };
        if props.contains_key(name) {
            out.push(path.join("."));
        }
        for (k, v) in props {
            path.push(k.clone());
            tables_with(v, name, path, out);
            path.pop();
        }
    }
}

/// 1-based line and column of a byte offset.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |s| s.chars().count()) + 1;
    (line, col)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_col_is_one_based() {
        // "ab\ncd": offset 4 is 'd', on line 2 column 2.
        assert_eq!(line_col("ab\ncd", 4), (2, 2));
        assert_eq!(line_col("ab\ncd", 0), (1, 1));
    }
}
