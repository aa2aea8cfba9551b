//! `occupant check` through the real binary, in temporary directories: the
//! exit-code contract (0 within tolerance, 1 out of tolerance, 2 error) and
//! what the reports hold. `occupant compare` is tested in `compare_cli.rs`.

mod common;

use assert_cmd::Command;
use common::paper_text;
use std::path::{Path, PathBuf};
use tempfile::TempDir;

fn occupant() -> Command {
    Command::cargo_bin("occupant").expect("binary is built")
}

/// A temporary folder holding the given scenario files.
fn scenarios(files: &[(&str, String)]) -> TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("in")).unwrap();
    for (name, text) in files {
        std::fs::write(dir.path().join("in").join(name), text).unwrap();
    }
    dir
}

fn check(dir: &Path, args: &[&str]) -> std::process::Output {
    occupant()
        .arg("check")
        .args(args)
        .args(["--out", dir.join("out").to_str().unwrap()])
        .env_remove("GITHUB_STEP_SUMMARY")
        .output()
        .unwrap()
}

fn text(path: PathBuf) -> String {
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The paper scenario under another name with the engine step set to `dt`.
fn paper_named(name: &str, engine_dt: &str) -> String {
    paper_text()
        .replace("name = \"paper\"", &format!("name = \"{name}\""))
        .replace(
            "[engine]\ndt_s = 1e-5",
            &format!("[engine]\ndt_s = {engine_dt}"),
        )
}

#[test]
fn clean_check_exits_0_and_writes_every_report() {
    let dir = scenarios(&[("paper.toml", paper_text())]);
    let result = check(dir.path(), &[dir.path().join("in").to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&result.stdout);
    assert_eq!(
        result.status.code(),
        Some(0),
        "{stdout}{}",
        String::from_utf8_lossy(&result.stderr)
    );
    assert!(stdout.contains("1 of 1 cases within tolerance"), "{stdout}");
    let out = dir.path().join("out");
    for f in ["report.md", "report.html", "junit.xml", "summary.json"] {
        assert!(out.join(f).exists(), "{f}");
    }
    for f in [
        "fig4_x1.svg",
        "fig4_v1.svg",
        "fig4_a1.svg",
        "fig5_theta.svg",
        "fig5_omega.svg",
        "fig5_eps.svg",
        "fig6_v_cg3_rel.svg",
        "poses.svg",
        "diff_theta3_rad.svg",
        "analytic.csv",
        "engine.csv",
    ] {
        assert!(out.join("paper").join(f).exists(), "paper/{f}");
    }
    let summary: serde_json::Value = serde_json::from_str(&text(out.join("summary.json"))).unwrap();
    assert_eq!(summary["pass"], true);
    let channels = summary["cases"][0]["channels"].as_array().unwrap();
    assert_eq!(channels.len(), occupant::history::Channel::ALL.len());
    let iso = &channels[0]["iso18571"];
    for key in ["corridor", "phase", "magnitude", "slope", "overall"] {
        assert!(iso[key].is_number(), "iso18571.{key}");
    }
    assert_eq!(iso["grade"], "excellent");
    assert!(channels[10]["iso18571"].is_null(), "energy is not rated");
    let junit = text(out.join("junit.xml"));
    assert_eq!(
        junit.matches("<testcase ").count(),
        occupant::history::Channel::ALL.len() + 1,
        "every channel and the contact"
    );
    assert!(junit.contains("failures=\"0\""));
    let md = text(out.join("report.md"));
    assert!(
        md.contains("| paper | 61.") && md.contains("![fig4_x1.svg](paper/fig4_x1.svg)"),
        "{md}"
    );
}

#[test]
fn coarse_engine_step_fails_with_exit_1_and_names_the_channel() {
    let dir = scenarios(&[("coarse.toml", paper_named("coarse", "1e-3"))]);
    let result = check(
        dir.path(),
        &[dir.path().join("in/coarse.toml").to_str().unwrap()],
    );
    let stdout = String::from_utf8_lossy(&result.stdout);
    assert_eq!(result.status.code(), Some(1), "{stdout}");
    assert!(stdout.contains("FAIL  coarse"), "{stdout}");
    assert!(
        stdout.contains("theta3_rad: max |difference|"),
        "names the channel: {stdout}"
    );
    assert!(
        stdout.contains("worst at t = "),
        "names the time and values: {stdout}"
    );
    let junit = text(dir.path().join("out/junit.xml"));
    assert!(
        junit.contains("name=\"theta3_rad\">\n      <failure"),
        "{junit}"
    );
    let md = text(dir.path().join("out/report.md"));
    assert!(md.contains("| coarse |") && md.contains("| FAIL |"), "{md}");
}

#[test]
fn bad_scenario_exits_2_before_anything_runs() {
    let bad = paper_text().replace("mass_kg = 1026.68", "mass_kg = -1.0");
    let dir = scenarios(&[("a.toml", paper_named("a", "1e-5")), ("b.toml", bad)]);
    let result = check(dir.path(), &[dir.path().join("in").to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(result.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("b.toml") && stderr.contains("`vehicle.mass_kg` = -1.0"),
        "{stderr}"
    );
    assert!(!dir.path().join("out").exists(), "nothing written");
}

#[test]
fn paths_that_hold_no_scenario_exit_2() {
    let dir = scenarios(&[]);
    let result = check(dir.path(), &[dir.path().join("in").to_str().unwrap()]);
    assert_eq!(result.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&result.stderr).contains("holds no *.toml scenario"));
    let result = check(
        dir.path(),
        &[dir.path().join("missing.toml").to_str().unwrap()],
    );
    assert_eq!(result.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&result.stderr).contains("no such file or folder"));
}

#[test]
fn two_scenarios_with_one_name_exit_2() {
    let dir = scenarios(&[("a.toml", paper_text()), ("b.toml", paper_text())]);
    let result = check(dir.path(), &[dir.path().join("in").to_str().unwrap()]);
    assert_eq!(result.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&result.stderr).contains("names must differ"));
}

#[test]
fn the_report_is_appended_to_the_github_step_summary() {
    let dir = scenarios(&[("paper.toml", paper_text())]);
    let summary = dir.path().join("step_summary.md");
    std::fs::write(&summary, "earlier step\n").unwrap();
    let result = occupant()
        .args(["check", dir.path().join("in").to_str().unwrap()])
        .args(["--out", dir.path().join("out").to_str().unwrap()])
        .env("GITHUB_STEP_SUMMARY", &summary)
        .output()
        .unwrap();
    assert_eq!(result.status.code(), Some(0));
    let text = text(summary);
    assert!(
        text.starts_with("earlier step\n# occupant check: pass"),
        "{text}"
    );
}
