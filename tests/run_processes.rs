//! `occupant run` as processes meet it: killed part-way, and two at once
//! into one folder. Each test pins an old failure: killed runs left
//! `.analytic.csv.PID.tmp` files (275 MB after 5 s) that no later run
//! removed; two runs of one scenario into one `--out`, started together,
//! left folders mixing both (10 times in 120).

use crate::common;

use common::paper_with;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// The sorted names in a folder.
fn names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

fn temporaries(dir: &Path) -> Vec<String> {
    names(dir)
        .into_iter()
        .filter(|n| n.ends_with(".tmp") || n.ends_with(".old"))
        .collect()
}

/// Every temporary under `dir`, at any depth (whatever the layout of the
/// version that wrote them).
fn temporaries_under(dir: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    let Ok(entries) = std::fs::read_dir(dir) else {
        return found;
    };
    for entry in entries {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        if name.ends_with(".tmp") || name.ends_with(".old") {
            found.push(path.clone());
        }
        if path.is_dir() {
            found.extend(temporaries_under(&path));
        }
    }
    found
}

/// Whether a file under `dir` that the process `pid` is writing has some
/// bytes in it (its temporaries carry its id in their names).
fn written_by(dir: &Path, pid: u32) -> bool {
    let mark = format!(".{pid}.");
    let Ok(entries) = std::fs::read_dir(dir) else {
        return false;
    };
    entries.filter_map(|e| e.ok()).any(|e| {
        let path = e.path();
        if path.is_dir() {
            written_by(&path, pid)
        } else {
            path.to_string_lossy().contains(&mark) && e.metadata().is_ok_and(|m| m.len() > 0)
        }
    })
}

/// `occupant` with SIGINT at its default action, however the tests were
/// started: a shell's background job or a `trap '' INT` starts them with
/// SIGINT ignored, which every child inherits across `exec`, and `kill
/// -INT` then never ended the run. GNU `env --default-signal=INT` resets
/// it before it execs the binary (same process id).
fn interruptible_occupant() -> Command {
    let mut command = Command::new("env");
    command
        .arg("--default-signal=INT")
        .arg(env!("CARGO_BIN_EXE_occupant"));
    command
}

fn start_run(scenario: &Path, out: &Path, solver: &str) -> Child {
    run_command(interruptible_occupant(), scenario, out, solver)
}

