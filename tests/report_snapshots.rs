//! Snapshot tests of the text reports for one fixed, hand-made comparison
//! (a case that passes, one that fails, one that errored): the Markdown
//! tables and the JUnit XML, as insta snapshots. The expected files are
//! `tests/snapshots/*.snap` (insta's header, then the report as written);
//! after an intended change of format, rewrite them with
//! `INSTA_UPDATE=always cargo test --release --locked --test main
//! report_snapshots::` (or `cargo insta review`) and review the diff before
//! committing. A mismatch fails and, outside CI, leaves a `.snap.new` beside.

use occupant::compare::ChannelComparison;
use occupant::compare::iso18571::{Grade, Rating};
use occupant::compare::outcome::{Case, CaseError, JudgedCase, Outcome, Status};
use occupant::compare::verdict::CaseVerdict;
use occupant::model::contact::ContactEvent;
use occupant::report::check::{channel_table, junit, summary_table};
use occupant::report::markdown;
use occupant::scenario::Tolerances;
use std::path::Path;

fn comparison(channel: &str, unit: &str, max_abs_diff: f64, peak: f64) -> ChannelComparison {
    ChannelComparison {
        channel: channel.to_owned(),
        unit: unit.to_owned(),
        max_abs_diff,
        t_max_abs_diff_s: 0.0612,
        reference_at_max_diff: 0.5,
        candidate_at_max_diff: 0.5 + max_abs_diff,
        max_abs_diff_rel_to_peak: max_abs_diff / peak,
        rms_diff: max_abs_diff / 2.0,
        reference_peak: peak,
        reference_peak_t_s: 0.1,
        candidate_peak: peak,
        candidate_peak_t_s: 0.1,
    }
}

fn rating(overall: f64) -> Rating {
    Rating {
        corridor: 1.0,
        phase: 1.0,
        magnitude: overall,
        slope: overall,
        overall: 0.6 + 0.4 * overall,
        grade: Grade::of(0.6 + 0.4 * overall),
        shift_samples: 0,
    }
}

fn contact(t_s: f64, closing: f64) -> ContactEvent {
    ContactEvent {
        panel: "instrument_panel".into(),
        t_s,
        head_center_rel_m: [0.45, 0.3],
        head_velocity_rel_m_per_s: [closing, -20.0],
        head_speed_rel_m_per_s: closing.hypot(20.0),
        closing_speed_m_per_s: closing,
        contact_point_m: [0.55, 0.3],
        normal: [-1.0, 0.0],
        theta2_rad: 1.07,
        theta3_rad: 0.69,
    }
}

/// Three cases: one within every tolerance, one with a channel past its
/// absolute tolerance and a contact too late, one whose run failed.
fn outcome() -> Outcome {
    let criteria = Tolerances {
        max_abs: vec![("theta3_rad".into(), 5e-4)],
        max_rel_to_peak: 5e-4,
        contact_time_s: 1e-5,
        closing_speed_rel: 2e-3,
        iso18571_min: 0.94,
        hic_rel: 0.02,
        peak_head_accel_rel: 0.02,
        contact_duration_s: 1e-4,
        allow_partial: false,
    };
    let good = CaseVerdict::new(
        "good",
        "scenarios/good.toml",
        ("analytic", "engine"),
        vec![
            criteria.judge(
                comparison("theta3_rad", "rad", 1.5e-4, 2.75),
                Some(rating(1.0)),
            ),
            criteria.judge(
                comparison("omega3_rad_per_s", "rad/s", 8.9e-3, 98.9),
                Some(rating(0.99)),
            ),
        ],
        Some(criteria.judge_contact(
            Some(&contact(0.0611797, 15.3415)),
            Some(&contact(0.0611779, 15.3403)),
        )),
    );
    let bad = CaseVerdict::new(
        "bad <&>",
        "scenarios/bad.toml",
        ("analytic", "engine"),
        vec![
            criteria.judge(
                comparison("theta3_rad", "rad", 1.6e-2, 2.75),
                Some(rating(0.5)),
            ),
            criteria.judge(comparison("energy_j", "J", 21.9, 121430.0), None),
        ],
        Some(criteria.judge_contact(
            Some(&contact(0.0611797, 15.3415)),
            Some(&contact(0.0613, 15.2)),
        )),
    );
    let judged = |verdict| {
        Case::Judged(JudgedCase {
            verdict,
            figures: vec!["fig4_x1.svg".into()],
        })
    };
    let errored = Case::Errored(CaseError {
        name: "diverging".into(),
        source: "scenarios/diverging.toml".into(),
        message: "analytic solver: the state is non-finite at t = 0.003 s <&>".into(),
    });
    Outcome {
        title: occupant::compare::outcome::CHECK_TITLE,
        cases: vec![judged(good), judged(bad), errored],
    }
}

