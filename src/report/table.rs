//! The text tables the CLI prints: for `occupant run` the key figures per
//! solver side by side, then the channel-by-channel comparison; for
//! `occupant check` and `compare` the verdicts.

use super::summary::{RunSummary, SolverSummary};
use crate::compare::outcome::{Case, Outcome, Status};
use crate::compare::verdict::CaseVerdict;
use crate::history::KeyFigures;
use crate::model::contact::ContactEvent;
use std::fmt::Write;

fn never_or(x: Option<f64>, scale: f64, digits: usize) -> String {
    x.map_or_else(
        || "never".to_owned(),
        |v| format!("{:.*}", digits, v * scale),
    )
}

type Figure = (&'static str, fn(&KeyFigures) -> String);
type ContactFigure = (&'static str, fn(&ContactEvent) -> String);

const CONTACT_FIGURES: [ContactFigure; 5] = [
    ("  at t [ms]", |c| format!("{:.5}", c.t_s * 1e3)),
    ("  closing speed [m/s]", |c| {
        format!("{:.5}", c.closing_speed_m_per_s)
    }),
    ("  head speed rel [m/s]", |c| {
        format!("{:.5}", c.head_speed_rel_m_per_s)
    }),
    ("  theta2 [rad]", |c| format!("{:.6}", c.theta2_rad)),
    ("  theta3 [rad]", |c| format!("{:.6}", c.theta3_rad)),
];

const FIGURES: [Figure; 9] = [
    ("max x1 [m]", |f| format!("{:.6}", f.max_x1_m)),
    ("  at t [ms]", |f| format!("{:.4}", f.t_max_x1_s * 1e3)),
    ("v1 = 0 at t [ms]", |f| never_or(f.t_v1_zero_s, 1e3, 4)),
    ("theta2 at t_end [rad]", |f| {
        format!("{:.6}", f.theta2_end_rad)
    }),
    ("theta3 at t_end [rad]", |f| {
        format!("{:.6}", f.theta3_end_rad)
    }),
    ("max v_cg3_rel [m/s]", |f| {
        format!("{:.5}", f.max_v_cg3_rel_m_per_s)
    }),
    ("  at t [ms]", |f| {
        format!("{:.3}", f.t_max_v_cg3_rel_s * 1e3)
    }),
    ("energy change [J]", |f| {
        format!("{:.4e}", f.energy_change_j)
    }),
    ("energy drift (rel.)", |f| {
        format!("{:.2e}", f.energy_drift_rel)
    }),
];

/// Key figures, one line each, solvers side by side.
pub fn key_figures(summary: &RunSummary) -> String {
    let columns: Vec<(&str, &SolverSummary)> = [
        ("analytic", summary.analytic.as_ref()),
        ("engine", summary.engine.as_ref()),
    ]
    .into_iter()
    .filter_map(|(name, s)| s.map(|s| (name, s)))
    .collect();
    let mut out = String::new();
    if let Some((_, first)) = columns.first() {
        let first = &first.figures;
        let _ = writeln!(
            out,
            "scenario {} (t_end {} s, {} rows)",
            summary.scenario, first.t_end_s, first.rows
        );
    }
    if let Some(p) = &summary.pulse {
        let _ = writeln!(
            out,
            "pulse {}: peak {:.2} m/s² ({:.2} g), {:.1} ms, ΔV {:.3} m/s",
            p.shape,
            p.peak_deceleration_m_per_s2,
            p.peak_deceleration_m_per_s2 / crate::injury::hic::G,
            p.duration_s * 1e3,
            p.delta_v_m_per_s
        );
    }
    let _ = write!(out, "{:<24}", "");
    for (name, _) in &columns {
        let _ = write!(out, " {name:>14}");
    }
    out.push('\n');
    for (label, show) in FIGURES {
        let _ = write!(out, "{label:<24}");
        for (_, s) in &columns {
            let _ = write!(out, " {:>14}", show(&s.figures));
        }
        out.push('\n');
    }
    if !summary.simulation.panels.is_empty() {
        let _ = write!(out, "{:<24}", "contact with");
        for (_, s) in &columns {
            let panel = s.contact.as_ref().map_or("none", |c| c.panel.as_str());
            let _ = write!(out, " {panel:>14}");
        }
        out.push('\n');
        if columns.iter().any(|(_, s)| s.contact.is_some()) {
            for (label, show) in CONTACT_FIGURES {
                let _ = write!(out, "{label:<24}");
                for (_, s) in &columns {
                    let text = s.contact.as_ref().map_or_else(|| "-".to_owned(), show);
                    let _ = write!(out, " {text:>14}");
                }
                out.push('\n');
            }
        }
        if let Some(c) = summary.comparison.as_ref().and_then(|c| c.contact.as_ref()) {
            let _ = writeln!(
                out,
                "contact, engine - analytic: {:+.3e} s in time, {:+.3e} m/s ({:+.2e} rel.) in closing speed",
                c.t_s_diff, c.closing_speed_diff_m_per_s, c.closing_speed_diff_rel
            );
        }
        let _ = writeln!(out, "after contact: {}", summary.simulation.after_contact);
    }
    if columns.iter().any(|(_, s)| s.injury.is_some()) {
        for (label, show) in INJURY_FIGURES {
            let _ = write!(out, "{label:<24}");
            for (_, s) in &columns {
                let text = s.injury.as_ref().map_or_else(|| "-".to_owned(), show);
                let _ = write!(out, " {text:>14}");
            }
            out.push('\n');
        }
        for (name, s) in &columns {
            let Some(i) = &s.injury else { continue };
            for (hic, during, w1, w2) in [
                (
                    "HIC15",
                    i.hic15_during_contact,
                    i.head.hic15_t1_s,
                    i.head.hic15_t2_s,
                ),
                (
                    "HIC36",
                    i.hic36_during_contact,
                    i.head.hic36_t1_s,
                    i.head.hic36_t2_s,
                ),
            ] {
                // an empty window (a HIC of 0) has no place to name
                if during || w2 <= w1 {
                    continue;
                }
                let first_onset = i
                    .contacts_s
                    .iter()
                    .map(|c| c.0)
                    .fold(f64::INFINITY, f64::min);
                let place = if i.contacts_s.is_empty() {
                    "no contact in the run: the head's whip, not a panel"
                } else if w1 < first_onset {
                    "window before the contact: the head's whip, not the panel"
                } else {
                    "window outside every contact: not the panel's"
                };
                let _ = writeln!(out, "{name} {hic}: {place}");
            }
        }
        let injuries: Vec<(&str, &crate::injury::InjuryFigures)> = columns
            .iter()
            .filter_map(|(name, s)| s.injury.as_ref().map(|i| (*name, i)))
            .collect();
        out.push_str(&fmvss208(&injuries));
    }
    out
}

type InjuryFigure = (&'static str, fn(&crate::injury::InjuryFigures) -> String);

fn yes_no(b: bool) -> String {
    if b { "yes" } else { "no" }.to_owned()
}

/// The head's injury figures `run` prints under a `[contact]` law (CFC 1000
/// resultant; windows in ms).
const INJURY_FIGURES: [InjuryFigure; 17] = [
    ("HIC15", |i| format!("{:.1}", i.head.hic15)),
    ("  window [ms]", |i| {
        format!(
            "{:.1}-{:.1}",
            i.head.hic15_t1_s * 1e3,
            i.head.hic15_t2_s * 1e3
        )
    }),
    ("  during contact", |i| yes_no(i.hic15_during_contact)),
    ("HIC36", |i| format!("{:.1}", i.head.hic36)),
    ("  window [ms]", |i| {
        format!(
            "{:.1}-{:.1}",
            i.head.hic36_t1_s * 1e3,
            i.head.hic36_t2_s * 1e3
        )
    }),
    ("  during contact", |i| yes_no(i.hic36_during_contact)),
    ("a3ms (cumulative) [g]", |i| format!("{:.2}", i.head.a3ms_g)),
    ("peak head [g]", |i| format!("{:.2}", i.head.peak_g)),
    ("contact duration [ms]", |i| {
        format!("{:.3}", i.contact_duration_s * 1e3)
    }),
    ("chest a3ms [g]", |i| format!("{:.2}", i.chest_a3ms_g)),
    ("peak chest [g]", |i| format!("{:.2}", i.chest_peak_g)),
    ("neck tension [N]", |i| {
        format!("{:.0}", i.neck_tension_max_n)
    }),
    ("neck compression [N]", |i| {
        format!("{:.0}", i.neck_compression_max_n)
    }),
    ("neck flexion [N·m]", |i| {
        format!("{:.1}", i.neck_moment_flexion_max_n_m)
    }),
    ("neck extension [N·m]", |i| {
        format!("{:.1}", i.neck_moment_extension_max_n_m)
    }),
    ("Nij", |i| format!("{:.3} {}", i.nij, i.nij_mode)),
    ("head excursion [mm]", |i| {
        format!("{:.1}", i.head_excursion_max_m * 1e3)
    }),
];

/// Each criterion against its FMVSS 208 limit, solvers side by side: the
/// model occupant's figures judged by the standard's limits, apart from
/// (and never beside) the solvers' agreement verdict.
pub fn fmvss208(columns: &[(&str, &crate::injury::InjuryFigures)]) -> String {
    let mut out = String::new();
    let Some((_, first)) = columns.first() else {
        return out;
    };
    let _ = writeln!(
        out,
        "FMVSS 208 criteria (the model occupant against the limits, not the solvers' agreement):"
    );
    let _ = write!(out, "{:<18} {:>10}", "criterion", "limit");
    for (name, _) in columns {
        let _ = write!(out, " {:>22}", name);
    }
    out.push('\n');
    for (k, row) in first.fmvss208.iter().enumerate() {
        let unit = if row.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", row.unit)
        };
        let _ = write!(
            out,
            "{:<18} {:>10}",
            row.criterion,
            format!("{}{unit}", row.limit)
        );
        for (_, i) in columns {
            let text = i.fmvss208.get(k).map_or_else(
                || "-".to_owned(),
                |c| format!("{:.2} {}", c.value, c.word()),
            );
            let _ = write!(out, " {text:>22}");
        }
        out.push('\n');
    }
    out
}

/// The comparison, one channel per line: the differences, the time of the
/// largest, and each solver's peak |value| (over the run, not at that
/// time).
pub fn comparison(summary: &RunSummary) -> String {
    let Some(c) = &summary.comparison else {
        return String::new();
    };
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{} against {}:\n{:<18} {:>7} {:>11} {:>10} {:>11} {:>8} {:>13} {:>13}",
        c.candidate,
        c.reference,
        "channel",
        "unit",
        "max |diff|",
        "rel. peak",
        "rms diff",
        "at [ms]",
        format!("peak {}", c.reference),
        format!("peak {}", c.candidate)
    );
    for ch in &c.channels {
        let _ = writeln!(
            out,
            "{:<18} {:>7} {:>11.3e} {:>10.2e} {:>11.3e} {:>8.2} {:>13.6e} {:>13.6e}",
            ch.channel,
            ch.unit,
            ch.max_abs_diff,
            ch.max_abs_diff_rel_to_peak,
            ch.rms_diff,
            ch.t_max_abs_diff_s * 1e3,
            ch.reference_peak,
            ch.candidate_peak
        );
    }
    out
}

/// The verdict of a check: a line per case (pass, FAIL or ERROR, in the
/// order given), every failure and error, and a closing line counting
/// them: `3 passed, 1 failed, 1 errored`.
pub fn check_report(report: &Outcome) -> String {
    let mut out = String::new();
    for outcome in &report.cases {
        let case = match outcome {
            Case::Judged(j) => &j.verdict,
            Case::Errored(e) => {
                let _ = writeln!(
                    out,
                    "{:<5} {:<24} ({})",
                    super::model::status_word(Status::Error),
                    e.name,
                    e.source
                );
                let _ = writeln!(out, "      {}", e.message);
                continue;
            }
        };
        out.push_str(&case_line(case));
    }
    let _ = writeln!(out, "{}", report.counts());
    out
}

/// `run`'s verdict: what `check` would say of this case, marked as
/// information (the exit status of `run` does not depend on it).
pub fn run_verdict(case: &CaseVerdict) -> String {
    format!(
        "verdict of `occupant check` (engine against analytic, by [tolerance]; not the exit status):\n{}",
        case_line(case)
    )
}

/// A judged case: pass or FAIL, the worst channel against its tolerance,
/// the lowest rating, then every failure.
fn case_line(case: &CaseVerdict) -> String {
    let mut out = String::new();
    {
        let worst = case.worst_channel().map_or_else(String::new, |w| {
            format!(
                "worst {} at {:.2} of its tolerance",
                w.comparison.channel, w.error_to_tolerance
            )
        });
        let lowest = case.lowest_rating().map_or_else(String::new, |(c, r)| {
            format!(", lowest ISO 18571 {:.4} ({c})", r.overall)
        });
        let _ = writeln!(
            out,
            "{:<5} {:<24} {worst}{lowest}",
            super::model::status_word(Status::from_pass(case.pass)),
            case.name
        );
        for failure in case.failures() {
            let _ = writeln!(out, "      {failure}");
        }
    }
    out
}

/// `occupant hic`'s table.
pub fn head_figures(f: &crate::injury::hic::HeadFigures) -> String {
    format!(
        "HIC15 {:.1} from {:.4} s to {:.4} s\nHIC36 {:.1} from {:.4} s to {:.4} s\n3 ms (cumulative) {:.2} g\npeak {:.2} g\n",
        f.hic15,
        f.hic15_t1_s,
        f.hic15_t2_s,
        f.hic36,
        f.hic36_t1_s,
        f.hic36_t2_s,
        f.a3ms_g,
        f.peak_g
    )
}
