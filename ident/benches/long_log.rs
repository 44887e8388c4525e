//! Benchmark: the whole identification (stages 1–3) of one long synthetic log, by
//! default 30 minutes at 1 kHz (1.8 million samples), printing the wall time of the
//! identification and the peak resident memory of the process.
//!
//! A criterion run would need ten such fits; one is enough to show the figures
//! (`cargo bench -p furuta-ident --bench long_log [-- MINUTES]`).
use furuta_ident::pipeline::{IdentifySettings, identify};
use furuta_ident::synth::{SynthSettings, example_rig, synthesize};
use furuta_model::Excitation;

/// Peak resident set size of this process [MiB], from /proc/self/status (VmHWM), if readable.
fn peak_rss_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}

fn main() {
    // `cargo bench` passes `--bench`; the first number on the command line is the length in minutes.
    let minutes: f64 = std::env::args().skip(1).find_map(|a| a.parse().ok()).unwrap_or(30.0);
    let t = std::time::Instant::now();
    let log = synthesize(&SynthSettings {
        parameters: example_rig(),
        excitation: Excitation::Multisine { rms: 0.05, f_min: 0.2, f_max: 4.0, count: 20 },
        duration: 60.0 * minutes,
        seed: 3,
        ..SynthSettings::default()
    })
    .expect("synthetic log");
    let synth_s = t.elapsed().as_secs_f64();
    let rss_log = peak_rss_mib();
    let t = std::time::Instant::now();
    let fit = identify(std::slice::from_ref(&log), &IdentifySettings::default(), &mut |_| {}).expect("fit");
    let fit_s = t.elapsed().as_secs_f64();
    println!(
        "long_log: {minutes} min at 1 kHz ({} samples): synthesised in {synth_s:.1} s (peak RSS {:.0} MiB); \
         identified in {fit_s:.1} s, status {}, peak RSS {:.0} MiB",
        log.t.len(),
        rss_log.unwrap_or(f64::NAN),
        fit.status.name(),
        peak_rss_mib().unwrap_or(f64::NAN)
    );
    let truth = example_rig();
    for e in fit.estimates.iter().filter(|e| !e.fixed) {
        let t = truth.get(&e.name).unwrap_or(f64::NAN);
        println!(
            "  {:<4} {:+.4} % ± {:.4} %",
            e.name,
            100.0 * (e.value.unwrap_or(f64::NAN) - t) / t,
            100.0 * e.stderr.unwrap_or(f64::NAN) / t
        );
    }
}
