//! Evidence for the analytic solver's DOP853 method (`[analytic] method =
//! "dop853"`) against references it did not produce: RK4 at a hundredth of
//! its default step (converged: within 7e-10 rad of DOP853 at rtol 1e-13 on
//! these scenarios) at every output time, through the contact law's events
//! and a pulse's kinks; the energy invariant, judged by the run's own guard;
//! and the refusals of the scenario keys.

use crate::common;

use assert_cmd::Command;
use common::paper_text;
use occupant::Model;
use occupant::history::{Channel, Sample};
use occupant::scenario::{AnalyticMethod, Scenario};
use occupant::simulate::solve;
use occupant::solver::{self, SolverKind};
use std::path::Path;

/// What the default tolerances must meet on the angles, at every output time.
const ANGLE_TOL_RAD: f64 = 1e-9;
/// The reference: RK4 at a hundredth of its default step.
const REFERENCE_DT_S: f64 = 1e-6;
/// Contact onset and release times against the reference's.
const EVENT_TOL_S: f64 = 1e-9;
/// Relative drift of T + V allowed on a conservative run.
const ENERGY_DRIFT_MAX: f64 = 1e-10;

fn scenario(file: &str) -> Scenario {
    Scenario::load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenarios")
            .join(file),
    )
    .expect("a repository scenario loads")
}

fn with_method(scenario: &Scenario, method: AnalyticMethod) -> Scenario {
    let mut s = scenario.clone();
    s.analytic.method = method;
    s
}

/// (onset, release) of each contact.
type Intervals = Vec<(f64, Option<f64>)>;

/// Every sample of an analytic run (on the grid a run samples at), and the
/// contact intervals.
fn run(scenario: &Scenario) -> (Vec<Sample>, Intervals) {
    let model = Model::from_scenario(scenario);
    let mut s = solver::analytic::solver(
        &model,
        &scenario.analytic,
        scenario.simulation.stop_at_contact,
    );
    let grid = scenario
        .simulation
        .sampling_grid(scenario.contact.is_some());
    let mut out = Vec::new();
    solver::run(s.as_mut(), &grid, &mut [&mut out]).expect("run succeeds");
    (out, s.contact_intervals())
}

/// DOP853 at the default tolerances, and the RK4 reference.
fn dop853_and_reference(file: &str) -> (Vec<Sample>, Vec<Sample>, [Intervals; 2]) {
    let s = scenario(file);
    let (d, di) = run(&with_method(&s, AnalyticMethod::Dop853));
    let mut r = with_method(&s, AnalyticMethod::Rk4);
    r.analytic.dt_s = REFERENCE_DT_S;
    let (rk, ri) = run(&r);
    (d, rk, [di, ri])
}

/// The worst |a − b| of `channel` over two histories on the same times, and when.
fn worst(a: &[Sample], b: &[Sample], channel: Channel) -> (f64, f64) {
    assert_eq!(a.len(), b.len(), "same number of samples");
    a.iter()
        .zip(b)
        .map(|(x, y)| {
            assert_eq!(x.t_s, y.t_s, "same output times");
            ((x.value(channel) - y.value(channel)).abs(), x.t_s)
        })
        .fold((0.0, 0.0), |w, d| if d.0 > w.0 { d } else { w })
}

#[track_caller]
fn assert_angles_match(file: &str, a: &[Sample], reference: &[Sample]) {
    for channel in [Channel::Theta2, Channel::Theta3] {
        let (diff, t) = worst(a, reference, channel);
        assert!(
            diff <= ANGLE_TOL_RAD,
            "{file}: {} of DOP853 at the default tolerances differs from RK4 at {REFERENCE_DT_S:e} s by {diff:.3e} rad at t = {t} s (> {ANGLE_TOL_RAD:e})",
            channel.name()
        );
    }
}

#[test]
fn val_paper_angles_within_1e9_rad_of_the_converged_reference() {
    let (d, rk, _) = dop853_and_reference("paper.toml");
    assert_angles_match("paper", &d, &rk);
    // the built-in scenario is the same case
    let (b, _) = run(&with_method(&Scenario::built_in(), AnalyticMethod::Dop853));
    assert_eq!(
        worst(&b, &d, Channel::Theta3).0,
        0.0,
        "built-in = paper.toml"
    );
}

