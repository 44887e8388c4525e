//! The designed excitation against the flat multisine of the same RMS torque, over seeded
//! synthetic logs identified with the default estimator.
//!
//! The design point is the example rig ([`furuta_ident::synth::example_rig`]) with ×4
//! encoders of 500 and 1024 lines and 1 mN·m of unlogged torque noise; the limits are
//! `furuta design`'s defaults (0.1 N·m, 20 rad/s, arm in ±3 rad; `--keep-hanging` adds the
//! pendulum kept below the top). The design targets b1 and fc1 (D-optimal). For each seed
//! a log driven by the designed signal and one driven by the flat multisine of the band at the
//! designed signal's RMS torque are synthesised (the seed drives their torque noise) and
//! identified with `IdentifySettings::default()`, as `furuta identify` does; so is a log driven
//! by a pulse train (0.08 N·m, 0.15 s, period 2 s) for the honesty of the reported errors.
//!
//! Per parameter it prints the RMS error of each signal's fits (and the designed fits' mean error), the ratio of the two, and
//! the design's predicted standard error (the Cramér–Rao bound at the design point) against
//! the designed logs' RMS error; then the limits every designed log reached (its true states
//! and commanded torque); then, per signal, the RMS of the fits' reported standard errors
//! against their RMS errors. The output is Markdown; `--json FILE` writes the figures too.
//!
//! `cargo run --release -p furuta-ident --example design_accuracy [--seeds N] [--duration S]
//! [--evaluations N] [--keep-hanging] [--json FILE]`
use std::process::ExitCode;
use std::time::Instant;

use furuta_ident::design::{DesignPoint, DesignSettings, Limits, Reached, design};
use furuta_ident::pipeline::{IdentifySettings, identify};
use furuta_ident::synth::{example_rig, synthesize_with_truth};
use furuta_model::Excitation;
use serde_json::json;

/// The command line, parsed.
struct Options {
    /// Seeds per signal (1 ..= seeds).
    seeds: u64,
    /// Log length [s].
    duration: f64,
    /// Evaluations of the design's criterion.
    evaluations: usize,
    /// Keep the pendulum below the top.
    keep_hanging: bool,
    /// Where to write the JSON, if anywhere.
    json: Option<String>,
}

/// Parses the arguments after the program name; the error says which one is wrong.
fn parse(args: &[String]) -> Result<Options, String> {
    let mut o = Options { seeds: 10, duration: 20.0, evaluations: 150, keep_hanging: false, json: None };
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut value = || it.next().cloned().ok_or_else(|| format!("{a} needs a value"));
        match a.as_str() {
            "--seeds" => {
                let v = value()?;
                o.seeds = v.parse().ok().filter(|&n| n > 0).ok_or(format!("--seeds {v}: give a whole number ≥ 1"))?;
            }
            "--duration" => {
                let v = value()?;
                o.duration =
                    v.parse().ok().filter(|&d: &f64| d > 0.0).ok_or(format!("--duration {v}: give seconds > 0"))?;
            }
            "--evaluations" => {
                let v = value()?;
                o.evaluations =
                    v.parse().ok().filter(|&n| n > 0).ok_or(format!("--evaluations {v}: give a whole number ≥ 1"))?;
            }
            "--keep-hanging" => o.keep_hanging = true,
            "--json" => o.json = Some(value()?),
            _ => return Err(format!("unknown argument {a}")),
        }
    }
    Ok(o)
}

