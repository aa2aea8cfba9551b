//! Runs that used to lie, hang or crash (issue "No run may lie"), each
//! pinned by the reproduction that showed it: through the real binary for
//! what a user sees, through the library where a figure is measured.
//! Each test's head says what it pins: the failure before, and the rule now.

use crate::common;

use assert_cmd::Command;
use common::assert_close;
use occupant::history::{Channel, Sample};
use occupant::model::Model;
use occupant::model::contact::law::{penetration, response_by_rate};
use occupant::scenario::Scenario;
use occupant::simulate::{Keep, simulate};
use occupant::solver::Solvers;
use std::path::{Path, PathBuf};
use tempfile::TempDir;

fn occupant() -> Command {
    Command::cargo_bin("occupant").expect("binary is built")
}

fn repo_scenario(name: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(format!("{name}.toml"));
    std::fs::read_to_string(path).expect("repository scenario is readable")
}

/// `text` with `section.key = value` set: the key's line in `[section]`
/// replaced, or added at the section's start. A bare key replaces the one
/// line of that key anywhere (`points_m` of the only panel).
fn set(text: &str, dotted: &str, value: &str) -> String {
    let Some((section, key)) = dotted.rsplit_once('.') else {
        let prefix = format!("{dotted} =");
        assert!(text.lines().any(|l| l.starts_with(&prefix)), "{dotted}");
        return text
            .lines()
            .map(|l| {
                if l.starts_with(&prefix) {
                    format!("{dotted} = {value}")
                } else {
                    l.to_owned()
                }
            })
            .collect::<Vec<_>>()
            .join("\n");
    };
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    let header = format!("[{section}]");
    let start = match lines.iter().position(|l| l.trim() == header) {
        Some(i) => i + 1,
        None => {
            lines.push(header);
            lines.push(format!("{key} = {value}"));
            return lines.join("\n");
        }
    };
    let end = (start..lines.len())
        .find(|&i| lines[i].starts_with('['))
        .unwrap_or(lines.len());
    let prefix = format!("{key} =");
    match (start..end).find(|&i| lines[i].trim_start().starts_with(&prefix)) {
        Some(i) => lines[i] = format!("{key} = {value}"),
        None => lines.insert(start, format!("{key} = {value}")),
    }
    lines.join("\n")
}

fn with(base: &str, changes: &[(&str, &str)]) -> String {
    changes
        .iter()
        .fold(repo_scenario(base), |t, (k, v)| set(&t, k, v))
}

fn write_case(text: &str) -> (TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("case.toml");
    std::fs::write(&path, text).unwrap();
    (dir, path)
}

/// `occupant run` of `text`: (exit code, stderr, stdout, the output dir).
fn run(text: &str) -> (Option<i32>, String, String, TempDir) {
    let (dir, path) = write_case(text);
    let out = dir.path().join("out");
    let result = occupant()
        .args(["run", path.to_str().unwrap(), "--out"])
        .arg(&out)
        .output()
        .unwrap();
    (
        result.status.code(),
        String::from_utf8_lossy(&result.stderr).into_owned(),
        String::from_utf8_lossy(&result.stdout).into_owned(),
        dir,
    )
}

/// The run is refused with exit 2, one line naming every needle, nothing
/// written.
#[track_caller]
fn refused(text: &str, needles: &[&str]) {
    let (code, stderr, _, dir) = run(text);
    assert_eq!(code, Some(2), "exit status; stderr: {stderr}");
    assert_eq!(stderr.trim().lines().count(), 1, "one line: {stderr}");
    assert!(!stderr.contains("panicked"), "no panic: {stderr}");
    for needle in needles {
        assert!(stderr.contains(needle), "stderr names {needle:?}: {stderr}");
    }
    // nothing but, after a run-time failure, the empty lock file a run
    // takes (documented: kept, as removing it would race a later run)
    let out = dir.path().join("out");
    let written: Vec<_> = std::fs::read_dir(&out)
        .map(|d| d.flatten().map(|e| e.path()).collect())
        .unwrap_or_default();
    let is_lock = |p: &PathBuf| {
        p.file_name().is_some_and(|n| {
            n.to_string_lossy().starts_with('.') && n.to_string_lossy().ends_with(".lock")
        }) && std::fs::metadata(p).is_ok_and(|m| m.len() == 0)
    };
    assert!(written.iter().all(is_lock), "nothing written: {written:?}");
}