/// Checks `actual` against `tests/snapshots/{name}.snap`. insta ignores
/// trailing newlines when it compares, so the one newline each report ends
/// with is checked here.
#[track_caller]
fn snapshot(name: &str, actual: &str) {
    assert!(
        actual.ends_with('\n') && !actual.ends_with("\n\n"),
        "{name} ends with one newline"
    );
    insta::with_settings!({ prepend_module_to_snapshot => false, omit_expression => true }, {
        insta::assert_snapshot!(name, actual);
    });
}

#[test]
fn regress_markdown_tables() {
    let outcome = outcome();
    let mut text = markdown::table(&summary_table(&outcome.cases));
    for case in outcome.cases.iter().filter_map(Case::verdict) {
        text.push('\n');
        text.push_str(&markdown::table(&channel_table(case)));
    }
    snapshot("report_tables", &text);
}

#[test]
fn regress_junit_xml() {
    snapshot("junit", &junit(&outcome()));
}

#[test]
fn verdicts_of_the_fixed_comparison() {
    let o = outcome();
    let statuses: Vec<Status> = o.cases.iter().map(Case::status).collect();
    assert_eq!(statuses, [Status::Pass, Status::Fail, Status::Error]);
    assert_eq!(
        o.status(),
        Status::Error,
        "an errored case outranks a failed one"
    );
    assert_eq!(o.counts(), "1 passed, 1 failed, 1 errored");
    let failures = o.cases[1].verdict().unwrap().failures();
    assert_eq!(failures.len(), 4, "{failures:#?}");
    assert!(
        failures[0].starts_with("theta3_rad: max |difference| 1.600e-2 rad > tolerance 5.0e-4")
    );
    // 0.80 is not above the "good" threshold of 0.80: fair
    assert!(
        failures[1].starts_with("theta3_rad: ISO/TS 18571 rating 0.8000 (fair) < minimum 0.94")
    );
    assert!(failures[2].starts_with("contact time: |difference| 1.203e-4 s > tolerance 1.0e-5 s"));
    assert!(failures[3].starts_with("closing speed: relative difference"));
}

// ---------------------------------------------------------------------------
// Hostile names: a case (scenario), dataset, channel, unit, panel or message
// that holds markup, a pipe, code, emphasis, a link, an image, a heading, a
// list, an entity, math or line breaks is written as itself by every
// renderer, and read back as itself by an outside parser (pulldown-cmark
// for the Markdown, roxmltree for the JUnit XML, serde_json for the JSON).

use occupant::report::animation::{Animation, ContactMark, Frame, PanelShape};
use occupant::report::{check, html, json, junit as junit_xml};

/// Every way out of a text at once.
const HOSTILE: &str = "<script>alert(1)</script> | `code` *em* _u_ [l](http://x) ![i](y) \
     # h\n- item &amp; \\ $x$ ~~s~~ <b>bold</b>\r\n[^1] <http://a> \" onload=\"alert(2) \u{1}end";

/// Names that open a block where a text starts a line (a failure starts
/// with its channel's name; a paragraph with the candidate's).
const BLOCK_OPENERS: [&str; 6] = [
    "# heading",
    "- item",
    "1. one",
    "    indented",
    "[x]: http://definition",
    "> quote",
];

