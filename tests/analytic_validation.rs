//! Evidence for the analytic solver against references it did not produce:
//! an invariant (energy), the integrator's convergence order, closed forms
//! (rigid occupant, linearized oscillations) and the equilibrium.

use crate::common;

use common::{analytic_samples, assert_close};
use nalgebra::{Matrix3, SymmetricEigen};
use occupant::history::Sample;
use occupant::scenario::Scenario;

/// The bound on the relative drift of T + V at the default step.
const ENERGY_DRIFT_MAX: f64 = 1e-9;
/// Fourth order: halving the step divides the error by 16 ± 2.
const RK4_RATIO: f64 = 16.0;
const RK4_RATIO_TOL: f64 = 2.0;
/// Rigid-occupant limit: x1 against (v0/ω)·sin ωt.
const RIGID_X1_TOL_M: f64 = 1e-9;
/// Linearized natural frequencies, relative.
const FREQUENCY_REL_TOL: f64 = 1e-6;

fn paper() -> Scenario {
    Scenario::built_in()
}

fn end(samples: &[Sample]) -> &Sample {
    samples.last().expect("at least one sample")
}

#[test]
fn val_energy_is_conserved_over_the_paper_run() {
    let samples = analytic_samples(&paper());
    let e0 = samples[0].energy_j;
    let (worst, t) = samples
        .iter()
        .map(|s| ((s.energy_j - e0).abs() / e0.abs(), s.t_s))
        .fold((0.0, 0.0), |a, b| if b.0 > a.0 { b } else { a });
    assert!(
        worst < ENERGY_DRIFT_MAX,
        "relative energy drift {worst:.3e} at t = {t} s exceeds {ENERGY_DRIFT_MAX:e}"
    );
}

#[test]
fn val_rk4_is_fourth_order_on_the_paper_run() {
    // One output interval over the whole run, so the step is exactly dt.
    let at = |dt: f64| {
        let mut s = paper();
        s.simulation.output_interval_s = s.simulation.t_end_s;
        s.analytic.dt_s = dt;
        end(&analytic_samples(&s)).state
    };
    // The end-state errors of x1, v1, θ2 and θ3 are in the asymptotic regime
    // from dt = 1e-3 (measured ratios 15.7–16.0). Those of ω2 and ω3 at
    // t = 0.1 s are not: their leading error coefficient happens to be near
    // zero there, so higher-order terms set the ratio (3 to 200 between
    // 2e-3 and 1.25e-4), and they are left out of this check.
    let reference = at(1e-6);
    let (coarse, fine) = (at(1e-3), at(5e-4));
    for (name, c, f, r) in [
        (
            "theta2",
            coarse.theta2_rad,
            fine.theta2_rad,
            reference.theta2_rad,
        ),
        (
            "theta3",
            coarse.theta3_rad,
            fine.theta3_rad,
            reference.theta3_rad,
        ),
        (
            "v1",
            coarse.v1_m_per_s,
            fine.v1_m_per_s,
            reference.v1_m_per_s,
        ),
        ("x1", coarse.x1_m, fine.x1_m, reference.x1_m),
    ] {
        let ratio = (c - r).abs() / (f - r).abs();
        assert_close(
            ratio,
            RK4_RATIO,
            RK4_RATIO_TOL,
            &format!("{name}: end-state error ratio dt=1e-3 / dt=5e-4"),
        );
    }
}

#[test]
fn val_rigid_occupant_limit_is_a_harmonic_car() {
    // With the occupant's masses and springs vanishingly small, body 1 is a
    // mass on a spring: x1 = (v0/ω)·sin ωt, ω = √(k01/m1).
    let mut s = common::vanishing_occupant(1e-9);
    s.analytic.dt_s = 1e-5;
    common::assert_harmonic_car(&analytic_samples(&s), &s, RIGID_X1_TOL_M, "analytic");
}

/// Natural frequencies of the model linearized about q = 0 (gravity
/// included), from the scenario's raw values: the generalized eigenproblem
/// K·φ = ω²·M·φ, solved as L⁻¹·K·L⁻ᵀ with M = L·Lᵀ.
fn linearized_modes(s: &Scenario) -> Vec<(f64, [f64; 3])> {
    let (m1, k01) = s.vehicle.front_structure().expect("body 1 on its spring");
    let o = &s.occupant;
    let (m2, l2, m3, l3) = (
        o.torso_mass_kg,
        o.torso_length_m,
        o.head_mass_kg,
        o.head_length_m,
    );
    let (k12, k23, g) = (
        o.hip_stiffness_n_m_per_rad,
        o.neck_stiffness_n_m_per_rad,
        s.gravity_m_per_s2,
    );
    // Kinetic energy of rods hinged at their lower ends, at q = 0.
    let b2 = m2 * l2 / 2.0 + m3 * l2;
    let b3 = m3 * l3 / 2.0;
    let c = m3 * l2 * l3 / 2.0;
    let i2 = m2 * l2 * l2 / 12.0 + m2 * (l2 / 2.0).powi(2) + m3 * l2 * l2;
    let i3 = m3 * l3 * l3 / 12.0 + m3 * (l3 / 2.0).powi(2);
    #[rustfmt::skip]
    let mass = Matrix3::new(
        m1 + m2 + m3, b2, b3,
        b2,           i2, c,
        b3,           c,  i3,
    );
    // Hessian of V = k01 x1²/2 + k12 θ2²/2 + k23 (θ3−θ2)²/2 + g (B2 cos θ2 + B3 cos θ3).
    #[rustfmt::skip]
    let stiffness = Matrix3::new(
        k01, 0.0,                 0.0,
        0.0, k12 + k23 - g * b2, -k23,
        0.0, -k23,                k23 - g * b3,
    );
    let l = mass.cholesky().expect("mass matrix is SPD").l();
    let l_inv = l.try_inverse().expect("invertible");
    let eig = SymmetricEigen::new(l_inv * stiffness * l_inv.transpose());
    let mut modes: Vec<(f64, [f64; 3])> = (0..3)
        .map(|i| {
            let phi = l_inv.transpose() * eig.eigenvectors.column(i);
            (eig.eigenvalues[i].sqrt(), [phi[0], phi[1], phi[2]])
        })
        .collect();
    modes.sort_by(|a, b| a.0.total_cmp(&b.0));
    modes
}

