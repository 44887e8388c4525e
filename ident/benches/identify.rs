//! Benchmark: the whole identification (stages 1–3) of a 12 s, 1 kHz synthetic log.
#![allow(missing_docs)] // criterion_main! generates an undocumented main
use criterion::{Criterion, criterion_group, criterion_main};
use furuta_ident::pipeline::{IdentifySettings, identify};
use furuta_ident::synth::{SynthSettings, synthesize};
use furuta_model::Excitation;

use furuta_ident::synth::example_rig as rig;

fn bench(c: &mut Criterion) {
    let log = synthesize(&SynthSettings {
        parameters: rig(),
        excitation: Excitation::Multisine { rms: 0.05, f_min: 0.2, f_max: 4.0, count: 20 },
        duration: 12.0,
        seed: 3,
        ..SynthSettings::default()
    })
    .expect("synthetic log");
    let settings = IdentifySettings::default();
    let mut group = c.benchmark_group("identify");
    group.sample_size(10);
    group.bench_function("all_stages/12s_1kHz_multisine", |b| {
        b.iter(|| identify(std::slice::from_ref(&log), &settings, &mut |_| {}).expect("fit"))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
