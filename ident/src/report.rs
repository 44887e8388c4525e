//! Reports of a fit: a table for the terminal ([`table`]), JSON ([`json`]) and a
//! parameter file ([`parameter_file`]); they are written to disk through the atomic
//! writers of [`crate::io`] ([`write_file`], re-exported here).
//!
//! Values the data do not determine are printed as "not identified" and
//! written as JSON `null`; so is every number that is not finite (a fit
//! quality not computed, a standard error that does not exist): the JSON
//! never holds NaN or infinity.

use serde_json::{Map, Value, json as js};

use crate::{Fit, FitQuality, FitStatus};

pub use crate::io::{write_file, write_file_with};

mod rig;
mod selection;

pub use selection::{selection_json, selection_table};

/// A number for JSON: `null` unless finite.
fn num(v: Option<f64>) -> Value {
    match v {
        Some(x) if x.is_finite() => js!(x),
        _ => Value::Null,
    }
}

fn fmt_num(v: f64) -> String {
    if v == 0.0 { "0".into() } else { format!("{v:.6e}") }
}

/// Whether estimate `e` is an optional term's parameter left off: fixed at its default (k0,
/// tau_bias, fs0, fs1 at 0; vs0, vs1 at 0.1 rad/s). The table and the parameter file leave such
/// rows out (the paper's model has no such term; a file without the key means the default);
/// the JSON keeps every parameter.
fn off_term(e: &crate::Estimate) -> bool {
    e.fixed && furuta_model::TERM_PARAMETERS.iter().any(|id| id.name() == e.name && e.value == Some(id.info().default))
}

/// The status in words, for the table.
pub fn status_line(status: &FitStatus) -> String {
    match status {
        FitStatus::Converged => "converged".into(),
        FitStatus::IterationLimit => {
            "not converged: the iteration limit was reached, and the values are the last iterate, not a result".into()
        }
        FitStatus::NotIdentifiable { parameters, reason } => {
            format!("not identifiable: {} ({reason})", parameters.join(", "))
        }
        FitStatus::PoorFit { reason } => format!("poor fit: {reason}"),
    }
}

/// What a value of the table is: `fitted` (identified from the logs), `not fitted` (free, but the
/// fit gives no number for it), `not identified` (asked for, but the logs cannot inform it: the
/// given value, kept) or `fixed` (given).
fn role(e: &crate::Estimate) -> &'static str {
    match (e.fitted(), e.fixed, e.kept) {
        (true, _, _) => "fitted",
        (false, false, _) => "not fitted",
        (false, true, true) => "not identified: given value kept",
        (false, true, false) => "fixed",
    }
}

/// A readable fixed-width table of the fit: one line per parameter (name,
/// value, ± standard error, unit, fitted/fixed), then status, fit quality and notes.
pub fn table(fit: &Fit) -> String {
    table_with_given(fit, None)
}

