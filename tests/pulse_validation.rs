//! Crash pulses driving body 1, validated against things we did not write:
//! the paper's own spring run fed back as a table, a uniform field's
//! conserved energy, the energy balance with the prescribed motion's work,
//! RK4's order, and the engine against the analytic solver.

use crate::common;

use common::{analytic_samples, assert_close, engine_samples};
use occupant::history::{Channel, Sample};
use occupant::model::Model;
use occupant::scenario::{PulseShape, Scenario, VehicleMotion};
use std::path::Path;

fn paper() -> Scenario {
    Scenario::built_in()
}

/// The paper's occupant under `shape`, no panels.
fn pulsed(shape: PulseShape) -> Scenario {
    let mut s = paper();
    s.vehicle.motion = VehicleMotion::Pulse(shape);
    s.head = None;
    s.panels.clear();
    s
}

fn half_sine() -> PulseShape {
    PulseShape::HalfSine {
        peak_m_per_s2: 25.0 * 9.80665,
        duration_s: 0.08,
    }
}

fn worst(a: &[Sample], b: &[Sample], c: Channel) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x.value(c) - y.value(c)).abs())
        .fold(0.0, f64::max)
}

/// The paper's spring run, its own a1 history fed back as a `table` pulse,
/// reproduces θ2 and θ3: the angle equations depend on body 1 only through
/// a1(t). What remains is the linear interpolation's O(h²·a1'') error:
/// below 2e-6 rad at 1e-4 s spacing, and 100 times smaller at 1e-5 s
/// (measured: θ3 1.74e-6 and 1.74e-8 rad). The 1e-8 rad at 1e-5 s
/// is not reachable with linear interpolation: its own 2e-6 at 1e-4 s
/// implies 2e-8 at a tenth of the spacing.
#[test]
fn val_the_spring_runs_own_pulse_reproduces_its_angles() {
    let difference = |spacing: f64| {
        let mut spring = paper();
        spring.head = None;
        spring.panels.clear();
        spring.simulation.output_interval_s = spacing;
        spring.analytic.dt_s = spacing.min(1e-4);
        let reference = analytic_samples(&spring);
        let samples = reference
            .iter()
            .map(|s| (s.t_s, s.accelerations.a1_m_per_s2))
            .collect();
        let mut fed = pulsed(PulseShape::Table { samples });
        fed.simulation = spring.simulation.clone();
        fed.analytic = spring.analytic.clone();
        let replay = analytic_samples(&fed);
        // the prescribed x1 is the table's exact integral
        assert!(worst(&reference, &replay, Channel::X1) < 1e-6 * spacing / 1e-4);
        [Channel::Theta2, Channel::Theta3].map(|c| worst(&reference, &replay, c))
    };
    let (coarse, fine) = (difference(1e-4), difference(1e-5));
    for k in 0..2 {
        assert!(coarse[k] < 2e-6, "at 1e-4 s spacing: {:.3e} rad", coarse[k]);
        let ratio = coarse[k] / fine[k];
        assert!(
            (95.0..105.0).contains(&ratio),
            "second order in the spacing: {:.3e} → {:.3e} rad, ratio {ratio:.1}",
            coarse[k],
            fine[k]
        );
    }
}

