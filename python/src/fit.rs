//! `furuta.identify` and `furuta.Fit`: the identifier's pipeline with the command line's
//! settings and defaults, its report as a dictionary (the JSON report's keys), a parameter file.

use crate::log::logs_of;
use crate::rig::Rig;
use furuta_ident::pipeline::{IdentifySettings, apply_rig_file, identify as run_identify, rig_record};
use furuta_ident::{FitStatus, Method, report};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::mpsc;
use std::time::Duration;

/// A fit: the identified parameters with their standard errors, the correlations, the noise,
/// the delays, the status and the notes, as `furuta identify` reports them.
#[pyclass(module = "furuta", frozen)]
pub struct Fit {
    /// The identifier's fit.
    pub fit: furuta_ident::Fit,
}

impl Fit {
    /// Whether the fit determines the parameters (the command line writes `--params-out` only then).
    fn determined(&self) -> bool {
        !matches!(
            self.fit.status,
            FitStatus::NotIdentifiable { .. } | FitStatus::PoorFit { .. } | FitStatus::IterationLimit
        )
    }
}

/// A parsed JSON text as Python objects.
fn json<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

#[pymethods]
impl Fit {
    /// `"converged"`, `"iteration_limit"`, `"not_identifiable"` or `"poor_fit"`.
    #[getter]
    fn status(&self) -> &'static str {
        self.fit.status.name()
    }

    /// The status in words, as the command line's report prints it.
    #[getter]
    fn status_line(&self) -> String {
        report::status_line(&self.fit.status)
    }

    /// Parameter name → {"value", "stderr", "fitted", "unit"} (value and stderr None where the
    /// fit gives none).
    #[getter]
    fn parameters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for e in &self.fit.estimates {
            let row = PyDict::new(py);
            row.set_item("value", e.value)?;
            row.set_item("stderr", e.stderr)?;
            row.set_item("fitted", e.fitted())?;
            row.set_item("unit", &e.unit)?;
            d.set_item(&e.name, row)?;
        }
        Ok(d)
    }

    /// The fitted parameters' correlation matrix (in the order of `correlation_names`).
    #[getter]
    fn correlation<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let c = &self.fit.correlation;
        let n = c.len();
        Array2::from_shape_fn((n, n), |(i, j)| c[i][j]).into_pyarray(py)
    }

    /// The names of the rows and columns of `correlation`.
    #[getter]
    fn correlation_names(&self) -> Vec<String> {
        self.fit.correlation_names.clone()
    }

    /// The noise estimate: {"process_torque_std" [N·m], "theta0" [rad], "theta1" [rad]}, or None.
    #[getter]
    fn noise<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(n) = &self.fit.noise else { return Ok(None) };
        let d = PyDict::new(py);
        d.set_item("process_torque_std", n.process_torque_std)?;
        d.set_item("theta0", n.theta0)?;
        d.set_item("theta1", n.theta1)?;
        Ok(Some(d))
    }

    /// The logs' delays [samples]: {"tau", "tau_estimated"} for torque logs, {"input",
    /// "current", "estimated"} for drive logs.
    #[getter]
    fn delays<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        if let Some(t) = &self.fit.tau_delay {
            d.set_item("tau", t.samples)?;
            d.set_item("tau_estimated", t.estimated)?;
        }
        if let Some(r) = &self.fit.drive {
            d.set_item("input", r.delays.input)?;
            d.set_item("current", r.delays.current)?;
            d.set_item("estimated", r.delays_estimated)?;
        }
        Ok(d)
    }

    /// The notes of the fit, as the command line prints them.
    #[getter]
    fn notes(&self) -> Vec<String> {
        self.fit.notes.clone()
    }

    /// The report as `furuta identify --json` writes it, as a dictionary.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json(py, &report::json(&self.fit))
    }

    /// The report's JSON text, byte for byte `furuta identify --json`'s.
    fn to_json(&self) -> String {
        report::json(&self.fit)
    }

    /// The result table as the command line prints it.
    fn table(&self) -> String {
        report::table(&self.fit)
    }

    /// The parameter file of the fit (`--params-out`'s text).
    fn to_toml(&self) -> String {
        report::parameter_file(&self.fit)
    }

    /// The fit as a rig (the parameter file's contents).
    fn rig(&self) -> PyResult<Rig> {
        Rig::parse(&report::parameter_file(&self.fit), "the fit")
    }

    /// Writes the parameter file to `path`, as `--params-out` does; a fit that determines no
    /// parameter (not identifiable, stopped at its iteration limit) raises ValueError.
    fn write_params(&self, path: PathBuf) -> PyResult<()> {
        if !self.determined() {
            return Err(PyValueError::new_err(format!(
                "not writing {}: the fit determines no parameter ({})",
                path.display(),
                report::status_line(&self.fit.status)
            )));
        }
        crate::errors::write_file(&path, report::parameter_file(&self.fit).as_bytes())
    }

    fn __repr__(&self) -> String {
        format!("Fit({}, {} logs)", self.fit.status.name(), self.fit.logs.len())
    }
}

/// Fits the rig's parameters to `logs` (a Log or a list): the command line's `identify`.
#[pyfunction]
#[pyo3(signature = (logs, params=None, known=None, fix=None, free=None, method="oe", tau_delay=None,
    horizons=None, process_noise=None, max_iterations=100, theta1_offset=None, terms=None))]
