//! Property-based tests of the one CSV reader: histories the repository
//! itself writes (the analytic solver's own rows, in `analytic.csv`'s
//! columns and number format), mutated at random — lines deleted, swapped
//! or doubled; values made huge, tiny, negative, NaN, infinite or not
//! numbers; random bytes; hostile column names; ragged rows; truncation.
//!
//! Every input must either load, and then hold what the reader promises
//! (finite values, increasing times, unique printable names, one value per
//! row and column), or give a clean error that names the file; nothing
//! panics. 10 000 cases (seeded, so every run tries the same inputs). The
//! test prints how many of the reader's rules the cases reached (run with
//! `-- --nocapture` to see it) and fails if fewer than
//! [`MIN_RULES_REACHED`] are.

use crate::common;
use crate::lab_fixtures;

use occupant::history::csv_header;
use occupant::io::{CsvSeries, read_csv_from, write_row};
use occupant::report::escape::file_stems;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use std::collections::BTreeMap;
use std::path::Path;

/// Cases per run: well under 30 s in the debug profile.
const CASES: u32 = 10_000;
/// Rows of the analytic run the cases draw from.
const BASE_ROWS: usize = 40;
/// The reader's rules the mutations below can break (all but the size
/// bound and the I/O failures, which need a file: see `compare_cli.rs`).
const MIN_RULES_REACHED: usize = 12;

/// The first rows of the paper scenario's analytic run, as `analytic.csv`
/// has them: its header, and each row by the writer the runs use.
fn base_lines() -> Vec<String> {
    let samples = common::analytic_samples(&occupant::Scenario::built_in());
    let mut lines = vec![csv_header().join(",")];
    for s in samples.iter().take(BASE_ROWS) {
        let mut w = csv::Writer::from_writer(Vec::new());
        write_row(&mut w, std::iter::once(s.t_s).chain(s.values())).unwrap();
        let row = String::from_utf8(w.into_inner().unwrap()).unwrap();
        lines.push(row.trim_end().to_owned());
    }
    lines
}

#[derive(Clone, Debug)]
enum Mutation {
    DeleteLine(usize),
    SwapLines(usize, usize),
    DoubleLine(usize),
    SetField(usize, usize, String),
    RenameColumn(usize, String),
    AddField(usize),
    RemoveField(usize),
    InsertBytes(usize, Vec<u8>),
    Truncate(usize),
    CrLf,
}

fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("1e308".to_owned()),
        Just("-1.7976931348623157e308".to_owned()),
        Just("1e400".to_owned()),
        Just("-1e999".to_owned()),
        Just("1e-320".to_owned()),
        Just("-0".to_owned()),
        Just("nan".to_owned()),
        Just("NaN".to_owned()),
        Just("inf".to_owned()),
        Just("-Infinity".to_owned()),
        Just("abc".to_owned()),
        Just(String::new()),
        Just(" ".to_owned()),
        Just("1e".to_owned()),
        Just("0x10".to_owned()),
        Just("1_000".to_owned()),
        Just("\"2.5\"".to_owned()),
        Just("\"unclosed".to_owned()),
        any::<f64>().prop_map(|v| v.to_string()),
        (-1e6..1e6f64).prop_map(|v| format!("{v:e}")),
        (-1e3..0.0f64).prop_map(|v| v.to_string()),
    ]
}

fn hostile_name() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("t_s".to_owned()),
        Just("x1_m".to_owned()),
        Just(String::new()),
        Just("  ".to_owned()),
        Just("../../../escaped".to_owned()),
        Just("/abs".to_owned()),
        Just("a|b".to_owned()),
        Just("\"a\nb\"".to_owned()),
        Just("tab\there".to_owned()),
        Just("\"quoted,comma\"".to_owned()),
        Just("θ₂ [rad]".to_owned()),
        Just("y".repeat(300)),
        "[ -~]{0,12}",
    ]
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        any::<usize>().prop_map(Mutation::DeleteLine),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Mutation::SwapLines(a, b)),
        any::<usize>().prop_map(Mutation::DoubleLine),
        (any::<usize>(), any::<usize>(), value()).prop_map(|(l, f, v)| Mutation::SetField(l, f, v)),
        (any::<usize>(), hostile_name()).prop_map(|(f, n)| Mutation::RenameColumn(f, n)),
        any::<usize>().prop_map(Mutation::AddField),
        any::<usize>().prop_map(Mutation::RemoveField),
        (any::<usize>(), prop::collection::vec(any::<u8>(), 1..4))
            .prop_map(|(p, b)| Mutation::InsertBytes(p, b)),
        any::<usize>().prop_map(Mutation::Truncate),
        Just(Mutation::CrLf),
    ]
}

