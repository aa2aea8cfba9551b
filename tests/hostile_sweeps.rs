//! Hostile sweep files, sweep folders and parts, tried on the built binary
//! (issue 19, the sweep items). Every case runs in a fresh temporary folder
//! under a time bound (killed after [`TIME_BOUND`]) and a memory bound
//! (`RLIMIT_AS` of [`MEMORY_BOUND`] set by `prlimit`, util-linux), and asserts exit 2,
//! a message naming the file, row or key and the rule, and that nothing was
//! written outside the sweep's own folder (and its lock beside it).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

/// The longest a case's process may run before it is killed.
const TIME_BOUND: Duration = Duration::from_secs(120);
/// The address space a case's process may map \[bytes\].
const MEMORY_BOUND: u64 = 4 << 30;

fn binary() -> PathBuf {
    assert_cmd::cargo::cargo_bin("occupant")
}

fn repo(path: &str) -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// `exe args` in `dir` under the memory bound, not yet waited for.
fn spawn(exe: &Path, dir: &Path, args: &[&str]) -> Child {
    spawn_env(exe, dir, args, &[])
}

/// [`spawn`] with variables added to the environment.
fn spawn_env(exe: &Path, dir: &Path, args: &[&str], env: &[(&str, &Path)]) -> Child {
    // the memory bound by util-linux's prlimit, which sets RLIMIT_AS and
    // execs the binary (its exit status is the binary's): no unsafe pre_exec
    let mut cmd = Command::new("prlimit");
    cmd.arg(format!("--as={MEMORY_BOUND}"))
        .arg("--")
        .arg(exe)
        .args(args)
        .current_dir(dir)
        .env("CI", "1")
        .envs(env.iter().copied())
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    cmd.spawn().expect("the binary starts")
}

/// Waits for `child` within the time bound (killed and failed past it).
fn finish(mut child: Child, what: &str) -> Output {
    let started = Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            return child.wait_with_output().unwrap();
        }
        if started.elapsed() > TIME_BOUND {
            child.kill().unwrap();
            child.wait().unwrap();
            panic!("{what}: still running after {TIME_BOUND:?}: killed");
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

fn occupant_in(dir: &Path, args: &[&str]) -> Output {
    finish(spawn(&binary(), dir, args), &args.join(" "))
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

#[track_caller]
fn assert_exit(o: &Output, code: i32) {
    assert_eq!(o.status.code(), Some(code), "{}", text(o));
}

#[track_caller]
fn assert_names(o: &Output, words: &[&str]) {
    let t = text(o);
    for w in words {
        assert!(t.contains(w), "{w:?} not in: {t}");
    }
    assert_eq!(t.lines().count(), 1, "one line: {t}");
}

/// Every file under `root` with its bytes, by relative path.
fn tree(root: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![root.to_owned()];
    while let Some(dir) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for entry in entries {
            let p = entry.unwrap().path();
            if p.is_dir() {
                stack.push(p.clone());
                out.insert(p.strip_prefix(root).unwrap().to_owned(), b"<dir>".to_vec());
            } else {
                let bytes = std::fs::read(&p).unwrap_or_default();
                out.insert(p.strip_prefix(root).unwrap().to_owned(), bytes);
            }
        }
    }
    out
}

/// What changed under `root` between two trees, outside `owned` (the
/// sweep's folder and its lock, relative to `root`).
#[track_caller]
fn assert_nothing_written_outside(
    before: &BTreeMap<PathBuf, Vec<u8>>,
    after: &BTreeMap<PathBuf, Vec<u8>>,
    owned: &[&str],
) {
    let outside = |p: &PathBuf| !owned.iter().any(|o| p.starts_with(o));
    let a: BTreeMap<_, _> = before.iter().filter(|(p, _)| outside(p)).collect();
    let b: BTreeMap<_, _> = after.iter().filter(|(p, _)| outside(p)).collect();
    let changed: Vec<_> = b
        .keys()
        .filter(|p| a.get(*p) != b.get(*p))
        .chain(a.keys().filter(|p| !b.contains_key(*p)))
        .collect();
    assert!(
        changed.is_empty(),
        "written outside the sweep's folder: {changed:?}"
    );
}

/// The paper impact cut to 70 ms (its head reaches the panel at 61 ms).
fn impact_base() -> String {
    repo("scenarios/paper_impact.toml").replace("t_end_s = 0.1", "t_end_s = 0.07")
}

/// A short paper scenario, no panel: quick runs.
fn short_paper() -> String {
    repo("scenarios/paper.toml").replace("t_end_s = 0.1", "t_end_s = 0.01")
}

const GRID: &str = r#"
name = "grid"
base = "base.toml"
[[parameter]]
key = "vehicle.speed_m_per_s"
values = [12.0, 13.0, 14.0, 15.0]
[[parameter]]
key = "occupant.head_mass_kg"
values = [5.0, 6.0]
"#;

/// A folder with `base.toml` and `sweep.toml`.
fn setup(base: &str, sweep: &str) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("base.toml"), base).unwrap();
    std::fs::write(dir.path().join("sweep.toml"), sweep).unwrap();
    dir
}

