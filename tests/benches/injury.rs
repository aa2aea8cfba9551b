//! Speed of the injury criteria: HIC36 of a 0.2 s channel at 10 kHz.

use criterion::{Criterion, criterion_group, criterion_main};
use occupant::injury::hic::hic;
use std::hint::black_box;

fn injury(c: &mut Criterion) {
    // a 80 g, 30 ms half-sine inside 0.2 s at 10 kHz (2001 samples)
    let a: Vec<f64> = (0..2001)
        .map(|k| {
            let t = k as f64 * 1e-4 - 0.05;
            if (0.0..=0.03).contains(&t) {
                80.0 * (std::f64::consts::PI * t / 0.03).sin()
            } else {
                0.0
            }
        })
        .collect();
    c.bench_function("hic36_0.2s_10khz", |b| {
        b.iter(|| hic(0.0, 1e-4, black_box(&a), 0.036))
    });
}

criterion_group!(benches, injury);
criterion_main!(benches);
