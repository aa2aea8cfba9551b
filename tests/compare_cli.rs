//! `occupant compare` through the real binary, in temporary directories:
//! the exit-code contract (0 within tolerance, 1 out of tolerance, 2
//! error), what the reports hold, and one regression test per bug fixed
//! in the comparison gate, headed by what it pins.

use crate::lab_fixtures;

use assert_cmd::Command;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

fn occupant() -> Command {
    Command::cargo_bin("occupant").expect("binary is built")
}

fn text(path: PathBuf) -> String {
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn compare(dir: &Path, reference: &Path, candidate: &Path, extra: &[&str]) -> std::process::Output {
    occupant()
        .arg("compare")
        .args([reference.to_str().unwrap(), candidate.to_str().unwrap()])
        .args(["--out", dir.join("cmp").to_str().unwrap()])
        .args(extra)
        .env_remove("GITHUB_STEP_SUMMARY")
        .output()
        .unwrap()
}

fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// A CSV of `t_s` (k / rate) and the named columns, each `f(k)`.
fn write_csv(
    dir: &Path,
    file: &str,
    names: &[&str],
    rows: usize,
    rate_hz: f64,
    f: impl Fn(usize, usize) -> String,
) -> PathBuf {
    let mut s = format!("t_s,{}\n", names.join(","));
    for k in 0..rows {
        s.push_str(&(k as f64 / rate_hz).to_string());
        for i in 0..names.len() {
            s.push(',');
            s.push_str(&f(k, i));
        }
        s.push('\n');
    }
    let path = dir.join(file);
    std::fs::write(&path, s).unwrap();
    path
}

fn sine(dir: &Path, file: &str, rows: usize) -> PathBuf {
    write_csv(dir, file, &["a"], rows, 1e4, |k, _| {
        (k as f64 * 0.01).sin().to_string()
    })
}

/// Writes the analytic and engine histories of the paper run into `dir`.
fn paper_histories(dir: &Path) -> (PathBuf, PathBuf) {
    occupant()
        .args(["run", "--out", dir.join("run").to_str().unwrap()])
        .assert()
        .success();
    (
        dir.join("run/paper/analytic.csv"),
        dir.join("run/paper/engine.csv"),
    )
}

#[test]
fn compare_two_histories_within_and_out_of_tolerance() {
    let dir = tempfile::tempdir().unwrap();
    let (a, e) = paper_histories(dir.path());
    let ok = compare(
        dir.path(),
        &a,
        &e,
        &["--channel", "theta2_rad", "--channel", "x1_m"],
    );
    assert_eq!(ok.status.code(), Some(0), "{}{}", stdout(&ok), stderr(&ok));
    assert!(dir.path().join("cmp/report.html").exists());
    assert!(dir.path().join("cmp/compare/theta2_rad.svg").exists());
    let junit = text(dir.path().join("cmp/junit.xml"));
    assert_eq!(junit.matches("<testcase ").count(), 2);

    // the same with a tolerance no engine meets: exit 1, naming the channel
    let strict = compare(
        dir.path(),
        &a,
        &e,
        &["--channel", "theta2_rad", "--max-abs", "theta2_rad=1e-9"],
    );
    assert_eq!(strict.status.code(), Some(1), "{}", stdout(&strict));
    assert!(
        stdout(&strict).contains("theta2_rad: max |difference|"),
        "{}",
        stdout(&strict)
    );
    // the earlier comparison's x1_m figure is gone: the report lists this
    // comparison's figures only
    assert!(!dir.path().join("cmp/compare/x1_m.svg").exists());

    // every column of the two histories: energy_j is not rated, as in check
    let all = compare(dir.path(), &a, &e, &["--max-rel-to-peak", "1"]);
    let summary: serde_json::Value =
        serde_json::from_str(&text(dir.path().join("cmp/summary.json"))).unwrap();
    let channels = summary["cases"][0]["channels"].as_array().unwrap();
    assert_eq!(
        channels.len(),
        occupant::history::Channel::ALL.len(),
        "{}",
        stdout(&all)
    );
    for c in channels {
        assert_eq!(
            c["iso18571"].is_null(),
            c["channel"] == "energy_j",
            "{}",
            c["channel"]
        );
    }
}

#[test]
fn compare_resamples_the_candidate_onto_the_reference_times() {
    // A candidate on a coarser grid of the same smooth curve compares well.
    let dir = tempfile::tempdir().unwrap();
    let curve = |k: usize| (20.0 * k as f64 * 1e-4).sin().to_string();
    let reference = write_csv(dir.path(), "r.csv", &["y"], 1501, 1e4, |k, _| curve(k));
    let candidate = write_csv(dir.path(), "c.csv", &["y"], 301, 2e3, |k, _| curve(5 * k));
    let result = compare(
        dir.path(),
        &reference,
        &candidate,
        &["--max-rel-to-peak", "1e-3"],
    );
    assert_eq!(result.status.code(), Some(0), "{}", stdout(&result));
    let summary: serde_json::Value =
        serde_json::from_str(&text(dir.path().join("cmp/summary.json"))).unwrap();
    let y = &summary["cases"][0]["channels"][0];
    assert_eq!(y["channel"], "y");
    // linear interpolation over 5 samples of sin(20 t): error ≤ h²/8·max|y''| = 5e-4
    assert!(y["max_abs_diff"].as_f64().unwrap() < 5.1e-4, "{y}");
}

#[test]
fn compare_refuses_bad_files_with_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("good.csv");
    std::fs::write(&good, "t_s,y\n0,1\n0.1,2\n0.2,3\n").unwrap();
    for (content, needle) in [
        (
            "t_s,y\n0,1\n0.1,2\n0.1,3\n",
            "row 4: t_s = 0.1 does not increase",
        ),
        ("time,y\n0,1\n0.1,2\n", "no `t_s` column"),
        (
            "t_s,y\n0,1\n0.1,abc\n",
            "row 3, column `y`: \"abc\" is not a number",
        ),
    ] {
        let bad = dir.path().join("bad.csv");
        std::fs::write(&bad, content).unwrap();
        let result = compare(dir.path(), &good, &bad, &[]);
        assert_eq!(result.status.code(), Some(2), "{}", stderr(&result));
        assert!(
            stderr(&result).contains("bad.csv") && stderr(&result).contains(needle),
            "{needle}: {}",
            stderr(&result)
        );
    }
    let result = compare(dir.path(), &good, &good, &["--channel", "z"]);
    assert_eq!(result.status.code(), Some(2));
    assert!(
        stderr(&result).contains("no channel `z` in the header (it has: y)"),
        "{}",
        stderr(&result)
    );
    let result = compare(dir.path(), &good, &good, &["--max-abs", "y"]);
    assert_eq!(
        result.status.code(),
        Some(2),
        "a malformed flag is a usage error"
    );
}