/// As a renderer that keeps a text on one line shows it.
fn one_line(text: &str) -> String {
    text.chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect()
}

fn hostile_case_name(k: usize) -> String {
    format!("{HOSTILE} {k}")
}

/// Three cases: a failing one named, sourced and compared by hostile
/// names, with channels named after block openers and two named "pass" and
/// "FAIL" (that fail and pass); a plain one with an animation whose panel
/// is hostile and a figure of a hostile channel; an errored one with a
/// hostile name, source and message. The figures are written into `dir`.
fn hostile_report(dir: &Path) -> Outcome {
    let criteria = Tolerances {
        max_abs: vec![],
        max_rel_to_peak: 5e-4,
        contact_time_s: 1e-5,
        closing_speed_rel: 2e-3,
        iso18571_min: 0.94,
        hic_rel: 0.02,
        peak_head_accel_rel: 0.02,
        contact_duration_s: 1e-4,
        allow_partial: false,
    };
    let failing = |name: &str| criteria.judge(comparison(name, "`u`|", 1.0, 2.0), None);
    let passing = |name: &str| criteria.judge(comparison(name, "rad", 0.0, 2.0), None);
    let mut channels = vec![failing(HOSTILE), failing("pass"), passing("FAIL")];
    channels.extend(BLOCK_OPENERS.iter().map(|n| failing(n)));
    let hostile = CaseVerdict::new(
        &hostile_case_name(1),
        &format!("{HOSTILE}.toml"),
        (&format!("ref {HOSTILE}"), &format!("    > cand {HOSTILE}")),
        channels,
        None,
    );
    let plain = CaseVerdict::new(
        "plain",
        "plain.toml",
        ("analytic", "engine"),
        vec![passing("theta3_rad")],
        None,
    );
    let frame = |t_s: f64| Frame {
        t_s,
        theta2_rad: 0.1,
        theta3_rad: 0.2,
        neck_m: [0.1, 0.5],
        head_center_m: [0.2, 0.6],
        head_top_m: [0.25, 0.7],
    };
    let mark = Some(ContactMark {
        panel: HOSTILE.into(),
        t_s: 0.05,
        point_m: [0.5, 0.6],
    });
    let animation = Animation {
        torso_length_m: 0.5,
        head_length_m: 0.2,
        head_radius_m: Some(0.1),
        head_center_from_neck_m: Some(0.1),
        panels: vec![PanelShape {
            name: HOSTILE.into(),
            points_m: vec![[0.5, 0.0], [0.6, 0.0], [0.6, 1.0]],
        }],
        analytic: vec![frame(0.0), frame(0.1)],
        engine: vec![frame(0.0), frame(0.1)],
        analytic_contact: mark.clone(),
        engine_contact: mark,
    };
    let folder = dir.join("plain");
    std::fs::create_dir_all(&folder).unwrap();
    std::fs::write(folder.join("animation.json"), animation.to_json()).unwrap();
    let times = [0.0, 0.01, 0.02];
    let svg =
        occupant::report::plots::pair_figure(HOSTILE, &times, &[0.0, 1.0, 0.5], &[0.0, 1.1, 0.4])
            .unwrap();
    std::fs::write(folder.join("diff.svg"), svg).unwrap();
    let errored = Case::Errored(CaseError {
        name: hostile_case_name(3),
        source: format!("{HOSTILE}.toml"),
        message: format!("run failed: {HOSTILE}"),
    });
    Outcome {
        title: occupant::compare::outcome::COMPARE_TITLE,
        cases: vec![
            Case::Judged(JudgedCase {
                verdict: hostile,
                figures: vec![],
            }),
            Case::Judged(JudgedCase {
                verdict: plain,
                figures: vec!["animation.json".into(), "diff.svg".into()],
            }),
            errored,
        ],
    }
}

