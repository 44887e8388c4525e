//! Benchmark: `furuta design`'s default design (multisine, targets b1 and fc1, D-optimal, 150
//! evaluations) for a 20 s log at 1 kHz of the example rig, printing the wall time of each
//! of three runs (seeds 1, 2, 3), their evaluations, simulations and the predicted gain over
//! the flat multisine of the same RMS torque; then one design of steps held 0.05 s with the
//! held-arm limit 5 % (`--signal steps --max-held 0.05`) for the friction rig
//! (resources/rigs/table1-friction.toml). The target is at most 30 s per design.
//!
//! A criterion run would need ten designs per figure; three are enough to show it
//! (`cargo bench -p furuta-ident --bench design [-- RUNS]`).
use furuta_ident::design::{DesignPoint, DesignSettings, Limits, SignalKind, design};
use furuta_ident::synth::example_rig;

fn main() {
    // `cargo bench` passes `--bench`; the first number on the command line is the number of runs.
    let runs: u64 = std::env::args().skip(1).find_map(|a| a.parse().ok()).unwrap_or(3);
    let point = DesignPoint::torque_rig(example_rig());
    let limits = Limits { max_input: 0.1, max_arm_speed: 20.0, arm_range: [-3.0, 3.0], keep_hanging: false };
    let friction = furuta_model::ParameterFile::torque_from_toml_str(include_str!(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../resources/rigs/table1-friction.toml"
    )))
    .expect("table1-friction.toml");
    let friction_point = DesignPoint { parameters: friction.parameters, ..point.clone() };
    let mut worst: f64 = 0.0;
    for seed in 1..=runs + 1 {
        let steps = seed > runs;
        let mut s =
            DesignSettings::new(if steps { friction_point.clone() } else { point.clone() }, 20.0, 1000.0, limits);
        s.seed = if steps { 1 } else { seed };
        if steps {
            s.signal = SignalKind::Steps { hold: 0.05 };
            s.max_held = Some(0.05);
        }
        let t = std::time::Instant::now();
        let d = design(&s).expect("design");
        let seconds = t.elapsed().as_secs_f64();
        worst = worst.max(seconds);
        let gain = |i: usize| {
            let (a, b) = (d.designed.std.as_ref().map(|v| v[i]), d.default_multisine.std.as_ref().map(|v| v[i]));
            match (a, b) {
                (Ok(a), Ok(b)) => format!("{:.2}", b / a),
                _ => "—".into(),
            }
        };
        let free = &s.free;
        let b1 = free.iter().position(|id| id.name() == "b1").unwrap_or(0);
        let fc1 = free.iter().position(|id| id.name() == "fc1").unwrap_or(0);
        println!(
            "{}design 20 s at 1 kHz, seed {}: {seconds:.2} s ({} evaluations; {}); predicted σ flat/designed: b1 {}, \
             fc1 {}",
            if steps { "friction rig, steps held 0.05 s, --max-held 0.05: " } else { "" },
            s.seed,
            d.evaluations,
            d.notes.iter().find(|n| n.contains("simulations")).map_or("", String::as_str),
            gain(b1),
            gain(fc1)
        );
    }
    println!("slowest of {}: {worst:.2} s (target ≤ 30 s)", runs + 1);
}
