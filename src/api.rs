//! The library's entry points: load a problem (from a path, a string or a [`ProblemBuilder`]), check
//! it, simulate a design, solve, sweep, and publish the files of a run as one output set. The command
//! line (the binary's `src/cli.rs`) and the Python package (`python/`) both call these, so a run gives the same
//! numbers and the same files whichever way it is started.
//!
//! Errors are [`ApiError`]: an invalid problem carries its [`FieldError`]s, each with `key`, `value`,
//! `unit` and `rule` as fields, beside the message the command line prints.

use crate::assess::{estimate_work, judge_run, judge_solve, Evaluation, WorkVerdict};
use crate::comfort::ComfortSettings;
use crate::motion::{Jerks, Profile};
use crate::optimize::solve::{Solution, SolveError, SolveStage};
use crate::problem::{
    Design, DesignField, DesignValue, FieldError, ModelSettings, Problem, ProblemError,
    DESIGN_FIELDS,
};
use crate::report::{CsvRate, ReportError};
use crate::sim::Response;
use std::fmt::Write as _;
use std::path::Path;
use std::sync::atomic::AtomicBool;

/// The commented problem-file template (`docs/template.toml`), which `hoistopt init` writes.
pub const TEMPLATE: &str = include_str!("../docs/template.toml");

/// A failure of a library call.
#[derive(Debug, thiserror::Error)]
pub enum ApiError {
    /// Invalid input other than the problem's keys (a flag, a design override, a missing file).
    #[error("{0}")]
    Input(String),
    /// The problem is invalid: `message` as the command line prints it, `errors` each with its key,
    /// value, unit and rule.
    #[error("{message}")]
    Invalid {
        /// Every error, in one text (the file's label first).
        message: String,
        /// The errors with their parts.
        errors: Vec<FieldError>,
    },
    /// A runtime failure (a simulation diverged, a file could not be written).
    #[error("{0}")]
    Runtime(String),
    /// A solve stopped by its cancel flag.
    #[error("solve cancelled")]
    Cancelled,
    /// A design override refused: which override, its value with unit, the rule. The message names
    /// the override as the command line's flag; [`OverrideError`] carries the parts for other callers.
    #[error("{0}")]
    Override(OverrideError),
}

/// A refused design override, in parts.
#[derive(Debug, Clone, PartialEq)]
pub struct OverrideError {
    /// Which field of the design ([`DESIGN_FIELDS`]): its `key`, its command line's name
    /// ([`DesignField::flag_name`]).
    pub what: &'static DesignField,
    /// The value given, without its unit (`None`: neither the override nor a `[baseline]` value).
    pub value: Option<String>,
    /// The value's unit (empty when it has none).
    pub unit: &'static str,
    /// The rule it breaks.
    pub rule: String,
}

impl OverrideError {
    /// The message naming the override by `name` (a flag, a dict key).
    pub fn message(&self, name: &str) -> String {
        match &self.value {
            None => format!(
                "no [baseline] in the problem file and no {name} given: {}",
                self.rule
            ),
            Some(v) if self.unit.is_empty() => format!("{name} {v}: {}", self.rule),
            Some(v) => format!("{name} {v} {}: {}", self.unit, self.rule),
        }
    }
}

impl std::fmt::Display for OverrideError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message(&self.what.flag_name()))
    }
}

impl ApiError {
    /// Whether the input is to blame (exit code 2 of the command line) rather than the run (3).
    pub fn is_input(&self) -> bool {
        matches!(
            self,
            ApiError::Input(_) | ApiError::Invalid { .. } | ApiError::Override(_)
        )
    }

    /// The field errors of an invalid problem (empty for the other kinds).
    pub fn field_errors(&self) -> &[FieldError] {
        match self {
            ApiError::Invalid { errors, .. } => errors,
            _ => &[],
        }
    }
}

impl From<ReportError> for ApiError {
    fn from(e: ReportError) -> Self {
        match e {
            ReportError::Input(m) => ApiError::Input(m),
            ReportError::Runtime(m) => ApiError::Runtime(m),
        }
    }
}

impl From<crate::sweep::SweepError> for ApiError {
    fn from(e: crate::sweep::SweepError) -> Self {
        use crate::sweep::SweepError as E;
        match e {
            E::Invalid { message, errors } => ApiError::Invalid { message, errors },
            E::UnknownKey {
                ref key,
                ref message,
            } => ApiError::Invalid {
                errors: vec![FieldError {
                    key: key.clone(),
                    message: message.clone(),
                    value: None,
                    unit: None,
                    rule: message.clone(),
                }],
                message: e.to_string(),
            },
            E::Syntax(_) => ApiError::Input(e.to_string()),
        }
    }
}

