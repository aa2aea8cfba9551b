//! The hostile-input suite (issue 19; SECURITY.md): every case runs the
//! built binary with a time bound (killed after `TIME_BOUND` → the test
//! fails) and a memory bound (`RLIMIT_AS`, set by `prlimit` before it
//! starts), and asserts exit 2, a message naming the file, line or key and
//! the rule, and that nothing was written or deleted outside what the tool
//! owns. Each test is named after the item of the issue it pins.
#![cfg(unix)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Output;
use std::time::Duration;

/// Every case ends well within this; a reader that blocks or streams
/// without end does not.
const TIME_BOUND: Duration = Duration::from_secs(60);
/// The address space a case may use: far above what any bounded case
/// needs (the paper's run takes a few MB), far below what the unbounded
/// readers took (2.4 GB for a fine pulse table, 7.6 GB for an export).
const MEMORY_BOUND_BYTES: u64 = 1 << 30;
/// The marker of the tool's output folders.
const MARKER: &str = ".occupant-output";

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Runs `occupant ARGS` in `cwd` within the time and memory bounds.
fn occupant(cwd: &Path, args: &[&std::ffi::OsStr]) -> Output {
    occupant_with(cwd, args, &[])
}

/// [`occupant`] with environment variables set.
fn occupant_with(cwd: &Path, args: &[&std::ffi::OsStr], env: &[(&str, &Path)]) -> Output {
    // the memory bound by util-linux's prlimit, which sets RLIMIT_AS and
    // execs the binary (its exit status is the binary's): no unsafe pre_exec
    let mut std_cmd = std::process::Command::new("prlimit");
    std_cmd
        .arg(format!("--as={MEMORY_BOUND_BYTES}"))
        .arg("--")
        .arg(assert_cmd::cargo::cargo_bin("occupant"));
    std_cmd.envs(env.iter().map(|(k, v)| (*k, v.as_os_str())));
    std_cmd
        .args(args)
        .current_dir(cwd)
        .env_remove("GITHUB_STEP_SUMMARY")
        .env("CI", "1");
    let mut cmd = assert_cmd::Command::from_std(std_cmd);
    cmd.timeout(TIME_BOUND);
    let output = cmd
        .output()
        .unwrap_or_else(|e| panic!("occupant {args:?}: did not end within {TIME_BOUND:?} ({e})"));
    assert!(
        output.status.code().is_some(),
        "occupant {args:?}: killed by a signal (the time or memory bound?): {output:?}"
    );
    output
}

fn os(args: &[&str]) -> Vec<std::ffi::OsString> {
    args.iter().map(Into::into).collect()
}

fn run_args(cwd: &Path, args: &[std::ffi::OsString]) -> Output {
    let refs: Vec<&std::ffi::OsStr> = args.iter().map(|a| a.as_os_str()).collect();
    occupant(cwd, &refs)
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Exit 2, and stderr holds every one of `needles`.
fn assert_refused(o: &Output, needles: &[&str]) {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(2), "exit 2 expected: {e}");
    for n in needles {
        assert!(e.contains(n), "the message names {n:?}: {e}");
    }
    assert!(!e.contains("panicked"), "no panic: {e}");
}

/// What a tree holds: every path under it with its bytes (symbolic links
/// as their target); compared whole, shown by the paths that differ.
#[derive(PartialEq, Eq)]
struct Tree(BTreeMap<PathBuf, Vec<u8>>);

impl std::fmt::Debug for Tree {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list()
            .entries(self.0.iter().map(|(p, b)| (p, b.len())))
            .finish()
    }
}

/// Every file under `dir` with its bytes (symbolic links as their target).
fn snapshot(dir: &Path) -> Tree {
    Tree(snapshot_map(dir))
}

fn snapshot_map(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    fn walk(dir: &Path, out: &mut BTreeMap<PathBuf, Vec<u8>>) {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        for e in entries.flatten() {
            let p = e.path();
            let t = e.file_type().unwrap();
            if t.is_symlink() {
                let target = std::fs::read_link(&p).unwrap();
                out.insert(p, target.into_os_string().into_encoded_bytes());
            } else if t.is_dir() {
                out.insert(p.clone(), b"<dir>".to_vec());
                walk(&p, out);
            } else if t.is_file() {
                out.insert(p.clone(), std::fs::read(&p).unwrap());
            } else {
                out.insert(p, b"<special>".to_vec());
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, &mut out);
    out
}

/// A short paper scenario (10 ms) named `name`, written to `path`.
fn short_scenario(path: &Path, name: &str) {
    let text = std::fs::read_to_string(repo().join("scenarios/paper.toml"))
        .unwrap()
        .replace("name = \"paper\"", &format!("name = \"{name}\""))
        .replace("t_end_s = 0.1", "t_end_s = 0.01");
    std::fs::write(path, text).unwrap();
}

/// A small ISO-MME dataset (the short run's analytic export) at `at`,
/// its stem `paper`.
fn dataset(scratch: &Path, at: &Path) {
    let scenario = scratch.join("make_dataset.toml");
    short_scenario(&scenario, "paper");
    let out = scratch.join("make_dataset_out");
    let o = run_args(
        scratch,
        &[
            os(&["run"]),
            vec![scenario.into_os_string()],
            os(&["--solver", "analytic", "--iso-mme", "--out"]),
            vec![out.clone().into_os_string()],
        ]
        .concat(),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    copy_dir(&out.join("paper/iso-mme/analytic"), at);
    std::fs::remove_dir_all(&out).unwrap();
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap().flatten() {
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), target).unwrap();
        }
    }
}

