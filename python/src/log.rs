//! `furuta.Log`: rig logs read from CSV and MAT-files with the format options of `furuta
//! identify`, or assembled from arrays, by the identifier's own readers.

use furuta_ident::RigLog;
use furuta_ident::log::{AngleUnit, Column, Delimiter, LogFormat, LogRead, MatSelection, TauActs, TimeBase};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::PathBuf;

/// A rig log in SI units: time t [s], the input u held on [t_k, t_k+1) (the torque τ [N·m] of
/// a torque log, the voltage [V] or the current command [A] of a drive log), the logged motor
/// current [A] if any, the arm angle θ0 [rad] and the pendulum angle θ1 [rad] (0 upright, rest
/// at ±π). A log with gaps in time holds its pieces, each fitted with its own initial state.
#[pyclass(module = "furuta", frozen)]
#[derive(Clone)]
pub struct Log {
    /// The pieces, in time order.
    pub logs: Vec<RigLog>,
    /// What the reader did that changes the data (angles unwrapped, gaps split, …).
    pub notes: Vec<String>,
}

/// The format options the command line's `identify` takes, by their names with `_` for `-`.
const OPTIONS: &[&str] = &[
    "time_column",
    "tau_column",
    "voltage_column",
    "current_column",
    "theta0_column",
    "theta1_column",
    "time_scale",
    "tau_scale",
    "voltage_scale",
    "current_scale",
    "sample_period",
    "no_header",
    "delimiter",
    "tau_acts",
    "lines0",
    "lines1",
    "counts0",
    "counts1",
    "degrees",
    "reverse_theta0",
    "reverse_theta1",
    "theta1_zero_hanging",
    "arm_locked",
    "jitter",
    "start",
    "stop",
    "mat",
];

/// The log format of the options `format` (the command line's `--time-column` … as
/// `time_column=` …) and the MAT-file selection (`mat="t=time,tau=u(1,:)"`), if given.
pub fn log_format(format: Option<&Bound<'_, PyDict>>) -> PyResult<(LogFormat, Option<MatSelection>)> {
    let mut f = LogFormat::default();
    let mut mat = None;
    let Some(format) = format else { return Ok((f, mat)) };
    for key in format.keys() {
        let key: String = key.extract()?;
        if !OPTIONS.contains(&key.as_str()) {
            return Err(PyTypeError::new_err(format!(
                "unknown format option `{key}`; the options are {}",
                OPTIONS.join(", ")
            )));
        }
    }
    let get = |name: &str| format.get_item(name).ok().flatten().filter(|v| !v.is_none());
    let column = |name: &str, default: &str| -> PyResult<Column> {
        Ok(match get(name) {
            None => Column::name(default),
            Some(v) => match v.extract::<usize>() {
                Ok(i) => Column::Index(i),
                Err(_) => Column::Name(v.extract::<String>()?),
            },
        })
    };
    let number = |name: &str, default: f64| -> PyResult<f64> { get(name).map_or(Ok(default), |v| v.extract()) };
    let flag = |name: &str| -> PyResult<bool> { get(name).map_or(Ok(false), |v| v.is_truthy()) };
    let lines = |name: &str| -> PyResult<Option<u32>> { get(name).map(|v| v.extract()).transpose() };
    let degrees = flag("degrees")?;
    let unit = |l: Option<u32>, c: Option<u32>| match (l, c) {
        (Some(lines), _) => AngleUnit::Lines { lines },
        (None, Some(per_rev)) => AngleUnit::Counts { per_rev },
        (None, None) if degrees => AngleUnit::Degrees,
        (None, None) => AngleUnit::Radians,
    };
    f.header = !flag("no_header")?;
    if let Some(d) = get("delimiter") {
        let d: String = d.extract()?;
        f.delimiter = match d.as_str() {
            "," => Delimiter::Byte(b','),
            ";" => Delimiter::Byte(b';'),
            "tab" | "\t" => Delimiter::Byte(b'\t'),
            "space" | " " | "whitespace" => Delimiter::Whitespace,
            other => return Err(PyValueError::new_err(format!("delimiter: `{other}` is not , ; tab or space"))),
        };
    }
    f.time = match get("sample_period") {
        Some(p) => TimeBase::Period { period: p.extract()? },
        None => TimeBase::Column { column: column("time_column", "t")?, scale: number("time_scale", 1.0)? },
    };
    f.tau = column("tau_column", "tau")?;
    f.tau_scale = number("tau_scale", 1.0)?;
    f.voltage = get("voltage_column").map(|_| column("voltage_column", "")).transpose()?;
    f.voltage_scale = number("voltage_scale", 1.0)?;
    f.current = get("current_column").map(|_| column("current_column", "")).transpose()?;
    f.current_scale = number("current_scale", 1.0)?;
    f.tau_acts = match get("tau_acts").map(|v| v.extract::<String>()).transpose()?.as_deref() {
        None | Some("after") => TauActs::After,
        Some("before") => TauActs::Before,
        Some(other) => {
            return Err(PyValueError::new_err(format!("tau_acts: `{other}` is not \"after\" or \"before\"")));
        }
    };
    f.theta0 = column("theta0_column", "theta0")?;
    f.theta1 = column("theta1_column", "theta1")?;
    f.angle0 = unit(lines("lines0")?, lines("counts0")?);
    f.angle1 = unit(lines("lines1")?, lines("counts1")?);
    f.theta0_reversed = flag("reverse_theta0")?;
    f.theta1_reversed = flag("reverse_theta1")?;
    f.theta1_hanging_zero = flag("theta1_zero_hanging")?;
    f.arm_locked = flag("arm_locked")?;
    f.jitter_tolerance = number("jitter", f.jitter_tolerance)?;
    f.start = get("start").map(|v| v.extract()).transpose()?;
    f.stop = get("stop").map(|v| v.extract()).transpose()?;
    if let Some(m) = get("mat") {
        let text: String = m.extract()?;
        mat = Some(MatSelection::parse(&text).map_err(|e| match e {
            furuta_ident::IdentError::InvalidOption { message, .. } => PyValueError::new_err(format!("mat: {message}")),
            other => crate::errors::ident_error(other),
        })?);
    }
    Ok((f, mat))
}

