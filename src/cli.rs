//! The command-line interface (clap derive), compiled into the binary: flags, progress and printing
//! over the library's entry points ([`crate::api`]), which the Python package calls too. All printing
//! and file access of the tool happens here, in [`crate::api`] or in [`crate::report`]; the physics
//! modules stay pure.
//!
//! Exit codes: 0 success (and a feasible design for `solve`), 1 `solve` found no design meeting every
//! constraint (the least-violating one is reported), 2 invalid input (problem file, flags), 3 a runtime
//! failure (an output file could not be written, a simulation diverged), 130 interrupted (SIGINT, and
//! SIGTERM or SIGHUP): the run ends at once and leaves no output of its own, or, when the interrupt
//! comes while an output set is being published, the whole set.

use crate::api::{self, ApiError, DesignOverrides};
use crate::assess::WorkVerdict;
use crate::motion::{Jerks, Profile};
use crate::problem::{Design, DesignField, DesignValue, ModelSettings, Problem};
use crate::report::{
    note, out_line, out_text, write_file, CsvRate, ReportError, SCHEMA_VERSION, TOOL_VERSION,
};
use clap::{Args, Parser, Subcommand};
use serde_json::json;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Exit code of a run ended by SIGINT, SIGTERM or SIGHUP (128 + SIGINT's number, the shell's
/// convention for Ctrl-C).
pub const EXIT_INTERRUPTED: i32 = 130;

/// Largest number of rows `profile --csv` writes [-] (about 0.6 GB).
pub const MAX_PROFILE_ROWS: f64 = 1.0e7;

/// hoistopt: design tool for high-speed traction lifts. SI units throughout: m, kg, s, N.
#[derive(Debug, Parser)]
#[command(name = "hoistopt", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Write the commented template problem file (a 75 m lift at 4 m/s) to start from; an existing
    /// file is never overwritten (exit 2).
    Init {
        /// The new problem file.
        #[arg(default_value = "problem.toml")]
        path: PathBuf,
    },
    /// Validate a problem file and summarise it (masses in kg, times in s). Exit 0 valid, 2 invalid.
    Check {
        /// Problem file (TOML, SI units).
        file: PathBuf,
        /// Print one JSON object instead of text.
        #[arg(long)]
        json: bool,
    },
    /// The jerk-limited motion profile of the baseline (or given) jerk: phases [s], jerk [m/s^3].
    Profile {
        /// Problem file (TOML, SI units).
        file: PathBuf,
        /// Jerk [m/s^3]: one value, or four corner jerks j1,j2,j3,j4.
        #[arg(long, value_name = "J|j1,j2,j3,j4")]
        jerk: Option<String>,
        /// Write the sampled profile (t_s, travel_m, velocity_mps, accel_mps2, jerk_mps3) to this CSV file.
        #[arg(long, value_name = "PATH")]
        csv: Option<PathBuf>,
        /// Sampling interval of the CSV [s].
        #[arg(long, default_value_t = 0.01, value_name = "S")]
        dt: f64,
        /// Print one JSON object instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Simulate the baseline design (or the flags' overrides) in every load case of `[cases]`; writes
    /// DIR/case-<direction>-<load>.csv (SI units, z up) and DIR/simulation.json.
    Simulate {
        /// Problem file (TOML, SI units).
        file: PathBuf,
        #[command(flatten)]
        design: DesignArgs,
        /// Number of Galerkin modes (1 to 32), overrides model.modes.
        #[arg(long, value_name = "N")]
        modes: Option<usize>,
        /// Integration time step [s], overrides model.time_step.
        #[arg(long, value_name = "S")]
        time_step: Option<f64>,
        /// Output directory (created if missing).
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Write every integration step to the case CSVs at full precision (default: decimated to at least 32 Hz, each column to 1e-4 of its range).
        #[arg(long)]
        full_rate_csv: bool,
    },
    /// Search the design space for rope type, rope count, frame mass [kg] and jerk [m/s^3]; writes the
    /// design report (report.md, report.html, results.json, plots, CSVs). Exit 0 feasible, 1 when no
    /// design meets every constraint (the least-violating one is reported), 2 invalid input.
    Solve {
        /// Problem file (TOML, SI units).
        file: PathBuf,
        /// Output directory (default reports/<problem file stem>/).
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Add the wall time to the report (off by default: reports are byte-for-byte reproducible).
        #[arg(long)]
        timing: bool,
        /// Write every integration step to the case CSVs at full precision (default: decimated to at least 32 Hz, each column to 1e-4 of its range).
        #[arg(long)]
        full_rate_csv: bool,
        /// Progress on stderr: auto (a bar on a terminal, else one line per search stage), always
        /// (one line per stage), never.
        #[arg(long, value_enum, default_value_t = Progress::Auto, value_name = "WHEN")]
        progress: Progress,
    },
    /// Evaluate the baseline design for each value of a key (or the grid of two keys); writes
    /// DIR/sweep.csv, DIR/sweep.md and SVG overlay plots. KEY is a numeric key path of the problem file
    /// (baseline.frame_mass [kg], drive.speed [m/s], rope.<id>.linear_density [kg/m],
    /// damping.rope_loss_time [s], ...) or per_rope_mass [kg] (sets the frame mass). With --shard I/N
    /// only shard I of N of the grid is computed, into DIR/sweep-shard-I-of-N.bin; `hoistopt sweep
    /// merge` joins the shards into the report a single run writes.
    Sweep(SweepArgs),
    /// Print the JSON Schema of the problem file (every key with its unit, range, default and
    /// description), for TOML editors; the repository ships it as problem.schema.json.
    Schema,
    /// List the rope catalogue: diameter [mm], linear density [kg/m], breaking load [kN], EA [MN].
    Ropes {
        /// A problem file whose [[rope]] entries are added to the built-in catalogue.
        file: Option<PathBuf>,
        /// Print one JSON object instead of text.
        #[arg(long)]
        json: bool,
    },
}

/// When `solve` reports its progress on stderr.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Progress {
    /// A progress bar when stderr is a terminal, one line per search stage when it is not (a log,
    /// a pipe, a batch job).
    Auto,
    /// One line per search stage, terminal or not.
    Always,
    /// Nothing.
    Never,
}

