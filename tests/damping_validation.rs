//! Evidence for the dampers of issue 23 (`[vehicle] front_damping_n_s_per_m`
//! c01, `[occupant] hip_damping_n_m_s_per_rad` c12 and
//! `neck_damping_n_m_s_per_rad` c23), in both solvers:
//! - each single degree of freedom isolated (the car on its front structure,
//!   the torso on the hip, the head on the neck with the torso held) is a
//!   damped linear oscillator, m·q̈ + c·q̇ + k·q = 0, whose exact motion from
//!   rest at q = 0 with rate u0 is q = u0/ω_d·e^(−ζω_n t)·sin(ω_d t): its
//!   decay rate ζω_n and damped frequency ω_d = ω_n·√(1 − ζ²) are measured
//!   from each solver's history (`val_…`);
//! - E + D (the energy plus what the dampers dissipated) stays constant to
//!   each integrator's accuracy on the damped paper case, and the guard that
//!   judges every run counts D;
//! - the engine follows the analytic solver on the damped paper case within
//!   the undamped case's tolerances (tests/engine_validation.rs);
//! - zero damping is the paper's model, sample for sample.

use crate::common;

use common::{analytic_samples, engine_samples, worst_difference};
use occupant::Model;
use occupant::history::{Channel, Sample};
use occupant::scenario::{Scenario, VehicleMotion};
use occupant::solver::{self, AnalyticSolver, EngineSolver, SolverKind, StepAdvice, guard};
use std::path::Path;

/// The damping ratio of every single-degree-of-freedom case: ten cycles
/// decay by e^(−2π·10·ζ/√(1−ζ²)) ≈ 1/2.
const ZETA: f64 = 0.1;

/// The analytic solver (RK4 at 1e-5 s) against the closed form: decay
/// rate and damped frequency within this relative error (RK4's own error
/// over the run is ~(ω·dt)⁴ ≈ 1e-11; the measurement's, from a history
/// sampled every 1e-4 s, is what this allows).
const ANALYTIC_REL: f64 = 1e-6;
/// The engine (Richardson at its default 1e-4 s): its second-order
/// remainder, (ω·dt)² ≈ 2e-5 for the head's 43 rad/s.
const ENGINE_REL: f64 = 1e-4;

fn parse(text: &str) -> Result<Scenario, String> {
    Scenario::parse(text, Path::new("damped.toml")).map_err(|e| e.to_string())
}

/// The paper's case with the three dampers in the usual range: c01 gives
/// the car's front ζ = 0.05 (the rebound falls), c12 and c23 about
/// ζ = 0.2 on the torso and the head.
fn damped_paper() -> Scenario {
    let mut s = Scenario::built_in();
    s.vehicle.front_damping_n_s_per_m = 2865.0;
    s.occupant.hip_damping_n_m_s_per_rad = 16.0;
    s.occupant.neck_damping_n_m_s_per_rad = 1.8;
    s
}

/// One degree of freedom of the model, from rest at q = 0 with rate u0,
/// and its (mass, stiffness, damper) there.
struct Oscillator {
    scenario: Scenario,
    /// The coordinate q and its rate from a sample.
    q: fn(&Sample) -> [f64; 2],
    u0: f64,
    mass: f64,
    stiffness: f64,
    damping: f64,
}

impl Oscillator {
    fn omega_n(&self) -> f64 {
        (self.stiffness / self.mass).sqrt()
    }
    fn sigma(&self) -> f64 {
        0.5 * self.damping / self.mass
    }
    fn omega_d(&self) -> f64 {
        (self.omega_n().powi(2) - self.sigma().powi(2)).sqrt()
    }
    fn exact(&self, t: f64) -> f64 {
        self.u0 / self.omega_d() * (-self.sigma() * t).exp() * (self.omega_d() * t).sin()
    }
}

/// A scenario of the model on one degree of freedom: no gravity, no
/// panel, everything at rest at 0.
fn isolated() -> Scenario {
    let mut s = Scenario::built_in();
    s.gravity_m_per_s2 = 0.0;
    s.panels.clear();
    s.head = None;
    s.vehicle.speed_m_per_s = 0.0;
    s.simulation.output_interval_s = 1e-4;
    s.analytic.dt_s = 1e-5;
    s
}

