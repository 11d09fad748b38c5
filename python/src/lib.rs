//! Python bindings of hoistopt (`hoistopt._native`; the `hoistopt` Python package wraps them).
//!
//! Every computation runs with the GIL released (`Python::detach`), through the library's entry points
//! ([`hoistopt::api`]) that the command-line tool calls too, so the arrays and dictionaries are the CLI's files in memory: the time-series
//! columns come from [`hoistopt::report::SERIES_COLUMNS`], the summaries from the functions that write
//! `simulation.json` and `results.json`.

use hoistopt::api::{self, ApiError, DesignOverrides};
use hoistopt::problem::{DesignField, DesignForm, DesignValue};
use hoistopt::problem::{FieldError, FieldValue, Problem};
use numpy::IntoPyArray;
use pyo3::create_exception;
use pyo3::exceptions::{PyKeyboardInterrupt, PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

create_exception!(
    _native,
    ProblemError_,
    PyValueError,
    "An invalid problem file or value: `key`, `value`, `unit` and `rule` of the first error found, \
     `errors` all of them (dicts with the same four fields)."
);
create_exception!(
    _native,
    Cancelled,
    PyKeyboardInterrupt,
    "A solve stopped by its cancel token (or Ctrl-C): no result."
);

/// One field error as a dict: its key, value (a float for a number, else the text), unit and rule,
/// the fields of the library's error.
fn error_dict(py: Python<'_>, fe: &FieldError) -> PyResult<Py<PyDict>> {
    let d = PyDict::new(py);
    d.set_item("key", &fe.key)?;
    match &fe.value {
        Some(FieldValue::Number(x)) => d.set_item("value", *x)?,
        Some(FieldValue::Text(t)) => d.set_item("value", t)?,
        None => d.set_item("value", py.None())?,
    }
    d.set_item("unit", fe.unit.as_deref())?;
    d.set_item("rule", &fe.rule)?;
    Ok(d.unbind())
}

/// Raise `ProblemError` for a list of field errors: the first one's fields as attributes, `errors`
/// all of them.
fn problem_error(py: Python<'_>, summary: String, errors: &[FieldError]) -> PyErr {
    let build = || -> PyResult<PyErr> {
        let list = PyList::empty(py);
        for fe in errors {
            list.append(error_dict(py, fe)?)?;
        }
        let err = ProblemError_::new_err(summary);
        let obj = err.value(py);
        for field in ["key", "value", "unit", "rule"] {
            let v = match list.get_item(0) {
                Ok(first) => first.get_item(field)?,
                Err(_) => py.None().into_bound(py),
            };
            obj.setattr(field, v)?;
        }
        obj.setattr("errors", list)?;
        Ok(err)
    };
    build().unwrap_or_else(|e| e)
}

/// A library error as a Python exception: an invalid problem is `ProblemError`, other bad input
/// `ValueError`, a cancelled solve `Cancelled`, the rest `RuntimeError`.
fn py_error(py: Python<'_>, e: ApiError) -> PyErr {
    match e {
        ApiError::Invalid { message, errors } => problem_error(py, message, &errors),
        ApiError::Input(m) => PyValueError::new_err(m),
        ApiError::Cancelled => Cancelled::new_err("solve cancelled"),
        ApiError::Runtime(m) => PyRuntimeError::new_err(m),
        ApiError::Override(o) => override_error(py, &o),
    }
}

/// A refused design override as a `ValueError` naming the `design` dict's key, with `key`, `value`,
/// `unit` and `rule` as attributes.
fn override_error(py: Python<'_>, o: &api::OverrideError) -> PyErr {
    let key = format!("design[{:?}]", o.what.key);
    let err = PyValueError::new_err(o.message(&key));
    let obj = err.value(py);
    let set = || -> PyResult<()> {
        obj.setattr("key", o.what.key)?;
        obj.setattr("value", o.value.clone())?;
        obj.setattr("unit", o.unit)?;
        obj.setattr("rule", o.rule.clone())?;
        Ok(())
    };
    match set() {
        Ok(()) => err,
        Err(e) => e,
    }
}

/// A validated problem: `hoistopt.load(path)`.
#[pyclass(name = "Problem", module = "hoistopt._native", frozen)]
struct PyProblem {
    problem: Problem,
    text: String,
    label: String,
}

#[pymethods]
impl PyProblem {
    /// The problem's title (None when the file has none).
    #[getter]
    fn title(&self) -> Option<String> {
        self.problem.title.clone()
    }

    /// The file it was loaded from (as given to `load`).
    #[getter]
    fn path(&self) -> String {
        self.label.clone()
    }

    /// Labels of the load cases, e.g. `["up-0.00", "up-1.00", ...]`.
    #[getter]
    fn cases(&self) -> Vec<String> {
        self.problem.cases.iter().map(|c| c.label()).collect()
    }

    /// The problem with numeric keys set, exactly as `hoistopt sweep --set KEY=V` sets them (SI
    /// units; `per_rope_mass` [kg] sets the frame mass), validated again.
    fn with_values(&self, py: Python<'_>, values: &Bound<'_, PyDict>) -> PyResult<PyProblem> {
        let mut assignments = Vec::new();
        for (k, v) in values.iter() {
            assignments.push((k.extract::<String>()?, v.extract::<f64>()?));
        }
        let (problem, text) = api::with_values(&self.problem, &self.text, &assignments)
            .map_err(|e| py_error(py, e))?;
        Ok(PyProblem {
            problem,
            text,
            label: self.label.clone(),
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "hoistopt.Problem({:?}, title={:?})",
            self.label,
            self.problem.title.as_deref().unwrap_or("")
        )
    }
}

fn to_py_json<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(v).map_err(runtime)?;
    py.import("json")?.call_method1("loads", (text,))
}

fn runtime(m: impl std::fmt::Display) -> PyErr {
    PyRuntimeError::new_err(m.to_string())
}

/// Validate a problem file; raises ProblemError (key, value, unit, rule) like `hoistopt check`.
#[pyfunction]
fn load(py: Python<'_>, path: PathBuf) -> PyResult<PyProblem> {
    let label = path.display().to_string();
    let text = std::fs::read_to_string(&path)
        .map_err(|e| PyOSError::new_err(format!("cannot read {label}: {e}")))?;
    let (t, l) = (text.clone(), label.clone());
    let problem = py
        .detach(move || api::load_str(&t, &l))
        .map_err(|e| py_error(py, e))?;
    Ok(PyProblem {
        problem,
        text,
        label,
    })
}

/// One jerk or four corner jerks [m/s^3] from a float or a sequence.
fn jerks_of(v: &Bound<'_, PyAny>) -> PyResult<hoistopt::motion::Jerks> {
    let j: Vec<f64> = match v.extract::<f64>() {
        Ok(x) => vec![x],
        Err(_) => v.extract()?,
    };
    api::jerks(&j).map_err(|m| PyValueError::new_err(format!("jerk {m}")))
}

/// Design overrides from a dict of registered design keys (`hoistopt::problem::DESIGN_FIELDS`:
/// rope, rope_count, frame_mass [kg], balance, jerk [m/s^3]: one or four), each value of its
/// field's form (a number, a whole number, a string, one jerk or a sequence of four).
fn design_overrides(
    py: Python<'_>,
    design: Option<&Bound<'_, PyDict>>,
) -> PyResult<DesignOverrides> {
    let mut o = DesignOverrides::default();
    let Some(d) = design else {
        return Ok(o);
    };
    for (k, v) in d.iter() {
        let k: String = k.extract()?;
        let Some(field) = DesignField::of(&k) else {
            return Err(PyValueError::new_err(format!(
                "design key {k:?}: use {}",
                DesignField::keys_text()
            )));
        };
        let value = match field.form {
            DesignForm::Number => DesignValue::Number(v.extract()?),
            DesignForm::Count => DesignValue::Count(v.extract()?),
            DesignForm::Id => DesignValue::Id(v.extract()?),
            DesignForm::Jerks => DesignValue::Jerks(jerks_of(&v)?),
        };
        o.set(&k, value).map_err(|e| py_error(py, e))?;
    }
    Ok(o)
}

/// Simulate the baseline design (or `design`'s overrides) in every case (or the `cases` labels).
#[pyfunction]
#[pyo3(signature = (problem, design=None, cases=None))]
fn simulate<'py>(
    py: Python<'py>,
    problem: &PyProblem,
    design: Option<&Bound<'py, PyDict>>,
    cases: Option<Vec<String>>,
) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyAny>)> {
    let mut p = problem.problem.clone();
    if let Some(labels) = cases {
        let known: Vec<String> = p.cases.iter().map(|c| c.label()).collect();
        for l in &labels {
            if !known.contains(l) {
                return Err(PyValueError::new_err(format!(
                    "case {l:?}: not a case of this problem (cases: {})",
                    known.join(", ")
                )));
            }
        }
        p.cases.retain(|c| labels.contains(&c.label()));
    }
    let d = api::design(&p, &design_overrides(py, design)?).map_err(|e| py_error(py, e))?;
    api::profile(&p, d.jerks).map_err(|e| py_error(py, e))?;
    let settings = p.model;
    let sim = py
        .detach(|| api::simulate(&p, &d, &settings))
        .map_err(|e| py_error(py, e))?;
    let out = PyDict::new(py);
    for (c, r) in sim.evaluation.cases.iter().zip(&sim.responses) {
        let cols = PyDict::new(py);
        for col in hoistopt::report::series_columns(&r.series) {
            cols.set_item(col.name, (col.values)(&r.series).to_vec().into_pyarray(py))?;
        }
        out.set_item(&c.label, cols)?;
    }
    Ok((out, to_py_json(py, &sim.summary)?))
}

