//! `engine_frontier`: the engine's accuracy per cost over its settings,
//! `engine.dt_s` × `engine.substeps` × `engine.richardson`, on every
//! repository scenario (`scenarios/*.toml`).
//!
//! For each scenario the analytic solver runs once, as the scenario sets it,
//! as the reference; then the engine runs at every setting of the grid and
//! is judged as `occupant check` judges it (`simulate::judge`, the scenario's
//! `[tolerance]`): the worst channel's error over its tolerance (and which
//! channel), θ3's largest difference in rad, under a contact law the HIC15
//! and peak head acceleration relative differences, and whether the whole
//! check passes. The cost is the wall time of the engine's solve (median of
//! three, this build), also as a ratio to the baseline setting (dt 1e-5
//! s, 4 substeps, no Richardson) of the same scenario. Each scenario's
//! default (`EngineSettings::default_for`) is marked.
//!
//! The settings are set on the scenario struct, not through TOML, so that a
//! setting is refused only by the solvers' own limits (`solver::limits`,
//! recorded with their message) or fails in a solver (recorded too).
//!
//! `cargo bench --bench engine_frontier` writes `docs/explanation/frontier.csv`
//! (every setting), `docs/explanation/frontier.svg` (cost against error, one
//! panel per scenario) and the section between `<!-- frontier:begin -->` and
//! `<!-- frontier:end -->` of `docs/explanation/engine-frontier.md`, each
//! atomically, and
//! prints the tables. `FRONTIER_QUICK=1` runs two scenarios (paper,
//! paper_impact) at three steps and writes into
//! `target/engine_frontier_quick/` instead, leaving the documents alone.
//! Run without `--bench` (as `cargo test --all-targets` would) it does
//! nothing.

use occupant::history::Sample;
use occupant::scenario::Scenario;
use occupant::simulate::{self, Keep};
use occupant::solver::{RunError, SolverResult, Solvers};
use plotters::prelude::*;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The engine steps of the grid \[s\].
const DTS_S: [f64; 6] = [1e-4, 5e-5, 2.5e-5, 1.25e-5, 1e-5, 5e-6];
/// The quick subset's steps \[s\].
const QUICK_DTS_S: [f64; 3] = [1e-4, 2.5e-5, 1.25e-5];
const SUBSTEPS: [u32; 4] = [1, 2, 4, 8];
/// The quick subset's scenarios.
const QUICK_SCENARIOS: [&str; 2] = ["paper", "paper_impact"];
/// The baseline `[engine]` setting, the engine alone at 1e-5 s × 4: what
/// costs are given relative to.
const DEFAULT: Setting = Setting {
    dt_s: 1e-5,
    substeps: 4,
    richardson: false,
};
/// Runs per setting; the cost is their median.
const TIMED_RUNS: usize = 3;
/// The target on the paper scenario: θ3 within this of the
/// analytic solver \[rad\] ...
const TARGET_THETA3_RAD: f64 = 2e-6;
/// ... at no more than this share of the baseline's cost.
const TARGET_COST_RATIO: f64 = 0.5;

const BEGIN: &str = "<!-- frontier:begin -->";
const END: &str = "<!-- frontier:end -->";
const SECTION: &str = "## The engine's accuracy per cost";

#[derive(Clone, Copy, Debug, PartialEq)]
struct Setting {
    dt_s: f64,
    substeps: u32,
    richardson: bool,
}

impl Setting {
    fn series(&self) -> String {
        format!(
            "{} substep{}{}",
            self.substeps,
            if self.substeps == 1 { "" } else { "s" },
            if self.richardson { ", Richardson" } else { "" }
        )
    }
}

/// What the check of one setting found.
#[derive(Clone, Debug)]
struct Measured {
    cost_s: f64,
    worst_channel: String,
    worst_to_tolerance: f64,
    theta3_max_abs_rad: f64,
    hic15_rel: Option<f64>,
    peak_head_rel: Option<f64>,
    pass: bool,
}

#[derive(Clone, Debug)]
enum Outcome {
    /// The solvers' limits refuse the setting: their message.
    Refused(String),
    /// A solver or the judgement failed: its message.
    Failed(String),
    Ran(Measured),
}