/// The head on the neck, the torso held: the torso 1e9 kg (its inertia
/// about the hip 6e7 kg·m², so the inertial coupling C²/(I2·I3) is 1e-8)
/// on a car of 1e12 kg. The head's damped angular momentum passes to the
/// torso, which turns at a near-constant rate (3e-9 rad over the run), so
/// the coordinate is the neck's angle
/// θ3 − θ2: with θ̈2 ≈ 0 row 3 of the equations is
/// I3·(θ3 − θ2)¨ + c23·(θ3 − θ2)˙ + k23·(θ3 − θ2) = 0, I3 = m3·l3²/3.
fn head_on_neck() -> Oscillator {
    let mut s = isolated();
    s.vehicle.motion = VehicleMotion::FrontStructure {
        mass_kg: 1e12,
        front_stiffness_n_per_m: 1.0,
    };
    s.occupant.torso_mass_kg = 1e9;
    s.simulation.t_end_s = 0.5;
    let (m3, l3) = (s.occupant.head_mass_kg, s.occupant.head_length_m);
    let (i3, k23) = (m3 * l3 * l3 / 3.0, s.occupant.neck_stiffness_n_m_per_rad);
    let c23 = 2.0 * ZETA * (k23 * i3).sqrt();
    s.occupant.neck_damping_n_m_s_per_rad = c23;
    s.initial.omega3_rad_per_s = 1.0;
    Oscillator {
        scenario: s,
        q: |x| {
            let s = &x.state;
            [
                s.theta3_rad - s.theta2_rad,
                s.omega3_rad_per_s - s.omega2_rad_per_s,
            ]
        },
        u0: 1.0,
        mass: i3,
        stiffness: k23,
        damping: c23,
    }
}

/// The torso on the hip, the head vanishing (1 mg on a 1e-6 N·m/rad neck:
/// a pendulum of 7 rad/s, near the torso's 11.6, whose pull on the torso
/// is of the order of its mass ratio, 2e-8) on a car of 1e12 kg:
/// I2·θ̈2 + c12·θ̇2 + k12·θ2 = 0 with I2 = m2·l2²/3 + m3·l2², linear to the
/// angle's square (θ2 ≤ 2e-3 rad here).
fn torso_on_hip() -> Oscillator {
    let mut s = isolated();
    s.vehicle.motion = VehicleMotion::FrontStructure {
        mass_kg: 1e12,
        front_stiffness_n_per_m: 1.0,
    };
    s.occupant.head_mass_kg = 1e-6;
    s.occupant.neck_stiffness_n_m_per_rad = 1e-6;
    s.simulation.t_end_s = 3.0;
    let (m2, l2) = (s.occupant.torso_mass_kg, s.occupant.torso_length_m);
    let (m3, k12) = (
        s.occupant.head_mass_kg,
        s.occupant.hip_stiffness_n_m_per_rad,
    );
    let i2 = m2 * l2 * l2 / 3.0 + m3 * l2 * l2;
    let c12 = 2.0 * ZETA * (k12 * i2).sqrt();
    s.occupant.hip_damping_n_m_s_per_rad = c12;
    s.initial.omega2_rad_per_s = 0.02;
    Oscillator {
        scenario: s,
        q: |x| [x.state.theta2_rad, x.state.omega2_rad_per_s],
        u0: 0.02,
        mass: i2,
        stiffness: k12,
        damping: c12,
    }
}

