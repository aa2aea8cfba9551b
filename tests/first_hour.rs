//! A user's first hour, through the binary in temporary folders: what
//! `run` says (the verdict `check` would give, peaks labelled as peaks),
//! the exit codes in `--help`, `filter -o -`, errors that name the path the
//! user gave, and where a result came from (`summary.json`).

use crate::common;

use assert_cmd::Command;
use std::path::Path;

fn occupant() -> Command {
    Command::cargo_bin("occupant").expect("binary is built")
}

/// The paper scenario over its first 20 ms (fast), written into `dir`.
fn short_paper(dir: &Path, engine_dt: &str) -> std::path::PathBuf {
    let text = common::with_engine(
        &common::paper_with("t_end_s", "t_end_s = 0.02"),
        &format!("dt_s = {engine_dt}\nrichardson = false"),
    );
    let path = dir.join("short.toml");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn run_prints_the_verdict_check_would_give_and_labels_peaks() {
    let dir = tempfile::tempdir().unwrap();
    let file = short_paper(dir.path(), "1e-5");
    let out = occupant()
        .args(["run", file.to_str().unwrap(), "--out"])
        .arg(dir.path().join("out"))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}");
    assert!(stdout.contains("peak analytic"), "{stdout}");
    assert!(stdout.contains("peak engine"), "{stdout}");
    assert!(stdout.contains("verdict of `occupant check`"), "{stdout}");
    assert!(stdout.contains("pass  paper"), "{stdout}");
    assert!(stdout.contains("of its tolerance"), "{stdout}");
}

/// A coarse engine step fails the tolerances: `run` says FAIL, names the
/// channel, and still exits 0 (its exit status is not the verdict).
#[test]
fn a_failing_verdict_is_printed_but_does_not_change_runs_exit_status() {
    let dir = tempfile::tempdir().unwrap();
    let file = short_paper(dir.path(), "1e-3");
    let out = occupant()
        .args(["run", file.to_str().unwrap(), "--out"])
        .arg(dir.path().join("out"))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}");
    assert!(stdout.contains("FAIL  paper"), "{stdout}");
}

#[test]
fn help_of_every_command_gives_its_exit_codes() {
    for (command, codes) in [
        ("run", &["0 success", "2 error"][..]),
        ("hic", &["0 success", "2 error"][..]),
        ("filter", &["0 success", "2 error"][..]),
        (
            "compare",
            &["0 every channel", "1 some channel", "2 error"][..],
        ),
    ] {
        let out = occupant().args([command, "--help"]).output().unwrap();
        let help = String::from_utf8_lossy(&out.stdout);
        assert!(help.contains("Exit status:"), "{command}: {help}");
        for code in codes {
            assert!(
                help.contains(code),
                "{command} --help gives `{code}`: {help}"
            );
        }
    }
}

fn csv(dir: &Path) -> std::path::PathBuf {
    let mut text = String::from("t_s,a\n");
    for k in 0..200 {
        text.push_str(&format!("{},{}\n", k as f64 * 1e-4, (k as f64 * 0.3).sin()));
    }
    let path = dir.join("in.csv");
    std::fs::write(&path, text).unwrap();
    path
}

/// Regression: `filter -o -` wrote a file named `-`.
#[test]
fn regress_filter_to_dash_writes_stdout_not_a_file() {
    let dir = tempfile::tempdir().unwrap();
    let file = csv(dir.path());
    let out = occupant()
        .args(["filter", file.to_str().unwrap(), "--cfc", "180"])
        .args(["--channel", "a", "-o", "-"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.starts_with("t_s,a\n"), "{stdout}");
    assert_eq!(stdout.lines().count(), 201, "the header and every row");
    assert!(!dir.path().join("-").exists(), "no file named -");
}

/// Regression: a missing output folder gave an error naming the temporary
/// (`.x.csv.7873.tmp`), not the path the user gave.
#[test]
fn regress_a_missing_output_folder_names_the_path_given() {
    let dir = tempfile::tempdir().unwrap();
    let file = csv(dir.path());
    let target = dir.path().join("missing").join("x.csv");
    let out = occupant()
        .args(["filter", file.to_str().unwrap(), "--cfc", "180"])
        .args(["--channel", "a", "-o", target.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains(target.to_str().unwrap()), "{stderr}");
    assert!(!stderr.contains(".x.csv."), "not the temporary: {stderr}");
}

fn sha256_of(path: &Path) -> String {
    occupant::report::summary::sha256_hex(&std::fs::read(path).unwrap())
}

#[test]
fn summary_json_records_the_resolved_scenario_its_file_hash_and_the_version() {
    let dir = tempfile::tempdir().unwrap();
    let file = short_paper(dir.path(), "1e-5");
    occupant()
        .args(["run", file.to_str().unwrap(), "--out"])
        .arg(dir.path().join("out"))
        .assert()
        .code(0);
    let text = std::fs::read_to_string(dir.path().join("out/paper/summary.json")).unwrap();
    let j: serde_json::Value = serde_json::from_str(&text).unwrap();
    let absolute = std::fs::canonicalize(&file).unwrap();
    assert_eq!(j["scenario_file"]["path"], absolute.to_str().unwrap());
    assert_eq!(j["scenario_file"]["sha256"], sha256_of(&file));
    assert_eq!(j["version"], env!("CARGO_PKG_VERSION"));
    let r = &j["resolved"];
    assert_eq!(r["simulation"]["t_end_s"], 0.02);
    assert_eq!(r["occupant"]["torso_length_m"], 0.427);
    // defaults filled in: keys the file does not give
    assert_eq!(r["initial"]["theta2_rad"], 0.0);
    assert!(r["tolerance"]["max_rel_to_peak"].is_number(), "{r}");
    assert!(r["tolerance"]["iso18571_min"].is_number(), "{r}");
    assert_eq!(r["panel"][0]["name"], "instrument_panel");
}

#[test]
fn the_built_in_scenario_is_recorded_by_its_text_hash() {
    let summary =
        occupant::report::summary::ScenarioFile::of(Path::new(occupant::scenario::BUILT_IN_NAME));
    assert_eq!(summary.path, None);
    assert_eq!(
        summary.sha256,
        Some(occupant::report::summary::sha256_hex(
            occupant::scenario::BUILT_IN_PAPER.as_bytes()
        ))
    );
}

#[test]
fn check_summary_names_each_cases_file_and_hash() {
    let dir = tempfile::tempdir().unwrap();
    let file = short_paper(dir.path(), "1e-5");
    occupant()
        .args(["check", file.to_str().unwrap(), "--out"])
        .arg(dir.path().join("out"))
        .env_remove("GITHUB_STEP_SUMMARY")
        .assert()
        .code(0);
    let j: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("out/summary.json")).unwrap(),
    )
    .unwrap();
    let case = &j["cases"][0];
    let absolute = std::fs::canonicalize(&file).unwrap();
    assert_eq!(case["file"]["path"], absolute.to_str().unwrap());
    assert_eq!(case["file"]["sha256"], sha256_of(&file));
    // the case's own summary.json is the run's, with the resolved scenario
    let run: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("out/paper/summary.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(run["scenario_file"]["sha256"], sha256_of(&file));
    assert!(run["resolved"]["engine"]["substeps"].is_number());
}