/// `hoistopt sweep FILE --set ... --out DIR [--shard I/N]`, or `hoistopt sweep merge DIR... --out DIR`.
#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
struct SweepArgs {
    #[command(subcommand)]
    merge: Option<SweepCommand>,
    /// Problem file (TOML, SI units).
    #[arg(required = true)]
    file: Option<PathBuf>,
    /// KEY=V1,V2,... in the key's SI unit; give twice for a two-key grid.
    #[arg(long = "set", value_name = "KEY=V1,V2,...", required = true)]
    set: Vec<String>,
    /// Case to evaluate, e.g. up-1.00 (default: every case of [cases]).
    #[arg(long, value_name = "DIRECTION-LOAD")]
    case: Option<String>,
    /// Compute only shard I of N of the grid (points k with k mod N = I - 1, in the order of a single
    /// run) and write it to DIR/sweep-shard-I-of-N.bin.
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
    /// Output directory (created if missing).
    #[arg(long, value_name = "DIR", required = true)]
    out: Option<PathBuf>,
}

#[derive(Debug, Subcommand)]
enum SweepCommand {
    /// Join the shard files (sweep-shard-I-of-N.bin) found in the directories into DIR/sweep.csv,
    /// sweep.md and the plots, byte for byte what the unsharded sweep writes. Every shard 1..N must be
    /// there exactly once.
    Merge {
        /// Directories holding the shard files.
        #[arg(required = true, value_name = "DIR")]
        dirs: Vec<PathBuf>,
        /// Output directory (created if missing).
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
    },
}

