//! `furuta.design`: the excitation that identifies chosen parameters of a rig best within its
//! limits (the identifier's `design`, with `furuta design`'s defaults), as arrays and the
//! predicted errors of its report.

use furuta_ident::IdentError;
use furuta_ident::design::{Criterion, DEFAULT_FREE, DesignPoint, DesignSettings, Limits, SignalKind, design as run};
use furuta_model::DriveKind;
use numpy::IntoPyArray;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Designs the input of an identification experiment for `rig` (a Rig, a Fit or a parameter
/// file's path; Table I without one): `duration` [s] at `rate` [Hz], within `max_torque` [N·m]
/// (a torque rig; default 0.1) or `max_command` [V or A] (a drive rig; default its v_max or
/// i_max), `max_arm_speed` [rad/s], `arm_range` (min, max) [rad], for the `target` parameters
/// ("b1,fc1", or "all") by the D or A `criterion`, as a "multisine" or "steps" (held `hold` [s])
/// signal of `count` sines from `f_min` to `f_max` [Hz]. Returns {"t" [s], "u" (the input held
/// on [t_k, t_k+1)), "report" (`furuta design --json`'s report, with the predicted relative
/// errors of the designed signal, the flat multisine and the paper's pulse)}.
#[pyfunction]
#[pyo3(signature = (rig=None, duration=20.0, rate=1000.0, max_torque=None, max_command=None, max_arm_speed=20.0,
    arm_range=(-3.0, 3.0), keep_hanging=false, target="b1,fc1", criterion="d", signal="multisine", hold=0.05,
    f_min=0.2, f_max=4.0, count=20, torque_noise=None, evaluations=150, seed=1))]
#[allow(clippy::too_many_arguments)]
pub fn design<'py>(
    py: Python<'py>,
    rig: Option<&Bound<'py, PyAny>>,
    duration: f64,
    rate: f64,
    max_torque: Option<f64>,
    max_command: Option<f64>,
    max_arm_speed: f64,
    arm_range: (f64, f64),
    keep_hanging: bool,
    target: &str,
    criterion: &str,
    signal: &str,
    hold: f64,
    f_min: f64,
    f_max: f64,
    count: usize,
    torque_noise: Option<f64>,
    evaluations: usize,
    seed: u64,
) -> PyResult<Bound<'py, PyDict>> {
    let bad = |m: String| PyValueError::new_err(m);
    let fallback = DesignPoint::torque_rig(furuta_model::table1());
    let mut notes = Vec::new();
    let mut point = match rig {
        None => fallback,
        Some(r) => {
            let file = crate::tools::rig_of(r)?.file;
            let default = [fallback.lines0, fallback.lines1];
            let lines = |j: usize| file.cpr[j].and_then(|c| u32::try_from(c).ok()).unwrap_or(default[j]);
            let mut drive = file.drive;
            if drive.parameters.lm > 0.0 && drive.kind == DriveKind::Voltage {
                notes.push(format!(
                    "Lm is held at 0 (the quasi-static motor, as identify fits it), not at the given {:e} H",
                    drive.parameters.lm
                ));
                drive.parameters.lm = 0.0;
            }
            DesignPoint { parameters: file.parameters, lines0: lines(0), lines1: lines(1), drive, ..fallback }
        }
    };
    if let Some(noise) = torque_noise {
        point.torque_noise = noise;
    }
    let max_input = match (point.drive.kind, max_torque, max_command) {
        (DriveKind::Torque, t, None) => t.unwrap_or(0.1),
        (DriveKind::Torque, _, Some(c)) => {
            return Err(bad(format!(
                "max_command {c}: the rig has no drive (its input is the torque): give max_torque"
            )));
        }
        (kind, Some(t), _) => {
            return Err(bad(format!("max_torque {t}: the rig's input is its {kind} drive's: give max_command")));
        }
        (kind, None, c) => {
            let clamp =
                if kind == DriveKind::Voltage { point.drive.parameters.v_max } else { point.drive.parameters.i_max };
            match c.or(clamp.is_finite().then_some(clamp)) {
                Some(c) => c,
                None => return Err(bad(format!("max_command: the {kind} drive gives no limit: give max_command"))),
            }
        }
    };
    let limits = Limits { max_input, max_arm_speed, arm_range: [arm_range.0, arm_range.1], keep_hanging };
    let mut s = DesignSettings::new(point, duration, rate, limits);
    let mut free = DEFAULT_FREE.to_vec();
    s.targets = if target.trim() == "all" {
        free.clone()
    } else {
        let mut ids = Vec::new();
        for name in target.split(',').map(str::trim).filter(|n| !n.is_empty()) {
            let id = furuta_model::ParameterId::from_name(name)
                .ok_or_else(|| bad(format!("target: unknown parameter `{name}`")))?;
            if !free.contains(&id) {
                free.push(id);
            }
            ids.push(id);
        }
        if ids.is_empty() {
            return Err(bad("target: give parameter names (e.g. \"b1,fc1\") or \"all\"".into()));
        }
        ids
    };
    s.free = free;
    s.criterion = match criterion {
        "d" | "D" => Criterion::D,
        "a" | "A" => Criterion::A,
        other => return Err(bad(format!("criterion: `{other}` is not \"d\" or \"a\""))),
    };
    s.signal = match signal {
        "multisine" => SignalKind::Multisine,
        "steps" => SignalKind::Steps { hold },
        other => return Err(bad(format!("signal: `{other}` is not \"multisine\" or \"steps\""))),
    };
    (s.f_min, s.f_max, s.count, s.seed, s.evaluations) = (f_min, f_max, count, seed, evaluations);
    let mut d = py.detach(|| run(&s)).map_err(|e| match e {
        IdentError::InvalidOption { name, message } => bad(format!("{name}: {message}")),
        e => crate::errors::ident_error(e),
    })?;
    notes.append(&mut d.notes);
    d.notes = notes;
    let out = PyDict::new(py);
    out.set_item("report", py.import("json")?.call_method1("loads", (furuta_ident::design::json(&d),))?)?;
    out.set_item("table", furuta_ident::design::table(&d))?;
    out.set_item("t", std::mem::take(&mut d.t).into_pyarray(py))?;
    out.set_item("u", std::mem::take(&mut d.u).into_pyarray(py))?;
    Ok(out)
}