fn scenario(text: &str) -> Scenario {
    Scenario::parse(text, Path::new("case.toml")).expect("a valid scenario")
}

/// Both solvers' histories at the output times.
fn histories(s: &Scenario) -> (Vec<Sample>, Vec<Sample>) {
    let mut h = simulate(s, Solvers::Both, None, Keep::Histories)
        .expect("the run succeeds")
        .histories;
    let engine = h.pop().unwrap();
    (h.pop().unwrap(), engine)
}

/// ∫ F·v dt over a history: the work of the contact force on the relative
/// motion (force on the head at the contact point, the reaction on body 1),
/// by the trapezoid rule. With the contact released at both ends, the
/// change of T + V must equal it: an energy balance that needs none of the
/// solvers' energy code.
fn contact_work_j(model: &Model, h: &[Sample]) -> f64 {
    let (geometry, law) = (
        model.contact.as_ref().unwrap(),
        model.contact_law.as_ref().unwrap(),
    );
    let power = |s: &Sample| {
        let state = &s.state;
        let Some(r) = response_by_rate(
            model,
            geometry,
            law,
            state,
            penetration(model, geometry, state),
        ) else {
            return 0.0;
        };
        let c = model.head_center_rel_m(state);
        let vc = model.head_center_velocity_rel_m_per_s(state);
        let off = [r.point_m[0] - c[0], r.point_m[1] - c[1]];
        let w3 = state.omega3_rad_per_s;
        // θ clockwise positive: the material point moves at v_c + (ω3·r_y, −ω3·r_x)
        let v = [vc[0] + w3 * off[1], vc[1] - w3 * off[0]];
        r.force_n[0] * v[0] + r.force_n[1] * v[1]
    };
    h.windows(2)
        .map(|w| 0.5 * (power(&w[0]) + power(&w[1])) * (w[1].t_s - w[0].t_s))
        .sum()
}

fn worst(a: &[Sample], b: &[Sample], c: Channel) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x.value(c) - y.value(c)).abs())
        .fold(0.0, f64::max)
}

fn energy_change(h: &[Sample]) -> f64 {
    h.last().unwrap().energy_j - h[0].energy_j
}

/// Pins: the engine gained 1.5e6 J (HIC15 1.3e11, 2e5 g) with the head's
/// centre off CG3, and 6.1e4 J with friction, because Rapier's
/// `reset_forces` kept the moment that `add_force_at_point` adds, so the
/// moment piled up step after step. Now, for lines of action away from the
/// CG (the centre 1 cm and 8 cm from CG3, friction): both solvers lose the
/// energy the contact force's work takes (the analytic to 1e-3 of it, the
/// engine within its first-order error), and agree on θ3.
#[test]
fn val_contact_force_off_the_cg_does_work_not_energy_in_both_solvers() {
    for (center, friction) in [("0.13", "0.0"), ("0.12", "0.01"), ("0.2", "0.01")] {
        let text = with(
            "paper_impact",
            &[
                ("head.center_from_neck_m", center),
                ("contact.friction", friction),
                ("simulation.t_end_s", "0.09"),
                // the engine alone at 1e-5 s: its first-order error is
                // what this test measures
                ("engine.dt_s", "1e-5"),
                ("engine.substeps", "4"),
                ("engine.richardson", "false"),
            ],
        );
        let s = scenario(&text);
        let model = Model::from_scenario(&s);
        let (a, e) = histories(&s);
        let what = format!("centre {center} m, friction {friction}");
        // The work integral needs the onset's jump in the damper's force
        // resolved: sample the analytic run every microsecond (trapezoid
        // error about F·v·dt/2 at the kink, 0.02 J).
        let mut fine = s.clone();
        fine.simulation.output_interval_s = 1e-6;
        let a_fine = simulate(&fine, Solvers::Analytic, None, Keep::Histories)
            .unwrap()
            .histories
            .remove(0);
        let work = contact_work_j(&model, &a_fine);
        assert!(work < -10.0, "{what}: the impact dissipates ({work} J)");
        assert_close(
            energy_change(&a_fine),
            work,
            1e-3 * work.abs(),
            &format!("{what}: analytic ΔE against the contact's work"),
        );
        let (de, we) = (energy_change(&e), contact_work_j(&model, &e));
        assert!(de < 0.0, "{what}: the engine loses energy too ({de} J)");
        // the engine's springs lose 22 J over 0.1 s at its default step
        assert_close(
            de,
            we,
            25.0,
            &format!("{what}: engine ΔE against the contact's work"),
        );
        let d3 = worst(&a, &e, Channel::Theta3);
        if center == "0.2" {
            // 8 cm off CG3 the engine's first-order error reaches 3.9e-3 rad
            // at 1e-5 s: it must halve with the step, as a first-order
            // method's does (before the fix it grew as the step shrank).
            let mut half = s.clone();
            half.engine.dt_s *= 0.5;
            let (a2, e2) = histories(&half);
            let ratio = d3 / worst(&a2, &e2, Channel::Theta3);
            assert!(
                (1.7..2.6).contains(&ratio),
                "{what}: θ3 difference {d3:.3e} rad halves with the step, ratio {ratio:.2}"
            );
        } else {
            assert!(d3 < 1e-3, "{what}: θ3 agrees, {d3:.3e} rad");
        }
    }
}