/// The table of [`table`], with a column `given` beside the values when `given` names a
/// parameter file and its values (`source`, e.g. a file of `furuta rig-params`, its model
/// parameters and its drive's km [N·m/A], Rm [Ω], …): what the fit started from, next to what
/// it found.
pub fn table_with_given(
    fit: &Fit,
    given: Option<(&str, &furuta_model::Parameters, &furuta_model::DriveParameters)>,
) -> String {
    let mut s = String::new();
    s.push_str(&format!("method: {}    logs: {}\n", fit.method.name(), fit.logs.join(", ")));
    if let Some((source, _, _)) = given {
        s.push_str(&format!("given: the values of {source}\n"));
    }
    let given_column = |text: &str| if given.is_some() { format!(" {text:>15}") } else { String::new() };
    s.push_str(&format!(
        "{:<10} {:>15} {:>15}{}  {:<10} {}\n",
        "parameter",
        "value",
        "± stderr",
        given_column("given"),
        "unit",
        "        (stderr / |value|)"
    ));
    for e in fit.estimates.iter().filter(|e| !off_term(e)) {
        let given_value = given.map(|(_, p, d)| given_value(&e.name, p, d).map_or("-".into(), fmt_num));
        let value = match e.value {
            Some(v) if v.is_finite() => fmt_num(v),
            _ => "not identified".into(),
        };
        let stderr = match e.stderr {
            Some(v) if v.is_finite() && e.value.is_some() => fmt_num(v),
            _ => "-".into(),
        };
        let rel = match (e.value.filter(|_| e.fitted()), e.stderr) {
            (Some(v), Some(se)) if v != 0.0 && se.is_finite() && v.is_finite() => {
                format!(" ({:.2} %)", 100.0 * se / v.abs())
            }
            _ => String::new(),
        };
        s.push_str(&format!(
            "{:<10} {:>15} {:>15}{}  {:<10} {}{}\n",
            e.name,
            value,
            stderr,
            given_value.map_or(String::new(), |g| given_column(&g)),
            e.unit,
            role(e),
            rel
        ));
    }
    s.push_str(&format!("status: {}\n", status_line(&fit.status)));
    let q = &fit.quality;
    let pct = |v: f64| if v.is_finite() { format!("{:.4} %", 100.0 * v) } else { "not computed".into() };
    s.push_str(&format!(
        "fit: NRMSE free run θ0 {}, θ1 {}; prediction θ0 {}, θ1 {}\n",
        pct(q.nrmse_theta0),
        pct(q.nrmse_theta1),
        pct(q.nrmse_theta0_prediction),
        pct(q.nrmse_theta1_prediction)
    ));
    if let Some(n) = &fit.noise {
        let rad = |v: f64| if v.is_finite() { format!("{v:.3e} rad") } else { "not computed".into() };
        s.push_str(&format!(
            "noise: disturbance torque {} N·m per sample; measurement residuals θ0 {}, θ1 {}\n",
            fmt_num(n.process_torque_std),
            rad(n.theta0),
            rad(n.theta1)
        ));
    }
    s.push_str(&offset_lines(fit));
    if let Some(d) = fit.tau_delay.filter(|d| d.estimated || d.samples != 0) {
        let how = if d.estimated { "estimated" } else { "given" };
        let row = match d.samples {
            0 => "k".to_string(),
            n if n < 0 => format!("k − {}", -n),
            n => format!("k + {n}"),
        };
        s.push_str(&format!(
            "torque delay: {} samples ({how}): the torque logged at row k acted from row {row}\n",
            d.samples
        ));
    }
    if let Some(d) = &fit.drive {
        s.push_str(&format!("{}\n", drive_line(d)));
    }
    s.push_str(&profile_lines(fit));
    for n in &fit.notes {
        s.push_str(&format!("note: {n}\n"));
    }
    s
}

/// The given value of the estimate `name`: a model parameter of `p`, a drive parameter of `d`,
/// or one of the combinations a voltage log without a current determines (`km/Rm` [N·m/V],
/// `b0+km2/Rm` [N·m·s/rad]); `None` for another name.
fn given_value(name: &str, p: &furuta_model::Parameters, d: &furuta_model::DriveParameters) -> Option<f64> {
    if let Some(id) = furuta_model::ParameterId::from_name(name) {
        return Some(p[id]);
    }
    if let Some(id) = furuta_model::DriveParameterId::from_name(name) {
        return Some(d[id]);
    }
    match name {
        crate::pipeline::VOLTAGE_GAIN => Some(d.km / d.rm),
        crate::pipeline::ARM_DAMPING => Some(p[furuta_model::ParameterId::B0] + d.km * d.km / d.rm),
        _ => None,
    }
}

/// The table's line on the drive of drive logs: which, the delays and whether they were
/// estimated, and the logged current's residual.
fn drive_line(d: &crate::DriveReport) -> String {
    let samples = |n: usize| if n == 1 { "1 sample".to_string() } else { format!("{n} samples") };
    let current = if d.current_logged {
        let rms = if d.current_rms.is_finite() { format!("{:.3e} A", d.current_rms) } else { "not computed".into() };
        format!(", current {}; current residual {rms}", samples(d.delays.current))
    } else {
        String::new()
    };
    format!(
        "drive: {}; delays ({}): input {}{current}",
        d.kind,
        if d.delays_estimated { "estimated" } else { "given" },
        samples(d.delays.input)
    )
}

