//! Helpers shared by the integration tests.
#![allow(dead_code)]

use occupant::Model;
use occupant::history::Sample;
use occupant::scenario::Scenario;
use occupant::solver::{self, AnalyticSolver};
use std::path::Path;

/// The repository's paper scenario as text, for tests that alter one key.
pub fn paper_text() -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper.toml");
    std::fs::read_to_string(path).expect("scenarios/paper.toml is readable")
}

/// `paper_text()` with the line that starts with `key =` replaced by `line`
/// (or `line` appended to `table` when the key is not there).
pub fn paper_with(key: &str, line: &str) -> String {
    let text = paper_text();
    let prefix = format!("{key} =");
    assert!(
        text.lines().any(|l| l.trim_start().starts_with(&prefix)),
        "paper.toml has a `{key}` line to replace"
    );
    text.lines()
        .map(|l| {
            if l.trim_start().starts_with(&prefix) {
                line.to_owned()
            } else {
                l.to_owned()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Asserts |a − b| ≤ tol with a message saying what was compared.
#[track_caller]
pub fn assert_close(a: f64, b: f64, tol: f64, what: &str) {
    assert!(
        (a - b).abs() <= tol,
        "{what}: {a} vs {b}, |difference| {:.3e} > tolerance {tol:.1e}",
        (a - b).abs()
    );
}

/// Every sample of an analytic run.
pub fn analytic_samples(scenario: &Scenario) -> Vec<Sample> {
    let model = Model::from_scenario(scenario);
    let mut samples = Vec::new();
    let mut s = AnalyticSolver::new(&model, scenario.analytic.dt_s);
    solver::run(&mut s, &scenario.simulation.grid(), &mut [&mut samples]).expect("run succeeds");
    samples
}