fn with_panel_name(name_toml: &str) -> String {
    let base = impact_base();
    assert!(base.contains("name = \"instrument_panel\""));
    base.replace(
        "name = \"instrument_panel\"",
        &format!("name = {name_toml}"),
    )
}

/// The line and column of `needle` in `text`, 1-based.
fn line_col(text: &str, needle: &str) -> String {
    let at = text.find(needle).unwrap();
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().unwrap().chars().count() + 1;
    format!("{line}:{col}")
}

#[test]
fn regress_panel_name_formula_is_refused_with_its_line_and_column() {
    let name = r#""=HYPERLINK(\"http://x.example/\",\"see\")""#;
    let base = with_panel_name(name);
    let dir = setup(&base, GRID);
    let before = tree(dir.path());
    let o = occupant_in(dir.path(), &["sweep", "sweep.toml", "--out", "out"]);
    assert_exit(&o, 2);
    let at = format!("base.toml:{}", line_col(&base, name));
    assert_names(
        &o,
        &[
            &at,
            "panel[0].name",
            "=HYPERLINK",
            "only ASCII letters, digits, space",
        ],
    );
    assert_nothing_written_outside(&before, &tree(dir.path()), &[]);
}

#[test]
fn regress_panel_name_with_a_quoted_newline_never_reaches_runs_csv() {
    let name = r#""ip\nrow""#;
    let base = with_panel_name(name);
    let dir = setup(&base, GRID);
    let before = tree(dir.path());
    let o = occupant_in(dir.path(), &["sweep", "sweep.toml", "--out", "out"]);
    assert_exit(&o, 2);
    let at = format!("base.toml:{}", line_col(&base, name));
    assert_names(
        &o,
        &[&at, "panel[0].name", "not all blank, only ASCII letters"],
    );
    assert_nothing_written_outside(&before, &tree(dir.path()), &[]);
    // `run` refuses it alike
    let o = occupant_in(dir.path(), &["run", "base.toml", "--out", "out"]);
    assert_exit(&o, 2);
    assert_names(&o, &[&at, "panel[0].name"]);
}

#[test]
fn regress_a_message_cell_beginning_with_a_formula_sign_is_neutralised() {
    // the base scenario's file name leads every run's error message
    let sweep = r#"
name = "cells"
base = "=base.toml"
[[parameter]]
key = "panel.instrument_panel.dx_m"
values = [0.0, -0.5]
"#;
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("=base.toml"), impact_base()).unwrap();
    std::fs::write(dir.path().join("sweep.toml"), sweep).unwrap();
    let o = occupant_in(dir.path(), &["sweep", "sweep.toml", "--out", "out"]);
    assert_exit(&o, 1); // run 1's panel overlaps the head: a failed run
    let mut r = csv::Reader::from_path(dir.path().join("out/cells/runs.csv")).unwrap();
    let header = r.headers().unwrap().clone();
    let message = header.iter().position(|h| h == "message").unwrap();
    let rows: Vec<csv::StringRecord> = r.records().map(Result::unwrap).collect();
    let m = &rows[1][message];
    assert!(m.starts_with("'=base.toml"), "{m}");
    for row in &rows {
        for cell in row.iter() {
            assert!(
                !cell.starts_with(['=', '+', '@']),
                "a cell a spreadsheet reads as a formula: {cell}"
            );
        }
    }
    // and the folder resumes by its records
    let o = occupant_in(
        dir.path(),
        &["sweep", "sweep.toml", "--out", "out", "--resume"],
    );
    assert_exit(&o, 1);
    assert!(text(&o).contains(" 0 run now"), "{}", text(&o));
}

