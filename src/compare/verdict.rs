//! Judging a comparison against [`Tolerances`]: per channel (max
//! difference, ISO/TS 18571 rating), for the contact (time, closing speed)
//! and for the impact (HIC, peak head acceleration, contact duration).

use super::iso18571::Rating;
use super::{ChannelComparison, ContactComparison, Coverage, InjuryComparison};
use crate::injury::InjuryFigures;
use crate::model::contact::ContactEvent;
use crate::scenario::Tolerances;
use serde::Serialize;

/// How a channel's difference is measured against its tolerance.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LimitKind {
    /// max |difference|, in the channel's unit
    MaxAbs,
    /// max |difference| / max |reference|
    MaxRelToPeak,
}

/// One channel, judged.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ChannelVerdict {
    /// The channel's comparison figures.
    #[serde(flatten)]
    pub comparison: ChannelComparison,
    /// How the channel is judged: by max |difference| (`[tolerance] max_abs`) or
    /// relative to the reference's peak (`max_rel_to_peak`).
    pub tolerance_kind: LimitKind,
    /// The bound, in the channel's unit or relative, as `tolerance_kind` says.
    pub tolerance: f64,
    /// The difference measured the tolerance's way.
    pub error: f64,
    /// `error` / `tolerance`: above 1 fails.
    pub error_to_tolerance: f64,
    /// `null` for channels the rating does not apply to.
    pub iso18571: Option<Rating>,
    /// The least ISO/TS 18571 rating accepted (`[tolerance] iso18571_min`).
    pub iso18571_min: f64,
    /// Whether the channel is within its tolerance and rating.
    pub pass: bool,
    /// Why it failed, with the figures; empty when it passed.
    pub failures: Vec<String>,
}

impl Tolerances {
    fn limit(&self, channel: &str) -> (LimitKind, f64) {
        self.max_abs
            .iter()
            .find(|(c, _)| c == channel)
            .map_or((LimitKind::MaxRelToPeak, self.max_rel_to_peak), |(_, v)| {
                (LimitKind::MaxAbs, *v)
            })
    }

    /// Judges one channel.
    pub fn judge(&self, comparison: ChannelComparison, rating: Option<Rating>) -> ChannelVerdict {
        let (kind, tolerance) = self.limit(&comparison.channel);
        let error = match kind {
            LimitKind::MaxAbs => comparison.max_abs_diff,
            LimitKind::MaxRelToPeak => comparison.max_abs_diff_rel_to_peak,
        };
        let mut failures = Vec::new();
        let zero_reference = comparison.reference_peak == 0.0 && comparison.max_abs_diff != 0.0;
        if kind == LimitKind::MaxRelToPeak && zero_reference {
            failures.push(format!(
                "{0}: the reference is zero throughout, so a difference relative to its peak is undefined (max |difference| {1:.3e}{2}, at t = {3} s: candidate {4}); judge it by an absolute bound: --max-abs {0}=VALUE (compare) or [tolerance] max_abs = {{ {0} = VALUE }} (check)",
                comparison.channel,
                comparison.max_abs_diff,
                if comparison.unit.is_empty() {
                    String::new()
                } else {
                    format!(" {}", comparison.unit)
                },
                comparison.t_max_abs_diff_s,
                comparison.candidate_at_max_diff
            ));
        } else if error > tolerance || error.is_nan() {
            let what = match kind {
                LimitKind::MaxAbs => format!("max |difference| {error:.3e} {}", comparison.unit),
                LimitKind::MaxRelToPeak => format!("max |difference| / peak {error:.3e}"),
            };
            failures.push(format!(
                "{}: {what} > tolerance {tolerance:.1e}, worst at t = {} s: reference {}, candidate {}",
                comparison.channel,
                comparison.t_max_abs_diff_s,
                comparison.reference_at_max_diff,
                comparison.candidate_at_max_diff
            ));
        }
        if let Some(r) = &rating
            && (r.overall < self.iso18571_min || r.overall.is_nan())
        {
            failures.push(format!(
                "{}: ISO/TS 18571 rating {:.4} ({}) < minimum {} (corridor {:.4}, phase {:.4}, magnitude {:.4}, slope {:.4})",
                comparison.channel,
                r.overall,
                r.grade.name(),
                self.iso18571_min,
                r.corridor,
                r.phase,
                r.magnitude,
                r.slope
            ));
        }
        ChannelVerdict {
            tolerance_kind: kind,
            tolerance,
            error,
            error_to_tolerance: error / tolerance,
            iso18571: rating,
            iso18571_min: self.iso18571_min,
            pass: failures.is_empty(),
            failures,
            comparison,
        }
    }

