//! `engine_paper`: one Rapier solve of the paper scenario at the default
//! `[engine]` settings, in-process, no I/O; and the same with `richardson`.

use criterion::{Criterion, criterion_group, criterion_main};
use occupant::run::solve;
use occupant::scenario::Scenario;
use occupant::solver::SolverKind;
use std::hint::black_box;

fn engine_paper(c: &mut Criterion) {
    let scenario = Scenario::built_in();
    let mut richardson = scenario.clone();
    richardson.engine.richardson = true;
    let mut group = c.benchmark_group("engine");
    group.sample_size(20);
    group.bench_function("engine_paper", |b| {
        b.iter(|| solve(black_box(&scenario), SolverKind::Engine).unwrap())
    });
    group.bench_function("engine_paper_richardson", |b| {
        b.iter(|| solve(black_box(&richardson), SolverKind::Engine).unwrap())
    });
    group.finish();
}

criterion_group!(benches, engine_paper);
criterion_main!(benches);