/// The text of an invalid problem: `<label>: <syntax error>`, or `<label> is invalid (N problems):`
/// and one line per error.
pub fn describe_problem_error(label: &str, e: &ProblemError) -> String {
    match e {
        ProblemError::Syntax(m) => format!("{label}: {m}"),
        ProblemError::Invalid(list) => {
            let mut s = format!(
                "{label} is invalid ({} problem{}):",
                list.len(),
                if list.len() == 1 { "" } else { "s" }
            );
            for fe in list {
                let _ = write!(s, "\n  {fe}");
            }
            s
        }
    }
}

fn invalid(label: &str, e: ProblemError) -> ApiError {
    ApiError::Invalid {
        message: describe_problem_error(label, &e),
        errors: e.field_errors(),
    }
}

/// Read a problem file's text.
pub fn read(path: &Path) -> Result<String, ApiError> {
    std::fs::read_to_string(path)
        .map_err(|e| ApiError::Input(format!("cannot read {}: {e}", path.display())))
}

/// Read and validate a problem file; every problem of the file is listed in the error.
pub fn load(path: &Path) -> Result<Problem, ApiError> {
    load_str(&read(path)?, &path.display().to_string())
}

/// Validate a problem given as TOML text; `label` names it in messages (a path, `<string>`).
pub fn load_str(text: &str, label: &str) -> Result<Problem, ApiError> {
    Problem::from_toml_str(text).map_err(|e| invalid(label, e))
}

/// A problem file built in code: start from a file's text, the template or nothing, set and remove
/// keys by their path (`drive.speed`, `design.rope_count`), then validate with [`Self::build`].
///
/// ```
/// use hoistopt::api::ProblemBuilder;
/// let p = ProblemBuilder::template()
///     .set("drive.speed", 3.0)
///     .set("cases.load_fractions", vec![1.0])
///     .build()
///     .unwrap();
/// assert_eq!(p.drive.speed, 3.0);
/// assert_eq!(p.cases.len(), 2); // up and down at full load
/// ```
#[derive(Debug, Clone, Default)]
pub struct ProblemBuilder {
    doc: toml::Table,
    error: Option<String>,
}

impl ProblemBuilder {
    /// An empty document (every required key still to set).
    pub fn new() -> Self {
        Self::default()
    }

    /// The document of a problem file's text (parsed, not yet validated).
    pub fn from_toml_str(text: &str) -> Self {
        match toml::from_str(text) {
            Ok(doc) => ProblemBuilder { doc, error: None },
            Err(e) => ProblemBuilder {
                doc: toml::Table::new(),
                error: Some(e.to_string()),
            },
        }
    }

    /// The commented template ([`TEMPLATE`]), a valid 60 m lift.
    pub fn template() -> Self {
        Self::from_toml_str(TEMPLATE)
    }

    /// Set `path` (dotted, tables created as needed) to `value`, e.g. `("limits.vibration_pp",
    /// 0.25)` [m/s²] or `("design.ropes", vec!["seed-13"])`.
    pub fn set(mut self, path: &str, value: impl Into<toml::Value>) -> Self {
        let mut parts: Vec<&str> = path.split('.').collect();
        let last = parts.pop().unwrap_or_default();
        let mut table = &mut self.doc;
        for p in parts {
            let entry = table
                .entry(p.to_string())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()));
            match entry {
                toml::Value::Table(t) => table = t,
                _ => {
                    self.error
                        .get_or_insert_with(|| format!("{path}: {p} is not a table"));
                    return self;
                }
            }
        }
        table.insert(last.to_string(), value.into());
        self
    }

    /// Remove a key or a whole table (`machine`, `drive.seat_angle`); nothing when it is absent.
    pub fn remove(mut self, path: &str) -> Self {
        let mut parts: Vec<&str> = path.split('.').collect();
        let last = parts.pop().unwrap_or_default();
        let mut table = &mut self.doc;
        for p in parts {
            match table.get_mut(p) {
                Some(toml::Value::Table(t)) => table = t,
                _ => return self,
            }
        }
        table.remove(last);
        self
    }

    /// The document as TOML text (what `hoistopt` would read from a file).
    pub fn to_toml_string(&self) -> String {
        toml::to_string(&self.doc).unwrap_or_default()
    }

    /// Validate the document into a [`Problem`], as a file with this text would be.
    pub fn build(&self) -> Result<Problem, ApiError> {
        if let Some(m) = &self.error {
            return Err(ApiError::Input(format!("<builder>: {m}")));
        }
        load_str(&self.to_toml_string(), "<builder>")
    }
}