/// Item 1 and 2: one reader for every tool; non-finite values, repeated
/// or empty names and ragged rows are errors naming the file, the row and
/// the column. Before: `compare` passed NaN through as a NaN rating (exit
/// 1), a repeated column silently took the last, an empty name was a
/// channel `""`; `filter` spread one NaN over 200 rows.
#[test]
fn regress_every_tool_refuses_bad_values_and_headers_with_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let good = sine(dir.path(), "good.csv", 200);
    let cases: [(&str, &str); 8] = [
        (
            "t_s,a\n0,1\n0.0001,nan\n0.0002,1\n",
            "row 3, column `a`: \"nan\" is not finite",
        ),
        (
            "t_s,a\n0,1\n0.0001,inf\n0.0002,1\n",
            "row 3, column `a`: \"inf\" is not finite",
        ),
        (
            "t_s,a\n0,1\n0.0001,1e400\n0.0002,1\n",
            "row 3, column `a`: \"1e400\" overflows",
        ),
        (
            "t_s,a,a\n0,1,2\n0.0001,1,2\n",
            "header, column 3: the name `a` is also column 2",
        ),
        (
            "t_s,,a\n0,1,2\n0.0001,1,2\n",
            "header, column 2: the column name is empty",
        ),
        (
            "t_s,a\n0,1\n0.0001,1,3\n",
            "row 3 has 3 fields, the header has 2",
        ),
        (
            "t_s,a\n0,1\n0.0001\n",
            "row 3 has 1 fields, the header has 2",
        ),
        ("t_s,a\n0,1\n0.0001,1\n0.0002,\u{0}\n", "is NUL"),
    ];
    for (content, needle) in cases {
        let bad = dir.path().join("bad.csv");
        std::fs::write(&bad, content).unwrap();
        let out = dir.path().join("filtered.csv");
        let b = bad.to_str().unwrap();
        let runs = [
            compare(dir.path(), &good, &bad, &["--channel", "a"]),
            occupant()
                .args(["hic", b, "--channel", "a", "--cfc", "none"])
                .output()
                .unwrap(),
            occupant()
                .args(["filter", b, "--cfc", "60", "--channel", "a"])
                .args(["-o", out.to_str().unwrap()])
                .output()
                .unwrap(),
        ];
        for (tool, run) in ["compare", "hic", "filter"].iter().zip(&runs) {
            let e = stderr(run);
            assert_eq!(run.status.code(), Some(2), "{tool} {content:?}: {e}");
            assert!(
                e.contains(&format!("{b}: ")) && e.contains(needle),
                "{tool} {content:?}: {e}"
            );
        }
        assert!(!out.exists(), "filter writes nothing on an error");
        assert!(!dir.path().join("cmp").exists(), "compare writes nothing");
    }
}