/// A long sweep: 50 000 short analytic runs on one thread.
const LONG: &str = r#"
name = "long"
base = "base.toml"
design = "latin_hypercube"
samples = 50000
[[parameter]]
key = "vehicle.speed_m_per_s"
from = 10.0
to = 16.0
"#;

#[test]
fn regress_a_second_sweep_into_a_locked_folder_is_refused_at_once() {
    let dir = setup(&short_paper(), LONG);
    let args = ["sweep", "sweep.toml", "--out", "out", "--jobs", "1"];
    let mut first = spawn(&binary(), dir.path(), &args);
    let runs = dir.path().join("out/long/runs.csv");
    let lines = || {
        std::fs::read(&runs)
            .map(|b| b.iter().filter(|c| **c == b'\n').count())
            .unwrap_or(0)
    };
    let started = Instant::now();
    while lines() < 50 && started.elapsed() < TIME_BOUND {
        assert!(
            first.try_wait().unwrap().is_none(),
            "the first sweep ended early"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    let summary = std::fs::read(dir.path().join("out/long/summary.json")).unwrap();
    let resume = [
        "sweep",
        "sweep.toml",
        "--out",
        "out",
        "--jobs",
        "1",
        "--resume",
    ];
    for args in [&resume[..], &args[..]] {
        let second = occupant_in(dir.path(), args);
        // refused while the first still runs: it did not wait for it
        assert!(
            first.try_wait().unwrap().is_none(),
            "the first sweep ended before the second was refused: make it longer"
        );
        assert_exit(&second, 2);
        assert_names(&second, &["another occupant process", "out/.long.lock"]);
    }
    let before_kill = std::fs::read(&runs).unwrap();
    first.kill().unwrap();
    first.wait().unwrap();
    assert_eq!(
        std::fs::read(dir.path().join("out/long/summary.json")).unwrap(),
        summary,
        "the refused sweeps wrote no summary"
    );
    assert!(!before_kill.contains(&0), "no NUL bytes in runs.csv");
    let mut r = csv::Reader::from_reader(&before_kill[..]);
    for (i, rec) in r.records().enumerate() {
        let rec = rec.unwrap();
        assert_eq!(&rec[0], i.to_string(), "rows in run order, each once");
    }
}

/// A table pulse: `pulse.csv` beside the base.
fn with_pulse_table(dir: &Path) -> String {
    let pulse = repo("scenarios/pulses/barrier_like.csv");
    std::fs::write(dir.join("pulse.csv"), pulse).unwrap();
    repo("scenarios/pulse_table.toml")
        .replace("file = \"pulses/barrier_like.csv\"", "file = \"pulse.csv\"")
        .replace("t_end_s = 0.1", "t_end_s = 0.01")
}

const PULSE_GRID: &str = r#"
name = "pulse"
base = "base.toml"
[[parameter]]
key = "occupant.head_mass_kg"
values = [5.0, 5.5, 6.0, 6.5]
"#;

/// The pulse table with one sample changed (its first data row's value).
fn edit_pulse(dir: &Path) {
    let p = dir.join("pulse.csv");
    let t = std::fs::read_to_string(&p).unwrap();
    let mut lines: Vec<String> = t.lines().map(str::to_owned).collect();
    let last = lines.len() - 1;
    lines[last].push('1'); // one more digit of the last value
    std::fs::write(&p, lines.join("\n") + "\n").unwrap();
}

#[test]
fn regress_merge_refuses_parts_of_a_pulse_table_edited_between_shards() {
    let dir = tempfile::tempdir().unwrap();
    let base = with_pulse_table(dir.path());
    std::fs::write(dir.path().join("base.toml"), base).unwrap();
    std::fs::write(dir.path().join("sweep.toml"), PULSE_GRID).unwrap();
    let shard = |k: &str, out: &str| {
        occupant_in(
            dir.path(),
            &["sweep", "sweep.toml", "--out", out, "--shard", k],
        )
    };
    assert_exit(&shard("1/2", "a"), 0);
    edit_pulse(dir.path());
    assert_exit(&shard("2/2", "b"), 0);
    let before = tree(dir.path());
    let o = occupant_in(
        dir.path(),
        &["merge", "a/pulse", "b/pulse", "--out", "merged"],
    );
    assert_exit(&o, 2);
    assert_names(
        &o,
        &["cannot merge", "the file `pulse.csv` differs", "b/pulse"],
    );
    assert_nothing_written_outside(&before, &tree(dir.path()), &[]);
}

#[test]
fn regress_resume_refuses_a_folder_whose_pulse_table_or_sweep_file_changed() {
    let dir = tempfile::tempdir().unwrap();
    let base = with_pulse_table(dir.path());
    std::fs::write(dir.path().join("base.toml"), base).unwrap();
    std::fs::write(dir.path().join("sweep.toml"), PULSE_GRID).unwrap();
    let args = ["sweep", "sweep.toml", "--out", "out", "--resume"];
    assert_exit(&occupant_in(dir.path(), &args), 0);
    edit_pulse(dir.path());
    let before = tree(dir.path());
    let o = occupant_in(dir.path(), &args);
    assert_exit(&o, 2);
    assert_names(&o, &["cannot resume", "the file `pulse.csv` differs"]);
    assert_eq!(tree(dir.path()), before, "nothing written at all");
    // a comment added to the sweep file: its bytes are an input too
    let fresh = ["sweep", "sweep.toml", "--out", "out2"];
    assert_exit(&occupant_in(dir.path(), &fresh), 0);
    std::fs::write(
        dir.path().join("sweep.toml"),
        format!("# edited\n{PULSE_GRID}"),
    )
    .unwrap();
    let o = occupant_in(
        dir.path(),
        &["sweep", "sweep.toml", "--out", "out2", "--resume"],
    );
    assert_exit(&o, 2);
    assert_names(&o, &["cannot resume", "the file `sweep.toml` differs"]);
}

/// A copy of the binary that differs by one byte appended: another build.
fn other_build(dir: &Path) -> PathBuf {
    use std::os::unix::fs::PermissionsExt as _;
    let copy = dir.join("occupant-other");
    let mut bytes = std::fs::read(binary()).unwrap();
    bytes.push(0);
    std::fs::write(&copy, bytes).unwrap();
    std::fs::set_permissions(&copy, std::fs::Permissions::from_mode(0o755)).unwrap();
    copy
}

#[test]
fn regress_merge_and_resume_refuse_parts_of_another_build() {
    let dir = setup(&short_paper(), GRID);
    let bin = tempfile::tempdir().unwrap();
    let other = other_build(bin.path());
    let run = |exe: &Path, args: &[&str]| finish(spawn(exe, dir.path(), args), &args.join(" "));
    assert_exit(
        &run(
            &binary(),
            &["sweep", "sweep.toml", "--out", "a", "--shard", "1/2"],
        ),
        0,
    );
    assert_exit(
        &run(
            &other,
            &["sweep", "sweep.toml", "--out", "b", "--shard", "2/2"],
        ),
        0,
    );
    let before = tree(dir.path());
    let o = run(&binary(), &["merge", "a/grid", "b/grid", "--out", "merged"]);
    assert_exit(&o, 2);
    assert_names(&o, &["cannot merge", "the build differs", "b/grid"]);
    assert_nothing_written_outside(&before, &tree(dir.path()), &[]);
    // the other build resuming this build's part
    let o = run(
        &other,
        &[
            "sweep",
            "sweep.toml",
            "--out",
            "a",
            "--shard",
            "1/2",
            "--resume",
        ],
    );
    assert_exit(&o, 2);
    assert_names(&o, &["cannot resume", "the build differs"]);
    assert_eq!(tree(dir.path()), before, "nothing written");
}

/// The same build on a node whose math library differs (glibc's libm with
/// another build ID, loaded through LD_LIBRARY_PATH: it loads and computes
/// as before, but it names another build of the library): the platform differs, so its
/// shard is never merged with this node's, nor resumed here, and the
/// message names the platform, not the build.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
#[test]
fn regress_merge_and_resume_refuse_parts_of_another_platform() {
    let dir = setup(&short_paper(), GRID);
    let lib = tempfile::tempdir().unwrap();
    let maps = std::fs::read_to_string("/proc/self/maps").unwrap();
    let libm = maps
        .lines()
        .filter_map(|l| l.split_whitespace().nth(5))
        .find(|p| p.contains("/libm.so"))
        .expect("glibc's libm is mapped");
    let name = Path::new(libm).file_name().unwrap();
    let mut bytes = std::fs::read(libm).unwrap();
    // its build ID's last byte changed (the note: namesz 4, type 3, "GNU\0")
    let at = bytes
        .windows(16)
        .position(|w| w[..4] == [4, 0, 0, 0] && w[8..] == *b"\x03\0\0\0GNU\0")
        .expect("glibc's libm has a build ID");
    let len = u32::from_le_bytes(bytes[at + 4..at + 8].try_into().unwrap()) as usize;
    bytes[at + 16 + len - 1] ^= 0xff;
    std::fs::write(lib.path().join(name), bytes).unwrap();
    let other = [("LD_LIBRARY_PATH", lib.path())];
    let run = |env: &[(&str, &Path)], args: &[&str]| {
        finish(spawn_env(&binary(), dir.path(), args, env), &args.join(" "))
    };
    fn shard<'a>(out: &'a str, k: &'a str) -> [&'a str; 6] {
        ["sweep", "sweep.toml", "--out", out, "--shard", k]
    }
    assert_exit(&run(&[], &shard("a", "1/2")), 0);
    assert_exit(&run(&other, &shard("b", "2/2")), 0);
    let summary = |part: &str| -> serde_json::Value {
        let path = dir.path().join(part).join("grid/summary.json");
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
    };
    let (a, b) = (summary("a"), summary("b"));
    assert_eq!(a["build"], b["build"], "one executable");
    assert_ne!(a["platform"], b["platform"], "two math libraries");
    let before = tree(dir.path());
    let o = run(&[], &["merge", "a/grid", "b/grid", "--out", "merged"]);
    assert_exit(&o, 2);
    assert_names(
        &o,
        &["cannot merge", "the platform differs", "b/grid", "libm"],
    );
    assert_nothing_written_outside(&before, &tree(dir.path()), &[]);
    // the other platform resuming this one's part
    let mut resume = shard("a", "1/2").to_vec();
    resume.push("--resume");
    let o = run(&other, &resume);
    assert_exit(&o, 2);
    assert_names(&o, &["cannot resume", "the platform differs"]);
    assert_eq!(tree(dir.path()), before, "nothing written");
    // the same platform merges
    let o = run(&other, &shard("c", "1/2"));
    assert_exit(&o, 0);
    let o = run(&[], &["merge", "c/grid", "b/grid", "--out", "merged"]);
    assert_exit(&o, 0);
}

/// Two shards of [`GRID`] in `a/grid` and `b/grid`.
fn two_shards() -> tempfile::TempDir {
    let dir = setup(&short_paper(), GRID);
    for (k, out) in [("1/2", "a"), ("2/2", "b")] {
        let o = occupant_in(
            dir.path(),
            &["sweep", "sweep.toml", "--out", out, "--shard", k],
        );
        assert_exit(&o, 0);
    }
    dir
}

#[test]
fn regress_merge_refuses_swapped_parameter_values() {
    let dir = two_shards();
    // runs 0 and 2 of shard 1/2 (grid: speed 12/head 5, speed 13/head 5)
    // with their values swapped, each row otherwise whole
    let path = dir.path().join("a/grid/runs.csv");
    let mut r = csv::ReaderBuilder::new()
        .has_headers(false)
        .from_path(&path)
        .unwrap();
    let mut recs: Vec<Vec<String>> = r
        .records()
        .map(|r| r.unwrap().iter().map(str::to_owned).collect())
        .collect();
    assert_eq!((recs[1][0].as_str(), recs[2][0].as_str()), ("0", "2"));
    let (a, b) = (recs[1][1].clone(), recs[2][1].clone());
    assert_ne!(a, b);
    recs[1][1] = b.clone();
    recs[2][1] = a.clone();
    let mut w = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_path(&path)
        .unwrap();
    for rec in &recs {
        w.write_record(rec).unwrap();
    }
    w.flush().unwrap();
    drop(w);
    let before = tree(dir.path());
    let o = occupant_in(
        dir.path(),
        &["merge", "a/grid", "b/grid", "--out", "merged"],
    );
    assert_exit(&o, 2);
    assert_names(
        &o,
        &[
            "a/grid/runs.csv",
            "the row of run 0",
            &format!("`vehicle.speed_m_per_s` = {b} where the design's run 0 has {a}"),
        ],
    );
    assert_nothing_written_outside(&before, &tree(dir.path()), &["merged"]);
    assert!(
        !dir.path().join("merged/grid").exists(),
        "no merged folder left behind"
    );
}

/// Rewrites a part's `summary.json` with `edit`.
fn edit_summary(folder: &Path, edit: impl FnOnce(&mut serde_json::Value)) {
    let p = folder.join("summary.json");
    let mut v: serde_json::Value = serde_json::from_slice(&std::fs::read(&p).unwrap()).unwrap();
    edit(&mut v);
    std::fs::write(&p, serde_json::to_string_pretty(&v).unwrap()).unwrap();
}

#[test]
fn regress_merge_refuses_a_summary_whose_name_leaves_the_output_folder() {
    let dir = two_shards();
    for part in ["a/grid", "b/grid"] {
        edit_summary(&dir.path().join(part), |v| {
            v["sweep"] = "../../escaped".into()
        });
    }
    let before = tree(dir.path());
    let o = occupant_in(dir.path(), &["merge", "a/grid", "b/grid", "--out", "m/n"]);
    assert_exit(&o, 2);
    assert_names(
        &o,
        &[
            "a/grid/summary.json",
            "`sweep` = \"../../escaped\"",
            "only letters",
        ],
    );
    assert_nothing_written_outside(&before, &tree(dir.path()), &[]);
    assert!(!dir.path().join("escaped").exists());
}

#[test]
fn regress_merge_refuses_a_summary_with_an_impossible_shard_or_design() {
    type Edit = fn(&mut serde_json::Value);
    let cases: [(&str, Edit, &[&str]); 4] = [
        (
            "shard 0",
            |v| v["shard"]["index"] = 0.into(),
            &["`shard` = 0/2", "1 ≤ K ≤ N"],
        ),
        (
            "no values",
            |v| v["parameters"][0]["values"] = serde_json::json!([]),
            &["0 values", "1 to 1000000"],
        ),
        (
            "a key with a line break",
            |v| v["parameters"][1]["key"] = "occupant.\nhead".into(),
            &["parameters[1]", "beginning with a letter"],
        ),
        (
            "more runs",
            |v| v["runs"] = 9.into(),
            &["`runs` = 9", "the design holds 8 runs"],
        ),
    ];
    for (what, edit, words) in cases {
        let dir = two_shards();
        edit_summary(&dir.path().join("a/grid"), edit);
        let before = tree(dir.path());
        let o = occupant_in(
            dir.path(),
            &["merge", "a/grid", "b/grid", "--out", "merged"],
        );
        assert_exit(&o, 2);
        let mut all = vec!["a/grid/summary.json"];
        all.extend_from_slice(words);
        assert_names(&o, &all);
        assert_nothing_written_outside(&before, &tree(dir.path()), &[]);
        let _ = what;
    }
}

#[test]
fn regress_figure_stems_of_panel_a_b_and_a_underscore_b_are_distinct() {
    // two panels whose keys differ only by a space and an underscore
    let base = impact_base();
    let panel = "[[panel]]\nname = \"instrument_panel\"";
    assert!(base.contains(panel));
    let base = base.replacen(panel, "[[panel]]\nname = \"a b\"", 1)
        + "\n[[panel]]\nname = \"a_b\"\npoints_m = [[0.9, 1.2], [1.1, 1.2], [1.1, 1.4], [0.9, 1.4]]\n";
    let sweep = r#"
name = "stems"
base = "base.toml"
[[parameter]]
key = "panel.a b.dx_m"
values = [0.0, 0.01]
[[parameter]]
key = "panel.a_b.dx_m"
values = [0.0, 0.01]
"#;
    let dir = setup(&base, sweep);
    let o = occupant_in(dir.path(), &["sweep", "sweep.toml", "--out", "out"]);
    assert_exit(&o, 0);
    let figures: Vec<String> = std::fs::read_dir(dir.path().join("out/stems/figures"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    let against = |key_stem: &str| {
        figures
            .iter()
            .filter(|f| f.starts_with("max_x1_m_vs_") && f.contains(key_stem))
            .count()
    };
    assert_eq!(against("panel.a_b.dx_m"), 1, "{figures:?}");
    assert_eq!(against("panel_a_b_dx_m-"), 1, "{figures:?}");
    let html = std::fs::read_to_string(dir.path().join("out/stems/report.html")).unwrap();
    assert!(html.contains("max_x1_m against panel.a b.dx_m"));
    assert!(html.contains("max_x1_m against panel.a_b.dx_m"));
}

#[test]
fn regress_resume_and_merge_refuse_a_runs_csv_with_a_line_break_in_a_field() {
    let dir = two_shards();
    let path = dir.path().join("a/grid/runs.csv");
    let t = std::fs::read_to_string(&path).unwrap();
    // the message of run 0, empty, made a quoted line break
    let lines: Vec<&str> = t.lines().collect();
    let broken = lines[1].replacen(",ok,,", ",ok,\"x\ny\",", 1);
    assert_ne!(broken, lines[1]);
    let mut all = vec![lines[0].to_owned(), broken];
    all.extend(lines[2..].iter().map(|l| (*l).to_owned()));
    std::fs::write(&path, all.join("\n") + "\n").unwrap();
    let before = tree(dir.path());
    let o = occupant_in(
        dir.path(),
        &["merge", "a/grid", "b/grid", "--out", "merged"],
    );
    assert_exit(&o, 2);
    assert_names(
        &o,
        &["a/grid/runs.csv", "the row of run 0", "holds a line break"],
    );
    let o = occupant_in(
        dir.path(),
        &[
            "sweep",
            "sweep.toml",
            "--out",
            "a",
            "--shard",
            "1/2",
            "--resume",
        ],
    );
    assert_exit(&o, 2);
    assert_names(
        &o,
        &["a/grid/runs.csv", "row 0 (line 2)", "holds a line break"],
    );
    assert_nothing_written_outside(&before, &tree(dir.path()), &["merged"]);
    assert!(
        !dir.path().join("merged/grid").exists(),
        "no merged folder left behind"
    );
}

#[test]
fn regress_a_giant_last_line_of_runs_csv_is_refused_in_bounded_memory() {
    let dir = two_shards();
    // a sparse 8 GiB tail without a newline after the rows
    let path = dir.path().join("a/grid/runs.csv");
    let f = std::fs::OpenOptions::new().write(true).open(&path).unwrap();
    f.set_len(8 << 30).unwrap();
    drop(f);
    let o = occupant_in(
        dir.path(),
        &["merge", "a/grid", "b/grid", "--out", "merged"],
    );
    assert_exit(&o, 2);
    assert_names(&o, &["a/grid/runs.csv", "hold no line end"]);
    let o = occupant_in(
        dir.path(),
        &[
            "sweep",
            "sweep.toml",
            "--out",
            "a",
            "--shard",
            "1/2",
            "--resume",
        ],
    );
    assert_exit(&o, 2);
    assert_names(&o, &["a/grid/runs.csv", "hold no line end"]);
}

#[test]
fn regress_a_pulse_table_edited_while_the_sweep_runs_stops_it_with_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let base = with_pulse_table(dir.path());
    std::fs::write(dir.path().join("base.toml"), base).unwrap();
    let sweep = LONG.replace("samples = 50000", "samples = 3000");
    std::fs::write(dir.path().join("sweep.toml"), sweep).unwrap();
    let args = ["sweep", "sweep.toml", "--out", "out", "--jobs", "1"];
    let first = spawn(&binary(), dir.path(), &args);
    let runs = dir.path().join("out/long/runs.csv");
    let started = Instant::now();
    while std::fs::read(&runs).map_or(0, |b| b.iter().filter(|c| **c == b'\n').count()) < 3
        && started.elapsed() < TIME_BOUND
    {
        std::thread::sleep(Duration::from_millis(2));
    }
    edit_pulse(dir.path());
    let at_edit = std::fs::read(&runs)
        .unwrap()
        .iter()
        .filter(|c| **c == b'\n')
        .count();
    let o = finish(first, "the sweep");
    assert!(
        at_edit < 3001,
        "the edit came after the last run ({at_edit} lines): make it longer"
    );
    assert_exit(&o, 2);
    assert_names(&o, &["pulse.csv", "its bytes changed while the sweep ran"]);
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("out/long/summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["complete"], false, "the folder is left incomplete");
    let o = occupant_in(
        dir.path(),
        &["sweep", "sweep.toml", "--out", "out", "--resume"],
    );
    assert_exit(&o, 2);
    assert_names(&o, &["cannot resume", "the file `pulse.csv` differs"]);
}