/// Design overrides shared by `simulate` and `sweep` (each replaces the `[baseline]` value).
#[derive(Debug, Args, Clone, Default)]
pub struct DesignArgs {
    /// Car-frame mass, in kg.
    #[arg(long, value_name = "KG", help = "Car-frame mass [kg].")]
    pub frame_mass: Option<f64>,
    /// Number of hoist ropes.
    #[arg(long, value_name = "N")]
    pub ropes: Option<u32>,
    /// Rope id (see `hoistopt ropes`).
    #[arg(long, value_name = "ID")]
    pub rope: Option<String>,
    /// Jerk [m/s^3]: one value, or four corner jerks j1,j2,j3,j4.
    #[arg(long, value_name = "J|j1,j2,j3,j4")]
    pub jerk: Option<String>,
    /// Any design variable by its key (rope, rope_count, frame_mass [kg], balance, jerk [m/s^3]; SI
    /// units), e.g. --design balance=0.45; repeatable, applied after the flags above.
    #[arg(long = "design", value_name = "KEY=VALUE")]
    pub design: Vec<String>,
}

/// A failure of a command, mapped to an exit code.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// Invalid input: exit code 2.
    #[error("{0}")]
    Input(String),
    /// Runtime failure: exit code 3.
    #[error("{0}")]
    Runtime(String),
}

impl CliError {
    fn code(&self) -> u8 {
        match self {
            CliError::Input(_) => 2,
            CliError::Runtime(_) => 3,
        }
    }
}

impl From<ReportError> for CliError {
    fn from(e: ReportError) -> Self {
        match e {
            ReportError::Input(m) => CliError::Input(m),
            ReportError::Runtime(m) => CliError::Runtime(m),
        }
    }
}

impl From<ApiError> for CliError {
    fn from(e: ApiError) -> Self {
        if e.is_input() {
            CliError::Input(e.to_string())
        } else {
            CliError::Runtime(e.to_string())
        }
    }
}

impl From<std::io::Error> for CliError {
    fn from(e: std::io::Error) -> Self {
        CliError::Runtime(e.to_string())
    }
}

/// Parse the arguments, run the command, return the process exit code.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    // SIGINT, SIGTERM, SIGHUP: end with 130 at once, but never in the middle of writing an output set
    // (the handler waits for the output lock; no staging directory or temporary file outlives it).
    // Without a handler (it could not be installed) the signal's default action applies.
    let _ = ctrlc::set_handler(|| {
        let _writing = crate::report::hold_outputs();
        note(&format!(
            "interrupted: exit {EXIT_INTERRUPTED}, no partial output left"
        ));
        std::process::exit(EXIT_INTERRUPTED);
    });
    // A panic is a bug, but it must still end as a runtime failure (exit 3), not an abort.
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| run(cli))) {
        Ok(Ok(code)) => ExitCode::from(code),
        Ok(Err(e)) => {
            note(&format!("error: {e}"));
            ExitCode::from(e.code())
        }
        Err(_) => {
            note("error: internal error (a panic, reported above); no output was completed");
            ExitCode::from(3)
        }
    }
}

/// Apply a work verdict: a refusal becomes an input error (exit 2), a warning goes to stderr.
fn enforce(verdict: WorkVerdict) -> Result<(), CliError> {
    match verdict {
        WorkVerdict::Fine => Ok(()),
        WorkVerdict::Warn(m) => {
            note(&format!("warning: {m}"));
            Ok(())
        }
        WorkVerdict::Refuse(m) => Err(CliError::Input(m)),
    }
}

