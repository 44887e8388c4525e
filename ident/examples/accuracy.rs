//! Accuracy of `furuta identify` against the Cramér–Rao bound, over seeded synthetic logs.
//!
//! Five cases, each fitted on `--seeds` logs (default 10):
//! - (a) the paper's pulse, 0.17 N·m for 0.2 s from rest hanging down, 6 s, Table I with
//!   b0 = 3.5e-4, fc0 = 1.5e-3, b1 = 1.2e-5, fc1 = 7e-5, ×4 encoders of 500 and 1024 lines,
//!   no torque noise;
//! - (b) the same with 0.5 mN·m of unlogged torque noise;
//! - (c) a multisine on the demo rig ([`furuta_ident::synth::example_rig`], 50 mN·m RMS over
//!   0.2–4 Hz, 10 s, 1 mN·m of torque noise);
//! - (d) a stop-and-go pulse train of ±0.08 N·m (0.15 s pulses, one each way every 2 s),
//!   the parameters of (a), 10 s, 0.5 mN·m;
//! - (e) a drop test with the arm held: the pendulum released 1.6 rad (92°, as the real drop
//!   test of resources/real/) from hanging, 12 s, the parameters of (a); J1, b1 and fc1 free, l1 known.
//!
//! A log without torque noise is the same for every seed; there the seed places each
//! encoder's zero within one count (θ0(0) in [0, Δ0), θ1(0) within ±Δ1/2 of its nominal
//! value), as repeating the experiment would.
//!
//! Per case and parameter it prints the RMS and mean error, the mean reported standard
//! error and the Cramér–Rao bound ([`furuta_ident::crb`], the RMS over the seeds of each
//! log's bound), all in % of the true value, the ratios RMS/CRB, |mean|/RMS and
//! stderr/RMS, and how many seeds meet the accuracy target (docs/accuracy.md: I0, J1, l1 within 0.1 %,
//! b0, fc0 within 2 %, b1, fc1 within 15 %). A ✗ marks a missed target: RMS ≤ 1.5 × CRB, |mean| ≤ 0.5 × RMS, stderr within
//! 0.7–1.5 × RMS, and the accuracy target on every seed of (a), (c) and (d); a † marks a
//! bound above that accuracy target. The output is Markdown.
//!
//! `cargo run --release -p furuta-ident --example accuracy [--seeds N] [--cases a,b,c,d,e]
//! [--process-noise none|auto|VALUE] [--encoders LIST] [--theta1-offset auto|none] [--json FILE]`
//!
//! `--encoders` runs every case once per item of LIST, each `PHASE` or `PHASE@DEG`: the pendulum
//! encoder's count edges at that fraction of a count from its zero, and with `@DEG` its zero set
//! that many degrees off hanging (`SynthSettings::encoder_phase`, `theta1_zero_error`); the arm
//! encoder's phase is drawn from the seed. E.g. `--encoders 0,0.25,0.5,0.75,0.25@0.5`. Without it
//! both encoders' edges sit on the rest, as `furuta synth` places them by default. `--theta1-offset
//! none` fits without the pendulum zero offset.
//!
//! After the per-parameter table it prints a compact one, per case and encoder variant: the
//! seeds whose fit gave no value, then per parameter RMS/CRB / stderr/RMS (docs/accuracy.md quotes it).
//!
//! With the environment variable FURUTA_ACC_DEBUG set, each fit's table goes to standard error.
//!
//! `--process-noise` sets `IdentifySettings.output_error.process_noise` (VALUE: the
//! disturbance torque's standard deviation per sample [N·m]).
use std::f64::consts::PI;
use std::process::ExitCode;
use std::time::Instant;

use clap::Parser;
use furuta_ident::ParameterMask;
use furuta_ident::crb::bound_from_truth;
use furuta_ident::oe::ProcessNoise;
use furuta_ident::pipeline::{IdentifySettings, identify};
use furuta_ident::synth::{SynthSettings, example_rig, synthesize_with_truth};
use furuta_model::{Excitation, ParameterId, Parameters, Pulse};
use serde_json::json;

/// One case of the matrix.
struct Case {
    /// Its letter, as `--cases` names it.
    key: &'static str,
    /// What the log is, in words.
    title: &'static str,
    /// The synthetic log (the seed is set per run).
    synth: SynthSettings,
    /// The fitted parameters, in report order.
    free: Vec<ParameterId>,
    /// Whether the accuracy targets apply to every seed.
    accuracy_targets: bool,
    /// The identification's settings.
    identify: IdentifySettings,
}

