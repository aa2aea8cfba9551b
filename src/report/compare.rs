//! The reports of `occupant compare`: the check reports' four files
//! ([`super::check`]), titled "occupant compare" and with the compared span
//! of each case in `report.md` and `report.html`.
//!
//! The check writer titles its reports "occupant check" and has no place for
//! the span yet; until it takes a title and shows [`Coverage`] itself, this
//! writer retitles its text and adds the span (`TITLE_FROM`/`TITLE_TO`).

use super::check::{self, HTML_FILE, JUNIT_FILE, MARKDOWN_FILE, SUMMARY_FILE};
use super::escape;
use crate::check::CheckOutcome;
use crate::compare::Coverage;
use crate::compare::verdict::CaseVerdict;
use crate::output::{OutputError, write_atomic};
use serde::Serialize;
use std::path::Path;

/// The reports' title.
pub const TITLE: &str = "occupant compare";
const TITLE_FROM: &str = "occupant check";

/// The span compared, as a sentence with its note (Markdown-safe text).
fn span_text(c: &Coverage) -> String {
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

/// Inserts `insert` after the first `after` in `text`, or appends it.
fn insert_after(text: &mut String, after: &str, insert: &str) {
    match text.find(after) {
        Some(at) => text.insert_str(at + after.len(), insert),
        None => text.push_str(insert),
    }
}

/// `report.md`: the check report, retitled, with each case's span after
/// its source line.
pub fn markdown(outcome: &CheckOutcome, out_dir: &Path) -> String {
    let mut md = check::markdown(outcome, out_dir).replacen(
        &format!("# {TITLE_FROM}:"),
        &format!("# {TITLE}:"),
        1,
    );
    for case in &outcome.cases {
        if let Some(c) = &case.coverage {
            insert_after(
                &mut md,
                &source_line(case),
                &format!("{}\n\n", span_text(c)),
            );
        }
    }
    md
}

fn source_line(case: &CaseVerdict) -> String {
    format!(
        "{} against {}; source: {}\n\n",
        case.candidate, case.reference, case.source
    )
}

/// `report.html`: the check report, retitled, with each case's span.
pub fn html(outcome: &CheckOutcome, out_dir: &Path) -> String {
    let mut html = check::html(outcome, out_dir)
        .replacen(
            &format!("<title>{TITLE_FROM}</title>"),
            &format!("<title>{TITLE}</title>"),
            1,
        )
        .replacen(&format!("<h1>{TITLE_FROM}:"), &format!("<h1>{TITLE}:"), 1);
    for case in &outcome.cases {
        if let Some(c) = &case.coverage {
            let after = format!(
                "<p>{} against {}; source: {}</p>\n",
                escape::xml(&case.candidate),
                escape::xml(&case.reference),
                escape::xml(&case.source)
            );
            insert_after(
                &mut html,
                &after,
                &format!("<p class=\"coverage\">{}</p>\n", escape::xml(&span_text(c))),
            );
        }
    }
    html
}

/// `junit.xml`: the check suite, retitled.
pub fn junit(outcome: &CheckOutcome) -> String {
    check::junit(outcome).replacen(
        &format!("<testsuites name=\"{TITLE_FROM}\""),
        &format!("<testsuites name=\"{TITLE}\""),
        1,
    )
}

#[derive(Serialize)]
struct CompareSummary<'a> {
    tool: String,
    title: &'static str,
    pass: bool,
    cases: &'a [CaseVerdict],
}

/// Writes the four reports, and appends `report.md` to the file named by
/// `$GITHUB_STEP_SUMMARY` when that is set.
pub fn write_reports(outcome: &CheckOutcome, out_dir: &Path) -> Result<(), OutputError> {
    let md = markdown(outcome, out_dir);
    let json = serde_json::to_string_pretty(&CompareSummary {
        tool: format!("occupant {}", env!("CARGO_PKG_VERSION")),
        title: TITLE,
        pass: outcome.pass(),
        cases: &outcome.cases,
    })
    .expect("verdicts serialize")
        + "\n";
    write_atomic(&out_dir.join(MARKDOWN_FILE), md.as_bytes())?;
    write_atomic(&out_dir.join(HTML_FILE), html(outcome, out_dir).as_bytes())?;
    write_atomic(&out_dir.join(JUNIT_FILE), junit(outcome).as_bytes())?;
    write_atomic(&out_dir.join(SUMMARY_FILE), json.as_bytes())?;
    if let Some(path) = std::env::var_os("GITHUB_STEP_SUMMARY").filter(|p| !p.is_empty()) {
        use std::io::Write as _;
        let path = std::path::PathBuf::from(path);
        std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&path)
            .and_then(|mut f| f.write_all(md.as_bytes()))
            .map_err(|e| OutputError::new(&path, e))?;
    }
    Ok(())
}