/// What a Markdown text holds, as a CommonMark parser (with GitHub's
/// tables, strikethrough, task lists, footnotes and math) reads it.
#[derive(Debug, Default)]
struct Read {
    headings: Vec<(usize, String)>,
    paragraphs: Vec<String>,
    items: Vec<String>,
    /// Per table, per row, the cells' text.
    tables: Vec<Vec<Vec<String>>>,
    links: Vec<String>,
    code: Vec<String>,
    /// Everything else that is markup: HTML, emphasis, math, quotes, code
    /// blocks, footnotes, nested lists.
    markup: Vec<String>,
}

fn read_markdown(text: &str) -> Read {
    use pulldown_cmark::{Event, Options, Parser, Tag, TagEnd};
    let options = Options::ENABLE_TABLES
        | Options::ENABLE_STRIKETHROUGH
        | Options::ENABLE_TASKLISTS
        | Options::ENABLE_FOOTNOTES
        | Options::ENABLE_MATH
        | Options::ENABLE_GFM;
    let mut read = Read::default();
    let mut current = String::new();
    let mut lists = 0;
    for event in Parser::new_ext(text, options) {
        match event {
            Event::Text(t) => current.push_str(&t),
            Event::Code(c) => {
                read.code.push(c.to_string());
                current.push_str(&c);
            }
            Event::Start(Tag::Heading { .. } | Tag::Paragraph | Tag::TableCell) => current.clear(),
            Event::Start(Tag::Item) => current.clear(),
            Event::End(TagEnd::Heading(level)) => {
                read.headings.push((level as usize, current.clone()))
            }
            Event::End(TagEnd::Paragraph) if lists == 0 => read.paragraphs.push(current.clone()),
            Event::End(TagEnd::Item) => read.items.push(current.clone()),
            Event::Start(Tag::Table(_)) => read.tables.push(Vec::new()),
            Event::Start(Tag::TableHead | Tag::TableRow) => {
                read.tables.last_mut().unwrap().push(Vec::new())
            }
            Event::End(TagEnd::TableCell) => read
                .tables
                .last_mut()
                .unwrap()
                .last_mut()
                .unwrap()
                .push(current.clone()),
            Event::Start(Tag::List(_)) => {
                lists += 1;
                if lists > 1 {
                    read.markup.push("nested list".into());
                }
            }
            Event::End(TagEnd::List(_)) => lists -= 1,
            Event::Start(Tag::Link { dest_url, .. } | Tag::Image { dest_url, .. }) => {
                read.links.push(dest_url.to_string())
            }
            Event::End(_) => {}
            Event::SoftBreak | Event::HardBreak => read.markup.push(format!("{event:?}")),
            other => read.markup.push(format!("{other:?}")),
        }
    }
    read
}

#[test]
fn regress_hostile_names_are_escaped_in_markdown() {
    let dir = tempfile::tempdir().unwrap();
    let report = hostile_report(dir.path());
    let doc = check::document(&report, dir.path()).unwrap();
    let md = occupant::report::markdown::render(&doc, 1);
    let read = read_markdown(&md);
    assert!(
        read.markup.is_empty(),
        "markup from names: {:?}\n{md}",
        read.markup
    );
    assert_eq!(
        read.code,
        ["report.html"],
        "the only code span is the animation's link text"
    );
    assert_eq!(
        read.links,
        ["plain/animation.json", "plain/diff.svg"],
        "the only links are the figures"
    );
    let headings: Vec<&(usize, String)> = read.headings.iter().collect();
    assert_eq!(headings.len(), 4, "{headings:?}");
    assert_eq!(
        headings[1],
        &(2, one_line(&hostile_case_name(1)) + ": FAIL")
    );
    assert_eq!(headings[2], &(2, "plain: pass".to_owned()));
    assert_eq!(
        headings[3],
        &(2, one_line(&hostile_case_name(3)) + ": ERROR")
    );
    let h = one_line(HOSTILE);
    assert!(
        read.paragraphs
            .contains(&format!("    > cand {h} against ref {h}; source: {h}.toml")),
        "the datasets' names as they are: {:?}",
        read.paragraphs
    );
    assert!(
        read.paragraphs
            .contains(&format!("Error (source: {h}.toml): run failed: {h}")),
        "{:?}",
        read.paragraphs
    );
    // the case table: one row per case, nine cells each, the names whole
    let summary = &read.tables[0];
    assert_eq!(summary.len(), 4);
    assert!(summary.iter().all(|row| row.len() == 9), "{summary:?}");
    assert_eq!(summary[1][0], one_line(&hostile_case_name(1)));
    assert_eq!(summary[3][0], one_line(&hostile_case_name(3)));
    // the hostile case's channel table: the channels' and unit's names whole
    let channels = &read.tables[1];
    assert!(channels.iter().all(|row| row.len() == 15), "{channels:?}");
    assert_eq!(channels[1][0], h.trim());
    assert_eq!(channels[1][1], "`u`|");
    for (row, name) in channels[4..].iter().zip(BLOCK_OPENERS) {
        assert_eq!(row[0], name.trim());
    }
    // every failure is one list item that starts with its channel's name
    let failures: Vec<&String> = read.items.iter().collect();
    assert_eq!(failures.len(), 2 + BLOCK_OPENERS.len(), "{failures:?}");
    assert!(failures[0].starts_with(&format!("{h}: max |difference|")));
    for (item, name) in failures[2..].iter().zip(BLOCK_OPENERS) {
        assert!(item.starts_with(&format!("{name}: ")), "{item:?}");
    }
}

