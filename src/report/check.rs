//! The reports of `occupant check` and `occupant compare`: `report.md`,
//! `report.html` (self-contained, figures inline), `junit.xml` and
//! `summary.json`, written as one set; and the step summary for GitHub
//! (`$GITHUB_STEP_SUMMARY`). They only read the outcomes, and show exactly
//! the figures each case says it wrote, never what a folder happens to hold.

use super::animation::{ANIMATION_FILE, Animation};
use super::summary::ScenarioFile;
use crate::compare::outcome::{Case, CaseError, JudgedCase, Outcome, Status};
use crate::compare::verdict::{CaseVerdict, ChannelVerdict, LimitKind};
use crate::io::{OutputError, remove_files, write_set};
use serde::Serialize;
use std::fmt::Write;
use std::path::Path;

pub const MARKDOWN_FILE: &str = "report.md";
pub const HTML_FILE: &str = "report.html";
pub const JUNIT_FILE: &str = "junit.xml";
pub const SUMMARY_FILE: &str = "summary.json";

/// The four reports, one set.
pub const REPORT_FILES: [&str; 4] = [MARKDOWN_FILE, HTML_FILE, JUNIT_FILE, SUMMARY_FILE];

fn verdict_word(pass: bool) -> &'static str {
    if pass { "pass" } else { "FAIL" }
}

/// As the tables and headings show a status.
pub fn status_word(status: Status) -> &'static str {
    match status {
        Status::Pass => "pass",
        Status::Fail => "FAIL",
        Status::Error => "ERROR",
    }
}

fn ms(t: Option<f64>) -> String {
    t.map_or_else(|| "–".to_owned(), |t| format!("{:.4}", t * 1e3))
}

fn num(x: Option<f64>, digits: usize) -> String {
    x.map_or_else(|| "–".to_owned(), |x| format!("{x:.digits$}"))
}

/// Text for a Markdown table cell: no pipes, no line breaks.
fn cell(s: &str) -> String {
    super::escape::markdown_cell(s)
}

/// The one-row-per-case table; an errored case has a row with its verdict
/// and no figures.
pub fn summary_table(cases: &[Case]) -> String {
    let mut out = String::new();
    out.push_str("| case | contact t ref. [ms] | contact t cand. [ms] | Δt [s] | closing speed ref. [m/s] | closing speed cand. [m/s] | worst channel: error / tolerance | lowest ISO 18571 | verdict |\n");
    out.push_str("|---|---|---|---|---|---|---|---|---|\n");
    for outcome in cases {
        let case = match outcome {
            Case::Judged(j) => &j.verdict,
            Case::Errored(e) => {
                let _ = writeln!(
                    out,
                    "| {} | – | – | – | – | – | – | – | {} |",
                    cell(&e.name),
                    status_word(Status::Error)
                );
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
                    cell(&w.comparison.channel),
                    w.error,
                    w.tolerance,
                    w.error_to_tolerance
                )
            },
        );
        let lowest = case.lowest_rating().map_or_else(
            || "–".to_owned(),
            |(c, r)| format!("{:.4} {} ({})", r.overall, r.grade.name(), cell(c)),
        );
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            cell(&case.name),
            ms(reference.map(|c| c.t_s)),
            ms(candidate.map(|c| c.t_s)),
            dt,
            num(reference.map(|c| c.closing_speed_m_per_s), 4),
            num(candidate.map(|c| c.closing_speed_m_per_s), 4),
            worst,
            lowest,
            verdict_word(case.pass)
        );
    }
    out
}

fn tolerance_text(c: &ChannelVerdict) -> String {
    match c.tolerance_kind {
        LimitKind::MaxAbs => format!("{:.1e} {}", c.tolerance, c.comparison.unit),
        LimitKind::MaxRelToPeak => format!("{:.1e} of peak", c.tolerance),
    }
}