/// A cancel flag for `solve`: raise it from another thread to stop a running solve.
#[pyclass(module = "hoistopt._native", frozen)]
struct CancelToken(Arc<AtomicBool>);

#[pymethods]
impl CancelToken {
    #[new]
    fn new() -> Self {
        CancelToken(Arc::new(AtomicBool::new(false)))
    }
    /// Ask the solve using this token to stop (it raises hoistopt.Cancelled).
    fn cancel(&self) {
        self.0.store(true, Ordering::Relaxed);
    }
    /// Whether `cancel` was called.
    #[getter]
    fn cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

/// Run the design search; returns results.json as a dict, writes the report into `out` if given.
#[pyfunction]
#[pyo3(signature = (problem, out=None, cancel=None))]
fn solve<'py>(
    py: Python<'py>,
    problem: &PyProblem,
    out: Option<PathBuf>,
    cancel: Option<&CancelToken>,
) -> PyResult<Bound<'py, PyAny>> {
    let flag = cancel.map_or_else(|| Arc::new(AtomicBool::new(false)), |c| c.0.clone());
    let p = problem.problem.clone();
    let label = problem.label.clone();
    let result = py.detach(move || {
        let sol = api::solve(&p, &|_, _| {}, &|_| {}, &flag)?;
        let files = api::report_files(&p, &label, &sol, None, hoistopt::report::CsvRate::Decimated);
        // The same output set as `hoistopt solve --out`: every file or none, with its manifest.
        if let Some(dir) = &out {
            api::write_set(dir, &files)?;
        }
        Ok::<_, ApiError>(files)
    });
    let files = result.map_err(|e| py_error(py, e))?;
    let results = files
        .iter()
        .find(|(name, _)| name == "results.json")
        .ok_or_else(|| runtime("the report has no results.json"))?;
    py.import("json")?
        .call_method1("loads", (results.1.as_str(),))
}

