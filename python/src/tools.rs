//! `furuta.simulate`, `furuta.synth`, `furuta.validate` and `furuta.linearize`: the model's
//! simulator and linearisation and the identifier's synthesizer and validation, with the
//! command line's defaults.

use crate::fit::Fit;
use crate::log::{Log, logs_of};
use crate::rig::Rig;
use furuta_model::{
    Coulomb, DriveKind, Excitation, Linearization, Tolerances, simulate_with_current, simulate_with_drive,
};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// The rig of `rig`: a Rig, a Fit (its parameter file), or the path of a parameter file.
pub fn rig_of(rig: &Bound<'_, PyAny>) -> PyResult<Rig> {
    if let Ok(r) = rig.cast::<Rig>() {
        return Ok(r.get().clone());
    }
    if let Ok(f) = rig.cast::<Fit>() {
        return Rig::parse(&furuta_ident::report::parameter_file(&f.get().fit), "the fit");
    }
    match rig.extract::<PathBuf>() {
        Ok(path) => Rig::from_toml_path(path),
        Err(_) => Err(PyTypeError::new_err("rig: a furuta.Rig, a furuta.Fit or a parameter file's path")),
    }
}

/// A matrix as a numpy array.
fn matrix<'py>(py: Python<'py>, m: &nalgebra::DMatrix<f64>) -> Bound<'py, PyAny> {
    Array2::from_shape_fn(m.shape(), |(i, j)| m[(i, j)]).into_pyarray(py).into_any()
}

/// Simulates `rig` with the input `u` (τ [N·m], or a drive rig's voltage [V] or current
/// command [A]) held on [t_k, t_k+1) over the uniform grid `t` [s] from t = 0, from `x0` (θ0
/// [rad], θ̇0 [rad/s], θ1 [rad], θ̇1 [rad/s]; default hanging at rest). Returns a dict of
/// arrays: t, u, theta0, omega0, theta1, omega1 (and current [A] for a drive with a current
/// state).
#[pyfunction]
#[pyo3(signature = (rig, t, u, x0=None, tolerance=1e-8))]
pub fn simulate<'py>(
    py: Python<'py>,
    rig: &Bound<'py, PyAny>,
    t: PyReadonlyArray1<'py, f64>,
    u: PyReadonlyArray1<'py, f64>,
    x0: Option<[f64; 4]>,
    tolerance: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let rig = rig_of(rig)?;
    let (t, u) = (t.as_slice()?, u.as_slice()?);
    if t.len() != u.len() || t.len() < 2 {
        return Err(PyValueError::new_err(format!(
            "t has {} samples and u {}: give both, at least 2",
            t.len(),
            u.len()
        )));
    }
    if t[0] != 0.0 {
        return Err(PyValueError::new_err(format!("t starts at {} s: the simulation starts at t = 0", t[0])));
    }
    let n = t.len();
    let step = t[n - 1] / (n - 1) as f64;
    let input = Excitation::from_table(t.to_vec(), u.to_vec()).map_err(|e| PyValueError::new_err(format!("u: {e}")))?;
    let tol = Tolerances::uniform(tolerance).map_err(|e| PyValueError::new_err(format!("tolerance: {e}")))?;
    let x0 = x0.unwrap_or([0.0, 0.0, std::f64::consts::PI, 0.0]);
    let (p, drive) = (rig.file.parameters, rig.file.drive);
    let (trajectory, current) = py
        .detach(|| {
            if drive.has_current_state() {
                let i0 = drive.current(u[0], x0[1]).unwrap_or(0.0);
                let y0 = [x0[0], x0[1], x0[2], x0[3], i0];
                simulate_with_current(&p, &drive, y0, &input, t[n - 1], step, tol).map(|(tr, i)| (tr, Some(i)))
            } else {
                simulate_with_drive(&p, &drive, x0, &input, t[n - 1], step, tol).map(|tr| (tr, None))
            }
        })
        .map_err(crate::errors::model_error)?;
    let d = PyDict::new(py);
    let column = |j: usize| trajectory.x.iter().map(|x| x[j]).collect::<Vec<f64>>().into_pyarray(py);
    d.set_item("t", trajectory.t.clone().into_pyarray(py))?;
    d.set_item("u", trajectory.tau.clone().into_pyarray(py))?;
    for (j, name) in ["theta0", "omega0", "theta1", "omega1"].iter().enumerate() {
        d.set_item(*name, column(j))?;
    }
    if let Some(i) = current {
        d.set_item("current", i.into_pyarray(py))?;
    }
    Ok(d)
}

