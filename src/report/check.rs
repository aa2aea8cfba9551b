//! The reports of `occupant check` and `occupant compare`: `report.md`,
//! `report.html` (self-contained, figures inline), `junit.xml` and
//! `summary.json`, written as one set; and the step summary for GitHub
//! (`$GITHUB_STEP_SUMMARY`). This module fills the [report
//! model](super::model) once from the outcomes; the renderers write the
//! four files from it. The reports only read the outcomes, and show exactly
//! the figures each case says it wrote, never what a folder happens to hold.

use super::animation::{ANIMATION_FILE, Animation};
use super::model::{
    Block, Cell, Document, DocumentKind, Figure, FigureBody, Report, Section, Table, TestCase,
    TestOutcome, TestSuite, TestSuites, Text,
};
use super::summary::ScenarioFile;
use super::{html, json, junit, markdown};
use crate::compare::outcome::{Case, CaseError, JudgedCase, Outcome, Status};
use crate::compare::verdict::{CaseVerdict, ChannelVerdict, LimitKind};
use crate::io::{OutputError, remove_files, write_set};
use serde::Serialize;
use std::path::Path;

pub use super::model::status_word;

/// `report.md`.
pub const MARKDOWN_FILE: &str = markdown::FILE;
/// `report.html`.
pub const HTML_FILE: &str = html::FILE;
/// `junit.xml`.
pub const JUNIT_FILE: &str = junit::FILE;
/// `summary.json`.
pub const SUMMARY_FILE: &str = json::FILE;

/// The four reports, one set.
pub const REPORT_FILES: [&str; 4] = [MARKDOWN_FILE, HTML_FILE, JUNIT_FILE, SUMMARY_FILE];

fn ms(t: Option<f64>) -> String {
    t.map_or_else(|| "–".to_owned(), |t| format!("{:.4}", t * 1e3))
}

fn num(x: Option<f64>, digits: usize) -> String {
    x.map_or_else(|| "–".to_owned(), |x| format!("{x:.digits$}"))
}

fn header(names: &[&str]) -> Vec<String> {
    names.iter().map(|&h| h.to_owned()).collect()
}

/// The one-row-per-case table; an errored case has a row with its verdict
/// and no figures.
pub fn summary_table(cases: &[Case]) -> Table {
    let mut rows = Vec::new();
    for outcome in cases {
        let case = match outcome {
            Case::Judged(j) => &j.verdict,
            Case::Errored(e) => {
                let mut row = vec![Cell::new(e.name.as_str())];
                row.extend((0..7).map(|_| Cell::new("–")));
                row.push(Cell::verdict(Status::Error));
                rows.push(row);
                continue;
            }
        };
        let contact = case.contact.as_ref();
        let reference = contact.and_then(|c| c.reference.as_ref());
        let candidate = contact.and_then(|c| c.candidate.as_ref());
        let dt = contact
            .and_then(|c| c.difference.as_ref())
            .map_or_else(|| "–".to_owned(), |d| format!("{:+.3e}", d.t_s_diff));
        let worst = case.worst_channel().map_or_else(
            || "–".to_owned(),
            |w| {
                format!(
                    "{}: {:.3e} / {:.1e} ({:.2})",
                    w.comparison.channel, w.error, w.tolerance, w.error_to_tolerance
                )
            },
        );
        let lowest = case.lowest_rating().map_or_else(
            || "–".to_owned(),
            |(c, r)| format!("{:.4} {} ({c})", r.overall, r.grade.name()),
        );
        rows.push(vec![
            Cell::new(case.name.as_str()),
            Cell::new(ms(reference.map(|c| c.t_s))),
            Cell::new(ms(candidate.map(|c| c.t_s))),
            Cell::new(dt),
            Cell::new(num(reference.map(|c| c.closing_speed_m_per_s), 4)),
            Cell::new(num(candidate.map(|c| c.closing_speed_m_per_s), 4)),
            Cell::new(worst),
            Cell::new(lowest),
            Cell::verdict(Status::from_pass(case.pass)),
        ]);
    }
    Table {
        header: header(&[
            "case",
            "contact t ref. [ms]",
            "contact t cand. [ms]",
            "Δt [s]",
            "closing speed ref. [m/s]",
            "closing speed cand. [m/s]",
            "worst channel: error / tolerance",
            "lowest ISO 18571",
            "verdict",
        ]),
        rows,
    }
}

