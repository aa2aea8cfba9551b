//! Evidence for the Rapier cross-check: it reproduces the analytic solver
//! within the tolerances at its default step, converges at first
//! order, loses energy in proportion to its step, and meets the same closed
//! forms and equilibrium as the analytic model.

use crate::common;

use common::{analytic_samples, assert_close, engine_samples, peak, worst_difference};
use occupant::history::{Channel, Sample};
use occupant::scenario::Scenario;

// Paper scenario at the default [engine] settings, engine against analytic.
const X1_MAX_ABS_M: f64 = 1e-4;
const V1_MAX_ABS_M_PER_S: f64 = 5e-3;
const THETA2_MAX_ABS_RAD: f64 = 2e-4;
const THETA3_MAX_ABS_RAD: f64 = 5e-4;
/// ω2, ω3 and v_cg3_rel: max difference relative to the channel's peak.
const RATES_MAX_REL_TO_PEAK: f64 = 5e-4;
/// At the defaults (Richardson extrapolation at 1e-4 s): θ2 and θ3, the
/// issue's target for the paper scenario.
const DEFAULT_THETA_MAX_ABS_RAD: f64 = 2e-6;
/// Richardson at 1e-5 s: its second-order remainder, 100 times smaller.
const RICHARDSON_FINE_THETA_MAX_ABS_RAD: f64 = 2e-8;
/// First order: halving the step halves the error.
const FIRST_ORDER_RATIO: f64 = 2.0;
const FIRST_ORDER_RATIO_TOL: f64 = 0.3;
/// Rigid-occupant limit through the engine at its default step: its
/// first-order error is about 3e-5 m on the paper run; 1e-4 m is the
/// x1 tolerance above.
const RIGID_X1_TOL_M: f64 = 1e-4;
/// At rest the engine's state may only move by round-off.
const REST_TOL: f64 = 1e-12;

fn paper() -> Scenario {
    Scenario::built_in()
}

/// The paper scenario with the engine alone (no Richardson extrapolation)
/// at 1e-5 s and 4 substeps: the first-order method the tests below measure.
fn paper_engine_alone() -> Scenario {
    let mut s = paper();
    s.engine.dt_s = 1e-5;
    s.engine.substeps = 4;
    s.engine.richardson = false;
    s
}

/// Fails with the channel, the time of the worst difference and both values.
#[track_caller]
fn assert_within(analytic: &[Sample], engine: &[Sample], channel: Channel, tol: f64, what: &str) {
    let (diff, t, a, e) = worst_difference(analytic, engine, channel);
    assert!(
        diff <= tol,
        "{}: max |analytic − engine| = {diff:.3e} {} > {tol:.1e} ({what}) at t = {t} s: analytic {a}, engine {e}",
        channel.name(),
        channel.unit()
    );
}

#[test]
fn val_engine_matches_analytic_on_the_paper_scenario() {
    let s = paper_engine_alone();
    let (a, e) = (analytic_samples(&s), engine_samples(&s));
    assert_within(&a, &e, Channel::X1, X1_MAX_ABS_M, "absolute");
    assert_within(&a, &e, Channel::V1, V1_MAX_ABS_M_PER_S, "absolute");
    assert_within(&a, &e, Channel::Theta2, THETA2_MAX_ABS_RAD, "absolute");
    assert_within(&a, &e, Channel::Theta3, THETA3_MAX_ABS_RAD, "absolute");
    for channel in [Channel::Omega2, Channel::Omega3, Channel::VCg3Rel] {
        let tol = RATES_MAX_REL_TO_PEAK * peak(&a, channel);
        assert_within(&a, &e, channel, tol, "0.05 % of the analytic peak");
    }
}

#[test]
fn val_richardson_extrapolation_reaches_the_analytic_angles() {
    let s = paper();
    assert!(s.engine.richardson, "the default");
    let (a, e) = (analytic_samples(&s), engine_samples(&s));
    for channel in [Channel::Theta2, Channel::Theta3] {
        assert_within(&a, &e, channel, DEFAULT_THETA_MAX_ABS_RAD, "the defaults");
    }
    // second order: a tenth of the step, a hundredth of the error
    let mut fine = paper_engine_alone();
    fine.engine.richardson = true;
    let e = engine_samples(&fine);
    for channel in [Channel::Theta2, Channel::Theta3] {
        assert_within(
            &a,
            &e,
            channel,
            RICHARDSON_FINE_THETA_MAX_ABS_RAD,
            "Richardson at 1e-5 s",
        );
    }
}