#[test]
fn regress_hostile_names_are_escaped_in_the_step_summary() {
    let dir = tempfile::tempdir().unwrap();
    let report = hostile_report(dir.path());
    let md = check::step_summary(&report);
    let read = read_markdown(&md);
    assert!(read.markup.is_empty(), "{:?}\n{md}", read.markup);
    assert_eq!(read.code, ["report.html", "report.md"]);
    assert!(read.links.is_empty(), "{:?}", read.links);
    assert_eq!(read.tables[1][1][0], one_line(HOSTILE).trim());
    assert_eq!(read.items.len(), 2 + BLOCK_OPENERS.len());
}

#[test]
fn regress_hostile_names_are_escaped_in_html() {
    let dir = tempfile::tempdir().unwrap();
    let report = hostile_report(dir.path());
    let page = html::render(&check::document(&report, dir.path()).unwrap());
    // the page's own scripts, and the animation's data: nothing else
    assert_eq!(page.matches("<script").count(), 3, "{page}");
    assert!(!page.contains("<script>alert"), "a name's script is text");
    assert!(!page.contains("<b>"), "a name's markup is text");
    assert!(!page.contains("<http"), "{page}");
    let escaped = "&lt;script&gt;alert(1)&lt;/script&gt;";
    // a backslash is one backslash (the Markdown re-parse doubled it)
    assert!(page.contains("item &amp;amp; \\ $x$"), "{page}");
    // the case heading and anchor, the table cells, the datasets, the
    // failures, the error, the panel in the animation, the figure's label
    for what in [
        format!("<h2 id=\"{escaped}"),
        format!("<td>{escaped}"),
        format!("<p>    &gt; cand {escaped}"),
        format!("<li>{escaped}"),
        format!("<p class=\"error\">Error (source: {escaped}"),
        format!("<title>panel {escaped}"),
        format!("contact with {escaped}"),
    ] {
        assert!(page.contains(&what), "{what} not in the page");
    }
    // the animation's data is JSON that still reads back the panel's name
    let data_start = page.find("class=\"animation-data\">").unwrap();
    let data = &page[data_start + "class=\"animation-data\">".len()..];
    let data = &data[..data.find("</script>").unwrap()];
    assert!(!data.contains('<'), "{data}");
    let back = Animation::from_json(data).unwrap();
    assert_eq!(back.panels[0].name, HOSTILE);
    // every attribute value is quoted whole: no quote from a name (but in
    // the JSON data, where it is a string's `\"`)
    let markup = page.replace(data, "");
    assert!(!markup.contains("\" onload"), "{markup}");
    assert!(markup.contains("&quot; onload=&quot;alert(2)"));
}

