//! Evidence for the head's impact under the `[contact]` law: energy through
//! the impact (conserved without damping, lost by exactly the damper's work
//! with it), the engine against the analytic solver on the paper impact, and
//! the analytic solver's convergence through the impact.

use crate::common;

use common::{analytic_samples, assert_close};
use occupant::Model;
use occupant::model::contact::law::penetration;
use occupant::scenario::Scenario;
use occupant::simulate::solve;
use occupant::solver::SolverKind;
use std::path::Path;

/// Without damping and with unloading = 1, T + V (with the contact's elastic
/// energy) is conserved through the impact; measured 1.9e-8 at 1e-4 s, the
/// RK4 error of a 9 ms impact at ω ≈ 190 rad/s.
const IMPACT_ENERGY_DRIFT_MAX: f64 = 1e-7;
/// The energy lost equals the damper's work, integrated by the trapezoid
/// rule over 1e-6 s samples.
const DAMPER_WORK_REL_TOL: f64 = 1e-3;
/// The bounds, engine against analytic at the default steps.
const HIC_REL_TOL: f64 = 0.02;
const PEAK_HEAD_REL_TOL: f64 = 0.02;
const CONTACT_DURATION_TOL_S: f64 = 1e-4;

fn impact() -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper_impact.toml");
    Scenario::load(&path).expect("the repository scenario is valid")
}

#[test]
fn val_energy_is_conserved_through_an_undamped_elastic_impact() {
    let mut s = impact();
    let law = s.contact.as_mut().unwrap();
    law.damping_n_s_per_m = 0.0;
    law.unloading = 1.0;
    let h = analytic_samples(&s);
    assert!(
        h.iter().any(|x| x.contact_force_n > 0.0),
        "the head hits the panel"
    );
    let e0 = h[0].energy_j;
    let (worst, t) = h
        .iter()
        .map(|x| (((x.energy_j - e0) / e0).abs(), x.t_s))
        .fold((0.0, 0.0), |a, b| if b.0 > a.0 { b } else { a });
    assert!(
        worst < IMPACT_ENERGY_DRIFT_MAX,
        "relative drift {worst:.3e} at t = {t} s"
    );
}

#[test]
fn val_the_energy_lost_is_the_dampers_work() {
    let mut s = impact();
    s.contact.as_mut().unwrap().unloading = 1.0;
    s.simulation.output_interval_s = 1e-6;
    s.analytic.dt_s = 1e-6;
    let model = Model::from_scenario(&s);
    let (geometry, law) = (
        model.contact.as_ref().unwrap(),
        model.contact_law.as_ref().unwrap(),
    );
    let h = analytic_samples(&s);
    // the damper's power c·δ̇² while loading (δ > 0, δ̇ > 0)
    let power: Vec<f64> = h
        .iter()
        .map(|x| {
            let (_, delta, rate) = penetration(&model, geometry, &x.state);
            if delta > 0.0 && rate > 0.0 {
                law.damping_n_s_per_m * rate * rate
            } else {
                0.0
            }
        })
        .collect();
    let work: f64 = power
        .windows(2)
        .zip(h.windows(2))
        .map(|(p, x)| 0.5 * (p[0] + p[1]) * (x[1].t_s - x[0].t_s))
        .sum();
    let lost = h[0].energy_j - h.last().unwrap().energy_j;
    assert!(work > 10.0, "the damper works: {work} J");
    assert_close(
        lost / work,
        1.0,
        DAMPER_WORK_REL_TOL,
        "energy lost / damper's work",
    );
}

#[test]
fn val_engine_matches_analytic_through_the_paper_impact() {
    let s = impact();
    let a = solve(&s, SolverKind::Analytic)
        .unwrap()
        .injury
        .expect("impact figures");
    let e = solve(&s, SolverKind::Engine)
        .unwrap()
        .injury
        .expect("impact figures");
    assert_close(
        e.head.hic15 / a.head.hic15,
        1.0,
        HIC_REL_TOL,
        "HIC15 engine / analytic",
    );
    assert_close(
        e.head.hic36 / a.head.hic36,
        1.0,
        HIC_REL_TOL,
        "HIC36 engine / analytic",
    );
    assert_close(
        e.head.peak_g / a.head.peak_g,
        1.0,
        PEAK_HEAD_REL_TOL,
        "peak head acceleration",
    );
    assert_close(
        e.contact_duration_s,
        a.contact_duration_s,
        CONTACT_DURATION_TOL_S,
        "contact duration",
    );
    assert_eq!(a.contacts_s.len(), 1, "one contact: {:?}", a.contacts_s);
    assert!(a.contacts_s[0].1.is_some(), "the head leaves the panel");
    assert!(
        !a.within_fmvss208,
        "HIC15 {} is past the FMVSS 208 limit",
        a.head.hic15
    );
}