fn tolerance_text(c: &ChannelVerdict) -> String {
    match c.tolerance_kind {
        LimitKind::MaxAbs => format!("{:.1e} {}", c.tolerance, c.comparison.unit),
        LimitKind::MaxRelToPeak => format!("{:.1e} of peak", c.tolerance),
    }
}

/// One case's channel table.
pub fn channel_table(case: &CaseVerdict) -> Table {
    let rows = case
        .channels
        .iter()
        .map(|c| {
            let k = &c.comparison;
            let iso = |f: fn(&crate::compare::iso18571::Rating) -> f64| {
                Cell::new(num(c.iso18571.as_ref().map(f), 4))
            };
            vec![
                Cell::new(k.channel.as_str()),
                Cell::new(k.unit.as_str()),
                Cell::new(format!("{:.3e}", k.max_abs_diff)),
                Cell::new(format!("{:.2}", k.t_max_abs_diff_s * 1e3)),
                Cell::new(format!("{:.2e}", k.max_abs_diff_rel_to_peak)),
                Cell::new(format!("{:.3e}", k.rms_diff)),
                Cell::new(tolerance_text(c)),
                Cell::new(format!("{:.2}", c.error_to_tolerance)),
                iso(|r| r.overall),
                iso(|r| r.corridor),
                iso(|r| r.phase),
                iso(|r| r.magnitude),
                iso(|r| r.slope),
                Cell::new(c.iso18571.as_ref().map_or("–", |r| r.grade.name())),
                Cell::verdict(Status::from_pass(c.pass)),
            ]
        })
        .collect();
    Table {
        header: header(&[
            "channel",
            "unit",
            "max |diff|",
            "at t [ms]",
            "rel. to peak",
            "RMS diff",
            "tolerance",
            "error / tol.",
            "ISO 18571 R",
            "Z",
            "E_P",
            "E_M",
            "E_S",
            "grade",
            "verdict",
        ]),
        rows,
    }
}

/// The channels of a case that failed, with the columns that say why (the
/// step summary's table).
fn failing_channel_table(case: &CaseVerdict) -> Option<Table> {
    let rows: Vec<Vec<Cell>> = case
        .channels
        .iter()
        .filter(|c| !c.pass)
        .map(|c| {
            let k = &c.comparison;
            vec![
                Cell::new(k.channel.as_str()),
                Cell::new(k.unit.as_str()),
                Cell::new(format!("{:.3e}", k.max_abs_diff)),
                Cell::new(format!("{:.2}", k.t_max_abs_diff_s * 1e3)),
                Cell::new(tolerance_text(c)),
                Cell::new(format!("{:.2}", c.error_to_tolerance)),
                Cell::new(num(c.iso18571.as_ref().map(|r| r.overall), 4)),
                Cell::new(c.iso18571.as_ref().map_or("–", |r| r.grade.name())),
            ]
        })
        .collect();
    (!rows.is_empty()).then(|| Table {
        header: header(&[
            "failing channel",
            "unit",
            "max |diff|",
            "at t [ms]",
            "tolerance",
            "error / tol.",
            "ISO 18571 R",
            "grade",
        ]),
        rows,
    })
}

