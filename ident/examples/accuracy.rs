//! Accuracy over seeds: identifies ten seeded synthetic logs (10 s, 1 kHz, ×4
//! encoders of 500 and 1024 CPR, 1 mN·m torque noise, parameters other than
//! Table I) and prints, per parameter, the largest and RMS relative error, how
//! many logs meet the target, and the largest error in standard errors.
//!
//! `cargo run --release -p furuta-ident --example accuracy [multisine|pulse-train] [amplitude N·m] [horizons s,…] [torque noise N·m]`
use furuta_ident::pipeline::{IdentifySettings, identify};
use furuta_ident::synth::{SynthSettings, synthesize};
use furuta_model::Excitation;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let kind = args.get(1).map_or("multisine", String::as_str);
    let amplitude: f64 = args.get(2).and_then(|a| a.parse().ok()).unwrap_or(0.05);
    let mut settings = IdentifySettings::default();
    if let Some(h) = args.get(3) {
        settings.output_error.horizons = h.split(',').map(|v| v.parse().expect("horizon in s")).collect();
    }
    let noise: f64 = args.get(4).and_then(|a| a.parse().ok()).unwrap_or(1e-3);
    let truth = furuta_ident::synth::example_rig();
    let targets = [("I0", 0.1), ("J1", 0.1), ("l1", 0.1), ("b0", 2.0), ("fc0", 2.0), ("b1", 15.0), ("fc1", 15.0)];
    let excitation = match kind {
        "pulse-train" => Excitation::PulseTrain { amplitude, period: 2.0, width: 0.15 },
        _ => Excitation::Multisine { rms: amplitude, f_min: 0.2, f_max: 4.0, count: 20 },
    };
    let seeds = 1..=10u64;
    let mut errors = vec![Vec::new(); targets.len()];
    let mut zs = vec![Vec::new(); targets.len()];
    let mut seconds = Vec::new();
    for seed in seeds.clone() {
        let log = synthesize(&SynthSettings {
            parameters: truth,
            excitation: excitation.clone(),
            seed,
            torque_noise: noise,
            ..SynthSettings::default()
        })
        .expect("synthetic log");
        let start = std::time::Instant::now();
        let fit = identify(&[log], &settings, &mut |_| {}).expect("fit");
        seconds.push(start.elapsed().as_secs_f64());
        for (i, (name, _)) in targets.iter().enumerate() {
            let e = fit.estimates.iter().find(|e| e.name == *name).expect("estimate");
            let t = truth.get(name).expect("parameter");
            let v = e.value.unwrap_or(f64::NAN);
            errors[i].push(100.0 * (v - t) / t);
            zs[i].push(((v - t) / e.stderr.unwrap_or(f64::NAN)).abs());
        }
    }
    println!(
        "{kind}, amplitude {amplitude} N·m, torque noise {noise} N·m, horizons {:?} s, seeds {seeds:?}; fit time mean {:.0} ms, max {:.0} ms",
        settings.output_error.horizons,
        1e3 * seconds.iter().sum::<f64>() / seconds.len() as f64,
        1e3 * seconds.iter().cloned().fold(0.0, f64::max)
    );
    println!("{:<4} {:>9} {:>9} {:>8} {:>9}  target", "", "max |e|", "rms e", "within", "max |z|");
    for (i, (name, target)) in targets.iter().enumerate() {
        let a: Vec<f64> = errors[i].iter().map(|e| e.abs()).collect();
        let n = a.len() as f64;
        println!(
            "{:<4} {:>8.3}% {:>8.3}% {:>5}/{} {:>9.2}  {target} %",
            name,
            a.iter().cloned().fold(0.0, f64::max),
            (a.iter().map(|e| e * e).sum::<f64>() / n).sqrt(),
            a.iter().filter(|&&e| e <= *target).count(),
            a.len(),
            zs[i].iter().cloned().fold(0.0, f64::max)
        );
    }
}