    /// Judges the two solvers' first contacts.
    pub fn judge_contact(
        &self,
        reference: Option<&ContactEvent>,
        candidate: Option<&ContactEvent>,
    ) -> ContactVerdict {
        let mut failures = Vec::new();
        let difference = match (reference, candidate) {
            (Some(r), Some(c)) => {
                let d = ContactComparison::new(r, c);
                if !d.same_panel {
                    failures.push(format!(
                        "contact: the reference hits {:?} first, the candidate {:?}",
                        r.panel, c.panel
                    ));
                }
                if d.t_s_diff.abs() > self.contact_time_s || d.t_s_diff.is_nan() {
                    failures.push(format!(
                        "contact time: |difference| {:.3e} s > tolerance {:.1e} s (reference {} s, candidate {} s)",
                        d.t_s_diff.abs(),
                        self.contact_time_s,
                        r.t_s,
                        c.t_s
                    ));
                }
                if d.closing_speed_diff_rel.abs() > self.closing_speed_rel
                    || d.closing_speed_diff_rel.is_nan()
                {
                    failures.push(format!(
                        "closing speed: relative difference {:.3e} > tolerance {:.1e} (reference {} m/s, candidate {} m/s)",
                        d.closing_speed_diff_rel.abs(),
                        self.closing_speed_rel,
                        r.closing_speed_m_per_s,
                        c.closing_speed_m_per_s
                    ));
                }
                Some(d)
            }
            (Some(r), None) => {
                failures.push(format!(
                    "contact: the reference hits {:?} at {} s, the candidate never does",
                    r.panel, r.t_s
                ));
                None
            }
            (None, Some(c)) => {
                failures.push(format!(
                    "contact: the candidate hits {:?} at {} s, the reference never does",
                    c.panel, c.t_s
                ));
                None
            }
            (None, None) => None,
        };
        ContactVerdict {
            reference: reference.cloned(),
            candidate: candidate.cloned(),
            difference,
            contact_time_tolerance_s: self.contact_time_s,
            closing_speed_tolerance_rel: self.closing_speed_rel,
            pass: failures.is_empty(),
            failures,
        }
    }
}

impl Tolerances {
    /// Judges the impact figures of the two solvers.
    pub fn judge_injury(
        &self,
        reference: &InjuryFigures,
        candidate: &InjuryFigures,
    ) -> InjuryVerdict {
        let d = InjuryComparison::new(reference, candidate);
        let mut failures = Vec::new();
        let mut check = |what: &str, diff: f64, tol: f64, r: f64, c: f64, unit: &str| {
            if diff.abs() > tol || diff.is_nan() {
                failures.push(format!(
                    "{what}: difference {:.3e}{unit} > tolerance {tol:.1e}{unit} (reference {r}, candidate {c})",
                    diff.abs()
                ));
            }
        };
        let (r, c) = (&reference.head, &candidate.head);
        check(
            "HIC15 (relative)",
            d.hic15_diff_rel,
            self.hic_rel,
            r.hic15,
            c.hic15,
            "",
        );
        check(
            "HIC36 (relative)",
            d.hic36_diff_rel,
            self.hic_rel,
            r.hic36,
            c.hic36,
            "",
        );
        check(
            "peak head acceleration (relative)",
            d.peak_head_g_diff_rel,
            self.peak_head_accel_rel,
            r.peak_g,
            c.peak_g,
            "",
        );
        check(
            "contact duration",
            d.contact_duration_diff_s,
            self.contact_duration_s,
            reference.contact_duration_s,
            candidate.contact_duration_s,
            " s",
        );
        InjuryVerdict {
            reference: reference.clone(),
            candidate: candidate.clone(),
            difference: d,
            hic_tolerance_rel: self.hic_rel,
            peak_head_accel_tolerance_rel: self.peak_head_accel_rel,
            contact_duration_tolerance_s: self.contact_duration_s,
            pass: failures.is_empty(),
            failures,
        }
    }
}