#[test]
fn val_impact_events_and_angles_match_the_converged_reference() {
    let (d, rk, [di, ri]) = dop853_and_reference("paper_impact.toml");
    assert_angles_match("paper_impact", &d, &rk);
    assert_eq!(di.len(), ri.len(), "as many contacts: {di:?} vs {ri:?}");
    assert!(!di.is_empty(), "the head hits the panel");
    for ((onset, release), (r_onset, r_release)) in di.iter().zip(&ri) {
        assert!(
            (onset - r_onset).abs() < EVENT_TOL_S,
            "onset {onset} vs {r_onset}"
        );
        let (release, r_release) = (release.expect("released"), r_release.expect("released"));
        assert!(
            (release - r_release).abs() < EVENT_TOL_S,
            "release {release} vs {r_release}"
        );
    }
}

#[test]
fn val_pulse_angles_match_the_converged_reference_across_its_kinks() {
    let (d, rk, _) = dop853_and_reference("sled_half_sine.toml");
    assert_angles_match("sled_half_sine", &d, &rk);
}

#[test]
fn val_energy_is_conserved_and_every_guard_passes() {
    for file in ["no_contact.toml", "paper.toml"] {
        let s = with_method(&scenario(file), AnalyticMethod::Dop853);
        let (samples, _) = run(&s);
        let e0 = samples[0].energy_j;
        let (drift, t) = samples
            .iter()
            .map(|x| ((x.energy_j - e0).abs() / e0.abs(), x.t_s))
            .fold((0.0, 0.0), |w, d| if d.0 > w.0 { d } else { w });
        assert!(
            drift < ENERGY_DRIFT_MAX,
            "{file}: relative energy drift {drift:.3e} at t = {t} s (> {ENERGY_DRIFT_MAX:e})"
        );
    }
    // the run's own judges: limits, the energy and finiteness guard, contacts
    for file in [
        "no_contact.toml",
        "paper.toml",
        "paper_impact.toml",
        "sled_half_sine.toml",
        "stiff_panel.toml",
        "two_panels.toml",
    ] {
        let s = with_method(&scenario(file), AnalyticMethod::Dop853);
        if let Err(e) = solve(&s, SolverKind::Analytic) {
            panic!("{file} with dop853: {e}");
        }
    }
}

#[test]
fn val_watching_a_panel_without_a_law_leaves_the_trajectory_unchanged() {
    let paper = with_method(&Scenario::built_in(), AnalyticMethod::Dop853);
    let mut bare = paper.clone();
    bare.panels.clear();
    let (watched, _) = run(&paper);
    let (plain, _) = run(&bare);
    assert_eq!(
        worst(&watched, &plain, Channel::Theta3).0,
        0.0,
        "the contact (AtEvent::Continue) must not change the steps"
    );
}

#[test]
fn val_output_times_do_not_change_the_trajectory() {
    let fine = with_method(&Scenario::built_in(), AnalyticMethod::Dop853);
    let mut coarse = fine.clone();
    coarse.simulation.output_interval_s = 1e-2;
    let (f, _) = run(&fine);
    let (c, _) = run(&coarse);
    for sample in &c {
        let twin = f
            .iter()
            .find(|x| (x.t_s - sample.t_s).abs() < 1e-12)
            .expect("every coarse time is a fine time");
        // the same steps; the interpolant at the same time up to round-off
        assert!(
            (twin.state.theta3_rad - sample.state.theta3_rad).abs() < 1e-14,
            "t = {}: {} vs {}",
            sample.t_s,
            twin.state.theta3_rad,
            sample.state.theta3_rad
        );
    }
}

/// `text` with `[analytic] dt_s = 1e-4` replaced by `lines`.
fn analytic(lines: &str) -> String {
    let text = paper_text();
    let old = "[analytic]\ndt_s = 1e-4";
    assert!(text.contains(old), "paper.toml has an [analytic] dt_s line");
    let end = text.find(old).unwrap() + old.len();
    let rest = &text[end..];
    let rest = &rest[rest.find('\n').unwrap_or(rest.len())..];
    format!(
        "{}[analytic]\n{lines}{rest}",
        &text[..text.find(old).unwrap()]
    )
}