/// RMS of `v`.
fn rms(v: &[f64]) -> f64 {
    (v.iter().map(|e| e * e).sum::<f64>() / v.len().max(1) as f64).sqrt()
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let o = match parse(&args) {
        Ok(o) => o,
        Err(e) => {
            eprintln!(
                "design_accuracy: {e}\nusage: design_accuracy [--seeds N] [--duration S] [--evaluations N] \
                 [--keep-hanging] [--json FILE]"
            );
            return ExitCode::from(2);
        }
    };
    let point = DesignPoint { parameters: example_rig(), lines0: 500, lines1: 1024, torque_noise: 1e-3 };
    let limits = Limits { max_input: 0.1, max_arm_speed: 20.0, arm_range: [-3.0, 3.0], keep_hanging: o.keep_hanging };
    let mut settings = DesignSettings::new(point, o.duration, 1000.0, limits);
    settings.evaluations = o.evaluations;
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
        "Design for {} s at 1 kHz, targets b1, fc1 (D-optimal), {} evaluations in {design_s:.1} s; RMS torque {rms_tau:.4} \
         N·m, peak {:.4} N·m; {} seeds per signal, each fitted with `IdentifySettings::default()`.\n",
        o.duration, d.evaluations, d.designed.reached.peak_input, o.seeds
    );
    let signals = [
        ("designed", d.designed.excitation.clone()),
        (
            "flat multisine",
            Excitation::Multisine { rms: rms_tau, f_min: settings.f_min, f_max: settings.f_max, count: settings.count },
        ),
        ("pulse train", Excitation::PulseTrain { amplitude: 0.08, period: 2.0, width: 0.15 }),
    ];
    let free = &settings.free;
    let truth_p = settings.point.parameters;
    // errors[signal][parameter] over the seeds [% of the true value].
    let mut errors = vec![vec![Vec::new(); free.len()]; signals.len()];
    // reported[signal][parameter]: the fits' reported standard errors [% of the true value].
    let mut reported = vec![vec![Vec::new(); free.len()]; signals.len()];
    let mut failures = Vec::new();
    let mut violations = Vec::new();
    let mut worst: Option<Reached> = None;
    let mut fit_seconds = Vec::new();
    for seed in 1..=o.seeds {
        for (si, (name, excitation)) in signals.iter().enumerate() {
            let s = settings.synth(excitation.clone(), seed);
            let (log, truth) = match synthesize_with_truth(&s) {
                Ok(v) => v,
                Err(e) => {
                    failures.push(format!("{name}, seed {seed}: synth: {e}"));
                    continue;
                }
            };
            if si == 0 {
                let r = Reached::of(&truth.x, &log.tau[..log.tau.len() - 1]);
                for v in r.violations(&limits) {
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
                    },
                });
            }
            let t0 = Instant::now();
            let fit = identify(&[log], &IdentifySettings::default(), &mut |_| {});
            fit_seconds.push(t0.elapsed().as_secs_f64());
            match fit {
                Ok(fit) => {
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
    println!(
        "| param | RMS error designed [%] | mean error designed [%] | RMS error flat [%] | flat / designed | predicted σ \
         designed [%] | predicted / RMS designed | predicted σ flat [%] | predicted / RMS flat |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    let mut rows = Vec::new();
    for (j, &id) in free.iter().enumerate() {
        let (a, b) = (rms(&errors[0][j]), rms(&errors[1][j]));
        let pd = 100.0 * predicted[j] / truth_p[id];
        let pf = 100.0 * predicted_flat[j] / truth_p[id];
        let target = settings.targets.contains(&id);
        let mark = |ok: bool| if target && !ok { " ✗" } else { "" };
        println!(
            "| {}{} | {a:.3} | {:.3} | {b:.3} | {:.2}{} | {pd:.3} | {:.2}{} | {pf:.3} | {:.2} |",
            id.name(),
            if target { " *" } else { "" },
            errors[0][j].iter().sum::<f64>() / errors[0][j].len().max(1) as f64,
            b / a,
            mark(b / a >= 1.5),
            pd / a,
            mark((0.7..=1.5).contains(&(pd / a))),
            pf / b
        );
        rows.push(json!({
            "name": id.name(), "target": target,
            "rms_error_designed_pct": a, "rms_error_flat_pct": b,
            "mean_error_designed_pct": errors[0][j].iter().sum::<f64>() / errors[0][j].len().max(1) as f64,
            "predicted_std_designed_pct": pd, "predicted_std_flat_pct": pf,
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
    for f in &failures {
        println!("- failure: {f}");
    }
    let mean_fit = fit_seconds.iter().sum::<f64>() / fit_seconds.len().max(1) as f64;
    println!("\nMean fit time {mean_fit:.1} s over {} fits.", fit_seconds.len());
    if let Some(path) = &o.json {
        let v = json!({
            "seeds": o.seeds, "duration": o.duration, "design_seconds": design_s, "rms_torque": rms_tau,
            "parameters": rows, "reported": honesty, "violations": violations, "failures": failures,
        });
        if let Err(e) = std::fs::write(path, serde_json::to_string_pretty(&v).unwrap_or_default()) {
            eprintln!("design_accuracy: {path}: {e}");
            return ExitCode::FAILURE;
        }
    }
    if failures.is_empty() { ExitCode::SUCCESS } else { ExitCode::FAILURE }
}