fn run(cli: Cli) -> Result<u8, CliError> {
    match cli.command {
        Command::Init { path } => {
            api::init(&path)?;
            out_line(&format!(
                "wrote {}: replace its values with your lift's, then `hoistopt check {}`",
                path.display(),
                path.display()
            ))?;
            Ok(0)
        }
        Command::Check { file, json } => cmd_check(&file, json),
        Command::Profile {
            file,
            jerk,
            csv,
            dt,
            json,
        } => cmd_profile(&file, jerk.as_deref(), csv.as_deref(), dt, json),
        Command::Ropes { file, json } => cmd_ropes(file.as_deref(), json),
        Command::Schema => {
            out_text(&crate::problem::schema::json_schema_text())?;
            Ok(0)
        }
        Command::Simulate {
            file,
            design,
            modes,
            time_step,
            out,
            full_rate_csv,
        } => cmd_simulate(
            &file,
            &design,
            modes,
            time_step,
            &out,
            csv_rate(full_rate_csv),
        ),
        Command::Solve {
            file,
            out,
            timing,
            full_rate_csv,
            progress,
        } => cmd_solve(
            &file,
            out.as_deref(),
            timing,
            csv_rate(full_rate_csv),
            progress,
        ),
        Command::Sweep(args) => match args.merge {
            Some(SweepCommand::Merge { dirs, out }) => Ok(api::sweep_merge(&dirs, &out)?),
            None => Ok(api::sweep(
                args.file.as_deref().expect("clap requires FILE"),
                &args.set,
                args.case.as_deref(),
                args.shard.as_deref(),
                args.out.as_deref().expect("clap requires --out"),
            )?),
        },
    }
}

/// Read and validate a problem file; errors become one `CliError::Input` listing every problem.
pub fn load_problem(path: &Path) -> Result<Problem, CliError> {
    Ok(api::load(path)?)
}

/// Parse `--jerk`: one value or four comma-separated corner jerks [m/s³].
pub fn parse_jerk_flag(s: &str) -> Result<Jerks, CliError> {
    let vals: Result<Vec<f64>, _> = s.split(',').map(|p| p.trim().parse::<f64>()).collect();
    let bad = || {
        CliError::Input(format!(
            "--jerk {s}: give one jerk or four corner jerks j1,j2,j3,j4 in m/s^3, all positive"
        ))
    };
    let vals = vals.map_err(|_| bad())?;
    if !matches!(vals.len(), 1 | 4) {
        return Err(bad());
    }
    api::jerks(&vals).map_err(|m| CliError::Input(format!("--jerk {m}")))
}

/// The baseline design with the command-line overrides applied: the flags, then each
/// `--design KEY=VALUE` of a registered field ([`crate::problem::DESIGN_FIELDS`]).
pub fn design_from_args(problem: &Problem, args: &DesignArgs) -> Result<Design, CliError> {
    let mut overrides = DesignOverrides::default();
    if let Some(x) = args.frame_mass {
        overrides.set("frame_mass", DesignValue::Number(x))?;
    }
    if let Some(n) = args.ropes {
        overrides.set("rope_count", DesignValue::Count(n))?;
    }
    if let Some(id) = &args.rope {
        overrides.set("rope", DesignValue::Id(id.clone()))?;
    }
    // A key given by `--design` is named so in its error.
    let mut generic: Vec<&'static str> = Vec::new();
    for item in &args.design {
        let (key, text) = item.split_once('=').ok_or_else(|| {
            CliError::Input(format!(
                "--design {item}: give KEY=VALUE with KEY one of {}",
                DesignField::keys_text()
            ))
        })?;
        let key = key.trim();
        let field = DesignField::of(key).ok_or_else(|| {
            CliError::Input(format!(
                "--design {item}: unknown design key {key:?}: use {}",
                DesignField::keys_text()
            ))
        })?;
        let by_flag = match field.key {
            "frame_mass" => args.frame_mass.is_some(),
            "rope_count" => args.ropes.is_some(),
            "rope" => args.rope.is_some(),
            "jerk" => args.jerk.is_some(),
            _ => false,
        };
        if by_flag || generic.contains(&field.key) {
            return Err(CliError::Input(format!(
                "--design {item}: {key} is given twice: give it once",
            )));
        }
        let value = field
            .parse(text)
            .map_err(|rule| CliError::Input(generic_message(field, text.trim(), &rule)))?;
        overrides.set(key, value)?;
        generic.push(field.key);
    }
    let named = |e: ApiError| match e {
        ApiError::Override(o) if generic.contains(&o.what.key) => {
            CliError::Input(o.message(&format!("--design {}", o.what.key)))
        }
        e => e.into(),
    };
    let Some(flag) = &args.jerk else {
        return api::design(problem, &overrides).map_err(named);
    };
    // The other parts are checked first (the jerk is a design's last part): any jerk stands in for
    // the flag's until they pass.
    overrides.set("jerk", DesignValue::Jerks(Jerks([1.0; 4])))?;
    let design = api::design(problem, &overrides).map_err(named)?;
    Ok(Design {
        jerks: parse_jerk_flag(flag)?,
        ..design
    })
}