#[allow(clippy::too_many_arguments)]
pub fn identify(
    py: Python<'_>,
    logs: &Bound<'_, PyAny>,
    params: Option<&Bound<'_, PyAny>>,
    known: Option<&Bound<'_, PyDict>>,
    fix: Option<Vec<String>>,
    free: Option<Vec<String>>,
    method: &str,
    tau_delay: Option<i32>,
    horizons: Option<Vec<f64>>,
    process_noise: Option<f64>,
    max_iterations: u64,
    theta1_offset: Option<&Bound<'_, PyAny>>,
    terms: Option<Vec<String>>,
) -> PyResult<Py<Fit>> {
    let mut logs = logs_of(logs)?;
    let file = match params {
        None => None,
        Some(p) => Some(match p.cast::<Rig>() {
            Ok(rig) => rig.get().file,
            Err(_) => Rig::from_toml_path(p.extract()?)?.file,
        }),
    };
    let bad = |m: String| PyValueError::new_err(m);
    let method =
        Method::from_name(method).ok_or_else(|| bad(format!("method: `{method}` is not one of ls, consistent, oe")))?;
    let mut settings = IdentifySettings {
        method,
        known: file.map(|f| f.parameters).unwrap_or_default(),
        drive: file.map_or(furuta_model::Drive::TORQUE, |f| f.drive),
        ..IdentifySettings::default()
    };
    if let Some(d) = tau_delay {
        if !furuta_ident::pipeline::TAU_DELAYS.contains(&d) {
            return Err(bad(format!("tau_delay: {d} is not a whole number of samples from −1 to 3")));
        }
        settings.tau_delay = Some(d);
    }
    if let Some(known) = known {
        for (name, value) in known.iter() {
            let (name, value): (String, f64) = (name.extract()?, value.extract()?);
            if let Some(id) = furuta_model::DriveParameterId::from_name(&name) {
                settings.drive.parameters[id] = value;
                settings.drive.validate_with_current().map_err(|e| bad(format!("known {name}={value}: {e}")))?;
                settings.drive_known.push(id);
                continue;
            }
            settings.known.set(&name, value).map_err(|e| bad(format!("known: {e}")))?;
            settings.mask.set(parameter_id(&name, "known")?, false);
        }
    }
    for (names, is_free, option) in [(free.unwrap_or_default(), true, "free"), (fix.unwrap_or_default(), false, "fix")]
    {
        for name in names {
            if let Some(id) = furuta_model::DriveParameterId::from_name(&name) {
                if is_free {
                    return Err(bad(format!(
                        "{option} {name}: the drive's parameters are fitted where the logs determine them"
                    )));
                }
                settings.drive_known.push(id);
                continue;
            }
            settings.mask.set(parameter_id(&name, option)?, is_free);
        }
    }
    if let Some(h) = horizons {
        settings.output_error.horizons = h;
    }
    if let Some(q) = process_noise {
        settings.output_error.process_noise = furuta_ident::oe::ProcessNoise::TorqueStd(q);
    }
    if let Some(mode) = theta1_offset {
        settings.theta1_offset = match mode.extract::<f64>() {
            Ok(v) => furuta_ident::Theta1OffsetMode::Given(v),
            Err(_) => mode.extract::<String>()?.parse().map_err(|e: String| bad(format!("theta1_offset: {e}")))?,
        };
    }
    settings.output_error.max_iterations = max_iterations;
    if let Some(terms) = terms {
        settings.terms =
            furuta_ident::terms::Terms::parse(&terms.join(",")).map_err(|e| bad(format!("terms: {e}")))?;
    }
    let rig = rig_record(file.as_ref(), &logs);
    if let Some(f) = &file {
        apply_rig_file(f, &mut logs, &mut settings);
    }
    for log in &logs {
        furuta_ident::drive_fit::check_drive_units(log, &settings.drive).map_err(crate::errors::ident_error)?;
    }
    // The fit runs on a thread of its own, the GIL released; Ctrl-C (a KeyboardInterrupt) is
    // checked ten times a second and returns at once (the abandoned fit ends on its own).
    let (send, receive) = mpsc::channel();
    std::thread::spawn(move || {
        let result = run_identify(&logs, &settings, &mut |_| {});
        let _ = send.send(result);
    });
    let mut receive = receive;
    let result = loop {
        let (back, outcome) = py.detach(move || {
            let outcome = receive.recv_timeout(Duration::from_millis(100));
            (receive, outcome)
        });
        receive = back;
        match outcome {
            Ok(result) => break result,
            Err(mpsc::RecvTimeoutError::Timeout) => {
                // A KeyboardInterrupt, or what another signal's handler raised.
                py.check_signals()?;
            }
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                return Err(pyo3::exceptions::PyRuntimeError::new_err("the fit's thread ended without a result"));
            }
        }
    };
    let mut fit = result.map_err(crate::errors::ident_error)?;
    fit.rig = rig;
    let poor = matches!(fit.status, FitStatus::PoorFit { .. });
    let line = report::status_line(&fit.status);
    let fit = Py::new(py, Fit { fit })?;
    if poor {
        let err = crate::errors::PoorFit::new_err(line);
        err.value(py).setattr("fit", fit.clone_ref(py))?;
        return Err(err);
    }
    Ok(fit)
}

/// The model parameter `name`, or `ValueError` naming `option` and the known names.
fn parameter_id(name: &str, option: &str) -> PyResult<furuta_model::ParameterId> {
    furuta_model::ParameterId::from_name(name).ok_or_else(|| {
        let known: Vec<&str> = furuta_model::ParameterId::ALL.iter().map(|id| id.name()).collect();
        PyValueError::new_err(format!("{option}: unknown parameter `{name}` (known: {})", known.join(", ")))
    })
}