/// The impact figures, judged.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct InjuryVerdict {
    /// The reference's impact figures.
    pub reference: InjuryFigures,
    /// The candidate's impact figures.
    pub candidate: InjuryFigures,
    /// The candidate's figures less the reference's.
    pub difference: InjuryComparison,
    /// The bound on the HIC15 and HIC36 differences, relative (`[tolerance] hic_rel`).
    pub hic_tolerance_rel: f64,
    /// The bound on the peak head acceleration difference, relative
    /// (`[tolerance] peak_head_accel_rel`).
    pub peak_head_accel_tolerance_rel: f64,
    /// The bound on the contact duration difference \[s\]
    /// (`[tolerance] contact_duration_s`).
    pub contact_duration_tolerance_s: f64,
    /// Whether every impact figure is within its bound.
    pub pass: bool,
    /// Why it failed, with the figures; empty when it passed.
    pub failures: Vec<String>,
}

/// The contacts, judged.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ContactVerdict {
    /// The reference's first contact, if any.
    pub reference: Option<ContactEvent>,
    /// The candidate's first contact, if any.
    pub candidate: Option<ContactEvent>,
    /// How the contacts differ, when both solvers saw one.
    pub difference: Option<ContactComparison>,
    /// The bound on the contact time difference \[s\] (`[tolerance] contact_time_s`).
    pub contact_time_tolerance_s: f64,
    /// The bound on the closing speed difference, relative
    /// (`[tolerance] closing_speed_rel`).
    pub closing_speed_tolerance_rel: f64,
    /// Whether the contacts agree within their bounds.
    pub pass: bool,
    /// Why they disagree, with the figures; empty when they agree.
    pub failures: Vec<String>,
}

/// One case (a scenario, or a pair of files), judged.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CaseVerdict {
    /// The case's name (the scenario's `name`, or `compare`).
    pub name: String,
    /// Where the case came from (the scenario file, or the files compared).
    pub source: String,
    /// The reference's name (a solver, or a file).
    pub reference: String,
    /// The candidate's name (a solver, or a file).
    pub candidate: String,
    /// Each channel, judged.
    pub channels: Vec<ChannelVerdict>,
    /// The first contacts, judged, when the case has panels.
    pub contact: Option<ContactVerdict>,
    /// Under a `[contact]` law.
    pub injury: Option<InjuryVerdict>,
    /// The spans compared, when judged (see [`Coverage`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub coverage: Option<Coverage>,
    /// The span the ISO/TS 18571 ratings cover when it is shorter than the
    /// histories (a run longer than the rating's 3 s): `[t0, t1]` \[s\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub iso18571_rated_s: Option<[f64; 2]>,
    /// The note saying so.
    #[serde(skip)]
    pub iso18571_note: Option<String>,
    /// Whether the case passes: every channel, the contacts and the impact
    /// figures.
    pub pass: bool,
}

impl CaseVerdict {
    /// The verdict of one case (scenario `name` read from `source`): the
    /// candidate solver against the reference by their channel and contact
    /// verdicts; it passes when every one of them does.
    pub fn new(
        name: &str,
        source: &str,
        (reference, candidate): (&str, &str),
        channels: Vec<ChannelVerdict>,
        contact: Option<ContactVerdict>,
    ) -> CaseVerdict {
        let pass = channels.iter().all(|c| c.pass) && contact.as_ref().is_none_or(|c| c.pass);
        CaseVerdict {
            name: name.to_owned(),
            source: source.to_owned(),
            reference: reference.to_owned(),
            candidate: candidate.to_owned(),
            channels,
            contact,
            injury: None,
            coverage: None,
            iso18571_rated_s: None,
            iso18571_note: None,
            pass,
        }
    }

