//! Sweep throughput, runs per second, on 1 and 2 threads: the runs of a
//! sweep validated (once: each run takes the scenario its validation built)
//! and executed, and their rows written (to memory), as `occupant sweep`
//! does. `sweep_paper`: the paper scenario with its
//! panel, no contact law; `sweep_paper_impact`: `paper_impact`, through the
//! impact with the HIC. `*/solve_only`: the same runs' `simulate::solve` alone,
//! on scenarios built beforehand, one thread: what the sweep adds is the
//! difference to `jobs_1`. `sweep_validate_*`: building and validating
//! every run's scenario, the pass made before anything runs (part of
//! `jobs_*`).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use occupant::simulate::solve;
use occupant::solver::SolverKind;
use occupant::sweep::{Shard, Sweep, runner::run_rows};
use std::hint::black_box;
use std::time::Duration;

/// Runs per measured iteration.
const RUNS: usize = 200;

/// A grid of `RUNS` car speeds over a repository scenario.
fn sweep_over(dir: &std::path::Path, scenario: &str) -> Sweep {
    let base = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(scenario);
    let text = format!(
        "name = \"bench\"\nbase = {:?}\n[[parameter]]\nkey = \"vehicle.speed_m_per_s\"\nfrom = 13.0\nto = 17.0\nsteps = {RUNS}\n",
        base.display().to_string()
    );
    let file = dir.join(format!("{scenario}.sweep.toml"));
    std::fs::write(&file, text).unwrap();
    Sweep::load(&file).unwrap()
}

fn sweeps(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    for (name, scenario) in [
        ("sweep_paper", "paper.toml"),
        ("sweep_paper_impact", "paper_impact.toml"),
    ] {
        let sweep = sweep_over(dir.path(), scenario);
        let mut group = c.benchmark_group(name);
        group
            .throughput(Throughput::Elements(RUNS as u64))
            .sample_size(10)
            .measurement_time(Duration::from_secs(15));
        let scenarios: Vec<_> = (0..RUNS as u64)
            .map(|i| sweep.scenario(i).unwrap())
            .collect();
        group.bench_function("solve_only", |b| {
            b.iter(|| {
                for s in &scenarios {
                    black_box(solve(black_box(s), SolverKind::Analytic).unwrap());
                }
            })
        });
        for jobs in [1usize, 2] {
            group.bench_function(format!("jobs_{jobs}"), |b| {
                b.iter(|| {
                    let mut rows = Vec::new();
                    let failed = run_rows(&sweep, Shard::WHOLE, jobs, &mut rows).unwrap();
                    assert_eq!(failed, 0);
                    rows
                })
            });
        }
        group.finish();
        let mut group = c.benchmark_group(name.replace("sweep_", "sweep_validate_"));
        group
            .throughput(Throughput::Elements(RUNS as u64))
            .sample_size(10);
        group.bench_function("jobs_1", |b| {
            b.iter(|| (0..RUNS as u64).for_each(|i| drop(sweep.scenario(i).unwrap())))
        });
        group.finish();
    }
}

criterion_group!(benches, sweeps);
criterion_main!(benches);