fn mkfifo(path: &Path) {
    use rustix::fs::{CWD, FileType, Mode, mknodat};
    mknodat(CWD, path, FileType::Fifo, Mode::from_raw_mode(0o600), 0).expect("mkfifo");
}

/// A symbolic link to itself: opening it loops.
fn symlink_loop(path: &Path) {
    std::os::unix::fs::symlink(path.file_name().unwrap(), path).unwrap();
}

fn marker_of(folder: &Path) -> String {
    std::fs::read_to_string(folder.join(MARKER))
        .unwrap_or_else(|e| panic!("{}: no marker ({e})", folder.display()))
        .trim()
        .to_owned()
}

// ---------------------------------------------------------------------
// Output folders (issue 19 item "filter DATASET -o DIR wipes DIR"; issue
// 21 item "a CI job on the defaults")
// ---------------------------------------------------------------------

/// Before: `filter DATASET -o DIR`, DIR the current folder given by its
/// absolute path, holding the input and an unrelated file: both gone, exit
/// 0. Now a non-empty folder without the tool's marker is refused, and so
/// is one that holds the input; nothing is touched.
#[test]
fn regress_filter_dataset_into_a_folder_it_did_not_write_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let cwd = dir.path().join("work");
    std::fs::create_dir(&cwd).unwrap();
    dataset(dir.path(), &cwd.join("ds"));
    std::fs::write(cwd.join("notes.txt"), "mine, not the tool's").unwrap();
    let other = dir.path().join("elsewhere");
    std::fs::create_dir(&other).unwrap();
    std::fs::write(other.join("thesis.tex"), "years of work").unwrap();
    let before = snapshot(dir.path());
    let filter = |out: &Path| {
        run_args(
            &cwd,
            &[
                os(&[
                    "filter",
                    "ds",
                    "--cfc",
                    "60",
                    "--channel",
                    "11HEAD000000ACX0",
                    "-o",
                ]),
                vec![out.as_os_str().to_owned()],
            ]
            .concat(),
        )
    };
    // the current folder by its absolute path: it holds the input
    let o = filter(&cwd.canonicalize().unwrap());
    assert_refused(&o, &["work", "holds the input", "ds"]);
    // a folder the tool did not write
    let o = filter(&other);
    assert_refused(&o, &["elsewhere", "holds no .occupant-output marker"]);
    assert_eq!(snapshot(dir.path()), before, "nothing written or deleted");
    // a new folder is written, and marked; written again by filter, fine
    let fresh = dir.path().join("filtered");
    for _ in 0..2 {
        let o = filter(&fresh);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        assert_eq!(marker_of(&fresh), "filter");
    }
}

/// Every folder a command writes records the command; `run`, `check`,
/// `compare`, `filter` and `sweep` into one folder given as `--out`, the
/// second of each pair refused naming the first.
#[test]
fn regress_a_folder_one_command_wrote_is_refused_by_another() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = dir.path().join("s.toml");
    short_scenario(&scenario, "s");
    let x = dir.path().join("x");
    let o = run_args(
        dir.path(),
        &[
            os(&["check", "s.toml", "--jobs", "1", "--out"]),
            vec![x.clone().into_os_string()],
        ]
        .concat(),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(marker_of(&x), "check");
    assert_eq!(marker_of(&x.join("s")), "check");
    let before = snapshot(&x);
    for (from, to) in [("x/s/analytic.csv", "a.csv"), ("x/s/engine.csv", "e.csv")] {
        std::fs::copy(dir.path().join(from), dir.path().join(to)).unwrap();
    }
    // compare --out X where check wrote X: refused, naming check
    let o = run_args(
        dir.path(),
        &[
            os(&["compare", "a.csv", "e.csv", "--out"]),
            vec![x.clone().into_os_string()],
        ]
        .concat(),
    );
    assert_refused(
        &o,
        &[
            "x",
            "`occupant check`",
            "one command never replaces what another wrote",
        ],
    );
    // run into the check's folder: its case folder is check's
    let o = run_args(
        dir.path(),
        &[
            os(&["run", "s.toml", "--solver", "analytic", "--out"]),
            vec![x.clone().into_os_string()],
        ]
        .concat(),
    );
    assert_refused(&o, &["x/s", "`occupant check`"]);
    assert_eq!(snapshot(&x), before, "check's folder as it was");
    // and the other way: check into a comparison's folder
    let c = dir.path().join("c");
    let o = run_args(
        dir.path(),
        &[
            os(&["compare", "a.csv", "e.csv", "--channel", "x1_m", "--out"]),
            vec![c.clone().into_os_string()],
        ]
        .concat(),
    );
    assert!(matches!(o.status.code(), Some(0 | 1)), "{}", stderr(&o));
    assert_eq!(marker_of(&c), "compare");
    let report = std::fs::read(c.join("report.md")).unwrap();
    let o = run_args(
        dir.path(),
        &[
            os(&["check", "s.toml", "--out"]),
            vec![c.clone().into_os_string()],
        ]
        .concat(),
    );
    assert_refused(&o, &["`occupant compare`"]);
    assert_eq!(
        std::fs::read(c.join("report.md")).unwrap(),
        report,
        "compare's report kept"
    );
}

