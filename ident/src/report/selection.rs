//! The report of `furuta select`: a table of the candidates and its JSON.

use serde_json::{Map, Value, json as js};

use super::{fmt_num, num, status_line};
use crate::select::{Candidate, Selection};
use crate::terms::Terms;
use crate::validate::quality_json;
use furuta_model::TERM_PARAMETERS;

/// The term parameters a candidate fitted, as `name = value ± stderr` (`-` without one).
fn term_values(c: &Candidate) -> Vec<(String, Option<f64>, Option<f64>)> {
    TERM_PARAMETERS
        .iter()
        .filter_map(|id| c.fit.estimates.iter().find(|e| e.name == id.name() && !e.fixed))
        .map(|e| (e.name.clone(), e.value, e.stderr))
        .collect()
}

fn pct(v: f64) -> String {
    if v.is_finite() { format!("{:.4} %", 100.0 * v) } else { "-".into() }
}

fn crit(v: f64) -> String {
    if v.is_finite() { format!("{v:.1}") } else { "-".into() }
}

/// The candidates as a fixed-width table: terms, held-out prediction NRMSE (θ0, θ1, their
/// mean), cost, AIC, BIC and status, the chosen one marked; then each candidate's term
/// parameters and the notes.
pub fn selection_table(s: &Selection) -> String {
    let mut out = format!(
        "{:<2}{:<22} {:>11} {:>11} {:>11} {:>14} {:>14} {:>14}  {}\n",
        "", "terms", "held θ0", "held θ1", "held mean", "cost", "AIC", "BIC", "status"
    );
    for (i, c) in s.candidates.iter().enumerate() {
        let q = c.validation.as_ref().map(|v| v.quality);
        let cost = c.fit.noise.map_or(f64::NAN, |n| n.objective.cost);
        out.push_str(&format!(
            "{:<2}{:<22} {:>11} {:>11} {:>11} {:>14} {:>14} {:>14}  {}\n",
            if s.chosen == Some(i) { "*" } else { "" },
            c.terms.name(),
            pct(q.map_or(f64::NAN, |q| q.nrmse_theta0_prediction)),
            pct(q.map_or(f64::NAN, |q| q.nrmse_theta1_prediction)),
            pct(c.nrmse),
            crit(cost),
            crit(c.aic),
            crit(c.bic),
            status_line(&c.fit.status).split(':').next().unwrap_or_default()
        ));
    }
    for c in &s.candidates {
        let values = term_values(c);
        if values.is_empty() {
            continue;
        }
        // A Stribeck pair switched off by the fit (fs = 0): its speed means nothing.
        let off = |n: &str| values.iter().any(|(f, v, _)| f == &n.replace('v', "f") && *v == Some(0.0));
        let text: Vec<String> = values
            .iter()
            .filter(|(n, _, _)| !(n.starts_with("vs") && off(n)))
            .map(|(n, v, se)| match (v, se) {
                (Some(v), _) if n.starts_with("fs") && *v == 0.0 => {
                    format!("{n} = 0: switched off (no fall below the Coulomb torque in the logs)")
                }
                (Some(v), Some(se)) => format!("{n} = {} ± {}", fmt_num(*v), fmt_num(*se)),
                (Some(v), None) => format!("{n} = {} (no standard error)", fmt_num(*v)),
                _ => format!("{n}: not identified"),
            })
            .collect();
        out.push_str(&format!("{}: {}\n", c.terms.name(), text.join(", ")));
    }
    match s.chosen {
        Some(i) => out.push_str(&format!(
            "chosen: {} (the best held-out prediction; candidates within {} % of it are ties, decided by the lowest \
             BIC)\n",
            s.candidates[i].terms.name(),
            100.0 * crate::select::TIE
        )),
        None => out.push_str("chosen: none (no candidate converged)\n"),
    }
    for n in &s.notes {
        out.push_str(&format!("note: {n}\n"));
    }
    out
}

fn terms_json(t: &Terms) -> Value {
    Value::Array(t.terms().iter().map(|t| js!(t.name())).collect())
}

/// The selection as JSON: `candidates` (each with `name`, `terms`, `parameters` and `stderr` of
/// its fitted term parameters, the whole fit's `fit_parameters`, `cost`, `residuals`,
/// `unknowns`, `aic`, `bic`, `validation` (the held-out logs' NRMSE as `furuta validate` gives
/// it, and `nrmse`, the mean of the two predictions), `status`, `chosen`), `chosen` (the chosen
/// candidate's name, or null) and `notes`.
pub fn selection_json(s: &Selection) -> String {
    let candidates: Vec<Value> = s
        .candidates
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let mut values = Map::new();
            let mut errors = Map::new();
            for (n, v, se) in term_values(c) {
                values.insert(n.clone(), num(v));
                errors.insert(n, num(se));
            }
            let all: Map<String, Value> = c.fit.estimates.iter().map(|e| (e.name.clone(), num(e.value))).collect();
            let o = c.fit.noise.map(|n| n.objective);
            let mut validation = c.validation.as_ref().map_or(Value::Null, |v| quality_json(&v.quality));
            if let Value::Object(m) = &mut validation {
                m.insert("nrmse".into(), num(Some(c.nrmse)));
            }
            js!({
                "name": c.terms.name(),
                "terms": terms_json(&c.terms),
                "parameters": values,
                "stderr": errors,
                "fit_parameters": all,
                "cost": num(o.map(|o| o.cost)),
                "residuals": o.map(|o| o.residuals),
                "unknowns": o.map(|o| o.unknowns),
                "aic": num(Some(c.aic)),
                "bic": num(Some(c.bic)),
                "validation": validation,
                "status": c.fit.status.name(),
                "status_text": status_line(&c.fit.status),
                "chosen": s.chosen == Some(i),
            })
        })
        .collect();
    let v = js!({
        "candidates": candidates,
        "chosen": s.chosen.map(|i| s.candidates[i].terms.name()),
        "tie": crate::select::TIE,
        "notes": s.notes,
    });
    let mut text = serde_json::to_string_pretty(&v).unwrap_or_else(|_| "{}".into());
    text.push('\n');
    text
}
