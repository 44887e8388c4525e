//! The designed excitation against the flat multisine of the same RMS torque, over seeded
//! synthetic logs identified with the default estimator.
//!
//! The design point is the example rig ([`furuta_ident::synth::example_rig`]) with ×4
//! encoders of 500 and 1024 lines and 1 mN·m of unlogged torque noise; the limits are
//! `furuta design`'s defaults (0.1 N·m, 20 rad/s, arm in ±3 rad; `--keep-hanging` adds the
//! pendulum kept below the top). The design targets b1 and fc1 (D-optimal). For each seed
//! a log driven by the designed signal and one driven by the flat multisine of the band at the
//! designed signal's RMS torque are synthesised (the seed drives their torque noise and places
//! each encoder's zero within one count, [`furuta_ident::synth::SynthSettings::with_encoder_zeros`]) and
//! identified with `IdentifySettings::default()`, as `furuta identify` does; so are a log driven
//! by a pulse train (0.08 N·m, 0.15 s, period 2 s) for the honesty of the reported errors, and
//! one driven by the flat multisine at the largest RMS that keeps the limits (the design's
//! `limited_multisine`), the signal the rig could play without a design.
//!
//! Per parameter it prints the RMS error of each signal's fits (and the designed fits' mean error), the ratio of the two, and
//! the design's predicted standard error (the Cramér–Rao bound at the design point) against
//! the designed logs' RMS error; then the limits every designed log reached (its true states
//! and commanded torque); then, per signal, the RMS of the fits' reported standard errors
//! against their RMS errors. The output is Markdown; `--json FILE` writes the figures too.
//!
//! `cargo run --release -p furuta-ident --example design_accuracy [--seeds N] [--duration S]
//! [--evaluations N] [--keep-hanging] [--params RIG.toml] [--hold S] [--band F_MIN,F_MAX,COUNT] [--horizon S] [--max-held F] [--json FILE]`
//!
//! `--params` designs for a rig's parameter file (its encoder lines where it gives them)
//! instead of the example rig; `--hold` designs steps held that long instead of a multisine;
//! `--band` sets the multisine's band and number of sines; `--horizon` fits with that shooting
//! horizon instead of the default; `--max-held` gives the design that held-arm limit (the
//! largest fraction of the samples with |θ̇0| < 2ε; none by default).
use std::process::ExitCode;
use std::time::Instant;

use clap::Parser;
use furuta_ident::design::{DesignPoint, DesignSettings, Limits, Reached, SignalKind, design};
use furuta_ident::pipeline::{IdentifySettings, identify};
use furuta_ident::synth::{example_rig, synthesize_with_truth};
use furuta_model::Excitation;
use serde_json::json;

/// The command line, parsed.
#[derive(Debug, Parser)]
#[command(
    name = "design_accuracy",
    about = "The designed excitation against the flat multisine of the same RMS torque",
    args_override_self = true
)]
struct Options {
    /// Seeds per signal (1 ..= seeds).
    #[arg(long, value_name = "N", default_value_t = 10, value_parser = whole::<u64>("seeds"))]
    seeds: u64,
    /// Log length [s].
    #[arg(long, value_name = "S", default_value_t = 20.0, value_parser = seconds("duration"))]
    duration: f64,
    /// Evaluations of the design's criterion.
    #[arg(long, value_name = "N", default_value_t = 150, value_parser = whole::<usize>("evaluations"))]
    evaluations: usize,
    /// Keep the pendulum below the top.
    #[arg(long)]
    keep_hanging: bool,
    /// Where to write the JSON, if anywhere.
    #[arg(long, value_name = "FILE")]
    json: Option<String>,
    /// The rig's parameter file (TOML), if not the example rig.
    #[arg(long, value_name = "RIG.toml")]
    params: Option<String>,
    /// Hold period of a piecewise-constant design [s], if not a multisine.
    #[arg(long, value_name = "S", value_parser = seconds("hold"))]
    hold: Option<f64>,
    /// The band [Hz] and the number of its sines, if not 0.2–4 Hz and 20.
    #[arg(long, value_name = "F_MIN,F_MAX,COUNT", value_parser = band)]
    band: Option<(f64, f64, usize)>,
    /// Shooting horizon of the fits [s], if not the default.
    #[arg(long, value_name = "S", value_parser = seconds("horizon"))]
    horizon: Option<f64>,
    /// The design's held-arm limit (fraction of the samples), if any.
    #[arg(long, value_name = "F", value_parser = fraction)]
    max_held: Option<f64>,
}