/// Issue 21: `check` → out/check, `compare` → out/compare, a sweep →
/// out/sweep/<name>, `run` → out/<name>. Before, `check` and `compare` both
/// wrote `out/`, and a compare replaced the gate's reports.
#[test]
fn regress_per_command_default_output_folders() {
    let dir = tempfile::tempdir().unwrap();
    short_scenario(&dir.path().join("s.toml"), "s");
    let o = run_args(dir.path(), &os(&["run", "s.toml", "--solver", "analytic"]));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(marker_of(&dir.path().join("out/s")), "run");
    let o = run_args(dir.path(), &os(&["check", "s.toml", "--jobs", "1"]));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(marker_of(&dir.path().join("out/check")), "check");
    let check_report = std::fs::read(dir.path().join("out/check/report.md")).unwrap();
    let o = run_args(
        dir.path(),
        &os(&[
            "compare",
            "out/s/analytic.csv",
            "out/check/s/engine.csv",
            "--channel",
            "x1_m",
        ]),
    );
    assert!(matches!(o.status.code(), Some(0 | 1)), "{}", stderr(&o));
    assert_eq!(marker_of(&dir.path().join("out/compare")), "compare");
    assert_eq!(
        std::fs::read(dir.path().join("out/check/report.md")).unwrap(),
        check_report,
        "the gate's report untouched by compare"
    );
    std::fs::write(
        dir.path().join("tiny.toml"),
        "name = \"tiny\"\nbase = \"s.toml\"\nsolvers = \"analytic\"\n\n[[parameter]]\nkey = \"occupant.head_mass_kg\"\nvalues = [5.0, 5.5]\n",
    )
    .unwrap();
    let o = run_args(dir.path(), &os(&["sweep", "tiny.toml", "--jobs", "1"]));
    assert!(matches!(o.status.code(), Some(0 | 1)), "{}", stderr(&o));
    assert_eq!(marker_of(&dir.path().join("out/sweep/tiny")), "sweep");
}

