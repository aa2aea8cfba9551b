//! Property-based tests of the scenario reader: the repository's own
//! scenario files, mutated at random — lines deleted, swapped or doubled;
//! values made huge, tiny, negative, NaN, of the wrong type; random bytes;
//! hostile names; truncation.
//!
//! Every input must either load, and then build a model, pass or fail the
//! checks before a run cleanly, and run its first 5 ms or stop with a clean
//! error; or give a clean, one-line, bounded error that names the file.
//! Nothing panics. 10 000 cases (seeded, so every run tries the same
//! inputs). The test prints how many distinct rules the errors reached (a
//! rule: the error's kind and key with the values taken out of its text;
//! run with `-- --nocapture`) and fails if fewer than [`MIN_RULES_REACHED`]
//! are.

use occupant::model::Model;
use occupant::scenario::{Scenario, ScenarioError};
use occupant::simulate::{Keep, simulate};
use occupant::solver::SolverKind;
use occupant::solver::Solvers;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

const CASES: u32 = 10_000;
/// Distinct rules the mutations below reach at the least.
const MIN_RULES_REACHED: usize = 40;

fn scenario_texts() -> Vec<(PathBuf, String)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|p| {
            let text = std::fs::read_to_string(&p).unwrap();
            (p, text)
        })
        .collect()
}

#[derive(Clone, Debug)]
enum Mutation {
    DeleteLine(usize),
    SwapLines(usize, usize),
    DoubleLine(usize),
    SetValue(usize, String),
    RenameKey(usize, String),
    InsertBytes(usize, Vec<u8>),
    Truncate(usize),
}

fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("1e308".to_owned()),
        Just("-1e308".to_owned()),
        Just("1e-308".to_owned()),
        Just("1e-300".to_owned()),
        Just("5e-324".to_owned()),
        Just("0".to_owned()),
        Just("0.0".to_owned()),
        Just("-0.0".to_owned()),
        Just("-1".to_owned()),
        Just("nan".to_owned()),
        Just("inf".to_owned()),
        Just("-inf".to_owned()),
        Just("1e20".to_owned()),
        Just("1e-20".to_owned()),
        Just("9223372036854775807".to_owned()),
        Just("\"text\"".to_owned()),
        Just("\"../../escaped\"".to_owned()),
        Just("\"a|b\"".to_owned()),
        Just(format!("\"{}\"", "n".repeat(300))),
        Just("\"\"".to_owned()),
        Just("true".to_owned()),
        Just("[1, 2]".to_owned()),
        Just("[[0.0, 0.0], [0.0, 0.0], [0.0, 0.0]]".to_owned()),
        Just("[[1e160, 0.0], [2e160, 1e160], [1e160, 2e160]]".to_owned()),
        Just("{ a = 1 }".to_owned()),
        Just("\"half_sine\"".to_owned()),
        Just("\"table\"".to_owned()),
        any::<f64>().prop_map(|v| format!("{v:?}")),
        (-1e3..1e3f64).prop_map(|v| format!("{v:?}")),
        (1e-12..1e-1f64).prop_map(|v| format!("{v:e}")),
    ]
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let line = 0..80usize;
    prop_oneof![
        1 => line.clone().prop_map(Mutation::DeleteLine),
        1 => (line.clone(), line.clone()).prop_map(|(a, b)| Mutation::SwapLines(a, b)),
        1 => line.clone().prop_map(Mutation::DoubleLine),
        4 => (line.clone(), value()).prop_map(|(l, v)| Mutation::SetValue(l, v)),
        1 => (line.clone(), "[a-z_.]{1,20}").prop_map(|(l, k)| Mutation::RenameKey(l, k)),
        1 => (0..4000usize, proptest::collection::vec(any::<u8>(), 1..8))
            .prop_map(|(at, b)| Mutation::InsertBytes(at, b)),
        1 => (0..4000usize).prop_map(Mutation::Truncate),
    ]
}