/// Item 1: the size of the input is bounded. Before: `occupant hic
/// /dev/zero` grew memory until it aborted (exit 134).
#[test]
fn regress_endless_or_huge_inputs_fail_fast() {
    let dir = tempfile::tempdir().unwrap();
    let good = sine(dir.path(), "good.csv", 200);
    let started = Instant::now();
    let zero = Path::new("/dev/zero");
    let runs = [
        occupant()
            .args(["hic", "/dev/zero", "--channel", "a"])
            .output()
            .unwrap(),
        compare(dir.path(), zero, &good, &[]),
    ];
    for run in &runs {
        assert_eq!(run.status.code(), Some(2), "{}", stderr(run));
        // a device is refused for what it is, before a byte is read
        assert!(
            stderr(run)
                .contains("/dev/zero: cannot read: it is a character device, not a regular file"),
            "{}",
            stderr(run)
        );
    }
    // a file past the bound is refused by its size, before it is read (a
    // sparse file: no disk space used)
    let big = dir.path().join("big.csv");
    std::fs::File::create(&big)
        .unwrap()
        .set_len(occupant::io::MAX_CSV_BYTES + 1)
        .unwrap();
    let run = compare(dir.path(), &good, &big, &[]);
    assert_eq!(run.status.code(), Some(2));
    assert!(
        stderr(&run).contains("larger than the 67108864 bytes a history may have"),
        "{}",
        stderr(&run)
    );
    assert!(
        started.elapsed() < Duration::from_secs(10),
        "fails fast: {:?}",
        started.elapsed()
    );
}

/// Item 1: a FIFO that never ends stops at the bound, having held no more
/// than the bound in memory. Since issue 19 it stops before: a FIFO is not
/// a regular file, and is refused when opened (without blocking).
#[cfg(unix)]
#[test]
fn regress_a_fifo_that_never_ends_stops_at_the_bound() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("endless.csv");
    let made = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .expect("mkfifo runs");
    assert!(made.success());
    // A writer that never blocks the test: it opens the FIFO only once a
    // reader is there (a non-blocking open fails with ENXIO until then),
    // and gives up when the run is over, so a writer scheduled late cannot
    // wait for a reader that has come and gone.
    let done = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let writer = {
        let (fifo, done) = (fifo.clone(), done.clone());
        std::thread::spawn(move || {
            use std::io::Write;
            use std::os::unix::fs::OpenOptionsExt as _;
            use std::sync::atomic::Ordering;
            let mut f = loop {
                match std::fs::OpenOptions::new()
                    .write(true)
                    .custom_flags(rustix::fs::OFlags::NONBLOCK.bits() as i32)
                    .open(&fifo)
                {
                    Ok(f) => break f,
                    Err(_) if done.load(Ordering::SeqCst) => return,
                    Err(_) => std::thread::sleep(Duration::from_millis(1)),
                }
            };
            // a header that never ends, until the reader hangs up or the
            // pipe is full
            let chunk = vec![b'x'; 1 << 20];
            while f.write_all(&chunk).is_ok() {}
        })
    };
    let run = occupant()
        .args(["hic", fifo.to_str().unwrap(), "--channel", "a"])
        .timeout(Duration::from_secs(60))
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(2), "{}", stderr(&run));
    assert!(
        stderr(&run).contains("it is a FIFO (named pipe), not a regular file"),
        "{}",
        stderr(&run)
    );
    done.store(true, std::sync::atomic::Ordering::SeqCst);
    writer.join().unwrap();
}

/// Item 3: the candidate must cover the reference's span. Before: a
/// candidate half as long passed, compared over its half only, silently.
#[test]
fn regress_a_partial_candidate_fails_unless_allowed() {
    let dir = tempfile::tempdir().unwrap();
    let reference = sine(dir.path(), "r.csv", 200);
    let half = sine(dir.path(), "c.csv", 100);
    let run = compare(dir.path(), &reference, &half, &[]);
    assert_eq!(
        run.status.code(),
        Some(1),
        "{}{}",
        stdout(&run),
        stderr(&run)
    );
    assert!(
        stdout(&run).contains(
            "coverage: the candidate spans 0–0.0099 s, the reference 0–0.0199 s: compared over 0–0.0099 s only"
        ),
        "{}",
        stdout(&run)
    );
    let summary: serde_json::Value =
        serde_json::from_str(&text(dir.path().join("cmp/summary.json"))).unwrap();
    let coverage = &summary["cases"][0]["coverage"];
    assert_eq!(coverage["reference_s"], serde_json::json!([0.0, 0.0199]));
    assert_eq!(coverage["compared_s"], serde_json::json!([0.0, 0.0099]));
    assert_eq!(summary["pass"], false);
    let md = text(dir.path().join("cmp/report.md"));
    assert!(
        md.contains("Compared span: 0–0.0099 s of the reference's 0–0.0199 s"),
        "{md}"
    );

    let allowed = compare(dir.path(), &reference, &half, &["--allow-partial"]);
    assert_eq!(allowed.status.code(), Some(0), "{}", stdout(&allowed));
    assert!(
        stderr(&allowed).contains("note: coverage (partial span allowed)"),
        "{}",
        stderr(&allowed)
    );
    // the same span complete: no message, the span in the report
    let full = compare(dir.path(), &reference, &reference, &[]);
    assert_eq!(full.status.code(), Some(0));
    let md = text(dir.path().join("cmp/report.md"));
    assert!(md.contains("0–0.0199 s): complete."), "{md}");
}

