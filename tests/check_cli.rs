//! `occupant check` through the real binary, in temporary directories: the
//! exit-code contract (0 within tolerance, 1 out of tolerance, 2 error) and
//! what the reports hold. `occupant compare` is tested in `compare_cli.rs`.

use crate::common;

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

/// The paper scenario under another name with the engine step set to `dt`
/// (the engine alone, without Richardson extrapolation).
fn paper_named(name: &str, engine_dt: &str) -> String {
    common::with_engine(
        &paper_text().replace("name = \"paper\"", &format!("name = \"{name}\"")),
        &format!("dt_s = {engine_dt}\nrichardson = false"),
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
    assert_eq!(
        stdout.lines().last(),
        Some("1 passed, 0 failed, 0 errored"),
        "the closing line counts the cases: {stdout}"
    );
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
        occupant::history::Channel::ALL.len() + 2,
        "every channel, the contact and the injury figures"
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
        text.starts_with(
            "earlier step\n## occupant check: pass (1 case: 1 passed, 0 failed, 0 errored)"
        ),
        "{text}"
    );
}

/// The impact scenario under another name that fails at run time, after
/// every check before the run has passed: a 3e8 N/m panel at an engine step
/// of 1e-5 s (4 substeps, no Richardson) is within the explicit force's
/// stability limit, but its energy error at the head's impact (61 ms) is
/// beyond the engine's guard. (A step beyond RK4's stability, which used to
/// diverge, is now refused before the run; friction's slip damping, which
/// used to stop the engine, now takes substeps.)
fn diverging_named(name: &str) -> String {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper_impact.toml");
    let text = std::fs::read_to_string(path).unwrap();
    let edits = [
        ("name = \"paper_impact\"", format!("name = \"{name}\"")),
        (
            "stiffness_n_per_m = 2.0e5",
            "stiffness_n_per_m = 3e8".into(),
        ),
        ("t_end_s = 0.1\n", "t_end_s = 0.07\n".into()),
        ("dt_s = 1e-4 ", "dt_s = 1e-5 ".into()),
        ("dt_s = 1.25e-5 ", "dt_s = 1e-5 ".into()),
        ("substeps = 1 ", "substeps = 4 ".into()),
        ("richardson = true ", "richardson = false ".into()),
    ];
    edits.iter().fold(text, |t, (from, to)| {
        assert!(t.contains(from), "paper_impact.toml has {from:?}");
        t.replacen(from, to, 1)
    })
}

/// What a diverging case's error says.
const DIVERGING: &str = "the energy rose by";

fn json(path: PathBuf) -> serde_json::Value {
    serde_json::from_str(&text(path)).unwrap()
}

/// The names of every file under `dir`, recursively, relative to it, sorted.
fn tree(dir: &Path) -> Vec<String> {
    fn walk(base: &Path, dir: &Path, out: &mut Vec<String>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(base, &path, out);
            } else {
                out.push(path.strip_prefix(base).unwrap().display().to_string());
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, dir, &mut out);
    out.sort();
    out
}