#[derive(Clone, Debug)]
struct Row {
    scenario: String,
    setting: Setting,
    outcome: Outcome,
    /// Cost over the baseline's cost on the same scenario.
    cost_ratio: Option<f64>,
    /// On the scenario's Pareto front of cost and worst error/tolerance.
    pareto: bool,
    /// The scenario's default `[engine]` setting.
    is_default: bool,
}

impl Row {
    fn measured(&self) -> Option<&Measured> {
        match &self.outcome {
            Outcome::Ran(m) => Some(m),
            _ => None,
        }
    }

    /// (cost, error/tolerance) when both are usable on log axes.
    fn point(&self) -> Option<(f64, f64)> {
        let m = self.measured()?;
        (m.cost_s > 0.0 && m.worst_to_tolerance.is_finite() && m.worst_to_tolerance > 0.0)
            .then_some((m.cost_s * 1e3, m.worst_to_tolerance))
    }
}

fn main() {
    // `cargo bench` passes `--bench`; `cargo test --all-targets` runs bench
    // binaries without it: then there is nothing to do.
    if !std::env::args().any(|a| a == "--bench") {
        println!("engine_frontier: run it with `cargo bench --bench engine_frontier`");
        return;
    }
    let quick = std::env::var_os("FRONTIER_QUICK").is_some_and(|v| !v.is_empty() && v != "0");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dts: &[f64] = if quick { &QUICK_DTS_S } else { &DTS_S };
    let mut files: Vec<PathBuf> = std::fs::read_dir(root.join("scenarios"))
        .expect("the scenarios folder")
        .map(|e| e.expect("a folder entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    let mut rows = Vec::new();
    for file in &files {
        let scenario = Scenario::load(file).unwrap_or_else(|e| panic!("{e}"));
        if quick && !QUICK_SCENARIOS.contains(&scenario.name.as_str()) {
            continue;
        }
        rows.extend(scenario_rows(&scenario, file, dts));
    }
    let csv = csv_text(&rows);
    let section = section_text(&rows, dts, quick);
    let svg = svg_text(&rows).unwrap_or_else(|e| panic!("frontier.svg: {e}"));
    println!("{section}");
    let write = |path: &Path, text: &str| {
        occupant::io::write_atomic(path, text.as_bytes()).unwrap_or_else(|e| panic!("{e}"))
    };
    if quick {
        let dir = root.join("target/engine_frontier_quick");
        std::fs::create_dir_all(&dir).expect("the quick output folder");
        write(&dir.join("frontier.csv"), &csv);
        write(&dir.join("frontier.svg"), &svg);
        write(&dir.join("section.md"), &section);
        println!("quick subset: written to {}", dir.display());
    } else {
        let docs = root.join("docs/explanation");
        let page = docs.join("engine-frontier.md");
        let old = std::fs::read_to_string(&page).expect("docs/explanation/engine-frontier.md");
        write(&page, &with_section(&old, &section));
        write(&docs.join("frontier.csv"), &csv);
        write(&docs.join("frontier.svg"), &svg);
        println!(
            "written: docs/explanation/engine-frontier.md, docs/explanation/frontier.csv, \
             docs/explanation/frontier.svg"
        );
    }
}

/// Every setting of the grid on one scenario, its costs relative to the
/// default and its Pareto front marked.
fn scenario_rows(scenario: &Scenario, file: &Path, dts: &[f64]) -> Vec<Row> {
    let reference = simulate::simulate(scenario, Solvers::Analytic, None, Keep::Histories)
        .unwrap_or_else(|e| panic!("{}: analytic reference: {e}", scenario.name));
    let reference_result = reference
        .results
        .analytic
        .clone()
        .expect("the analytic solver ran");
    let reference_history = &reference.histories[0];
    let mut settings: Vec<Setting> = Vec::new();
    for &dt_s in dts {
        for substeps in SUBSTEPS {
            for richardson in [false, true] {
                settings.push(Setting {
                    dt_s,
                    substeps,
                    richardson,
                });
            }
        }
    }
    if !settings.contains(&DEFAULT) {
        settings.push(DEFAULT);
    }
    let mut rows: Vec<Row> = settings
        .into_iter()
        .map(|setting| {
            let outcome = measure(
                scenario,
                file,
                setting,
                (&reference_result, reference_history),
            );
            let row = Row {
                scenario: scenario.name.clone(),
                setting,
                outcome,
                cost_ratio: None,
                pareto: false,
                is_default: {
                    let d = occupant::scenario::EngineSettings::default_for(
                        scenario.contact.is_some(),
                        scenario.simulation.t_end_s,
                    );
                    setting.dt_s == d.dt_s
                        && setting.substeps == d.substeps
                        && setting.richardson == d.richardson
                },
            };
            eprintln!("{}", progress_line(&row));
            row
        })
        .collect();
    let default_cost = rows
        .iter()
        .find(|r| r.setting == DEFAULT)
        .and_then(|r| r.measured())
        .map(|m| m.cost_s);
    for row in &mut rows {
        row.cost_ratio = default_cost
            .zip(row.measured().map(|m| m.cost_s))
            .map(|(d, c)| c / d);
    }
    let points: Vec<Option<(f64, f64)>> = rows.iter().map(Row::point).collect();
    for (i, row) in rows.iter_mut().enumerate() {
        row.pareto = points[i].is_some_and(|(c, e)| {
            !points
                .iter()
                .flatten()
                .any(|&(c2, e2)| c2 <= c && e2 <= e && (c2 < c || e2 < e))
        });
    }
    rows
}

fn measure(
    scenario: &Scenario,
    file: &Path,
    setting: Setting,
    reference: (&SolverResult, &[Sample]),
) -> Outcome {
    let mut s = scenario.clone();
    s.engine.dt_s = setting.dt_s;
    s.engine.substeps = setting.substeps;
    s.engine.richardson = setting.richardson;
    let mut costs = Vec::new();
    let mut last = None;
    for _ in 0..TIMED_RUNS {
        let start = Instant::now();
        match simulate::simulate(&s, Solvers::Engine, None, Keep::Histories) {
            Ok(sim) => {
                costs.push(start.elapsed().as_secs_f64());
                last = Some(sim);
            }
            Err(RunError::Limits(e)) => return Outcome::Refused(e.to_string()),
            Err(e) => return Outcome::Failed(e.to_string()),
        }
    }
    costs.sort_by(f64::total_cmp);
    let sim = last.expect("the engine ran");
    let engine = sim.results.engine.clone().expect("the engine ran");
    let engine_history = &sim.histories[0];
    let results = simulate::pair((reference.0.clone(), reference.1), (engine, engine_history));
    let verdict = match simulate::judge(&s, file, &results, reference.1, engine_history) {
        Ok(v) => v,
        Err(e) => return Outcome::Failed(e.to_string()),
    };
    let worst = verdict.worst_channel().expect("channels are judged");
    let theta3 = verdict
        .channels
        .iter()
        .find(|c| c.comparison.channel == "theta3_rad")
        .map_or(f64::NAN, |c| c.comparison.max_abs_diff);
    let injury = verdict.injury.as_ref().map(|i| &i.difference);
    Outcome::Ran(Measured {
        cost_s: costs[costs.len() / 2],
        worst_channel: worst.comparison.channel.clone(),
        worst_to_tolerance: worst.error_to_tolerance,
        theta3_max_abs_rad: theta3,
        hic15_rel: injury.map(|d| d.hic15_diff_rel.abs()),
        peak_head_rel: injury.map(|d| d.peak_head_g_diff_rel.abs()),
        pass: verdict.pass,
    })
}

fn progress_line(row: &Row) -> String {
    let s = &row.setting;
    let what = match &row.outcome {
        Outcome::Refused(m) => format!("refused: {m}"),
        Outcome::Failed(m) => format!("failed: {m}"),
        Outcome::Ran(m) => format!(
            "{:.3} ms, worst {} {:.3e} of tolerance, θ3 {:.2e} rad{}",
            m.cost_s * 1e3,
            m.worst_channel,
            m.worst_to_tolerance,
            m.theta3_max_abs_rad,
            if m.pass { "" } else { ", check fails" }
        ),
    };
    format!(
        "{:<14} dt {:<7} {} substeps {:<5} {what}",
        row.scenario,
        number(s.dt_s),
        s.substeps,
        if s.richardson { "rich" } else { "" }
    )
}

/// A step as written in the scenarios (1e-5, 2e-4).
fn number(v: f64) -> String {
    format!("{v:e}")
}

fn opt(v: Option<f64>, f: impl Fn(f64) -> String) -> String {
    v.map_or_else(String::new, f)
}

/// A message on one line, without the CSV's separators.
fn one_line(text: &str) -> String {
    text.replace(['\n', '"'], " ")
}

fn csv_text(rows: &[Row]) -> String {
    let mut out = String::from(
        "scenario,dt_s,substeps,richardson,status,cost_ms,cost_to_default,worst_channel,worst_error_to_tolerance,theta3_max_abs_rad,hic15_diff_rel,peak_head_accel_diff_rel,check_passes,pareto,is_default,message\n",
    );
    for r in rows {
        let s = &r.setting;
        let (status, message) = match &r.outcome {
            Outcome::Refused(m) => ("refused", one_line(m)),
            Outcome::Failed(m) => ("failed", one_line(m)),
            Outcome::Ran(_) => ("ran", String::new()),
        };
        let m = r.measured();
        let _ = writeln!(
            out,
            "{},{},{},{},{status},{},{},{},{},{},{},{},{},{},{},\"{message}\"",
            r.scenario,
            number(s.dt_s),
            s.substeps,
            s.richardson,
            opt(m.map(|m| m.cost_s * 1e3), |v| format!("{v:.4}")),
            opt(r.cost_ratio, |v| format!("{v:.4}")),
            m.map_or("", |m| m.worst_channel.as_str()),
            opt(m.map(|m| m.worst_to_tolerance), |v| format!("{v:.4e}")),
            opt(m.map(|m| m.theta3_max_abs_rad), |v| format!("{v:.4e}")),
            opt(m.and_then(|m| m.hic15_rel), |v| format!("{v:.4e}")),
            opt(m.and_then(|m| m.peak_head_rel), |v| format!("{v:.4e}")),
            m.map_or(String::new(), |m| m.pass.to_string()),
            r.pareto,
            r.is_default,
        );
    }
    out
}

fn table_header(contact_law: bool) -> String {
    let mut h = String::from(
        "| dt (s) | substeps | Richardson | cost (ms) | × baseline | worst channel | error / tolerance | θ3 max diff (rad) |",
    );
    let mut rule = String::from("|---|---|---|---|---|---|---|---|");
    if contact_law {
        h.push_str(" HIC15 rel. diff | peak head accel. rel. diff |");
        rule.push_str("---|---|");
    }
    h.push_str(" check |\n");
    rule.push_str("---|\n");
    h + &rule
}

fn table_row(r: &Row, contact_law: bool) -> String {
    let s = &r.setting;
    let m = r.measured().expect("only measured rows are tabled");
    let mut line = format!(
        "| {}{} | {} | {} | {:.2} | {} | {} | {:.2e} | {:.1e} |",
        number(s.dt_s),
        if r.is_default {
            " (default)"
        } else if s == &DEFAULT {
            " (baseline)"
        } else {
            ""
        },
        s.substeps,
        if s.richardson { "yes" } else { "no" },
        m.cost_s * 1e3,
        opt(r.cost_ratio, |v| format!("{v:.2}")),
        m.worst_channel,
        m.worst_to_tolerance,
        m.theta3_max_abs_rad,
    );
    if contact_law {
        let _ = write!(
            line,
            " {} | {} |",
            opt(m.hic15_rel, |v| format!("{v:.1e}")),
            opt(m.peak_head_rel, |v| format!("{v:.1e}"))
        );
    }
    let _ = writeln!(line, " {} |", if m.pass { "passes" } else { "fails" });
    line
}

/// The generated part of the frontier page.
fn section_text(rows: &[Row], dts: &[f64], quick: bool) -> String {
    let mut out = String::new();
    let scenarios: Vec<&str> = {
        let mut v: Vec<&str> = rows.iter().map(|r| r.scenario.as_str()).collect();
        v.dedup();
        v
    };
    let _ = writeln!(
        out,
        "Generated by `cargo bench --bench engine_frontier` (`tests/benches/engine_frontier.rs`){}: \
         {} scenarios × dt ∈ {{{}}} s × substeps ∈ {{1, 2, 4, 8}} × Richardson ∈ {{no, yes}}. \
         Costs are the median wall time of {TIMED_RUNS} engine solves in a release build on the \
         machine that ran it (shared, so read ratios rather than milliseconds); × baseline is the cost \
         over dt 1e-5 s, 4 substeps, no Richardson on the same scenario. Error / tolerance is the \
         worst channel's, judged as `occupant check` judges it; \"check\" is the whole verdict \
         (channels, contact, impact, coverage). Every setting is in `frontier.csv`, drawn in \
         `frontier.svg`; below, per scenario, the settings on the Pareto front of cost and worst \
         error / tolerance (none cheaper and at least as accurate), and the default.\n",
        if quick {
            " with `FRONTIER_QUICK=1` (a subset)"
        } else {
            ""
        },
        scenarios.len(),
        dts.iter()
            .map(|d| number(*d))
            .collect::<Vec<_>>()
            .join(", "),
    );
    let _ = writeln!(out, "![cost against error per scenario](frontier.svg)\n");
    for name in &scenarios {
        let mine: Vec<&Row> = rows.iter().filter(|r| r.scenario == *name).collect();
        let contact_law = mine
            .iter()
            .any(|r| r.measured().is_some_and(|m| m.hic15_rel.is_some()));
        let _ = writeln!(out, "### `{name}`\n");
        out.push_str(&table_header(contact_law));
        let mut front: Vec<&Row> = mine
            .iter()
            .copied()
            .filter(|r| r.pareto || r.is_default || r.setting == DEFAULT)
            .filter(|r| r.measured().is_some())
            .collect();
        front.sort_by(|a, b| {
            let cost = |r: &Row| r.measured().map_or(f64::INFINITY, |m| m.cost_s);
            cost(a).total_cmp(&cost(b))
        });
        for r in front {
            out.push_str(&table_row(r, contact_law));
        }
        let refused = mine
            .iter()
            .filter(|r| matches!(r.outcome, Outcome::Refused(_)))
            .count();
        let failed: Vec<&Row> = mine
            .iter()
            .copied()
            .filter(|r| matches!(r.outcome, Outcome::Failed(_)))
            .collect();
        let _ = write!(
            out,
            "\n{} of {} settings ran; {refused} refused by the limits",
            mine.iter().filter(|r| r.measured().is_some()).count(),
            mine.len()
        );
        if let Some(Outcome::Refused(m)) = mine
            .iter()
            .find(|r| matches!(r.outcome, Outcome::Refused(_)))
            .map(|r| &r.outcome)
        {
            let _ = write!(out, " (the first: {})", one_line(m));
        }
        let _ = write!(out, "; {} failed", failed.len());
        if let Some(Outcome::Failed(m)) = failed.first().map(|r| &r.outcome) {
            let _ = write!(out, " (the first: {})", one_line(m));
        }
        out.push_str(".\n\n");
    }
    out.push_str(&target_text(rows));
    out
}

/// The settings that meet the target on the paper scenario, and
/// how each does on every other scenario.
fn target_text(rows: &[Row]) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "### Settings that meet the target on `paper`\n\n\
         The target: with no `[engine]` keys, θ3 within {TARGET_THETA3_RAD:e} rad of the analytic \
         solver on the paper scenario, at no more than {TARGET_COST_RATIO} × the baseline's cost. \
         The settings that meet it there, cheapest first, with the worst error / tolerance over \
         every scenario and how many scenarios' checks pass:\n"
    );
    let mut candidates: Vec<&Row> = rows
        .iter()
        .filter(|r| r.scenario == "paper")
        .filter(|r| {
            r.measured()
                .is_some_and(|m| m.theta3_max_abs_rad <= TARGET_THETA3_RAD)
                && r.cost_ratio.is_some_and(|c| c <= TARGET_COST_RATIO)
        })
        .collect();
    candidates.sort_by(|a, b| a.cost_ratio.unwrap().total_cmp(&b.cost_ratio.unwrap()));
    if candidates.is_empty() {
        out.push_str("None in this grid.\n");
        return out;
    }
    out.push_str(
        "| dt (s) | substeps | Richardson | θ3 on paper (rad) | × baseline on paper | worst error / tolerance, all scenarios (where) | checks passed | largest × baseline |\n|---|---|---|---|---|---|---|---|\n",
    );
    for c in candidates {
        let same: Vec<&Row> = rows.iter().filter(|r| r.setting == c.setting).collect();
        let worst = same
            .iter()
            .filter_map(|r| {
                r.measured()
                    .map(|m| (m.worst_to_tolerance, r.scenario.as_str()))
            })
            .max_by(|a, b| a.0.total_cmp(&b.0));
        let passed = same
            .iter()
            .filter(|r| r.measured().is_some_and(|m| m.pass))
            .count();
        let dearest = same
            .iter()
            .filter_map(|r| r.cost_ratio)
            .fold(f64::NAN, f64::max);
        let m = c.measured().expect("a candidate ran");
        let _ = writeln!(
            out,
            "| {} | {} | {} | {:.1e} | {:.2} | {} | {passed} of {} | {:.2} |",
            number(c.setting.dt_s),
            c.setting.substeps,
            if c.setting.richardson { "yes" } else { "no" },
            m.theta3_max_abs_rad,
            c.cost_ratio.unwrap(),
            worst.map_or_else(String::new, |(w, s)| format!("{w:.2e} ({s})")),
            same.len(),
            dearest,
        );
    }
    out
}