/// `filter -o -` stages the CSV in a private folder of its own under
/// `$TMPDIR` (created exclusively, owner only) and leaves nothing there; a
/// file or link already there under another name is untouched.
#[test]
fn regress_filter_to_stdout_leaves_nothing_in_the_temporary_folder() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let tmp = d.join("tmp");
    std::fs::create_dir(&tmp).unwrap();
    std::fs::write(tmp.join(".occupant-filter.1.0.tmp"), "someone else's").unwrap();
    short_scenario(&d.join("s.toml"), "s");
    let o = run_args(
        d,
        &os(&["run", "s.toml", "--solver", "analytic", "--out", "o"]),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let before = snapshot(&tmp);
    let args = os(&[
        "filter",
        "o/s/analytic.csv",
        "--cfc",
        "60",
        "--channel",
        "x1_m",
        "-o",
        "-",
    ]);
    let refs: Vec<&std::ffi::OsStr> = args.iter().map(|a| a.as_os_str()).collect();
    let o = occupant_with(d, &refs, &[("TMPDIR", &tmp)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = String::from_utf8(o.stdout).unwrap();
    assert!(out.starts_with("t_s,x1_m,"), "the CSV on stdout");
    assert_eq!(out.lines().count(), 102, "a header and 101 rows");
    assert_eq!(snapshot(&tmp), before, "nothing left in $TMPDIR");
    // an error: nothing on stdout, nothing left
    let args = os(&[
        "filter",
        "o/s/analytic.csv",
        "--cfc",
        "60",
        "--channel",
        "nope",
        "-o",
        "-",
    ]);
    let refs: Vec<&std::ffi::OsStr> = args.iter().map(|a| a.as_os_str()).collect();
    let o = occupant_with(d, &refs, &[("TMPDIR", &tmp)]);
    assert_refused(&o, &["nope"]);
    assert!(o.stdout.is_empty());
    assert_eq!(snapshot(&tmp), before);
}

/// `sweep` and `merge` obey the same rules: a sweep into a folder the tool
/// did not write, or that `check` wrote, is refused; a merge into one of
/// its parts, or into a folder another command wrote, is refused; a merge
/// into a new folder is marked `sweep`, like the unsharded sweep's.
#[test]
fn regress_sweep_and_merge_obey_the_output_folder_rules() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    short_scenario(&d.join("s.toml"), "s");
    std::fs::write(
        d.join("tiny.toml"),
        "name = \"tiny\"\nbase = \"s.toml\"\nsolvers = \"analytic\"\n\n[[parameter]]\nkey = \"occupant.head_mass_kg\"\nvalues = [5.0, 5.5]\n",
    )
    .unwrap();
    // a folder the tool did not write, where the sweep's folder would be
    std::fs::create_dir_all(d.join("mine/tiny")).unwrap();
    std::fs::write(d.join("mine/tiny/runs.csv"), "my own table").unwrap();
    let before = snapshot(d);
    let o = run_args(d, &os(&["sweep", "tiny.toml", "--out", "mine"]));
    assert_refused(&o, &["mine/tiny", "holds no .occupant-output marker"]);
    assert_eq!(snapshot(d), before, "nothing written or deleted");
    // the parts
    for k in ["1/2", "2/2"] {
        let out = format!("part{}", &k[..1]);
        let o = run_args(
            d,
            &os(&[
                "sweep",
                "tiny.toml",
                "--jobs",
                "1",
                "--shard",
                k,
                "--out",
                &out,
            ]),
        );
        assert!(matches!(o.status.code(), Some(0 | 1)), "{}", stderr(&o));
        assert_eq!(marker_of(&d.join(&out).join("tiny")), "sweep");
    }
    // a merge into one of its parts
    let before = snapshot(d);
    let o = run_args(
        d,
        &os(&["merge", "part1/tiny", "part2/tiny", "--out", "part1"]),
    );
    assert_refused(&o, &["part1/tiny", "is the input"]);
    assert_eq!(snapshot(d), before, "the parts as they were");
    // a merge into a folder check wrote
    let o = run_args(d, &os(&["check", "s.toml", "--jobs", "1", "--out", "c"]));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    std::fs::rename(d.join("c/s"), d.join("c/tiny")).unwrap();
    let before = snapshot(d);
    let o = run_args(d, &os(&["merge", "part1/tiny", "part2/tiny", "--out", "c"]));
    assert_refused(&o, &["c/tiny", "`occupant check`"]);
    assert_eq!(snapshot(d), before);
    // a new folder: merged, marked as a sweep folder
    let o = run_args(
        d,
        &os(&["merge", "part1/tiny", "part2/tiny", "--out", "merged"]),
    );
    assert!(matches!(o.status.code(), Some(0 | 1)), "{}", stderr(&o));
    assert_eq!(marker_of(&d.join("merged/tiny")), "sweep");
}

/// A folder that is, or holds, an input is never the output: `run --out .`
/// of a scenario in `./<name>/` would have swapped the scenario away.
#[test]
fn regress_output_folder_holding_an_input_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let case = dir.path().join("s");
    std::fs::create_dir(&case).unwrap();
    std::fs::write(case.join(MARKER), "run\n").unwrap();
    short_scenario(&case.join("s.toml"), "s");
    let before = snapshot(dir.path());
    let o = run_args(
        dir.path(),
        &os(&["run", "s/s.toml", "--solver", "analytic", "--out", "."]),
    );
    assert_refused(&o, &["holds the input", "s/s.toml"]);
    // filter of a CSV onto itself
    let o = run_args(
        dir.path(),
        &os(&["run", "s/s.toml", "--solver", "analytic", "--out", "o"]),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let csv = dir.path().join("o/s/analytic.csv");
    let bytes = std::fs::read(&csv).unwrap();
    let o = run_args(
        dir.path(),
        &os(&[
            "filter",
            "o/s/analytic.csv",
            "--cfc",
            "60",
            "--channel",
            "x1_m",
            "-o",
            "./o/s/analytic.csv",
        ]),
    );
    assert_refused(&o, &["is the input"]);
    assert_eq!(std::fs::read(&csv).unwrap(), bytes);
    assert_eq!(
        snapshot(&case),
        Tree(
            before
                .0
                .into_iter()
                .filter(|(p, _)| p.starts_with(&case) && *p != case)
                .collect()
        ),
        "the folder holding the input as it was"
    );
}

/// A symbolic link where a folder is to be replaced is refused, not
/// swapped (its target untouched).
#[test]
fn regress_output_folder_that_is_a_symlink_is_not_replaced() {
    let dir = tempfile::tempdir().unwrap();
    short_scenario(&dir.path().join("s.toml"), "s");
    let target = dir.path().join("precious");
    std::fs::create_dir(&target).unwrap();
    std::fs::write(target.join("data"), "x").unwrap();
    std::fs::create_dir(dir.path().join("o")).unwrap();
    std::os::unix::fs::symlink(&target, dir.path().join("o/s")).unwrap();
    let before = snapshot(dir.path());
    let o = run_args(
        dir.path(),
        &os(&["run", "s.toml", "--solver", "analytic", "--out", "o"]),
    );
    assert_refused(&o, &["o/s", "symbolic link"]);
    assert_eq!(snapshot(dir.path()), before);
}

// ---------------------------------------------------------------------
// Control characters in header lines of the exported ISO-MME
// ---------------------------------------------------------------------

/// Before: a scenario file named `a\nName of channel 099 :X.toml` gave the
/// exported `.mme` a header line `Name of channel 099 :X.toml`. Now every
/// header text has its control characters escaped; a scenario *name* with
/// one is refused (it names folders and files).
#[test]
fn regress_iso_mme_header_control_characters_in_the_scenario_file_name() {
    let dir = tempfile::tempdir().unwrap();
    let file = "a\nName of channel 099 :X.toml";
    short_scenario(&dir.path().join(file), "s");
    let o = run_args(
        dir.path(),
        &os(&[
            "run",
            file,
            "--solver",
            "analytic",
            "--iso-mme",
            "--out",
            "o",
        ]),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let ds = dir.path().join("o/s/iso-mme/analytic");
    let mme = std::fs::read_to_string(ds.join("s.mme")).unwrap();
    for line in mme.lines() {
        assert!(
            !line.starts_with("Name of channel") && line.len() > 28 && line.as_bytes()[28] == b':',
            "every line of the test header is one `name :value` line: {line:?}"
        );
    }
    let source = mme
        .lines()
        .find(|l| l.starts_with("Scenario file"))
        .expect("a Scenario file line");
    assert!(
        source.ends_with(r"a\nName of channel 099 :X.toml"),
        "{source}"
    );
    for entry in std::fs::read_dir(ds.join("Channel")).unwrap().flatten() {
        let text = std::fs::read_to_string(entry.path()).unwrap();
        assert!(
            text.lines()
                .all(|l| !l.contains('\r') && !l.contains('\u{1b}')),
            "{}",
            entry.path().display()
        );
    }
    // the dataset reads back whole: its channel list is the export's
    let o = run_args(
        dir.path(),
        &os(&[
            "hic",
            "o/s/iso-mme/analytic",
            "--channel",
            "11HEAD000000ACR0",
            "--json",
        ]),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // a name with a control character is refused, naming the key
    let text = std::fs::read_to_string(dir.path().join(file))
        .unwrap()
        .replace("name = \"s\"", "name = \"s\\u001b[2J\"");
    std::fs::write(dir.path().join("bad.toml"), text).unwrap();
    let o = run_args(
        dir.path(),
        &os(&["run", "bad.toml", "--iso-mme", "--out", "o2"]),
    );
    assert_refused(&o, &["bad.toml", "`name`"]);
    assert!(!dir.path().join("o2").exists());
}

// ---------------------------------------------------------------------
// The export's size, a pulse table's memory
// ---------------------------------------------------------------------

/// Before: a valid 10 000-row scenario (`t_end_s = 9999`,
/// `output_interval_s = 1`, no gravity) ran in under a second without
/// `--iso-mme` and was killed at 60 s and 7.6 GB with it. Now the export's
/// samples are bounded before the run, naming the key.
#[test]
fn regress_iso_mme_export_is_bounded_before_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(repo().join("scenarios/paper.toml"))
        .unwrap()
        .replace("t_end_s = 0.1", "t_end_s = 9999.0")
        .replace("output_interval_s = 1e-4", "output_interval_s = 1.0")
        .replace("gravity_m_per_s2 = 9.81", "gravity_m_per_s2 = 0.0");
    std::fs::write(dir.path().join("long.toml"), text).unwrap();
    let o = run_args(
        dir.path(),
        &os(&[
            "run",
            "long.toml",
            "--solver",
            "analytic",
            "--iso-mme",
            "--out",
            "o",
        ]),
    );
    assert_refused(
        &o,
        &[
            "long.toml",
            "`simulation.t_end_s`",
            "--iso-mme",
            "500000",
            "samples",
        ],
    );
    assert!(!dir.path().join("o/paper").exists(), "nothing written");
    // check --iso-mme refuses it before any case runs
    let o = run_args(
        dir.path(),
        &os(&["check", "long.toml", "--iso-mme", "--out", "c"]),
    );
    assert_refused(&o, &["long.toml", "`simulation.t_end_s`"]);
    assert!(!dir.path().join("c").exists(), "nothing written");
}

/// Before: a pulse table within the 64 MiB cap (4.26 M rows) used 2.4 GB
/// in the engine. Now a run keeps only the rows up to `t_end_s` (and one
/// past it), at most 100 000, and refuses a finer table naming the file and
/// the rule, within the memory bound.
#[test]
fn regress_pulse_table_memory_is_bounded() {
    use std::io::Write as _;
    let dir = tempfile::tempdir().unwrap();
    let table = dir.path().join("fine.csv");
    let mut f = std::io::BufWriter::new(std::fs::File::create(&table).unwrap());
    writeln!(f, "t_s,a1_m_per_s2").unwrap();
    // 2 MHz over 0.2 s: 400 001 rows, 200 001 of them up to t_end = 0.1 s
    for k in 0..=400_000u32 {
        writeln!(f, "{:.7},-100", f64::from(k) * 5e-7).unwrap();
    }
    drop(f);
    let scenario = std::fs::read_to_string(repo().join("scenarios/pulse_table.toml"))
        .unwrap()
        .replace("pulses/barrier_like.csv", "fine.csv")
        .replace("cfc = 60\n", "");
    std::fs::write(dir.path().join("s.toml"), scenario).unwrap();
    for solver in ["analytic", "engine"] {
        let o = run_args(
            dir.path(),
            &os(&["run", "s.toml", "--solver", solver, "--out", "o"]),
        );
        assert_refused(
            &o,
            &[
                "s.toml",
                "`pulse.file`",
                "fine.csv",
                "200001 rows up to simulation.t_end_s",
                "100000",
            ],
        );
    }
    assert!(!dir.path().join("o/pulse_table").exists());
    // the rows past t_end are dropped: a coarse table reaching far past it runs
    let mut f = std::io::BufWriter::new(std::fs::File::create(&table).unwrap());
    writeln!(f, "t_s,a1_m_per_s2").unwrap();
    for k in 0..=1_000_000u32 {
        writeln!(f, "{:.5},-100", f64::from(k) * 1e-4).unwrap();
    }
    drop(f);
    let o = run_args(
        dir.path(),
        &os(&["run", "s.toml", "--solver", "analytic", "--out", "o"]),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

/// Before: `[pulse] file = "ds"` (a dataset folder beside the scenario)
/// was judged a dataset or not from the current folder, then read beside
/// the scenario: from another folder it was read as a CSV ("a directory").
#[test]
fn regress_pulse_dataset_folder_is_decided_relative_to_the_scenario() {
    let dir = tempfile::tempdir().unwrap();
    let here = dir.path().join("scenarios");
    std::fs::create_dir(&here).unwrap();
    dataset(dir.path(), &here.join("ds"));
    let scenario = std::fs::read_to_string(repo().join("scenarios/pulse_table.toml"))
        .unwrap()
        .replace("file = \"pulses/barrier_like.csv\"", "file = \"ds\"")
        .replace("column = \"a1_m_per_s2\"\n", "")
        .replace("unit = \"m_per_s2\"\n", "")
        .replace("t_end_s = 0.1", "t_end_s = 0.01");
    std::fs::write(here.join("s.toml"), scenario).unwrap();
    let elsewhere = dir.path().join("elsewhere");
    std::fs::create_dir(&elsewhere).unwrap();
    let o = run_args(
        &elsewhere,
        &os(&[
            "run",
            "../scenarios/s.toml",
            "--solver",
            "analytic",
            "--out",
            "o",
        ]),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // the prescribed a1 is the dataset's vehicle channel: the same at t = 0
    let csv = std::fs::read_to_string(elsewhere.join("o/pulse_table/analytic.csv")).unwrap();
    assert!(csv.lines().count() > 10, "a whole history");
}

// ---------------------------------------------------------------------
// Special files: no reader blocks or streams without end
// ---------------------------------------------------------------------

/// Each reader of the tool against a FIFO with no writer, a device, a
/// directory and a symbolic-link loop: refused at once, naming the file.
#[test]
fn regress_special_files_are_refused_by_every_reader() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    mkfifo(&d.join("fifo.toml"));
    mkfifo(&d.join("fifo.csv"));
    symlink_loop(&d.join("loop.toml"));
    symlink_loop(&d.join("loop.csv"));
    std::fs::create_dir(d.join("folder.csv")).unwrap();
    short_scenario(&d.join("good.toml"), "good");
    let o = run_args(
        d,
        &os(&["run", "good.toml", "--solver", "analytic", "--out", "o"]),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let good_csv = "o/good/analytic.csv";
    let cases: Vec<(Vec<&str>, &str, &str)> = vec![
        (vec!["run", "fifo.toml"], "fifo.toml", "FIFO"),
        (vec!["run", "/dev/zero"], "/dev/zero", "character device"),
        (vec!["run", "loop.toml"], "loop.toml", "symbolic links"),
        (vec!["check", "fifo.toml"], "fifo.toml", "FIFO"),
        (vec!["sweep", "fifo.toml"], "fifo.toml", "FIFO"),
        (vec!["sweep", "loop.toml"], "loop.toml", "symbolic links"),
        (
            vec!["hic", "fifo.csv", "--channel", "a"],
            "fifo.csv",
            "FIFO",
        ),
        (
            vec!["hic", "/dev/zero", "--channel", "a"],
            "/dev/zero",
            "character device",
        ),
        (
            vec!["hic", "loop.csv", "--channel", "a"],
            "loop.csv",
            "symbolic links",
        ),
        (
            vec!["hic", "folder.csv", "--channel", "a"],
            "folder.csv",
            "",
        ),
        (vec!["hic", "-", "--channel", "a"], "-", ""),
        (vec!["compare", good_csv, "fifo.csv"], "fifo.csv", "FIFO"),
        (
            vec!["compare", "/dev/urandom", good_csv],
            "/dev/urandom",
            "character device",
        ),
        (
            vec!["compare", good_csv, "loop.csv"],
            "loop.csv",
            "symbolic links",
        ),
        (
            vec![
                "filter",
                "fifo.csv",
                "--cfc",
                "60",
                "--channel",
                "a",
                "-o",
                "f.csv",
            ],
            "fifo.csv",
            "FIFO",
        ),
        (
            vec![
                "filter",
                "loop.csv",
                "--cfc",
                "60",
                "--channel",
                "a",
                "-o",
                "-",
            ],
            "loop.csv",
            "symbolic links",
        ),
        (vec!["merge", "fifo.csv", "--out", "m"], "fifo.csv", ""),
    ];
    for (args, file, kind) in &cases {
        let before = snapshot(d);
        let mut full = args.clone();
        if matches!(args[0], "run" | "check" | "sweep" | "compare") {
            full.extend(["--out", "never"]);
        }
        let o = run_args(d, &os(&full));
        assert_refused(&o, &[file, kind]);
        assert!(
            o.stdout.is_empty() || args[0] != "filter",
            "{args:?}: nothing on stdout"
        );
        assert_eq!(snapshot(d), before, "{args:?}: nothing written");
    }
}

/// A pulse table and a dataset's channel file that are special files, and
/// a dataset folder that loops: refused at once, naming the file.
#[test]
fn regress_special_files_inside_scenarios_and_datasets() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    mkfifo(&d.join("pulse.csv"));
    let scenario = std::fs::read_to_string(repo().join("scenarios/pulse_table.toml"))
        .unwrap()
        .replace("pulses/barrier_like.csv", "pulse.csv");
    std::fs::write(d.join("s.toml"), &scenario).unwrap();
    let o = run_args(d, &os(&["run", "s.toml", "--out", "o"]));
    assert_refused(&o, &["s.toml", "`pulse.file`", "pulse.csv", "FIFO"]);
    std::fs::remove_file(d.join("pulse.csv")).unwrap();
    symlink_loop(&d.join("pulse.csv"));
    let o = run_args(d, &os(&["run", "s.toml", "--out", "o"]));
    assert_refused(&o, &["pulse.csv", "symbolic links"]);
    // a dataset whose channel file is a FIFO
    dataset(d, &d.join("ds"));
    let channel = d.join("ds/Channel/paper.001");
    std::fs::remove_file(&channel).unwrap();
    mkfifo(&channel);
    let o = run_args(d, &os(&["hic", "ds", "--channel", "11HEAD000000ACX0"]));
    assert_refused(&o, &["paper.001", "FIFO"]);
    let o = run_args(
        d,
        &os(&[
            "compare",
            "ds",
            "ds",
            "--channel",
            "11HEAD000000ACX0",
            "--out",
            "c",
        ]),
    );
    assert_refused(&o, &["paper.001", "FIFO"]);
    assert!(!d.join("c").exists());
    let o = run_args(
        d,
        &os(&[
            "filter",
            "ds",
            "--cfc",
            "60",
            "--channel",
            "11HEAD000000ACX0",
            "-o",
            "f",
        ]),
    );
    assert_refused(&o, &["paper.001", "FIFO"]);
    assert!(!d.join("f").exists());
    assert!(!d.join("o").exists());
}

/// Before: a dataset whose channel list `Channel/<stem>.chn` is a FIFO or
/// a folder was said to have "no channel list": the list is there, and the
/// message now names what it is, as for every other file of a dataset.
#[test]
fn regress_a_channel_list_that_is_a_fifo_or_a_folder_is_named_for_what_it_is() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    dataset(d, &d.join("ds"));
    let list = d.join("ds/Channel/paper.chn");
    std::fs::remove_file(&list).unwrap();
    mkfifo(&list);
    let o = run_args(d, &os(&["hic", "ds", "--channel", "11HEAD000000ACX0"]));
    assert_refused(&o, &["paper.chn", "FIFO"]);
    std::fs::remove_file(&list).unwrap();
    std::fs::create_dir(&list).unwrap();
    let o = run_args(d, &os(&["hic", "ds", "--channel", "11HEAD000000ACX0"]));
    assert_refused(&o, &["paper.chn", "a directory"]);
    std::fs::remove_dir(&list).unwrap();
    let o = run_args(d, &os(&["hic", "ds", "--channel", "11HEAD000000ACX0"]));
    assert_refused(&o, &["paper.mme", "no channel list"]);
}

/// Before: `run` and `check` judged only the scenario file as an input of
/// their folder: a pulse table kept in the run's own folder
/// (`o/pulse_table/mine.csv`) was read, then deleted with the folder it
/// replaced. Every file the scenario reads is an input now; the folder that
/// holds one is refused, and the table stays.
#[test]
fn regress_run_and_check_never_replace_a_folder_holding_their_pulse_table() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let table = std::fs::read(repo().join("scenarios/pulses/barrier_like.csv")).unwrap();
    std::fs::write(d.join("pulse.csv"), &table).unwrap();
    let scenario = std::fs::read_to_string(repo().join("scenarios/pulse_table.toml")).unwrap();
    let at = |file: &str| scenario.replace("pulses/barrier_like.csv", file);
    std::fs::write(d.join("first.toml"), at("pulse.csv")).unwrap();
    for (command, out) in [("run", "o"), ("check", "c")] {
        let args = [command, "first.toml", "--out", out];
        let args = if command == "run" {
            [&args[..], &["--solver", "analytic"]].concat()
        } else {
            args.to_vec()
        };
        let o = run_args(d, &os(&args));
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let kept = format!("{out}/pulse_table/mine.csv");
        std::fs::write(d.join(&kept), &table).unwrap();
        std::fs::write(d.join("s.toml"), at(&kept)).unwrap();
        // the case folder (check's reports say the case errored)
        let case = d.join(out).join("pulse_table");
        let before = snapshot(&case);
        let mut again = args.clone();
        again[1] = "s.toml";
        let o = run_args(d, &os(&again));
        assert_eq!(o.status.code(), Some(2), "{command}: {}", stderr(&o));
        assert!(stderr(&o).contains("holds the input"), "{}", stderr(&o));
        assert_eq!(
            std::fs::read(d.join(&kept)).unwrap(),
            table,
            "{command}: the table stays"
        );
        assert_eq!(snapshot(&case), before, "{command}: nothing touched");
    }
}

// ---------------------------------------------------------------------
// Sizes
// ---------------------------------------------------------------------

/// Sparse 10 GB files (no disk used) as a scenario, a CSV, a pulse table
/// and a dataset's channel file: refused by their size before a byte is
/// read, within the memory bound.
#[test]
fn regress_sparse_10_gb_files_are_refused_by_size() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let sparse = |p: &Path| {
        std::fs::File::create(p).unwrap().set_len(10 << 30).unwrap();
    };
    sparse(&d.join("big.toml"));
    sparse(&d.join("big.csv"));
    let o = run_args(d, &os(&["run", "big.toml", "--out", "o"]));
    assert_refused(&o, &["big.toml", "larger than"]);
    let o = run_args(d, &os(&["hic", "big.csv", "--channel", "a"]));
    assert_refused(&o, &["big.csv", "larger than"]);
    let scenario = std::fs::read_to_string(repo().join("scenarios/pulse_table.toml"))
        .unwrap()
        .replace("pulses/barrier_like.csv", "big.csv");
    std::fs::write(d.join("s.toml"), &scenario).unwrap();
    let o = run_args(d, &os(&["run", "s.toml", "--out", "o"]));
    assert_refused(&o, &["`pulse.file`", "big.csv", "larger than"]);
    dataset(d, &d.join("ds"));
    sparse(&d.join("ds/Channel/paper.001"));
    let o = run_args(d, &os(&["hic", "ds", "--channel", "11HEAD000000ACX0"]));
    assert_refused(&o, &["paper.001"]);
    assert!(!d.join("o").exists());
}

/// A count of 1e12 in a dataset's header (samples of a channel, channels
/// of the list) allocates nothing for it: refused, or read for what the
/// file holds, within the memory bound; never a crash.
#[test]
fn regress_huge_counts_in_a_dataset_header_allocate_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    dataset(d, &d.join("ds"));
    let edit = |file: &str, key: &str, value: &str| {
        let path = d.join("ds/Channel").join(file);
        let text = std::fs::read_to_string(&path).unwrap();
        let edited: String = text
            .lines()
            .map(|l| {
                if l.starts_with(key) {
                    format!("{key:<28}:{value}\n")
                } else {
                    format!("{l}\n")
                }
            })
            .collect();
        std::fs::write(&path, edited).unwrap();
    };
    edit("paper.001", "Number of samples", "1000000000000");
    let o = run_args(d, &os(&["hic", "ds", "--channel", "11HEAD000000ACX0"]));
    assert_refused(&o, &["paper.001", "Number of samples"]);
    edit("paper.chn", "Number of channels", "1000000000000");
    let o = run_args(d, &os(&["hic", "ds", "--channel", "11HEAD000000ACX0"]));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("paper.chn"), "{}", stderr(&o));
}