/// Regression: a partial span failed the comparison (exit 1, "FAIL" in
/// `report.md`) while `junit.xml` counted no failure, so a CI that reads
/// JUnit showed the gate green.
#[test]
fn regress_a_partial_span_fails_in_junit_too() {
    let dir = tempfile::tempdir().unwrap();
    let reference = sine(dir.path(), "r.csv", 200);
    let half = sine(dir.path(), "c.csv", 100);
    let run = compare(dir.path(), &reference, &half, &[]);
    assert_eq!(run.status.code(), Some(1), "{}", stderr(&run));
    let xml = text(dir.path().join("cmp/junit.xml"));
    let doc = roxmltree::Document::parse(&xml).unwrap();
    let root = doc.root_element();
    assert_eq!(root.attribute("failures"), Some("1"), "{xml}");
    let coverage = doc
        .descendants()
        .find(|n| n.has_tag_name("testcase") && n.attribute("name") == Some("coverage"))
        .expect("a test case for the span compared");
    let failure = coverage
        .children()
        .find(|n| n.has_tag_name("failure"))
        .unwrap();
    assert!(
        failure
            .attribute("message")
            .unwrap()
            .contains("compared over 0–0.0099 s only"),
        "{xml}"
    );
    // allowed: the span's test case passes; complete: it has none
    let run = compare(dir.path(), &reference, &half, &["--allow-partial"]);
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    let xml = text(dir.path().join("cmp/junit.xml"));
    assert!(xml.contains("name=\"coverage\"/>"), "{xml}");
    assert!(xml.contains("failures=\"0\" errors=\"0\">"), "{xml}");
    let run = compare(dir.path(), &reference, &reference, &[]);
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    let xml = text(dir.path().join("cmp/junit.xml"));
    assert!(!xml.contains("coverage"), "{xml}");
}

/// Item 4: a zero reference is judged honestly. Before: a reference zero
/// throughout had a relative error of 0, whatever the candidate.
#[test]
fn regress_a_zero_reference_needs_an_absolute_bound() {
    let dir = tempfile::tempdir().unwrap();
    let zero = write_csv(dir.path(), "z.csv", &["a"], 200, 1e4, |_, _| "0".into());
    let small = write_csv(dir.path(), "s.csv", &["a"], 200, 1e4, |_, _| "1e-9".into());
    let run = compare(dir.path(), &zero, &small, &[]);
    assert_eq!(run.status.code(), Some(1), "{}", stdout(&run));
    assert!(
        stdout(&run).contains("a: the reference is zero throughout")
            && stdout(&run).contains("--max-abs a=VALUE"),
        "{}",
        stdout(&run)
    );
    // zero in both: identical, a pass
    let both = compare(dir.path(), &zero, &zero, &[]);
    assert_eq!(both.status.code(), Some(0), "{}", stdout(&both));
    // an absolute bound judges the difference (the rating still sees a
    // zero reference, so it is lowered here)
    let bounded = compare(
        dir.path(),
        &zero,
        &small,
        &["--max-abs", "a=1e-6", "--iso18571-min", "0"],
    );
    assert_eq!(bounded.status.code(), Some(0), "{}", stdout(&bounded));
}

/// Item 5: compare and check rate the same channels. Before: compare rated
/// energy_j (a drift of 0.02 J in 1000 J failed with a slope score of 0),
/// check did not.
#[test]
fn regress_compare_does_not_rate_the_energy_either() {
    let dir = tempfile::tempdir().unwrap();
    let reference = write_csv(dir.path(), "r.csv", &["energy_j"], 200, 1e4, |_, _| {
        "1000".into()
    });
    let drift = write_csv(dir.path(), "c.csv", &["energy_j"], 200, 1e4, |k, _| {
        (1000.0 - k as f64 * 1e-4).to_string()
    });
    let run = compare(dir.path(), &reference, &drift, &[]);
    assert_eq!(run.status.code(), Some(0), "{}", stdout(&run));
    let summary: serde_json::Value =
        serde_json::from_str(&text(dir.path().join("cmp/summary.json"))).unwrap();
    assert!(summary["cases"][0]["channels"][0]["iso18571"].is_null());
}