/// Pins: an RK4 step at which a stiff hip spring's mode is unstable ran to
/// +3.4e6 J with exit 0. Now the step is refused before the run, with the
/// spring and the largest stable step named.
#[test]
fn bad_rk4_step_beyond_a_stiff_springs_stability_is_refused() {
    refused(
        &with(
            "paper",
            &[
                ("occupant.hip_stiffness_n_m_per_rad", "2.5e9"),
                ("initial.theta2_rad", "0.01"),
            ],
        ),
        &[
            "`analytic.dt_s` = 0.0001",
            "occupant.hip_stiffness_n_m_per_rad",
            "RK4 needs a step of at most",
        ],
    );
}

/// Pins: the engine gained 136 J on a 1e9 N/m panel with exit 0. Now a
/// linear law beyond RK4's step is refused up front, and the engine's
/// energy rise is an error that names the solver, when it started and the
/// step to change; at a small enough step the same panel runs.
#[test]
fn bad_energy_created_by_a_stiff_contact_is_an_error_naming_solver_and_time() {
    refused(
        &with("paper_impact", &[("contact.stiffness_n_per_m", "1e9")]),
        &[
            "`analytic.dt_s` = 0.0001",
            "[contact] law",
            "RK4 needs a step",
        ],
    );
    // the engine alone, at 1e-5 s and 4 substeps
    let stiff = [
        ("contact.stiffness_n_per_m", "3e8"),
        ("analytic.dt_s", "1e-5"),
        ("simulation.t_end_s", "0.07"),
        ("engine.dt_s", "1e-5"),
        ("engine.substeps", "4"),
        ("engine.richardson", "false"),
    ];
    let (code, stderr, _, _) = run(&with("paper_impact", &stiff));
    assert_eq!(code, Some(2), "{stderr}");
    for needle in [
        "engine solver: the energy rose by",
        "from t = 0.061",
        "a passive occupant cannot gain energy",
        "try a smaller `engine.dt_s`",
    ] {
        assert!(stderr.contains(needle), "names {needle:?}: {stderr}");
    }
    let mut fine = stiff.to_vec();
    fine.push(("engine.dt_s", "2e-6"));
    let (code, stderr, _, _) = run(&with("paper_impact", &fine));
    assert_eq!(code, Some(0), "at 2e-6 s the engine resolves it: {stderr}");
}