fn apply(text: &str, mutations: &[Mutation]) -> Vec<u8> {
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    let mut bytes: Option<Vec<u8>> = None;
    for m in mutations {
        let n = lines.len().max(1);
        match m {
            Mutation::DeleteLine(i) if !lines.is_empty() => {
                lines.remove(i % n);
            }
            Mutation::SwapLines(a, b) if !lines.is_empty() => lines.swap(a % n, b % n),
            Mutation::DoubleLine(i) if !lines.is_empty() => {
                let l = lines[i % n].clone();
                lines.insert(i % n, l);
            }
            Mutation::SetValue(i, v) if !lines.is_empty() => {
                let l = &mut lines[i % n];
                if let Some((key, _)) = l.split_once('=') {
                    *l = format!("{key}= {v}");
                }
            }
            Mutation::RenameKey(i, k) if !lines.is_empty() => {
                let l = &mut lines[i % n];
                if let Some((_, rest)) = l.split_once('=') {
                    *l = format!("{k} ={rest}");
                }
            }
            Mutation::InsertBytes(at, b) => {
                let mut all = bytes
                    .take()
                    .unwrap_or_else(|| lines.join("\n").into_bytes());
                let at = at % (all.len() + 1);
                all.splice(at..at, b.iter().copied());
                bytes = Some(all);
            }
            Mutation::Truncate(at) => {
                let mut all = bytes
                    .take()
                    .unwrap_or_else(|| lines.join("\n").into_bytes());
                all.truncate(at % (all.len() + 1));
                bytes = Some(all);
            }
            _ => {}
        }
    }
    bytes.unwrap_or_else(|| lines.join("\n").into_bytes())
}

/// The rule an error breaks: its kind and key, with the rule's text
/// stripped of the values (numbers, quoted strings), so two values breaking
/// one rule count once. An unknown key counts by its table, a syntax error
/// by its kind of mistake.
fn rule_of(e: &ScenarioError) -> String {
    let strip = |text: &str| {
        let mut out = String::new();
        let mut quoted = false;
        for c in text.chars() {
            match c {
                '"' | '`' => quoted = !quoted,
                _ if quoted => {}
                '0'..='9' | '.' | '-' | '+' => {
                    if !out.ends_with('#') {
                        out.push('#');
                    }
                }
                _ => out.push(c),
            }
        }
        out
    };
    let table = |key: &str| key.rsplit_once('.').map_or("", |t| t.0).to_owned();
    match e {
        ScenarioError::Read { .. } => "read".to_owned(),
        ScenarioError::Syntax { message, .. } => format!("syntax: {}", strip(message)),
        ScenarioError::UnknownKey { key, .. } => format!("unknown key in [{}]", table(key)),
        ScenarioError::Missing { key, .. } => format!("missing {}", strip(key)),
        ScenarioError::Invalid { key, rule, .. } | ScenarioError::InvalidAt { key, rule, .. } => {
            format!("{}: {}", strip(key), strip(rule))
        }
    }
}

