//! Reports of a design: a table for the terminal ([`table`]) and JSON ([`json`]).

use super::evaluate::Prediction;
use super::limits::{LIMIT_MARGIN, Limits, Reached, input_unit};
use super::search::Design;
use super::settings::{SignalKind, drive_parameter_ids};
use serde_json::{Map, Value, json as js};
use std::fmt::Write as _;

/// A finite number, or JSON null.
fn num(v: f64) -> Value {
    if v.is_finite() { js!(v) } else { Value::Null }
}

/// The predicted standard error of free parameter `i` of `p` [its unit], if the bound exists.
fn std_at(p: &Prediction, i: usize) -> Option<f64> {
    p.std.as_ref().ok().and_then(|s| s.get(i).copied())
}

/// The signals in report order, with their JSON keys and their names in the table: the designed
/// one, the flat multisine of its RMS, the flat multisine at the limits (when one keeps them)
/// and the paper's pulse.
fn signals(d: &Design) -> Vec<(&'static str, &'static str, &Prediction)> {
    let mut v =
        vec![("designed", "designed", &d.designed), ("default_multisine", "flat multisine", &d.default_multisine)];
    if let Some(l) = &d.limited_multisine {
        v.push(("limited_multisine", "flat at limits", l));
    }
    v.push(("paper_pulse", "paper's pulse", &d.paper_pulse));
    v
}

/// The design as a table: the signal, the predicted standard error of every free parameter
/// for the three signals (absolute and in % of the design point's value), the limits each
/// response reached, and the notes.
pub fn table(d: &Design) -> String {
    let s = &d.settings;
    let p = &s.point.parameters;
    let kind = s.point.drive.kind;
    let unit = input_unit(kind);
    let mut out = String::new();
    let targets: Vec<&str> = s.targets.iter().map(|id| id.name()).collect();
    let _ = writeln!(
        out,
        "design: {} for {} s at {} Hz, {}-optimal on {} ({} evaluations); RMS input {:.4} {unit}, peak {:.4} {unit}",
        d.designed.name,
        s.duration,
        s.sample_rate,
        s.criterion.name().to_uppercase(),
        targets.join(", "),
        d.evaluations,
        d.designed.reached.rms_input,
        d.designed.reached.peak_input
    );
    let drive = match kind {
        furuta_model::DriveKind::Torque => String::new(),
        _ => {
            let b = s.drive_bound();
            let dp = &s.point.drive.parameters;
            // A limit the rig does not give (infinite) is no value of the drive: the design's
            // limit is --max-command's, in the limits' row.
            let given: Vec<String> = drive_parameter_ids(kind)
                .iter()
                .filter(|id| dp[**id].is_finite())
                .map(|id| format!("{} = {:.4e} {}", id.name(), dp[*id], id.info().unit))
                .collect();
            let fitted: Vec<&str> = b.free.iter().map(|id| id.name()).collect();
            format!(
                "; {kind} drive ({}; {} fitted too, nuisance), the signal its {}",
                given.join(", "),
                fitted.join(", "),
                kind.input_name().replace('_', " ")
            )
        }
    };
    let _ = writeln!(
        out,
        "design point: encoders of {} and {} lines, torque noise {:.3e} N·m{drive}\n",
        s.point.lines0, s.point.lines1, s.point.torque_noise
    );
    let _ = writeln!(out, "predicted standard error (Cramér–Rao bound; % of the value):");
    let all = signals(d);
    // The name column fits the longest name with its target mark (`tau_bias*`), 7 at least.
    let w = s.free.iter().map(|id| id.name().len() + 1).max().unwrap_or(0).max(7);
    let mut head = format!("{:<w$} {:>11}", "param", "value");
    for (_, name, _) in &all {
        let _ = write!(head, "  {name:>21}");
    }
    let _ = writeln!(out, "{head}");
    for (i, id) in s.free.iter().enumerate() {
        let v = p[*id];
        let cell = |pred: &Prediction| match std_at(pred, i) {
            Some(sd) if v != 0.0 => format!("{sd:.3e} ({:.2} %)", 100.0 * sd / v.abs()),
            Some(sd) => format!("{sd:.3e}"),
            None => "undetermined".to_string(),
        };
        let mark = if s.targets.contains(id) { "*" } else { " " };
        let mut line = format!("{:<w$} {:>11.4e}", format!("{}{mark}", id.name()), v);
        for (_, _, pred) in &all {
            let _ = write!(line, "  {:>21}", cell(pred));
        }
        let _ = writeln!(out, "{line}");
    }
    let _ = writeln!(out, "(* target)\n\nlimits reached (noise-free response):");
    let _ = writeln!(
        out,
        "{:<16} {:>10} {:>10} {:>16} {:>10} {:>13} {:>9}",
        "signal",
        format!("peak [{unit}]"),
        format!("RMS [{unit}]"),
        "arm θ0 [rad]",
        "|θ̇0| max",
        "over the top",
        "held [%]"
    );
    let row = |name: &str, r: &Reached| {
        format!(
            "{:<16} {:>10.4} {:>10.4} {:>16} {:>10.3} {:>13} {:>9.1}\n",
            name,
            r.peak_input,
            r.rms_input,
            format!("[{:.3}, {:.3}]", r.arm[0], r.arm[1]),
            r.peak_arm_speed,
            if r.over_the_top { "yes" } else { "no" },
            100.0 * r.held
        )
    };
    let l = &s.limits;
    let _ = writeln!(
        out,
        "{:<16} {:>10} {:>10} {:>16} {:>10} {:>13} {:>9}",
        "limit",
        l.max_input,
        "",
        format!("[{}, {}]", l.arm_range[0], l.arm_range[1]),
        l.max_arm_speed,
        if l.keep_hanging { "not allowed" } else { "allowed" },
        s.max_held.map_or("none".to_string(), |m| format!("{:.1}", 100.0 * m))
    );
    for (_, name, pred) in &all {
        out.push_str(&row(name, &pred.reached));
    }
    if d.limited_multisine.is_none() {
        let _ = writeln!(out, "flat at limits: no amplitude of the flat multisine keeps the limits");
    }
    for &(_, name, pred) in &all {
        let mut broken = pred.reached.violations(l, kind);
        broken.extend(pred.reached.held_violation(s.max_held));
        if !broken.is_empty() {
            let _ = writeln!(out, "{name} breaks: {}", broken.join("; "));
        }
        if let Err(e) = &pred.std {
            let _ = writeln!(out, "{name}: {e}");
        }
    }
    let mut strongest: Vec<&[f64; 3]> = d.sines.iter().collect();
    strongest.sort_by(|a, b| b[1].total_cmp(&a[1]));
    let top: Vec<String> = strongest.iter().take(3).map(|s| format!("{:.2} Hz {:.4} {unit}", s[0], s[1])).collect();
    let _ = writeln!(out, "strongest sines: {}", top.join(", "));
    for n in &d.notes {
        let _ = writeln!(out, "note: {n}");
    }
    out
}