/// Pins: friction's slip damping (or a law that stiffens with the
/// penetration) outgrew the engine's explicit step, and the run stopped
/// asking for a step that kept moving (issue 20: μ = 0.3 asked for 1.249e-5
/// s at the default 1.25e-5). Now each solver splits the steps the contact
/// needs into substeps while it acts, runs at its defaults, and
/// `summary.json` says how many substeps the contact took.
#[test]
fn bad_contact_outgrowing_the_engine_step_takes_substeps() {
    let (code, stderr, _, dir) = run(&with("paper_impact", &[("contact.friction", "1.0")]));
    assert_eq!(code, Some(0), "{stderr}");
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("out/paper_impact/summary.json")).unwrap(),
    )
    .unwrap();
    let substeps = |solver: &str| summary[solver]["injury"]["contact_substeps"].as_u64();
    assert!(
        substeps("engine").is_some_and(|n| n > 0),
        "engine: {:?}",
        substeps("engine")
    );
    assert!(
        substeps("analytic").is_some(),
        "analytic: {:?}",
        substeps("analytic")
    );
}

/// Pins: `front_stiffness_n_per_m = 1e-9` gave the engine a max x1 of 0
/// (Rapier turned the spring rigid), `neck_stiffness = 1e-9` froze the
/// neck, `mass_kg = 1e20` made the car act massless. Now each is refused
/// with the engine's representable range named.
#[test]
fn bad_values_the_engine_cannot_represent_are_refused() {
    for key in [
        "vehicle.front_stiffness_n_per_m",
        "occupant.neck_stiffness_n_m_per_rad",
    ] {
        refused(
            &with("paper", &[(key, "1e-9")]),
            &[
                &format!("`{key}` = 1e-9"),
                "Rapier turns a joint spring rigid",
                // 100·1e-20 / (1e-4 s / 4 substeps / 2 for Richardson)²
                "at least 6.400e-9",
            ],
        );
    }
    refused(
        &with("paper", &[("vehicle.mass_kg", "1e20")]),
        &[
            "`vehicle.mass_kg` = 1e20",
            "from 0.001 to 1e18",
            "immovable",
        ],
    );
}

/// Below the cut-off the engine really does turn the spring rigid, and
/// above the limit it does not: the limit is Rapier's, measured here, not
/// a guess. (Neck spring 2e-9 N·m/rad at a 2.5e-6 s substep: k·h² =
/// 1.25e-20, just above Rapier's 1e-20; run through the library, past the
/// scenario's own margin.)
#[test]
fn val_the_soft_spring_cut_off_is_rapiers() {
    let mut s = scenario(&repo_scenario("paper"));
    s.simulation.t_end_s = 0.02;
    s.engine.dt_s = 1e-5;
    s.engine.substeps = 4;
    s.engine.richardson = false;
    let theta3_end = |k: f64| {
        let mut s = s.clone();
        s.occupant.neck_stiffness_n_m_per_rad = k;
        let e = common::engine_samples(&s);
        let a = common::analytic_samples(&s);
        (
            e.last().unwrap().state.theta3_rad,
            a.last().unwrap().state.theta3_rad,
        )
    };
    let (rigid, free) = theta3_end(1e-9);
    assert!(
        (rigid - free).abs() > 1e-3,
        "at k·h² = 6e-21 the engine's neck is frozen: {rigid} vs {free}"
    );
    let (engine, analytic) = theta3_end(2e-9);
    assert!(
        (engine - analytic).abs() < 1e-4,
        "at k·h² = 1.25e-20 it moves: {engine} vs {analytic}"
    );
}

/// Pins: with `t_end_s = 0.06117` and output every 1e-5 s the engine
/// reported a contact at 0.0611779 s, after the end, from its steps past
/// t_end. Now no event is reported outside [0, t_end], and `check` has
/// nothing spurious to fail on.
#[test]
fn regress_no_contact_is_reported_after_the_end_of_the_run() {
    let s = scenario(&with(
        "paper_impact",
        &[
            ("simulation.t_end_s", "0.06117"),
            ("simulation.output_interval_s", "1e-5"),
        ],
    ));
    let r = simulate(&s, Solvers::Both, None, Keep::Figures)
        .unwrap()
        .results;
    for (name, result) in [("analytic", r.analytic), ("engine", r.engine)] {
        let result = result.unwrap();
        assert!(result.contact.is_none(), "{name}: {:?}", result.contact);
        assert!(
            result.injury.unwrap().contacts_s.is_empty(),
            "{name}: no contact interval"
        );
    }
}