/// The parser of option `--name`: a whole number ≥ 1.
fn whole<T: std::str::FromStr + PartialOrd + From<u8>>(
    name: &'static str,
) -> impl Fn(&str) -> Result<T, String> + Clone {
    move |v| v.parse().ok().filter(|n| *n > T::from(0)).ok_or(format!("--{name} {v}: give a whole number ≥ 1"))
}

/// The parser of option `--name`: seconds > 0.
fn seconds(name: &'static str) -> impl Fn(&str) -> Result<f64, String> + Clone {
    move |v| v.parse().ok().filter(|&d: &f64| d > 0.0).ok_or(format!("--{name} {v}: give seconds > 0"))
}

/// `--max-held`: a fraction 0 to 1.
fn fraction(v: &str) -> Result<f64, String> {
    v.parse().ok().filter(|f: &f64| (0.0..=1.0).contains(f)).ok_or(format!("--max-held {v}: give a fraction 0 to 1"))
}

/// `--band`: F_MIN,F_MAX,COUNT (Hz, Hz, sines).
fn band(v: &str) -> Result<(f64, f64, usize), String> {
    let parts: Vec<&str> = v.split(',').collect();
    let bad = || format!("--band {v}: give F_MIN,F_MAX,COUNT (Hz, Hz, sines)");
    if parts.len() != 3 {
        return Err(bad());
    }
    Ok((
        parts[0].parse().map_err(|_| bad())?,
        parts[1].parse().map_err(|_| bad())?,
        parts[2].parse().map_err(|_| bad())?,
    ))
}

/// RMS of `v`.
fn rms(v: &[f64]) -> f64 {
    (v.iter().map(|e| e * e).sum::<f64>() / v.len().max(1) as f64).sqrt()
}