#[test]
fn every_mutated_scenario_loads_or_is_refused_cleanly() {
    let texts = scenario_texts();
    let dir = tempfile::tempdir().unwrap();
    let mut runner = TestRunner::new_with_rng(
        Config {
            cases: CASES,
            failure_persistence: None,
            ..Config::default()
        },
        TestRng::from_seed(RngAlgorithm::ChaCha, &[7; 32]),
    );
    let rules = std::cell::RefCell::new(BTreeSet::new());
    let loaded = std::cell::Cell::new(0usize);
    let ran_into_errors = std::cell::Cell::new(0usize);
    let strategy = (0..texts.len(), proptest::collection::vec(mutation(), 1..4));
    runner
        .run(&strategy, |(which, mutations)| {
            let (path, text) = &texts[which];
            let bytes = apply(text, &mutations);
            // the table pulse's file is relative to the scenario: keep the
            // mutated text beside the repository's scenarios' folder layout
            let file = path.with_file_name("fuzzed.toml");
            let result = match String::from_utf8(bytes.clone()) {
                Ok(text) => Scenario::parse(&text, &file),
                Err(_) => {
                    let f = dir.path().join("bytes.toml");
                    std::fs::write(&f, &bytes).unwrap();
                    Scenario::load(&f)
                }
            };
            match result {
                Ok(s) => {
                    loaded.set(loaded.get() + 1);
                    let model = Model::from_scenario(&s);
                    let kinds = [SolverKind::Analytic, SolverKind::Engine];
                    match occupant::solver::limits::check(&s, &model, &kinds) {
                        Err(e) => {
                            let m = e.to_string();
                            prop_assert!(m.contains("fuzzed.toml"), "names the file: {m}");
                            rules.borrow_mut().insert(rule_of(&e));
                        }
                        Ok(()) => {
                            // and it runs, or stops with a clean error: the
                            // first 5 ms, the engine for one case in 20
                            let mut short = s.clone();
                            short.simulation.t_end_s = short.simulation.t_end_s.min(5e-3);
                            short.simulation.output_interval_s = short
                                .simulation
                                .output_interval_s
                                .min(short.simulation.t_end_s);
                            short.analytic.dt_s = short.analytic.dt_s.min(short.simulation.t_end_s);
                            short.engine.dt_s = short.engine.dt_s.min(short.simulation.t_end_s);
                            let selection = if loaded.get().is_multiple_of(20) {
                                Solvers::Both
                            } else {
                                Solvers::Analytic
                            };
                            if let Err(e) = simulate(&short, selection, None, Keep::Figures) {
                                let m = e.to_string();
                                prop_assert!(!m.is_empty() && !m.contains('\n'), "{m}");
                                ran_into_errors.set(ran_into_errors.get() + 1);
                            }
                        }
                    }
                }
                Err(e) => {
                    let m = e.to_string();
                    prop_assert!(
                        m.contains("fuzzed.toml") || m.contains("bytes.toml"),
                        "names the file: {m}"
                    );
                    prop_assert!(m.len() < 2000, "bounded message: {} bytes", m.len());
                    prop_assert!(!m.contains('\n'), "one line: {m}");
                    rules.borrow_mut().insert(rule_of(&e));
                }
            }
            Ok(())
        })
        .unwrap();
    let reached = rules.borrow().len();
    println!(
        "scenario fuzzing: {CASES} cases, {} loaded ({} of them stopped by a run-time error), {reached} distinct rules reached",
        loaded.get(),
        ran_into_errors.get()
    );
    assert!(reached >= MIN_RULES_REACHED, "{reached} rules reached");
}

// ---------------------------------------------------------------------
// Sweep files, and the sweep folders `merge` and `--resume` read back.

/// Mutated sweep files, seeded.
const SWEEP_CASES: u32 = 2_000;
/// Mutated sweep parts (`runs.csv`, `summary.json`), for `merge` and
/// `--resume` each.
const PART_CASES: u32 = 300;
/// Distinct rules the sweep-file mutations reach at the least.
const MIN_SWEEP_RULES_REACHED: usize = 20;

const LHS_SWEEP: &str = r#"name = "lhs"
base = "base.toml"
design = "latin_hypercube"
samples = 8
seed = 3
[[parameter]]
key = "occupant.neck_stiffness_n_m_per_rad"
from = 150.0
to = 300.0
spacing = "log"
[[parameter]]
key = "panel.instrument_panel.dy_m"
from = -0.02
to = 0.02
"#;

fn sweep_texts() -> Vec<String> {
    let example = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/sweeps/neck_vs_head.toml"),
    )
    .unwrap()
    .replace("\"../paper_impact.toml\"", "\"base.toml\"");
    vec![example, LHS_SWEEP.to_owned()]
}

fn sweep_value() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => value(),
        1 => Just("\"panel.instrument_panel.dx_m\"".to_owned()),
        1 => Just("\"panel.nowhere.dx_m\"".to_owned()),
        1 => Just("\"occupant.\\nhead_mass_kg\"".to_owned()),
        1 => Just("\"=HYPERLINK(1)\"".to_owned()),
        1 => Just("\"../../x\"".to_owned()),
        1 => Just("\"latin_hypercube\"".to_owned()),
        1 => Just("\"grid\"".to_owned()),
        1 => Just("\"both\"".to_owned()),
        1 => Just("1000000".to_owned()),
        1 => Just("[]".to_owned()),
        1 => Just("[1e308, -1e308]".to_owned()),
    ]
}