#[track_caller]
fn refused(lines: &str, needles: &[&str]) {
    let err = Scenario::parse(&analytic(lines), Path::new("case.toml"))
        .expect_err("refused")
        .to_string();
    for needle in needles {
        assert!(err.contains(needle), "the error names {needle:?}: {err}");
    }
}

#[test]
fn keys_read_as_documented() {
    let s = Scenario::parse(
        &analytic("method = \"dop853\"\nrtol = 1e-8"),
        Path::new("a"),
    )
    .unwrap();
    assert_eq!(s.analytic.method, AnalyticMethod::Dop853);
    assert_eq!((s.analytic.rtol, s.analytic.atol), (1e-8, 1e-13));
    let s = Scenario::parse(&analytic("method = \"rk4\"\ndt_s = 1e-5"), Path::new("a")).unwrap();
    assert_eq!(s.analytic.method(), AnalyticMethod::Rk4);
    assert_eq!(s.analytic.dt_s, 1e-5);
    // resolved once, for every command: `dt_s` alone is RK4 at that step
    // (the paper's file names it), `rtol` alone DOP853, neither the default
    let paper = Scenario::built_in();
    assert_eq!(paper.analytic.method, AnalyticMethod::Rk4);
    let s = Scenario::parse(&analytic("rtol = 1e-9"), Path::new("a")).unwrap();
    assert_eq!(s.analytic.method, AnalyticMethod::Dop853);
    let s = Scenario::parse(&analytic(""), Path::new("a")).unwrap();
    assert_eq!(
        s.analytic.method,
        occupant::scenario::DEFAULT_ANALYTIC_METHOD
    );
}

#[test]
fn bad_analytic_method_and_tolerances() {
    refused(
        "method = \"euler\"",
        &[
            "case.toml",
            "`analytic.method`",
            "\"euler\"",
            "\"rk4\"",
            "\"dop853\"",
        ],
    );
    refused("method = 4", &["`analytic.method`", "must be a string"]);
    refused(
        "method = \"rk4\"\nrtol = 1e-8",
        &["`analytic.rtol`", "1e-8", "method = \"dop853\""],
    );
    refused(
        "dt_s = 1e-4\natol = 1e-8",
        &["`analytic.atol`", "RK4's fixed step", "name the method"],
    );
    refused(
        "method = \"dop853\"\ndt_s = 1e-4",
        &["`analytic.dt_s`", "chooses its own steps"],
    );
    refused(
        "method = \"dop853\"\nrtol = 1e-20",
        &["`analytic.rtol`", "1e-20", "round-off"],
    );
    refused(
        "method = \"dop853\"\natol = 2.0",
        &["`analytic.atol`", "2.0"],
    );
    refused("method = \"dop853\"\nrtol = -1e-8", &["`analytic.rtol`"]);
}

#[test]
fn bad_method_exits_2_naming_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("case.toml");
    std::fs::write(&path, analytic("method = \"rk45\"")).unwrap();
    let out = Command::cargo_bin("occupant")
        .unwrap()
        .args(["run", path.to_str().unwrap(), "--out"])
        .arg(dir.path().join("out"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("analytic.method") && stderr.contains("case.toml"),
        "{stderr}"
    );
}

/// Pins the sweep case where DOP853 first failed: the head (6 kg, 15 m/s)
/// overlaps the corner of a panel moved 5 cm closer, the contact force's
/// normal switches faces at once (a jump that is no event), and the steps
/// must shrink to about 1e-13 s to pass it; a floor of 1e-12 s refused the run.
#[test]
fn regress_dop853_steps_over_a_jump_of_the_contact_force() {
    let mut s = with_method(&scenario("paper_impact.toml"), AnalyticMethod::Dop853);
    s.simulation.t_end_s = 0.08;
    s.occupant.head_mass_kg = 6.0;
    for point in &mut s.panels[0].points_m {
        point[0] -= 0.05;
    }
    if let Err(e) = solve(&s, SolverKind::Analytic) {
        panic!("the run fails: {e}");
    }
}