#[test]
fn val_engine_converges_at_first_order_and_loses_energy_in_proportion() {
    let mut s = paper_engine_alone();
    let a = analytic_samples(&s);
    let coarse = engine_samples(&s);
    s.engine.dt_s *= 0.5;
    let fine = engine_samples(&s);
    for channel in [
        Channel::X1,
        Channel::V1,
        Channel::Theta2,
        Channel::Theta3,
        Channel::Omega2,
        Channel::Omega3,
    ] {
        let ratio =
            worst_difference(&a, &coarse, channel).0 / worst_difference(&a, &fine, channel).0;
        assert_close(
            ratio,
            FIRST_ORDER_RATIO,
            FIRST_ORDER_RATIO_TOL,
            &format!("{}: max error at dt / at dt/2", channel.name()),
        );
    }
    let change = |h: &[Sample]| h.last().unwrap().energy_j - h[0].energy_j;
    let (de_coarse, de_fine) = (change(&coarse), change(&fine));
    assert!(
        de_coarse < 0.0 && de_fine < 0.0,
        "the engine loses energy: {de_coarse} J, {de_fine} J"
    );
    assert_close(
        de_coarse / de_fine,
        FIRST_ORDER_RATIO,
        FIRST_ORDER_RATIO_TOL,
        "energy change at dt / at dt/2",
    );
}

#[test]
fn val_rigid_occupant_limit_through_the_engine() {
    // 1e-6 kg rather than the analytic test's 1e-9: a mass ratio of 1e12
    // would strain the engine's multibody mass matrix for nothing.
    let s = common::vanishing_occupant(1e-6);
    common::assert_harmonic_car(&engine_samples(&s), &s, RIGID_X1_TOL_M, "engine");
}

#[test]
fn val_equilibrium_at_rest_through_the_engine() {
    let mut s = paper();
    s.vehicle.speed_m_per_s = 0.0;
    s.simulation.t_end_s = 0.02;
    // at rest the neck carries the head's weight: compression m3·g along
    // body 3, the torso pushing the head up
    let weight = s.occupant.head_mass_kg * s.gravity_m_per_s2;
    for sample in engine_samples(&s) {
        for (channel, v) in Channel::ALL.iter().zip(sample.values()) {
            let v = match channel {
                Channel::NeckFy => v - weight,
                Channel::NeckAxial => v + weight,
                _ => v,
            };
            if *channel != Channel::Energy {
                assert!(
                    v.abs() <= REST_TOL,
                    "{} = {v} at t = {} s: the occupant at rest moved",
                    channel.name(),
                    sample.t_s
                );
            }
        }
    }
}

#[test]
fn both_solvers_start_from_the_same_state() {
    // A non-trivial initial state exercises every sign convention.
    let mut s = paper();
    s.initial.x1_m = 0.01;
    s.initial.theta2_rad = 0.3;
    s.initial.theta3_rad = 0.5;
    s.initial.omega2_rad_per_s = 1.0;
    s.initial.omega3_rad_per_s = -2.0;
    s.simulation.t_end_s = 0.01;
    let (a, e) = (analytic_samples(&s), engine_samples(&s));
    let (a0, e0) = (&a[0], &e[0]);
    assert_eq!((a0.t_s, e0.t_s), (0.0, 0.0));
    for channel in Channel::ALL {
        let (x, y) = (a0.value(channel), e0.value(channel));
        if channel.from_accelerations() {
            // The engine's accelerations are differences over its own first
            // steps (first-order accurate, ≈0.014 m/s² on a1 at dt = 1e-5),
            // not a function of the state: judged as every rate channel is,
            // against the channel's peak over the run.
            let tol = RATES_MAX_REL_TO_PEAK * peak(&a, channel);
            assert_close(x, y, tol, &format!("t = 0: {}", channel.name()));
        } else {
            let tol = 4.0 * f64::EPSILON * x.abs().max(1.0);
            assert_close(
                x,
                y,
                tol,
                &format!("t = 0: {} identical to round-off", channel.name()),
            );
        }
    }
    // and they stay together over the first 10 ms
    assert_within(
        &a,
        &e,
        Channel::Theta3,
        THETA3_MAX_ABS_RAD,
        "from a tilted start",
    );
}