/// Item 6: flags that contradict the files or themselves are errors.
/// Before: each of these passed, exit 0.
#[test]
fn regress_unknown_or_repeated_flags_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let good = write_csv(dir.path(), "g.csv", &["a", "b"], 200, 1e4, |k, i| {
        ((k + i) as f64 * 0.01).sin().to_string()
    });
    for (flags, needle) in [
        (
            &["--max-abs", "zz=1"][..],
            "--max-abs zz=…: `zz` is not a compared channel (compared: a, b)",
        ),
        (
            &["--channel", "a", "--max-abs", "b=1"][..],
            "`b` is not a compared channel (compared: a)",
        ),
        (
            &["--max-abs", "a=1", "--max-abs", "a=2"][..],
            "--max-abs a=… is given twice",
        ),
        (
            &["--channel", "a", "--channel", "a"][..],
            "--channel a is given twice",
        ),
    ] {
        let run = compare(dir.path(), &good, &good, flags);
        assert_eq!(run.status.code(), Some(2), "{flags:?}");
        assert!(stderr(&run).contains(needle), "{flags:?}: {}", stderr(&run));
        assert!(!dir.path().join("cmp").exists(), "nothing written");
    }
}

/// Item 8: channel names cannot write outside --out. Before: a header
/// `t_s,../../../escaped` wrote `escaped.svg` three folders up.
#[test]
fn regress_hostile_channel_names_stay_inside_the_output_folder() {
    let dir = tempfile::tempdir().unwrap();
    let long = "y".repeat(300);
    let names = [
        "../../../escaped",
        "/abs",
        "a|b",
        "a/b",
        "|||",
        long.as_str(),
        "plain",
    ];
    let file = write_csv(dir.path(), "h.csv", &names, 200, 1e4, |k, i| {
        ((k + i) as f64 * 0.01).sin().to_string()
    });
    // --out three folders deep, so ../../../ would land inside the temp dir
    let out = dir.path().join("x/y/z");
    let run = occupant()
        .args(["compare", file.to_str().unwrap(), file.to_str().unwrap()])
        .args(["--out", out.to_str().unwrap()])
        .env_remove("GITHUB_STEP_SUMMARY")
        .output()
        .unwrap();
    assert_eq!(
        run.status.code(),
        Some(0),
        "{}{}",
        stdout(&run),
        stderr(&run)
    );
    // every file written is under --out
    fn files(dir: &Path, found: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap().flatten() {
            if e.path().is_dir() {
                files(&e.path(), found);
            } else {
                found.push(e.path());
            }
        }
    }
    let mut all = Vec::new();
    files(dir.path(), &mut all);
    for f in &all {
        assert!(
            f.starts_with(&out) || *f == file,
            "{} is outside --out",
            f.display()
        );
    }
    let figures: Vec<String> = std::fs::read_dir(out.join("compare"))
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n != ".occupant-output")
        .collect();
    assert_eq!(figures.len(), names.len(), "one figure each: {figures:?}");
    assert!(figures.contains(&"plain.svg".to_owned()));
    assert!(
        figures.iter().any(|f| f.starts_with("escaped-")),
        "{figures:?}"
    );
    assert!(figures.iter().all(|f| f.len() < 100), "{figures:?}");
    // the report links the figures it has
    let md = text(out.join("report.md"));
    for f in &figures {
        assert!(md.contains(&format!("(compare/{f})")), "{f}: {md}");
    }
}

/// Regression: the datasets' names (their paths) went into `report.md`
/// as they were, so a file named with markup, code or a link showed as
/// markup (raw HTML on a page that renders Markdown). Read back by a
/// CommonMark parser, the report now holds the names as text, and
/// `report.html` holds them escaped.
#[test]
fn regress_dataset_names_are_markdown_escaped_in_report_md() {
    use pulldown_cmark::{Event, Options, Parser, Tag, TagEnd};
    let dir = tempfile::tempdir().unwrap();
    let hostile = "<script>alert(1)<b> `a` *b* _c_ [l](u) ~~s~~ | &amp;\n# h";
    let reference = sine(dir.path(), &format!("ref {hostile}.csv"), 200);
    let candidate = sine(dir.path(), &format!("    > cand {hostile}.csv"), 200);
    let run = compare(dir.path(), &reference, &candidate, &[]);
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    let md = text(dir.path().join("cmp/report.md"));
    let options = Options::ENABLE_TABLES | Options::ENABLE_STRIKETHROUGH | Options::ENABLE_GFM;
    let mut paragraphs = Vec::new();
    let mut current = String::new();
    for event in Parser::new_ext(&md, options) {
        match event {
            Event::Start(Tag::Paragraph | Tag::Heading { .. } | Tag::TableCell | Tag::Item) => {
                current.clear()
            }
            Event::End(TagEnd::Paragraph) => paragraphs.push(current.clone()),
            Event::Text(t) => current.push_str(&t),
            Event::Html(h) | Event::InlineHtml(h) => panic!("HTML from a name: {h}\n{md}"),
            Event::Code(c) => panic!("code from a name: {c}\n{md}"),
            Event::Start(
                t @ (Tag::Emphasis
                | Tag::Strong
                | Tag::Strikethrough
                | Tag::Link { .. }
                | Tag::BlockQuote(_)
                | Tag::CodeBlock(_)),
            ) => panic!("{t:?} from a name\n{md}"),
            _ => {}
        }
    }
    let shown = |p: &Path| p.display().to_string().replace('\n', " ");
    let (r, c) = (shown(&reference), shown(&candidate));
    let expected = format!("{c} against {r}; source: {c} against {r}");
    assert!(
        paragraphs.contains(&expected),
        "{expected:?} not in {paragraphs:#?}"
    );
    let html = text(dir.path().join("cmp/report.html"));
    assert!(!html.contains("<script>alert"), "the name's script is text");
    assert!(html.contains("&gt; cand &lt;script&gt;alert(1)&lt;b&gt; `a`"));
}