/// Applies the mutations to rows `start..start + len` of the base (and
/// its header), giving the bytes of a file.
fn mutate(base: &[String], start: usize, len: usize, mutations: &[Mutation]) -> Vec<u8> {
    let mut lines: Vec<String> = std::iter::once(base[0].clone())
        .chain(base[1..].iter().skip(start).take(len).cloned())
        .collect();
    let mut bytes_edits = Vec::new();
    for m in mutations {
        let n = lines.len();
        match m {
            Mutation::DeleteLine(i) if n > 0 => {
                lines.remove(i % n);
            }
            Mutation::SwapLines(a, b) if n > 0 => lines.swap(a % n, b % n),
            Mutation::DoubleLine(i) if n > 0 => {
                let line = lines[i % n].clone();
                lines.insert(i % n, line);
            }
            Mutation::SetField(l, f, v) if n > 1 => {
                let line = &mut lines[1 + l % (n - 1)];
                let mut fields: Vec<String> = line.split(',').map(str::to_owned).collect();
                let k = f % fields.len();
                fields[k] = v.clone();
                *line = fields.join(",");
            }
            Mutation::RenameColumn(f, name) if n > 0 => {
                let mut fields: Vec<String> = lines[0].split(',').map(str::to_owned).collect();
                let k = f % fields.len();
                fields[k] = name.clone();
                lines[0] = fields.join(",");
            }
            Mutation::AddField(l) if n > 0 => lines[l % n].push_str(",1"),
            Mutation::RemoveField(l) if n > 0 => {
                let line = &mut lines[l % n];
                if let Some(cut) = line.rfind(',') {
                    line.truncate(cut);
                }
            }
            Mutation::InsertBytes(..) | Mutation::Truncate(_) | Mutation::CrLf => {
                bytes_edits.push(m.clone());
            }
            _ => {}
        }
    }
    let mut bytes = (lines.join("\n") + "\n").into_bytes();
    for m in bytes_edits {
        match m {
            Mutation::InsertBytes(p, b) => {
                let at = p % (bytes.len() + 1);
                bytes.splice(at..at, b);
            }
            Mutation::Truncate(p) => bytes.truncate(p % (bytes.len() + 1)),
            Mutation::CrLf => {
                bytes = String::from_utf8_lossy(&bytes)
                    .replace('\n', "\r\n")
                    .into_bytes();
            }
            _ => unreachable!("line edits are done"),
        }
    }
    bytes
}

/// What a loaded history must hold.
fn check_loaded(s: &CsvSeries) -> Result<(), TestCaseError> {
    prop_assert!(s.times.len() >= 2, "two rows at least");
    prop_assert!(s.times.iter().all(|t| t.is_finite()), "finite times");
    prop_assert!(s.times.windows(2).all(|w| w[1] > w[0]), "increasing times");
    let mut names: Vec<&str> = s.names().collect();
    for (name, values) in &s.columns {
        prop_assert_eq!(
            values.len(),
            s.times.len(),
            "column {} has a value a row",
            name
        );
        prop_assert!(
            values.iter().all(|v| v.is_finite()),
            "column {} finite",
            name
        );
        prop_assert!(!name.is_empty() && !name.chars().any(char::is_control));
        prop_assert!(name != "t_s");
    }
    names.sort_unstable();
    let count = names.len();
    names.dedup();
    prop_assert_eq!(names.len(), count, "unique names");
    // what the tools do next with a history does not panic either: HIC and
    // the filter on a uniform file, the figure of a comparison
    if let (Ok(dt), Some((_, first))) = (s.uniform_period(), s.columns.first()) {
        let _ = occupant::injury::hic::HeadFigures::of(s.times[0], dt, first);
        let _ = occupant::injury::cfc::filter(occupant::injury::cfc::Cfc::Cfc60, dt, first);
    }
    if let Some((name, first)) = s.columns.first()
        && s.times.len().is_multiple_of(4)
    {
        let _ = occupant::report::plots::pair_figure(name, &s.times, first, first);
    }
    let stems = file_stems(&s.names().collect::<Vec<_>>());
    prop_assert!(
        stems
            .iter()
            .all(|f| !f.is_empty() && !f.contains('/') && !f.starts_with('.'))
    );
    occupant::compare::Coverage::judge(&s.times, &s.times, false)
        .map_err(|e| TestCaseError::fail(e.to_string()))?;
    Ok(())
}

