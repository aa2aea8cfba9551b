//! `analytic_paper`: one analytic solve of the paper scenario at the default
//! step, in-process, no I/O (samples feed the key-figure accumulator only);
//! `analytic_paper_impact`: the same through the head's impact under the
//! `[contact]` law, with the HIC and impact figures;
//! `analytic_paper_dop853`, `analytic_paper_impact_dop853`: the same with
//! `[analytic] method = "dop853"` at its default tolerances.
//!
//! `analytic_paper_solver_rk4` / `_dop853`: the solver alone over the
//! paper's output grid (samples counted, nothing judged or accumulated), to
//! show what of a run is integration and what is the run's other work.

use criterion::{Criterion, criterion_group, criterion_main};
use occupant::Model;
use occupant::history::{HistorySink, Sample};
use occupant::io::OutputError;
use occupant::scenario::{AnalyticMethod, Scenario};
use occupant::simulate::solve;
use occupant::solver::{self, SolverKind};
use std::hint::black_box;

/// Counts samples, so the solver's work is all that is timed.
struct Count(usize);
impl HistorySink for Count {
    fn record(&mut self, sample: &Sample) -> Result<(), OutputError> {
        self.0 += black_box(sample).t_s.is_finite() as usize;
        Ok(())
    }
}

fn with_method(scenario: &Scenario, method: AnalyticMethod) -> Scenario {
    let mut s = scenario.clone();
    s.analytic.method = method;
    s
}

fn analytic_paper(c: &mut Criterion) {
    let scenario = Scenario::built_in();
    c.bench_function("analytic_paper", |b| {
        b.iter(|| solve(black_box(&scenario), SolverKind::Analytic).unwrap())
    });
    let dop853 = with_method(&scenario, AnalyticMethod::Dop853);
    c.bench_function("analytic_paper_dop853", |b| {
        b.iter(|| solve(black_box(&dop853), SolverKind::Analytic).unwrap())
    });
    // the paper's case through the head's impact, HIC and all
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper_impact.toml");
    let impact = Scenario::load(&path).unwrap();
    c.bench_function("analytic_paper_impact", |b| {
        b.iter(|| solve(black_box(&impact), SolverKind::Analytic).unwrap())
    });
    let impact_dop853 = with_method(&impact, AnalyticMethod::Dop853);
    c.bench_function("analytic_paper_impact_dop853", |b| {
        b.iter(|| solve(black_box(&impact_dop853), SolverKind::Analytic).unwrap())
    });
    // the solver alone
    let model = Model::from_scenario(&scenario);
    let grid = scenario.simulation.grid();
    for method in [AnalyticMethod::Rk4, AnalyticMethod::Dop853] {
        let s = with_method(&scenario, method);
        c.bench_function(&format!("analytic_paper_solver_{}", method.name()), |b| {
            b.iter(|| {
                let mut solver = solver::analytic::solver(&model, &s.analytic, false);
                let mut count = Count(0);
                solver::run(solver.as_mut(), &grid, &mut [&mut count]).unwrap();
                count.0
            })
        });
    }
}

criterion_group!(benches, analytic_paper);
criterion_main!(benches);
