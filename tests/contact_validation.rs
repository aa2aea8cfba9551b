//! Evidence for head-to-panel contact detection: exact by construction in
//! the analytic solver, the engine against it, and the kinematics of the
//! contact against eq. 25.

use crate::common;

use common::{analytic_samples, assert_close, engine_samples};
use occupant::Model;
use occupant::model::contact::ContactEvent;
use occupant::scenario::{PanelSpec, Scenario};
use occupant::simulate::solve;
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

// ---- Every panel the head penetrates pushes (issue 20, "Contact") ----

use occupant::model::contact::law::ContactLaw;
use occupant::scenario::AnalyticMethod;

/// Stacked identical panels against one panel of twice their stiffness
/// and damping: the same force law exactly (2·(kδ + cδ̇) = 2k·δ + 2c·δ̇),
/// so the same motion to round-off. Measured: equal to the last bit in both
/// solvers (HIC15 6080.742 analytic, 6080.750 engine; F + F is 2F exactly).
const STACKED_HIC_REL_TOL: f64 = 1e-12;
/// The engine against the analytic solver: `[tolerance] hic_rel`'s
/// default, the bound `check` judges by.
const CHECK_HIC_REL_TOL: f64 = 0.02;
/// Energy through an undamped, elastic double contact (both panels storing
/// k·δ²/2 at once): RK4's drift at 1e-4 s, measured 7.2e-11 (5.2e-6 when
/// only the nearer panel pushed).
const DOUBLE_CONTACT_ENERGY_DRIFT_MAX: f64 = 1e-7;

fn impact() -> Scenario {
    repository_scenario("paper_impact.toml")
}

fn with_law(mut s: Scenario, change: impl FnOnce(&mut ContactLaw)) -> Scenario {
    change(
        s.contact
            .as_mut()
            .expect("paper_impact has a [contact] law"),
    );
    s
}

fn injury(s: &Scenario, kind: SolverKind) -> occupant::injury::InjuryFigures {
    solve(s, kind)
        .unwrap_or_else(|e| panic!("{kind:?}: {e}"))
        .injury
        .expect("impact figures")
}

/// `paper_impact` with a second panel below the instrument panel and 2 cm
/// ahead of its rear face (a knee bolster, say): the head, sliding down the
/// instrument panel, meets it at 63.8 ms and is in both until 70.6 ms (up
/// to 6.0 and 7.6 cm deep). Today's main let only the nearer push: HIC15
/// 4981.5 (analytic) and 4988.9 (engine), a `check` FAIL; both pushing,
/// 4798.3 and 4798.4.
fn instrument_and_lower_panel() -> Scenario {
    let mut s = impact();
    s.name = "two_at_once".into();
    s.panels.push(PanelSpec {
        name: "lower_panel".into(),
        points_m: vec![[0.57, -0.30], [0.80, -0.30], [0.80, 0.19], [0.57, 0.19]],
    });
    s
}

#[test]
fn val_stacked_panels_equal_one_double_panel() {
    // the case: two identical panels, k = 2e5 N/m and c = 200 N·s/m
    // each, gave HIC15 6591.4 (one panel's), where one panel of 4e5 and 400
    // gives 6080.7
    let mut stacked = impact();
    let twin = PanelSpec {
        name: "twin".into(),
        ..stacked.panels[0].clone()
    };
    stacked.panels.push(twin);
    let law = *stacked.contact.as_ref().unwrap();
    assert_eq!((law.stiffness_n_per_m, law.damping_n_s_per_m), (2e5, 200.0));
    let double = with_law(impact(), |l| {
        l.stiffness_n_per_m = 4e5;
        l.damping_n_s_per_m = 400.0;
    });
    let mut hic = Vec::new();
    for kind in [SolverKind::Analytic, SolverKind::Engine] {
        let (two, one) = (injury(&stacked, kind), injury(&double, kind));
        assert_close(
            two.head.hic15 / one.head.hic15,
            1.0,
            STACKED_HIC_REL_TOL,
            &format!("{kind:?}: HIC15 stacked / double"),
        );
        assert_close(
            two.contact_duration_s,
            one.contact_duration_s,
            1e-9,
            &format!("{kind:?}: contact duration"),
        );
        assert_close(
            two.peak_contact_force_n / one.peak_contact_force_n,
            1.0,
            STACKED_HIC_REL_TOL,
            &format!("{kind:?}: peak total force"),
        );
        // each panel pushes half the total, and both are reported
        assert_eq!(two.panels.len(), 2);
        for p in &two.panels {
            assert_close(
                p.peak_contact_force_n / (0.5 * one.peak_contact_force_n),
                1.0,
                STACKED_HIC_REL_TOL,
                &format!("{kind:?}: {} pushes half", p.name),
            );
            assert_eq!(p.contacts_s.len(), 1, "{kind:?}: {}", p.name);
        }
        hic.push(two.head.hic15);
    }
    // far from one panel's 6591.4: both push
    assert!(hic[0] < 6300.0, "stacked HIC15 {}", hic[0]);
    assert_close(
        hic[1] / hic[0],
        1.0,
        CHECK_HIC_REL_TOL,
        "stacked: engine / analytic HIC15",
    );
}