/// One case's channel table.
pub fn channel_table(case: &CaseVerdict) -> String {
    let mut out = String::new();
    out.push_str("| channel | unit | max \\|diff\\| | at t [ms] | rel. to peak | RMS diff | tolerance | error / tol. | ISO 18571 R | Z | E_P | E_M | E_S | grade | verdict |\n");
    out.push_str("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for c in &case.channels {
        let k = &c.comparison;
        let iso =
            |f: fn(&crate::compare::iso18571::Rating) -> f64| num(c.iso18571.as_ref().map(f), 4);
        let _ = writeln!(
            out,
            "| {} | {} | {:.3e} | {:.2} | {:.2e} | {:.3e} | {} | {:.2} | {} | {} | {} | {} | {} | {} | {} |",
            cell(&k.channel),
            cell(&k.unit),
            k.max_abs_diff,
            k.t_max_abs_diff_s * 1e3,
            k.max_abs_diff_rel_to_peak,
            k.rms_diff,
            tolerance_text(c),
            c.error_to_tolerance,
            iso(|r| r.overall),
            iso(|r| r.corridor),
            iso(|r| r.phase),
            iso(|r| r.magnitude),
            iso(|r| r.slope),
            c.iso18571.as_ref().map_or("–", |r| r.grade.name()),
            verdict_word(c.pass)
        );
    }
    out
}