/// Item 9: everything is checked before anything is written. Before:
/// `--channel b` missing from the candidate exited 2 and left `a.svg`.
#[test]
fn regress_an_error_leaves_nothing_written() {
    let dir = tempfile::tempdir().unwrap();
    let both = write_csv(dir.path(), "r.csv", &["a", "b"], 200, 1e4, |k, _| {
        (k as f64).to_string()
    });
    let only_a = write_csv(dir.path(), "c.csv", &["a"], 200, 1e4, |k, _| {
        (k as f64).to_string()
    });
    let run = compare(
        dir.path(),
        &both,
        &only_a,
        &["--channel", "a", "--channel", "b"],
    );
    assert_eq!(run.status.code(), Some(2));
    assert!(
        stderr(&run).contains("c.csv: no channel `b`"),
        "{}",
        stderr(&run)
    );
    assert!(!dir.path().join("cmp").exists(), "nothing written");
}

/// Item 10: compare's reports are titled for compare. Before: "occupant
/// check", in the report, the HTML and the JUnit suite.
#[test]
fn regress_the_reports_are_titled_occupant_compare() {
    let dir = tempfile::tempdir().unwrap();
    let file = sine(dir.path(), "r.csv", 200);
    let step = dir.path().join("step.md");
    let run = occupant()
        .args(["compare", file.to_str().unwrap(), file.to_str().unwrap()])
        .args(["--out", dir.path().join("cmp").to_str().unwrap()])
        .env("GITHUB_STEP_SUMMARY", &step)
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(0));
    let out = dir.path().join("cmp");
    assert!(text(out.join("report.md")).starts_with("# occupant compare: pass"));
    let html = text(out.join("report.html"));
    assert!(
        html.contains("<title>occupant compare</title>")
            && html.contains("<h1>occupant compare: pass"),
        "{html}"
    );
    assert!(text(out.join("junit.xml")).contains("<testsuites name=\"occupant compare\""));
    assert!(text(step).starts_with("## occupant compare: pass"));
    for f in ["report.md", "report.html", "junit.xml"] {
        assert!(!text(out.join(f)).contains("occupant check"), "{f}");
    }
}

/// Item 12: the rating's memory is bounded. Before: two 2001-row CSVs
/// spanning 20 s at 100 Hz asked for 64 GB and died.
#[test]
fn regress_a_long_span_is_refused_not_an_abort() {
    let dir = tempfile::tempdir().unwrap();
    let file = write_csv(dir.path(), "long.csv", &["a"], 2001, 100.0, |k, _| {
        (k as f64 * 0.01).sin().to_string()
    });
    let started = Instant::now();
    let run = compare(dir.path(), &file, &file, &[]);
    assert_eq!(run.status.code(), Some(2), "{}", stderr(&run));
    assert!(
        stderr(&run).contains(
            "the ISO/TS 18571 rating resamples to 10 kHz: 20 s gives 200001 samples, more than the 30001 (3 s)"
        ),
        "{}",
        stderr(&run)
    );
    assert!(started.elapsed() < Duration::from_secs(10));
    // 3 s is rated, in bounded memory and time
    let file = write_csv(dir.path(), "three.csv", &["a"], 301, 100.0, |k, _| {
        (k as f64 * 0.05).sin().to_string()
    });
    let run = compare(dir.path(), &file, &file, &[]);
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
}

/// Values whose differences overflow are refused rather than rated NaN.
#[test]
fn regress_values_that_overflow_when_subtracted_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let plus = write_csv(dir.path(), "p.csv", &["a"], 200, 1e4, |_, _| "1e308".into());
    let minus = write_csv(dir.path(), "m.csv", &["a"], 200, 1e4, |_, _| {
        "-1e308".into()
    });
    let run = compare(dir.path(), &plus, &minus, &[]);
    assert_eq!(run.status.code(), Some(2), "{}", stdout(&run));
    assert!(
        stderr(&run).contains("column `a`: values up to 1e308 overflow"),
        "{}",
        stderr(&run)
    );
}

#[test]
fn compare_help_states_the_exit_codes() {
    let out = occupant().args(["compare", "--help"]).output().unwrap();
    let help = stdout(&out);
    assert!(
        help.contains("Exit status: 0 every channel within tolerance, 1 some channel")
            && help.contains("2 error")
            && help.contains("--allow-partial"),
        "{help}"
    );
}

// ---- issue 21: the user's own data ----

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&text(dir.join("cmp/summary.json"))).unwrap()
}