/// One case's impact figures, reference against candidate.
pub fn injury_table(case: &CaseVerdict) -> Option<Table> {
    let i = case.injury.as_ref()?;
    let (r, c, d) = (&i.reference, &i.candidate, &i.difference);
    let mut rows = Vec::new();
    let mut row = |what: &str, a: String, b: String, diff: String, tol: String| {
        rows.push(vec![
            Cell::new(what),
            Cell::new(a),
            Cell::new(b),
            Cell::new(diff),
            Cell::new(tol),
        ]);
    };
    let hic_tol = format!("{:.1e} rel.", i.hic_tolerance_rel);
    row(
        "HIC15",
        format!(
            "{:.1} ({:.4}–{:.4} s)",
            r.head.hic15, r.head.hic15_t1_s, r.head.hic15_t2_s
        ),
        format!(
            "{:.1} ({:.4}–{:.4} s)",
            c.head.hic15, c.head.hic15_t1_s, c.head.hic15_t2_s
        ),
        format!("{:+.2e} rel.", d.hic15_diff_rel),
        hic_tol.clone(),
    );
    row(
        "HIC36",
        format!(
            "{:.1} ({:.4}–{:.4} s)",
            r.head.hic36, r.head.hic36_t1_s, r.head.hic36_t2_s
        ),
        format!(
            "{:.1} ({:.4}–{:.4} s)",
            c.head.hic36, c.head.hic36_t1_s, c.head.hic36_t2_s
        ),
        format!("{:+.2e} rel.", d.hic36_diff_rel),
        hic_tol,
    );
    row(
        "peak head acceleration [g]",
        format!("{:.2}", r.head.peak_g),
        format!("{:.2}", c.head.peak_g),
        format!("{:+.2e} rel.", d.peak_head_g_diff_rel),
        format!("{:.1e} rel.", i.peak_head_accel_tolerance_rel),
    );
    row(
        "3 ms, cumulative [g]",
        format!("{:.2}", r.head.a3ms_g),
        format!("{:.2}", c.head.a3ms_g),
        format!("{:+.2e} rel.", d.a3ms_g_diff_rel),
        "–".into(),
    );
    row(
        "peak contact force [N]",
        format!("{:.0}", r.peak_contact_force_n),
        format!("{:.0}", c.peak_contact_force_n),
        format!("{:+.2e} rel.", d.peak_contact_force_diff_rel),
        "–".into(),
    );
    row(
        "max penetration [m]",
        format!("{:.5}", r.max_penetration_m),
        format!("{:.5}", c.max_penetration_m),
        "–".into(),
        "–".into(),
    );
    row(
        "contact duration [ms]",
        format!("{:.4}", r.contact_duration_s * 1e3),
        format!("{:.4}", c.contact_duration_s * 1e3),
        format!("{:+.2e} s", d.contact_duration_diff_s),
        format!("{:.1e} s", i.contact_duration_tolerance_s),
    );
    let plain = |what: &str, a: f64, b: f64, digits: usize, rows: &mut Vec<Vec<Cell>>| {
        rows.push(vec![
            Cell::new(what),
            Cell::new(format!("{a:.digits$}")),
            Cell::new(format!("{b:.digits$}")),
            Cell::new(if a != 0.0 {
                format!("{:+.2e} rel.", (b - a) / a)
            } else {
                "–".into()
            }),
            Cell::new("–"),
        ]);
    };
    plain(
        "chest a3ms [g]",
        r.chest_a3ms_g,
        c.chest_a3ms_g,
        2,
        &mut rows,
    );
    plain(
        "neck tension [N]",
        r.neck_tension_max_n,
        c.neck_tension_max_n,
        0,
        &mut rows,
    );
    plain(
        "neck compression [N]",
        r.neck_compression_max_n,
        c.neck_compression_max_n,
        0,
        &mut rows,
    );
    plain("Nij", r.nij, c.nij, 3, &mut rows);
    plain(
        "head excursion [mm]",
        r.head_excursion_max_m * 1e3,
        c.head_excursion_max_m * 1e3,
        1,
        &mut rows,
    );
    Some(Table {
        header: header(&[
            "impact",
            "reference",
            "candidate",
            "difference",
            "tolerance",
        ]),
        rows,
    })
}

/// The sentence above the FMVSS 208 table: whose figures they are, and
/// that the agreement verdict does not judge them.
pub const CRITERIA_NOTE: &str = "FMVSS 208 criteria: the model occupant's figures against the standard's limits (the neck is the model's hinge at the torso's top, the chest the torso's CG). Not judged by the verdict above, which is the solvers' agreement only.";

/// One case's FMVSS 208 table: each criterion against its limit, for the
/// reference and the candidate, "within" or "exceeds" (never "pass").
pub fn criteria_table(case: &CaseVerdict) -> Option<Table> {
    let i = case.injury.as_ref()?;
    let rows = i
        .reference
        .fmvss208
        .iter()
        .zip(&i.candidate.fmvss208)
        .map(|(r, c)| {
            let unit = if r.unit.is_empty() {
                String::new()
            } else {
                format!(" {}", r.unit)
            };
            vec![
                Cell::new(r.criterion),
                Cell::new(format!("{}{unit}", r.limit)),
                Cell::new(format!("{:.2} {}", r.value, r.word())),
                Cell::new(format!("{:.2} {}", c.value, c.word())),
            ]
        })
        .collect();
    Some(Table {
        header: header(&["FMVSS 208", "limit", "reference", "candidate"]),
        rows,
    })
}

