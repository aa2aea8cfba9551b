//! Evidence for head-to-panel contact detection: exact by construction in
//! the analytic solver, the engine against it, and the kinematics of the
//! contact against eq. 25.

mod common;

use common::{analytic_samples, assert_close, engine_samples};
use occupant::Model;
use occupant::model::contact::ContactEvent;
use occupant::run::solve;
use occupant::scenario::{PanelSpec, Scenario};
use occupant::solver::{AnalyticSolver, Solver, SolverKind};
use std::path::Path;

/// The analytic contact time against a panel placed tangent to the head.
const EXACT_CONTACT_TOL_S: f64 = 1e-8;
/// Engine against analytic at the default engine step (the bounds).
const CONTACT_TIME_TOL_S: f64 = 1e-5;
const CLOSING_SPEED_REL_TOL: f64 = 2e-3;
/// Eq. 25 against the contact's head speed: the same state, two formulas.
const EQ25_REL_TOL: f64 = 1e-12;

fn repository_scenario(name: &str) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(name);
    Scenario::load(&path).expect("repository scenarios are valid")
}

fn contact_of(s: &Scenario, kind: SolverKind) -> Option<ContactEvent> {
    solve(s, kind).expect("run succeeds").contact
}

/// The paper scenario without panels, and with one panel whose rear face is
/// tangent to the head circle at `t_star`, square to the head's motion.
fn tangent_panel_at(t_star: f64) -> Scenario {
    let mut free = Scenario::built_in();
    free.panels.clear();
    free.simulation.t_end_s = t_star;
    let model = Model::from_scenario(&free);
    let end = analytic_samples(&free).last().unwrap().state;
    let r = free.head.as_ref().unwrap().radius_m;
    let c = model.head_center_rel_m(&end);
    let v = model.head_center_velocity_rel_m_per_s(&end);
    // a square panel ahead of the head along its velocity, touching it
    let speed = v[0].hypot(v[1]);
    let (u, n) = ([v[0] / speed, v[1] / speed], [-v[1] / speed, v[0] / speed]);
    let face = [c[0] + r * u[0], c[1] + r * u[1]];
    let corner = |a: f64, b: f64| [face[0] + a * u[0] + b * n[0], face[1] + a * u[1] + b * n[1]];
    let mut s = Scenario::built_in();
    s.panels = vec![PanelSpec {
        name: "tangent".into(),
        points_m: vec![
            corner(0.0, -0.1),
            corner(0.2, -0.1),
            corner(0.2, 0.1),
            corner(0.0, 0.1),
        ],
    }];
    s
}

#[test]
fn val_contact_time_is_exact_by_construction() {
    for t_star in [0.05, 0.050043] {
        let s = tangent_panel_at(t_star);
        let c = contact_of(&s, SolverKind::Analytic).expect("the head reaches the tangent panel");
        assert_close(c.t_s, t_star, EXACT_CONTACT_TOL_S, "analytic contact time");
        assert_eq!(c.panel, "tangent");
        assert_close(
            c.closing_speed_m_per_s,
            c.head_speed_rel_m_per_s,
            1e-6,
            "head meets the face square on",
        );
    }
}

#[test]
fn val_engine_contact_matches_analytic_on_the_paper_scenario() {
    let s = Scenario::built_in();
    let a = contact_of(&s, SolverKind::Analytic).expect("analytic contact");
    let e = contact_of(&s, SolverKind::Engine).expect("engine contact");
    assert_eq!(a.panel, e.panel);
    assert_close(
        e.t_s,
        a.t_s,
        CONTACT_TIME_TOL_S,
        "contact time, engine vs analytic",
    );
    assert_close(
        e.closing_speed_m_per_s / a.closing_speed_m_per_s,
        1.0,
        CLOSING_SPEED_REL_TOL,
        "closing speed, engine / analytic",
    );
}