fn compared_channels(dir: &Path) -> Vec<(String, String)> {
    summary(dir)["cases"][0]["channels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            (
                c["channel"].as_str().unwrap().to_owned(),
                c["unit"].as_str().unwrap().to_owned(),
            )
        })
        .collect()
}

#[test]
fn regress_compare_datasets_without_channel_compares_the_channels_both_hold() {
    let dir = tempfile::tempdir().unwrap();
    let lab01 = lab_fixtures::copy("LAB01", dir.path());
    let lab02 = lab_fixtures::copy("LAB02", dir.path());
    let o = compare(dir.path(), &lab01, &lab02, &[]);
    // the head channels differ by 1 g: out of the default relative bound
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    // LAB01's neck and head Y channels are not in LAB02; the time channel
    // (dimension TI) is no data
    let names: Vec<String> = compared_channels(dir.path())
        .into_iter()
        .map(|c| c.0)
        .collect();
    assert_eq!(
        names,
        [
            "11HEAD0000H3ACXP",
            "11CHST0000H3DSXC",
            "11HEAD0000H3ACZP",
            "11HEAD0000H3ACRA"
        ]
    );
}

#[test]
fn regress_max_abs_tolerance_in_the_reference_channels_unit() {
    let dir = tempfile::tempdir().unwrap();
    let lab01 = lab_fixtures::copy("LAB01", dir.path());
    let lab02 = lab_fixtures::copy("LAB02", dir.path());
    let code = "11HEAD0000H3ACXP";
    // LAB02's head X is LAB01's + 1 g: max |difference| 1 g
    for (bound, expected) in [
        ("2", Some(0)),
        ("0.5", Some(1)),
        ("2g", Some(0)),
        ("19.6m/s**2", Some(0)),
        ("9m/s**2", Some(1)),
        ("2mm", Some(2)),
        ("2furlong", Some(2)),
    ] {
        let o = compare(
            dir.path(),
            &lab01,
            &lab02,
            &["--channel", code, "--max-abs", &format!("{code}={bound}")],
        );
        assert_eq!(o.status.code(), expected, "={bound}: {}", stderr(&o));
        if expected == Some(2) {
            assert!(stderr(&o).contains(bound), "={bound}: {}", stderr(&o));
            continue;
        }
        let s = summary(dir.path());
        let ch = &s["cases"][0]["channels"][0];
        assert_eq!(ch["unit"], "g", "={bound}: the file's unit is reported");
        assert!(
            (ch["max_abs_diff"].as_f64().unwrap() - 1.0).abs() < 1e-9,
            "={bound}: the difference in g: {}",
            ch["max_abs_diff"]
        );
        let tolerance = ch["tolerance"].as_f64().unwrap();
        let in_g = match bound {
            "19.6m/s**2" => 19.6 / 9.80665,
            "9m/s**2" => 9.0 / 9.80665,
            b => b.trim_end_matches('g').parse().unwrap(),
        };
        assert!((tolerance - in_g).abs() < 1e-12, "={bound}: {tolerance}");
        if expected == Some(1) {
            assert!(
                stdout(&o).contains(" g > tolerance 9.2e-1")
                    || stdout(&o).contains(" g > tolerance 5.0e-1"),
                "the verdict in g: {}",
                stdout(&o)
            );
        }
        let md = text(dir.path().join("cmp/report.md"));
        assert!(md.contains(&format!("| {code} | g |")), "{md}");
        let svg = text(dir.path().join(format!("cmp/compare/{code}.svg")));
        assert!(svg.contains(&format!("{code} [g]")), "the figure's label");
    }
}