/// A synthetic log (`furuta synth`'s defaults: a 10 s, 1 kHz multisine of 0.05 N·m RMS from
/// 0.2 to 4 Hz, ×4 encoders of 500 and 1024 lines, 1 mN·m torque noise). A drive rig's log
/// has the drive's command as its input (`amplitude` in V or A), with the logged motor current
/// [A] (`current=True`, white noise of σ `current_noise` [A]) and the logger's delays
/// `input_delay`, `current_delay` [samples].
/// `excitation` is "multisine", "pulse", "pulse-train", "chirp" or "none"; amplitude [N·m],
/// width [s], period [s], f_min and f_max [Hz], duration [s], rate [Hz]; lines0, lines1 the
/// encoders' lines (0: exact angles; default the rig's cpr0, cpr1, else 500 and 1024).
#[pyfunction]
#[pyo3(signature = (rig=None, duration=10.0, excitation="multisine", amplitude=0.05, width=0.2, period=2.0,
    f_min=0.2, f_max=4.0, rate=1000.0, lines0=None, lines1=None, torque_noise=1e-3, seed=1, current=false,
    current_noise=3e-3, input_delay=0, current_delay=0))]
#[allow(clippy::too_many_arguments)]
pub fn synth(
    py: Python<'_>,
    rig: Option<&Bound<'_, PyAny>>,
    duration: f64,
    excitation: &str,
    amplitude: f64,
    width: f64,
    period: f64,
    f_min: f64,
    f_max: f64,
    rate: f64,
    lines0: Option<u32>,
    lines1: Option<u32>,
    torque_noise: f64,
    seed: u64,
    current: bool,
    current_noise: f64,
    input_delay: usize,
    current_delay: usize,
) -> PyResult<Log> {
    let rig = rig
        .map(rig_of)
        .transpose()?
        .unwrap_or_else(|| Rig { file: furuta_model::Parameters::default().into(), source: "Table I".into() });
    let (parameters, drive) = (rig.file.parameters, rig.file.drive);
    if drive.kind == DriveKind::Torque && (current || input_delay > 0 || current_delay > 0) {
        return Err(PyValueError::new_err(
            "current, input_delay and current_delay are a drive log's: give a rig with drive = \"current\" or \"voltage\"",
        ));
    }
    let excitation = match excitation {
        "none" => Excitation::Zero,
        "pulse" => Excitation::Pulse(furuta_model::Pulse { amplitude, start: 0.0, duration: width }),
        "pulse-train" => Excitation::PulseTrain { amplitude, period, width },
        "chirp" => Excitation::Chirp { amplitude, f0: f_min, f1: f_max, duration: period },
        "multisine" => Excitation::Multisine { rms: amplitude, f_min, f_max, count: 20 },
        other => {
            return Err(PyValueError::new_err(format!(
                "excitation: `{other}` is not multisine, pulse, pulse-train, chirp or none"
            )));
        }
    };
    // Encoder lines: given (0 for exact angles), else the rig's cpr0/cpr1, else 500 and 1024.
    let lines = |given: Option<u32>, j: usize, default: u32| {
        let file = rig.file.cpr[j].and_then(|c| u32::try_from(c).ok());
        Some(given.or(file).unwrap_or(default)).filter(|&n| n > 0)
    };
    let settings = furuta_ident::synth::SynthSettings {
        parameters,
        excitation,
        duration,
        sample_rate: rate,
        cpr0: lines(lines0, 0, 500),
        cpr1: lines(lines1, 1, 1024),
        torque_noise,
        seed,
        ..Default::default()
    }
    // Each encoder's phase drawn from the seed, as `furuta synth` draws it.
    .with_drawn_encoder_phases(seed);
    if drive.kind == DriveKind::Torque {
        let log = py.detach(|| furuta_ident::synth::synthesize(&settings)).map_err(crate::errors::ident_error)?;
        return Ok(Log { logs: vec![log], notes: Vec::new() });
    }
    let d = furuta_ident::synth::DriveSynthSettings {
        drive,
        log_current: current,
        current_noise,
        input_delay,
        current_delay,
    };
    let log = py.detach(|| furuta_ident::synth::synthesize_drive(&settings, &d)).map_err(crate::errors::ident_error)?;
    // Read as `furuta identify` reads the CSV that `furuta synth` writes of it.
    let mut channels: Vec<(&str, &[f64])> =
        vec![("t", &log.t), (drive.kind.input_name(), &log.u), ("theta0", &log.theta0), ("theta1", &log.theta1)];
    if let Some(i) = &log.current {
        channels.push(("current", i));
    }
    let read = furuta_ident::log::from_arrays("synthetic", &furuta_ident::log::LogFormat::default(), &channels)
        .map_err(crate::errors::ident_error)?;
    Ok(Log { logs: read.logs, notes: read.notes })
}