/// The message of a `--design KEY=VALUE` whose text is not a value of the field: key, value with
/// its unit, rule.
fn generic_message(field: &DesignField, text: &str, rule: &str) -> String {
    match field.unit {
        "" => format!("--design {} {text}: {rule}", field.key),
        u => format!("--design {} {text} {u}: {rule}", field.key),
    }
}

/// The motion profile of a jerk choice for this problem.
pub fn profile_for(problem: &Problem, jerks: Jerks) -> Result<Profile, CliError> {
    Ok(api::profile(problem, jerks)?)
}

fn cmd_check(path: &Path, json_out: bool) -> Result<u8, CliError> {
    let text = api::read(path)?;
    let problem = match api::load_str(&text, &path.display().to_string()) {
        Ok(p) => p,
        Err(e) if json_out => {
            let doc = json!({
                "schema_version": SCHEMA_VERSION,
                "tool_version": TOOL_VERSION,
                "valid": false,
                "errors": e.field_errors(),
            });
            out_line(&doc.to_string())?;
            return Ok(2);
        }
        Err(e) => return Err(e.into()),
    };
    let check = api::check(&problem)?;
    if let Some(m) = check.refused {
        if json_out {
            let doc = json!({
                "schema_version": SCHEMA_VERSION,
                "tool_version": TOOL_VERSION,
                "valid": false,
                "errors": [{"key": "model.time_step", "message": m}],
            });
            out_line(&doc.to_string())?;
            return Ok(2);
        }
        return Err(CliError::Input(format!("{}: {m}", path.display())));
    }
    let summary = check.summary;
    if json_out {
        let doc = json!({
            "schema_version": SCHEMA_VERSION,
            "tool_version": TOOL_VERSION,
            "valid": true,
            "errors": [],
            "summary": summary,
        });
        out_line(&doc.to_string())?;
    } else {
        out_text(&crate::report::check::render_text(&problem, &summary))?;
    }
    Ok(0)
}

fn cmd_profile(
    path: &Path,
    jerk: Option<&str>,
    csv: Option<&Path>,
    dt: f64,
    json_out: bool,
) -> Result<u8, CliError> {
    let problem = load_problem(path)?;
    let jerks = match jerk {
        Some(s) => parse_jerk_flag(s)?,
        None => problem.baseline.as_ref().map(|b| b.jerks).ok_or_else(|| {
            CliError::Input("no [baseline] jerk in the problem file and no --jerk given".into())
        })?,
    };
    if !(dt.is_finite() && dt > 0.0) {
        return Err(CliError::Input(format!("--dt {dt} s: must be positive")));
    }
    let profile = profile_for(&problem, jerks)?;
    let rows = profile.flight_time() / dt;
    if csv.is_some() && (rows.is_nan() || rows > MAX_PROFILE_ROWS) {
        return Err(CliError::Input(format!(
            "--dt {dt} s: the {:.3} s profile would take {rows:.3e} CSV rows, above the limit of \
             {MAX_PROFILE_ROWS:.0e}",
            profile.flight_time()
        )));
    }
    if let Some(csv_path) = csv {
        write_file(csv_path, &crate::report::profile_csv(&profile, dt))?;
    }
    if json_out {
        out_line(&crate::report::profile_summary(&profile, &jerks).to_string())?;
    } else {
        out_text(&crate::report::profile_table(&profile))?;
        if let Some(p) = csv {
            out_line(&format!("wrote {}", p.display()))?;
        }
    }
    Ok(0)
}