/// The JSON of a reached response.
fn reached_json(r: &Reached, limits: &Limits, max_held: Option<f64>, kind: furuta_model::DriveKind) -> Value {
    let mut violations = r.violations(limits, kind);
    violations.extend(r.held_violation(max_held));
    js!({
        "peak_input": num(r.peak_input),
        "rms_input": num(r.rms_input),
        "peak_arm_speed": num(r.peak_arm_speed),
        "arm_range": [num(r.arm[0]), num(r.arm[1])],
        "peak_swing": num(r.peak_swing),
        "over_the_top": r.over_the_top,
        "held": num(r.held),
        "violations": violations,
    })
}

/// The design as JSON: `{"input": {"name": "tau" | "current_command" | "voltage", "unit": "N.m" |
/// "A" | "V"}, "duration" [s], "rate" [Hz], "criterion": "d"|"a", "targets": [names],
/// "free": [names], "signal", "evaluations", "sines": [{"f" [Hz], "amplitude" [input unit], "phase"
/// [rad]}] (the designed Σ a sin(2π f t + φ), for steps the one held), "design_point": {"parameters": {NAME: value},
/// "lines0", "lines1", "torque_noise" [N·m], "drive": {"kind", the drive's parameters NAME: value,
/// "fitted": [names of the drive parameters fitted too]}}, "limits": {"max_torque" [N·m] (a
/// drive's "max_command" [A or V] instead), "max_arm_speed"
/// [rad/s], "arm_range" [rad, rad], "keep_hanging", "max_held" [1] or null, "margin" [1]}, "signals": {"designed" | "default_multisine"
/// | "limited_multisine" (the flat multisine at the limits; absent when none keeps them) |
/// "paper_pulse": {"name", "criterion" (or null), "std": {NAME: σ [unit] or null},
/// "relative_std": {NAME: σ/|value| or null}, "undetermined": reason or null, "reached":
/// {"peak_input" [input unit], "rms_input" [input unit], "peak_arm_speed" [rad/s], "arm_range" [rad, rad],
/// "peak_swing" [rad], "over_the_top", "held" (fraction of the samples with |θ̇0| < 2ε [1]),
/// "violations": [words]}}}, "notes": [words]}`.
pub fn json(d: &Design) -> String {
    let s = &d.settings;
    let p = &s.point.parameters;
    let kind = s.point.drive.kind;
    let mut point = Map::new();
    for id in furuta_model::ParameterId::ALL {
        point.insert(id.name().into(), num(p[id]));
    }
    let mut sig = Map::new();
    for (key, _, pred) in signals(d) {
        let mut std = Map::new();
        let mut rel = Map::new();
        for (i, id) in s.free.iter().enumerate() {
            let sd = std_at(pred, i);
            std.insert(id.name().into(), sd.map_or(Value::Null, num));
            let v = p[*id].abs();
            rel.insert(id.name().into(), sd.filter(|_| v > 0.0).map_or(Value::Null, |sd| num(sd / v)));
        }
        sig.insert(
            key.into(),
            js!({
                "name": pred.name,
                "criterion": pred.criterion.map_or(Value::Null, num),
                "std": Value::Object(std),
                "relative_std": Value::Object(rel),
                "undetermined": pred.std.as_ref().err(),
                "reached": reached_json(&pred.reached, &s.limits, s.max_held, kind),
            }),
        );
    }
    let signal = match s.signal {
        SignalKind::Multisine => {
            js!({"kind": "multisine", "f_min": s.f_min, "f_max": s.f_max, "count": s.count})
        }
        SignalKind::Steps { hold } => {
            js!({"kind": "steps", "hold": hold, "f_min": s.f_min, "f_max": s.f_max, "count": s.count})
        }
    };
    let mut limits = Map::new();
    let limit_key = if kind == furuta_model::DriveKind::Torque { "max_torque" } else { "max_command" };
    limits.insert(limit_key.into(), js!(s.limits.max_input));
    for (key, value) in [
        ("max_arm_speed", js!(s.limits.max_arm_speed)),
        ("arm_range", js!(s.limits.arm_range)),
        ("keep_hanging", js!(s.limits.keep_hanging)),
        ("max_held", js!(s.max_held)),
        ("margin", js!(LIMIT_MARGIN)),
    ] {
        limits.insert(key.into(), value);
    }
    let mut drive = Map::new();
    drive.insert("kind".into(), js!(kind.name()));
    for id in drive_parameter_ids(kind) {
        drive.insert(id.name().into(), num(s.point.drive.parameters[id]));
    }
    drive.insert("fitted".into(), js!(s.drive_bound().free.iter().map(|id| id.name()).collect::<Vec<_>>()));
    let v = js!({
        "input": {"name": kind.input_name(), "unit": kind.input_unit()},
        "duration": s.duration,
        "rate": s.sample_rate,
        "criterion": s.criterion.name(),
        "targets": s.targets.iter().map(|id| id.name()).collect::<Vec<_>>(),
        "free": s.free.iter().map(|id| id.name()).collect::<Vec<_>>(),
        "signal": signal,
        "evaluations": d.evaluations,
        "sines": d.sines.iter().map(|[f, a, phi]| js!({"f": f, "amplitude": a, "phase": phi})).collect::<Vec<_>>(),
        "design_point": {
            "parameters": Value::Object(point),
            "lines0": s.point.lines0,
            "lines1": s.point.lines1,
            "torque_noise": s.point.torque_noise,
            "drive": Value::Object(drive),
        },
        "limits": Value::Object(limits),
        "signals": Value::Object(sig),
        "notes": d.notes,
    });
    let mut text = serde_json::to_string_pretty(&v).unwrap_or_else(|_| "{}".into());
    text.push('\n');
    text
}