/// The motion profile of the baseline jerk (or `jerk`: one or four corner jerks [m/s^3]).
#[pyfunction]
#[pyo3(signature = (problem, jerk=None, dt=0.01))]
fn profile<'py>(
    py: Python<'py>,
    problem: &PyProblem,
    jerk: Option<&Bound<'py, PyAny>>,
    dt: f64,
) -> PyResult<Bound<'py, PyAny>> {
    let p = &problem.problem;
    let jerks = match jerk {
        Some(j) => jerks_of(j)?,
        None => p.baseline.as_ref().map(|b| b.jerks).ok_or_else(|| {
            PyValueError::new_err("no [baseline] jerk in the problem: give jerk=")
        })?,
    };
    if !(dt.is_finite() && dt > 0.0) {
        return Err(PyValueError::new_err(format!(
            "dt = {dt} s: must be positive"
        )));
    }
    let prof = api::profile(p, jerks).map_err(|e| py_error(py, e))?;
    let summary = to_py_json(py, &hoistopt::report::profile_summary(&prof, &jerks))?;
    let samples = hoistopt::report::profile_samples(&prof, dt);
    for ((name, _), col) in hoistopt::report::PROFILE_COLUMNS.iter().zip(samples) {
        summary.set_item(*name, col.into_pyarray(py))?;
    }
    Ok(summary)
}

/// The rope catalogue (built-in, plus the problem's [[rope]] entries): a list of dicts in SI units.
#[pyfunction]
#[pyo3(signature = (problem=None))]
fn ropes<'py>(py: Python<'py>, problem: Option<&PyProblem>) -> PyResult<Bound<'py, PyAny>> {
    let cat = match problem {
        Some(p) => p.problem.catalogue.clone(),
        None => hoistopt::rope::builtin(),
    };
    let list: Vec<_> = cat.values().collect();
    let v = serde_json::to_value(list).map_err(runtime)?;
    to_py_json(py, &v)
}

/// The JSON Schema of the problem file, as a dict (`hoistopt schema`).
#[pyfunction]
fn schema(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    to_py_json(py, &hoistopt::problem::schema::json_schema())
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("ProblemError", py.get_type::<ProblemError_>())?;
    m.add("Cancelled", py.get_type::<Cancelled>())?;
    m.add_class::<PyProblem>()?;
    m.add_class::<CancelToken>()?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(solve, m)?)?;
    m.add_function(wrap_pyfunction!(profile, m)?)?;
    m.add_function(wrap_pyfunction!(ropes, m)?)?;
    m.add_function(wrap_pyfunction!(schema, m)?)?;
    let cols: Vec<(&str, usize)> = hoistopt::report::SERIES_COLUMNS
        .iter()
        .map(|c| (c.name, c.decimals))
        .collect();
    m.add("SERIES_COLUMNS", cols)?;
    m.add("__version__", hoistopt::report::TOOL_VERSION)?;
    Ok(())
}