fn run_command(mut command: Command, scenario: &Path, out: &Path, solver: &str) -> Child {
    command
        .args([
            "run",
            scenario.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .args(["--solver", solver])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Kills `child` with `signal` once it has written into `out`, and checks
/// the signal ended it with its temporaries left behind.
fn kill_once_writing(mut child: Child, out: &Path, signal: &str) {
    let start = Instant::now();
    while !written_by(out, child.id()) {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "the run never wrote into {}",
            out.display()
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let status = Command::new("kill")
        .args([format!("-{signal}"), child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success(), "kill -{signal}");
    let exit = child.wait().unwrap();
    assert!(!exit.success(), "SIG{signal} ended the run: {exit:?}");
    assert!(
        !temporaries_under(out).is_empty(),
        "the run killed by SIG{signal} left its temporaries"
    );
}

#[test]
fn regress_killed_runs_leave_temporaries_that_the_next_run_removes() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    // long enough to be killed in the middle (5 s of crash, 50 001 rows)
    let long = dir.path().join("long.toml");
    std::fs::write(&long, paper_with("t_end_s", "t_end_s = 5.0")).unwrap();
    for signal in ["KILL", "TERM", "INT"] {
        let child = start_run(&long, &out, "both");
        kill_once_writing(child, &out, signal);
    }

    // the next run into the same --out removes them, and finishes whole
    let short = dir.path().join("short.toml");
    std::fs::write(&short, paper_with("t_end_s", "t_end_s = 0.01")).unwrap();
    let result = start_run(&short, &out, "both").wait_with_output().unwrap();
    assert!(result.status.success(), "{result:?}");
    assert_eq!(
        temporaries_under(&out),
        Vec::<PathBuf>::new(),
        "all removed"
    );
    assert_eq!(
        names(&out.join("paper")),
        [
            ".occupant-output",
            "analytic.csv",
            "comparison.csv",
            "engine.csv",
            "poses.svg",
            "summary.json"
        ]
    );
}

/// Regression: started with SIGINT ignored (a shell's background job, a
/// `trap '' INT`, which every child inherits), the killed-runs test's
/// `kill -INT` never ended its run, which went on to trip a guard. Here the
/// run's parent ignores SIGINT on purpose, whatever this test's own state.
#[test]
fn regress_killed_runs_test_does_not_depend_on_how_it_was_started() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let long = dir.path().join("long.toml");
    std::fs::write(&long, paper_with("t_end_s", "t_end_s = 5.0")).unwrap();
    // sh ignores SIGINT, then execs what start_run would run
    let mut ignoring = Command::new("sh");
    ignoring
        .args([
            "-c",
            "trap '' INT; exec \"$@\"",
            "sh",
            "env",
            "--default-signal=INT",
        ])
        .arg(env!("CARGO_BIN_EXE_occupant"));
    let child = run_command(ignoring, &long, &out, "both");
    kill_once_writing(child, &out, "INT");
}

/// Whether a finished folder is one run's: the solvers in its summary are
/// the CSVs present, with the comparison exactly when both ran, and nothing
/// else.
#[track_caller]
fn assert_consistent(folder: &Path, round: usize) {
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(folder.join("summary.json")).unwrap())
            .unwrap();
    let mut expected = Vec::new();
    for solver in ["analytic", "engine"] {
        if !summary[solver].is_null() {
            expected.push(format!("{solver}.csv"));
        }
    }
    if !summary["comparison"].is_null() {
        expected.push("comparison.csv".to_owned());
    }
    expected.extend([
        ".occupant-output".to_owned(),
        "poses.svg".to_owned(),
        "summary.json".to_owned(),
    ]);
    expected.sort();
    assert_eq!(names(folder), expected, "round {round}: a mixed folder");
    let rows = |f: &str| {
        std::fs::read_to_string(folder.join(f))
            .unwrap()
            .lines()
            .count()
    };
    assert_eq!(rows("analytic.csv"), 101 + 1, "round {round}: a whole CSV");
    if expected.contains(&"engine.csv".to_owned()) {
        assert_eq!(rows("engine.csv"), 101 + 1, "round {round}: a whole CSV");
    }
}

/// Pairs of runs of one scenario into one `--out`, one with both solvers
/// and one with the analytic solver only, each pair started together: every
/// run either wins whole or is refused with a message naming the lock, and
/// every folder is one run's.
#[test]
fn regress_concurrent_runs_into_one_folder_never_mix() {
    const ROUNDS: usize = 120;
    const AT_ONCE: usize = 4;
    let dir = tempfile::tempdir().unwrap();
    let short = dir.path().join("short.toml");
    std::fs::write(&short, paper_with("t_end_s", "t_end_s = 0.01")).unwrap();
    // The analytic run is much quicker: started after a delay spread over
    // the length of a run with both solvers, some pairs finish together,
    // which is when the old one-file-at-a-time renames mixed the folders.
    let timed = Instant::now();
    let warm_up = start_run(&short, &dir.path().join("warm-up"), "both");
    assert!(warm_up.wait_with_output().unwrap().status.success());
    let both_s = timed.elapsed().as_secs_f64();
    let mut refused = 0;
    for batch in (0..ROUNDS).collect::<Vec<_>>().chunks(AT_ONCE) {
        let pairs: Vec<(PathBuf, [Child; 2])> = batch
            .iter()
            .map(|round| {
                let out = dir.path().join(format!("o{round}"));
                let both = start_run(&short, &out, "both");
                let delay = both_s * (round % 12) as f64 / 12.0;
                std::thread::sleep(Duration::from_secs_f64(delay));
                let analytic = start_run(&short, &out, "analytic");
                (out, [both, analytic])
            })
            .collect();
        for ((out, pair), round) in pairs.into_iter().zip(batch) {
            let mut won = 0;
            for child in pair {
                let result = child.wait_with_output().unwrap();
                let stderr = String::from_utf8_lossy(&result.stderr);
                match result.status.code() {
                    Some(0) => won += 1,
                    Some(2) => {
                        assert!(
                            stderr.contains("another occupant process is writing it now")
                                && stderr.contains(".paper.lock"),
                            "round {round}: refused with a clear message: {stderr}"
                        );
                        refused += 1;
                    }
                    other => panic!("round {round}: exit {other:?}: {stderr}"),
                }
            }
            assert!(won >= 1, "round {round}: one run wins");
            assert_consistent(&out.join("paper"), *round);
            assert_eq!(
                temporaries(&out),
                Vec::<String>::new(),
                "round {round}: no temporary left"
            );
        }
    }
    eprintln!("{refused} of {} runs were refused", 2 * ROUNDS);
}
