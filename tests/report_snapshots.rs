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
use occupant::compare::verdict::CaseVerdict;
use occupant::model::contact::ContactEvent;
use occupant::report::check::{channel_table, junit, summary_table};
use occupant::results::{CaseError, CaseOutcome, CheckReport, JudgedCase, Status};
use occupant::scenario::Tolerances;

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
fn outcome() -> CheckReport {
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
        CaseOutcome::Judged(JudgedCase {
            verdict,
            figures: vec!["fig4_x1.svg".into()],
        })
    };
    let errored = CaseOutcome::Errored(CaseError {
        name: "diverging".into(),
        source: "scenarios/diverging.toml".into(),
        message: "analytic solver: the state is non-finite at t = 0.003 s <&>".into(),
    });
    CheckReport {
        title: occupant::results::CHECK_TITLE,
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
    let mut text = summary_table(&outcome.cases);
    for case in outcome.cases.iter().filter_map(CaseOutcome::verdict) {
        text.push('\n');
        text.push_str(&channel_table(case));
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
    let statuses: Vec<Status> = o.cases.iter().map(CaseOutcome::status).collect();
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
