//! `engine_paper`: one Rapier solve of the paper scenario at the default
//! `[engine]` settings (Richardson at 1e-4 s, 4 substeps), in-process, no
//! I/O; `engine_paper_old_default`: the same at the old default (1e-5 s,
//! 4 substeps, the engine alone), for the ratio the defaults were chosen
//! on. `engine_paper_impact` and `engine_paper_impact_old_default`: the
//! same two through the head's impact under the `[contact]` law (default
//! there: Richardson at 1.25e-5 s, 1 substep).

use criterion::{Criterion, criterion_group, criterion_main};
use occupant::scenario::Scenario;
use occupant::simulate::solve;
use occupant::solver::SolverKind;
use std::hint::black_box;

/// `s` at the old default `[engine]`.
fn old_default(s: &Scenario) -> Scenario {
    let mut s = s.clone();
    s.engine.dt_s = 1e-5;
    s.engine.substeps = 4;
    s.engine.richardson = false;
    s
}

fn engine_paper(c: &mut Criterion) {
    let paper = Scenario::built_in();
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper_impact.toml");
    let impact = Scenario::load(&path).unwrap();
    let mut group = c.benchmark_group("engine");
    group.sample_size(20);
    for (name, scenario) in [
        ("engine_paper", paper.clone()),
        ("engine_paper_old_default", old_default(&paper)),
        ("engine_paper_impact", impact.clone()),
        ("engine_paper_impact_old_default", old_default(&impact)),
    ] {
        group.bench_function(name, |b| {
            b.iter(|| solve(black_box(&scenario), SolverKind::Engine).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, engine_paper);
criterion_main!(benches);