// ---------------------------------------------------------------------
// Path components from data
// ---------------------------------------------------------------------

/// A scenario name with a path component never names a folder outside
/// `--out`; a dataset's channel list naming a file outside the dataset
/// never makes `filter` write outside its output folder.
#[test]
fn regress_path_components_from_data_stay_inside() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for name in ["../escape", "/abs", "a/b", ".."] {
        let text = std::fs::read_to_string(repo().join("scenarios/paper.toml"))
            .unwrap()
            .replace("name = \"paper\"", &format!("name = {name:?}"));
        std::fs::write(d.join("s.toml"), text).unwrap();
        let before = snapshot(d);
        let o = run_args(d, &os(&["run", "s.toml", "--out", "o"]));
        assert_refused(&o, &["s.toml", "`name`"]);
        assert_eq!(snapshot(d), before, "{name}: nothing written");
    }
    // the channel list names `Channel/paper.x/../../../victim.txt`
    let work = d.join("work");
    std::fs::create_dir(&work).unwrap();
    dataset(d, &work.join("ds"));
    // ds/Channel/paper.x/../../../victim.txt is work/victim.txt
    let victim = work.join("victim.txt");
    std::fs::copy(work.join("ds/Channel/paper.002"), &victim).unwrap();
    let untouched = std::fs::read(&victim).unwrap();
    std::fs::create_dir(work.join("ds/Channel/paper.x")).unwrap();
    let chn = work.join("ds/Channel/paper.chn");
    let text = std::fs::read_to_string(&chn).unwrap().replacen(
        "Name of channel 002",
        "Name of channel x/../../../victim.txt",
        1,
    );
    std::fs::write(&chn, text).unwrap();
    let o = run_args(
        &work,
        &os(&[
            "filter",
            "ds",
            "--cfc",
            "60",
            "--channel",
            "11HEAD000000ACX0",
            "-o",
            "f",
        ]),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(
        std::fs::read(&victim).unwrap(),
        untouched,
        "victim.txt untouched"
    );
    assert!(!work.join("f").exists(), "no half-written output");
}

