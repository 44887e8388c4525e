//! The rig beside the fit's parameters, in the fit's reports: the encoders and the drive's
//! given settings (limits, Lm, wc) and the logger's delays, as parameter-file keys
//! ([`rig_keys`]) and as JSON ([`encoders_json`], [`drive_parameters_json`]), so that a file
//! written by `identify --params-out` is the whole rig and `design --from-fit` needs no guess.

use furuta_model::{DRIVE_PARAMETERS, ENCODER_KEYS, SampleDelays};
use serde_json::{Map, Value, json as js};

use crate::{DriveReport, Fit};

/// A drive parameter's value in the fit's reports: the fit's where the fit estimated it, the
/// rig file's given value otherwise (a limit, an inductance held at 0 in the fit), and the
/// fit's (the settings the fit ran with) where no rig file was given.
pub(crate) fn drive_value(fit: &Fit, d: &DriveReport, id: furuta_model::DriveParameterId) -> f64 {
    let fitted = fit.estimates.iter().any(|e| e.name == id.name() && e.fitted());
    match fit.rig.given_drive {
        Some(given) if !fitted && given.kind == d.kind => given.parameters[id],
        _ => d.parameters[id],
    }
}

/// The parameter-file lines of the encoders the fit knew (`cpr0`, `cpr1`, each with where it
/// came from), empty where none was known.
pub(crate) fn encoder_keys(fit: &Fit) -> String {
    let mut s = String::new();
    for (key, e) in ENCODER_KEYS.iter().zip(fit.rig.encoders) {
        if let Some(e) = e {
            s.push_str(&format!(
                "{key} = {}  # [lines/rev] encoder lines (before x4 decoding), from the {}\n",
                e.lines,
                e.source.name()
            ));
        }
    }
    s
}

/// The parameter-file keys of the logger's delays the fit used (`input_delay`, and
/// `current_delay` where the logs have a current).
pub(crate) fn delay_keys(d: &DriveReport) -> String {
    let delays = SampleDelays {
        input: Some(d.delays.input as u32),
        current: d.current_logged.then_some(d.delays.current as u32),
    };
    delays.to_toml_lines()
}

/// The encoders as JSON: `{"lines0", "lines1" [lines/rev] or null, "source0", "source1"}`
/// (`"parameter file"`, `"log"` or `"quantisation of the logged angles"`, null where unknown).
pub(crate) fn encoders_json(fit: &Fit) -> Value {
    let mut m = Map::new();
    for (j, e) in fit.rig.encoders.iter().enumerate() {
        m.insert(format!("lines{j}"), e.map_or(Value::Null, |e| js!(e.lines)));
        m.insert(format!("source{j}"), e.map_or(Value::Null, |e| js!(e.source.name())));
    }
    Value::Object(m)
}

/// The drive's parameters as JSON, each of the drive's kind with a finite value: `{"km": {"value",
/// "unit", "fitted"}, "v_max": …}`, the given values (limits, Lm, wc) beside the fitted ones.
pub(crate) fn drive_parameters_json(fit: &Fit, d: &DriveReport) -> Value {
    let mut m = Map::new();
    for info in DRIVE_PARAMETERS.iter().filter(|i| i.drives.contains(&d.kind)) {
        let v = drive_value(fit, d, info.id);
        if v.is_finite() {
            let fitted = fit.estimates.iter().any(|e| e.name == info.name && e.fitted());
            m.insert(info.name.into(), js!({"value": v, "unit": info.unit, "fitted": fitted}));
        }
    }
    Value::Object(m)
}