impl Log {
    /// The log of what a reader read.
    fn of(read: LogRead) -> Self {
        Log { logs: read.logs, notes: read.notes }
    }

    /// The single piece, or `ValueError` for a log read in pieces.
    fn piece(&self) -> PyResult<&RigLog> {
        match self.logs.as_slice() {
            [one] => Ok(one),
            more => Err(PyValueError::new_err(format!(
                "the log is in {} pieces (gaps in time): take one with log.pieces[i]",
                more.len()
            ))),
        }
    }
}

/// The channels a log has, by their keyword names.
const CHANNELS: [&str; 6] = ["tau", "voltage", "current_command", "current", "theta0", "theta1"];

/// `values` as a contiguous float64 numpy array (no copy where it already is one).
fn float_array<'py>(name: &str, values: &Bound<'py, PyAny>) -> PyResult<PyReadonlyArray1<'py, f64>> {
    let np = values.py().import("numpy")?;
    let kwargs = PyDict::new(values.py());
    kwargs.set_item("dtype", "float64")?;
    let a = np
        .call_method("ascontiguousarray", (values,), Some(&kwargs))
        .map_err(|e| PyValueError::new_err(format!("`{name}`: not an array of numbers ({e})")))?;
    let array = a
        .cast_into::<numpy::PyArray1<f64>>()
        .map_err(|_| PyValueError::new_err(format!("`{name}`: a one-dimensional array of one value per sample")))?;
    Ok(array.readonly())
}

/// Whether `x` is a table of named columns (a pandas DataFrame, a dict, a structured array).
fn is_table(x: &Bound<'_, PyAny>) -> PyResult<bool> {
    if x.is_instance_of::<PyDict>() || x.hasattr("columns")? {
        return Ok(true);
    }
    Ok(x.hasattr("dtype")? && !x.getattr("dtype")?.getattr("names")?.is_none())
}

/// The column names of the table `x`.
fn table_names(x: &Bound<'_, PyAny>) -> PyResult<Vec<String>> {
    if x.hasattr("columns")? {
        return x.getattr("columns")?.try_iter()?.map(|c| c?.str()?.extract()).collect();
    }
    if x.is_instance_of::<PyDict>() {
        return x.cast::<PyDict>()?.keys().iter().map(|k| k.extract()).collect();
    }
    x.getattr("dtype")?.getattr("names")?.extract()
}

