//! `furuta.Rig`: a rig's parameter file (the model's parameters, the drive, the encoders and
//! the logger's delays), read and checked by the model crate exactly as `--params FILE` is.

use furuta_model::{DRIVE_PARAMETERS, DriveKind, PARAMETERS, ParameterFile, Parameters};
use pyo3::exceptions::{PyKeyError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use std::path::PathBuf;

/// A rig: the model's parameters (SI units: I0 [kg·m²], L0 [m], m1 [kg], l1 [m], J1 [kg·m²],
/// b0 [N·m·s/rad], fc0 [N·m], b1 [N·m·s/rad], fc1 [N·m], g [m/s²], eps [1] …), its drive
/// (`"torque"`, `"voltage"` or `"current"` with km [N·m/A], Rm [Ω], …), its encoders' lines
/// (cpr0, cpr1) and its logger's delays, as a parameter file holds them.
///
/// `Rig(**values)` takes a parameter file's keys (`Rig(m1=0.038, drive="voltage", km=0.042,
/// Rm=8.4, v_max=10)`); the others are Table I's. `Rig.from_toml(path)` reads a file.
#[pyclass(module = "furuta", frozen)]
#[derive(Clone)]
pub struct Rig {
    /// The file's contents.
    pub file: ParameterFile,
    /// Where it came from (a path, `Table I`, `values`, `fit`), for messages and reprs.
    pub source: String,
}

impl Rig {
    /// Reads the parameter file at `path`.
    pub fn from_toml_path(path: PathBuf) -> PyResult<Self> {
        let text = crate::errors::read_text(&path)?;
        Rig::parse(&text, &path.display().to_string())
    }

    /// Reads the text of a parameter file (drives with a current state allowed, as the FMU and
    /// the simulator take them), naming `source` in errors.
    pub fn parse(text: &str, source: &str) -> PyResult<Self> {
        let file = ParameterFile::with_current_from_toml_str(text)
            .map_err(|e| pyo3::exceptions::PyValueError::new_err(format!("{source}: {e}")))?;
        Ok(Rig { file, source: source.to_string() })
    }
}

#[pymethods]
impl Rig {
    #[new]
    #[pyo3(signature = (**values))]
    fn new(values: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut text = String::new();
        if let Some(values) = values {
            for (key, value) in values.iter() {
                let key: String = key.extract()?;
                if let Ok(s) = value.cast::<PyString>() {
                    text.push_str(&format!("{key} = {:?}\n", s.to_cow()?));
                } else if let Ok(i) = value.extract::<i64>() {
                    text.push_str(&format!("{key} = {i}\n"));
                } else if let Ok(v) = value.extract::<f64>() {
                    if !v.is_finite() {
                        return Err(pyo3::exceptions::PyValueError::new_err(format!("{key} = {v} is not finite")));
                    }
                    text.push_str(&format!("{key} = {v:e}\n"));
                } else {
                    return Err(PyTypeError::new_err(format!("{key}: a number or a drive's name, not {value}")));
                }
            }
        }
        Rig::parse(&text, "Rig()")
    }

    /// Table I of the paper with the torque drive.
    #[staticmethod]
    fn table1() -> Self {
        Rig { file: Parameters::default().into(), source: "Table I".into() }
    }

    /// Reads the parameter file at `path` (TOML, as `--params` reads it).
    #[staticmethod]
    fn from_toml(path: PathBuf) -> PyResult<Self> {
        Rig::from_toml_path(path)
    }

    /// Reads a parameter file's text.
    #[staticmethod]
    fn from_toml_str(text: &str) -> PyResult<Self> {
        Rig::parse(text, "the text")
    }

    /// The parameter file's text, which `Rig.from_toml` reads back.
    fn to_toml(&self) -> String {
        self.file.to_toml_string()
    }

    /// Writes the parameter file to `path`.
    fn write(&self, path: PathBuf) -> PyResult<()> {
        crate::errors::write_file(&path, self.file.to_toml_string().as_bytes())
    }

    /// The drive: `"torque"`, `"voltage"` or `"current"`.
    #[getter]
    fn drive(&self) -> &'static str {
        self.file.drive.kind.name()
    }

    /// Encoder lines per revolution (arm, pendulum), None where the file gives none.
    #[getter]
    fn cpr(&self) -> (Option<i32>, Option<i32>) {
        (self.file.cpr[0], self.file.cpr[1])
    }

    /// The model's parameters and the drive's (those the drive uses), name → value [SI].
    #[getter]
    fn values<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (info, v) in PARAMETERS.iter().zip(self.file.parameters.to_array()) {
            d.set_item(info.name, v)?;
        }
        let kind = self.file.drive.kind;
        for (info, v) in DRIVE_PARAMETERS.iter().zip(self.file.drive.parameters.to_array()) {
            if kind != DriveKind::Torque && info.drives.contains(&kind) {
                d.set_item(info.name, v)?;
            }
        }
        Ok(d)
    }

    /// Each parameter's unit, name → unit (FMI spelling: `kg.m2`, `N.m.s/rad`, …).
    #[staticmethod]
    fn units<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for info in PARAMETERS.iter() {
            d.set_item(info.name, info.unit)?;
        }
        for info in DRIVE_PARAMETERS.iter() {
            d.set_item(info.name, info.unit)?;
        }
        Ok(d)
    }

    fn __getitem__(&self, py: Python<'_>, name: &str) -> PyResult<f64> {
        self.values(py)?
            .get_item(name)?
            .ok_or_else(|| PyKeyError::new_err(format!("{name}: not a parameter of this rig")))?
            .extract()
    }

    fn __repr__(&self) -> String {
        let p = &self.file.parameters;
        format!(
            "Rig({}: {} drive, I0={:e}, J1={:e}, l1={:e}, b0={:e}, fc0={:e}, b1={:e}, fc1={:e})",
            self.source,
            self.file.drive.kind.name(),
            p.i0,
            p.j1,
            p.l1,
            p.b0,
            p.fc0,
            p.b1,
            p.fc1
        )
    }
}
