//! `analytic_paper`: one analytic solve of the paper scenario at the default
//! step, in-process, no I/O (samples feed the key-figure accumulator only);
//! `analytic_paper_impact`: the same through the head's impact under the
//! `[contact]` law, with the HIC and impact figures.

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
    // the paper's case through the head's impact, HIC and all
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper_impact.toml");
    let impact = Scenario::load(&path).unwrap();
    c.bench_function("analytic_paper_impact", |b| {
        b.iter(|| solve(black_box(&impact), SolverKind::Analytic).unwrap())
    });
}

criterion_group!(benches, analytic_paper);
criterion_main!(benches);
