//! `furuta demo`: every part of the toolkit once, on built-in defaults.

use crate::cli::DemoArgs;
use crate::plot::{Curve, Panel, stacked};
use anyhow::{Context, Result};
use furuta_ident::pipeline::{IdentifySettings, identify};
use furuta_ident::synth::{SynthSettings, synthesize};
use furuta_ident::{FitStatus, report};
use furuta_model::state::{THETA0, THETA1};
use furuta_model::{Excitation, Pulse, Tolerances, simulate, table1};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// Runs `furuta demo`.
pub fn run(a: &DemoArgs) -> Result<ExitCode> {
    std::fs::create_dir_all(&a.out).with_context(|| format!("cannot create {}", a.out.display()))?;
    let path = |name: &str| -> PathBuf { a.out.join(name) };
    let mut written: Vec<(PathBuf, &str)> = Vec::new();

    // 1. The FMU, with Table I as its defaults.
    let fmu = path("Furuta.fmu");
    let library = super::fmu::find_library()?;
    super::fmu::write_fmu(&library, &table1(), &fmu)?;
    written.push((fmu, "the FMI 2.0 Co-Simulation and Model Exchange FMU (load it in FMPy, Simulink, OpenModelica)"));

    // 2. The paper's experiment: 0.17 N·m for 0.2 s from rest, hanging; 3 s.
    let start = Instant::now();
    let tr = simulate(
        &table1(),
        [0.0, 0.0, std::f64::consts::PI, 0.0],
        &Excitation::Pulse(Pulse::PAPER),
        3.0,
        1e-3,
        Tolerances::default(),
    )?;
    let sim_time = start.elapsed();
    let csv = super::trajectory_csv(&tr);
    let exp_csv = path("paper_experiment.csv");
    crate::output::write_atomic(&exp_csv, csv.as_bytes())?;
    written.push((exp_csv, "the paper's open-loop experiment (Table I, Fig. 4), simulated"));
    let series = |f: &dyn Fn(usize) -> f64| -> Vec<f64> { (0..tr.t.len()).map(f).collect() };
    let panels = vec![
        Panel {
            y_label: "θ0 [rad]".into(),
            curves: vec![Curve { label: "".into(), t: tr.t.clone(), y: series(&|k| tr.x[k][THETA0]) }],
        },
        Panel {
            y_label: "θ1 [rad]".into(),
            curves: vec![Curve { label: "".into(), t: tr.t.clone(), y: series(&|k| tr.x[k][THETA1]) }],
        },
        Panel {
            y_label: "τ [N·m]".into(),
            curves: vec![Curve { label: "".into(), t: tr.t.clone(), y: tr.tau.clone() }],
        },
    ];
    for ext in ["svg", "png"] {
        let fig = path(&format!("paper_experiment.{ext}"));
        stacked(&fig, "The paper's experiment: 0.17 N·m for 0.2 s (Table I)", &panels)?;
        written.push((fig, "its figure, the layout of the paper's Fig. 4"));
    }
    let page = path("pendulum.html");
    super::animate::write_simulation_page(
        &page,
        "paper's experiment",
        &tr,
        &table1(),
        "The paper's experiment in 3-D (Table I)",
    )?;
    written.push((page, "its 3-D animation: open it in a browser (no network needed)"));

    // 3. A synthetic rig log: friction, ×4 encoders of 500 and 1024 CPR, 1 mN·m torque noise.
    let truth = furuta_ident::synth::example_rig();
    let settings = SynthSettings {
        parameters: truth,
        excitation: Excitation::Multisine { rms: 0.05, f_min: 0.2, f_max: 4.0, count: 20 },
        duration: 10.0,
        seed: 2,
        ..SynthSettings::default()
    };
    let log = synthesize(&settings)?;
    let log_csv = path("synthetic_log.csv");
    crate::output::write_atomic(&log_csv, log.to_csv_string().as_bytes())?;
    written.push((log_csv, "a 10 s, 1 kHz synthetic rig log (multisine torque, quantised encoders)"));

    // 4. Its identification.
    let start = Instant::now();
    let fit = identify(std::slice::from_ref(&log), &IdentifySettings::default(), &mut |_| {})?;
    let fit_time = start.elapsed();
    let json = path("fit.json");
    report::write_file(&json, report::json(&fit))?;
    written.push((json, "the fit as JSON"));
    if !matches!(fit.status, FitStatus::NotIdentifiable { .. }) {
        let toml = path("fit.toml");
        report::write_file(&toml, report::parameter_file(&fit))?;
        written.push((toml, "the fitted parameters (furuta fmu --params out/fit.toml)"));
        for ext in ["svg", "png"] {
            let fig = path(&format!("fit.{ext}"));
            crate::plot::fit_figure(std::slice::from_ref(&log), &fit, &fig)?;
            written.push((fig, "measured vs simulated angles and their errors (Figs. 10, 11)"));
        }
    }

    println!(
        "The paper's experiment: θ0(3 s) = {:.6} rad, θ1(3 s) = {:.6} rad ({:.2} ms)",
        tr.x[3000][THETA0],
        tr.x[3000][THETA1],
        sim_time.as_secs_f64() * 1e3
    );
    println!();
    println!(
        "Identification of the synthetic log ({:.0} ms, status {}):",
        fit_time.as_secs_f64() * 1e3,
        fit.status.name()
    );
    println!("{:<5} {:>13} {:>13} {:>12} {:>9}  unit", "name", "true", "identified", "std. error", "error");
    for e in fit.estimates.iter().filter(|e| !e.fixed) {
        let Ok(t) = truth.get(&e.name) else { continue };
        match e.value {
            Some(v) => println!(
                "{:<5} {:>13.6e} {:>13.6e} {:>12} {:>+8.3}%  {}",
                e.name,
                t,
                v,
                e.stderr.map_or("-".into(), |s| format!("{s:.2e}")),
                100.0 * (v - t) / t,
                e.unit
            ),
            None => println!("{:<5} {:>13.6e} {:>13} {:>12} {:>9}  {}", e.name, t, "not identified", "-", "-", e.unit),
        }
    }
    println!(
        "NRMSE over the range: {:.3} s prediction θ0 {:.4} %, θ1 {:.4} %; free run over the whole log θ0 {:.2} %, θ1 {:.2} %",
        fit.quality.prediction_horizon,
        100.0 * fit.quality.nrmse_theta0_prediction,
        100.0 * fit.quality.nrmse_theta1_prediction,
        100.0 * fit.quality.nrmse_theta0,
        100.0 * fit.quality.nrmse_theta1
    );
    println!(
        "(the free run drifts: the rig's motion is nearly chaotic and the log's torque noise is not in the model)"
    );
    println!();
    println!("Files:");
    for (p, what) in &written {
        println!("  {:<28} {what}", p.display());
    }
    Ok(ExitCode::SUCCESS)
}
