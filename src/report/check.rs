//! The reports of `occupant check` and `occupant compare`: `report.md`
//! (also appended to `$GITHUB_STEP_SUMMARY`), `report.html` (self-contained,
//! figures inline), `junit.xml` and `summary.json`. They only read verdicts
//! and the figures already written.

use crate::compare::verdict::{CaseVerdict, ChannelVerdict, LimitKind};
use crate::output::{OutputError, write_atomic};
use crate::report::plots::PAPER_FIGURES;
use crate::results::CheckOutcome;
use serde::Serialize;
use std::fmt::Write;
use std::path::Path;

pub const MARKDOWN_FILE: &str = "report.md";
pub const HTML_FILE: &str = "report.html";
pub const JUNIT_FILE: &str = "junit.xml";
pub const SUMMARY_FILE: &str = "summary.json";

fn verdict_word(pass: bool) -> &'static str {
    if pass { "pass" } else { "FAIL" }
}

fn ms(t: Option<f64>) -> String {
    t.map_or_else(|| "–".to_owned(), |t| format!("{:.4}", t * 1e3))
}

fn num(x: Option<f64>, digits: usize) -> String {
    x.map_or_else(|| "–".to_owned(), |x| format!("{x:.digits$}"))
}

/// The one-row-per-case table.
pub fn summary_table(cases: &[CaseVerdict]) -> String {
    let mut out = String::new();
    out.push_str("| case | contact t ref. [ms] | contact t cand. [ms] | Δt [s] | closing speed ref. [m/s] | closing speed cand. [m/s] | worst channel: error / tolerance | lowest ISO 18571 | verdict |\n");
    out.push_str("|---|---|---|---|---|---|---|---|---|\n");
    for case in cases {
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
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            case.name,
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
            k.channel,
            k.unit,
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

/// The figures of a case folder, in reading order: the paper's, the poses,
/// the differences, then any other.
pub fn figures_of(folder: &Path) -> Vec<String> {
    let mut present: Vec<String> = std::fs::read_dir(folder)
        .map(|entries| {
            entries
                .filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n.ends_with(".svg") && !n.starts_with('.'))
                .collect()
        })
        .unwrap_or_default();
    let rank = |n: &str| {
        PAPER_FIGURES
            .iter()
            .position(|f| f.file == n)
            .unwrap_or(if n == "poses.svg" {
                7
            } else if n.starts_with("diff_") {
                8
            } else {
                9
            })
    };
    present.sort_by(|a, b| rank(a).cmp(&rank(b)).then(a.cmp(b)));
    present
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

fn heading(outcome: &CheckOutcome) -> String {
    let failed = outcome.cases.iter().filter(|c| !c.pass).count();
    format!(
        "# occupant check: {} ({} case{}, {} failed)\n\n",
        verdict_word(outcome.pass()),
        outcome.cases.len(),
        if outcome.cases.len() == 1 { "" } else { "s" },
        failed
    )
}

/// `report.md`; figures linked relative to the report.
pub fn markdown(outcome: &CheckOutcome, out_dir: &Path) -> String {
    let mut out = heading(outcome);
    out.push_str(&summary_table(&outcome.cases));
    for case in &outcome.cases {
        let _ = write!(
            out,
            "\n## {}: {}\n\n{} against {}; source: {}\n\n",
            case.name,
            verdict_word(case.pass),
            case.candidate,
            case.reference,
            case.source
        );
        out.push_str(&channel_table(case));
        out.push('\n');
        let injury = injury_table(case);
        if !injury.is_empty() {
            out.push_str(&injury);
            out.push('\n');
        }
        out.push_str(&case_failures(case));
        for figure in figures_of(&out_dir.join(&case.name)) {
            let _ = writeln!(out, "![{figure}]({}/{figure})", case.name);
        }
    }
    out
}

fn escape_xml(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\'', "&apos;")
}

/// `junit.xml`: a test suite per case, a test case per channel (and one for
/// the contact), failures with their figures.
pub fn junit(outcome: &CheckOutcome) -> String {
    let total: usize = outcome
        .cases
        .iter()
        .map(|c| {
            c.channels.len() + usize::from(c.contact.is_some()) + usize::from(c.injury.is_some())
        })
        .sum();
    let failed: usize = outcome
        .cases
        .iter()
        .map(|c| {
            c.channels.iter().filter(|x| !x.pass).count()
                + usize::from(c.contact.as_ref().is_some_and(|x| !x.pass))
        })
        .sum();
    let mut out = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        out,
        "<testsuites name=\"occupant check\" tests=\"{total}\" failures=\"{failed}\">"
    );
    for case in &outcome.cases {
        let tests = case.channels.len()
            + usize::from(case.contact.is_some())
            + usize::from(case.injury.is_some());
        let failures = case.channels.iter().filter(|x| !x.pass).count()
            + usize::from(case.contact.as_ref().is_some_and(|x| !x.pass))
            + usize::from(case.injury.as_ref().is_some_and(|x| !x.pass));
        let _ = writeln!(
            out,
            "  <testsuite name=\"{}\" tests=\"{tests}\" failures=\"{failures}\">",
            escape_xml(&case.name)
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
                _ => "",
            };
            let _ = write!(out, "<{tag}{class}>{c}</{tag}>");
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</table>\n");
    out
}

/// `report.html`: self-contained, every figure inline.
pub fn html(outcome: &CheckOutcome, out_dir: &Path) -> String {
    let mut out = String::from(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>occupant check</title>\n<style>\nbody { font-family: sans-serif; margin: 2em; }\ntable { border-collapse: collapse; margin: 1em 0; font-size: 0.85em; }\nth, td { border: 1px solid #bbb; padding: 0.2em 0.5em; text-align: right; }\nth { background: #eee; }\ntd.fail { color: #b00; font-weight: bold; }\ntd.pass { color: #070; }\nfigure { display: inline-block; margin: 0.5em; }\nfigure svg { max-width: 720px; height: auto; }\n</style>\n</head>\n<body>\n",
    );
    let title = heading(outcome);
    let _ = writeln!(
        out,
        "<h1>{}</h1>",
        escape_xml(title.trim_start_matches("# ").trim())
    );
    out.push_str(&html_table(&summary_table(&outcome.cases)));
    for case in &outcome.cases {
        let _ = writeln!(
            out,
            "<h2 id=\"{0}\">{0}: {1}</h2>\n<p>{2} against {3}; source: {4}</p>",
            escape_xml(&case.name),
            verdict_word(case.pass),
            escape_xml(&case.candidate),
            escape_xml(&case.reference),
            escape_xml(&case.source)
        );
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
        for figure in figures_of(&folder) {
            if let Ok(svg) = std::fs::read_to_string(folder.join(&figure)) {
                let _ = writeln!(
                    out,
                    "<figure data-file=\"{}/{}\">{}<figcaption>{}</figcaption></figure>",
                    escape_xml(&case.name),
                    escape_xml(&figure),
                    svg,
                    escape_xml(&figure)
                );
            }
        }
    }
    // On load, count the figures the browser laid out with a non-empty box
    // and record it on <body>: what a headless browser test reads back.
    out.push_str(RENDER_CHECK);
    out.push_str("</body>\n</html>\n");
    out
}

/// Marks `<body data-figures="N" data-figures-rendered="M">` once the page
/// has loaded; no network, no external script.
const RENDER_CHECK: &str = "<script>\nwindow.addEventListener('load', function () {\n  var figures = document.querySelectorAll('figure svg');\n  var rendered = 0;\n  figures.forEach(function (svg) {\n    var box = svg.getBoundingClientRect();\n    var drawn = svg.querySelectorAll('polyline, path, line, polygon, circle, rect').length;\n    if (box.width > 0 && box.height > 0 && drawn > 0) { rendered += 1; }\n  });\n  document.body.setAttribute('data-figures', String(figures.length));\n  document.body.setAttribute('data-figures-rendered', String(rendered));\n});\n</script>\n";

#[derive(Serialize)]
struct CheckSummary<'a> {
    tool: String,
    pass: bool,
    cases: &'a [CaseVerdict],
}

/// Writes the four reports, and appends `report.md` to the file named by
/// `$GITHUB_STEP_SUMMARY` when that is set.
pub fn write_reports(outcome: &CheckOutcome, out_dir: &Path) -> Result<(), OutputError> {
    let md = markdown(outcome, out_dir);
    let json = serde_json::to_string_pretty(&CheckSummary {
        tool: format!("occupant {}", env!("CARGO_PKG_VERSION")),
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
