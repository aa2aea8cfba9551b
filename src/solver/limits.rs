//! What a run may ask of the solvers, checked from the model before anything
//! runs: the head starts clear of the panels, each solver's step is inside
//! its stability limit, the engine can represent every spring at its step,
//! and the work is bounded. A scenario beyond a limit is refused with the
//! limit and the keys to change named (exit 2). The step a user sets is
//! the step that runs, except while a contact law acts: a force that
//! stiffens past the step as it acts (two panels pushing, a law with an
//! exponent above 1, friction's slip damping) is followed by substeps of
//! that step (`analytic`, `engine`), never by advice to hunt for a step.
//!
//! The numbers, and how they were chosen, are in
//! `docs/explanation/limits-and-guards.md` ("Limits checked before a run").

use super::SolverKind;
use crate::model::contact::gap;
use crate::model::contact::law::ContactLaw;
use crate::model::{Model, State};
use crate::scenario::{AnalyticMethod, Scenario, ScenarioError, number};
use nalgebra::{Matrix3, SymmetricEigen};

/// RK4's stability bound on an undamped oscillator is ω·h = 2√2; a step is
/// accepted up to half of it.
pub const RK4_MAX_OMEGA_DT: f64 = std::f64::consts::SQRT_2;
/// The engine applies the contact force explicitly (held over each step,
/// symplectic Euler): stable for ω·h < 2 (less with damping); a step is
/// accepted up to half of that.
pub const EXPLICIT_MAX_OMEGA_DT: f64 = 1.0;
/// Rapier drops a joint motor's compliance (it turns the spring rigid)
/// when stiffness·h² falls to 1e-20, h the substep; a spring is accepted
/// from 100 times that.
pub const ENGINE_MIN_SPRING_K_H2: f64 = 1e-18;
/// Rapier's joint springs are implicit: a mode of frequency ω loses its
/// energy like exp(−ω²·h·t) at the substep h (`guard`), so over the run
/// the stiffest mode keeps e^(−x), x = ω²·h·t_end, of its energy in one run,
/// and the Richardson pair's combination 2·e^(−x/2) − e^(−x), a loss of
/// (1 − e^(−x/2))². A spring is accepted while that loss is at most 10 %
/// (x ≤ 0.105 alone, 0.76 with Richardson): beyond, the engine does not
/// represent the spring over the run. The paper's stiffest mode (the neck,
/// ω = 54 rad/s) at the default step: x = 7.3e-3 over 0.1 s, 0.36 over
/// 5 s (a 2.7 % loss with Richardson); the 1e12 N/m front spring
/// (ω = 3.1e4 rad/s): x = 2.4e3, and the run lost 96 % of its energy.
pub const ENGINE_MAX_SPRING_LOSS: f64 = 0.1;

/// The share of the stiffest mode's energy the engine loses over a run
/// (see [`ENGINE_MAX_SPRING_LOSS`]).
pub fn engine_spring_loss(x: f64, richardson: bool) -> f64 {
    if richardson {
        (1.0 - (-x / 2.0).exp()).powi(2)
    } else {
        1.0 - (-x).exp()
    }
}

/// The largest x = ω²·h·t_end whose loss is [`ENGINE_MAX_SPRING_LOSS`].
pub fn engine_max_spring_x(richardson: bool) -> f64 {
    let keep = 1.0
        - if richardson {
            ENGINE_MAX_SPRING_LOSS.sqrt()
        } else {
            ENGINE_MAX_SPRING_LOSS
        };
    -keep.ln() * if richardson { 2.0 } else { 1.0 }
}
/// The most RK4 steps a run may take (about 30 s on one core).
pub const MAX_ANALYTIC_STEPS: f64 = 1e8;
/// The most Rapier substeps a run may take, the Richardson run included
/// (about 30 s on one core at 1.6 µs each).
pub const MAX_ENGINE_SUBSTEPS: f64 = 2e7;