/// One case's impact figures, reference against candidate.
pub fn injury_table(case: &CaseVerdict) -> String {
    let Some(i) = &case.injury else {
        return String::new();
    };
    let (r, c, d) = (&i.reference, &i.candidate, &i.difference);
    let mut out = String::from(
        "| impact | reference | candidate | difference | tolerance |\n|---|---|---|---|---|\n",
    );
    let mut row = |what: &str, a: String, b: String, diff: String, tol: String| {
        let _ = writeln!(out, "| {what} | {a} | {b} | {diff} | {tol} |");
    };
    let hic_tol = format!("{:.1e} rel.", i.hic_tolerance_rel);
    row(
        "HIC15 (limit 700)",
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
        "HIC36 (limit 1000)",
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
    row(
        "within FMVSS 208",
        r.within_fmvss208.to_string(),
        c.within_fmvss208.to_string(),
        "–".into(),
        "–".into(),
    );
    out
}

fn case_failures(case: &CaseVerdict) -> String {
    let failures = case.failures();
    if failures.is_empty() {
        return String::new();
    }
    let mut out = String::from("Failures:\n\n");
    for f in failures {
        let _ = writeln!(out, "- {f}");
    }
    out.push('\n');
    out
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
    format!("# {}: {}\n\n", report.title, verdict_line(report))
}

/// An errored case's paragraph: where it came from and what stopped it.
fn error_paragraph(e: &CaseError) -> String {
    format!("Error (source: {}): {}\n", e.source, e.message)
}

/// `report.md`; figures linked relative to the report.
pub fn markdown(report: &Outcome) -> String {
    let mut out = heading(report);
    out.push_str(&summary_table(&report.cases));
    for outcome in &report.cases {
        let JudgedCase {
            verdict: case,
            figures,
        } = match outcome {
            Case::Judged(j) => j,
            Case::Errored(e) => {
                let _ = write!(
                    out,
                    "\n## {}: {}\n\n{}",
                    e.name,
                    status_word(Status::Error),
                    error_paragraph(e)
                );
                continue;
            }
        };
        let _ = write!(
            out,
            "\n## {}: {}\n\n{} against {}; source: {}\n\n",
            case.name,
            verdict_word(case.pass),
            case.candidate,
            case.reference,
            case.source
        );
        if let Some(c) = &case.coverage {
            let _ = writeln!(out, "{}\n", span_text(c));
        }
        if let Some(note) = &case.iso18571_note {
            let _ = writeln!(out, "Note: {note}.\n");
        }
        out.push_str(&channel_table(case));
        out.push('\n');
        let injury = injury_table(case);
        if !injury.is_empty() {
            out.push_str(&injury);
            out.push('\n');
        }
        out.push_str(&case_failures(case));
        for figure in figures {
            if figure == ANIMATION_FILE {
                let _ = writeln!(
                    out,
                    "[{figure}]({}/{figure}) (the occupant moving, both solvers: in `{HTML_FILE}`)\n",
                    case.name
                );
            } else {
                let _ = writeln!(out, "![{figure}]({}/{figure})", case.name);
            }
        }
    }
    out
}

/// The step summary for GitHub (`$GITHUB_STEP_SUMMARY`): the verdict, the
/// case table, and for every case that did not pass its failing channels or
/// its error. No figures: GitHub cannot show images linked by relative
/// paths, and they are in `report.html`.
pub fn step_summary(report: &Outcome) -> String {
    let mut out = format!("## {}: {}\n\n", report.title, verdict_line(report));
    out.push_str(&summary_table(&report.cases));
    for outcome in &report.cases {
        match outcome {
            Case::Judged(JudgedCase { verdict: case, .. }) if !case.pass => {
                let _ = writeln!(
                    out,
                    "\n### {}: {}\n\n{} against {}; source: {}\n",
                    case.name,
                    verdict_word(case.pass),
                    case.candidate,
                    case.reference,
                    case.source
                );
                let failing: Vec<&ChannelVerdict> =
                    case.channels.iter().filter(|c| !c.pass).collect();
                if !failing.is_empty() {
                    out.push_str("| failing channel | unit | max \\|diff\\| | at t [ms] | tolerance | error / tol. | ISO 18571 R | grade |\n|---|---|---|---|---|---|---|---|\n");
                    for c in failing {
                        let k = &c.comparison;
                        let _ = writeln!(
                            out,
                            "| {} | {} | {:.3e} | {:.2} | {} | {:.2} | {} | {} |",
                            cell(&k.channel),
                            cell(&k.unit),
                            k.max_abs_diff,
                            k.t_max_abs_diff_s * 1e3,
                            tolerance_text(c),
                            c.error_to_tolerance,
                            num(c.iso18571.as_ref().map(|r| r.overall), 4),
                            c.iso18571.as_ref().map_or("–", |r| r.grade.name()),
                        );
                    }
                    out.push('\n');
                }
                for f in case.failures() {
                    let _ = writeln!(out, "- {f}");
                }
            }
            Case::Errored(e) => {
                let _ = write!(
                    out,
                    "\n### {}: {}\n\n{}",
                    e.name,
                    status_word(Status::Error),
                    error_paragraph(e)
                );
            }
            Case::Judged(_) => {}
        }
    }
    let _ = writeln!(
        out,
        "\nEvery channel table and figure is in `{HTML_FILE}` beside `{MARKDOWN_FILE}` in the check's output folder."
    );
    out
}

fn escape_xml(s: &str) -> String {
    super::escape::xml(s)
}

/// `junit.xml`: a test suite per case, a test case per channel (and one for
/// the contact and one for the impact), failures with their figures; an
/// errored case is a suite with one test case `run` holding an `<error>`.
pub fn junit(report: &Outcome) -> String {
    let tests_of = |c: &CaseVerdict| {
        c.channels.len() + usize::from(c.contact.is_some()) + usize::from(c.injury.is_some())
    };
    let failures_of = |c: &CaseVerdict| {
        c.channels.iter().filter(|x| !x.pass).count()
            + usize::from(c.contact.as_ref().is_some_and(|x| !x.pass))
            + usize::from(c.injury.as_ref().is_some_and(|x| !x.pass))
    };
    let total: usize = report
        .cases
        .iter()
        .map(|c| c.verdict().map_or(1, tests_of))
        .sum();
    let failed: usize = report
        .cases
        .iter()
        .filter_map(Case::verdict)
        .map(failures_of)
        .sum();
    let mut out = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        out,
        "<testsuites name=\"{}\" tests=\"{total}\" failures=\"{failed}\" errors=\"{}\">",
        escape_xml(report.title),
        report.errored()
    );
    for outcome in &report.cases {
        let case = match outcome {
            Case::Judged(j) => &j.verdict,
            Case::Errored(e) => {
                let name = escape_xml(&e.name);
                let _ = writeln!(
                    out,
                    "  <testsuite name=\"{name}\" tests=\"1\" failures=\"0\" errors=\"1\">\n    <testcase classname=\"occupant.{name}\" name=\"run\">\n      <error message=\"{}\" type=\"error\">{}\nsource: {}</error>\n    </testcase>\n  </testsuite>",
                    escape_xml(&e.message),
                    escape_xml(&e.message),
                    escape_xml(&e.source)
                );
                continue;
            }
        };
        let _ = writeln!(
            out,
            "  <testsuite name=\"{}\" tests=\"{}\" failures=\"{}\" errors=\"0\">",
            escape_xml(&case.name),
            tests_of(case),
            failures_of(case)
        );
        let mut testcase = |name: &str, failures: &[String]| {
            let _ = write!(
                out,
                "    <testcase classname=\"occupant.{}\" name=\"{}\"",
                escape_xml(&case.name),
                escape_xml(name)
            );
            if failures.is_empty() {
                out.push_str("/>\n");
            } else {
                let _ = writeln!(
                    out,
                    ">\n      <failure message=\"{}\" type=\"tolerance\">{}</failure>\n    </testcase>",
                    escape_xml(&failures[0]),
                    escape_xml(&failures.join("\n"))
                );
            }
        };
        for c in &case.channels {
            testcase(&c.comparison.channel, &c.failures);
        }
        if let Some(contact) = &case.contact {
            testcase("contact", &contact.failures);
        }
        if let Some(injury) = &case.injury {
            testcase("injury", &injury.failures);
        }
        out.push_str("  </testsuite>\n");
    }
    out.push_str("</testsuites>\n");
    out
}