/// "pass (3 cases: 3 passed, 0 failed, 0 errored)".
fn verdict_line(report: &Outcome) -> String {
    format!(
        "{} ({} case{}: {})",
        status_word(report.status()),
        report.cases.len(),
        if report.cases.len() == 1 { "" } else { "s" },
        report.counts()
    )
}

/// The span a comparison covered, as a sentence with its note.
fn span_text(c: &crate::compare::Coverage) -> String {
    let mut text = format!(
        "Compared span: {}–{} s of the reference's {}–{} s (the candidate spans {}–{} s): {}.",
        c.compared_s[0],
        c.compared_s[1],
        c.reference_s[0],
        c.reference_s[1],
        c.candidate_s[0],
        c.candidate_s[1],
        if c.complete {
            "complete"
        } else if c.allow_partial {
            "partial, allowed"
        } else {
            "partial: FAIL"
        }
    );
    if let Some(note) = c.note() {
        text.push_str(&format!(" Note: {note}."));
    }
    text
}

fn heading(report: &Outcome) -> String {
    format!("{}: {}", report.title, verdict_line(report))
}

/// An errored case's paragraph: where it came from and what stopped it.
fn error_paragraph(e: &CaseError) -> Block {
    Block::Error(Text::plain(format!(
        "Error (source: {}): {}",
        e.source, e.message
    )))
}

/// What was compared, against what, from where.
fn case_paragraph(case: &CaseVerdict) -> Block {
    Block::Paragraph(Text::plain(format!(
        "{} against {}; source: {}",
        case.candidate, case.reference, case.source
    )))
}

/// A judged case's section: what was compared, the notes, the tables, the
/// failures and the figures (read from `out_dir/<case>/<figure>` for
/// exactly the figures the case wrote: one that cannot be read is an
/// error, not a silent gap).
fn judged_section(judged: &JudgedCase, out_dir: &Path) -> Result<Section, OutputError> {
    let JudgedCase {
        verdict: case,
        figures,
    } = judged;
    let mut blocks = vec![case_paragraph(case)];
    if let Some(c) = &case.coverage {
        blocks.push(Block::Note(Text::plain(span_text(c))));
    }
    if let Some(note) = &case.iso18571_note {
        blocks.push(Block::Note(Text::plain(format!("Note: {note}."))));
    }
    blocks.push(Block::Table(channel_table(case)));
    if let Some(injury) = injury_table(case) {
        blocks.push(Block::Table(injury));
    }
    let failures = case.failures();
    let criteria = criteria_table(case);
    if !failures.is_empty() {
        blocks.push(Block::Failures(
            failures.into_iter().map(str::to_owned).collect(),
        ));
    }
    // apart from the verdict and its failures: the occupant's criteria
    if let Some(table) = criteria {
        blocks.push(Block::Note(Text::plain(CRITERIA_NOTE)));
        blocks.push(Block::Table(table));
    }
    let folder = out_dir.join(&case.name);
    for figure in figures {
        let path = folder.join(figure);
        let text = std::fs::read_to_string(&path).map_err(|e| OutputError::new(&path, e))?;
        let body = if figure == ANIMATION_FILE {
            let animation = Animation::from_json(&text).map_err(|e| {
                OutputError::new(
                    &path,
                    std::io::Error::new(std::io::ErrorKind::InvalidData, e),
                )
            })?;
            FigureBody::Animation {
                animation: Box::new(animation),
                id: case.name.clone(),
            }
        } else {
            FigureBody::Svg(text)
        };
        blocks.push(Block::Figure(Figure {
            file: format!("{}/{figure}", case.name),
            caption: figure.clone(),
            body,
        }));
    }
    Ok(Section {
        heading: case.name.clone(),
        status: Some(Status::from_pass(case.pass)),
        id: Some(case.name.clone()),
        blocks,
    })
}

fn errored_section(e: &CaseError) -> Section {
    Section {
        heading: e.name.clone(),
        status: Some(Status::Error),
        id: Some(e.name.clone()),
        blocks: vec![error_paragraph(e)],
    }
}