#[test]
fn regress_two_panels_both_push() {
    let s = instrument_and_lower_panel();
    let mut hic = Vec::new();
    for kind in [SolverKind::Analytic, SolverKind::Engine] {
        let i = injury(&s, kind);
        let [ip, lower] = i.panels.as_slice() else {
            panic!("{kind:?}: two panels reported: {:?}", i.panels);
        };
        assert_eq!(
            (ip.name.as_str(), lower.name.as_str()),
            ("instrument_panel", "lower_panel")
        );
        let (a, b) = (ip.contacts_s[0], lower.contacts_s[0]);
        let (a_off, b_off) = (a.1.expect("IP released"), b.1.expect("lower released"));
        assert!(
            b.0 < a_off && a.0 < b_off,
            "{kind:?}: the contacts overlap: {a:?} {b:?}"
        );
        assert!(
            ip.max_penetration_m > 0.01 && lower.max_penetration_m > 0.01,
            "{kind:?}: both penetrated: {} {}",
            ip.max_penetration_m,
            lower.max_penetration_m
        );
        // one contact with the panels as a whole, from the first onset to
        // the last release
        assert_eq!(i.contacts_s.len(), 1, "{kind:?}: {:?}", i.contacts_s);
        assert_close(i.contacts_s[0].0, a.0.min(b.0), 1e-12, "first onset");
        assert_close(
            i.contacts_s[0].1.unwrap(),
            a_off.max(b_off),
            1e-12,
            "last release",
        );
        hic.push(i.head.hic15);
    }
    assert_close(
        hic[1] / hic[0],
        1.0,
        CHECK_HIC_REL_TOL,
        "both panels: engine / analytic HIC15",
    );
    // and by every criterion `check` judges (today's main: FAIL, θ3 at 3.6
    // times its tolerance, the panel that acted switching mid-contact)
    let run = occupant::simulate::simulate(
        &s,
        occupant::solver::Solvers::Both,
        None,
        occupant::simulate::Keep::Histories,
    )
    .unwrap();
    let verdict = occupant::simulate::judge(
        &s,
        Path::new("two_at_once.toml"),
        &run.results,
        &run.histories[0],
        &run.histories[1],
    )
    .unwrap();
    assert!(verdict.pass, "check's verdict: {verdict:?}");
    // Energy balance: undamped and elastic, T + V with both panels' elastic
    // energy is conserved while both push (with only the nearer pushing,
    // the energy jumped where the nearer one changed).
    let elastic = with_law(s, |l| {
        l.damping_n_s_per_m = 0.0;
        l.unloading = 1.0;
    });
    let h = common::analytic_samples(&elastic);
    let model = Model::from_scenario(&elastic);
    let geometry = model.contact.as_ref().unwrap();
    let law = model.contact_law.as_ref().unwrap();
    let both = h
        .iter()
        .filter(|x| {
            occupant::model::contact::law::panel_contacts(&model, geometry, law, &x.state)
                .iter()
                .all(|c| c.delta_m > 0.0)
        })
        .count();
    assert!(both > 10, "the head is in both panels at {both} samples");
    let e0 = h[0].energy_j;
    let worst = h
        .iter()
        .map(|x| ((x.energy_j - e0) / e0).abs())
        .fold(0.0, f64::max);
    assert!(
        worst < DOUBLE_CONTACT_ENERGY_DRIFT_MAX,
        "relative energy drift {worst:.3e}"
    );
}

