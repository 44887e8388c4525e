//! `furuta demo`: every part of the toolkit once, on built-in defaults.
//!
//! Whole or not at all: everything is written into a fresh staging folder beside the
//! output folder and moved there only when all of it was written; a failure removes the
//! staging folder and leaves the output folder as it was (missing, or with the user's files).

use crate::cli::DemoArgs;
use crate::plot::{Curve, Panel, stacked};
use anyhow::{Context, Result, bail};
use furuta_ident::inputs::Inputs;
use furuta_ident::pipeline::{IdentifySettings, identify};
use furuta_ident::synth::{SynthSettings, synthesize};
use furuta_ident::{FitStatus, report};
use furuta_model::state::{THETA0, THETA1};
use furuta_model::{Excitation, Pulse, Tolerances, simulate, table1};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

/// Runs `furuta demo`.
pub fn run(a: &DemoArgs) -> Result<ExitCode> {
    let out = &a.out;
    if out.exists() && !out.is_dir() {
        bail!("--out {}: is a file, not a folder", out.display());
    }
    // The library first: without it there is nothing to stage.
    let library = super::fmu::library(a.library.as_deref())?;
    let staging = Staging::create(out)?;
    let (written, report) = match write_everything(staging.path(), out, &library) {
        Ok(done) => done,
        Err(e) => {
            staging.discard();
            return Err(e);
        }
    };
    staging.commit(out, written.iter().map(|(name, _)| name.as_str()))?;
    print!("{report}");
    println!("Files:");
    for (name, what) in &written {
        println!("  {:<28} {what}", out.join(name).display());
    }
    println!(
        "Rigs driven by a current or a voltage (drive = \"current\" | \"voltage\" in a parameter file, \
         e.g. Quanser's QUBE-Servo 2): docs/parameter-files.md and resources/rigs/ in the source tree."
    );
    Ok(ExitCode::SUCCESS)
}

/// A folder of this process's own, beside the output folder, that the demo writes into.
struct Staging {
    dir: PathBuf,
}

impl Staging {
    /// Creates `.<name>.demo-<pid>` in the nearest existing folder above `out` (the same
    /// file system, so the final moves are renames).
    fn create(out: &Path) -> Result<Staging> {
        let name = out.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
        let mut base = out.parent().map(Path::to_path_buf).unwrap_or_default();
        while !base.as_os_str().is_empty() && !base.exists() {
            base = base.parent().map(Path::to_path_buf).unwrap_or_default();
        }
        let base = if base.as_os_str().is_empty() { PathBuf::from(".") } else { base };
        if !base.is_dir() {
            bail!("--out {}: {} is a file, not a folder", out.display(), base.display());
        }
        let dir = base.join(format!(".{name}.demo-{}", std::process::id()));
        std::fs::create_dir(&dir)
            .with_context(|| format!("--out {}: cannot create {}", out.display(), dir.display()))?;
        Ok(Staging { dir })
    }

    fn path(&self) -> &Path {
        &self.dir
    }

    /// Removes the staging folder and everything the demo wrote into it.
    fn discard(self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }

    /// Moves the staged files into `out`: the whole folder when `out` does not exist, else
    /// file by file after checking that none of their names is taken by a folder in `out`.
    fn commit<'a>(self, out: &Path, names: impl Iterator<Item = &'a str>) -> Result<()> {
        let result = (|| -> Result<()> {
            if !out.exists() {
                if let Some(parent) = out.parent().filter(|p| !p.as_os_str().is_empty()) {
                    std::fs::create_dir_all(parent).with_context(|| format!("cannot create {}", parent.display()))?;
                }
                return std::fs::rename(&self.dir, out)
                    .with_context(|| format!("--out {}: cannot move {} there", out.display(), self.dir.display()));
            }
            let names: Vec<&str> = names.collect();
            if let Some(taken) = names.iter().map(|n| out.join(n)).find(|p| p.is_dir()) {
                bail!("--out {}: {} is a folder; the demo writes a file of that name", out.display(), taken.display());
            }
            for name in names {
                let target = out.join(name);
                std::fs::rename(self.dir.join(name), &target)
                    .with_context(|| format!("cannot write {}", target.display()))?;
            }
            std::fs::remove_dir(&self.dir).with_context(|| format!("cannot remove {}", self.dir.display()))
        })();
        if result.is_err() {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
        result
    }
}

/// The torque limit of the demo's swing-up [N·m].
const SWING_UP_MAX_TORQUE: f64 = 0.2;
/// The controller rate of the demo's swing-up [Hz].
const SWING_UP_RATE: f64 = 1000.0;
/// The length of the demo's swing-up [s]: that of `furuta simulate --controller swing-up`.
const SWING_UP_STOP: f64 = super::simulate::SWING_UP_STOP;

/// Table I under the energy swing-up with the LQR catch (as `furuta simulate --controller
/// swing-up` runs it), from hanging at rest, 1 ms output.
fn swing_up_run() -> Result<furuta_model::Trajectory> {
    use furuta_model::{Lqr, LqrWeights, SwingUp, SwingUpSettings, simulate_closed_loop};
    let p = table1();
    let period = 1.0 / SWING_UP_RATE;
    let lqr = Lqr::design(&p, &LqrWeights::default(), period)?;
    let mut c = SwingUp::new(&p, SwingUpSettings::for_rig(&p, SWING_UP_MAX_TORQUE), lqr)?;
    let x0 = [0.0, 0.0, std::f64::consts::PI, 0.0];
    Ok(simulate_closed_loop(&p, &mut c, x0, SWING_UP_STOP, 1e-3, period, Tolerances::default())?.trajectory)
}