#[pymethods]
impl Log {
    /// `Log(t, tau=…, theta0=…, theta1=…)` from arrays (numpy arrays, lists, pandas Series):
    /// time t [s], the input held on [t_k, t_k+1) (`tau` [N·m], or `voltage` [V] or
    /// `current_command` [A], with an optional logged `current` [A]), the arm angle θ0 and the
    /// pendulum angle θ1 [rad]; `Log(frame)` reads a pandas DataFrame's (or a dict's, a
    /// structured array's) columns by name (`t` or `time`; `tau_column=` … rename them). The
    /// format options of `furuta identify` apply as keywords (`tau_acts="before"` for FMPy's
    /// results, `lines0=500` for raw counts, `degrees=True`, `arm_locked=True`, …).
    #[new]
    #[pyo3(signature = (t=None, source="arrays", **kwargs))]
    fn new<'py>(
        py: Python<'py>,
        t: Option<&Bound<'py, PyAny>>,
        source: &str,
        kwargs: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Self> {
        let py_kwargs = match kwargs {
            Some(k) => k.copy()?,
            None => PyDict::new(py),
        };
        let mut channels: Vec<(String, Bound<'py, PyAny>)> = Vec::new();
        for name in CHANNELS {
            if let Some(v) = py_kwargs.get_item(name)? {
                py_kwargs.del_item(name)?;
                if !v.is_none() {
                    channels.push((name.to_string(), v));
                }
            }
        }
        let mut time = t.cloned();
        if let Some(table) = t.filter(|t| channels.is_empty() && is_table(t).unwrap_or(false)) {
            let names = table_names(table)?;
            let pop = |key: &str| -> PyResult<Option<String>> {
                let v = py_kwargs.get_item(key)?;
                py_kwargs.del_item(key).ok();
                v.filter(|v| !v.is_none()).map(|v| v.extract()).transpose()
            };
            let t_name = pop("time_column")?
                .or_else(|| ["t", "time"].iter().find(|n| names.iter().any(|m| m == *n)).map(|n| n.to_string()));
            time = match t_name {
                Some(n) if names.contains(&n) => Some(table.get_item(n)?),
                _ => None,
            };
            for name in CHANNELS {
                let column = pop(&format!("{name}_column"))?.unwrap_or_else(|| name.to_string());
                if names.contains(&column) {
                    channels.push((name.to_string(), table.get_item(column)?));
                }
            }
            let locked = py_kwargs.get_item("arm_locked")?.is_some_and(|v| v.is_truthy().unwrap_or(false));
            if locked {
                channels.retain(|(n, _)| n == "theta1");
            }
        }
        let mut arrays = Vec::new();
        if let Some(t) = &time {
            arrays.push(("t".to_string(), float_array("t", t)?));
        }
        for (name, v) in &channels {
            arrays.push((name.clone(), float_array(name, v)?));
        }
        Log::_from_arrays(source, arrays, Some(&py_kwargs))
    }

    /// Reads the log at `path`: a CSV file, or a MAT-file (`*.mat`, or any file with `mat=`).
    #[staticmethod]
    #[pyo3(signature = (path, **format))]
    fn read(py: Python<'_>, path: PathBuf, format: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let (f, mat) = log_format(format)?;
        let read =
            py.detach(|| match mat.or_else(|| furuta_ident::log::is_mat_path(&path).then(MatSelection::default)) {
                Some(selection) => furuta_ident::log::read_mat_logs(&path, &f, &selection),
                None => furuta_ident::log::read_logs(&path, &f),
            });
        read.map(Log::of).map_err(crate::errors::ident_error)
    }

    /// The log of the float64 arrays `channels` (name, array) named `source`, in the format's
    /// units (the Python `Log(t, tau=…, …)` calls this).
    #[staticmethod]
    #[pyo3(signature = (source, channels, **format))]
    fn _from_arrays(
        source: &str,
        channels: Vec<(String, PyReadonlyArray1<'_, f64>)>,
        format: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let (f, _) = log_format(format)?;
        let slices: Vec<(&str, &[f64])> =
            channels.iter().map(|(n, a)| Ok((n.as_str(), a.as_slice()?))).collect::<PyResult<_>>()?;
        furuta_ident::log::from_arrays(source, &f, &slices).map(Log::of).map_err(crate::errors::ident_error)
    }

    /// The pieces between gaps in time, each a Log of its own.
    #[getter]
    fn pieces(&self) -> Vec<Log> {
        self.logs.iter().map(|l| Log { logs: vec![l.clone()], notes: Vec::new() }).collect()
    }

    /// What the reader did that changes the data: angles unwrapped, the log split at gaps.
    #[getter]
    fn notes(&self) -> Vec<String> {
        self.notes.clone()
    }

    /// Where the log came from (its file, or the `source` given).
    #[getter]
    fn source(&self) -> PyResult<String> {
        Ok(self.piece()?.source.clone())
    }

    /// The drive whose input `u` is: `"torque"`, `"voltage"` or `"current"`.
    #[getter]
    fn drive(&self) -> PyResult<&'static str> {
        Ok(self.piece()?.drive.name())
    }

    /// Sample period h [s].
    #[getter]
    fn dt(&self) -> PyResult<f64> {
        Ok(self.piece()?.dt)
    }

    /// Sample times [s] (a read-only view of the log's own storage, as are the other arrays).
    #[getter]
    fn t<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        view(slf, &slf.get().piece()?.t)
    }