/// RK4 against DOP853 under strong friction. Measured: both 24797.2 (RK4
/// to 1e-6 relative), where RK4 at 1e-4 s without substeps gave 31474.9.
const STRONG_FRICTION_HIC_REL_TOL: f64 = 1e-4;

#[test]
fn regress_rk4_strong_friction_checked() {
    let rk4 = with_law(impact(), |l| l.friction = 3.0);
    assert_eq!(rk4.analytic.dt_s, 1e-4);
    let mut dop853 = rk4.clone();
    dop853.analytic.method = AnalyticMethod::Dop853;
    let (a, reference) = (
        injury(&rk4, SolverKind::Analytic),
        injury(&dop853, SolverKind::Analytic),
    );
    assert_close(
        a.head.hic15 / reference.head.hic15,
        1.0,
        STRONG_FRICTION_HIC_REL_TOL,
        "μ = 3: RK4 at 1e-4 s / DOP853 HIC15",
    );
    assert!(
        a.contact_substeps > 0,
        "RK4 took substeps on the contact: {}",
        a.contact_substeps
    );
    assert_eq!(
        reference.contact_substeps, 0,
        "DOP853 chooses its own steps"
    );
}

#[test]
fn val_friction_up_to_1_runs_at_default_steps() {
    // μ = 0.3 stopped mid-run asking for 1.249e-5 s where the default is
    // 1.25e-5; μ = 0.5 kept asking for slightly less
    let defaults = impact();
    assert!(defaults.engine.dt_s == 1.25e-5 && defaults.analytic.dt_s == 1e-4);
    for mu in [0.3, 0.5, 1.0] {
        let s = with_law(impact(), |l| l.friction = mu);
        let (a, e) = (
            injury(&s, SolverKind::Analytic),
            injury(&s, SolverKind::Engine),
        );
        assert_close(
            e.head.hic15 / a.head.hic15,
            1.0,
            CHECK_HIC_REL_TOL,
            &format!("μ = {mu}: engine / analytic HIC15"),
        );
        assert!(
            e.contact_substeps > 0,
            "μ = {mu}: the engine took substeps on the contact"
        );
        // and the analytic figure is DOP853's (an independent integrator)
        let mut dop853 = s.clone();
        dop853.analytic.method = AnalyticMethod::Dop853;
        assert_close(
            a.head.hic15 / injury(&dop853, SolverKind::Analytic).head.hic15,
            1.0,
            STRONG_FRICTION_HIC_REL_TOL,
            &format!("μ = {mu}: RK4 / DOP853 HIC15"),
        );
    }
}

