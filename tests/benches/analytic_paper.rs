//! `analytic_paper`: one analytic solve of the paper scenario at the default
//! step, in-process, no I/O (samples feed the key-figure accumulator only).

use criterion::{Criterion, criterion_group, criterion_main};
use occupant::run::solve;
use occupant::scenario::Scenario;
use occupant::solver::SolverKind;
use std::hint::black_box;

fn analytic_paper(c: &mut Criterion) {
    let scenario = Scenario::built_in();
    c.bench_function("analytic_paper", |b| {
        b.iter(|| solve(black_box(&scenario), SolverKind::Analytic).unwrap())
    });
}

criterion_group!(benches, analytic_paper);
criterion_main!(benches);