fn sweep_mutation() -> impl Strategy<Value = Mutation> {
    let line = 0..30usize;
    prop_oneof![
        1 => line.clone().prop_map(Mutation::DeleteLine),
        1 => (line.clone(), line.clone()).prop_map(|(a, b)| Mutation::SwapLines(a, b)),
        1 => line.clone().prop_map(Mutation::DoubleLine),
        4 => (line.clone(), sweep_value()).prop_map(|(l, v)| Mutation::SetValue(l, v)),
        1 => (line.clone(), "[a-z_.]{1,12}").prop_map(|(l, k)| Mutation::RenameKey(l, k)),
        1 => (0..1000usize, proptest::collection::vec(any::<u8>(), 1..8))
            .prop_map(|(at, b)| Mutation::InsertBytes(at, b)),
        1 => (0..1000usize).prop_map(Mutation::Truncate),
    ]
}

fn seeded(seed: u8, cases: u32) -> TestRunner {
    TestRunner::new_with_rng(
        Config {
            cases,
            failure_persistence: None,
            ..Config::default()
        },
        TestRng::from_seed(RngAlgorithm::ChaCha, &[seed; 32]),
    )
}

/// A clean refusal: one line, bounded, naming a file of the case.
fn refused_cleanly(e: &occupant::sweep::SweepError, names: &[&str]) -> Result<(), TestCaseError> {
    let m = occupant::sweep::one_line(e);
    prop_assert!(
        names.iter().any(|n| m.contains(n)),
        "names the file ({names:?}): {m}"
    );
    prop_assert!(m.len() < 4000, "bounded message: {} bytes", m.len());
    prop_assert!(!e.to_string().contains('\n'), "one line: {e}");
    Ok(())
}

/// The rule a sweep error breaks: its kind and key, values taken out.
fn sweep_rule_of(e: &occupant::sweep::SweepError) -> String {
    let m = occupant::sweep::one_line(e);
    let mut out = String::new();
    let mut quoted = false;
    for c in m.chars() {
        match c {
            '"' | '`' => quoted = !quoted,
            _ if quoted => {}
            '0'..='9' | '.' | '-' | '+' => {
                if !out.ends_with('#') {
                    out.push('#');
                }
            }
            _ => out.push(c),
        }
    }
    let kind = format!("{e:?}");
    format!("{} {out}", kind.split([' ', '{', '(']).next().unwrap_or(""))
}

#[test]
fn every_mutated_sweep_file_loads_or_is_refused_cleanly() {
    use occupant::sweep::{Shard, Sweep, SweepFile};
    let texts = sweep_texts();
    let dir = tempfile::tempdir().unwrap();
    let base = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper_impact.toml"),
    )
    .unwrap()
    .replace("t_end_s = 0.1", "t_end_s = 0.005");
    std::fs::write(dir.path().join("base.toml"), base).unwrap();
    let file = dir.path().join("sweep.toml");
    let rules = std::cell::RefCell::new(BTreeSet::new());
    let loaded = std::cell::Cell::new(0usize);
    let strategy = (
        0..texts.len(),
        proptest::collection::vec(sweep_mutation(), 1..4),
    );
    seeded(11, SWEEP_CASES)
        .run(&strategy, |(which, mutations)| {
            let bytes = apply(&texts[which], &mutations);
            std::fs::write(&file, &bytes).unwrap();
            let parsed = match String::from_utf8(bytes) {
                Ok(text) => SweepFile::parse(&text, &file),
                Err(_) => SweepFile::load(&file),
            };
            let result = match parsed {
                Err(e) => Err(e),
                // every value is checked on the base: a small design only
                Ok(f) if f.design.len() <= 64 => Sweep::load(&file).and_then(|s| {
                    s.validate(Shard::WHOLE)?;
                    Ok(s)
                }),
                Ok(_) => return Ok(()),
            };
            match result {
                Ok(s) => {
                    loaded.set(loaded.get() + 1);
                    // its first run gives a row, ok or error
                    let row = s.run(0);
                    prop_assert!(
                        row.line.ends_with(b"\n")
                            && !row.line[..row.line.len() - 1].contains(&b'\n')
                    );
                    // what goes into runs.csv's header is a plain key
                    for key in s.keys() {
                        prop_assert!(
                            key.chars()
                                .all(|c| c.is_ascii_alphanumeric() || "._- ".contains(c)),
                            "{key:?}"
                        );
                    }
                }
                Err(e) => {
                    refused_cleanly(&e, &["sweep.toml", "base.toml"])?;
                    rules.borrow_mut().insert(sweep_rule_of(&e));
                }
            }
            Ok(())
        })
        .unwrap();
    let reached = rules.borrow().len();
    println!(
        "sweep file fuzzing: {SWEEP_CASES} cases, {} loaded, {reached} distinct rules reached",
        loaded.get()
    );
    assert!(
        reached >= MIN_SWEEP_RULES_REACHED,
        "{reached} rules reached"
    );
}