/// The problem with numeric keys set exactly as `hoistopt sweep --set KEY=V` sets them (SI units;
/// `per_rope_mass` \[kg\] sets the frame mass), validated again; returns it and its new text.
pub fn with_values(
    problem: &Problem,
    text: &str,
    assignments: &[(String, f64)],
) -> Result<(Problem, String), ApiError> {
    for (k, _) in assignments {
        crate::sweep::check_key(text, k)?;
    }
    let load_fraction = problem
        .cases
        .iter()
        .map(|c| c.load_fraction)
        .fold(0.0, f64::max);
    Ok(crate::sweep::apply_with_text(
        text,
        assignments,
        load_fraction,
    )?)
}

/// What `check` finds in a valid problem beyond validation.
#[derive(Debug, Clone)]
pub struct Check {
    /// The summary `check` prints (its warnings include the work warnings).
    pub summary: crate::assess::check::CheckSummary,
    /// When the work of `solve` or of simulating the baseline is refused: the message.
    pub refused: Option<String>,
}

/// The summary of a valid problem and the verdict on the work `solve` and `simulate` would take.
pub fn check(problem: &Problem) -> Result<Check, ApiError> {
    let mut summary = crate::assess::check::summarize(problem)
        .map_err(|e| ApiError::Input(format!("motion profile: {e}")))?;
    let mut verdicts = vec![solve_work(problem)];
    if let Some(b) = &problem.baseline {
        if let Ok(w) = estimate_work(problem, b, &problem.model) {
            verdicts.push(judge_run("simulate", &w, 1, &problem.model));
        }
    }
    for v in verdicts {
        match v {
            WorkVerdict::Fine => {}
            WorkVerdict::Warn(m) => summary.warnings.push(m),
            WorkVerdict::Refuse(m) => {
                return Ok(Check {
                    summary,
                    refused: Some(m),
                })
            }
        }
    }
    Ok(Check {
        summary,
        refused: None,
    })
}

/// The verdict on the estimated work of `solve` on this problem.
pub fn solve_work(problem: &Problem) -> WorkVerdict {
    match crate::optimize::solve::costliest_design(problem, &problem.model) {
        Some((_, work)) => judge_solve(
            &work,
            crate::optimize::solve::estimated_evaluations(problem),
            &problem.model,
        ),
        None => WorkVerdict::Fine,
    }
}

/// The verdict on the estimated work of simulating `design` (a problem that cannot be estimated is an
/// input error naming `label`).
pub fn simulate_work(
    problem: &Problem,
    design: &Design,
    settings: &ModelSettings,
    label: &str,
) -> Result<WorkVerdict, ApiError> {
    let work = estimate_work(problem, design, settings)
        .map_err(|e| ApiError::Input(format!("{label}: {e}")))?;
    Ok(judge_run("simulate", &work, 1, settings))
}

/// Overrides of the `[baseline]` design: values of registered fields ([`DESIGN_FIELDS`]) by key;
/// a field not given keeps the file's value.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DesignOverrides {
    values: Vec<(&'static DesignField, DesignValue)>,
}

impl DesignOverrides {
    /// Override the field `key` with `value` (a later value of the same key replaces it). An unknown
    /// key is an [`ApiError::Input`] listing the registered ones; a value of another form (a word
    /// for a mass) an [`ApiError::Override`]; the field's rule is checked by [`design`].
    pub fn set(&mut self, key: &str, value: DesignValue) -> Result<&mut Self, ApiError> {
        let field = DesignField::of(key).ok_or_else(|| {
            ApiError::Input(format!(
                "design key {key:?}: use {}",
                DesignField::keys_text()
            ))
        })?;
        let shown = value.text();
        let value = field.conform(value).ok_or_else(|| {
            ApiError::Override(OverrideError {
                what: field,
                value: Some(shown),
                unit: field.unit,
                rule: format!("must be {}", form_words(field.form)),
            })
        })?;
        self.values.retain(|(f, _)| f.key != key);
        self.values.push((field, value));
        Ok(self)
    }

    /// The override of the field `key`, if given.
    pub fn get(&self, key: &str) -> Option<&DesignValue> {
        self.values
            .iter()
            .find(|(f, _)| f.key == key)
            .map(|(_, v)| v)
    }
}