/// Regression: a scenario whose solver failed at run time stopped the whole
/// check with exit 2, naming neither scenario nor file, with no report for
/// the cases that ran.
#[test]
fn regress_a_run_time_error_is_an_errored_case_beside_the_others() {
    let dir = scenarios(&[
        ("a.toml", paper_named("good", "1e-5")),
        ("b.toml", diverging_named("diverging")),
        ("c.toml", paper_named("coarse", "1e-3")),
    ]);
    let result = check(dir.path(), &[dir.path().join("in").to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&result.stdout);
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(
        result.status.code(),
        Some(2),
        "an errored case outranks a failed one: {stdout}{stderr}"
    );
    assert!(stdout.contains("pass  good"), "{stdout}");
    assert!(stdout.contains("FAIL  coarse"), "{stdout}");
    assert!(
        stdout.contains("ERROR diverging") && stdout.contains("b.toml"),
        "names the scenario and its file: {stdout}"
    );
    assert!(stdout.contains(DIVERGING), "{stdout}");
    assert_eq!(
        stdout.lines().last(),
        Some("1 passed, 1 failed, 1 errored"),
        "{stdout}"
    );
    assert!(
        stderr.contains("error: diverging (") && stderr.contains(DIVERGING),
        "{stderr}"
    );
    let out = dir.path().join("out");
    let md = text(out.join("report.md"));
    assert!(
        md.starts_with("# occupant check: ERROR (3 cases: 1 passed, 1 failed, 1 errored)"),
        "{md}"
    );
    assert!(
        md.contains("| diverging | – |") && md.contains("| ERROR |"),
        "{md}"
    );
    assert!(
        md.contains("## diverging: ERROR") && md.contains("b.toml"),
        "{md}"
    );
    assert!(
        md.contains("## good: pass") && md.contains("## coarse: FAIL"),
        "{md}"
    );
    let html = text(out.join("report.html"));
    assert!(html.contains("diverging: ERROR") && html.contains(DIVERGING));
    let junit = text(out.join("junit.xml"));
    assert!(junit.contains("errors=\"1\">"), "{junit}");
    assert_eq!(junit.matches("<error ").count(), 1, "{junit}");
    assert!(
        junit.contains("name=\"run\">\n      <error message=\"")
            && junit.contains("source: ")
            && junit.contains("b.toml</error>"),
        "{junit}"
    );
    assert!(
        junit.contains("<failure "),
        "the failed case is a failure: {junit}"
    );
    let summary = json(out.join("summary.json"));
    assert_eq!(summary["status"], "error");
    assert_eq!(summary["pass"], false);
    assert_eq!(
        (&summary["passed"], &summary["failed"], &summary["errored"]),
        (&1.into(), &1.into(), &1.into())
    );
    let cases = summary["cases"].as_array().unwrap();
    assert_eq!(cases[0]["status"], "pass");
    assert_eq!(cases[2]["status"], "fail");
    let errored = &cases[1];
    assert_eq!(errored["status"], "error");
    assert_eq!(errored["name"], "diverging");
    assert!(errored["source"].as_str().unwrap().ends_with("b.toml"));
    assert!(errored["error"].as_str().unwrap().contains(DIVERGING));
    assert!(out.join("good/summary.json").exists() && out.join("coarse/engine.csv").exists());
    assert!(
        !out.join("diverging").exists(),
        "no folder for the errored case"
    );
}

/// Regression: a report embedded every `*.svg` of a case folder: an old
/// `panel_forces.svg` of an earlier version, the plots of an earlier
/// `compare`, a stray `zz_my_notes.svg`.
#[test]
fn regress_reports_show_only_the_figures_this_check_wrote() {
    let dir = scenarios(&[("paper.toml", paper_text())]);
    let folder = dir.path().join("out/paper");
    std::fs::create_dir_all(&folder).unwrap();
    // an earlier check's folders (marked as such), with strays in them
    for marked in [dir.path().join("out"), folder.clone()] {
        std::fs::write(marked.join(".occupant-output"), "check\n").unwrap();
    }
    for stray in ["panel_forces.svg", "theta2_rad.svg", "zz_my_notes.svg"] {
        std::fs::write(folder.join(stray), "<svg><circle r=\"1\"/></svg>").unwrap();
    }
    let result = check(dir.path(), &[dir.path().join("in").to_str().unwrap()]);
    assert_eq!(result.status.code(), Some(0), "{result:?}");
    let out = dir.path().join("out");
    let md = text(out.join("report.md"));
    let html = text(out.join("report.html"));
    for stray in ["panel_forces.svg", "theta2_rad.svg", "zz_my_notes.svg"] {
        assert!(
            !md.contains(&format!("(paper/{stray})")),
            "report.md shows {stray}"
        );
        assert!(
            !html.contains(&format!("data-file=\"paper/{stray}\"")),
            "report.html shows {stray}"
        );
        assert!(!folder.join(stray).exists(), "{stray} left in the folder");
    }
    // figs. 4–6 and the poses, the head acceleration the HIC is computed
    // on (every run has injury figures), one difference plot per channel
    let expected = 7 + 1 + 1 + occupant::history::Channel::ALL.len();
    assert_eq!(md.matches("![").count(), expected, "{md}");
    assert_eq!(html.matches("<figure ").count(), expected);
    let summary = json(out.join("summary.json"));
    let figures = summary["cases"][0]["figures"].as_array().unwrap();
    // the figures and, after the poses, the animation's data (linked in
    // report.md, played in report.html, never an image)
    assert_eq!(figures.len(), expected + 1);
    assert_eq!(figures[0], "fig4_x1.svg");
    assert_eq!(figures[7], "poses.svg");
    assert_eq!(figures[8], "animation.json");
}

/// Regression: a failing check kept the previous run's figures and a
/// top-level `report.md` that still said "pass".
#[test]
fn regress_a_failing_check_leaves_no_report_or_figure_claiming_a_pass() {
    let dir = scenarios(&[("paper.toml", paper_text())]);
    let input = dir.path().join("in");
    let out = dir.path().join("out");
    assert_eq!(
        check(dir.path(), &[input.to_str().unwrap()]).status.code(),
        Some(0)
    );
    assert!(text(out.join("report.md")).starts_with("# occupant check: pass"));

    // the disk fills while the reports are written: none of the set is left
    let result = occupant()
        .args([
            "check",
            input.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .env_remove("GITHUB_STEP_SUMMARY")
        .env(occupant::io::FAULT_ENV, "write:junit.xml")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(result.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("junit.xml") && stderr.contains("no space left"),
        "{stderr}"
    );
    for report in ["report.md", "report.html", "junit.xml", "summary.json"] {
        assert!(!out.join(report).exists(), "a stale {report} survived");
    }
    let names: Vec<String> = tree(&out);
    assert!(
        names.iter().all(|n| !n.ends_with(".tmp")),
        "no temporary left: {names:?}"
    );

    // the same scenario now diverges: its old folder and figures go
    std::fs::write(input.join("paper.toml"), diverging_named("paper")).unwrap();
    let result = check(dir.path(), &[input.to_str().unwrap()]);
    assert_eq!(result.status.code(), Some(2));
    assert!(
        !out.join("paper").exists(),
        "the previous figures were kept"
    );
    let md = text(out.join("report.md"));
    assert!(md.starts_with("# occupant check: ERROR"), "{md}");
    assert!(!md.contains(".svg"), "{md}");
}

/// Regression: outputs differed with the number of threads (the order of
/// completion leaked in). Relative paths, as given, so that nothing in the
/// outputs names the folder of one run.
#[test]
fn regress_jobs_1_and_jobs_2_write_the_same_bytes() {
    let dir = scenarios(&[
        ("a.toml", paper_named("a", "1e-5")),
        ("b.toml", paper_named("b", "2e-4")),
        ("c.toml", diverging_named("c")),
    ]);
    let run = |jobs: &str, out: &str| {
        let result = occupant()
            .current_dir(dir.path())
            .args(["check", "in", "--out", out, "--jobs", jobs])
            .env_remove("GITHUB_STEP_SUMMARY")
            .output()
            .unwrap();
        assert_eq!(result.status.code(), Some(2), "c errors: {result:?}");
        result.stdout
    };
    let (stdout1, stdout2) = (run("1", "out1"), run("2", "out2"));
    assert_eq!(
        String::from_utf8_lossy(&stdout1).replace("out1", "OUT"),
        String::from_utf8_lossy(&stdout2).replace("out2", "OUT")
    );
    let (one, two) = (dir.path().join("out1"), dir.path().join("out2"));
    let files = tree(&one);
    assert_eq!(files, tree(&two), "the same files");
    assert!(
        files.len() > 40,
        "both cases' folders and the reports: {files:?}"
    );
    for f in &files {
        assert!(
            std::fs::read(one.join(f)).unwrap() == std::fs::read(two.join(f)).unwrap(),
            "{f} differs between --jobs 1 and --jobs 2"
        );
    }
    let summary = text(one.join("summary.json"));
    assert!(
        summary.contains("\"in/a.toml\""),
        "paths as given: {summary}"
    );

    let zero = occupant().args(["check", "--jobs", "0"]).output().unwrap();
    assert_eq!(zero.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&zero.stderr).contains("at least 1"));
}

/// Regression: an unwritable `$GITHUB_STEP_SUMMARY` gave exit 2 after every
/// report was written, hiding the verdict.
#[test]
fn regress_an_unwritable_step_summary_warns_and_keeps_the_verdict() {
    let dir = scenarios(&[("coarse.toml", paper_named("coarse", "1e-3"))]);
    let unwritable = dir.path().join("no/such/folder/summary.md");
    let result = occupant()
        .args(["check", dir.path().join("in").to_str().unwrap()])
        .args(["--out", dir.path().join("out").to_str().unwrap()])
        .env("GITHUB_STEP_SUMMARY", &unwritable)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(result.status.code(), Some(1), "the verdict: {stderr}");
    assert!(
        stderr.contains("warning: $GITHUB_STEP_SUMMARY")
            && stderr.contains("no/such/folder/summary.md"),
        "{stderr}"
    );
    for report in ["report.md", "report.html", "junit.xml", "summary.json"] {
        assert!(dir.path().join("out").join(report).exists(), "{report}");
    }
}

/// Regression: the step summary linked figures by relative paths, which
/// GitHub cannot show.
#[test]
fn regress_the_step_summary_has_tables_and_failing_channels_not_images() {
    let dir = scenarios(&[
        ("a.toml", paper_named("good", "1e-5")),
        ("c.toml", paper_named("coarse", "1e-3")),
    ]);
    let summary = dir.path().join("step_summary.md");
    let result = occupant()
        .args(["check", dir.path().join("in").to_str().unwrap()])
        .args(["--out", dir.path().join("out").to_str().unwrap()])
        .env("GITHUB_STEP_SUMMARY", &summary)
        .output()
        .unwrap();
    assert_eq!(result.status.code(), Some(1));
    let text = text(summary);
    assert!(
        text.starts_with("## occupant check: FAIL (2 cases: 1 passed, 1 failed, 0 errored)"),
        "{text}"
    );
    assert!(!text.contains("!["), "no image links: {text}");
    assert!(!text.contains(".svg"), "no figures: {text}");
    assert!(
        text.contains("| good |") && text.contains("| coarse |"),
        "{text}"
    );
    assert!(text.contains("### coarse: FAIL"), "{text}");
    assert!(
        !text.contains("### good"),
        "only the cases that did not pass: {text}"
    );
    assert!(
        text.contains("| failing channel |") && text.contains("| theta3_rad | rad |"),
        "{text}"
    );
    assert!(text.contains("- theta3_rad: max |difference|"), "{text}");
}

/// Regression: `occupant check scenarios/ scenarios/paper.toml` failed as a
/// name clash of the file with itself. A file named twice, by its folder
/// and by itself (or by two spellings of its path), is one case.
#[test]
fn regress_a_file_named_by_its_folder_and_by_itself_is_one_case() {
    let short = common::paper_with("t_end_s", "t_end_s = 0.01");
    let dir = scenarios(&[("paper.toml", short)]);
    let folder = dir.path().join("in");
    let file = folder.join("paper.toml");
    let spelled_again = folder.join(".").join("paper.toml");
    let result = check(
        dir.path(),
        &[
            folder.to_str().unwrap(),
            file.to_str().unwrap(),
            spelled_again.to_str().unwrap(),
        ],
    );
    let stdout = String::from_utf8_lossy(&result.stdout);
    // judged (whatever the verdict on this short run), not refused
    assert!(
        matches!(result.status.code(), Some(0 | 1)),
        "{stdout}{}",
        String::from_utf8_lossy(&result.stderr)
    );
    let summary = json(dir.path().join("out/summary.json"));
    assert_eq!(
        summary["cases"].as_array().map(Vec::len),
        Some(1),
        "one case: {summary}"
    );
}