/// The harmonic oscillator x'' = −ω²x of period 1 s from x = 1, v = 0:
/// x = cos ωt, v = −ω sin ωt.
const OMEGA: f64 = std::f64::consts::TAU;

struct Oscillator;

impl solver::ode::OdeSystem<2> for Oscillator {
    fn derivative(&self, _t: f64, y: &[f64; 2]) -> [f64; 2] {
        [y[1], -OMEGA * OMEGA * y[0]]
    }
}

impl ode_solvers::System<f64, ode_solvers::Vector2<f64>> for Oscillator {
    fn system(&self, _t: f64, y: &ode_solvers::Vector2<f64>, dy: &mut ode_solvers::Vector2<f64>) {
        dy[0] = y[1];
        dy[1] = -OMEGA * OMEGA * y[0];
    }
}

/// The larger error of (x, v/ω) at `t` against the closed form.
fn oscillator_error(t: f64, x: f64, v: f64) -> f64 {
    let (sin, cos) = (OMEGA * t).sin_cos();
    (x - cos).abs().max((v / OMEGA + sin).abs())
}

/// Our DOP853 against an independent implementation of the same method
/// (`ode_solvers`' Dop853, from Hairer's code) on a closed-form problem:
/// five periods of the harmonic oscillator at rtol 1e-10, atol 1e-12. Both
/// end within 1e-8 of the closed form (the tolerance per step, accumulated
/// over the steps), within 1e-8 of each other, and with step counts of the
/// same order (within a factor of 2: the same method, controller and first
/// step heuristic take nearly the same steps).
#[test]
fn val_dop853_against_ode_solvers_on_the_harmonic_oscillator() {
    use solver::dop853::{Dop853, Dop853Settings};
    use solver::ode::Integrator as _;
    const T_END: f64 = 5.0;
    const RTOL: f64 = 1e-10;
    const ATOL: f64 = 1e-12;
    const BOUND: f64 = 1e-8;

    let mut ours = Dop853::new(
        0.0,
        [1.0, 0.0],
        Dop853Settings {
            rtol: RTOL,
            atol: ATOL,
            ..Dop853Settings::default()
        },
    );
    ours.advance_to(&Oscillator, T_END).expect("integrates");
    assert_eq!(ours.t(), T_END);
    let [x, v] = *ours.y();
    let (kept, rejected) = ours.step_counts();
    let our_error = oscillator_error(T_END, x, v);

    let mut theirs = ode_solvers::Dop853::new(
        Oscillator,
        0.0,
        T_END,
        T_END,
        ode_solvers::Vector2::new(1.0, 0.0),
        RTOL,
        ATOL,
    );
    theirs.set_output(ode_solvers::OutputType::Sparse);
    let stats = theirs.integrate().expect("ode_solvers integrates");
    let (t_theirs, y_theirs) = (
        *theirs.x_out().last().unwrap(),
        *theirs.y_out().last().unwrap(),
    );
    assert!(
        (t_theirs - T_END).abs() < 1e-12,
        "ode_solvers ended at {t_theirs}"
    );
    let their_error = oscillator_error(T_END, y_theirs[0], y_theirs[1]);
    eprintln!(
        "ours: error {our_error:.2e}, {kept} kept + {rejected} rejected steps; \
         ode_solvers: error {their_error:.2e}, {} accepted + {} rejected steps",
        stats.accepted_steps, stats.rejected_steps
    );

    assert!(
        our_error < BOUND,
        "our DOP853 is {our_error:e} off the closed form"
    );
    assert!(
        their_error < BOUND,
        "ode_solvers is {their_error:e} off the closed form"
    );
    let between = (x - y_theirs[0]).abs().max((v - y_theirs[1]).abs() / OMEGA);
    assert!(between < BOUND, "the two differ by {between:e}");
    let ratio = kept as f64 / f64::from(stats.accepted_steps);
    assert!(
        (0.5..=2.0).contains(&ratio),
        "kept steps: ours {kept}, ode_solvers {}",
        stats.accepted_steps
    );
}