/// Pins: `paper_impact` at `output_interval_s = 1e-2` gave HIC15 5158
/// instead of 6591 (−22 %), with no warning. Now the solvers sample at
/// 10 kHz under a law whatever the output interval: the injury figures are
/// the same, and the history still has the rows asked for.
#[test]
fn val_the_hic_does_not_depend_on_the_output_interval() {
    let figures = |interval: &str| {
        let s = scenario(&with(
            "paper_impact",
            &[("simulation.output_interval_s", interval)],
        ));
        let r = simulate(&s, Solvers::Both, None, Keep::Histories).unwrap();
        let rows = r.histories[0].len();
        (
            r.results.analytic.unwrap().injury.unwrap(),
            rows,
            r.results.engine.unwrap().injury.unwrap(),
        )
    };
    let (fine, fine_rows, fine_e) = figures("1e-4");
    let (coarse, coarse_rows, coarse_e) = figures("1e-2");
    assert_eq!((fine_rows, coarse_rows), (1001, 11), "rows as asked");
    assert_eq!(fine.head, coarse.head, "analytic HIC, windows, peak");
    assert_eq!(fine_e.head, coarse_e.head, "engine HIC, windows, peak");
    assert!(
        (fine.head.hic15 - 6591.3).abs() < 0.1,
        "{}",
        fine.head.hic15
    );
}

/// Pins: a 1e10 N/m panel gave a 0.11 ms contact, one sample at 10 kHz,
/// reported as a valid HIC. Now it is refused with the reason.
#[test]
fn bad_an_impact_too_short_to_resolve_gives_no_hic() {
    refused(
        &with(
            "paper_impact",
            &[
                ("contact.stiffness_n_per_m", "1e10"),
                ("analytic.dt_s", "1e-6"),
                ("engine.dt_s", "1e-7"),
                ("simulation.t_end_s", "0.065"),
            ],
        ),
        &[
            "analytic solver: the head's contact from t = 0.0611",
            "lasted 0.1",
            "its HIC would be wrong",
        ],
    );
}

/// Pins: `t_end_s = 2e9` at `output_interval_s = 1e-10` overflowed the row
/// count past the 10 000 000-row rule and wrote header-only CSVs; `t_end_s`
/// ≤ 1e-15 wrote NaN accelerations with exit 0; `[analytic] dt_s = 1e-300`
/// spun forever and `engine.dt_s = 1e-11` ran for minutes. Now each is
/// refused before the run with the key named.
#[test]
fn bad_runs_that_overflow_degenerate_or_never_end_are_refused() {
    refused(
        &with(
            "paper",
            &[
                ("simulation.t_end_s", "2e9"),
                ("simulation.output_interval_s", "1e-10"),
            ],
        ),
        &["`simulation.t_end_s` = 2e9", "from 1e-6 to 10000"],
    );
    refused(
        &with(
            "paper",
            &[
                ("simulation.t_end_s", "1e4"),
                ("simulation.output_interval_s", "1e-9"),
                ("analytic.dt_s", "1e-9"),
                ("engine.dt_s", "1e-9"),
            ],
        ),
        &["gives 10000000000001 output rows", "at most 10000000"],
    );
    refused(
        &with("paper", &[("simulation.t_end_s", "1e-15")]),
        &["`simulation.t_end_s` = 1e-15", "from 1e-6"],
    );
    refused(
        &with("paper", &[("analytic.dt_s", "1e-300")]),
        &["`analytic.dt_s` = 1e-300", "from 1e-9"],
    );
    refused(
        &with("paper", &[("engine.dt_s", "1e-8")]),
        &[
            "`engine.dt_s` = 1e-8",
            // 1e7 steps of 4 substeps, three runs' worth with Richardson
            "1.200e8 Rapier substeps, more than the 2e7 allowed",
        ],
    );
    refused(
        &with(
            "paper",
            &[("analytic.dt_s", "1e-9"), ("simulation.t_end_s", "1")],
        ),
        &["`analytic.dt_s` = 1e-9", "1.000e9 RK4 steps"],
    );
}