/// Every check of this module, for the solvers a run uses.
pub fn check(
    scenario: &Scenario,
    model: &Model,
    kinds: &[SolverKind],
) -> Result<(), ScenarioError> {
    initial_gap(scenario, model)?;
    for kind in kinds {
        match kind {
            // DOP853 chooses its own steps (so no step-stability check
            // applies, the contact's included) and bounds its work as it runs
            SolverKind::Analytic if scenario.analytic.method() == AnalyticMethod::Dop853 => {
                continue;
            }
            SolverKind::Analytic => {
                work(scenario, *kind)?;
                rk4_stability(scenario, model)?;
            }
            SolverKind::Engine => {
                work(scenario, *kind)?;
                engine_springs(scenario, model)?;
            }
        }
        contact_stability(scenario, model, *kind)?;
    }
    Ok(())
}

fn invalid(scenario: &Scenario, key: &str, value: String, rule: String) -> ScenarioError {
    ScenarioError::Invalid {
        file: scenario.file.clone(),
        key: key.to_owned(),
        value,
        rule,
    }
}

/// The head must start clear of every panel.
fn initial_gap(scenario: &Scenario, model: &Model) -> Result<(), ScenarioError> {
    let Some(geometry) = &model.contact else {
        return Ok(());
    };
    let center = model.head_center_rel_m(&model.initial);
    for (i, panel) in geometry.panels.iter().enumerate() {
        let g = gap(&geometry.head, center, panel, i);
        if g.distance_m <= 0.0 {
            return Err(invalid(
                scenario,
                &format!("panel[{i}]"),
                format!("{:?}", panel.name),
                format!(
                    "the head already touches or overlaps this panel at t = 0 (gap {:.6} m, head centre at [{:.6}, {:.6}] m): the head must start clear of every panel",
                    g.distance_m, center[0], center[1]
                ),
            ));
        }
    }
    Ok(())
}

/// The steps a solver takes over the run (as a float: it must not overflow
/// before it is judged).
pub fn steps(scenario: &Scenario, kind: SolverKind) -> f64 {
    let sim = &scenario.simulation;
    let parts = sim.samples_per_output(scenario.contact.is_some()) as f64;
    let sample_interval = sim.output_interval_s / parts;
    let intervals = (sim.t_end_s / sample_interval).ceil().max(1.0);
    // each sampling interval is split into whole steps no longer than dt
    let per_interval = (sample_interval / step_of(scenario, kind)).ceil().max(1.0);
    intervals * per_interval
}

fn work(scenario: &Scenario, kind: SolverKind) -> Result<(), ScenarioError> {
    let steps = steps(scenario, kind);
    let (cost, most, unit) = match kind {
        SolverKind::Analytic => (steps, MAX_ANALYTIC_STEPS, "RK4 steps"),
        SolverKind::Engine => {
            let e = &scenario.engine;
            // the Richardson run at dt/2 takes twice the steps
            let runs = if e.richardson { 3.0 } else { 1.0 };
            (
                steps * f64::from(e.substeps) * runs,
                MAX_ENGINE_SUBSTEPS,
                "Rapier substeps",
            )
        }
    };
    if cost > most {
        return Err(invalid(
            scenario,
            kind.step_key(),
            number(step_of(scenario, kind)),
            format!(
                "the run would take {cost:.3e} {unit}, more than the {most:.0e} allowed (about half a minute on one core): raise `{}` or shorten `simulation.t_end_s`",
                kind.step_key()
            ),
        ));
    }
    Ok(())
}

fn step_of(scenario: &Scenario, kind: SolverKind) -> f64 {
    match kind {
        SolverKind::Analytic => scenario.analytic.dt_s,
        SolverKind::Engine => scenario.engine.dt_s,
    }
}