#[test]
fn regress_two_panels_both_push_channels_per_panel() {
    // `occupant run` writes each panel's penetration and force beside each
    // solver's history; the history's `penetration_m` is the largest of
    // them and `contact_force_n` the total force's magnitude (at most their
    // sum, at least their difference)
    let dir = tempfile::tempdir().unwrap();
    let scenario = dir.path().join("two_at_once.toml");
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper_impact.toml"),
    )
    .unwrap()
    .replace("name = \"paper_impact\"", "name = \"two_at_once\"")
    .replacen(
        "\n[contact]\n",
        "\n[[panel]]\nname = \"lower_panel\"\npoints_m = [[0.57, -0.30], [0.80, -0.30], [0.80, 0.19], [0.57, 0.19]]\n\n[contact]\n",
        1,
    );
    std::fs::write(&scenario, text).unwrap();
    let out = dir.path().join("out");
    let status = assert_cmd::Command::cargo_bin("occupant")
        .unwrap()
        .args(["run", scenario.to_str().unwrap(), "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(
        status.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    let folder = out.join("two_at_once");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(folder.join("summary.json")).unwrap())
            .unwrap();
    for solver in ["analytic", "engine"] {
        let panels = summary[solver]["injury"]["panels"].as_array().unwrap();
        assert_eq!(panels.len(), 2, "{solver}: {panels:?}");
        let read = |name: &str| {
            let mut r = csv::Reader::from_path(folder.join(name)).unwrap();
            let header: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
            let rows: Vec<Vec<f64>> = r
                .records()
                .map(|row| row.unwrap().iter().map(|v| v.parse().unwrap()).collect())
                .collect();
            (header, rows)
        };
        let (header, rows) = read(&format!("{solver}_panels.csv"));
        assert_eq!(
            header,
            [
                "t_s",
                "instrument_panel.penetration_m",
                "instrument_panel.contact_force_n",
                "lower_panel.penetration_m",
                "lower_panel.contact_force_n"
            ]
        );
        let (main_header, main) = read(&format!("{solver}.csv"));
        assert_eq!(rows.len(), main.len());
        let col = |name: &str| main_header.iter().position(|h| h == name).unwrap();
        let (pen, force) = (col("penetration_m"), col("contact_force_n"));
        let mut both = 0;
        for (p, m) in rows.iter().zip(&main) {
            assert_eq!(p[0], m[0], "same times");
            assert_eq!(
                m[pen],
                p[1].max(p[3]),
                "{solver} at {}: largest penetration",
                m[0]
            );
            let tol = 1e-9 * (p[2] + p[4]);
            assert!(
                m[force] <= p[2] + p[4] + tol && m[force] >= (p[2] - p[4]).abs() - tol,
                "{solver} at {}: total {} of {} and {}",
                m[0],
                m[force],
                p[2],
                p[4]
            );
            if p[2] > 0.0 && p[4] > 0.0 {
                both += 1;
            }
        }
        assert!(both > 10, "{solver}: both panels push at {both} rows");
        for (p, name) in panels.iter().zip(["instrument_panel", "lower_panel"]) {
            assert_eq!(p["name"], name);
            assert!(p["peak_contact_force_n"].as_f64().unwrap() > 1e3, "{p}");
        }
    }
}

/// A sample this close before the head's contact onset (less than half an
/// engine step) is the case: the Richardson pair's runs place the onset a
/// first-order error apart, one of them before the sample.
const ONSET_SAMPLE_MAX_LEAD_S: f64 = 0.5 * 1.25e-5;
/// The sample before the onset agrees with the analytic solver as the
/// samples before it do, on the same smooth piece of the motion: within
/// twice the worse of the two before it (measured: 0.94 to 1.01 of it;
/// main before the fix: eps3 1786 against 469.3 rad/s², 8e6 times it).
const ONSET_SAMPLE_ERROR_RATIO_MAX: f64 = 2.0;

#[test]
fn regress_engine_sample_just_before_a_contact_onset() {
    let s = repository_scenario("sled_damped.toml");
    assert_eq!(s.engine.dt_s, 1.25e-5);
    assert!(s.engine.richardson);
    let onset = contact_of(&s, SolverKind::Analytic)
        .expect("the head reaches the panel")
        .t_s;
    let (a, e) = (analytic_samples(&s), engine_samples(&s));
    assert_eq!(a.len(), e.len());
    let i = a
        .iter()
        .rposition(|x| x.t_s < onset)
        .expect("samples before the onset");
    assert!(
        onset - a[i].t_s < ONSET_SAMPLE_MAX_LEAD_S && i >= 2,
        "the sample at {} s is {:.2e} s before the onset at {onset} s",
        a[i].t_s,
        onset - a[i].t_s
    );
    type Read = fn(&occupant::history::Sample) -> f64;
    let channels: [(&str, Read); 4] = [
        ("omega2", |x| x.state.omega2_rad_per_s),
        ("omega3", |x| x.state.omega3_rad_per_s),
        ("eps2", |x| x.accelerations.eps2_rad_per_s2),
        ("eps3", |x| x.accelerations.eps3_rad_per_s2),
    ];
    for (name, value) in channels {
        let error = |j: usize| (value(&e[j]) - value(&a[j])).abs();
        let before = error(i - 1).max(error(i - 2));
        assert!(
            error(i) <= ONSET_SAMPLE_ERROR_RATIO_MAX * before,
            "{name} at t = {} s ({:.2e} s before the onset): engine {} vs analytic {}, \
             |difference| {:.3e}, the two samples before within {before:.3e}",
            a[i].t_s,
            onset - a[i].t_s,
            value(&e[i]),
            value(&a[i]),
            error(i)
        );
    }
}
