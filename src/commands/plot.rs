//! `furuta plot`: θ0, θ1 and τ over time from trajectory CSV files.

use crate::cli::PlotArgs;
use crate::plot::{Curve, Panel, stacked, wrap};
use anyhow::{Context, Result, bail};
use std::path::Path;
use std::process::ExitCode;

/// The columns of one trajectory file that a figure uses.
#[derive(Debug, Clone, Default)]
pub struct TrajectoryColumns {
    /// Legend name (the file's stem).
    pub name: String,
    /// Times [s].
    pub t: Vec<f64>,
    /// Arm angle θ0 [rad], if present.
    pub theta0: Option<Vec<f64>>,
    /// Pendulum angle θ1 [rad], if present.
    pub theta1: Option<Vec<f64>>,
    /// Torque τ [N·m], if present.
    pub tau: Option<Vec<f64>>,
}

/// Reads `t` and whichever of `theta0`, `theta1`, `tau` a CSV file has.
pub fn read_trajectory(path: &Path) -> Result<TrajectoryColumns> {
    let file = path.display().to_string();
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_path(path)
        .with_context(|| format!("cannot read {file}"))?;
    furuta_ident::inputs::note(path);
    let header = reader.headers().with_context(|| format!("{file}: line 1: no readable header"))?.clone();
    let find = |name: &str| header.iter().position(|h| h.trim_start_matches('\u{feff}') == name);
    let Some(it) = find("t").or_else(|| find("time")) else {
        bail!(
            "{file}: line 1: no `t` (or `time`) column; the header has: {}",
            header.iter().collect::<Vec<_>>().join(", ")
        );
    };
    let cols = [find("theta0"), find("theta1"), find("tau")];
    if cols.iter().all(Option::is_none) {
        bail!("{file}: line 1: none of the columns `theta0`, `theta1`, `tau`");
    }
    let mut out = TrajectoryColumns {
        name: path.file_stem().map_or("trajectory".into(), |s| s.to_string_lossy().into_owned()),
        ..Default::default()
    };
    let mut data: [Vec<f64>; 3] = Default::default();
    for (i, record) in reader.records().enumerate() {
        let record = record.with_context(|| format!("{file}: cannot read line {}", i + 2))?;
        let line = record.position().map_or(i as u64 + 2, |p| p.line());
        let cell = |c: usize| -> Result<f64> {
            let text = record.get(c).with_context(|| format!("{file}: line {line}: column {} is missing", c + 1))?;
            let v: f64 = text
                .parse()
                .with_context(|| format!("{file}: line {line}, column {}: `{text}` is not a number", c + 1))?;
            if !v.is_finite() {
                bail!("{file}: line {line}, column {}: `{text}` is not finite", c + 1);
            }
            Ok(v)
        };
        out.t.push(cell(it)?);
        for (k, c) in cols.iter().enumerate() {
            if let Some(c) = c {
                data[k].push(cell(*c)?);
            }
        }
    }
    if out.t.len() < 2 {
        bail!("{file}: fewer than two rows to plot");
    }
    let [a, b, c] = data;
    out.theta0 = cols[0].map(|_| a);
    out.theta1 = cols[1].map(|_| b);
    out.tau = cols[2].map(|_| c);
    Ok(out)
}

/// Linear interpolation of (t, y) at time `s`, held at the ends.
fn interpolate(t: &[f64], y: &[f64], s: f64) -> f64 {
    let k = t.partition_point(|&v| v <= s);
    if k == 0 {
        return y[0];
    }
    if k >= t.len() {
        return y[t.len() - 1];
    }
    let (t0, t1) = (t[k - 1], t[k]);
    if t1 > t0 { y[k - 1] + (y[k] - y[k - 1]) * (s - t0) / (t1 - t0) } else { y[k] }
}

/// Builds the panels θ0, θ1, τ (and errors against the first trajectory).
pub fn panels(trajs: &[TrajectoryColumns], wrap_angles: bool, errors: bool) -> Vec<Panel> {
    let angle = |v: &Vec<f64>| if wrap_angles { v.iter().map(|&a| wrap(a)).collect() } else { v.clone() };
    type Pick = fn(&TrajectoryColumns) -> Option<&Vec<f64>>;
    let quantities: [(&str, Pick, bool); 3] = [
        ("θ0 [rad]", |t| t.theta0.as_ref(), true),
        ("θ1 [rad]", |t| t.theta1.as_ref(), true),
        ("τ [N·m]", |t| t.tau.as_ref(), false),
    ];
    let mut out = Vec::new();
    for (label, pick, is_angle) in quantities {
        let curves: Vec<Curve> = trajs
            .iter()
            .filter_map(|tr| {
                pick(tr).map(|y| Curve {
                    label: tr.name.clone(),
                    t: tr.t.clone(),
                    y: if is_angle { angle(y) } else { y.clone() },
                })
            })
            .collect();
        if !curves.is_empty() {
            out.push(Panel { y_label: label.into(), curves });
        }
    }
    if errors && trajs.len() > 1 {
        for (label, pick) in
            [("e0 = |θ0 − θ0ref| [rad]", quantities[0].1), ("e1 = |θ1 − θ1ref| [rad]", quantities[1].1)]
        {
            let Some(reference) = pick(&trajs[0]) else { continue };
            let curves: Vec<Curve> = trajs[1..]
                .iter()
                .filter_map(|tr| {
                    pick(tr).map(|y| Curve {
                        label: format!("{} vs {}", tr.name, trajs[0].name),
                        t: trajs[0].t.clone(),
                        y: trajs[0]
                            .t
                            .iter()
                            .zip(reference)
                            .map(|(&s, &r)| (interpolate(&tr.t, y, s) - r).abs())
                            .collect(),
                    })
                })
                .collect();
            if !curves.is_empty() {
                out.push(Panel { y_label: label.into(), curves });
            }
        }
    }
    out
}

/// Runs `furuta plot`.
pub fn run(a: &PlotArgs) -> Result<ExitCode> {
    let trajs = a.inputs.iter().map(|p| read_trajectory(p)).collect::<Result<Vec<_>>>()?;
    stacked(&a.output, &a.title, &panels(&trajs, a.wrap, a.errors))?;
    eprintln!("wrote {}", a.output.display());
    Ok(ExitCode::SUCCESS)
}