/// The document of `report.md` and `report.html`: the verdict, the case
/// table, a section per case.
pub fn document(report: &Outcome, out_dir: &Path) -> Result<Document, OutputError> {
    let sections = report
        .cases
        .iter()
        .map(|outcome| match outcome {
            Case::Judged(j) => judged_section(j, out_dir),
            Case::Errored(e) => Ok(errored_section(e)),
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Document {
        title: report.title.to_owned(),
        heading: heading(report),
        kind: DocumentKind::Verdicts,
        blocks: vec![Block::Table(summary_table(&report.cases))],
        sections,
        closing: Vec::new(),
    })
}

/// The step summary's document (`$GITHUB_STEP_SUMMARY`): the verdict, the
/// case table, and for every case that did not pass its failing channels or
/// its error. No figures: GitHub cannot show images linked by relative
/// paths, and they are in `report.html`.
pub fn step_summary_document(report: &Outcome) -> Document {
    let mut sections = Vec::new();
    for outcome in &report.cases {
        match outcome {
            Case::Judged(JudgedCase { verdict: case, .. }) if !case.pass => {
                let mut blocks = vec![case_paragraph(case)];
                if let Some(table) = failing_channel_table(case) {
                    blocks.push(Block::Table(table));
                }
                let failures = case.failures();
                if !failures.is_empty() {
                    blocks.push(Block::List(
                        failures.into_iter().map(str::to_owned).collect(),
                    ));
                }
                sections.push(Section {
                    heading: case.name.clone(),
                    status: Some(Status::Fail),
                    id: None,
                    blocks,
                });
            }
            Case::Errored(e) => sections.push(Section {
                id: None,
                ..errored_section(e)
            }),
            Case::Judged(_) => {}
        }
    }
    Document {
        title: report.title.to_owned(),
        heading: heading(report),
        kind: DocumentKind::Verdicts,
        blocks: vec![Block::Table(summary_table(&report.cases))],
        sections,
        closing: vec![Block::Paragraph(
            Text::plain("Every channel table and figure is in ")
                .code(HTML_FILE)
                .and(" beside ")
                .code(MARKDOWN_FILE)
                .and(" in the check's output folder."),
        )],
    }
}

/// The step summary as Markdown, its heading at level 2 (the step summary
/// of a job holds other steps' too).
pub fn step_summary(report: &Outcome) -> String {
    markdown::render(&step_summary_document(report), 2)
}

/// JUnit's view: a test suite per case, a test case per channel (and one
/// each for the contact and the impact when judged, and for the span
/// compared when it is partial),
/// failures with their figures; an errored case is a suite with one test
/// case `run` holding an error.
pub fn test_suites(report: &Outcome) -> TestSuites {
    let suites = report
        .cases
        .iter()
        .map(|outcome| match outcome {
            Case::Judged(j) => {
                let case = &j.verdict;
                let test = |name: &str, failures: &[String]| TestCase {
                    classname: format!("occupant.{}", case.name),
                    name: name.to_owned(),
                    outcome: TestOutcome::of_failures(failures),
                };
                let mut cases: Vec<TestCase> = case
                    .channels
                    .iter()
                    .map(|c| test(&c.comparison.channel, &c.failures))
                    .collect();
                if let Some(contact) = &case.contact {
                    cases.push(test("contact", &contact.failures));
                }
                if let Some(injury) = &case.injury {
                    cases.push(test("injury", &injury.failures));
                }
                // a partial span fails the case (unless allowed): JUnit
                // must say so too; a complete span needs no test case
                if let Some(coverage) = case.coverage.as_ref().filter(|c| !c.complete) {
                    let failures: Vec<String> =
                        coverage.failure().map(str::to_owned).into_iter().collect();
                    cases.push(test("coverage", &failures));
                }
                TestSuite {
                    name: case.name.clone(),
                    cases,
                }
            }
            Case::Errored(e) => TestSuite {
                name: e.name.clone(),
                cases: vec![TestCase {
                    classname: format!("occupant.{}", e.name),
                    name: "run".to_owned(),
                    outcome: TestOutcome::Errored {
                        message: e.message.clone(),
                        detail: format!("source: {}", e.source),
                    },
                }],
            },
        })
        .collect();
    TestSuites {
        name: report.title.to_owned(),
        suites,
    }
}

/// `junit.xml` of a check.
pub fn junit(report: &Outcome) -> String {
    junit::render(&test_suites(report))
}

/// One case in `summary.json`: `"status"` first, then the verdict and the
/// figures, or the error.
#[derive(Clone, Debug, Serialize)]
#[serde(untagged)]
pub enum CaseRecord<'a> {
    /// A case that ran and was judged.
    Judged {
        /// `pass` or `fail`.
        status: &'static str,
        /// The verdict, its fields at this level.
        #[serde(flatten)]
        verdict: &'a CaseVerdict,
        /// The case's file (absolute path, SHA-256), when it is one.
        #[serde(skip_serializing_if = "Option::is_none")]
        file: Option<ScenarioFile>,
        /// The figures the case wrote, relative to its folder.
        figures: &'a [String],
    },
    /// A case that did not run to a verdict.
    Errored {
        /// `error`.
        status: &'static str,
        /// The case's name.
        name: &'a str,
        /// Where it came from, as given.
        source: &'a str,
        /// The case's file (absolute path, SHA-256), when it is one.
        #[serde(skip_serializing_if = "Option::is_none")]
        file: Option<ScenarioFile>,
        /// The error and its causes, on one line.
        error: &'a str,
    },
}