fn cmd_ropes(file: Option<&Path>, json_out: bool) -> Result<u8, CliError> {
    let catalogue = match file {
        Some(p) => load_problem(p)?.catalogue,
        None => crate::rope::builtin(),
    };
    if json_out {
        let ropes: Vec<_> = catalogue.values().collect();
        let doc = json!({
            "schema_version": SCHEMA_VERSION,
            "tool_version": TOOL_VERSION,
            "ropes": ropes,
        });
        out_line(&doc.to_string())?;
        return Ok(0);
    }
    out_line(&format!(
        "{:<16} {:>6} {:>8} {:>9} {:>7}  source",
        "id", "d_mm", "rho_kgm", "MBL_kN", "EA_MN"
    ))?;
    for r in catalogue.values() {
        out_line(&format!(
            "{:<16} {:>6.1} {:>8.3} {:>9.1} {:>7.2}  {}",
            r.id,
            r.diameter * 1e3,
            r.linear_density,
            r.breaking_load * 1e-3,
            r.axial_stiffness * 1e-6,
            r.source
        ))?;
    }
    out_line(
        "\nBuilt-in figures are typical values: take the real ones from the supplier's datasheet.",
    )?;
    Ok(0)
}

/// The problem's model settings with the command-line overrides, validated like the file's keys.
pub fn model_settings(
    problem: &Problem,
    modes: Option<usize>,
    time_step: Option<f64>,
) -> Result<ModelSettings, CliError> {
    let mut m = problem.model;
    if let Some(n) = modes {
        if !(1..=crate::problem::MAX_MODES).contains(&(n as i64)) {
            return Err(CliError::Input(format!(
                "--modes {n}: must be between 1 and {}",
                crate::problem::MAX_MODES
            )));
        }
        m.modes = n;
    }
    if let Some(dt) = time_step {
        if !(dt.is_finite() && dt > 0.0 && dt <= crate::problem::MAX_TIME_STEP_S) {
            return Err(CliError::Input(format!(
                "--time-step {dt} s: must be positive and at most {} s",
                crate::problem::MAX_TIME_STEP_S
            )));
        }
        m.time_step = dt;
    }
    Ok(m)
}

/// Print `check`'s warnings about valid but doubtful inputs (no damping, an unreachable rated speed)
/// to stderr, so that `simulate` and `solve` do not run on them silently.
fn warn_about_inputs(problem: &Problem) {
    // A profile error here is reported by the command itself, with its context.
    if let Ok(summary) = crate::assess::check::summarize(problem) {
        for w in &summary.warnings {
            note(&format!("warning: {w}"));
        }
    }
}

/// The CSV rate of `--full-rate-csv`.
fn csv_rate(full: bool) -> CsvRate {
    if full {
        CsvRate::Full
    } else {
        CsvRate::Decimated
    }
}

fn cmd_simulate(
    path: &Path,
    args: &DesignArgs,
    modes: Option<usize>,
    time_step: Option<f64>,
    out: &Path,
    csv: CsvRate,
) -> Result<u8, CliError> {
    let problem = load_problem(path)?;
    warn_about_inputs(&problem);
    let design = design_from_args(&problem, args)?;
    profile_for(&problem, design.jerks)?;
    let settings = model_settings(&problem, modes, time_step)?;
    enforce(api::simulate_work(
        &problem,
        &design,
        &settings,
        &path.display().to_string(),
    )?)?;
    let sim = api::simulate(&problem, &design, &settings)?;
    api::write_set(out, &sim.files(csv))?;
    out_text(&crate::report::case_table(&sim.evaluation))?;
    out_line(&format!(
        "wrote {} case CSV files and simulation.json to {}",
        sim.evaluation.cases.len(),
        out.display()
    ))?;
    Ok(0)
}