/// The car on its front structure, the occupant vanishing (1 mg bodies;
/// their springs 0.01 N·m/rad, stiff enough for the car's 40 g to swing
/// them by less than 0.01 rad, so that the engine's Richardson pair
/// follows one motion): m1·ẍ1 + c01·ẋ1 + k01·x1 = 0 from the paper's
/// 15 m/s.
fn car_on_front() -> Oscillator {
    let mut s = common::vanishing_occupant(1e-6);
    s.occupant.hip_stiffness_n_m_per_rad = 1e-2;
    s.occupant.neck_stiffness_n_m_per_rad = 1e-2;
    s.gravity_m_per_s2 = 0.0;
    s.panels.clear();
    s.head = None;
    s.simulation.t_end_s = 1.5;
    s.simulation.output_interval_s = 1e-4;
    s.analytic.dt_s = 1e-5;
    let (m1, k01) = s.vehicle.front_structure().expect("body 1 free");
    let m = m1 + 2e-6; // the occupant's 2 mg ride along
    let c01 = 2.0 * ZETA * (k01 * m).sqrt();
    s.vehicle.front_damping_n_s_per_m = c01;
    Oscillator {
        u0: s.vehicle.speed_m_per_s,
        scenario: s,
        q: |x| [x.state.x1_m, x.state.v1_m_per_s],
        mass: m,
        stiffness: k01,
        damping: c01,
    }
}

/// (decay rate σ, damped frequency ω_d) measured from a history of
/// q = A·e^(−σt)·sin(ω_d t): the zero crossings of q (linear in the two
/// samples around each) are half a damped period apart, and there the
/// rate is ±A·ω_d·e^(−σt), so the rates at the first and last crossing
/// give σ.
fn measured(samples: &[Sample], q: fn(&Sample) -> [f64; 2]) -> (f64, f64) {
    let mut crossings: Vec<(f64, f64)> = Vec::new();
    for w in samples.windows(2).skip(1) {
        let ([a, ra], [b, rb]) = (q(&w[0]), q(&w[1]));
        if a != 0.0 && a.signum() != b.signum() {
            let f = a / (a - b);
            let t = w[0].t_s + f * (w[1].t_s - w[0].t_s);
            let r = ra + f * (rb - ra);
            crossings.push((t, r.abs()));
        }
    }
    assert!(crossings.len() >= 6, "{} zero crossings", crossings.len());
    let (first, last) = (crossings[0], crossings[crossings.len() - 1]);
    let half_periods = (crossings.len() - 1) as f64;
    let omega_d = std::f64::consts::PI * half_periods / (last.0 - first.0);
    let sigma = (first.1 / last.1).ln() / (last.0 - first.0);
    (sigma, omega_d)
}

/// Both measured figures of one solver's history against the closed form,
/// and the largest departure from the exact motion relative to the
/// amplitude u0/ω_d; returns (σ error, ω_d error, motion error), relative.
#[track_caller]
fn assert_oscillator(o: &Oscillator, samples: &[Sample], rel: f64, what: &str) -> [f64; 3] {
    let (sigma, omega_d) = measured(samples, o.q);
    let amplitude = o.u0 / o.omega_d();
    let motion = samples
        .iter()
        .map(|s| ((o.q)(s)[0] - o.exact(s.t_s)).abs())
        .fold(0.0, f64::max)
        / amplitude;
    let errors = [
        (sigma - o.sigma()).abs() / o.sigma(),
        (omega_d - o.omega_d()).abs() / o.omega_d(),
        motion,
    ];
    eprintln!(
        "{what}: σ {sigma:.9} vs {:.9}, ω_d {omega_d:.9} vs {:.9}; relative errors σ {:.2e}, ω_d {:.2e}, motion {:.2e}",
        o.sigma(),
        o.omega_d(),
        errors[0],
        errors[1],
        errors[2]
    );
    assert!(
        errors.iter().all(|e| *e <= rel),
        "{what}: relative errors (σ, ω_d, motion) {errors:?} beyond {rel:.0e}"
    );
    errors
}