/// Angular frequency of a sampled oscillation from its zero crossings
/// (θ2 with ω2 as slope, cubic Hermite between samples).
fn measured_frequency(samples: &[Sample], angle: impl Fn(&Sample) -> (f64, f64)) -> f64 {
    use occupant::history::interp::Hermite;
    let crossings: Vec<f64> = samples
        .windows(2)
        .filter_map(|w| {
            let ((y0, d0), (y1, d1)) = (angle(&w[0]), angle(&w[1]));
            if y0.signum() == y1.signum() || y0 == 0.0 {
                return None;
            }
            Hermite {
                t0: w[0].t_s,
                t1: w[1].t_s,
                y0,
                y1,
                d0,
                d1,
            }
            .root(1e-13)
        })
        .collect();
    assert!(
        crossings.len() >= 6,
        "only {} zero crossings",
        crossings.len()
    );
    let n = crossings.len() - 1;
    std::f64::consts::PI * n as f64 / (crossings[n] - crossings[0])
}

#[test]
fn val_small_oscillations_match_the_linearized_frequencies() {
    let mut s = paper();
    // a very stiff car, at rest
    s.vehicle.motion = occupant::scenario::VehicleMotion::FrontStructure {
        mass_kg: 1026.68,
        front_stiffness_n_per_m: 1e8,
    };
    s.vehicle.speed_m_per_s = 0.0;
    s.analytic.dt_s = 1e-4;
    s.simulation.output_interval_s = 1e-3;
    let modes = linearized_modes(&s);
    // The two occupant modes (the third is the stiff car's).
    for (omega, phi) in &modes[..2] {
        // Start on the mode shape, at rest: the response is ε·φ·cos ωt.
        let scale = 1e-5 / phi[1].abs().max(phi[2].abs());
        s.initial.x1_m = scale * phi[0];
        s.initial.theta2_rad = scale * phi[1];
        s.initial.theta3_rad = scale * phi[2];
        s.simulation.t_end_s = 12.0 * std::f64::consts::TAU / omega;
        let samples = analytic_samples(&s);
        let use_theta3 = phi[2].abs() > phi[1].abs();
        let measured = measured_frequency(&samples, |x| {
            if use_theta3 {
                (x.state.theta3_rad, x.state.omega3_rad_per_s)
            } else {
                (x.state.theta2_rad, x.state.omega2_rad_per_s)
            }
        });
        assert_close(
            measured / omega,
            1.0,
            FREQUENCY_REL_TOL,
            &format!("measured / linearized frequency, mode ω = {omega:.6} rad/s"),
        );
    }
}

#[test]
fn val_equilibrium_at_rest_stays_at_rest() {
    let mut s = paper();
    s.vehicle.speed_m_per_s = 0.0;
    for sample in analytic_samples(&s) {
        for (i, v) in sample.state.to_array().into_iter().enumerate() {
            assert_eq!(v, 0.0, "state[{i}] at t = {} s", sample.t_s);
        }
        let a = sample.accelerations;
        assert_eq!(
            (a.a1_m_per_s2, a.eps2_rad_per_s2, a.eps3_rad_per_s2),
            (0.0, 0.0, 0.0),
            "accelerations at t = {} s",
            sample.t_s
        );
    }
}

#[test]
fn output_times_lie_exactly_on_the_grid_when_the_step_does_not_divide_it() {
    let mut s = paper();
    s.simulation.t_end_s = 0.01005;
    s.simulation.output_interval_s = 1e-3;
    s.analytic.dt_s = 3e-4;
    let samples = analytic_samples(&s);
    let times: Vec<f64> = samples.iter().map(|x| x.t_s).collect();
    let expected: Vec<f64> = (0..=10)
        .map(|k| k as f64 / 1000.0)
        .chain([0.01005])
        .collect();
    assert_eq!(times, expected);
    // and the states there agree with a fine run (fourth order: tiny)
    s.analytic.dt_s = 1e-5;
    let fine = analytic_samples(&s);
    for (a, b) in samples.iter().zip(&fine) {
        assert_close(
            a.state.theta2_rad,
            b.state.theta2_rad,
            1e-10,
            "theta2 on the grid",
        );
    }
}

#[test]
fn accelerations_come_from_the_equations_of_motion() {
    // ε2 sampled equals the derivative of ω2: compare with a central
    // difference of the fine-grid ω2 (second order: loose tolerance).
    let mut s = paper();
    s.simulation.output_interval_s = 1e-5;
    s.simulation.t_end_s = 0.06;
    s.analytic.dt_s = 1e-5;
    let samples = analytic_samples(&s);
    for w in samples.windows(3).step_by(500) {
        let h = w[2].t_s - w[0].t_s;
        let fd = (w[2].state.omega2_rad_per_s - w[0].state.omega2_rad_per_s) / h;
        let scale = w[1].accelerations.eps2_rad_per_s2.abs().max(1.0);
        assert_close(
            w[1].accelerations.eps2_rad_per_s2 / scale,
            fd / scale,
            1e-5,
            &format!("eps2 vs dω2/dt at t = {}", w[1].t_s),
        );
    }
}