#[test]
fn regress_mutated_histories_load_or_fail_cleanly() {
    let base = base_lines();
    let started = std::time::Instant::now();
    let config = Config {
        cases: CASES,
        failure_persistence: None,
        ..Config::default()
    };
    // seeded: the same inputs on every run and machine
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &[7; 32]);
    let mut runner = TestRunner::new_with_rng(config, rng);
    let rules: std::cell::RefCell<BTreeMap<&'static str, usize>> = Default::default();
    let loaded = std::cell::Cell::new(0usize);
    let strategy = (
        0..BASE_ROWS,
        0..12usize,
        prop::collection::vec(mutation(), 0..5),
    );
    let result = runner.run(&strategy, |(start, len, mutations)| {
        let bytes = mutate(&base, start, len, &mutations);
        match read_csv_from(bytes.as_slice(), Path::new("fuzz.csv")) {
            Ok(series) => {
                loaded.set(loaded.get() + 1);
                check_loaded(&series)?;
            }
            Err(e) => {
                let text = e.to_string();
                prop_assert!(text.starts_with("fuzz.csv: "), "names the file: {}", text);
                *rules.borrow_mut().entry(e.kind.rule()).or_default() += 1;
            }
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    let rules = rules.into_inner();
    println!(
        "csv fuzz: {CASES} cases in {:.2} s: {} loaded, {} refused, {} distinct rules reached:",
        started.elapsed().as_secs_f64(),
        loaded.get(),
        rules.values().sum::<usize>(),
        rules.len()
    );
    for (rule, count) in &rules {
        println!("  {rule}: {count}");
    }
    assert!(
        rules.len() >= MIN_RULES_REACHED,
        "only {} rules reached: {rules:?}",
        rules.len()
    );
    assert!(loaded.get() > 0, "some inputs must load");
}

/// A channel number for the list: valid ones, and what an attacker or a
/// sloppy writer puts there (issue 19: paths, too few or many digits).
fn channel_number(own: &'static str) -> impl Strategy<Value = String> {
    prop_oneof![
        12 => Just(own.to_owned()),
        1 => (1u32..=999).prop_map(|n| format!("{n:03}")),
        1 => Just("002".to_owned()),
        1 => Just("x/../../../victim.txt".to_owned()),
        1 => Just("../005".to_owned()),
        1 => Just("000".to_owned()),
        1 => Just("5".to_owned()),
        1 => Just("0005".to_owned()),
        1 => "[0-9a-z./ ]{0,8}",
    ]
}

/// `Time of first sample` and `Sampling interval` texts, among them the
/// axes whose t0 + k·dt do not increase in 64-bit floats.
fn time_header() -> impl Strategy<Value = (String, String)> {
    let t0 = prop_oneof![
        Just("-0.0005".to_owned()),
        Just("1e12".to_owned()),
        Just("1e15".to_owned()),
        Just("-1e300".to_owned()),
        (-1e3f64..1e3).prop_map(|v| format!("{v:e}")),
        Just("NOVALUE".to_owned()),
        Just(String::new()),
    ];
    let dt = prop_oneof![
        Just("0.0001".to_owned()),
        Just("1e-5".to_owned()),
        Just("0".to_owned()),
        Just("-1e-4".to_owned()),
        Just("1e-300".to_owned()),
        (1e-7f64..1e-2).prop_map(|v| format!("{v:e}")),
    ];
    (t0, dt)
}

/// Replaces the line of `path` that starts with `name` by `line`.
fn set_line(path: &Path, name: &str, line: &str) {
    let bytes = std::fs::read(path).unwrap();
    let mut out = Vec::new();
    for l in bytes.split_inclusive(|&b| b == b'\n') {
        if l.starts_with(name.as_bytes()) {
            out.extend_from_slice(line.as_bytes());
            out.extend_from_slice(b"\r\n");
        } else {
            out.extend_from_slice(l);
        }
    }
    std::fs::write(path, out).unwrap();
}

/// The ISO-MME reader on the lab fixture with its channel list and time
/// axis mutated (issue 19's cases among them): a dataset opens and reads,
/// and then every channel file lies in its `Channel` folder and is named
/// `<test>.NNN`, each code and number is listed once and a read axis
/// strictly increases; or it fails with an error that names a file of the
/// dataset. Nothing panics.
#[test]
fn regress_mutated_datasets_open_or_fail_cleanly() {
    use occupant::io::iso_mme::Dataset;
    let scratch = tempfile::tempdir().unwrap();
    let config = Config {
        cases: 300,
        failure_persistence: None,
        ..Config::default()
    };
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &[21; 32]);
    let mut runner = TestRunner::new_with_rng(config, rng);
    let rules: std::cell::RefCell<BTreeMap<&'static str, usize>> = Default::default();
    let strategy = (
        channel_number("005"),
        channel_number("007"),
        prop::bool::weighted(0.1),
        time_header(),
    );
    let result = runner.run(&strategy, |(n5, n7, duplicate, (t0, dt))| {
        let case = tempfile::tempdir_in(scratch.path()).unwrap();
        let ds = lab_fixtures::copy("LAB01", case.path());
        let chn = ds.join("Channel/LAB01.chn");
        set_line(
            &chn,
            "Name of channel 005",
            &format!("Name of channel {n5}\t:11HEAD0000H3ACRA / resultant"),
        );
        let code7 = if duplicate {
            "11HEAD0000H3ACXP"
        } else {
            "11HEAD0000H3ACYC"
        };
        set_line(
            &chn,
            "Name of channel 007",
            &format!("Name of channel {n7}\t:{code7} / seventh"),
        );
        let ch5 = ds.join("Channel/LAB01.005");
        set_line(
            &ch5,
            "Time of first sample",
            &format!("Time of first sample :{t0}"),
        );
        set_line(
            &ch5,
            "Sampling interval",
            &format!("Sampling interval :{dt}"),
        );
        let refused = |e: &occupant::io::MmeError| -> Result<(), TestCaseError> {
            prop_assert!(
                e.file.starts_with(&ds),
                "names a file of the dataset: {}",
                e
            );
            *rules.borrow_mut().entry(e.kind.rule()).or_default() += 1;
            Ok(())
        };
        let mut set = match Dataset::open(&ds) {
            Ok(set) => set,
            Err(e) => return refused(&e),
        };
        let folder = ds.join("Channel");
        for (i, c) in set.channels.iter().enumerate() {
            prop_assert_eq!(c.file.parent(), Some(folder.as_path()));
            let ext = c.file.extension().and_then(|e| e.to_str()).unwrap_or("");
            prop_assert!(
                ext.len() == 3 && ext.bytes().all(|b| b.is_ascii_digit()),
                "{:?}",
                c.file
            );
            prop_assert!(
                set.channels[..i]
                    .iter()
                    .all(|o| o.code != c.code && o.file != c.file)
            );
        }
        match set.read_stated(&["11HEAD0000H3ACRA".to_owned()]) {
            Ok(series) => {
                prop_assert!(series.times.windows(2).all(|w| w[1] > w[0]));
            }
            Err(e) => refused(&e)?,
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    let rules = rules.into_inner();
    println!("iso-mme fuzz: rules reached: {rules:?}");
    for rule in [
        "bad channel number",
        "duplicate channel code",
        "time does not increase",
    ] {
        assert!(rules.contains_key(rule), "{rule} never reached: {rules:?}");
    }
}