#[test]
fn val_analytic_impact_figures_converge_with_the_step() {
    // Against a 1e-6 s run: the contact duration (event-located) and the
    // largest penetration converge to 1e-8 s and 1e-8 m at the default
    // step, and shrink with it.
    let at = |dt: f64| {
        let mut s = impact();
        s.analytic.dt_s = dt;
        solve(&s, SolverKind::Analytic).unwrap().injury.unwrap()
    };
    let reference = at(1e-6);
    let errors: Vec<(f64, f64, f64)> = [1e-4, 5e-5]
        .iter()
        .map(|&dt| {
            let i = at(dt);
            (
                (i.contact_duration_s - reference.contact_duration_s).abs(),
                (i.max_penetration_m - reference.max_penetration_m).abs(),
                (i.head.hic15 / reference.head.hic15 - 1.0).abs(),
            )
        })
        .collect();
    let (coarse, fine) = (errors[0], errors[1]);
    assert!(
        coarse.0 < 5e-8 && fine.0 < coarse.0,
        "contact duration errors {coarse:?} {fine:?}"
    );
    assert!(
        coarse.1 < 1e-8 && fine.1 < coarse.1,
        "penetration errors {coarse:?} {fine:?}"
    );
    assert!(
        coarse.2 < 1e-4,
        "HIC15 relative error at the default step {}",
        coarse.2
    );
}

/// Richardson extrapolation through the impact. The engine's steps land on
/// every switch (onset, the turn to unloading, release, and the head's
/// passage from the panel's face to its corner), so each smooth piece
/// extrapolates: against a converged analytic run (RK4 at 1e-5 s), halving
/// the step divides the extrapolated θ3 error by more than first order's 2
/// (measured 3.6: the steps around each switch leave a second-order
/// remainder), while the engine alone halves it. At the defaults under a
/// law (1.25e-5 s, 1 substep) HIC15, the peak head acceleration and θ3 are
/// within a tenth of the old default's differences (3.4e-5, 1.3e-4 and
/// 1.9e-4 rad; measured 2.1e-6, 2.4e-6 and 1.1e-6 rad).
#[test]
fn val_richardson_holds_through_the_impact() {
    let mut reference = impact();
    reference.analytic.dt_s = 1e-5;
    let truth = analytic_samples(&reference);
    let theta3 = |dt: f64, richardson: bool| {
        let mut s = impact();
        s.engine.dt_s = dt;
        s.engine.substeps = 1;
        s.engine.richardson = richardson;
        let e = common::engine_samples(&s);
        common::worst_difference(&truth, &e, occupant::history::Channel::Theta3).0
    };
    let alone = theta3(2.5e-5, false) / theta3(1.25e-5, false);
    assert!(
        (1.6..2.5).contains(&alone),
        "the engine alone is first order: ratio {alone:.2}"
    );
    let (coarse, fine) = (theta3(2.5e-5, true), theta3(1.25e-5, true));
    assert!(
        coarse / fine > 3.0,
        "extrapolated: θ3 {coarse:.3e} → {fine:.3e} rad, ratio {:.2}",
        coarse / fine
    );
    // the defaults, against the converged run
    let s = impact();
    assert!(s.engine.richardson && s.engine.dt_s == 1.25e-5 && s.engine.substeps == 1);
    let injury = |s: &Scenario, kind| solve(s, kind).unwrap().injury.unwrap().head;
    let (a, e) = (
        injury(&reference, SolverKind::Analytic),
        injury(&s, SolverKind::Engine),
    );
    let hic = (e.hic15 / a.hic15 - 1.0).abs();
    let peak = (e.peak_g / a.peak_g - 1.0).abs();
    assert!(hic < 3.4e-6, "HIC15 {} vs {}: {hic:.2e}", e.hic15, a.hic15);
    assert!(
        peak < 1.3e-5,
        "peak {} vs {}: {peak:.2e}",
        e.peak_g,
        a.peak_g
    );
    assert!(fine < 1.9e-5, "θ3 at the defaults {fine:.2e} rad");
}

/// RK4 keeps its fourth order through the impact: the steps land on the
/// law's switches and on the head's passage from the panel's rear face to
/// its lower corner (at 65.76 ms), where the gap's curvature jumps. Before
/// that was an event, θ3 at 1e-4 s was off by 5.7e-6 rad (second order);
/// now by 2.7e-9 rad against a 1e-6 s run.
#[test]
fn val_rk4_keeps_fourth_order_through_the_panels_corner() {
    let theta3 = |dt: f64| {
        let mut s = impact();
        s.analytic.dt_s = dt;
        analytic_samples(&s)
    };
    let reference = theta3(1e-6);
    let error = |dt: f64| {
        common::worst_difference(&reference, &theta3(dt), occupant::history::Channel::Theta3).0
    };
    let (coarse, fine) = (error(1e-4), error(5e-5));
    assert!(coarse < 1e-8, "θ3 at 1e-4 s within {coarse:.2e} rad");
    assert!(
        coarse / fine > 12.0,
        "fourth order: {coarse:.2e} → {fine:.2e} rad, ratio {:.1}",
        coarse / fine
    );
}