/// The line `--progress` prints when a search stage ends (`done` combination searches so far).
fn stage_line(s: crate::optimize::solve::SolveStage, at_s: f64, done: usize, total: u64) -> String {
    use crate::optimize::solve::SolveStage;
    let what = match s {
        SolveStage::Screening => "screening by the rope rules",
        SolveStage::Global => "global search",
        SolveStage::Local => "refinement of the best combinations",
        SolveStage::Corners => "corner-jerk search",
        SolveStage::Pareto => "Pareto front",
        SolveStage::Final => "final runs",
    };
    format!("solve: {what} done at {at_s:.1} s ({done} of {total} combination searches)")
}

fn cmd_solve(
    path: &Path,
    out: Option<&Path>,
    timing: bool,
    csv: CsvRate,
    progress_mode: Progress,
) -> Result<u8, CliError> {
    use crate::optimize::solve::SolveStage;
    let problem = load_problem(path)?;
    warn_about_inputs(&problem);
    // The report's date: a malformed SOURCE_DATE_EPOCH is bad input, refused before the search.
    crate::report::fmt::report_date().map_err(CliError::Input)?;
    let out = solve_out_dir(path, out);
    enforce(api::solve_work(&problem))?;
    let plan = SolveProgress::new(&problem, progress_mode);
    let searches_done = std::sync::atomic::AtomicUsize::new(0);
    let progress = |done: usize, best: f64| {
        searches_done.store(done, std::sync::atomic::Ordering::Relaxed);
        plan.bar.set_position(done as u64);
        if best.is_finite() {
            plan.bar.set_message(format!("best objective {best:.4}"));
        }
    };
    let start = std::time::Instant::now();
    let stage = |s: SolveStage| {
        if plan.lines {
            let at = start.elapsed().as_secs_f64();
            let done = searches_done.load(std::sync::atomic::Ordering::Relaxed);
            note(&stage_line(s, at, done, plan.total));
        }
    };
    let never = std::sync::atomic::AtomicBool::new(false);
    let sol = api::solve(&problem, &progress, &stage, &never)
        .map_err(|e| CliError::Runtime(e.to_string()))?;
    plan.bar.finish_and_clear();
    let timing = timing.then(|| sol.info.timing.clone());
    let file_label = path.display().to_string();
    let files = api::report_files(&problem, &file_label, &sol, timing.clone(), csv);
    api::write_set(&out, &files)?;
    print_solution(&problem, &sol, &out)?;
    if let Some(t) = timing {
        note(&format!(
            "wall time {:.2} s: screening {:.3} s, global {:.2} s, local {:.2} s, corners {:.2} s, pareto {:.2} s, final {:.2} s",
            t.total_s, t.screening_s, t.global_s, t.local_s, t.corners_s, t.pareto_s, t.final_s
        ));
        note(&format!(
            "simulation cost per scenario: {}",
            crate::report::design::scenario_cost_text(&problem, &t.scenarios)
        ));
    }
    Ok(match sol.status {
        crate::optimize::solve::SolveStatus::Feasible => 0,
        crate::optimize::solve::SolveStatus::Infeasible => 1,
    })
}

/// `solve`'s output directory: `--out`, or `reports/<problem file stem>/`.
fn solve_out_dir(path: &Path, out: Option<&Path>) -> PathBuf {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "problem".into());
    out.map(Path::to_path_buf)
        .unwrap_or_else(|| Path::new("reports").join(&stem))
}