/// Every sample of a run judged by the guard exactly as `run` judges it
/// (energy rise and, where nothing else dissipates, loss).
fn guarded_samples(scenario: &Scenario, kind: SolverKind) -> Result<Vec<Sample>, String> {
    let model = Model::from_scenario(scenario);
    let grid = scenario.simulation.grid();
    let (inner, step, loss_rate): (Box<dyn solver::Solver + '_>, StepAdvice, f64) = match kind {
        SolverKind::Analytic => (
            Box::new(AnalyticSolver::new(&model, scenario.analytic.dt_s)),
            StepAdvice::fixed(kind, scenario.analytic.dt_s),
            0.0,
        ),
        SolverKind::Engine => (
            Box::new(EngineSolver::new(&model, &scenario.engine, grid, false)),
            StepAdvice::fixed(kind, scenario.engine.dt_s),
            guard::engine_loss_rate_j_per_s(
                solver::limits::highest_spring_frequency(&model).0,
                scenario.engine.dt_s / f64::from(scenario.engine.substeps),
                model.energy_scale_j(&model.initial),
            ),
        ),
    };
    let mut g = guard::Guarded::new(inner, &model, step).judging_loss(loss_rate);
    let mut samples = Vec::new();
    solver::run(&mut g, &grid, &mut [&mut samples]).map_err(|e| e.to_string())?;
    Ok(samples)
}

/// The largest |E + D − E0| over a history, relative to the energy scale S,
/// and D at the end.
fn balance_drift(scenario: &Scenario, samples: &[Sample]) -> (f64, f64) {
    let model = Model::from_scenario(scenario);
    let scale = model.energy_scale_j(&model.initial);
    let e0 = samples[0].energy_j;
    let drift = samples
        .iter()
        .map(|s| (s.energy_j + s.damped_j - e0).abs())
        .fold(0.0, f64::max);
    (drift / scale, samples.last().unwrap().damped_j)
}

#[test]
fn val_damped_head_on_neck_decay_and_frequency_analytic() {
    let o = head_on_neck();
    assert_oscillator(
        &o,
        &analytic_samples(&o.scenario),
        ANALYTIC_REL,
        "head, analytic",
    );
}

#[test]
fn val_damped_head_on_neck_decay_and_frequency_engine() {
    let o = head_on_neck();
    assert_oscillator(&o, &engine_samples(&o.scenario), ENGINE_REL, "head, engine");
}

#[test]
fn val_damped_torso_on_hip_decay_and_frequency_analytic() {
    let o = torso_on_hip();
    assert_oscillator(
        &o,
        &analytic_samples(&o.scenario),
        ANALYTIC_REL,
        "torso, analytic",
    );
}

#[test]
fn val_damped_torso_on_hip_decay_and_frequency_engine() {
    let o = torso_on_hip();
    assert_oscillator(
        &o,
        &engine_samples(&o.scenario),
        ENGINE_REL,
        "torso, engine",
    );
}

#[test]
fn val_damped_front_structure_decay_and_frequency_analytic() {
    let o = car_on_front();
    assert_oscillator(
        &o,
        &analytic_samples(&o.scenario),
        ANALYTIC_REL,
        "car, analytic",
    );
}

#[test]
fn val_damped_front_structure_decay_and_frequency_engine() {
    let o = car_on_front();
    assert_oscillator(&o, &engine_samples(&o.scenario), ENGINE_REL, "car, engine");
}

/// The dissipation each solver integrates is the dampers' work: on the
/// isolated car, D(t) = E0 − E(t) of the exact motion, and D at the end is
/// E0·(1 − e^(−2σt)·…) computed from the exact x1, v1 at t_end.
#[test]
fn val_damped_front_structure_dissipation_is_the_energy_lost() {
    let o = car_on_front();
    let t = o.scenario.simulation.t_end_s;
    let (sig, wd) = (o.sigma(), o.omega_d());
    let x = o.exact(t);
    let v = o.u0 / wd * (-sig * t).exp() * (wd * (wd * t).cos() - sig * (wd * t).sin());
    let e0 = 0.5 * o.mass * o.u0 * o.u0;
    let lost = e0 - 0.5 * o.mass * v * v - 0.5 * o.stiffness * x * x;
    for (what, samples, rel) in [
        ("analytic", analytic_samples(&o.scenario), 1e-6),
        ("engine", engine_samples(&o.scenario), 1e-4),
    ] {
        let d = samples.last().unwrap().damped_j;
        eprintln!(
            "{what}: D {d} J vs exact {lost} J ({:.2e})",
            (d - lost).abs() / lost
        );
        assert!((d - lost).abs() <= rel * lost, "{what}: D {d} vs {lost}");
    }
}