/// The drive of drive logs as JSON: `{"kind", "parameters": {NAME: {"value", "unit",
/// "fitted"}} (every parameter of the drive, limits included), "delays": {"input", "current",
/// "estimated", "unit": "samples"}, "current_logged", "current_rms" [A], "current_rms_unit": "A"}`.
fn drive_json(fit: &Fit, d: &crate::DriveReport) -> Value {
    js!({
        "kind": d.kind.name(),
        "parameters": rig::drive_parameters_json(fit, d),
        "delays": {
            "input": d.delays.input,
            "current": d.delays.current,
            "estimated": d.delays_estimated,
            "unit": "samples",
        },
        "current_logged": d.current_logged,
        "current_rms": num(Some(d.current_rms)),
        "current_rms_unit": "A",
    })
}

/// The table's lines of the profile likelihoods: one per profiled parameter with its 95 %
/// interval (an open end as "open") beside p̂ ± 1.96·σ, then the profiles' notes.
fn profile_lines(fit: &Fit) -> String {
    let mut s = String::new();
    let Some(first) = fit.profiles.first() else { return s };
    s.push_str(&format!(
        "profile likelihood: 95 % intervals where 2·Δcost/s² < {:.2} (χ²₁), s² = {:.4}\n",
        first.threshold, first.variance_factor
    ));
    s.push_str(&format!("{:<10} {:>15} {:>15}  {:<10} {}\n", "parameter", "lower", "upper", "unit", "p̂ ± 1.96·stderr"));
    let end = |v: Option<f64>| v.filter(|v| v.is_finite()).map_or("open".into(), fmt_num);
    for p in &fit.profiles {
        let z = p.threshold.sqrt();
        s.push_str(&format!(
            "{:<10} {:>15} {:>15}  {:<10} [{}, {}]\n",
            p.parameter.name(),
            end(p.interval95[0]),
            end(p.interval95[1]),
            p.parameter.unit(),
            fmt_num(p.estimate - z * p.stderr),
            fmt_num(p.estimate + z * p.stderr)
        ));
    }
    for p in &fit.profiles {
        for n in &p.notes {
            s.push_str(&format!("note: profile of {}: {n}\n", p.parameter.name()));
        }
    }
    s
}

/// The profiles as JSON: `{"NAME": {"interval95": [lower, upper] (null for an open end),
/// "estimate", "stderr", "threshold", "variance_factor", "refits", "points": [{"value", "lr"}, …],
/// "notes"}}`.
fn profiles_json(fit: &Fit) -> Value {
    let mut out = Map::new();
    for p in &fit.profiles {
        out.insert(
            p.parameter.name().into(),
            js!({
                "interval95": interval_json(p),
                "estimate": num(Some(p.estimate)),
                "stderr": num(Some(p.stderr)),
                "unit": p.parameter.unit(),
                "threshold": num(Some(p.threshold)),
                "variance_factor": num(Some(p.variance_factor)),
                "refits": p.refits,
                "points": p.points.iter().map(|q| js!({"value": num(Some(q.value)), "lr": num(Some(q.lr))})).collect::<Vec<_>>(),
                "notes": p.notes,
            }),
        );
    }
    Value::Object(out)
}

/// `[lower, upper]` of a profile's 95 % interval, `null` for an open end.
fn interval_json(p: &crate::profile::Profile) -> Value {
    js!([num(p.interval95[0]), num(p.interval95[1])])
}

fn quality_json(q: &FitQuality) -> Value {
    js!({
        "nrmse_theta0": num(Some(q.nrmse_theta0)),
        "nrmse_theta1": num(Some(q.nrmse_theta1)),
        "nrmse_theta0_prediction": num(Some(q.nrmse_theta0_prediction)),
        "nrmse_theta1_prediction": num(Some(q.nrmse_theta1_prediction)),
        "prediction_horizon": num(Some(q.prediction_horizon)),
    })
}