/// How `solve` shows its progress: a bar (drawn on a terminal only), lines per stage, and the
/// number of combination searches the bar counts to.
struct SolveProgress {
    bar: indicatif::ProgressBar,
    lines: bool,
    total: u64,
}

impl SolveProgress {
    fn new(problem: &Problem, mode: Progress) -> Self {
        use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
        let (combos, _) = crate::optimize::solve::screen(problem);
        let searched = combos.iter().filter(|c| c.bounds.is_some()).count() as u64;
        // First stage over every searched combination, then the refinement of the best few.
        let refined = match problem.solver.method {
            crate::problem::SolverMethod::Grid => 0,
            crate::problem::SolverMethod::Optimize => {
                searched.min(crate::optimize::solve::REFINED_COMBINATIONS as u64)
            }
        };
        // The bar only on a terminal (`auto`); lines per stage when it is not, or with `always`.
        let terminal = std::io::IsTerminal::is_terminal(&std::io::stderr());
        let lines = match mode {
            Progress::Auto => !terminal,
            Progress::Always => true,
            Progress::Never => false,
        };
        let target = if mode == Progress::Auto && terminal {
            ProgressDrawTarget::stderr()
        } else {
            ProgressDrawTarget::hidden()
        };
        let total = searched + refined;
        let bar = ProgressBar::with_draw_target(Some(total), target);
        if lines {
            note(&format!(
                "solve: {} combination(s) of rope and rope count to search, {refined} to refine",
                searched
            ));
        }
        bar.set_style(
            ProgressStyle::with_template("{bar:30} {pos}/{len} combination searches  {msg}")
                .expect("valid template"),
        );
        SolveProgress { bar, lines, total }
    }
}

/// What `solve` prints on stdout: the recommended design's case table, its line, the failed
/// constraints of an infeasible one, the failed reported-only checks and where the report went.
fn print_solution(
    problem: &Problem,
    sol: &crate::optimize::solve::Solution,
    out: &Path,
) -> Result<(), CliError> {
    use crate::optimize::solve::SolveStatus;
    let ev = sol.recommended_evaluation();
    let d = &ev.design;
    out_text(&crate::report::case_table(ev))?;
    let verdict = match sol.status {
        SolveStatus::Feasible => "feasible",
        SolveStatus::Infeasible => "INFEASIBLE (least-violating design)",
    };
    use crate::report::fmt::{self, Kind};
    let jerks: Vec<String> = d.jerks.0.iter().map(|j| fmt::num(Kind::Jerk, *j)).collect();
    out_line(&format!(
        "recommended: {} x {}, frame {}, jerks [{}] m/s³, flight time {}, objective {}: {verdict}",
        d.rope_count,
        d.rope,
        fmt::qty(Kind::Mass, d.frame_mass),
        jerks.join(", "),
        fmt::qty(Kind::Time, ev.flight_time_s),
        fmt::of_unit(
            ev.objective,
            crate::assess::objective_unit(problem.objective)
        ),
    ))?;
    if sol.status == SolveStatus::Infeasible {
        let failed: Vec<String> = ev
            .constraints
            .iter()
            .filter(|c| !c.pass)
            .map(|c| {
                format!(
                    "{} = {} (limit {}{})",
                    c.name,
                    fmt::of_unit(c.value, c.unit),
                    fmt::of_unit(c.limit, c.unit),
                    c.case
                        .as_ref()
                        .map(|k| format!(", case {k}"))
                        .unwrap_or_default()
                )
            })
            .collect();
        out_line(&format!("binding constraints: {}", failed.join("; ")))?;
    }
    for w in crate::assess::warnings(problem, ev) {
        out_line(&format!(
            "FAILS reported-only check {} (not a constraint; {} = true makes it one)",
            w.text(),
            w.constraint_key
        ))?;
    }
    out_line(&format!("wrote the design report to {}", out.display()))?;
    Ok(())
}