#[test]
fn regress_j211_sign_of_own_export_candidate_negated() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    occupant()
        .args([
            "run",
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("scenarios/paper_impact.toml")
                .to_str()
                .unwrap(),
        ])
        .args([
            "--out",
            out.to_str().unwrap(),
            "--iso-mme",
            "--solver",
            "engine",
        ])
        .assert()
        .success();
    let folder = out.join("paper_impact");
    let csv = folder.join("engine.csv");
    let ds = folder.join("iso-mme/engine");
    // the export's θ3 is −theta3_rad (J211: rotations about +Y, the
    // occupant's right): negated, it is the CSV's to the digits written
    let o = compare(
        dir.path(),
        &csv,
        &ds,
        &["--channel", "theta3_rad=-11HEAD000000ANY0"],
    );
    assert_eq!(o.status.code(), Some(0), "{}{}", stdout(&o), stderr(&o));
    let case = &summary(dir.path())["cases"][0];
    assert!(
        case["source"]
            .as_str()
            .unwrap()
            .ends_with("; candidate negated: 11HEAD000000ANY0 (as theta3_rad)"),
        "the reports say so: {}",
        case["source"]
    );
    let ch = &case["channels"][0];
    let rating = ch["iso18571"]["overall"].as_f64().unwrap();
    assert!(rating > 1.0 - 1e-12, "identical curves rate 1: {rating}");
    assert!(ch["max_abs_diff"].as_f64().unwrap() <= 1e-12, "{ch}");
    // unnegated it fails, as the issue found
    let o = compare(
        dir.path(),
        &csv,
        &ds,
        &["--channel", "theta3_rad=11HEAD000000ANY0"],
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    // the channel reference's table says which channels change sign
    let channels = text(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/reference/channels.md"));
    assert!(
        channels.contains("theta3_rad=-11HEAD000000ANY0"),
        "docs/reference/channels.md shows the negated comparison"
    );
}

#[test]
fn regress_compare_help_says_it_takes_datasets() {
    let o = occupant().args(["compare", "--help"]).output().unwrap();
    let help = stdout(&o);
    assert!(help.contains("ISO-MME dataset"), "{help}");
    assert!(
        help.contains("=-CAND_NAME") && help.contains("=2g"),
        "{help}"
    );
}

/// Before: without `--channel`, the names both files hold were read as
/// `--channel` values, so a column named `p=q` in two identical files
/// compared the reference's `p` against the candidate's `q` (exit 1 on
/// identical files), and one named `=x` was looked for as a channel ``.
/// A name from a file is a name: each is compared with itself.
#[test]
fn regress_default_channels_named_with_an_equals_sign_are_names() {
    let dir = tempfile::tempdir().unwrap();
    let names = ["p", "q", "p=q", "=x", "r=-p"];
    let f = |k: usize, i: usize| ((i + 1) as f64 * (k as f64 * 0.01).sin()).to_string();
    let r = write_csv(dir.path(), "r.csv", &names, 400, 1e4, f);
    let c = write_csv(dir.path(), "c.csv", &names, 400, 1e4, f);
    let o = compare(dir.path(), &r, &c, &[]);
    assert_eq!(o.status.code(), Some(0), "{}{}", stdout(&o), stderr(&o));
    let summary: serde_json::Value =
        serde_json::from_str(&text(dir.path().join("cmp/summary.json"))).unwrap();
    let compared: Vec<&str> = summary["cases"][0]["channels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["channel"].as_str().unwrap())
        .collect();
    assert_eq!(compared, names);
    for c in summary["cases"][0]["channels"].as_array().unwrap() {
        // each against itself: rounding of the resampling only (p against
        // q would differ by all of p's peak)
        assert!(
            c["max_abs_diff_rel_to_peak"].as_f64().unwrap() < 1e-12,
            "{c}"
        );
    }
}

/// Before: every sample went into the figures, and a dashed candidate was
/// drawn dash by dash: one noisy channel of 300 000 samples (a raw lab
/// accelerometer at 100 kHz, 2.2 MB of CSV) gave a 427 MB SVG and took
/// 0.9 GB; twenty of them in a dataset took 153 s and 9 GB. A dense line is
/// drawn as its envelope (first, lowest, highest and last point of each of
/// 1000 columns), so a figure's size is bounded whatever the samples.
#[test]
fn regress_a_dense_noisy_channel_gives_a_figure_of_bounded_size() {
    let dir = tempfile::tempdir().unwrap();
    let noisy = |k: usize, _: usize| ((k * 7919) % 10).to_string();
    let r = write_csv(dir.path(), "r.csv", &["a"], 50_000, 1e5, noisy);
    let o = compare(dir.path(), &r, &r, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let svg = dir.path().join("cmp/compare/a.svg");
    let size = std::fs::metadata(&svg).unwrap().len();
    assert!(size < 1 << 20, "{size} bytes");
    let svg = text(svg);
    assert!(svg.contains("envelope"), "the legend says how it is drawn");
}

/// Before: a file compared with itself failed when a channel was a ramp
/// (a displacement, a velocity before the impact): the ramp correlates at
/// 1 with itself at every phase shift, the last bit of rounding picked a
/// shift, and the ISO/TS 18571 rating was 0.80 (phase 0.27, magnitude
/// 0.75), exit 1. Identical curves rate 1 at no shift.
#[test]
fn regress_a_ramp_compared_with_itself_rates_1() {
    let dir = tempfile::tempdir().unwrap();
    let ramp = |k: usize, i: usize| (1.0 + (i + 1) as f64 * 0.01 * k as f64).to_string();
    let r = write_csv(dir.path(), "r.csv", &["x", "y"], 1000, 1e4, ramp);
    let o = compare(dir.path(), &r, &r, &[]);
    assert_eq!(o.status.code(), Some(0), "{}{}", stdout(&o), stderr(&o));
    let summary: serde_json::Value =
        serde_json::from_str(&text(dir.path().join("cmp/summary.json"))).unwrap();
    for c in summary["cases"][0]["channels"].as_array().unwrap() {
        assert_eq!(c["iso18571"]["shift_samples"].as_i64(), Some(0), "{c}");
        assert_eq!(c["iso18571"]["overall"].as_f64(), Some(1.0), "{c}");
    }
}
