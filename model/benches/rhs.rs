//! Benchmarks of the model core: the right-hand side and one integrator call.
#![allow(missing_docs)] // criterion_main! generates an undocumented main
use criterion::{Criterion, black_box, criterion_group, criterion_main};
use furuta_model::{DormandPrince, Tolerances, state_derivative, table1};

fn rhs(c: &mut Criterion) {
    let p = table1();
    let x = [1.0, 16.0, 5.1, 8.4];
    c.bench_function("rhs/f64", |b| b.iter(|| state_derivative(black_box(&p), black_box(&x), black_box(0.17))));
    c.bench_function("dopri5/1ms/tol1e-8", |b| {
        b.iter(|| {
            let mut dp = DormandPrince::new(Tolerances::default());
            dp.set_step_hint(1e-3);
            let mut x = x;
            dp.integrate(|x| state_derivative(&p, x, 0.0), &mut x, 0.0, 1e-3).unwrap();
            x
        })
    });
}

criterion_group!(benches, rhs);
criterion_main!(benches);