const PART_SWEEP: &str = r#"name = "part"
base = "base.toml"
[[parameter]]
key = "vehicle.speed_m_per_s"
values = [12.0, 13.0, 14.0]
[[parameter]]
key = "occupant.head_mass_kg"
values = [5.0, 6.0]
"#;

fn part_mutation() -> impl Strategy<Value = Mutation> {
    let line = 0..40usize;
    let cell = prop_oneof![
        Just("\"x\"".to_owned()),
        Just("\"../../escaped\"".to_owned()),
        Just("0".to_owned()),
        Just("-1".to_owned()),
        Just("18446744073709551615".to_owned()),
        Just("[]".to_owned()),
        Just("null".to_owned()),
        Just("1e308".to_owned()),
        Just("\"grid\"".to_owned()),
        Just("\"latin_hypercube\"".to_owned()),
    ];
    prop_oneof![
        2 => line.clone().prop_map(Mutation::DeleteLine),
        2 => (line.clone(), line.clone()).prop_map(|(a, b)| Mutation::SwapLines(a, b)),
        1 => line.clone().prop_map(Mutation::DoubleLine),
        2 => (line.clone(), cell).prop_map(|(l, v)| Mutation::SetValue(l, v)),
        2 => (0..3000usize, proptest::collection::vec(
            prop_oneof![Just(b','), Just(b'"'), Just(b'\n'), Just(b'\r'), Just(b'1'), Just(0u8), any::<u8>()],
            1..6,
        ))
        .prop_map(|(at, b)| Mutation::InsertBytes(at, b)),
        1 => (0..3000usize).prop_map(Mutation::Truncate),
    ]
}

/// `runs.csv` rows of a folder, checked as a merged or resumed folder must
/// be: every run once, in order, with the design's values.
fn check_rows(folder: &Path, reference: &[csv::StringRecord]) -> Result<(), TestCaseError> {
    let mut r = csv::Reader::from_path(folder.join("runs.csv")).unwrap();
    let rows: Vec<csv::StringRecord> = r.records().map(Result::unwrap).collect();
    prop_assert_eq!(rows.len(), reference.len());
    for (row, want) in rows.iter().zip(reference) {
        let first = |r: &csv::StringRecord| r.iter().take(3).map(str::to_owned).collect::<Vec<_>>();
        prop_assert_eq!(first(row), first(want), "run and values");
    }
    Ok(())
}

fn copy_folder(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    // the marker too: a folder copied whole stays the sweep's own
    for name in ["runs.csv", "summary.json", ".occupant-output"] {
        std::fs::copy(from.join(name), to.join(name)).unwrap();
    }
}