/// E + D is the model's invariant with dampers: constant to RK4's accuracy
/// (the bound the guard gives RK4, 1e-6·S, with five orders to spare) on
/// the damped paper case, and the guard, which judges loss as well as rise
/// here (nothing but the dampers dissipates), passes it.
#[test]
fn val_damped_paper_energy_plus_dissipation_constant_analytic() {
    let s = damped_paper();
    let samples = guarded_samples(&s, SolverKind::Analytic).expect("the guard passes");
    let (drift, d) = balance_drift(&s, &samples);
    eprintln!("analytic: max |E + D − E0| = {drift:.2e}·S, D(t_end) = {d:.1} J");
    assert!(d > 1e3, "the dampers dissipated {d} J");
    assert!(drift < 1e-11, "E + D drifted by {drift:.2e}·S");
}

/// The engine's E + D: first order in its step (its implicit springs lose
/// energy at about ω²·h per second), Richardson removing most of it; within
/// the guard's bounds, which pass it.
#[test]
fn val_damped_paper_energy_plus_dissipation_constant_engine() {
    let s = damped_paper();
    let samples = guarded_samples(&s, SolverKind::Engine).expect("the guard passes");
    let (drift, d) = balance_drift(&s, &samples);
    let undamped = guarded_samples(&Scenario::built_in(), SolverKind::Engine).unwrap();
    let (drift0, _) = balance_drift(&Scenario::built_in(), &undamped);
    eprintln!(
        "engine: max |E + D − E0| = {drift:.2e}·S (undamped paper: {drift0:.2e}·S), D(t_end) = {d:.1} J"
    );
    assert!(d > 1e3, "the dampers dissipated {d} J");
    // the dampers add no error of their own beyond the springs'
    assert!(
        drift <= 2.0 * drift0.max(1e-9),
        "{drift:.2e} vs {drift0:.2e}"
    );
}

/// The two solvers' D agree as their motions do, and the engine follows
/// the analytic solver on the damped paper case within the undamped case's
/// tolerances (tests/engine_validation.rs).
#[test]
fn val_engine_matches_analytic_damped_paper() {
    let s = damped_paper();
    let (a, e) = (analytic_samples(&s), engine_samples(&s));
    for (channel, tol) in [
        (Channel::X1, 1e-4),
        (Channel::V1, 5e-3),
        (Channel::Theta2, 2e-6),
        (Channel::Theta3, 2e-6),
    ] {
        let (diff, t, _, _) = worst_difference(&a, &e, channel);
        eprintln!(
            "{}: max |analytic − engine| {diff:.3e} at {t} s",
            channel.name()
        );
        assert!(
            diff <= tol,
            "{}: {diff:.3e} > {tol:.0e} at {t} s",
            channel.name()
        );
    }
    let (da, de) = (a.last().unwrap().damped_j, e.last().unwrap().damped_j);
    eprintln!("D(t_end): analytic {da} J, engine {de} J");
    assert!((da - de).abs() <= 1e-5 * da, "D: {da} vs {de}");
    // and the dampers act: the car's rebound is slower than undamped
    let undamped = analytic_samples(&Scenario::built_in());
    let v_end = |h: &[Sample]| h.last().unwrap().state.v1_m_per_s;
    assert!(
        v_end(&a) > v_end(&undamped),
        "{} vs {}",
        v_end(&a),
        v_end(&undamped)
    );
}

/// Zero damping is the paper's model: the three keys at 0 give the paper's
/// samples exactly, in both solvers (and the dissipation is 0).
#[test]
fn regress_zero_damping_is_the_undamped_model_exactly() {
    let text = common::paper_text()
        .replace(
            "speed_m_per_s = 15.0",
            "speed_m_per_s = 15.0\nfront_damping_n_s_per_m = 0.0",
        )
        .replace(
            "neck_stiffness_n_m_per_rad = 200.0",
            "neck_stiffness_n_m_per_rad = 200.0\nhip_damping_n_m_s_per_rad = 0\nneck_damping_n_m_s_per_rad = 0.0",
        );
    let zero = parse(&text).expect("the keys are accepted");
    let paper = parse(&common::paper_text()).unwrap();
    assert_eq!(zero, paper, "0 is the default");
    let mut s = paper.clone();
    s.simulation.t_end_s = 0.02;
    let a = analytic_samples(&s);
    assert!(a.iter().all(|x| x.damped_j == 0.0));
    assert_eq!(a, analytic_samples(&zero_with_end(&zero, 0.02)));
    assert_eq!(
        engine_samples(&s),
        engine_samples(&zero_with_end(&zero, 0.02))
    );
}