/// `summary.json` of a check or a comparison: every figure, verdict and
/// error.
#[derive(Clone, Debug, Serialize)]
pub struct CheckRecord<'a> {
    /// `occupant <version>`.
    pub tool: String,
    /// `pass`, `fail` or `error`: the worst case's.
    pub status: &'static str,
    /// Every case passed.
    pub pass: bool,
    /// Cases that passed.
    pub passed: usize,
    /// Cases that failed.
    pub failed: usize,
    /// Cases that errored.
    pub errored: usize,
    /// Every case, in the order given.
    pub cases: Vec<CaseRecord<'a>>,
}

/// The record of `summary.json`.
pub fn record(report: &Outcome) -> CheckRecord<'_> {
    let cases = report
        .cases
        .iter()
        .map(|c| match c {
            Case::Judged(j) => CaseRecord::Judged {
                status: c.status().name(),
                verdict: &j.verdict,
                file: ScenarioFile::existing(Path::new(&j.verdict.source)),
                figures: &j.figures,
            },
            Case::Errored(e) => CaseRecord::Errored {
                status: c.status().name(),
                name: &e.name,
                source: &e.source,
                file: ScenarioFile::existing(Path::new(&e.source)),
                error: &e.message,
            },
        })
        .collect();
    CheckRecord {
        tool: format!("occupant {}", env!("CARGO_PKG_VERSION")),
        status: report.status().name(),
        pass: report.pass(),
        passed: report.passed(),
        failed: report.failed(),
        errored: report.errored(),
        cases,
    }
}

/// The report model of a check or a comparison, filled once: the document,
/// the test suites and the record (figures read from `out_dir`).
pub fn model<'a>(
    report: &'a Outcome,
    out_dir: &Path,
) -> Result<Report<CheckRecord<'a>>, OutputError> {
    Ok(Report {
        document: document(report, out_dir)?,
        tests: test_suites(report),
        record: record(report),
    })
}

/// Removes the reports of an earlier check or comparison from `out_dir`.
pub fn remove_reports(out_dir: &Path) -> Result<(), OutputError> {
    remove_files(out_dir, &REPORT_FILES)
}

/// Writes the four reports into `out_dir` as one set: the old set is
/// removed first, and the new one is there whole or not at all.
pub fn write_check_reports(report: &Outcome, out_dir: &Path) -> Result<(), OutputError> {
    let model = model(report, out_dir)?;
    let md = markdown::render(&model.document, 1);
    let html = html::render(&model.document);
    let junit = junit::render(&model.tests);
    let json = json::render(&model.record).expect("verdicts serialize");
    remove_reports(out_dir)?;
    write_set(
        out_dir,
        &[
            (MARKDOWN_FILE, md.as_bytes()),
            (HTML_FILE, html.as_bytes()),
            (JUNIT_FILE, junit.as_bytes()),
            (SUMMARY_FILE, json.as_bytes()),
        ],
    )
}

/// Appends the [`step_summary`] to `path` (what `$GITHUB_STEP_SUMMARY`
/// names).
pub fn append_step_summary(path: &Path, report: &Outcome) -> Result<(), OutputError> {
    use std::io::Write as _;
    std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(path)
        .and_then(|mut f| f.write_all(step_summary(report).as_bytes()))
        .map_err(|e| OutputError::new(path, e))
}

/// The step summary file GitHub names in `$GITHUB_STEP_SUMMARY`, if set.
pub fn step_summary_path() -> Option<std::path::PathBuf> {
    std::env::var_os("GITHUB_STEP_SUMMARY")
        .filter(|p| !p.is_empty())
        .map(std::path::PathBuf::from)
}