/// The highest natural frequency of the springs \[rad/s\]: the largest
/// ω² of K·v = ω²·A(q)·v, over poses covering every pair of angles (A
/// depends on θ2 and θ3), with gravity's stiffness counted at its largest,
/// g·B. Which spring dominates is returned too, for the message.
pub fn highest_spring_frequency(model: &Model) -> (f64, &'static str) {
    let c = model.constants();
    let k = stiffness_matrix(model);
    let dynamics = model.dynamics();
    let mut best = (0.0_f64, Mode::Car);
    for s in poses() {
        let (a, _) = dynamics.mass_matrix_and_forces(&s);
        let Some(chol) = a.cholesky() else { continue };
        let l_inv = chol
            .l()
            .try_inverse()
            .unwrap_or_else(|| Matrix3::repeat(f64::NAN));
        let m = l_inv * k * l_inv.transpose();
        let eigen = SymmetricEigen::new(0.5 * (m + m.transpose()));
        let (idx, w2) = eigen.eigenvalues.iter().copied().enumerate().fold(
            (0, f64::NEG_INFINITY),
            |b, (i, v)| if v > b.1 { (i, v) } else { b },
        );
        if w2 > best.0 {
            // which coordinate the mode moves most, in A's metric
            let v = l_inv.transpose() * eigen.eigenvectors.column(idx);
            let parts = [
                v[0].abs() * c.total_mass.sqrt(),
                v[1].abs() * c.i2.sqrt(),
                v[2].abs() * c.i3.sqrt(),
            ];
            let dominant = if parts[0] >= parts[1] && parts[0] >= parts[2] {
                Mode::Car
            } else if parts[1] >= parts[2] {
                Mode::Torso
            } else {
                Mode::Head
            };
            best = (w2, dominant);
        }
    }
    let keys = match best.1 {
        Mode::Car => "vehicle.front_stiffness_n_per_m over vehicle.mass_kg",
        Mode::Torso => {
            "occupant.hip_stiffness_n_m_per_rad over the torso's inertia (occupant.torso_mass_kg, occupant.torso_length_m)"
        }
        Mode::Head => {
            "occupant.neck_stiffness_n_m_per_rad over the head's inertia (occupant.head_mass_kg, occupant.head_length_m)"
        }
    };
    (best.0.max(0.0).sqrt(), keys)
}

#[derive(Clone, Copy)]
enum Mode {
    Car,
    Torso,
    Head,
}

/// An upper bound on the highest spring frequency \[rad/s\], cheap enough
/// for every run: the eigenvalues of A⁻¹K are ≥ 0 (K and A are positive
/// semi-definite and definite), so the largest is at most their sum,
/// trace(A⁻¹K), taken at its largest over the same poses.
fn spring_frequency_bound(model: &Model) -> f64 {
    let k = stiffness_matrix(model);
    let dynamics = model.dynamics();
    poses()
        .map(|s| {
            let (a, _) = dynamics.mass_matrix_and_forces(&s);
            a.try_inverse()
                .map_or(f64::INFINITY, |inv| (inv * k).trace())
        })
        .fold(0.0, f64::max)
        .max(0.0)
        .sqrt()
}

/// The springs' stiffness matrix on (x1, θ2, θ3), gravity's stiffness
/// counted at its largest, g·B (under a pulse body 1's row has no spring).
fn stiffness_matrix(model: &Model) -> Matrix3<f64> {
    let c = model.constants();
    let k01 = model.base.spring_stiffness_n_per_m().unwrap_or(0.0);
    let (k12, k23) = (
        model.hip_stiffness_n_m_per_rad,
        model.neck_stiffness_n_m_per_rad,
    );
    let g = model.gravity_m_per_s2;
    #[rustfmt::skip]
    let k = Matrix3::new(
        k01, 0.0,                  0.0,
        0.0, k12 + k23 + g * c.b2, -k23,
        0.0, -k23,                 k23 + g * c.b3,
    );
    k
}

/// The poses the frequencies are taken over: a 12 × 12 grid of (θ2, θ3).
fn poses() -> impl Iterator<Item = State> {
    const N: usize = 12;
    let angle = |n: usize| -std::f64::consts::PI + n as f64 * std::f64::consts::TAU / N as f64;
    (0..N).flat_map(move |i| {
        (0..N).map(move |j| State {
            theta2_rad: angle(i),
            theta3_rad: angle(j),
            ..State::default()
        })
    })
}