fn zero_with_end(s: &Scenario, t_end_s: f64) -> Scenario {
    let mut s = s.clone();
    s.simulation.t_end_s = t_end_s;
    s
}

/// Each key is read onto its struct field of the same name.
#[test]
fn regress_damping_keys_read() {
    let text = common::paper_text()
        .replace(
            "speed_m_per_s = 15.0",
            "speed_m_per_s = 15.0\nfront_damping_n_s_per_m = 2865",
        )
        .replace(
            "neck_stiffness_n_m_per_rad = 200.0",
            "neck_stiffness_n_m_per_rad = 200.0\nhip_damping_n_m_s_per_rad = 16.0\nneck_damping_n_m_s_per_rad = 1.8",
        );
    let s = parse(&text).expect("accepted");
    assert_eq!(s.vehicle.front_damping_n_s_per_m, 2865.0);
    assert_eq!(s.occupant.hip_damping_n_m_s_per_rad, 16.0);
    assert_eq!(s.occupant.neck_damping_n_m_s_per_rad, 1.8);
    let m = Model::from_scenario(&s);
    assert_eq!(
        (
            m.front_damping_n_s_per_m,
            m.hip_damping_n_m_s_per_rad,
            m.neck_damping_n_m_s_per_rad
        ),
        (2865.0, 16.0, 1.8)
    );
}

/// A negative or non-finite damper is refused naming the key, the value
/// and the rule.
#[test]
fn regress_damping_keys_refused_when_negative_or_not_finite() {
    for (table_line, key) in [
        ("speed_m_per_s = 15.0", "front_damping_n_s_per_m"),
        (
            "neck_stiffness_n_m_per_rad = 200.0",
            "hip_damping_n_m_s_per_rad",
        ),
        (
            "neck_stiffness_n_m_per_rad = 200.0",
            "neck_damping_n_m_s_per_rad",
        ),
    ] {
        for bad in ["-1.0", "nan", "inf", "\"5\""] {
            let text =
                common::paper_text().replace(table_line, &format!("{table_line}\n{key} = {bad}"));
            let err = parse(&text).expect_err(&format!("{key} = {bad} refused"));
            assert!(err.contains(key), "{key} = {bad}: {err}");
            if bad != "\"5\"" {
                assert!(err.contains(">= 0"), "{key} = {bad}: {err}");
            }
        }
    }
}

/// The front damper belongs to the front structure: with a `[pulse]` it
/// is refused, as the front spring is.
#[test]
fn regress_front_damping_refused_with_a_pulse() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/sled_half_sine.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(Scenario::parse(&text, &path).is_ok());
    let with = text.replacen(
        "[vehicle]\n",
        "[vehicle]\nfront_damping_n_s_per_m = 100.0\n",
        1,
    );
    assert_ne!(with, text, "the scenario has a [vehicle] table");
    let err = Scenario::parse(&with, &path).unwrap_err().to_string();
    assert!(
        err.contains("front_damping_n_s_per_m") && err.contains("does not apply with a [pulse]"),
        "{err}"
    );
    // the hip and neck dampers do apply under a pulse, and its balance
    // E + D − W holds in both solvers (judged by the guard)
    let mut s = Scenario::parse(&text, &path).unwrap();
    s.occupant.hip_damping_n_m_s_per_rad = 16.0;
    s.occupant.neck_damping_n_m_s_per_rad = 1.8;
    for kind in [SolverKind::Analytic, SolverKind::Engine] {
        let samples = guarded_samples(&s, kind).expect("the guard passes");
        let d = samples.last().unwrap().damped_j;
        assert!(d > 0.0, "{kind:?}: D = {d}");
    }
}