    /// With the span the ratings cover, when shorter than the histories
    /// that end at `t_end_s`.
    pub fn with_rated_span(mut self, rated: Option<[f64; 2]>, t_end_s: f64) -> CaseVerdict {
        self.iso18571_note = rated.map(|[t0, t1]| {
            format!(
                "the ISO/TS 18571 ratings cover {t0} s to {t1} s of the run's {t_end_s} s: the rating is bounded to 3 s at 10 kHz (a crash event lasts well under 0.3 s); the other judgements cover the whole run"
            )
        });
        self.iso18571_rated_s = rated;
        self
    }

    /// With the spans judged too: a partial span fails the case unless it
    /// was allowed.
    pub fn with_coverage(mut self, coverage: Coverage) -> CaseVerdict {
        self.pass &= coverage.pass;
        self.coverage = Some(coverage);
        self
    }

    /// Notes that do not fail the case (an allowed partial span).
    pub fn notes(&self) -> Vec<&str> {
        self.coverage
            .iter()
            .filter_map(Coverage::note)
            .chain(self.iso18571_note.as_deref())
            .collect()
    }

    /// With the impact figures judged too.
    pub fn with_injury(mut self, injury: Option<InjuryVerdict>) -> CaseVerdict {
        self.pass &= injury.as_ref().is_none_or(|i| i.pass);
        self.injury = injury;
        self
    }

    /// The channel nearest to (or furthest past) its tolerance.
    pub fn worst_channel(&self) -> Option<&ChannelVerdict> {
        self.channels
            .iter()
            .max_by(|a, b| a.error_to_tolerance.total_cmp(&b.error_to_tolerance))
    }

    /// The lowest ISO/TS 18571 rating, and its channel.
    pub fn lowest_rating(&self) -> Option<(&str, &Rating)> {
        self.channels
            .iter()
            .filter_map(|c| {
                c.iso18571
                    .as_ref()
                    .map(|r| (c.comparison.channel.as_str(), r))
            })
            .min_by(|a, b| a.1.overall.total_cmp(&b.1.overall))
    }

    /// Every failure message, channels first, the coverage last.
    pub fn failures(&self) -> Vec<&str> {
        self.channels
            .iter()
            .flat_map(|c| c.failures.iter())
            .chain(self.contact.iter().flat_map(|c| c.failures.iter()))
            .chain(self.injury.iter().flat_map(|c| c.failures.iter()))
            .map(String::as_str)
            .chain(self.coverage.iter().filter_map(Coverage::failure))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compare::SeriesComparison;

    fn compared(reference: &[f64], candidate: &[f64]) -> ChannelComparison {
        let mut s = SeriesComparison::default();
        for (k, (r, c)) in reference.iter().zip(candidate).enumerate() {
            s.push(k as f64 * 1e-3, *r, *c);
        }
        s.result("a", "g")
    }

    #[test]
    fn regress_a_zero_reference_fails_and_suggests_an_absolute_bound() {
        let v = Tolerances::default().judge(compared(&[0.0; 4], &[0.0, 1e-9, 0.0, 0.0]), None);
        assert!(!v.pass);
        assert_eq!(v.error, f64::INFINITY);
        assert_eq!(v.failures.len(), 1, "{:?}", v.failures);
        assert!(
            v.failures[0].contains("the reference is zero throughout")
                && v.failures[0].contains("--max-abs a=VALUE"),
            "{}",
            v.failures[0]
        );
        // an absolute bound judges it
        let t = Tolerances {
            max_abs: vec![("a".into(), 1e-6)],
            ..Tolerances::default()
        };
        assert!(
            t.judge(compared(&[0.0; 4], &[0.0, 1e-9, 0.0, 0.0]), None)
                .pass
        );
    }

    #[test]
    fn channels_zero_in_both_are_identical() {
        let v = Tolerances::default().judge(compared(&[0.0; 4], &[0.0; 4]), None);
        assert!(v.pass, "{:?}", v.failures);
        assert_eq!(v.error, 0.0);
    }
}