/// The accuracy target of docs/accuracy.md, per parameter [% of the true value].
fn accuracy_target(id: ParameterId) -> f64 {
    use ParameterId::*;
    match id {
        I0 | J1 | L1 => 0.1,
        B0 | Fc0 => 2.0,
        _ => 15.0,
    }
}

/// Table I with the friction of the paper's kind of experiment (cases a, b, d, e).
fn paper_rig() -> Parameters {
    Parameters { b0: 3.5e-4, fc0: 1.5e-3, b1: 1.2e-5, fc1: 7e-5, ..Parameters::default() }
}

/// The five cases, identified with `identify` (its process-noise setting already chosen).
fn cases(identify: &IdentifySettings) -> Vec<Case> {
    use ParameterId::*;
    let all = vec![I0, J1, L1, B0, Fc0, B1, Fc1];
    let pulse = SynthSettings {
        parameters: paper_rig(),
        excitation: Excitation::Pulse(Pulse::PAPER),
        duration: 6.0,
        torque_noise: 0.0,
        ..SynthSettings::default()
    };
    let mut locked = identify.clone();
    locked.mask = ParameterMask::with_free(&[J1, B1, Fc1]);
    // l1 known (Table I); J1 starts 10 % off, the friction at 0.
    locked.known = Parameters { j1: 1.1 * paper_rig().j1, ..Parameters::default() };
    vec![
        Case {
            key: "a",
            title: "paper's pulse 0.17 N·m × 0.2 s, 6 s, no torque noise",
            synth: pulse.clone(),
            free: all.clone(),
            accuracy_targets: true,
            identify: identify.clone(),
        },
        Case {
            key: "b",
            title: "paper's pulse, 6 s, 0.5 mN·m torque noise",
            synth: SynthSettings { torque_noise: 5e-4, ..pulse.clone() },
            free: all.clone(),
            accuracy_targets: false,
            identify: identify.clone(),
        },
        Case {
            key: "c",
            title: "multisine 50 mN·m RMS 0.2–4 Hz, demo rig, 10 s, 1 mN·m",
            synth: SynthSettings {
                parameters: example_rig(),
                excitation: Excitation::Multisine { rms: 0.05, f_min: 0.2, f_max: 4.0, count: 20 },
                torque_noise: 1e-3,
                ..SynthSettings::default()
            },
            free: all.clone(),
            accuracy_targets: true,
            identify: identify.clone(),
        },
        Case {
            key: "d",
            title: "stop-and-go pulse train ±0.08 N·m × 0.15 s every 2 s, 10 s, 0.5 mN·m",
            synth: SynthSettings {
                parameters: paper_rig(),
                excitation: Excitation::PulseTrain { amplitude: 0.08, period: 2.0, width: 0.15 },
                torque_noise: 5e-4,
                ..SynthSettings::default()
            },
            free: all,
            accuracy_targets: true,
            identify: identify.clone(),
        },
        Case {
            key: "e",
            title: "drop test, arm held, released 1.6 rad from hanging, 12 s",
            synth: SynthSettings {
                parameters: paper_rig(),
                arm_locked: true,
                initial_state: [0.0, 0.0, PI + 1.6, 0.0],
                duration: 12.0,
                torque_noise: 0.0,
                ..SynthSettings::default()
            },
            free: vec![J1, B1, Fc1],
            accuracy_targets: false,
            identify: locked,
        },
    ]
}

/// The log of `case` for `seed`: the seed drives the torque noise, or, without torque
/// noise, places the encoders' zeros within one count; with an `encoder` variant (the
/// pendulum's edge phase [1] and zero error [deg]) the arm's phase is drawn from the seed too.
fn seeded(case: &Case, seed: u64, encoder: Option<(f64, f64)>) -> SynthSettings {
    let s = SynthSettings { seed, ..case.synth.clone() };
    let mut s = if s.torque_noise == 0.0 { s.with_encoder_zeros(seed) } else { s };
    if let Some((phase, zero)) = encoder {
        s = s.with_drawn_encoder_phases(seed);
        s.encoder_phase[1] = phase;
        s.theta1_zero_error = zero.to_radians();
    }
    s
}

/// An `--encoders` item in words.
fn encoder_label(encoder: Option<(f64, f64)>) -> String {
    match encoder {
        None => "edges on the rest".into(),
        Some((p, 0.0)) => format!("φ1 = {p}"),
        Some((p, z)) => format!("φ1 = {p}, zero {z}° off"),
    }
}