/// Pins: `torso_length_m = 1e-300` was blamed on the step; a valid
/// triangle at 1e160 m was "collinear" (an overflow); a 30 000-point panel
/// echoed 1.2 MB; a 300-character name failed later with "File name too
/// long". Now each names its key and rule, in a message of bounded size.
#[test]
fn bad_inputs_are_blamed_on_their_own_key() {
    refused(
        &with("paper", &[("occupant.torso_length_m", "1e-300")]),
        &["`occupant.torso_length_m` = 1e-300", "from 0.001 to 100"],
    );
    refused(
        &with(
            "paper",
            &[("points_m", "[[1e160, 0.0], [2e160, 1e160], [1e160, 2e160]]")],
        ),
        &["`panel[0].points_m`", "more than 100 m from the hip"],
    );
    let many: Vec<String> = (0..30_000)
        .map(|i| {
            let a = i as f64 * std::f64::consts::TAU / 30_000.0;
            format!("[{:.6}, {:.6}]", 0.7 + 0.1 * a.cos(), 0.6 + 0.1 * a.sin())
        })
        .collect();
    let (code, stderr, _, _) = run(&with(
        "paper",
        &[("points_m", &format!("[{}]", many.join(", ")))],
    ));
    assert_eq!(code, Some(2));
    assert!(stderr.contains("at most 1000 are allowed"), "{stderr}");
    assert!(stderr.len() < 1000, "{} bytes", stderr.len());
    let long = format!("\"{}\"", "a".repeat(300));
    let (code, stderr, _, _) = run(&set(&repo_scenario("paper"), "name", &long));
    assert_eq!(code, Some(2), "{stderr}");
    refused(
        &set(&repo_scenario("paper"), "name", &long),
        &["`name`", "must be 1 to 64 characters", "more characters)"],
    );
}

/// Pins: `run /dev/zero` grew without limit. Now a scenario is read up to
/// 1 MiB, and only from a regular file (a device is refused unread).
#[test]
fn bad_unbounded_scenario_input_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let result = occupant()
        .args(["run", "/dev/zero", "--out"])
        .arg(dir.path().join("out"))
        .timeout(std::time::Duration::from_secs(20))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(result.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("/dev/zero") && stderr.contains("a character device, not a regular file"),
        "{stderr}"
    );
}

/// Pins: `stop_at_contact = true` with a `[contact]` law was accepted; the
/// law never acted, yet an HIC of 1443.7 was reported with a contact
/// duration of −0.0. Now the combination is refused with the reason.
#[test]
fn bad_stop_at_contact_with_a_contact_law_is_refused() {
    refused(
        &with("paper_impact", &[("simulation.stop_at_contact", "true")]),
        &[
            "`simulation.stop_at_contact` = true",
            "never lets the [contact] law act",
        ],
    );
}

/// The last time `poses.svg` draws: the first contact (the analytic
/// solver's when it has one), else the end of the run.
fn pose_t_last(results: &occupant::compare::Results) -> f64 {
    let runs = || [&results.analytic, &results.engine].into_iter().flatten();
    runs()
        .find_map(|r| r.contact.as_ref().map(|c| c.t_s))
        .unwrap_or_else(|| runs().map(|r| r.figures.t_end_s).fold(0.0, f64::max))
}

