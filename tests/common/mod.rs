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

/// `text` with the body of its `[engine]` table replaced by `body`.
pub fn with_engine(text: &str, body: &str) -> String {
    const HEADER: &str = "[engine]\n";
    let start = text
        .find(HEADER)
        .expect("the scenario has an [engine] table");
    let after = start + HEADER.len();
    let end = text[after..]
        .find("\n[")
        .map_or(text.len(), |i| after + i + 1);
    format!("{}{HEADER}{body}\n{}", &text[..start], &text[end..])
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
    let mut s = AnalyticSolver::new(&model, scenario.analytic.dt_s)
        .stop_at_contact(scenario.simulation.stop_at_contact);
    solver::run(&mut s, &scenario.simulation.grid(), &mut [&mut samples]).expect("run succeeds");
    samples
}

/// Every sample of an engine run.
pub fn engine_samples(scenario: &Scenario) -> Vec<Sample> {
    let model = Model::from_scenario(scenario);
    let mut samples = Vec::new();
    let grid = scenario.simulation.grid();
    let mut s = occupant::solver::EngineSolver::new(
        &model,
        &scenario.engine,
        grid,
        scenario.simulation.stop_at_contact,
    );
    solver::run(&mut s, &grid, &mut [&mut samples]).expect("run succeeds");
    samples
}

/// The worst |a − b| of one channel over two histories on the same times:
/// (difference, time, value in a, value in b).
pub fn worst_difference(
    a: &[Sample],
    b: &[Sample],
    channel: occupant::history::Channel,
) -> (f64, f64, f64, f64) {
    assert_eq!(a.len(), b.len(), "histories on the same grid");
    a.iter()
        .zip(b)
        .map(|(x, y)| {
            assert_eq!(x.t_s, y.t_s, "samples at the same times");
            let (u, v) = (x.value(channel), y.value(channel));
            ((u - v).abs(), x.t_s, u, v)
        })
        .fold((0.0, 0.0, 0.0, 0.0), |w, d| if d.0 > w.0 { d } else { w })
}

/// The largest |value| of a channel.
pub fn peak(samples: &[Sample], channel: occupant::history::Channel) -> f64 {
    samples
        .iter()
        .map(|s| s.value(channel).abs())
        .fold(0.0, f64::max)
}

/// The paper scenario with the occupant's masses and springs scaled down to
/// `tiny`: body 1 is then a mass on a spring.
pub fn vanishing_occupant(tiny: f64) -> Scenario {
    let mut s = Scenario::built_in();
    s.occupant.torso_mass_kg = tiny;
    s.occupant.head_mass_kg = tiny;
    s.occupant.hip_stiffness_n_m_per_rad = tiny;
    s.occupant.neck_stiffness_n_m_per_rad = tiny;
    s
}

/// x1 = (v0/ω)·sin ωt, ω = √(k01/m1), at every sample, to `tol_m`.
#[track_caller]
pub fn assert_harmonic_car(samples: &[Sample], s: &Scenario, tol_m: f64, solver: &str) {
    let (m1, k01) = s.vehicle.front_structure().expect("body 1 on its spring");
    let omega = (k01 / m1).sqrt();
    let v0 = s.vehicle.speed_m_per_s;
    for sample in samples {
        let t = sample.t_s;
        assert_close(
            sample.state.x1_m,
            v0 / omega * (omega * t).sin(),
            tol_m,
            &format!("{solver} x1 at t = {t} s"),
        );
    }
}