/// The engine alone (no Richardson) is first order in its step on the
/// damper too: halving the step halves the decay rate's error (the
/// implicit motor damper's, measured 3.4e-3 at 1e-4 s, 1.7e-3 at 5e-5 s).
#[test]
fn val_engine_damped_decay_first_order_alone() {
    let error = |dt: f64| {
        let mut o = car_on_front();
        o.scenario.engine.dt_s = dt;
        o.scenario.engine.richardson = false;
        let (sigma, _) = measured(&engine_samples(&o.scenario), o.q);
        (sigma - o.sigma()).abs() / o.sigma()
    };
    let (coarse, fine) = (error(1e-4), error(5e-5));
    eprintln!("σ relative error alone: {coarse:.3e} at 1e-4 s, {fine:.3e} at 5e-5 s");
    let ratio = coarse / fine;
    assert!((ratio - 2.0).abs() <= 0.3, "ratio {ratio}");
}

/// DOP853 (the analytic default when no `dt_s` is given) carries the
/// dampers too: the car's damped decay and frequency at its default
/// tolerances, and E + D constant on the damped paper case (its dissipation
/// is a quadrature riding along, outside its error control, integrated at
/// its order).
#[test]
fn val_damped_front_structure_and_paper_dop853() {
    let dop853 = |s: &Scenario| {
        let model = Model::from_scenario(s);
        let mut samples = Vec::new();
        let mut solver = AnalyticSolver::dop853(&model, s.analytic.rtol, s.analytic.atol);
        solver::run(&mut solver, &s.simulation.grid(), &mut [&mut samples]).expect("runs");
        samples
    };
    let o = car_on_front();
    assert_oscillator(&o, &dop853(&o.scenario), ANALYTIC_REL, "car, dop853");
    let s = damped_paper();
    let samples = dop853(&s);
    let (drift, d) = balance_drift(&s, &samples);
    eprintln!("dop853: max |E + D − E0| = {drift:.2e}·S, D(t_end) = {d:.1} J");
    assert!(d > 1e3 && drift < 1e-9, "drift {drift:.2e}·S, D {d}");
}

/// Under a pulse (the sled's half-sine, without its panel) the balance is
/// E + D − W: the dampers' D and the pulse's
/// work W, each integrated by each solver, close it to the solver's
/// accuracy (RK4: to 1e-11·S, far inside its guard bound 1e-6·S; the engine: within
/// its guard bound 10 s⁻¹·dt·S).
#[test]
fn val_damped_pulse_balance_both_solvers() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/sled_half_sine.toml");
    let mut s = Scenario::parse(&std::fs::read_to_string(&path).unwrap(), &path).unwrap();
    s.occupant.hip_damping_n_m_s_per_rad = 16.0;
    s.occupant.neck_damping_n_m_s_per_rad = 1.8;
    // no panel: the contact law would dissipate too
    s.panels.clear();
    s.head = None;
    s.contact = None;
    s.engine = occupant::scenario::EngineSettings::default_for(false, s.simulation.t_end_s);
    let model = Model::from_scenario(&s);
    let scale = model.energy_scale_j(&model.initial);
    for (kind, rel) in [
        (SolverKind::Analytic, 1e-11),
        (
            SolverKind::Engine,
            guard::ENGINE_ENERGY_RISE_REL_PER_S * s.engine.dt_s,
        ),
    ] {
        let samples = guarded_samples(&s, kind).expect("the guard passes");
        let b0 = samples[0].energy_balance_j();
        let drift = samples
            .iter()
            .map(|x| (x.energy_balance_j() - b0).abs())
            .fold(0.0, f64::max)
            / scale;
        let last = samples.last().unwrap();
        eprintln!(
            "{kind:?} under the pulse: max |E + D − W − E0| = {drift:.2e}·S, D {:.1} J, W {:.1} J",
            last.damped_j, last.pulse_work_j
        );
        assert!(
            last.damped_j > 0.0 && drift <= rel,
            "{kind:?}: {drift:.2e}·S"
        );
    }
}