/// The page with the generated part replaced between the markers (the
/// section, with its markers, appended when absent).
fn with_section(readme: &str, generated: &str) -> String {
    let body = format!("{BEGIN}\n{generated}{END}");
    match (readme.find(BEGIN), readme.find(END)) {
        (Some(b), Some(e)) if b < e => {
            format!("{}{body}{}", &readme[..b], &readme[e + END.len()..])
        }
        _ => format!(
            "{}\n\n{SECTION}\n\nHow accurate the engine is for what it costs, over its settings: \
             the table and plot below are generated, never edited by hand; regenerate them with \
             `cargo bench --bench engine_frontier` (several minutes) after a change to the engine, \
             or `FRONTIER_QUICK=1 cargo bench --bench engine_frontier` for a quick subset written \
             to `target/engine_frontier_quick/`.\n\n{body}\n",
            readme.trim_end()
        ),
    }
}

const SERIES_COLORS: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
];

fn series_color(s: &Setting) -> RGBColor {
    let i = SUBSTEPS.iter().position(|n| *n == s.substeps).unwrap_or(0);
    SERIES_COLORS[i % SERIES_COLORS.len()]
}

/// One panel per scenario: cost (ms, log) against worst error / tolerance
/// (log), a line per substeps × Richardson through its steps, the Pareto
/// front in black, the default boxed, the tolerance dashed.
fn svg_text(rows: &[Row]) -> Result<String, String> {
    let e = |e: DrawingAreaErrorKind<_>| e.to_string();
    let mut scenarios: Vec<&str> = rows.iter().map(|r| r.scenario.as_str()).collect();
    scenarios.dedup();
    let columns = 3.min(scenarios.len()).max(1);
    let panel_rows = scenarios.len().div_ceil(columns).max(1);
    let (pw, ph) = (440u32, 320u32);
    let legend = 60u32;
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(
            &mut text,
            (pw * columns as u32, ph * panel_rows as u32 + legend),
        )
        .into_drawing_area();
        root.fill(&WHITE).map_err(e)?;
        let (plots, strip) = root.split_vertically(ph * panel_rows as u32);
        let panels = plots.split_evenly((panel_rows, columns));
        for (name, area) in scenarios.iter().zip(panels.iter()) {
            let mine: Vec<&Row> = rows.iter().filter(|r| r.scenario == *name).collect();
            let points: Vec<(f64, f64)> = mine.iter().filter_map(|r| r.point()).collect();
            if points.is_empty() {
                area.titled(&format!("{name}: no setting ran"), ("sans-serif", 16))
                    .map_err(e)?;
                continue;
            }
            let fold = |f: fn(f64, f64) -> f64, init: f64, k: usize| {
                points
                    .iter()
                    .map(|p| if k == 0 { p.0 } else { p.1 })
                    .fold(init, f)
            };
            let (x0, x1) = (
                fold(f64::min, f64::INFINITY, 0) / 1.5,
                fold(f64::max, 0.0, 0) * 1.5,
            );
            let (y0, y1) = (
                fold(f64::min, f64::INFINITY, 1).min(0.5) / 2.0,
                fold(f64::max, 0.0, 1).max(2.0) * 2.0,
            );
            let mut chart = ChartBuilder::on(area)
                .caption(*name, ("sans-serif", 16))
                .margin(8)
                .x_label_area_size(34)
                .y_label_area_size(54)
                .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
                .map_err(e)?;
            chart
                .configure_mesh()
                .x_desc("engine cost (ms)")
                .y_desc("worst error / tolerance")
                .x_label_formatter(&|v| {
                    if *v >= 1.0 {
                        format!("{v:.0}")
                    } else {
                        format!("{v:.2}")
                    }
                })
                .y_label_formatter(&|v| format!("{v:.0e}"))
                .light_line_style(WHITE.mix(0.0))
                .draw()
                .map_err(e)?;
            // the tolerance
            let dashes = |y: f64| {
                let n = 40;
                (0..n).step_by(2).map(move |k| {
                    let at = |k: i32| x0 * (x1 / x0).powf(k as f64 / n as f64);
                    PathElement::new(
                        vec![(at(k), y), (at(k + 1), y)],
                        BLACK.mix(0.5).stroke_width(1),
                    )
                })
            };
            chart.draw_series(dashes(1.0)).map_err(e)?;
            for substeps in SUBSTEPS {
                for richardson in [false, true] {
                    let series: Vec<(f64, f64)> = mine
                        .iter()
                        .filter(|r| {
                            r.setting.substeps == substeps && r.setting.richardson == richardson
                        })
                        .filter_map(|r| r.point())
                        .collect();
                    let s = Setting {
                        dt_s: 0.0,
                        substeps,
                        richardson,
                    };
                    let color = series_color(&s);
                    let style = if richardson {
                        color.mix(0.9).stroke_width(2)
                    } else {
                        color.mix(0.6).stroke_width(1)
                    };
                    chart
                        .draw_series(std::iter::once(PathElement::new(series.clone(), style)))
                        .map_err(e)?;
                    chart
                        .draw_series(series.iter().map(|p| {
                            if richardson {
                                Circle::new(*p, 4, color.filled())
                            } else {
                                Circle::new(*p, 4, color.stroke_width(1))
                            }
                        }))
                        .map_err(e)?;
                }
            }
            let mut front: Vec<(f64, f64)> = mine
                .iter()
                .filter(|r| r.pareto)
                .filter_map(|r| r.point())
                .collect();
            front.sort_by(|a, b| a.0.total_cmp(&b.0));
            chart
                .draw_series(std::iter::once(PathElement::new(
                    front.clone(),
                    BLACK.stroke_width(1),
                )))
                .map_err(e)?;
            chart
                .draw_series(
                    front
                        .iter()
                        .map(|p| Circle::new(*p, 7, BLACK.stroke_width(1))),
                )
                .map_err(e)?;
            if let Some(p) = mine
                .iter()
                .find(|r| r.setting == DEFAULT)
                .and_then(|r| r.point())
            {
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(p.0 / 1.12, p.1 / 1.35), (p.0 * 1.12, p.1 * 1.35)],
                        BLACK.stroke_width(2),
                    )))
                    .map_err(e)?;
            }
        }
        // the legend strip: a swatch per series, then the marks
        let mut x = 10;
        for substeps in SUBSTEPS {
            for richardson in [false, true] {
                let s = Setting {
                    dt_s: 0.0,
                    substeps,
                    richardson,
                };
                let color = series_color(&s);
                let y = if richardson { 40 } else { 18 };
                if richardson {
                    strip
                        .draw(&Circle::new((x + 6, y), 4, color.filled()))
                        .map_err(e)?;
                } else {
                    strip
                        .draw(&Circle::new((x + 6, y), 4, color.stroke_width(1)))
                        .map_err(e)?;
                }
                strip
                    .draw(&Text::new(s.series(), (x + 16, y - 7), ("sans-serif", 13)))
                    .map_err(e)?;
            }
            x += 160;
        }
        strip
            .draw(&Circle::new((x + 6, 18), 7, BLACK.stroke_width(1)))
            .map_err(e)?;
        strip
            .draw(&Text::new("Pareto front", (x + 18, 11), ("sans-serif", 13)))
            .map_err(e)?;
        strip
            .draw(&Rectangle::new(
                [(x, 34), (x + 12, 46)],
                BLACK.stroke_width(2),
            ))
            .map_err(e)?;
        strip
            .draw(&Text::new(
                "default; dashes: tolerance",
                (x + 18, 33),
                ("sans-serif", 13),
            ))
            .map_err(e)?;
        root.present().map_err(e)?;
    }
    Ok(text)
}
