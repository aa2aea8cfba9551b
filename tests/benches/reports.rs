//! Speed of the comparison's own work, which `check` should spend little
//! time on beside the engine: the ISO/TS 18571 rating of one 1001-sample
//! channel pair, one scenario's whole check, and the reports of a check.

use criterion::{Criterion, criterion_group, criterion_main};
use occupant::commands::check::check_scenario;
use occupant::compare::iso18571::rate;
use occupant::compare::outcome::{Case, Outcome};
use occupant::report::check::write_check_reports;
use occupant::scenario::Scenario;
use std::hint::black_box;
use std::path::Path;

fn reports(c: &mut Criterion) {
    // the paper's θ3 and a slightly different candidate, 0–100 ms at 10 kHz
    let reference: Vec<f64> = (0..1001).map(|k| (k as f64 * 1e-4 * 20.0).sin()).collect();
    let candidate: Vec<f64> = reference.iter().map(|v| 1.01 * v + 1e-3).collect();
    c.bench_function("iso18571_1001", |b| {
        b.iter(|| rate(black_box(&reference), black_box(&candidate)))
    });

    let dir = tempfile::tempdir().unwrap();
    let scenario = Scenario::built_in();
    let mut group = c.benchmark_group("check");
    group.sample_size(10);
    group.bench_function("check_paper_scenario", |b| {
        b.iter(|| check_scenario(&scenario, Path::new("paper.toml"), dir.path()).unwrap())
    });
    let case = check_scenario(&scenario, Path::new("paper.toml"), dir.path()).unwrap();
    let report = Outcome {
        title: occupant::compare::outcome::CHECK_TITLE,
        cases: vec![Case::Judged(case)],
    };
    group.bench_function("check_paper_reports", |b| {
        b.iter(|| write_check_reports(black_box(&report), dir.path()).unwrap())
    });
    group.finish();
}

criterion_group!(benches, reports);
criterion_main!(benches);