/// The fit as a JSON value: `{"parameters": {"I0": {"value", "stderr", "unit", "fixed", "fitted"}, …},
/// (`"fitted"`: the value was identified from the logs; a free parameter without a number, as in a
/// poor fit, has `"value": null, "fitted": false`; a given value an arm-locked fit keeps for a
/// parameter asked for also has `"not_identified"`, in words),
/// "profiles": {"NAME": {…}} (see below),
/// "fit": {"nrmse_theta0", …}, "noise": {"process_torque_std" [N·m], "theta0" [rad], "theta1" [rad]} or null, "status", "status_detail", "method", "logs": [{"path", "theta1_offset": {"value" [rad], "stderr" [rad], "unit", "estimated"} or null}], "tau_delay": {"samples", "estimated"} (torque logs) or null, "correlation", "notes", "drive": {"kind", "delays": {"input", "current", "estimated"}, "current_logged", "current_rms" [A]} (drive logs) or null, "encoders": {"lines0", "lines1" [lines/rev] or null, "source0", "source1"}}`.
///
/// A parameter whose profile likelihood was computed (`--profile`) also has `"interval95":
/// [lower, upper]`, its 95 % profile-likelihood interval, an end `null` where the data bound it
/// from one side only; a parameter not profiled has no `interval95` key (absent means not
/// computed, unlike `[null, null]`: computed, and bounded by the data on neither side).
/// `"profiles"` holds each profile's points and notes (empty without `--profile`).
pub fn json_value(fit: &Fit) -> Value {
    let mut params = Map::new();
    for e in &fit.estimates {
        let mut entry = js!({
            "value": num(e.value),
            "stderr": num(if e.value.is_some() { e.stderr } else { None }),
            "unit": e.unit,
            "fixed": e.fixed,
            "fitted": e.fitted(),
        });
        if e.kept {
            entry["not_identified"] = js!("asked for, but the logs cannot inform it: the given value, kept");
        }
        if let Some(p) = fit.profiles.iter().find(|p| p.parameter.name() == e.name) {
            entry["interval95"] = interval_json(p);
        }
        params.insert(e.name.clone(), entry);
    }
    let mut corr = Map::new();
    for (i, a) in fit.correlation_names.iter().enumerate() {
        let mut row = Map::new();
        for (j, b) in fit.correlation_names.iter().enumerate() {
            row.insert(b.clone(), num(fit.correlation.get(i).and_then(|r| r.get(j)).copied()));
        }
        corr.insert(a.clone(), Value::Object(row));
    }
    let detail = match &fit.status {
        FitStatus::NotIdentifiable { parameters, reason } => js!({"parameters": parameters, "reason": reason}),
        FitStatus::PoorFit { reason } => js!({"reason": reason}),
        _ => Value::Null,
    };
    js!({
        "parameters": Value::Object(params),
        "fit": quality_json(&fit.quality),
        "noise": fit.noise.map_or(Value::Null, |n| js!({
            "process_torque_std": num(Some(n.process_torque_std)),
            "theta0": num(Some(n.theta0)),
            "theta1": num(Some(n.theta1)),
        })),
        "status": fit.status.name(),
        "status_detail": detail,
        "method": fit.method.name(),
        "logs": logs_json(fit),
        "tau_delay": fit.tau_delay.map_or(Value::Null, |d| js!({"samples": d.samples, "estimated": d.estimated})),
        "correlation": Value::Object(corr),
        "notes": fit.notes,
        "profiles": profiles_json(fit),
        "drive": fit.drive.as_ref().map_or(Value::Null, |d| drive_json(fit, d)),
        "encoders": rig::encoders_json(fit),
    })
}