/// What a value of a form is, in words.
fn form_words(form: crate::problem::DesignForm) -> &'static str {
    use crate::problem::DesignForm;
    match form {
        DesignForm::Number => "a number",
        DesignForm::Count => "a whole number",
        DesignForm::Id => "a word",
        DesignForm::Jerks => "one jerk or four corner jerks",
    }
}

/// One jerk or four corner jerks [m/s³], validated like `[baseline] jerk`; the error is the value
/// with its unit and the rule.
pub fn jerks(values: &[f64]) -> Result<Jerks, String> {
    let raw = match values.len() {
        1 => crate::problem::raw::RawJerk::One(values[0]),
        4 => crate::problem::raw::RawJerk::Four(values.to_vec()),
        n => {
            return Err(format!(
                "{n} values: give one jerk or four corner jerks j1,j2,j3,j4 in m/s^3, all positive"
            ))
        }
    };
    crate::problem::validate_jerks(&raw)
}

/// The baseline design with the overrides applied, field by field in the order of
/// [`DESIGN_FIELDS`]; a refused override is an [`ApiError::Override`] in parts (its message names
/// the command line's flag, [`DesignField::flag_name`]; Python names its `design` keys from the same
/// parts).
pub fn design(problem: &Problem, o: &DesignOverrides) -> Result<Design, ApiError> {
    let base = problem.baseline.as_ref();
    let mut d = base.cloned().unwrap_or(Design {
        frame_mass: f64::NAN,
        rope_count: 0,
        rope: String::new(),
        jerks: Jerks([f64::NAN; 4]),
        balance: None,
    });
    for field in DESIGN_FIELDS {
        let refuse = |value: Option<String>, rule: String| {
            ApiError::Override(OverrideError {
                what: field,
                value,
                unit: field.unit,
                rule,
            })
        };
        let Some(value) = o
            .get(field.key)
            .cloned()
            .or_else(|| base.and_then(field.get))
        else {
            if field.required {
                return Err(refuse(None, "state the design to evaluate".into()));
            }
            continue;
        };
        (field.check)(&value, problem).map_err(|rule| refuse(Some(value.text()), rule))?;
        (field.set)(&mut d, value);
    }
    Ok(d)
}

/// The motion profile of a jerk choice for this problem.
pub fn profile(problem: &Problem, jerks: Jerks) -> Result<Profile, ApiError> {
    crate::assess::profile_for(problem, jerks)
        .map_err(|e| ApiError::Input(format!("motion profile: {e}")))
}

/// The problem's ride-quality analysis settings (its `[comfort]` table).
pub fn comfort(problem: &Problem) -> ComfortSettings {
    problem.comfort.clone()
}

/// One design simulated in every case (and scenario): the evaluation, the responses and the
/// `simulation.json` document with the landing and the emergency stops.
#[derive(Debug)]
pub struct Simulation {
    /// The assessment of every case.
    pub evaluation: Evaluation,
    /// The simulated trip of every case, in the order of `evaluation.cases`.
    pub responses: Vec<Response>,
    /// `simulation.json` as a document.
    pub summary: serde_json::Value,
    /// The `stop-<label>.csv` files of the emergency stops.
    pub stop_files: Vec<(String, String)>,
}

impl Simulation {
    /// The files `simulate` writes: one `case-<label>.csv` per case, the stops' CSVs and
    /// `simulation.json`.
    pub fn files(&self, csv: CsvRate) -> Vec<(String, String)> {
        let mut files: Vec<(String, String)> = self
            .evaluation
            .cases
            .iter()
            .zip(&self.responses)
            .map(|(c, r)| {
                (
                    format!("case-{}.csv", c.label),
                    crate::report::series_csv(&r.series, csv),
                )
            })
            .collect();
        files.extend(self.stop_files.iter().cloned());
        let text = serde_json::to_string_pretty(&self.summary).expect("serialisable") + "\n";
        files.push(("simulation.json".into(), text));
        files
    }
}

/// Simulate `design` in every case of `problem` with the model settings `settings`.
pub fn simulate(
    problem: &Problem,
    design: &Design,
    settings: &ModelSettings,
) -> Result<Simulation, ApiError> {
    let comfort = comfort(problem);
    let (ev, responses) = crate::assess::evaluate(problem, design, settings, &comfort)
        .map_err(|e| ApiError::Runtime(format!("simulation failed: {e}")))?;
    let campbell = crate::assess::campbell::governing_vibration_case(&ev)
        .and_then(|i| responses.get(i))
        .and_then(|r| crate::assess::campbell::campbell_of(problem, r, settings.modes));
    let mut summary = crate::report::simulation_summary(
        problem,
        design,
        settings,
        &comfort,
        &ev,
        &responses,
        campbell.as_ref(),
    );
    let stop_files = landing_and_stops(problem, design, &mut summary)?;
    Ok(Simulation {
        evaluation: ev,
        responses,
        summary,
        stop_files,
    })
}