fn rk4_stability(scenario: &Scenario, model: &Model) -> Result<(), ScenarioError> {
    let dt = scenario.analytic.dt_s;
    // the bound settles almost every scenario; the eigenproblems are solved
    // only when it does not (and to name the spring in the message)
    if spring_frequency_bound(model) * dt <= RK4_MAX_OMEGA_DT {
        return Ok(());
    }
    let (omega, keys) = highest_spring_frequency(model);
    // (a NaN frequency is refused too)
    if omega.is_nan() || omega * dt > RK4_MAX_OMEGA_DT {
        return Err(invalid(
            scenario,
            "analytic.dt_s",
            number(dt),
            format!(
                "the stiffest spring mode ({keys}) has ω = {omega:.4e} rad/s, so RK4 needs a step of at most {:.3e} s (ω·dt ≤ {RK4_MAX_OMEGA_DT:.3}, half its stability bound): lower `analytic.dt_s`, or check those values",
                RK4_MAX_OMEGA_DT / omega
            ),
        ));
    }
    Ok(())
}

/// Rapier's substep for a run: the step over the substeps (and halved for
/// the Richardson run).
fn engine_substep(scenario: &Scenario) -> f64 {
    let e = &scenario.engine;
    let h = e.dt_s / f64::from(e.substeps);
    if e.richardson { 0.5 * h } else { h }
}

fn engine_springs(scenario: &Scenario, model: &Model) -> Result<(), ScenarioError> {
    let h = engine_substep(scenario);
    let springs = [
        (
            "vehicle.front_stiffness_n_per_m",
            // a pulse has no front spring: nothing to represent
            model
                .base
                .spring_stiffness_n_per_m()
                .unwrap_or(f64::INFINITY),
        ),
        (
            "occupant.hip_stiffness_n_m_per_rad",
            model.hip_stiffness_n_m_per_rad,
        ),
        (
            "occupant.neck_stiffness_n_m_per_rad",
            model.neck_stiffness_n_m_per_rad,
        ),
    ];
    // the stiffest mode, at the coarse run's substep (Richardson's fine run
    // halves it, but the coarse run must represent the mode too)
    let e = &scenario.engine;
    let h_coarse = e.dt_s / f64::from(e.substeps);
    let t_end = scenario.simulation.t_end_s;
    let bound = spring_frequency_bound(model);
    let x_max = engine_max_spring_x(e.richardson);
    if bound * bound * h_coarse * t_end > x_max {
        let (omega, keys) = highest_spring_frequency(model);
        let x = omega * omega * h_coarse * t_end;
        if x.is_nan() || x > x_max {
            return Err(invalid(
                scenario,
                "engine.dt_s",
                number(e.dt_s),
                format!(
                    "the stiffest spring mode ({keys}) has ω = {omega:.4e} rad/s; the engine's implicit springs lose a mode's energy like exp(−ω²·h·t) at the substep h = {h_coarse:.3e} s (engine.dt_s / engine.substeps), and over simulation.t_end_s = {t_end} s ω²·h·t is {x:.3e}: the engine{} would lose {:.1} % of that mode's energy, more than the {} % it may: it does not represent this spring at this step; lower `engine.dt_s` to {:.3e} s or less (or raise `engine.substeps`), or check those values",
                    if e.richardson {
                        " (with Richardson extrapolation)"
                    } else {
                        ""
                    },
                    100.0 * engine_spring_loss(x, e.richardson),
                    100.0 * ENGINE_MAX_SPRING_LOSS,
                    x_max / (omega * omega * t_end) * f64::from(e.substeps)
                ),
            ));
        }
    }
    for (key, k) in springs {
        if k * h * h < ENGINE_MIN_SPRING_K_H2 {
            return Err(invalid(
                scenario,
                key,
                number(k),
                format!(
                    "the engine cannot represent a spring this soft at its substep of {h:.3e} s (engine.dt_s / engine.substeps): Rapier turns a joint spring rigid when stiffness·substep² reaches 1e-20, and this one is {:.3e}; it needs a stiffness of at least {:.3e} (or a larger `engine.dt_s`)",
                    k * h * h,
                    ENGINE_MIN_SPRING_K_H2 / (h * h)
                ),
            ));
        }
    }
    Ok(())
}