/// What was measured of one parameter over the seeds [% of the true value].
#[derive(Default)]
struct Column {
    /// Estimation errors of the fits.
    errors: Vec<f64>,
    /// Reported standard errors of the fits.
    stderrs: Vec<f64>,
    /// The Cramér–Rao bound of each seed's log.
    bounds: Vec<f64>,
}

/// The summary of one parameter of one case.
struct Row {
    /// The parameter's name.
    name: &'static str,
    /// RMS of the errors over the fits [%].
    rms: f64,
    /// Mean error [%].
    mean: f64,
    /// Mean reported standard error [%].
    stderr: f64,
    /// RMS over the seeds of the Cramér–Rao bound [%].
    crb: f64,
    /// Fits within the accuracy target.
    within: usize,
    /// Fits that gave a value.
    fits: usize,
    /// The accuracy target [%].
    target: f64,
}

impl Row {
    /// The summary of parameter `id` from its column `c`.
    fn of(id: ParameterId, c: &Column) -> Row {
        let n = c.errors.len() as f64;
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        let rms = |v: &[f64]| (v.iter().map(|e| e * e).sum::<f64>() / v.len() as f64).sqrt();
        let target = accuracy_target(id);
        Row {
            name: id.name(),
            rms: if n > 0.0 { rms(&c.errors) } else { f64::NAN },
            mean: if n > 0.0 { mean(&c.errors) } else { f64::NAN },
            stderr: if c.stderrs.is_empty() { f64::NAN } else { mean(&c.stderrs) },
            crb: if c.bounds.is_empty() { f64::NAN } else { rms(&c.bounds) },
            within: c.errors.iter().filter(|e| e.abs() <= target).count(),
            fits: c.errors.len(),
            target,
        }
    }
}

/// The parameters of the compact table (RMS/CRB and stderr/RMS), in its column order.
const COMPACT: [ParameterId; 7] = [
    ParameterId::I0,
    ParameterId::J1,
    ParameterId::L1,
    ParameterId::B0,
    ParameterId::Fc0,
    ParameterId::B1,
    ParameterId::Fc1,
];

/// A number for the table, "—" when not available.
fn num(v: f64, digits: usize) -> String {
    if v.is_finite() { format!("{v:.digits$}") } else { "—".into() }
}

/// A ratio with a ✗ when it misses `ok`.
fn ratio(v: f64, ok: impl Fn(f64) -> bool) -> String {
    if !v.is_finite() {
        return "—".into();
    }
    format!("{v:.2}{}", if ok(v) { "" } else { " ✗" })
}

/// The encoder variants of `--encoders`: per item the pendulum's edge phase [1] and zero error
/// [deg].
#[derive(Debug, Clone)]
struct Encoders(Vec<Option<(f64, f64)>>);

/// The command line, parsed.
#[derive(Debug, Parser)]
#[command(
    name = "accuracy",
    about = "Accuracy of `furuta identify` against the Cramér–Rao bound",
    args_override_self = true
)]
struct Options {
    /// Seeds per case (1 ..= seeds).
    #[arg(long, value_name = "N", default_value_t = 10, value_parser = seeds)]
    seeds: u64,
    /// The cases to run, by letter.
    #[arg(long, value_name = "a,b,c,d,e", value_delimiter = ',', default_value = "a,b,c,d,e", value_parser = case)]
    cases: Vec<String>,
    /// The output-error stage's process noise (none, auto or VALUE [N·m]); its default where not given.
    #[arg(long, value_name = "none|auto|VALUE")]
    process_noise: Option<ProcessNoise>,
    /// Where to write the JSON, if anywhere.
    #[arg(long, value_name = "FILE")]
    json: Option<String>,
    /// The encoder variants (LIST of `PHASE` or `PHASE@DEG`: the pendulum's edge phase [1] and
    /// zero error [deg]); the logs of earlier versions where not given.
    #[arg(long, value_name = "LIST", value_parser = encoders, allow_hyphen_values = true)]
    encoders: Option<Encoders>,
    /// The identification's pendulum zero offset (auto, none or VALUE [rad]).
    #[arg(long = "theta1-offset", value_name = "auto|none", default_value = "auto", allow_negative_numbers = true)]
    offset: furuta_ident::Theta1OffsetMode,
}

/// `--seeds`: a whole number ≥ 1.
fn seeds(v: &str) -> Result<u64, String> {
    v.parse().ok().filter(|&n| n > 0).ok_or(format!("--seeds {v}: give a whole number ≥ 1"))
}

/// An item of `--cases`: one of a, b, c, d, e.
fn case(c: &str) -> Result<String, String> {
    let c = c.trim();
    if ["a", "b", "c", "d", "e"].contains(&c) {
        Ok(c.to_string())
    } else {
        Err(format!("`{c}` is not one of a, b, c, d, e"))
    }
}