/// The car at the landing and the emergency stops of `design` (docs/model.md §11): adds `landing`
/// (and, with `[emergency_stop]`, `emergency_stop`) to the `simulation.json` document `doc` and returns
/// the `stop-<label>.csv` files.
pub fn landing_and_stops(
    problem: &Problem,
    design: &Design,
    doc: &mut serde_json::Value,
) -> Result<Vec<(String, String)>, ApiError> {
    let landing = crate::landing::landing(problem, design)
        .map_err(|e| ApiError::Runtime(format!("landing figures failed: {e}")))?;
    let stops = crate::stop::stops(problem, design).map_err(ApiError::Input)?;
    if let Some(o) = doc.as_object_mut() {
        o.insert("landing".into(), serde_json::json!(landing));
        if problem.emergency_stop.is_some() {
            let list: Vec<_> = stops.iter().map(|(r, _)| r).collect();
            o.insert("emergency_stop".into(), serde_json::json!(list));
        }
    }
    Ok(stops
        .iter()
        .map(|(r, run)| (format!("stop-{}.csv", r.label), crate::stop::stop_csv(run)))
        .collect())
}

/// Search the design space: `progress(done, best objective)` after each combination search,
/// `stage(s)` when a stage ends; `cancel` stops it ([`ApiError::Cancelled`]).
pub fn solve(
    problem: &Problem,
    progress: &(dyn Fn(usize, f64) + Sync),
    stage: &dyn Fn(SolveStage),
    cancel: &AtomicBool,
) -> Result<Solution, ApiError> {
    crate::optimize::solve::solve_cancellable(problem, &comfort(problem), progress, stage, cancel)
        .map_err(|e| match e {
            SolveError::Cancelled => ApiError::Cancelled,
            e => ApiError::Runtime(e.to_string()),
        })
}

/// The files of the design report of a solution (`report.md`, `report.html`, `results.json`,
/// plots, case CSVs); `label` names the problem file in the report.
pub fn report_files(
    problem: &Problem,
    label: &str,
    solution: &Solution,
    timing: Option<crate::report::design::Timing>,
    csv: CsvRate,
) -> Vec<(String, String)> {
    let comfort = comfort(problem);
    let facts = crate::assess::facts::DesignFacts::of(
        problem,
        solution.recommended_evaluation(),
        &solution.recommended_responses,
        &comfort,
    );
    crate::report::design::render(problem, label, solution, &comfort, timing, csv, &facts)
}

/// Publish `files` as the output set of `out` (every file or none, with its `.hoistopt-manifest`),
/// as every command does.
pub fn write_set(out: &Path, files: &[(String, String)]) -> Result<(), ApiError> {
    Ok(crate::report::publish_set(out, files)?)
}

/// `hoistopt sweep`: evaluate the baseline for each value of one key or a grid of two (`sets`, each
/// `KEY=V1,V2,...`), in `case` or every case, into `out` (or shard `I/N` of it); returns the exit
/// code (0).
pub fn sweep(
    file: &Path,
    sets: &[String],
    case: Option<&str>,
    shard: Option<&str>,
    out: &Path,
) -> Result<u8, ApiError> {
    Ok(crate::report::sweep::run(file, sets, case, shard, out)?)
}

/// `hoistopt sweep merge`: join shard files into the report of one run.
pub fn sweep_merge(dirs: &[std::path::PathBuf], out: &Path) -> Result<u8, ApiError> {
    Ok(crate::report::sweep::merge(dirs, out)?)
}

/// Write the template as a new problem file at `path`; an existing file is never overwritten.
pub fn init(path: &Path) -> Result<(), ApiError> {
    use std::io::Write as _;
    let mut f = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(path)
        .map_err(|e| {
            if e.kind() == std::io::ErrorKind::AlreadyExists {
                ApiError::Input(format!(
                    "{} exists: init writes a new file only (choose another path or remove it)",
                    path.display()
                ))
            } else {
                ApiError::Runtime(format!("cannot create {}: {e}", path.display()))
            }
        })?;
    f.write_all(TEMPLATE.as_bytes()).map_err(|e| {
        // A partial template is no problem file: leave none.
        let _ = std::fs::remove_file(path);
        ApiError::Runtime(format!("cannot write {}: {e}", path.display()))
    })
}