/// The logs of the fit as JSON: `[{"path", "theta1_offset": {"value" [rad], "stderr" [rad],
/// "unit", "estimated"} or null}, …]`, in the order the fit took them.
fn logs_json(fit: &Fit) -> Value {
    let entries: Vec<Value> = fit
        .logs
        .iter()
        .enumerate()
        .map(|(i, path)| {
            let offset = fit.theta1_offsets.get(i).map_or(Value::Null, |o| {
                js!({
                    "value": num(Some(o.value)),
                    "stderr": num(o.stderr),
                    "unit": "rad",
                    "estimated": o.estimated,
                })
            });
            js!({"path": path, "theta1_offset": offset})
        })
        .collect();
    Value::Array(entries)
}

/// The table's lines on the logs' pendulum zero offsets (none where the fit has none).
fn offset_lines(fit: &Fit) -> String {
    let mut s = String::new();
    for (path, o) in fit.logs.iter().zip(&fit.theta1_offsets) {
        let how = match (o.estimated, o.stderr) {
            (true, Some(se)) => format!("± {} rad (estimated)", fmt_num(se)),
            (true, None) => "rad (estimated)".to_string(),
            (false, _) => "rad (given)".to_string(),
        };
        s.push_str(&format!("θ1 offset of {path}: {} {how} = {:.4}°\n", fmt_num(o.value), o.value.to_degrees()));
    }
    s
}

/// The fit as pretty-printed JSON text (see [`json_value`]), with a final line end.
pub fn json(fit: &Fit) -> String {
    let mut s = serde_json::to_string_pretty(&json_value(fit)).unwrap_or_else(|_| "{}".into());
    s.push('\n');
    s
}

/// A section of a parameter file: its title, each line's tag, and which estimates belong to it.
type Section = (&'static str, &'static str, fn(&crate::Estimate) -> bool);