/// In the car's frame a constant deceleration is a uniform field: with
/// gravity off, a step trapezoid and no contact, T_rel + V_springs + V_field
/// is conserved, V_field = a1·(B2·sin θ2 + B3·sin θ3) the field's potential.
#[test]
fn val_a_step_pulse_is_a_uniform_field_that_conserves_its_energy() {
    let a1 = -20.0 * 9.80665;
    let mut s = pulsed(PulseShape::Trapezoid {
        peak_m_per_s2: -a1,
        rise_s: 0.0,
        plateau_s: 0.2,
        fall_s: 0.0,
    });
    s.gravity_m_per_s2 = 0.0;
    let model = Model::from_scenario(&s);
    let (m2, m3) = (model.torso.mass_kg, model.head.mass_kg);
    let (l2, l3) = (model.torso.length_m, model.head.length_m);
    let (b2, b3) = (m2 * l2 / 2.0 + m3 * l2, m3 * l3 / 2.0);
    let invariant = |x: &Sample| {
        let mut rel = x.state;
        rel.v1_m_per_s = 0.0;
        rel.x1_m = 0.0;
        // T + V of the occupant moving relative to a car at rest, springs
        // included (gravity is off): the model's own energy at v1 = 0
        let t_rel_plus_springs = model.energy_j(&rel);
        let field = a1 * (b2 * x.state.theta2_rad.sin() + b3 * x.state.theta3_rad.sin());
        t_rel_plus_springs + field
    };
    let h = analytic_samples(&s);
    let i0 = invariant(&h[0]);
    // relative to the energy the field exchanges with the occupant
    let scale = h
        .iter()
        .map(|x| (a1 * (b2 * x.state.theta2_rad.sin() + b3 * x.state.theta3_rad.sin())).abs())
        .fold(0.0, f64::max);
    let drift = h
        .iter()
        .map(|x| (invariant(x) - i0).abs())
        .fold(0.0, f64::max);
    assert!(
        drift <= 1e-9 * scale,
        "relative drift {:.3e}",
        drift / scale
    );
    // and the field did move the occupant
    assert!(h.last().unwrap().state.theta2_rad > 1.0);
}

/// ∫ v1 dP_x over a history by the trapezoid rule: the work of the
/// prescribed motion, P_x the occupant's momentum along x.
fn prescribed_work_j(model: &Model, h: &[Sample]) -> f64 {
    let d = model.dynamics();
    h.windows(2)
        .map(|w| {
            0.5 * (w[0].state.v1_m_per_s + w[1].state.v1_m_per_s)
                * (d.momentum_x(&w[1].state) - d.momentum_x(&w[0].state))
        })
        .sum()
}

/// Under a pulse `energy_j` is the occupant's T + V in the ground frame:
/// it changes by exactly the work of the prescribed motion (no dissipation
/// without a contact law), here computed from the samples alone.
#[test]
fn val_the_energy_changes_by_the_prescribed_motions_work() {
    let mut s = pulsed(half_sine());
    s.simulation.output_interval_s = 1e-5;
    let model = Model::from_scenario(&s);
    let h = analytic_samples(&s);
    let de = h.last().unwrap().energy_j - h[0].energy_j;
    let w = prescribed_work_j(&model, &h);
    assert!(de < -1000.0, "the pulse takes energy out: {de} J");
    assert_close(de, w, 1e-6 * de.abs(), "ΔE against ∫ v1 dP_x");
    // the solver's own integral of the work agrees
    assert_close(
        h.last().unwrap().pulse_work_j,
        w,
        1e-6 * w.abs(),
        "RK4's work state against the samples' quadrature",
    );
}

/// The steps land on the pulse's kinks, so RK4 keeps its fourth order: the
/// error ratio from dt to dt/2 is 16 ± 3, against a 1e-6 s run (a
/// trapezoid's corners fall between the default steps' output times).
#[test]
fn val_rk4_keeps_fourth_order_under_a_pulse_with_corners() {
    let shape = PulseShape::Trapezoid {
        peak_m_per_s2: 250.0,
        rise_s: 0.01234,
        plateau_s: 0.03141,
        fall_s: 0.02718,
    };
    let end = |dt: f64| {
        let mut s = pulsed(shape.clone());
        s.simulation.output_interval_s = 1e-3;
        s.analytic.dt_s = dt;
        *analytic_samples(&s).last().unwrap()
    };
    let fine = end(1e-6);
    let errors: Vec<f64> = [2e-4, 1e-4, 5e-5]
        .iter()
        .map(|dt| (end(*dt).state.theta3_rad - fine.state.theta3_rad).abs())
        .collect();
    for w in errors.windows(2) {
        let ratio = w[0] / w[1];
        assert!(
            (13.0..19.0).contains(&ratio),
            "ratio {ratio:.2} (errors {errors:?})"
        );
    }
}