/// `--encoders`: LIST of `PHASE` or `PHASE@DEG`.
fn encoders(v: &str) -> Result<Encoders, String> {
    v.split(',')
        .map(|item| {
            let (p, z) = item.split_once('@').unwrap_or((item, "0"));
            let phase: f64 = p
                .trim()
                .parse()
                .ok()
                .filter(|f| (0.0..1.0).contains(f))
                .ok_or(format!("--encoders {v}: `{p}` is not a phase in [0, 1)"))?;
            let zero: f64 = z
                .trim()
                .parse()
                .ok()
                .filter(|f: &f64| f.is_finite())
                .ok_or(format!("--encoders {v}: `{z}` is not a zero error in degrees"))?;
            Ok(Some((phase, zero)))
        })
        .collect::<Result<_, String>>()
        .map(Encoders)
}

fn main() -> ExitCode {
    let options = Options::parse();
    let mut settings = IdentifySettings { theta1_offset: options.offset, ..IdentifySettings::default() };
    if let Some(q) = options.process_noise {
        settings.output_error.process_noise = q;
    }
    let noise = match settings.output_error.process_noise {
        ProcessNoise::None => "none".to_string(),
        ProcessNoise::Auto => "auto".to_string(),
        ProcessNoise::TorqueStd(v) => format!("{v} N·m"),
    };
    let seeds = options.seeds;
    println!(
        "Accuracy over {seeds} seeds per case (`--process-noise {noise}`, horizons {:?} s); errors, standard errors and \
         the Cramér–Rao bound in % of the true value.\n",
        settings.output_error.horizons
    );
    let mut summary = Vec::new();
    let mut table = Vec::new();
    let mut compact = Vec::new();
    let mut out = Vec::new();
    // Without --encoders: both encoders' edges on the rest.
    let encoders = options.encoders.clone().map_or(vec![None], |e| e.0);
    let selected: Vec<Case> =
        cases(&settings).into_iter().filter(|c| options.cases.iter().any(|k| k == c.key)).collect();
    for (case, &encoder) in selected.iter().flat_map(|c| encoders.iter().map(move |e| (c, e))) {
        let label = encoder_label(encoder);
        let mut columns: Vec<Column> = case.free.iter().map(|_| Column::default()).collect();
        let mut seconds = Vec::new();
        let mut failures = Vec::new();
        // Seeds whose fit failed or left a free parameter without a value.
        let mut without_value = 0;
        for seed in 1..=seeds {
            let s = seeded(case, seed, encoder);
            let (log, truth) = match synthesize_with_truth(&s) {
                Ok(v) => v,
                Err(e) => {
                    failures.push(format!("seed {seed}: synth: {e}"));
                    continue;
                }
            };
            match bound_from_truth(&[(&s, &truth)], &case.free) {
                Ok(b) => {
                    for (j, &id) in case.free.iter().enumerate() {
                        columns[j].bounds.push(100.0 * b.std[j] / s.parameters[id]);
                    }
                }
                Err(e) => failures.push(format!("seed {seed}: bound: {e}")),
            }
            let start = Instant::now();
            let fit = identify(&[log], &case.identify, &mut |_| {});
            seconds.push(start.elapsed().as_secs_f64());
            if std::env::var_os("FURUTA_ACC_DEBUG").is_some() {
                if let Ok(f) = &fit {
                    eprintln!("seed {seed}: {}", furuta_ident::report::table(f));
                }
            }
            let fit = match fit {
                Ok(f) => f,
                Err(e) => {
                    failures.push(format!("seed {seed}: fit: {e}"));
                    without_value += 1;
                    continue;
                }
            };
            let mut all_valued = true;
            for (j, &id) in case.free.iter().enumerate() {
                let t = s.parameters[id];
                match fit.estimates.iter().find(|e| e.name == id.name()).and_then(|e| e.value.map(|v| (v, e.stderr))) {
                    Some((v, se)) => {
                        columns[j].errors.push(100.0 * (v - t) / t);
                        if let Some(se) = se {
                            columns[j].stderrs.push(100.0 * se / t);
                        }
                    }
                    None => {
                        failures.push(format!("seed {seed}: {id} not determined"));
                        all_valued = false;
                    }
                }
            }
            without_value += usize::from(!all_valued);
        }
        let mean_s = seconds.iter().sum::<f64>() / seconds.len().max(1) as f64;
        let max_s = seconds.iter().copied().fold(0.0, f64::max);
        let free: Vec<&str> = case.free.iter().map(|id| id.name()).collect();
        summary.push(format!(
            "| ({}) | {} | {} | {} | {} | {} | {:.2} | {:.2} |",
            case.key,
            case.title,
            label,
            free.join(", "),
            seeds,
            failures.len(),
            mean_s,
            max_s
        ));
        let mut rows_json = Vec::new();
        let mut cells = Vec::new();
        for id in COMPACT {
            cells.push(case.free.iter().position(|&f| f == id).map_or(String::new(), |j| {
                let r = Row::of(id, &columns[j]);
                if r.fits == 0 {
                    "—".into()
                } else {
                    format!("{} / {}", num(r.rms / r.crb, 2), num(r.stderr / r.rms, 2))
                }
            }));
        }
        compact.push(format!("| ({}) | {label} | {without_value} of {seeds} | {} |", case.key, cells.join(" | ")));
        for (j, &id) in case.free.iter().enumerate() {
            let r = Row::of(id, &columns[j]);
            let within = if case.accuracy_targets {
                format!("{}/{} ≤ {} %{}", r.within, seeds, r.target, if r.within as u64 == seeds { "" } else { " ✗" })
            } else {
                format!("{}/{} ≤ {} %", r.within, r.fits, r.target)
            };
            let dagger = if case.accuracy_targets && r.crb > r.target { " †" } else { "" };
            table.push(format!(
                "| ({}) | {} | {} | {} | {} | {} | {}{} | {} | {} | {} | {} |",
                case.key,
                label,
                r.name,
                num(r.rms, 3),
                num(r.mean, 3),
                num(r.stderr, 3),
                num(r.crb, 3),
                dagger,
                ratio(r.rms / r.crb, |v| v <= 1.5),
                ratio(r.mean.abs() / r.rms, |v| v <= 0.5),
                ratio(r.stderr / r.rms, |v| (0.7..=1.5).contains(&v)),
                within
            ));
            rows_json.push(json!({
                "name": r.name,
                "rms_error_pct": r.rms,
                "mean_error_pct": r.mean,
                "mean_stderr_pct": r.stderr,
                "crb_pct": r.crb,
                "rms_over_crb": r.rms / r.crb,
                "abs_mean_over_rms": r.mean.abs() / r.rms,
                "stderr_over_rms": r.stderr / r.rms,
                "target_pct": r.target,
                "within_target": r.within,
                "fits": r.fits,
                "errors_pct": columns[j].errors,
            }));
        }
        for f in &failures {
            eprintln!("({}) {f}", case.key);
        }
        out.push(json!({
            "case": case.key,
            "title": case.title,
            "encoders": label,
            "seeds": seeds,
            "accuracy_targets": case.accuracy_targets,
            "failures": failures,
            "fit_time_mean_s": mean_s,
            "fit_time_max_s": max_s,
            "parameters": rows_json,
        }));
    }
    println!("| case | log | encoders | free | seeds | failures | fit time mean [s] | max [s] |");
    println!("|---|---|---|---|---|---|---|---|");
    for l in &summary {
        println!("{l}");
    }
    println!();
    println!(
        "| case | encoders | parameter | RMS error [%] | mean error [%] | mean stderr [%] | CRB [%] | RMS/CRB | \\|mean\\|/RMS | stderr/RMS | within target |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for l in &table {
        println!("{l}");
    }
    println!("\nRMS error / CRB and reported standard error / RMS error:\n");
    println!("| case | pendulum encoder | fits without a value | {} |", COMPACT.map(|id| id.name()).join(" | "));
    println!("|---|---|---|{}", "---|".repeat(COMPACT.len()));
    for l in &compact {
        println!("{l}");
    }
    println!(
        "\n✗: a target missed (RMS ≤ 1.5 × CRB; |mean| ≤ 0.5 × RMS; stderr within 0.7–1.5 × RMS; every seed within the \
         accuracy target in (a), (c), (d)). †: the bound itself is above the accuracy target."
    );
    if let Some(path) = &options.json {
        let doc = json!({ "seeds": seeds, "process_noise": noise, "cases": out });
        let text = match serde_json::to_string_pretty(&doc) {
            Ok(t) => t,
            Err(e) => {
                eprintln!("accuracy: {e}");
                return ExitCode::FAILURE;
            }
        };
        if let Err(e) = std::fs::write(path, text + "\n") {
            eprintln!("accuracy: {path}: {e}");
            return ExitCode::FAILURE;
        }
    }
    ExitCode::SUCCESS
}
