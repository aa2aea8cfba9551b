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
use occupant::run::{Keep, Selection, simulate};
use occupant::scenario::{Scenario, ScenarioError};
use occupant::solver::SolverKind;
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
                            let selection = if loaded.get() % 20 == 0 {
                                Selection::Both
                            } else {
                                Selection::Analytic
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