/// The engine follows a pulse by the existing tolerances: θ2 2e-4 rad, θ3
/// 5e-4 rad, rates within 5e-4 of their peaks.
#[test]
fn val_the_engine_follows_the_pulse() {
    let s = pulsed(half_sine());
    let (a, e) = (analytic_samples(&s), engine_samples(&s));
    assert!(worst(&a, &e, Channel::Theta2) < 2e-4);
    assert!(worst(&a, &e, Channel::Theta3) < 5e-4);
    for c in [Channel::Omega2, Channel::Omega3] {
        let peak = a.iter().map(|x| x.value(c).abs()).fold(0.0, f64::max);
        assert!(worst(&a, &e, c) < 5e-4 * peak, "{}", c.name());
    }
    // the prescribed motion is the same in both, to round-off
    assert!(worst(&a, &e, Channel::V1) < 1e-12);
    assert!(worst(&a, &e, Channel::A1) < 1e-9);
}

/// The scenario keys: what the issue names, refused with the key and rule.
#[test]
fn bad_pulse_tables_are_refused_with_key_and_rule() {
    let base = occupant::scenario::BUILT_IN_PAPER
        .replace("mass_kg = 1026.68", "")
        .replace("front_stiffness_n_per_m = 800000.0", "");
    let with = |pulse: &str| format!("{base}\n[pulse]\n{pulse}\n");
    let refused = |pulse: &str, needles: &[&str]| {
        let e = Scenario::parse(&with(pulse), Path::new("p.toml"))
            .expect_err("refused")
            .to_string();
        for n in needles {
            assert!(e.contains(n), "{pulse}: names {n:?}: {e}");
        }
    };
    assert!(
        Scenario::parse(
            &with("shape = \"half_sine\"\npeak_deceleration_g = 25\nduration_s = 0.08"),
            Path::new("p.toml")
        )
        .is_ok()
    );
    refused(
        "shape = \"half_sine\"\npeak_deceleration_g = 25\nduration_s = 0.08\nrise_s = 0.01",
        &["`pulse.rise_s`", "does not apply to shape = \"half_sine\""],
    );
    refused(
        "shape = \"half_sine\"\nduration_s = 0.08",
        &["`pulse.peak_deceleration_g`", "exactly one of"],
    );
    refused(
        "shape = \"half_sine\"\npeak_deceleration_g = 25\npeak_deceleration_m_per_s2 = 245\nduration_s = 0.08",
        &["exactly one of"],
    );
    refused(
        "shape = \"haversine\"\npeak_deceleration_g = 0\nduration_s = 0.08",
        &["`pulse.peak_deceleration_g` = 0", "> 0"],
    );
    refused(
        "shape = \"half_sine\"\npeak_deceleration_g = 25\nduration_s = -1",
        &["`pulse.duration_s` = -1", "> 0"],
    );
    refused(
        "shape = \"trapezoid\"\npeak_deceleration_g = 25\nrise_s = 0\nplateau_s = 0\nfall_s = 0",
        &["must be > 0"],
    );
    refused("shape = \"sawtooth\"", &["`pulse.shape`", "half_sine"]);
    refused(
        "shape = \"table\"\nfile = \"missing.csv\"",
        &["`pulse.file`", "missing.csv"],
    );
    // a pulse with the front structure's keys
    let both = format!(
        "{}\n[pulse]\nshape = \"half_sine\"\npeak_deceleration_g = 25\nduration_s = 0.08\n",
        occupant::scenario::BUILT_IN_PAPER
    );
    let e = Scenario::parse(&both, Path::new("p.toml"))
        .expect_err("refused")
        .to_string();
    assert!(
        e.contains("`vehicle.mass_kg`") && e.contains("the pulse prescribes body 1's motion"),
        "{e}"
    );
}