/// The least effective mass the head can present to a panel \[kg\]: joints
/// only ever add mass to a point's response (Gauss), so a free body 3 and a
/// free body 1 bound it from below: 1/m ≤ 1/m3 + r²/J3 + 1/m1, with r the
/// farthest a contact point can lie from CG3 (under a pulse body 1 does not
/// yield: no 1/m1).
pub fn least_contact_mass_kg(model: &Model) -> Option<f64> {
    let geometry = model.contact.as_ref()?;
    let r = (geometry.head.center_from_neck_m - model.head.cg_from_joint_m()).abs()
        + geometry.head.radius_m;
    let mobility = 1.0 / model.head.mass_kg
        + r * r / model.head.inertia_cg_kg_m2()
        + model
            .base
            .spring_stiffness_n_per_m()
            .map_or(0.0, |_| 1.0 / model.body1_mass_kg);
    Some(1.0 / mobility)
}

/// The largest stable step of a spring ω with damping ratio ζ under an
/// explicit force, as a multiple of 1/ω: 2(√(1 + ζ²) − ζ).
pub fn explicit_stability_omega_dt(zeta: f64) -> f64 {
    2.0 * ((1.0 + zeta * zeta).sqrt() - zeta)
}

/// The contact law as a spring on the head's least effective mass `mass_kg`
/// at a penetration: its local stiffness e·k·δ^(e−1) \[N/m\], frequency ω
/// \[rad/s\], damping ratio ζ, and the largest ω·h the engine's explicit
/// force is accepted at (half the damped stability bound).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactSpring {
    /// The local stiffness e·k·δ^(e−1) \[N/m\].
    pub stiffness_n_per_m: f64,
    /// The frequency ω = √(stiffness / mass) \[rad/s\].
    pub omega_rad_per_s: f64,
    /// The damping ratio ζ.
    pub zeta: f64,
    /// The largest ω·h the engine's explicit force is accepted at.
    pub explicit_max_omega_dt: f64,
}

impl ContactSpring {
    /// The contact law as a spring on `mass_kg` \[kg\] at penetration `delta_m` \[m\].
    pub fn of(law: &ContactLaw, mass_kg: f64, delta_m: f64) -> ContactSpring {
        let k = if law.exponent == 1.0 {
            law.stiffness_n_per_m
        } else {
            law.exponent * law.stiffness_n_per_m * delta_m.max(0.0).powf(law.exponent - 1.0)
        };
        let zeta = law.damping_n_s_per_m / (2.0 * (k * mass_kg).sqrt());
        ContactSpring {
            stiffness_n_per_m: k,
            omega_rad_per_s: (k / mass_kg).sqrt(),
            zeta,
            explicit_max_omega_dt: EXPLICIT_MAX_OMEGA_DT * explicit_stability_omega_dt(zeta) / 2.0,
        }
    }
}

/// The linear contact law (exponent 1) on one panel is checked before the
/// run, for both solvers; beyond it (a law that stiffens with the
/// penetration, several panels, friction) each solver substeps while the
/// contact acts.
fn contact_stability(
    scenario: &Scenario,
    model: &Model,
    kind: SolverKind,
) -> Result<(), ScenarioError> {
    let (Some(law), Some(m)) = (&model.contact_law, least_contact_mass_kg(model)) else {
        return Ok(());
    };
    if law.exponent != 1.0 {
        return Ok(());
    }
    let k = law.stiffness_n_per_m;
    let spring = ContactSpring::of(law, m, 0.0);
    let (omega, zeta) = (spring.omega_rad_per_s, spring.zeta);
    let (dt, bound, method) = match kind {
        SolverKind::Analytic => (scenario.analytic.dt_s, RK4_MAX_OMEGA_DT, "RK4"),
        SolverKind::Engine => (
            scenario.engine.dt_s,
            spring.explicit_max_omega_dt,
            "the engine's explicit contact force",
        ),
    };
    if omega.is_nan() || omega * dt > bound {
        return Err(invalid(
            scenario,
            kind.step_key(),
            number(dt),
            format!(
                "the [contact] law (stiffness_n_per_m = {k}, damping ζ = {zeta:.3}) on the head's least effective mass {m:.3} kg has ω = {omega:.4e} rad/s, so {method} needs a step of at most {:.3e} s (half its stability bound): lower `{}` or soften `contact.stiffness_n_per_m`",
                bound / omega,
                kind.step_key()
            ),
        ));
    }
    Ok(())
}