    /// The input held on [t_k, t_k+1): τ [N·m], voltage [V] or current command [A].
    #[getter]
    fn u<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        view(slf, &slf.get().piece()?.tau)
    }

    /// The logged motor current [A], or None.
    #[getter]
    fn current<'py>(slf: &Bound<'py, Self>) -> PyResult<Option<Bound<'py, PyArray1<f64>>>> {
        slf.get().piece()?.current.as_deref().map(|i| view(slf, i)).transpose()
    }

    /// Arm angle θ0 [rad].
    #[getter]
    fn theta0<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        view(slf, &slf.get().piece()?.theta0)
    }

    /// Pendulum angle θ1 [rad], 0 upright.
    #[getter]
    fn theta1<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        view(slf, &slf.get().piece()?.theta1)
    }

    /// Writes the log as CSV in the project's format (`t,tau,theta0,theta1`).
    fn to_csv(&self, path: PathBuf) -> PyResult<()> {
        self.piece()?.write_csv(&path).map_err(crate::errors::ident_error)
    }

    fn __len__(&self) -> usize {
        self.logs.iter().map(RigLog::len).sum()
    }

    fn __repr__(&self) -> String {
        let names: Vec<String> =
            self.logs.iter().map(|l| format!("{} ({} samples, {} s)", l.source, l.len(), l.duration())).collect();
        format!("Log({})", names.join(", "))
    }
}

/// A read-only numpy array of `values` without a copy: a view of the storage of `owner`, which
/// it keeps alive as its base.
fn view<'py>(owner: &Bound<'py, Log>, values: &[f64]) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let values = numpy::ndarray::ArrayView1::from(values);
    // SAFETY: `values` are a log's of `owner`, a frozen Log whose logs are never changed or
    // dropped while it lives; the array holds a reference to `owner` as its base, and it is made
    // read-only before Python sees it, so nothing writes through it.
    let array = unsafe { PyArray1::borrow_from_array(&values, owner.clone().into_any()) };
    let flags = PyDict::new(owner.py());
    flags.set_item("write", false)?;
    array.call_method("setflags", (), Some(&flags))?;
    Ok(array)
}

/// The logs of `logs`: one Log, or a list of them, their pieces in order.
pub fn logs_of(logs: &Bound<'_, PyAny>) -> PyResult<Vec<RigLog>> {
    if let Ok(log) = logs.cast::<Log>() {
        return Ok(log.get().logs.clone());
    }
    let list = logs.cast::<PyList>().map_err(|_| PyTypeError::new_err("logs: a furuta.Log or a list of them"))?;
    let mut all = Vec::new();
    for item in list.iter() {
        let log = item.cast::<Log>().map_err(|_| PyTypeError::new_err("logs: a furuta.Log or a list of them"))?;
        all.extend(log.get().logs.iter().cloned());
    }
    Ok(all)
}