/// `poses.svg` is drawn from the run's own states, never a second run: each
/// pose is, bit for bit, the state of the history's sample nearest
/// i·t_last/6 at or before t_last (found here by brute force over the
/// whole kept history), for either solver drawing, alone or beside the
/// other, with and without a contact law.
#[test]
fn val_the_poses_are_the_runs_own_states_at_the_nearest_samples() {
    for (name, selection) in [
        ("paper", Solvers::Both),
        ("paper", Solvers::Engine),
        ("paper_impact", Solvers::Analytic),
        ("paper_impact", Solvers::Engine),
    ] {
        let s = scenario(&repo_scenario(name));
        let run = simulate(&s, selection, None, Keep::Histories).expect("the run succeeds");
        let t_last = pose_t_last(&run.results);
        // the analytic solver draws when it ran: the first in kinds order
        let (history, trace) = (&run.histories[0], &run.traces[0]);
        assert_eq!(
            trace.len(),
            history.len() as u64,
            "{name}: every sample traced"
        );
        let poses = occupant::report::poses::poses(trace, t_last);
        assert_eq!(poses.len(), 7, "{name} {selection:?}: seven distinct poses");
        for (i, pose) in poses.iter().enumerate() {
            let target = t_last * i as f64 / 6.0;
            let nearest = history
                .iter()
                .filter(|h| h.t_s <= t_last)
                .min_by(|a, b| (a.t_s - target).abs().total_cmp(&(b.t_s - target).abs()))
                .unwrap();
            assert_eq!(
                pose.t_s, nearest.t_s,
                "{name} {selection:?}: pose {i}'s time"
            );
            assert_eq!(pose.state, nearest.state, "{name} {selection:?}: pose {i}");
        }
        // drawn up to a contact, the last pose is the contact's own
        let contact = [&run.results.analytic, &run.results.engine]
            .into_iter()
            .flatten()
            .find_map(|r| r.contact.as_ref());
        if let Some(c) = contact {
            let drawn = occupant::report::poses::poses_to_contact(trace, t_last, Some(c));
            let last = drawn.last().unwrap();
            assert_eq!(last.t_s, c.t_s, "{name} {selection:?}: the contact's time");
            assert_eq!(
                (last.state.theta2_rad, last.state.theta3_rad),
                (c.theta2_rad, c.theta3_rad),
                "{name} {selection:?}: the contact's angles"
            );
            assert_eq!(drawn[..6], poses[..6], "{name}: the others unchanged");
        }
    }
}

/// `run --solver engine` draws the poses of its own run: the legend of its
/// `poses.svg` names the times of the poses taken from an in-process run
/// of the same scenario.
#[test]
fn val_an_engine_runs_poses_svg_shows_its_own_samples() {
    let text = repo_scenario("paper");
    let (dir, path) = write_case(&text);
    let out = dir.path().join("out");
    let result = occupant()
        .args(["run", path.to_str().unwrap(), "--solver", "engine", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(result.status.code(), Some(0));
    let svg = std::fs::read_to_string(out.join("paper/poses.svg")).unwrap();
    // (the states are traced for a run that writes or keeps its outputs)
    let run = simulate(&scenario(&text), Solvers::Engine, None, Keep::Histories).unwrap();
    let contact = run.results.engine.as_ref().and_then(|r| r.contact.as_ref());
    let poses = occupant::report::poses::poses_to_contact(
        &run.traces[0],
        pose_t_last(&run.results),
        contact,
    );
    let labels: Vec<&str> = svg
        .match_indices("t = ")
        .map(|(i, _)| &svg[i..i + svg[i..].find(" ms").unwrap() + 3])
        .collect();
    let expected: Vec<String> = poses
        .iter()
        .map(|p| format!("t = {:.2} ms", p.t_s * 1e3))
        .collect();
    assert_eq!(labels, expected, "the legend's pose times");
}

/// Pins: `run --solver engine` failed on an analytic-solver error while
/// drawing `poses.svg` (the poses were always the analytic solver's). Now a
/// run of one solver never depends on the other: the engine draws its own
/// poses when it runs alone.
#[test]
fn regress_an_engine_run_does_not_depend_on_the_analytic_solver() {
    let text = with(
        "paper",
        &[
            ("occupant.hip_stiffness_n_m_per_rad", "7e8"),
            ("initial.theta2_rad", "0.01"),
            ("simulation.t_end_s", "0.005"),
            // a step at which the engine represents the stiff hip spring
            // (ω²·h·t = 0.059; at its default it is refused before the run)
            ("engine.dt_s", "2e-7"),
            ("engine.richardson", "false"),
        ],
    );
    let (dir, path) = write_case(&text);
    let out = dir.path().join("out");
    let result = occupant()
        .args(["run", path.to_str().unwrap(), "--solver", "engine", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(result.status.code(), Some(0), "{stderr}");
    let svg = std::fs::read_to_string(out.join("paper/poses.svg")).unwrap();
    assert!(svg.contains("(engine solver)"), "the engine drew the poses");
    // the analytic solver alone is refused: its step is beyond its limit
    let result = occupant()
        .args([
            "run",
            path.to_str().unwrap(),
            "--solver",
            "analytic",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(result.status.code(), Some(2));
}