fn main() -> ExitCode {
    let o = Options::parse();
    let mut point = DesignPoint::torque_rig(example_rig());
    if let Some(path) = &o.params {
        let file = match std::fs::read_to_string(path)
            .map_err(|e| e.to_string())
            .and_then(|t| furuta_model::ParameterFile::torque_from_toml_str(&t).map_err(|e| e.to_string()))
        {
            Ok(f) => f,
            Err(e) => {
                eprintln!("design_accuracy: {path}: {e}");
                return ExitCode::from(2);
            }
        };
        point.parameters = file.parameters;
        let lines = |j: usize, default: u32| file.cpr[j].and_then(|c| u32::try_from(c).ok()).unwrap_or(default);
        (point.lines0, point.lines1) = (lines(0, 500), lines(1, 1024));
    }
    let limits = Limits { max_input: 0.1, max_arm_speed: 20.0, arm_range: [-3.0, 3.0], keep_hanging: o.keep_hanging };
    let mut settings = DesignSettings::new(point, o.duration, 1000.0, limits);
    settings.evaluations = o.evaluations;
    settings.max_held = o.max_held;
    if let Some(hold) = o.hold {
        settings.signal = SignalKind::Steps { hold };
    }
    if let Some((f_min, f_max, count)) = o.band {
        (settings.f_min, settings.f_max, settings.count) = (f_min, f_max, count);
    }
    let start = Instant::now();
    let d = match design(&settings) {
        Ok(d) => d,
        Err(e) => {
            eprintln!("design_accuracy: design: {e}");
            return ExitCode::FAILURE;
        }
    };
    let design_s = start.elapsed().as_secs_f64();
    let rms_tau = d.designed.reached.rms_input;
    println!(
        "{}: design for {} s at 1 kHz, targets b1, fc1 (D-optimal), {} evaluations in {design_s:.1} s; RMS torque {rms_tau:.4} \
         N·m, peak {:.4} N·m; {} seeds per signal, each fitted with `IdentifySettings::default()`.\n",
        d.designed.name, o.duration, d.evaluations, d.designed.reached.peak_input, o.seeds
    );
    let mut signals = vec![
        ("designed", d.designed.excitation.clone()),
        (
            "flat multisine",
            Excitation::Multisine { rms: rms_tau, f_min: settings.f_min, f_max: settings.f_max, count: settings.count },
        ),
        ("pulse train", Excitation::PulseTrain { amplitude: 0.08, period: 2.0, width: 0.15 }),
    ];
    // The flat multisine at the limits, when one keeps them: index 3.
    if let Some(l) = &d.limited_multisine {
        signals.push(("flat at limits", l.excitation.clone()));
    }
    let limited = signals.len() > 3;
    // Limits broken by the flat multisine at the limits' own logs.
    let mut limited_violations = Vec::new();
    let free = &settings.free;
    let truth_p = settings.point.parameters;
    // errors[signal][parameter] over the seeds [% of the true value].
    let mut errors = vec![vec![Vec::new(); free.len()]; signals.len()];
    // reported[signal][parameter]: the fits' reported standard errors [% of the true value].
    let mut reported = vec![vec![Vec::new(); free.len()]; signals.len()];
    // Per signal: the fits' disturbance torque estimates [N·m] and the fraction of samples at
    // which the true arm speed is below the Coulomb law's velocity scale ε (the arm held by
    // its friction).
    let mut sigma_tau = vec![Vec::new(); signals.len()];
    let mut held = vec![Vec::new(); signals.len()];
    let mut held2 = vec![Vec::new(); signals.len()];
    let mut failures = Vec::new();
    let mut violations = Vec::new();
    let mut worst: Option<Reached> = None;
    let mut fit_seconds = Vec::new();
    let mut fit_settings = IdentifySettings::default();
    if let Some(h) = o.horizon {
        fit_settings.output_error.horizons = vec![h];
    }
    // Every seed's log of every signal and its fit, on every core: the jobs are independent, and
    // the figures below take them in seed and signal order whatever the threads' timing.
    let jobs: Vec<(u64, usize)> = (1..=o.seeds).flat_map(|seed| (0..signals.len()).map(move |si| (seed, si))).collect();
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get()).clamp(1, jobs.len().max(1));
    let mut runs = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|t| {
                let (jobs, signals, settings, fit_settings) = (&jobs, &signals, &settings, &fit_settings);
                scope.spawn(move || {
                    (t..jobs.len())
                        .step_by(threads)
                        .map(|k| {
                            let (seed, si) = jobs[k];
                            let s = settings.synth(signals[si].1.clone(), seed).with_encoder_zeros(seed);
                            let run = synthesize_with_truth(&s).map(|(log, truth)| {
                                let t0 = Instant::now();
                                let fit = identify(std::slice::from_ref(&log), fit_settings, &mut |_| {});
                                (log, truth, fit, t0.elapsed().as_secs_f64())
                            });
                            (k, run)
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        let mut all: Vec<_> = handles.into_iter().flat_map(|h| h.join().expect("a fitting thread")).collect();
        all.sort_by_key(|(k, _)| *k);
        all.into_iter().map(|(_, run)| run)
    });
    for seed in 1..=o.seeds {
        for (si, (name, _)) in signals.iter().enumerate() {
            let (log, truth, fit, seconds) = match runs.next().expect("one run per job") {
                Ok(v) => v,
                Err(e) => {
                    failures.push(format!("{name}, seed {seed}: synth: {e}"));
                    continue;
                }
            };
            let slow = truth.x.iter().filter(|x| x[1].abs() < truth_p.eps).count();
            held[si].push(slow as f64 / truth.x.len() as f64);
            let slow2 = truth.x.iter().filter(|x| x[1].abs() < furuta_ident::design::HELD_SPEED * truth_p.eps).count();
            held2[si].push(slow2 as f64 / truth.x.len() as f64);
            if si == 3 {
                let r = Reached::of(&truth.x, &log.tau[..log.tau.len() - 1], 0.0);
                limited_violations.extend(
                    r.violations(&limits, furuta_model::DriveKind::Torque)
                        .into_iter()
                        .map(|v| format!("seed {seed}: {v}")),
                );
            }
            if si == 0 {
                let r = Reached::of(
                    &truth.x,
                    &log.tau[..log.tau.len() - 1],
                    furuta_ident::design::HELD_SPEED * truth_p.eps,
                );
                for v in r.violations(&limits, furuta_model::DriveKind::Torque) {
                    violations.push(format!("seed {seed}: {v}"));
                }
                worst = Some(match worst {
                    None => r,
                    Some(w) => Reached {
                        peak_input: w.peak_input.max(r.peak_input),
                        rms_input: w.rms_input.max(r.rms_input),
                        peak_arm_speed: w.peak_arm_speed.max(r.peak_arm_speed),
                        arm: [w.arm[0].min(r.arm[0]), w.arm[1].max(r.arm[1])],
                        peak_swing: w.peak_swing.max(r.peak_swing),
                        over_the_top: w.over_the_top || r.over_the_top,
                        held: w.held.max(r.held),
                    },
                });
            }
            fit_seconds.push(seconds);
            match fit {
                Ok(fit) => {
                    if let Some(n) = &fit.noise {
                        sigma_tau[si].push(n.process_torque_std);
                    }
                    for (j, &id) in free.iter().enumerate() {
                        let e = fit.estimates.iter().find(|e| e.name == id.name());
                        match e.and_then(|e| e.value) {
                            Some(v) => errors[si][j].push(100.0 * (v - truth_p[id]) / truth_p[id]),
                            None => failures.push(format!("{name}, seed {seed}: {id} not determined")),
                        }
                        if let Some(se) = e.and_then(|e| e.stderr) {
                            reported[si][j].push(100.0 * se / truth_p[id]);
                        }
                    }
                }
                Err(e) => failures.push(format!("{name}, seed {seed}: fit: {e}")),
            }
        }
    }
    let predicted: Vec<f64> = d.designed.std.clone().unwrap_or_else(|_| vec![f64::NAN; free.len()]);
    let predicted_flat: Vec<f64> = d.default_multisine.std.clone().unwrap_or_else(|_| vec![f64::NAN; free.len()]);
    let predicted_limited: Vec<f64> =
        d.limited_multisine.as_ref().and_then(|l| l.std.clone().ok()).unwrap_or_else(|| vec![f64::NAN; free.len()]);
    println!(
        "| param | RMS error designed [%] | mean error designed [%] | RMS error flat [%] | flat / designed | predicted σ \
         designed [%] | predicted / RMS designed | predicted σ flat [%] | predicted / RMS flat | RMS error flat at \
         limits [%] | at limits / designed | predicted / RMS at limits |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    let mut rows = Vec::new();
    for (j, &id) in free.iter().enumerate() {
        let (a, b) = (rms(&errors[0][j]), rms(&errors[1][j]));
        let pd = 100.0 * predicted[j] / truth_p[id];
        let pf = 100.0 * predicted_flat[j] / truth_p[id];
        let target = settings.targets.contains(&id);
        let mark = |ok: bool| if target && !ok { " ✗" } else { "" };
        let c = if limited { rms(&errors[3][j]) } else { f64::NAN };
        let pl = 100.0 * predicted_limited[j] / truth_p[id];
        println!(
            "| {}{} | {a:.3} | {:.3} | {b:.3} | {:.2}{} | {pd:.3} | {:.2}{} | {pf:.3} | {:.2} | {c:.3} | {:.2} | {:.2} |",
            id.name(),
            if target { " *" } else { "" },
            errors[0][j].iter().sum::<f64>() / errors[0][j].len().max(1) as f64,
            b / a,
            mark(b / a >= 1.5),
            pd / a,
            mark((0.7..=1.5).contains(&(pd / a))),
            pf / b,
            c / a,
            pl / c
        );
        rows.push(json!({
            "name": id.name(), "target": target,
            "rms_error_designed_pct": a, "rms_error_flat_pct": b, "rms_error_limited_pct": c,
            "mean_error_designed_pct": errors[0][j].iter().sum::<f64>() / errors[0][j].len().max(1) as f64,
            "predicted_std_designed_pct": pd, "predicted_std_flat_pct": pf, "predicted_std_limited_pct": pl,
        }));
    }
    println!("\n(* target; ✗ a target missing flat/designed ≥ 1.5 or predicted/RMS within 0.7–1.5)\n");
    println!(
        "The fits' reported standard errors (RMS over the seeds) against their RMS errors, per signal \
         (honest: RMS error / reported within 0.7–1.5):\n"
    );
    print!("| param |");
    for (name, _) in &signals {
        print!(" {name}: RMS error [%] | reported σ [%] | error / reported |");
    }
    println!();
    println!("|---|{}", "---|---|---|".repeat(signals.len()));
    let mut honesty = Vec::new();
    for (j, &id) in free.iter().enumerate() {
        print!("| {} |", id.name());
        let mut row = Vec::new();
        for si in 0..signals.len() {
            let (a, r) = (rms(&errors[si][j]), rms(&reported[si][j]));
            print!(" {a:.3} | {r:.3} | {:.2} |", a / r);
            row.push(json!({"signal": signals[si].0, "rms_error_pct": a, "reported_std_pct": r}));
        }
        println!();
        honesty.push(json!({"name": id.name(), "signals": row}));
    }
    println!();
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    for (si, (name, _)) in signals.iter().enumerate() {
        let (lo, hi) = sigma_tau[si].iter().fold((f64::INFINITY, 0.0_f64), |(a, b), &v| (a.min(v), b.max(v)));
        println!(
            "{name}: disturbance torque found {:.3e} N·m mean, {lo:.3e}–{hi:.3e} (true {:.1e}); the arm slower than ε \
             = {} rad/s at {:.1} % of the samples, slower than 2ε at {:.1} %",
            mean(&sigma_tau[si]),
            settings.point.torque_noise,
            truth_p.eps,
            100.0 * mean(&held[si]),
            100.0 * mean(&held2[si])
        );
    }
    println!();
    if let Some(w) = worst {
        println!(
            "Limits over the {} designed logs (true states, commanded torque): peak |τ| {:.4} N·m (limit 0.1), peak |θ̇0| \
             {:.3} rad/s (limit 20), θ0 in [{:.3}, {:.3}] rad (limit ±3), largest swing {:.3} rad from hanging, over the \
             top: {}; {} violations",
            o.seeds,
            w.peak_input,
            w.peak_arm_speed,
            w.arm[0],
            w.arm[1],
            w.peak_swing,
            if w.over_the_top { "yes" } else { "no" },
            violations.len()
        );
    }
    for v in &violations {
        println!("- violation: {v}");
    }
    let flat = &d.default_multisine.reached;
    println!(
        "The flat multisine at the designed RMS (noise-free response): θ0 in [{:.3}, {:.3}] rad, peak |θ̇0| {:.3} rad/s; {} \
         of the limits broken",
        flat.arm[0],
        flat.arm[1],
        flat.peak_arm_speed,
        flat.violations(&limits, furuta_model::DriveKind::Torque).len()
    );
    if let Some(l) = &d.limited_multisine {
        println!(
            "The flat multisine at the limits: RMS {:.4} N·m; {} violations in its {} logs",
            l.reached.rms_input,
            limited_violations.len(),
            o.seeds
        );
    }
    for v in &limited_violations {
        println!("- flat at limits, violation: {v}");
    }
    for f in &failures {
        println!("- failure: {f}");
    }
    let mean_fit = fit_seconds.iter().sum::<f64>() / fit_seconds.len().max(1) as f64;
    println!("\nMean fit time {mean_fit:.1} s over {} fits.", fit_seconds.len());
    if let Some(path) = &o.json {
        let v = json!({
            "seeds": o.seeds, "duration": o.duration, "design_seconds": design_s, "rms_torque": rms_tau,
            "parameters": rows, "reported": honesty, "violations": violations, "failures": failures,
            "limited_violations": limited_violations,
        });
        if let Err(e) = std::fs::write(path, serde_json::to_string_pretty(&v).unwrap_or_default()) {
            eprintln!("design_accuracy: {path}: {e}");
            return ExitCode::FAILURE;
        }
    }
    if failures.is_empty() { ExitCode::SUCCESS } else { ExitCode::FAILURE }
}
