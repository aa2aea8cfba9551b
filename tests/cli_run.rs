//! `occupant run` through the real binary, in temporary directories: what it
//! writes, and how it refuses bad input (exit 2, one line naming the file,
//! key, value and rule, no output folder created or changed).

use crate::common;

use assert_cmd::Command;
use common::{paper_text, paper_with};
use std::path::{Path, PathBuf};
use tempfile::TempDir;

fn occupant() -> Command {
    Command::cargo_bin("occupant").expect("binary is built")
}

/// Writes `text` as `name` in a fresh temporary directory.
fn scenario_file(text: &str) -> (TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("case.toml");
    std::fs::write(&path, text).unwrap();
    (dir, path)
}

/// Runs `occupant run FILE --out DIR/out` and checks it fails with exit 2,
/// a one-line message containing every `needle`, and no output written.
#[track_caller]
fn refuses(text: &str, needles: &[&str]) {
    let (dir, path) = scenario_file(text);
    let out = dir.path().join("out");
    let result = occupant()
        .args([
            "run",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(
        result.status.code(),
        Some(2),
        "exit status; stderr: {stderr}"
    );
    assert_eq!(stderr.trim().lines().count(), 1, "one line: {stderr}");
    for needle in needles {
        assert!(stderr.contains(needle), "stderr names {needle:?}: {stderr}");
    }
    assert!(!stderr.contains("panicked"), "no panic: {stderr}");
    assert!(!out.join("paper").exists(), "no output folder: {stderr}");
}

/// The paper scenario with its `[analytic] dt_s` set to `dt`.
fn analytic_dt(text: &str, dt: &str) -> String {
    let old = "[analytic]\ndt_s = 1e-4";
    assert!(text.contains(old), "paper.toml has an [analytic] dt_s line");
    text.replace(old, &format!("[analytic]\ndt_s = {dt}"))
}

/// `occupant run --out TMP/o` on the built-in scenario: the directory (kept
/// alive by the caller), the output folder and the process output.
fn run_built_in() -> (TempDir, PathBuf, std::process::Output) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let result = occupant()
        .args(["run", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    (dir, out, result)
}

/// What a run of both solvers writes, sorted.
const ALL_OUTPUTS: [&str; 6] = [
    ".occupant-output",
    "analytic.csv",
    "comparison.csv",
    "engine.csv",
    "poses.svg",
    "summary.json",
];

/// The sorted names of the files in a folder.
fn file_names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

fn csv_header(path: &Path) -> String {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .next()
        .unwrap()
        .to_owned()
}

#[test]
fn default_run_writes_the_paper_histories_and_summary() {
    let (_dir, out, result) = run_built_in();
    assert!(result.status.success(), "{result:?}");
    let stdout = String::from_utf8_lossy(&result.stdout);
    for figure in [
        "max x1",
        "v1 = 0",
        "theta2",
        "theta3",
        "v_cg3_rel",
        "energy drift",
    ] {
        assert!(stdout.contains(figure), "table shows {figure}: {stdout}");
    }
    let csv = out.join("paper/analytic.csv");
    assert_eq!(
        csv_header(&csv),
        "t_s,x1_m,v1_m_per_s,a1_m_per_s2,theta2_rad,theta3_rad,omega2_rad_per_s,\
         omega3_rad_per_s,eps2_rad_per_s2,eps3_rad_per_s2,v_cg3_rel_m_per_s,energy_j,\
         head_ax_m_per_s2,head_ay_m_per_s2,head_a_g,penetration_m,contact_force_n,\
         chest_ax_m_per_s2,chest_ay_m_per_s2,chest_a_g,neck_moment_n_m,neck_fx_n,neck_fy_n,\
         neck_axial_n,neck_shear_n,head_excursion_x_m",
        "the paper's channels first, in the issue's order, then the impact's, then the \
         chest's, the neck's and the head's excursion"
    );
    let rows = std::fs::read_to_string(&csv).unwrap().lines().count() - 1;
    assert_eq!(rows, 1001, "0 to 0.1 s every 1e-4 s");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("paper/summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["scenario"], "paper");
    for key in [
        "max_x1_m",
        "t_max_x1_s",
        "t_v1_zero_s",
        "theta2_end_rad",
        "theta3_end_rad",
        "max_v_cg3_rel_m_per_s",
        "t_max_v_cg3_rel_s",
        "energy_drift_rel",
    ] {
        assert!(
            summary["analytic"][key].is_number(),
            "summary has analytic.{key}"
        );
    }
    // nothing but the outputs, no temporary files left behind
    assert_eq!(file_names(&out.join("paper")), ALL_OUTPUTS);
    // the engine history has exactly the analytic columns and times
    let engine = out.join("paper/engine.csv");
    assert_eq!(csv_header(&engine), csv_header(&csv));
    let times = |p: &Path| -> Vec<String> {
        std::fs::read_to_string(p)
            .unwrap()
            .lines()
            .map(|l| l.split(',').next().unwrap().to_owned())
            .collect()
    };
    assert_eq!(times(&engine), times(&csv));
    for key in [
        "dt_s",
        "substeps",
        "richardson",
        "energy_change_j",
        "max_x1_m",
    ] {
        assert!(
            !summary["engine"][key].is_null(),
            "summary has engine.{key}"
        );
    }
    let channels = summary["comparison"]["channels"].as_array().unwrap();
    assert_eq!(channels.len(), occupant::history::Channel::ALL.len());
    assert_eq!(channels[0]["channel"], "x1_m");
    for key in [
        "max_abs_diff",
        "max_abs_diff_rel_to_peak",
        "rms_diff",
        "reference_peak",
        "reference_peak_t_s",
        "candidate_peak",
        "candidate_peak_t_s",
    ] {
        assert!(channels[0][key].is_number(), "comparison has {key}");
    }
    let comparison = std::fs::read_to_string(out.join("paper/comparison.csv")).unwrap();
    assert_eq!(
        comparison.lines().count(),
        occupant::history::Channel::ALL.len() + 1,
        "header and one row per channel"
    );
    assert!(comparison.starts_with("channel,unit,max_abs_diff,"));
    assert!(stdout.contains("engine against analytic"), "{stdout}");
}

#[test]
fn t0_rows_of_both_csvs_agree_channel_by_channel() {
    let (_dir, out, result) = run_built_in();
    assert!(result.status.success(), "{result:?}");
    let row = |name: &str| -> Vec<(String, f64)> {
        let text = std::fs::read_to_string(out.join("paper").join(name)).unwrap();
        let mut lines = text.lines();
        let header: Vec<String> = lines
            .next()
            .unwrap()
            .split(',')
            .map(str::to_owned)
            .collect();
        let values = lines.next().unwrap().split(',').map(|v| v.parse().unwrap());
        header.into_iter().zip(values).collect()
    };
    for ((name, a), (_, e)) in row("analytic.csv").into_iter().zip(row("engine.csv")) {
        let channel = occupant::history::Channel::from_name(&name);
        if channel.is_some_and(|c| c.from_accelerations()) {
            // differences over the engine's first steps: first-order accurate
            assert!(
                (a - e).abs() < 0.05,
                "{name} at t = 0: analytic {a}, engine {e}"
            );
        } else {
            assert!(
                (a - e).abs() <= 4.0 * f64::EPSILON * a.abs().max(1.0),
                "{name} at t = 0 identical to round-off: analytic {a}, engine {e}"
            );
        }
    }
}

#[test]
fn one_solver_runs_alone_and_stale_outputs_of_the_other_are_removed() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let out_arg = out.to_str().unwrap();
    occupant()
        .args(["run", "--out", out_arg])
        .assert()
        .success();
    occupant()
        .args(["run", "--out", out_arg, "--solver", "analytic"])
        .assert()
        .success();
    let folder = out.join("paper");
    assert!(folder.join("analytic.csv").exists());
    assert!(
        !folder.join("engine.csv").exists(),
        "stale engine.csv removed"
    );
    assert!(
        !folder.join("comparison.csv").exists(),
        "stale comparison.csv removed"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(folder.join("summary.json")).unwrap())
            .unwrap();
    assert!(summary["engine"].is_null() && summary["comparison"].is_null());
    occupant()
        .args(["run", "--out", out_arg, "--solver", "engine"])
        .assert()
        .success();
    assert!(folder.join("engine.csv").exists() && !folder.join("analytic.csv").exists());
    occupant()
        .args(["run", "--out", out_arg, "--solver", "rk45"])
        .assert()
        .code(2);
}

#[test]
fn bad_engine_settings() {
    // the [engine] table's dt_s line (the [analytic] table has one too)
    let with_engine = |line: &str| common::with_engine(&paper_text(), line);
    refuses(
        &with_engine("dt_s = 0.0"),
        &["`engine.dt_s` = 0.0", "from 1e-9 to 10000"],
    );
    refuses(
        &with_engine("dt_s = 0.5"),
        &["`engine.dt_s` = 0.5", "must not exceed simulation.t_end_s"],
    );
    refuses(
        &paper_with("substeps", "substeps = 0"),
        &["`engine.substeps` = 0", "whole number from 1 to 64"],
    );
    refuses(
        &paper_with("substeps", "substeps = 65"),
        &["`engine.substeps` = 65"],
    );
    refuses(
        &paper_with("substeps", "substeps = 4.0"),
        &["`engine.substeps` = 4.0"],
    );
    refuses(
        &paper_with("richardson", "richardson = \"yes\""),
        &["`engine.richardson` = \"yes\"", "must be true or false"],
    );
}

#[test]
fn csv_values_round_trip_at_full_precision() {
    let (_dir, out, result) = run_built_in();
    assert!(result.status.success(), "{result:?}");
    let text = std::fs::read_to_string(out.join("paper/analytic.csv")).unwrap();
    let row: Vec<f64> = text
        .lines()
        .nth(500)
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    // The same scenario in-process gives bit-identical values.
    let samples = common::analytic_samples(&occupant::Scenario::built_in());
    let s = &samples[499];
    assert_eq!(row[0], s.t_s);
    assert_eq!(&row[1..], &s.values()[..]);
}

#[test]
fn the_repository_paper_file_equals_the_built_in_scenario() {
    let (dir, path) = scenario_file(&paper_text());
    let from_file = dir.path().join("file");
    occupant()
        .args([
            "run",
            path.to_str().unwrap(),
            "--out",
            from_file.to_str().unwrap(),
        ])
        .assert()
        .success();
    let (_built_in_dir, built_in, result) = run_built_in();
    assert!(result.status.success());
    // the same histories to the last digit: the same scenario
    for file in ["analytic.csv", "engine.csv", "comparison.csv"] {
        assert_eq!(
            std::fs::read(from_file.join("paper").join(file)).unwrap(),
            std::fs::read(built_in.join("paper").join(file)).unwrap(),
            "{file}"
        );
    }
}

#[test]
fn help_documents_the_run_command() {
    let out = occupant().arg("--help").output().unwrap();
    assert!(String::from_utf8_lossy(&out.stdout).contains("run"));
    let out = occupant().args(["run", "--help"]).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    for word in [
        "--out",
        "SCENARIO",
        "built-in",
        "summary.json",
        "analytic.csv",
    ] {
        assert!(text.contains(word), "run --help mentions {word}: {text}");
    }
}

#[test]
fn bad_missing_file() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("nope.toml");
    let result = occupant()
        .args([
            "run",
            missing.to_str().unwrap(),
            "--out",
            dir.path().join("o").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(result.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(
        stderr.contains("nope.toml") && stderr.contains("cannot read"),
        "{stderr}"
    );
    assert!(!dir.path().join("o").exists());
}

#[test]
fn bad_toml_syntax_names_line_and_column() {
    refuses(
        &paper_with("mass_kg", "mass_kg = = 3"),
        &["case.toml:7:11:", "TOML syntax error"],
    );
}

#[test]
fn bad_unknown_key() {
    refuses(
        &paper_with("mass_kg", "mass_kgg = 1026.68"),
        &["case.toml", "unknown key `vehicle.mass_kgg`", "mass_kg"],
    );
    refuses(
        &format!("colour = \"red\"\n{}", paper_text()),
        &["unknown key `colour`"],
    );
}

#[test]
fn bad_missing_key() {
    refuses(
        &paper_with("head_mass_kg", ""),
        &["case.toml", "missing required key `occupant.head_mass_kg`"],
    );
}

#[test]
fn bad_wrong_type() {
    refuses(
        &paper_with("mass_kg", "mass_kg = \"heavy\""),
        &["`vehicle.mass_kg` = \"heavy\"", "must be a number"],
    );
}

#[test]
fn bad_non_positive_or_non_finite_numbers() {
    for (key, line, shown) in [
        ("mass_kg", "mass_kg = 0.0", "`vehicle.mass_kg` = 0.0"),
        (
            "torso_length_m",
            "torso_length_m = -0.4",
            "`occupant.torso_length_m` = -0.4",
        ),
        (
            "front_stiffness_n_per_m",
            "front_stiffness_n_per_m = nan",
            "= nan",
        ),
        (
            "neck_stiffness_n_m_per_rad",
            "neck_stiffness_n_m_per_rad = inf",
            "= inf",
        ),
        ("t_end_s", "t_end_s = -0.1", "`simulation.t_end_s` = -0.1"),
        (
            "output_interval_s",
            "output_interval_s = 0",
            "`simulation.output_interval_s` = 0",
        ),
    ] {
        refuses(&paper_with(key, line), &[shown, "must be a finite number "]);
    }
    refuses(
        &analytic_dt(&paper_text(), "0.0"),
        &["`analytic.dt_s` = 0.0", "from 1e-9 to 10000"],
    );
}

#[test]
fn bad_steps_longer_than_the_run() {
    refuses(
        &analytic_dt(&paper_text(), "0.2"),
        &[
            "`analytic.dt_s` = 0.2",
            "must not exceed simulation.t_end_s = 0.1",
        ],
    );
    refuses(
        &paper_with("output_interval_s", "output_interval_s = 0.5"),
        &["`simulation.output_interval_s` = 0.5", "must not exceed"],
    );
}

#[test]
fn bad_too_many_rows() {
    let text = paper_with("t_end_s", "t_end_s = 100.0");
    let text = text.replace("output_interval_s = 1e-4", "output_interval_s = 1e-6");
    refuses(
        &text,
        &[
            "output_interval_s",
            "100000001 output rows",
            "at most 10000000",
        ],
    );
}

#[test]
fn bad_name() {
    refuses(
        &paper_with("name", "name = \"my paper!\""),
        &["`name` = \"my paper!\"", "letters, digits"],
    );
}

#[test]
fn bad_step_beyond_rk4_stability_is_refused_before_running_naming_the_spring() {
    // Before: RK4 ran into a non-finite state at 3 ms. Now the stiffest
    // spring mode's frequency is known from the model before the run.
    let text = paper_with("front_stiffness_n_per_m", "front_stiffness_n_per_m = 1e12")
        .replace("output_interval_s = 1e-4", "output_interval_s = 1e-3");
    let text = analytic_dt(&text, "1e-3");
    refuses(
        &text,
        &[
            "`analytic.dt_s` = 0.001",
            "vehicle.front_stiffness_n_per_m over vehicle.mass_kg",
            "RK4 needs a step of at most 4.55",
        ],
    );
}

#[test]
fn failed_run_keeps_the_previous_good_output() {
    let (dir, out, result) = run_built_in();
    assert!(result.status.success(), "{result:?}");
    let good = std::fs::read(out.join("paper/analytic.csv")).unwrap();
    let text = paper_with("front_stiffness_n_per_m", "front_stiffness_n_per_m = 1e12")
        .replace("output_interval_s = 1e-4", "output_interval_s = 1e-3");
    let path = dir.path().join("bad.toml");
    std::fs::write(&path, analytic_dt(&text, "1e-3")).unwrap();
    occupant()
        .args([
            "run",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .assert()
        .code(2);
    assert_eq!(std::fs::read(out.join("paper/analytic.csv")).unwrap(), good);
    assert_eq!(
        file_names(&out.join("paper")),
        ALL_OUTPUTS,
        "no temporary left"
    );
}

/// The paper scenario with its `[[panel]]` table replaced by `panels` (TOML).
fn with_panels(panels: &str) -> String {
    let text = paper_text();
    let start = text.find("[[panel]]").expect("paper.toml has a panel");
    let end = text
        .find("[environment]")
        .expect("paper.toml has [environment]");
    format!("{}{panels}\n{}", &text[..start], &text[end..])
}

const PANEL: &str = "[[panel]]\nname = \"ip\"\npoints_m = [[0.55, 0.20], [0.80, 0.20], [0.80, 0.60], [0.55, 0.60]]\n";

#[test]
fn bad_panels() {
    refuses(
        &with_panels("[[panel]]\nname = \"ip\"\npoints_m = [[0.55, 0.2], [0.8, 0.2]]\n"),
        &["`panel[0].points_m`", "panel \"ip\"", "at least 3 points"],
    );
    refuses(
        &with_panels(
            "[[panel]]\nname = \"ip\"\npoints_m = [[0.6, 0.2], [1.0, 0.2], [0.7, 0.3], [1.0, 0.6], [0.6, 0.6]]\n",
        ),
        &["`panel[0].points_m`", "not form a convex polygon"],
    );
    refuses(
        &with_panels(
            "[[panel]]\nname = \"ip\"\npoints_m = [[0.6, 0.2], [0.8, 0.2], [0.8, 0.2], [0.6, 0.6]]\n",
        ),
        &["`panel[0].points_m`", "points 1 and 2 are the same point"],
    );
    refuses(
        &with_panels("[[panel]]\nname = \"ip\"\npoints_m = [[0.6, 0.2], [nan, 0.2], [0.6, 0.6]]\n"),
        &["`panel[0].points_m`", "point 1", "finite"],
    );
    refuses(
        &with_panels(&format!(
            "{PANEL}\n{}",
            PANEL.replace("0.55", "0.95").replace("0.80", "1.2")
        )),
        &["`panel[1].name` = \"ip\"", "names must be unique"],
    );
    refuses(
        &with_panels(
            "[[panel]]\nname = \"inside\"\npoints_m = [[-0.2, 0.4], [0.3, 0.4], [0.3, 0.8], [-0.2, 0.8]]\n",
        ),
        &[
            "`panel[0]` = \"inside\"",
            "already touches or overlaps this panel at t = 0",
        ],
    );
    refuses(
        &with_panels("[[panel]]\nname = \"ip\"\npoints = [[0.6, 0.2], [0.8, 0.2], [0.8, 0.6]]\n"),
        &["unknown key `panel[0].points`"],
    );
}

#[test]
fn bad_head() {
    refuses(
        &paper_with("radius_m", "radius_m = -0.1"),
        &["`head.radius_m` = -0.1", "from 0.001 to 10"],
    );
    refuses(
        &paper_with("center_from_neck_m", "center_from_neck_m = 0.3"),
        &[
            "`head.center_from_neck_m` = 0.3",
            "within [0, occupant.head_length_m = 0.24]",
        ],
    );
    refuses(
        &paper_with("center_from_neck_m", "center_from_neck_m = -0.01"),
        &["`head.center_from_neck_m` = -0.01", ">= 0"],
    );
    let text = paper_text();
    let start = text.find("[head]").unwrap();
    let end = text.find("[[panel]]").unwrap();
    let no_head = format!("{}{}", &text[..start], &text[end..]);
    refuses(
        &no_head,
        &["missing required key `head`", "required with [[panel]]"],
    );
    refuses(
        &paper_with("stop_at_contact", "stop_at_contact = 1"),
        &["`simulation.stop_at_contact` = 1", "true or false"],
    );
}

#[test]
fn contact_is_reported_in_the_summary_and_the_table() {
    let (_dir, out, result) = run_built_in();
    assert!(result.status.success());
    let stdout = String::from_utf8_lossy(&result.stdout);
    assert!(
        stdout.contains("contact with") && stdout.contains("instrument_panel"),
        "{stdout}"
    );
    assert!(stdout.contains("after contact: not modelled"), "{stdout}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("paper/summary.json")).unwrap())
            .unwrap();
    for solver in ["analytic", "engine"] {
        let c = &summary[solver]["contact"];
        assert_eq!(c["panel"], "instrument_panel", "{solver}");
        for key in [
            "t_s",
            "head_speed_rel_m_per_s",
            "closing_speed_m_per_s",
            "theta2_rad",
            "theta3_rad",
        ] {
            assert!(c[key].is_number(), "{solver}.contact.{key}");
        }
        for key in [
            "head_center_rel_m",
            "head_velocity_rel_m_per_s",
            "contact_point_m",
            "normal",
        ] {
            assert_eq!(
                c[key].as_array().map(Vec::len),
                Some(2),
                "{solver}.contact.{key}"
            );
        }
    }
    let d = &summary["comparison"]["contact"];
    assert!(d["t_s_diff"].is_number() && d["closing_speed_diff_m_per_s"].is_number());
    assert_eq!(summary["simulation"]["stop_at_contact"], false);
    let svg = std::fs::read_to_string(out.join("paper/poses.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("instrument_panel"));
}

/// The paper scenario with a `[contact]` table of `body` (TOML lines).
fn with_contact(body: &str) -> String {
    paper_text().replace(
        "[environment]",
        &format!("[contact]\n{body}\n\n[environment]"),
    )
}

#[test]
fn bad_contact_law() {
    refuses(
        &with_contact("stiffness_n_per_m = -2e5"),
        &[
            "`contact.stiffness_n_per_m` = -200000.0",
            "> 0 and at most 1e15",
        ],
    );
    refuses(
        &with_contact("stiffness_n_per_m = inf"),
        &["`contact.stiffness_n_per_m` = inf", "finite"],
    );
    refuses(
        &with_contact("stiffness_n_per_m = 2e5\nexponent = 0.5"),
        &["`contact.exponent` = 0.5", "from 1 to 10"],
    );
    refuses(
        &with_contact("stiffness_n_per_m = 2e5\nunloading = 1.5"),
        &["`contact.unloading` = 1.5", "(0, 1]"],
    );
    refuses(
        &with_contact("stiffness_n_per_m = 2e5\nunloading = 0.0"),
        &["`contact.unloading` = 0.0", "> 0"],
    );
    refuses(
        &with_contact("stiffness_n_per_m = 2e5\ndamping_n_s_per_m = -1"),
        &["`contact.damping_n_s_per_m` = -1", "from 0 to 1e12"],
    );
    refuses(
        &with_contact("stiffness_n_per_m = 2e5\nfriction = nan"),
        &["`contact.friction` = nan", "finite"],
    );
    refuses(
        &with_contact("exponent = 1.0"),
        &["missing required key `contact.stiffness_n_per_m`"],
    );
}

#[test]
fn impact_figures_are_in_the_summary() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper_impact.toml");
    occupant()
        .args([
            "run",
            scenario.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .assert()
        .success();
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("paper_impact/summary.json")).unwrap(),
    )
    .unwrap();
    for solver in ["analytic", "engine"] {
        let i = &summary[solver]["injury"];
        for key in [
            "hic15",
            "hic15_t1_s",
            "hic15_t2_s",
            "hic36",
            "hic36_t1_s",
            "hic36_t2_s",
            "a3ms_g",
            "peak_g",
            "peak_contact_force_n",
            "max_penetration_m",
            "contact_duration_s",
        ] {
            assert!(i[key].is_number(), "{solver}.injury.{key}");
        }
        assert_eq!(i["hic15_limit"], 700.0);
        assert_eq!(i["hic36_limit"], 1000.0);
        assert!(
            i["a3ms_definition"]
                .as_str()
                .unwrap()
                .starts_with("cumulative")
        );
    }
    assert!(summary["comparison"]["injury"]["hic15_diff_rel"].is_number());
    assert!(
        summary["simulation"]["after_contact"]
            .as_str()
            .unwrap()
            .starts_with("resolved")
    );
}

/// Every file under `dir`, recursively, with its bytes.
fn contents(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out: Vec<(String, Vec<u8>)> = file_names(dir)
        .into_iter()
        .map(|n| {
            let bytes = std::fs::read(dir.join(&n)).unwrap();
            (n, bytes)
        })
        .collect();
    out.sort();
    out
}

/// Regression: `run` into a folder that `check` wrote replaced it (first
/// with its 24 figures left beside the new CSVs). Since issue 21 a folder
/// one command wrote is refused by another, naming the command, and left
/// as it was.
#[test]
fn regress_run_into_a_check_folder_is_refused_naming_check() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper.toml");
    occupant()
        .args([
            "check",
            scenario.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .env_remove("GITHUB_STEP_SUMMARY")
        .assert()
        .code(0);
    let before = file_names(&out.join("paper"));
    assert!(before.len() > 20, "check wrote its figures");
    let refused = occupant()
        .args(["run", "--out", out.to_str().unwrap()])
        .assert()
        .code(2);
    let stderr = String::from_utf8_lossy(&refused.get_output().stderr).into_owned();
    assert!(
        stderr.contains("paper") && stderr.contains("`occupant check`"),
        "names the folder and the command that wrote it: {stderr}"
    );
    assert_eq!(file_names(&out.join("paper")), before, "left as it was");
}

/// Regression: files were renamed into place one at a time, so a full disk
/// at `summary.json` left the new CSVs beside no summary (or an old one).
#[test]
fn regress_a_full_disk_at_the_summary_keeps_the_old_folder_whole() {
    let (_dir, out, result) = run_built_in();
    assert!(result.status.success(), "{result:?}");
    let before = contents(&out.join("paper"));
    for fault in ["write:summary.json", "write:analytic.csv", "swap:paper"] {
        let result = occupant()
            .args([
                "run",
                "--out",
                out.to_str().unwrap(),
                "--solver",
                "analytic",
            ])
            .env(occupant::io::FAULT_ENV, fault)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&result.stderr);
        assert_eq!(result.status.code(), Some(2), "{fault}: {stderr}");
        assert!(stderr.contains("no space left"), "{fault}: {stderr}");
        assert!(
            contents(&out.join("paper")) == before,
            "{fault}: the old folder changed"
        );
        assert_eq!(
            file_names(&out),
            [".paper.lock", "paper"],
            "{fault}: no temporary left"
        );
    }
}

/// `hic15_during_contact` / `hic36_during_contact` say whether each HIC's
/// window shares time with a contact, checked here from the summary's own
/// windows and contact intervals; and `run` says, beside the figures, when
/// a window is the head's whip rather than the panel (issue 23).
#[test]
fn regress_hic_windows_say_whether_they_are_during_contact() {
    let paper_impact = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper_impact.toml"),
    )
    .unwrap();
    let far = paper_impact.replace(
        "points_m = [[0.55, 0.20], [0.80, 0.20], [0.80, 0.60], [0.55, 0.60]]",
        "points_m = [[0.75, 0.20], [1.00, 0.20], [1.00, 0.60], [0.75, 0.60]]",
    );
    assert_ne!(
        far, paper_impact,
        "the panel line of paper_impact.toml moved"
    );
    for (text, expect_during) in [(paper_impact, true), (far, false)] {
        let (dir, path) = scenario_file(&text);
        let out = dir.path().join("out");
        let result = occupant()
            .args(["run", path.to_str().unwrap(), "--solver", "analytic"])
            .args(["--out", out.to_str().unwrap()])
            .output()
            .unwrap();
        assert_eq!(result.status.code(), Some(0), "{result:?}");
        let summary: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.join("paper_impact/summary.json")).unwrap())
                .unwrap();
        let injury = &summary["analytic"]["injury"];
        let contacts: Vec<(f64, f64)> = injury["contacts_s"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| {
                (
                    c[0].as_f64().unwrap(),
                    c[1].as_f64().unwrap_or(f64::INFINITY),
                )
            })
            .collect();
        for n in ["15", "36"] {
            let (t1, t2) = (
                injury[format!("hic{n}_t1_s")].as_f64().unwrap(),
                injury[format!("hic{n}_t2_s")].as_f64().unwrap(),
            );
            let overlaps = contacts.iter().any(|&(on, off)| on < t2 && off > t1);
            let during = injury[format!("hic{n}_during_contact")].as_bool().unwrap();
            assert_eq!(during, overlaps, "HIC{n} [{t1}, {t2}] against {contacts:?}");
            assert_eq!(during, expect_during, "HIC{n}");
        }
        let stdout = String::from_utf8_lossy(&result.stdout);
        assert_eq!(
            stdout.contains("the head's whip"),
            !expect_during,
            "run's output:\n{stdout}"
        );
    }
}

/// An unknown key is text from the file: a quoted key with a newline, an
/// escape sequence and 5 000 characters is shown escaped and cut, on one
/// line, so it can neither write on the terminal nor split a report's line.
#[test]
fn regress_unknown_key_with_control_characters_is_escaped_and_cut() {
    for table in ["", "[tolerance.max_abs]\n"] {
        let key = format!("\\u001b[2J\\n{}", "a".repeat(5000));
        let text = format!("{}\n{table}\"{key}\" = 1\n", paper_text());
        let (dir, path) = scenario_file(&text);
        let out = dir.path().join("out");
        let result = occupant()
            .args([
                "run",
                path.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ])
            .output()
            .unwrap();
        assert_eq!(result.status.code(), Some(2), "{result:?}");
        let stderr = String::from_utf8_lossy(&result.stderr);
        assert!(stderr.contains("unknown key"), "{stderr}");
        assert!(
            !stderr.contains('\u{1b}'),
            "a raw escape reached stderr: {stderr:?}"
        );
        assert!(stderr.contains("\\u{1b}[2J\\n"), "{stderr:?}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr:?}");
        assert!(stderr.len() < 1000, "{} bytes echoed", stderr.len());
        assert!(!out.exists());
    }
}