/// How well `rig`'s parameters predict `logs` they were not fitted on (`furuta validate`):
/// the report as `--json` writes it, as a dictionary.
#[pyfunction]
pub fn validate<'py>(
    py: Python<'py>,
    logs: &Bound<'py, PyAny>,
    rig: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let mut logs = logs_of(logs)?;
    let file = rig_of(rig)?.file;
    furuta_ident::pipeline::with_file_encoders(&file, &mut logs);
    let delays = file.delays.is_given().then(|| furuta_ident::drive_fit::Delays::from(file.delays));
    let settings = furuta_ident::oe::OutputErrorSettings::default();
    let v = py
        .detach(|| furuta_ident::validate::validate_driven(&logs, &file.parameters, &file.drive, delays, &settings))
        .map_err(crate::errors::ident_error)?;
    py.import("json")?.call_method1("loads", (furuta_ident::validate::json(&v),))
}

/// The model linearized at `at` ("upright", "hanging", or a state θ0 [rad], θ̇0 [rad/s], θ1
/// [rad], θ̇1 [rad/s]) and the input `u` (N·m, V or A): a dict of numpy arrays A, B, C, D (and
/// the state linearized at, x). `coulomb_slope` keeps the Coulomb friction's slope in A.
#[pyfunction]
#[pyo3(signature = (rig=None, at=None, u=0.0, coulomb_slope=false))]
pub fn linearize<'py>(
    py: Python<'py>,
    rig: Option<&Bound<'py, PyAny>>,
    at: Option<&Bound<'py, PyAny>>,
    u: f64,
    coulomb_slope: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let file = rig.map(rig_of).transpose()?.map_or_else(|| furuta_model::Parameters::default().into(), |r| r.file);
    let x: [f64; 4] = match at {
        None => [0.0; 4],
        Some(a) => match a.extract::<String>() {
            Ok(s) if s == "upright" => [0.0; 4],
            Ok(s) if s == "hanging" => [0.0, 0.0, std::f64::consts::PI, 0.0],
            Ok(s) => return Err(PyValueError::new_err(format!("at: `{s}` is not upright, hanging or a state"))),
            Err(_) => a.extract()?,
        },
    };
    let coulomb = if coulomb_slope { Coulomb::SlopeKept } else { Coulomb::SlopeDropped };
    let lin = Linearization::with_drive(&file.parameters, &file.drive, &x, u, coulomb);
    let d = PyDict::new(py);
    d.set_item("A", matrix(py, &lin.a))?;
    d.set_item("B", matrix(py, &lin.b))?;
    d.set_item("C", matrix(py, &lin.c))?;
    d.set_item("D", matrix(py, &lin.d))?;
    d.set_item("x", PyArray1::from_slice(py, &lin.x))?;
    Ok(d)
}