/// `filter CSV -o FILE` replaced any file there (a user's notes, exit 0):
/// an output file carries no marker, so only an earlier filtered CSV of the
/// same columns (its first line the header this filter writes) is
/// replaced; anything else is refused and left as it was.
#[test]
fn regress_filter_csv_never_replaces_a_file_it_did_not_write() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    short_scenario(&d.join("s.toml"), "s");
    let o = run_args(
        d,
        &os(&["run", "s.toml", "--solver", "analytic", "--out", "o"]),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    std::fs::write(d.join("precious.txt"), "my own notes\n").unwrap();
    std::fs::create_dir(d.join("a_folder")).unwrap();
    let filter = |to: &str| {
        run_args(
            d,
            &os(&[
                "filter",
                "o/s/analytic.csv",
                "--cfc",
                "60",
                "--channel",
                "x1_m",
                "-o",
                to,
            ]),
        )
    };
    let before = snapshot(d);
    for target in ["precious.txt", "a_folder"] {
        let o = filter(target);
        assert_refused(&o, &[target, "occupant replaces only its own outputs"]);
        assert_eq!(snapshot(d), before, "nothing written or deleted");
    }
    // a new file is written, and the filter's own output may be replaced
    let o = filter("filtered.csv");
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let first = std::fs::read(d.join("filtered.csv")).unwrap();
    let o = filter("filtered.csv");
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(std::fs::read(d.join("filtered.csv")).unwrap(), first);
    assert_eq!(
        std::fs::read_to_string(d.join("precious.txt")).unwrap(),
        "my own notes\n"
    );
}