/// Markdown table → HTML table (the tables above are simple: no pipes in
/// cells but the escaped ones).
fn html_table(markdown: &str) -> String {
    let mut out = String::from("<table>\n");
    for (i, line) in markdown.lines().enumerate() {
        if i == 1 {
            continue; // the |---| rule
        }
        let cells: Vec<String> = line
            .trim()
            .trim_matches('|')
            .replace("\\|", "\u{1}")
            .split('|')
            .map(|c| escape_xml(c.trim()).replace('\u{1}', "|"))
            .collect();
        let tag = if i == 0 { "th" } else { "td" };
        out.push_str("<tr>");
        for c in cells {
            let class = match c.as_str() {
                "FAIL" => " class=\"fail\"",
                "pass" => " class=\"pass\"",
                "ERROR" => " class=\"error\"",
                _ => "",
            };
            let _ = write!(out, "<{tag}{class}>{c}</{tag}>");
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</table>\n");
    out
}

/// `report.html`: self-contained, every figure inline, read from
/// `out_dir/<case>/<figure>` for exactly the figures each case wrote (a
/// figure that cannot be read is an error, not a silent gap).
pub fn html(report: &Outcome, out_dir: &Path) -> Result<String, OutputError> {
    let mut out =         "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>TITLE</title>\n<style>\nbody { font-family: sans-serif; margin: 2em; }\ntable { border-collapse: collapse; margin: 1em 0; font-size: 0.85em; }\nth, td { border: 1px solid #bbb; padding: 0.2em 0.5em; text-align: right; }\nth { background: #eee; }\ntd.fail, td.error { color: #b00; font-weight: bold; }\ntd.pass { color: #070; }\np.error { color: #b00; }\nfigure { display: inline-block; margin: 0.5em; }\nfigure svg { max-width: 720px; height: auto; }\ndiv.animation svg { max-width: 720px; height: auto; border: 1px solid #ddd; }\ninput.animation-slider { width: 600px; }\n</style>\n</head>\n<body>\n"
        .replacen("TITLE", &escape_xml(report.title), 1);
    let title = heading(report);
    let _ = writeln!(
        out,
        "<h1>{}</h1>",
        escape_xml(title.trim_start_matches("# ").trim())
    );
    out.push_str(&html_table(&summary_table(&report.cases)));
    for outcome in &report.cases {
        let JudgedCase {
            verdict: case,
            figures,
        } = match outcome {
            Case::Judged(j) => j,
            Case::Errored(e) => {
                let _ = writeln!(
                    out,
                    "<h2 id=\"{0}\">{0}: {1}</h2>\n<p class=\"error\">{2}</p>",
                    escape_xml(&e.name),
                    status_word(Status::Error),
                    escape_xml(error_paragraph(e).trim())
                );
                continue;
            }
        };
        let _ = writeln!(
            out,
            "<section class=\"case\">\n<h2 id=\"{0}\">{0}: {1}</h2>\n<p>{2} against {3}; source: {4}</p>",
            escape_xml(&case.name),
            verdict_word(case.pass),
            escape_xml(&case.candidate),
            escape_xml(&case.reference),
            escape_xml(&case.source)
        );
        if let Some(c) = &case.coverage {
            let _ = writeln!(
                out,
                "<p class=\"coverage\">{}</p>",
                escape_xml(&span_text(c))
            );
        }
        if let Some(note) = &case.iso18571_note {
            let _ = writeln!(out, "<p class=\"coverage\">Note: {}.</p>", escape_xml(note));
        }
        out.push_str(&html_table(&channel_table(case)));
        let injury = injury_table(case);
        if !injury.is_empty() {
            out.push_str(&html_table(&injury));
        }
        let failures = case.failures();
        if !failures.is_empty() {
            out.push_str("<ul class=\"failures\">\n");
            for f in failures {
                let _ = writeln!(out, "<li>{}</li>", escape_xml(f));
            }
            out.push_str("</ul>\n");
        }
        let folder = out_dir.join(&case.name);
        for figure in figures {
            let path = folder.join(figure);
            let svg = std::fs::read_to_string(&path).map_err(|e| OutputError::new(&path, e))?;
            if figure == ANIMATION_FILE {
                let animation = Animation::from_json(&svg).map_err(|e| {
                    OutputError::new(
                        &path,
                        std::io::Error::new(std::io::ErrorKind::InvalidData, e),
                    )
                })?;
                out.push_str(&super::animation::html(&animation, &escape_xml(&case.name)));
                continue;
            }
            let _ = writeln!(
                out,
                "<figure data-file=\"{}/{}\">{}<figcaption>{}</figcaption></figure>",
                escape_xml(&case.name),
                escape_xml(figure),
                svg,
                escape_xml(figure)
            );
        }
        out.push_str("</section>\n");
    }
    // On load, count the figures the browser laid out with a non-empty box
    // and record it on <body>: what a headless browser test reads back.
    out.push_str(RENDER_CHECK);
    out.push_str(super::animation::SCRIPT);
    out.push_str("</body>\n</html>\n");
    Ok(out)
}

/// Marks `<body data-figures="N" data-figures-rendered="M">` once the page
/// has loaded; no network, no external script.
const RENDER_CHECK: &str = "<script>\nwindow.addEventListener('load', function () {\n  var figures = document.querySelectorAll('figure svg');\n  var rendered = 0;\n  figures.forEach(function (svg) {\n    var box = svg.getBoundingClientRect();\n    var drawn = svg.querySelectorAll('polyline, path, line, polygon, circle, rect').length;\n    if (box.width > 0 && box.height > 0 && drawn > 0) { rendered += 1; }\n  });\n  document.body.setAttribute('data-figures', String(figures.length));\n  document.body.setAttribute('data-figures-rendered', String(rendered));\n});\n</script>\n";

/// One case in `summary.json`: `"status"` first, then the verdict and the
/// figures, or the error.
#[derive(Serialize)]
#[serde(untagged)]
enum CaseSummary<'a> {
    Judged {
        status: &'static str,
        #[serde(flatten)]
        verdict: &'a CaseVerdict,
        /// The case's file (absolute path, SHA-256), when it is one.
        #[serde(skip_serializing_if = "Option::is_none")]
        file: Option<ScenarioFile>,
        figures: &'a [String],
    },
    Errored {
        status: &'static str,
        name: &'a str,
        source: &'a str,
        #[serde(skip_serializing_if = "Option::is_none")]
        file: Option<ScenarioFile>,
        error: &'a str,
    },
}

#[derive(Serialize)]
struct CheckSummary<'a> {
    tool: String,
    status: &'static str,
    pass: bool,
    passed: usize,
    failed: usize,
    errored: usize,
    cases: Vec<CaseSummary<'a>>,
}