#[test]
fn val_head_speed_at_contact_is_eq25_when_the_head_centre_is_cg3() {
    // Two formulas written apart: the derivative of the head centre's
    // position, and the paper's eq. 25 for the speed of CG3.
    let s = Scenario::built_in();
    assert_eq!(
        s.head.as_ref().unwrap().center_from_neck_m,
        s.occupant.head_length_m / 2.0,
        "paper.toml puts the head centre at CG3"
    );
    let model = Model::from_scenario(&s);
    let mut solver = AnalyticSolver::new(&model, s.analytic.dt_s).stop_at_contact(true);
    for t in s.simulation.grid().times() {
        if solver.advance_to(t).unwrap().is_none() {
            break;
        }
    }
    let c = solver
        .contact()
        .expect("the head reaches the panel")
        .clone();
    let at_contact = solver.state();
    assert_close(
        c.head_speed_rel_m_per_s / model.v_cg3_rel_m_per_s(&at_contact),
        1.0,
        EQ25_REL_TOL,
        "head speed at contact / eq. 25",
    );
    // and the solver stopped at the contact time itself
    let run_on = contact_of(&s, SolverKind::Analytic).unwrap();
    assert_eq!(run_on, c, "stopping at the contact finds the same contact");
}

#[test]
fn watching_for_contact_does_not_change_the_histories() {
    let with_panel = Scenario::built_in();
    let mut without = with_panel.clone();
    without.panels.clear();
    assert_eq!(analytic_samples(&with_panel), analytic_samples(&without));
    assert_eq!(engine_samples(&with_panel), engine_samples(&without));
}

#[test]
fn no_contact_when_the_panel_is_out_of_reach() {
    let s = repository_scenario("no_contact.toml");
    assert_eq!(contact_of(&s, SolverKind::Analytic), None);
    assert_eq!(contact_of(&s, SolverKind::Engine), None);
}

#[test]
fn stop_at_contact_ends_both_histories_before_their_contacts() {
    let s = repository_scenario("early_hit.toml");
    assert!(s.simulation.stop_at_contact);
    for (kind, samples) in [
        (SolverKind::Analytic, analytic_samples(&s)),
        (SolverKind::Engine, engine_samples(&s)),
    ] {
        let c = contact_of(&s, kind).expect("early hit");
        let last = samples.last().unwrap().t_s;
        let interval = s.simulation.output_interval_s;
        assert!(
            last <= c.t_s && c.t_s - last < interval * (1.0 + 1e-9),
            "{kind:?}: last row at {last} s, contact at {} s",
            c.t_s
        );
    }
}

#[test]
fn the_nearer_of_two_panels_is_hit() {
    let s = repository_scenario("two_panels.toml");
    let a = contact_of(&s, SolverKind::Analytic).unwrap();
    let e = contact_of(&s, SolverKind::Engine).unwrap();
    assert_eq!(a.panel, e.panel);
    // at the contact the other panel is still clear of the head
    let model = Model::from_scenario(&s);
    let geometry = model.contact.as_ref().unwrap();
    for (i, panel) in geometry.panels.iter().enumerate() {
        let g = occupant::model::contact::gap(&geometry.head, a.head_center_rel_m, panel, i);
        if panel.name == a.panel {
            assert!(
                g.distance_m.abs() < 1e-9,
                "touching {}: gap {}",
                panel.name,
                g.distance_m
            );
        } else {
            assert!(
                g.distance_m > 0.0,
                "{} still clear: gap {}",
                panel.name,
                g.distance_m
            );
        }
    }
}

#[test]
fn contact_event_geometry_is_consistent() {
    let s = Scenario::built_in();
    let c = contact_of(&s, SolverKind::Analytic).unwrap();
    let n = c.normal;
    assert_close(n[0].hypot(n[1]), 1.0, 1e-12, "unit normal");
    let r = s.head.as_ref().unwrap().radius_m;
    // the contact point is one radius from the head centre, along −n
    for (k, point) in c.contact_point_m.iter().enumerate() {
        assert_close(
            *point,
            c.head_center_rel_m[k] - r * n[k],
            1e-9,
            "contact point",
        );
    }
    let v = c.head_velocity_rel_m_per_s;
    assert_close(
        c.closing_speed_m_per_s,
        -(n[0] * v[0] + n[1] * v[1]),
        1e-12,
        "closing speed = −n·v",
    );
    assert!(c.closing_speed_m_per_s > 0.0, "approaching");
}