#[test]
fn regress_a_cell_class_comes_from_its_status_not_its_text() {
    let dir = tempfile::tempdir().unwrap();
    let report = hostile_report(dir.path());
    let page = html::render(&check::document(&report, dir.path()).unwrap());
    // a failing channel named "pass", a passing one named "FAIL": their
    // names are not verdicts; their verdicts are
    assert!(page.contains("<tr><td>pass</td>"), "{page}");
    assert!(page.contains("<tr><td>FAIL</td>"), "{page}");
    let row = |name: &str| {
        let start = page.find(&format!("<tr><td>{name}</td>")).unwrap();
        page[start..start + page[start..].find("</tr>").unwrap()].to_owned()
    };
    assert!(
        row("pass").ends_with("<td class=\"fail\">FAIL</td>"),
        "{}",
        row("pass")
    );
    assert!(
        row("FAIL").ends_with("<td class=\"pass\">pass</td>"),
        "{}",
        row("FAIL")
    );
    assert_eq!(row("pass").matches("class=").count(), 1);
    assert_eq!(row("FAIL").matches("class=").count(), 1);
}

#[test]
fn regress_hostile_names_are_escaped_in_junit() {
    let dir = tempfile::tempdir().unwrap();
    let report = hostile_report(dir.path());
    let xml = junit_xml::render(&check::test_suites(&report));
    let doc = roxmltree::Document::parse(&xml).unwrap_or_else(|e| panic!("{e}\n{xml}"));
    // XML 1.0 cannot hold U+0001: shown as U+FFFD; everything else as it is
    let kept = |s: &str| s.replace('\u{1}', "\u{FFFD}");
    let suites: Vec<roxmltree::Node> = doc
        .descendants()
        .filter(|n| n.has_tag_name("testsuite"))
        .collect();
    let names: Vec<&str> = suites
        .iter()
        .map(|n| n.attribute("name").unwrap())
        .collect();
    assert_eq!(
        names,
        [
            kept(&hostile_case_name(1)).as_str(),
            "plain",
            kept(&hostile_case_name(3)).as_str()
        ]
    );
    let first = suites[0]
        .children()
        .find(|n| n.has_tag_name("testcase"))
        .unwrap();
    assert_eq!(first.attribute("name"), Some(kept(HOSTILE).as_str()));
    assert_eq!(
        first.attribute("classname"),
        Some(format!("occupant.{}", kept(&hostile_case_name(1))).as_str())
    );
    let failure = first
        .children()
        .find(|n| n.has_tag_name("failure"))
        .unwrap();
    let message = report.cases[0].verdict().unwrap().channels[0].failures[0].clone();
    assert_eq!(failure.attribute("message"), Some(kept(&message).as_str()));
    assert_eq!(failure.text(), Some(kept(&message).as_str()));
    let error = doc.descendants().find(|n| n.has_tag_name("error")).unwrap();
    assert_eq!(
        error.text(),
        Some(kept(&format!("run failed: {HOSTILE}\nsource: {HOSTILE}.toml")).as_str())
    );
    let root = doc.root_element();
    assert_eq!(root.attribute("tests"), Some("11"));
    assert_eq!(root.attribute("failures"), Some("8"));
    assert_eq!(root.attribute("errors"), Some("1"));
}

#[test]
fn hostile_names_round_trip_in_json() {
    let dir = tempfile::tempdir().unwrap();
    let report = hostile_report(dir.path());
    let text = json::render(&check::record(&report)).unwrap();
    let back: serde_json::Value = serde_json::from_str(&text).unwrap();
    let cases = back["cases"].as_array().unwrap();
    assert_eq!(cases[0]["name"], hostile_case_name(1).as_str());
    assert_eq!(
        cases[0]["candidate"],
        format!("    > cand {HOSTILE}").as_str()
    );
    assert_eq!(cases[0]["channels"][0]["channel"], HOSTILE);
    assert_eq!(cases[2]["name"], hostile_case_name(3).as_str());
    assert_eq!(cases[2]["error"], format!("run failed: {HOSTILE}").as_str());
    assert_eq!(back["status"], "error");
}