/// `summary.json`: every figure, verdict and error.
pub fn summary_json(report: &Outcome) -> String {
    let cases = report
        .cases
        .iter()
        .map(|c| match c {
            Case::Judged(j) => CaseSummary::Judged {
                status: c.status().name(),
                verdict: &j.verdict,
                file: ScenarioFile::existing(Path::new(&j.verdict.source)),
                figures: &j.figures,
            },
            Case::Errored(e) => CaseSummary::Errored {
                status: c.status().name(),
                name: &e.name,
                source: &e.source,
                file: ScenarioFile::existing(Path::new(&e.source)),
                error: &e.message,
            },
        })
        .collect();
    serde_json::to_string_pretty(&CheckSummary {
        tool: format!("occupant {}", env!("CARGO_PKG_VERSION")),
        status: report.status().name(),
        pass: report.pass(),
        passed: report.passed(),
        failed: report.failed(),
        errored: report.errored(),
        cases,
    })
    .expect("verdicts serialize")
        + "\n"
}

/// Removes the reports of an earlier check or comparison from `out_dir`.
pub fn remove_reports(out_dir: &Path) -> Result<(), OutputError> {
    remove_files(out_dir, &REPORT_FILES)
}

/// Writes the four reports into `out_dir` as one set: the old set is
/// removed first, and the new one is there whole or not at all.
pub fn write_check_reports(report: &Outcome, out_dir: &Path) -> Result<(), OutputError> {
    let md = markdown(report);
    let html = html(report, out_dir)?;
    let junit = junit(report);
    let json = summary_json(report);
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