/// Writes every file of the demo into `dir` (to be moved to `out`); returns the files
/// (name, what it is) and the text to print.
fn write_everything(dir: &Path, out: &Path, library: &super::fmu::Library) -> Result<(Vec<(String, String)>, String)> {
    use std::fmt::Write as _;
    let path = |name: &str| -> PathBuf { dir.join(name) };
    // The demo reads no file: no output can be one of its inputs.
    let none = Inputs::new();
    let mut written: Vec<(String, String)> = Vec::new();
    let mut report = String::new();

    // 1. The FMU, with Table I as its defaults.
    super::fmu::write_fmu(library, &furuta_fmu::Defaults::table1(), &path("Furuta.fmu"), &none)?;
    written.push((
        "Furuta.fmu".into(),
        "the FMI 2.0 Co-Simulation and Model Exchange FMU (load it in FMPy, Simulink, OpenModelica)".into(),
    ));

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
    let csv = super::trajectory::trajectory_csv(&tr);
    crate::output::write_atomic(&path("paper_experiment.csv"), csv.as_bytes(), &none)?;
    written
        .push(("paper_experiment.csv".into(), "the paper's open-loop experiment (Table I, Fig. 4), simulated".into()));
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
        let fig = format!("paper_experiment.{ext}");
        stacked(&path(&fig), "The paper's experiment: 0.17 N·m for 0.2 s (Table I)", &panels, &none)?;
        written.push((fig, "its figure, the layout of the paper's Fig. 4".into()));
    }
    super::animate::write_simulation_page(
        &path("pendulum.html"),
        "paper's experiment",
        &tr,
        &table1(),
        "The paper's experiment in 3-D (Table I)",
        &none,
    )?;
    written.push(("pendulum.html".into(), "its 3-D animation: open it in a browser (no network needed)".into()));

    // 2b. A controller in the loop: the energy swing-up from hanging at rest and the LQR's catch.
    let swing_up = swing_up_run()?;
    super::animate::write_simulation_page(
        &path("swing_up.html"),
        "swing-up",
        &swing_up,
        &table1(),
        &format!("Energy swing-up and LQR catch, |τ| ≤ {SWING_UP_MAX_TORQUE} N·m (Table I)"),
        &none,
    )?;
    written.push((
        "swing_up.html".into(),
        "the swing-up from hanging at rest and its catch upright in 3-D (furuta simulate --controller swing-up)".into(),
    ));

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
    crate::output::write_atomic(&path("synthetic_log.csv"), log.to_csv_string().as_bytes(), &none)?;
    written.push((
        "synthetic_log.csv".into(),
        "a 10 s, 1 kHz synthetic rig log (multisine torque, quantised encoders)".into(),
    ));

    // 4. Its identification.
    let start = Instant::now();
    let fit = identify(std::slice::from_ref(&log), &IdentifySettings::default(), &mut |_| {})?;
    let fit_time = start.elapsed();
    none.write_file(&path("fit.json"), report::json(&fit))?;
    written.push(("fit.json".into(), "the fit as JSON".into()));
    if !matches!(fit.status, FitStatus::NotIdentifiable { .. }) {
        none.write_file(&path("fit.toml"), report::parameter_file(&fit))?;
        written.push((
            "fit.toml".into(),
            format!("the fitted parameters (furuta fmu --params {})", out.join("fit.toml").display()),
        ));
        for ext in ["svg", "png"] {
            let fig = format!("fit.{ext}");
            crate::plot::fit_figure(std::slice::from_ref(&log), &fit, &path(&fig), &none)?;
            written.push((fig, "measured vs simulated angles and their errors (Figs. 10, 11)".into()));
        }
    }

    writeln!(
        report,
        "The paper's experiment: θ0(3 s) = {:.6} rad, θ1(3 s) = {:.6} rad ({:.2} ms)",
        tr.x[3000][THETA0],
        tr.x[3000][THETA1],
        sim_time.as_secs_f64() * 1e3
    )?;
    writeln!(report)?;
    writeln!(
        report,
        "Identification of the synthetic log ({:.0} ms, status {}):",
        fit_time.as_secs_f64() * 1e3,
        fit.status.name()
    )?;
    writeln!(report, "{:<5} {:>13} {:>13} {:>12} {:>9}  unit", "name", "true", "identified", "std. error", "error")?;
    for e in fit.estimates.iter().filter(|e| !e.fixed) {
        let Ok(t) = truth.get(&e.name) else { continue };
        match e.value {
            Some(v) => writeln!(
                report,
                "{:<5} {:>13.6e} {:>13.6e} {:>12} {:>+8.3}%  {}",
                e.name,
                t,
                v,
                e.stderr.map_or("-".into(), |s| format!("{s:.2e}")),
                100.0 * (v - t) / t,
                e.unit
            )?,
            None => writeln!(
                report,
                "{:<5} {:>13.6e} {:>13} {:>12} {:>9}  {}",
                e.name, t, "not identified", "-", "-", e.unit
            )?,
        }
    }
    writeln!(
        report,
        "NRMSE over the range: {:.3} s prediction θ0 {:.4} %, θ1 {:.4} %; free run over the whole log θ0 {:.2} %, θ1 {:.2} %",
        fit.quality.prediction_horizon,
        100.0 * fit.quality.nrmse_theta0_prediction,
        100.0 * fit.quality.nrmse_theta1_prediction,
        100.0 * fit.quality.nrmse_theta0,
        100.0 * fit.quality.nrmse_theta1
    )?;
    writeln!(
        report,
        "(the free run drifts: the rig's motion is nearly chaotic and the log's torque noise is not in the model)"
    )?;
    writeln!(report)?;
    Ok((written, report))
}