#[test]
fn every_mutated_sweep_part_merges_resumes_or_is_refused_cleanly() {
    use occupant::sweep::{Options, Shard, merge::merge, sweep};
    let dir = tempfile::tempdir().unwrap();
    let base =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper.toml"))
            .unwrap()
            .replace("t_end_s = 0.1", "t_end_s = 0.002");
    std::fs::write(dir.path().join("base.toml"), base).unwrap();
    let file = dir.path().join("sweep.toml");
    std::fs::write(&file, PART_SWEEP).unwrap();
    let options = |out: &Path, shard: Shard, resume: bool| Options {
        sweep: file.clone(),
        out: out.to_owned(),
        jobs: Some(1),
        shard,
        resume,
    };
    let whole = dir.path().join("whole");
    sweep(&options(&whole, Shard::WHOLE, false), &|_| {}).unwrap();
    let reference: Vec<csv::StringRecord> = csv::Reader::from_path(whole.join("part/runs.csv"))
        .unwrap()
        .records()
        .map(Result::unwrap)
        .collect();
    let parts: Vec<PathBuf> = (1..=2)
        .map(|k| {
            let out = dir.path().join(format!("p{k}"));
            sweep(&options(&out, Shard { index: k, count: 2 }, false), &|_| {}).unwrap();
            out.join("part")
        })
        .collect();
    let texts = |p: &Path| -> [String; 2] {
        ["runs.csv", "summary.json"].map(|n| std::fs::read_to_string(p.join(n)).unwrap())
    };
    let originals = [texts(&parts[0]), texts(&whole.join("part"))];
    let case = dir.path().join("case");
    let counts = std::cell::RefCell::new([0usize; 4]);
    // (which file: runs.csv or summary.json; merge or resume)
    let strategy = (
        0..2usize,
        0..2usize,
        proptest::collection::vec(part_mutation(), 1..4),
    );
    seeded(5, 2 * PART_CASES)
        .run(&strategy, |(which, mode, mutations)| {
            let _ = std::fs::remove_dir_all(&case);
            let names = ["runs.csv", "summary.json"];
            let (folder, result) = if mode == 0 {
                // merge: part 1/2 mutated, part 2/2 as written
                let a = case.join("a/part");
                copy_folder(&parts[0], &a);
                copy_folder(&parts[1], &case.join("b/part"));
                std::fs::write(
                    a.join(names[which]),
                    apply(&originals[0][which], &mutations),
                )
                .unwrap();
                let out = case.join("merged");
                let r = merge(&[a, case.join("b/part")], &out).map(|o| o.folder);
                (out.join("part"), r)
            } else {
                // --resume of the whole sweep's folder, mutated
                let out = case.join("out");
                copy_folder(&whole.join("part"), &out.join("part"));
                std::fs::write(
                    out.join("part").join(names[which]),
                    apply(&originals[1][which], &mutations),
                )
                .unwrap();
                let r = sweep(&options(&out, Shard::WHOLE, true), &|_| {}).map(|o| o.folder);
                (out.join("part"), r)
            };
            match result {
                Ok(f) => {
                    prop_assert_eq!(&f, &folder, "the sweep's own folder");
                    check_rows(&folder, &reference)?;
                    counts.borrow_mut()[2 * mode] += 1;
                }
                Err(e) => {
                    refused_cleanly(&e, &["runs.csv", "summary.json", "part"])?;
                    counts.borrow_mut()[2 * mode + 1] += 1;
                }
            }
            // nothing written outside the case's folders
            let outside: Vec<_> = std::fs::read_dir(dir.path())
                .unwrap()
                .map(|e| e.unwrap().file_name().into_string().unwrap())
                .collect();
            let mut outside = outside;
            outside.sort();
            prop_assert_eq!(
                outside,
                ["base.toml", "case", "p1", "p2", "sweep.toml", "whole"]
            );
            Ok(())
        })
        .unwrap();
    let [mo, mr, ro, rr] = *counts.borrow();
    println!(
        "sweep part fuzzing: merge {mo} merged / {mr} refused, resume {ro} resumed / {rr} refused"
    );
    assert!(
        mo > 0 && mr > 0 && ro > 0 && rr > 0,
        "both outcomes reached"
    );
}