/// A parameter file (TOML) of the fit's full parameter set that
/// `Parameters::from_toml_str` (and so `furuta simulate --params`, `furuta fmu
/// --params`) reads, headed by comments naming the method, status and logs.
///
/// The values are in sections: those identified from the logs, those the fit was asked for but
/// could not identify (the given values, kept; for an arm-locked log I0, l1 and the arm's
/// friction), and the given ones (known or fixed); every line's comment says which it is, so a
/// value that was not fitted never reads as fitted. A section without values is left out.
pub fn parameter_file(fit: &Fit) -> String {
    let mut s =
        String::from("# Identified by `furuta identify` (SI units); each value says whether it was identified\n");
    s.push_str(&format!("# method: {}; status: {}\n", fit.method.name(), fit.status.name()));
    if !fit.logs.is_empty() {
        s.push_str(&format!("# logs: {}\n", fit.logs.join(", ")));
    }
    let sections: [Section; 3] = [
        ("identified from the logs", "identified", |e| e.fitted()),
        (
            "not identified: the logs cannot inform these; the given values, kept",
            "not identified: given value kept",
            |e| !e.fitted() && (e.kept || !e.fixed),
        ),
        ("given (known or fixed), not fitted", "given", |e| e.fixed && !e.kept),
    ];
    for (title, tag, member) in sections {
        let lines: Vec<String> = furuta_model::PARAMETERS
            .iter()
            .filter(|info| match fit.estimates.iter().find(|e| e.name == info.name) {
                Some(e) if off_term(e) => false,
                Some(e) => member(e),
                // A parameter the fit does not report on is a given one.
                None => tag == "given",
            })
            .map(|info| {
                format!(
                    "{} = {:e}  # {tag}; [{}] {}\n",
                    info.name, fit.parameters[info.id], info.unit, info.description
                )
            })
            .collect();
        if !lines.is_empty() {
            s.push_str(&format!("\n# {title}\n"));
            s.extend(lines);
        }
    }
    let encoders = rig::encoder_keys(fit);
    if !encoders.is_empty() {
        s.push_str("\n# the encoders\n");
        s.push_str(&encoders);
    }
    if let Some(d) = &fit.drive {
        s.push_str(&format!("\n# the drive of the logs\ndrive = \"{}\"\n", d.kind));
        for info in furuta_model::DRIVE_PARAMETERS.iter().filter(|i| i.drives.contains(&d.kind)) {
            let v = rig::drive_value(fit, d, info.id);
            // An offset of 0 is no offset: the file says nothing of it, as the rig's file did not.
            if !v.is_finite() || info.signed && v == 0.0 {
                continue;
            }
            let tag = match fit.estimates.iter().find(|e| e.name == info.name) {
                Some(e) if e.fitted() => "identified",
                Some(e) if !e.fixed => "not identified: given value kept",
                _ if v != d.parameters[info.id] => "given; the fit held it at its quasi-static value",
                _ => "given",
            };
            s.push_str(&format!("{} = {v:e}  # {tag}; [{}] {}\n", info.name, info.unit, info.description));
        }
        // The logger's delays are the rig's logs', not the model's: `validate` and `simulate
        // --input` remove them from logs of this rig, an FMU of it has none.
        s.push_str(&format!("# the logs' sample delays, {}\n", if d.delays_estimated { "estimated" } else { "given" }));
        s.push_str(&rig::delay_keys(d));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Estimate, Method};
    use furuta_model::{Parameters, table1};

    fn fit(status: FitStatus) -> Fit {
        let not = matches!(status, FitStatus::NotIdentifiable { .. });
        Fit {
            parameters: table1(),
            estimates: vec![
                Estimate {
                    name: "I0".into(),
                    unit: "kg.m2".into(),
                    value: (!not).then_some(6e-4),
                    stderr: Some(1e-6),
                    fixed: false,
                    kept: false,
                },
                Estimate {
                    name: "L0".into(),
                    unit: "m".into(),
                    value: Some(0.1414),
                    stderr: None,
                    fixed: true,
                    kept: false,
                },
                Estimate {
                    name: "b1".into(),
                    unit: "N.m.s/rad".into(),
                    value: Some(2e-5),
                    stderr: Some(f64::NAN),
                    fixed: false,
                    kept: false,
                },
            ],
            correlation_names: vec!["I0".into(), "b1".into()],
            correlation: vec![vec![1.0, 0.3], vec![0.3, 1.0]],
            quality: FitQuality::not_computed(),
            status,
            method: Method::Consistent,
            logs: vec!["a.csv".into()],
            notes: vec!["a note".into()],
            initial_states: Vec::new(),
            noise: None,
            profiles: Vec::new(),
            drive: None,
            theta1_offsets: Vec::new(),
            tau_delay: None,
            rig: Default::default(),
        }
    }

    #[test]
    fn json_has_the_documented_shape_and_no_nan() {
        let text = json(&fit(FitStatus::Converged));
        assert!(!text.contains("NaN") && !text.contains("inf"), "{text}");
        let v: Value = serde_json::from_str(&text).unwrap();
        assert_eq!(v["parameters"]["I0"]["value"], js!(6e-4));
        assert_eq!(v["parameters"]["I0"]["unit"], "kg.m2");
        assert_eq!(v["parameters"]["L0"]["stderr"], Value::Null);
        assert_eq!(v["parameters"]["b1"]["stderr"], Value::Null);
        assert_eq!(v["fit"]["nrmse_theta0"], Value::Null);
        assert_eq!(v["status"], "converged");
        assert_eq!(v["method"], "cls");
        assert_eq!(v["logs"][0]["path"], "a.csv");
        assert!(v["logs"][0]["theta1_offset"].is_null(), "{}", v["logs"]);
        assert_eq!(v["correlation"]["I0"]["b1"], js!(0.3));
        assert_eq!(v["notes"][0], "a note");
    }

    #[test]
    fn not_identified_is_words_in_the_table_and_null_in_json() {
        let f = fit(FitStatus::NotIdentifiable { parameters: vec!["I0".into()], reason: "no torque".into() });
        let t = table(&f);
        assert!(t.contains("not identified"), "{t}");
        assert!(t.contains("not identifiable: I0 (no torque)"), "{t}");
        assert!(!t.contains("6.000000e-4"), "{t}");
        let v: Value = serde_json::from_str(&json(&f)).unwrap();
        assert_eq!(v["parameters"]["I0"]["value"], Value::Null);
        assert_eq!(v["status"], "not_identifiable");
        assert_eq!(v["status_detail"]["parameters"][0], "I0");
    }

    #[test]
    fn profile_intervals_are_in_the_table_and_the_json_with_open_ends_as_words_and_null() {
        use crate::profile::{CHI2_1_95, Profile, ProfilePoint};
        use furuta_model::ParameterId;
        let mut f = fit(FitStatus::Converged);
        f.profiles = vec![Profile {
            parameter: ParameterId::B1.into(),
            estimate: 2e-5,
            stderr: 1e-6,
            interval95: [None, Some(2.5e-5)],
            threshold: CHI2_1_95,
            variance_factor: 0.5,
            points: vec![ProfilePoint { value: 2e-5, lr: 0.0 }, ProfilePoint { value: 2.5e-5, lr: CHI2_1_95 }],
            refits: 2,
            notes: vec!["open below".into()],
        }];
        let t = table(&f);
        let line = t.lines().find(|l| l.starts_with("b1") && l.contains("open")).unwrap_or_else(|| panic!("{t}"));
        assert!(line.contains("2.500000e-5") && line.contains("N.m.s/rad"), "{line}");
        assert!(t.contains("note: profile of b1: open below"), "{t}");
        let v: Value = serde_json::from_str(&json(&f)).unwrap();
        assert_eq!(v["parameters"]["b1"]["interval95"], js!([null, 2.5e-5]));
        assert!(v["parameters"]["I0"].get("interval95").is_none(), "{v}");
        assert_eq!(v["profiles"]["b1"]["points"][1]["lr"], js!(CHI2_1_95));
        assert_eq!(v["profiles"]["b1"]["refits"], js!(2));
        let plain: Value = serde_json::from_str(&json(&fit(FitStatus::Converged))).unwrap();
        assert_eq!(plain["profiles"], js!({}));
    }

    #[test]
    fn table_lines_up_and_marks_fixed() {
        let t = table(&fit(FitStatus::Converged));
        let line = t.lines().find(|l| l.starts_with("L0")).unwrap();
        assert!(line.contains("fixed") && line.contains("1.414000e-1"), "{line}");
        assert!(t.contains("not computed"));
    }

    #[test]
    fn parameter_file_reads_back() {
        let mut f = fit(FitStatus::Converged);
        f.parameters.i0 = 6.5e-4;
        let text = parameter_file(&f);
        assert!(text.starts_with("# Identified"));
        let p = Parameters::from_toml_str(&text).unwrap();
        assert_eq!(p.i0, 6.5e-4);
    }

    #[test]
    fn parameter_file_sections_say_what_was_identified_and_read_back() {
        let mut f = fit(FitStatus::Converged);
        f.parameters.i0 = 6.5e-4;
        // I0 asked for but not informed by the logs: the given value, kept; b1 free without a number.
        f.estimates[0].fixed = true;
        f.estimates[0].kept = true;
        f.estimates[2].value = None;
        let text = parameter_file(&f);
        let line = |name: &str| text.lines().find(|l| l.starts_with(&format!("{name} = "))).unwrap().to_string();
        assert!(line("I0").contains("# not identified: given value kept"), "{text}");
        assert!(line("b1").contains("# not identified: given value kept"), "{text}");
        assert!(line("L0").contains("# given;") && line("m1").contains("# given;"), "{text}");
        assert!(!text.contains("# identified from the logs"), "no value was identified: {text}");
        let t = table(&f);
        let row = t.lines().find(|l| l.starts_with("I0")).unwrap();
        assert!(row.contains("not identified: given value kept") && !row.contains("(0."), "{row}");
        let v: Value = serde_json::from_str(&json(&f)).unwrap();
        assert_eq!(v["parameters"]["I0"]["fitted"], false);
        assert!(v["parameters"]["I0"]["not_identified"].is_string());
        assert_eq!(v["parameters"]["b1"]["fitted"], false);
        let p = Parameters::from_toml_str(&text).unwrap();
        assert_eq!(p.i0, 6.5e-4);
    }
}