/// `filter DATASET` dropped, silently, what the dataset's folders held
/// beyond the dataset (a photo beside the `.mme`, a README and an unlisted
/// channel file in `Channel/`) and said only "wrote". They are not copied
/// (they are not the dataset, and could be anything of any size), and the
/// output names each of them.
#[test]
fn regress_filter_dataset_names_what_it_does_not_copy() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    dataset(d, &d.join("ds"));
    std::fs::write(d.join("ds/photo.jpg"), [0xff, 0xd8, 0x00, 0x10]).unwrap();
    std::fs::write(d.join("ds/Channel/README.txt"), "lab notes").unwrap();
    std::fs::write(d.join("ds/Channel/paper.998"), "not listed").unwrap();
    let o = run_args(
        d,
        &os(&[
            "filter",
            "ds",
            "--cfc",
            "60",
            "--channel",
            "11HEAD000000ACX0",
            "-o",
            "filtered",
        ]),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("not copied"), "{err}");
    for name in ["photo.jpg", "Channel/README.txt", "Channel/paper.998"] {
        assert!(err.contains(name), "{name} named: {err}");
        assert!(!d.join("filtered").join(name).exists(), "{name} not copied");
    }
    // the dataset's own files are all there
    for e in std::fs::read_dir(d.join("ds/Channel")).unwrap().flatten() {
        let name = e.file_name().into_string().unwrap();
        if name.starts_with("paper.") && name != "paper.998" {
            assert!(d.join("filtered/Channel").join(&name).exists(), "{name}");
        }
    }
}
