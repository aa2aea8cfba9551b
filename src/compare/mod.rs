//! Side-by-side comparison of two histories sampled at the same times
//! (analytic as the reference, engine as the candidate), accumulated while
//! both stream by.

pub mod coverage;
pub mod iso18571;
pub mod outcome;
pub mod results;
pub mod verdict;

pub use coverage::{Coverage, CoverageError};
pub use results::{Comparison, Results};

use crate::history::{Channel, Sample};
use crate::injury::InjuryFigures;
use crate::model::contact::ContactEvent;
use serde::Serialize;

/// The figures of one channel's comparison.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ChannelComparison {
    /// The channel's column name (e.g. `x1_m`).
    pub channel: String,
    /// The channel's unit, as printed in tables.
    pub unit: String,
    /// max over the run of |reference − candidate|
    pub max_abs_diff: f64,
    /// when that maximum occurs, and both values there
    pub t_max_abs_diff_s: f64,
    /// The reference's value where the difference is largest.
    pub reference_at_max_diff: f64,
    /// The candidate's value where the difference is largest.
    pub candidate_at_max_diff: f64,
    /// `max_abs_diff` / max |reference|; when the reference is zero
    /// throughout, 0 if the candidate is too and infinite (`null` in JSON)
    /// otherwise: no relative bound can pass a difference from nothing. For
    /// the components of the neck's force (`neck_fx_n`, `neck_fy_n`,
    /// `neck_axial_n`, `neck_shear_n`) max |reference| is the largest of
    /// the four's: a component is judged against the force it belongs to
    /// (the shear is about 1 % of the axial force without contact).
    pub max_abs_diff_rel_to_peak: f64,
    /// root mean square of the difference over the samples
    pub rms_diff: f64,
    /// the reference's value of largest magnitude, and its time
    pub reference_peak: f64,
    /// When the reference's peak occurs \[s\].
    pub reference_peak_t_s: f64,
    /// the candidate's value of largest magnitude, and its time
    pub candidate_peak: f64,
    /// When the candidate's peak occurs \[s\].
    pub candidate_peak_t_s: f64,
}

/// Running figures of one series pair, fed sample by sample.
#[derive(Clone, Copy, Debug, Default)]
pub struct SeriesComparison {
    max_abs_diff: f64,
    t_max: f64,
    ref_at_max: f64,
    cand_at_max: f64,
    sum_sq: f64,
    ref_peak: (f64, f64),
    cand_peak: (f64, f64),
    samples: u64,
}

fn larger_magnitude(peak: &mut (f64, f64), value: f64, t: f64) {
    if value.abs() > peak.0.abs() {
        *peak = (value, t);
    }
}

impl SeriesComparison {
    /// Adds the reference and candidate values at time `t`.
    pub fn push(&mut self, t: f64, reference: f64, candidate: f64) {
        let diff = (reference - candidate).abs();
        if diff > self.max_abs_diff || self.samples == 0 {
            self.max_abs_diff = diff;
            self.t_max = t;
            self.ref_at_max = reference;
            self.cand_at_max = candidate;
        }
        self.sum_sq += diff * diff;
        larger_magnitude(&mut self.ref_peak, reference, t);
        larger_magnitude(&mut self.cand_peak, candidate, t);
        self.samples += 1;
    }

    /// The comparison of one channel, named `channel` with unit `unit`: the largest
    /// absolute difference and when, the RMS difference and the peaks.
    pub fn result(&self, channel: &str, unit: &str) -> ChannelComparison {
        let peak = self.ref_peak.0.abs();
        ChannelComparison {
            channel: channel.to_owned(),
            unit: unit.to_owned(),
            max_abs_diff: self.max_abs_diff,
            t_max_abs_diff_s: self.t_max,
            reference_at_max_diff: self.ref_at_max,
            candidate_at_max_diff: self.cand_at_max,
            max_abs_diff_rel_to_peak: if peak > 0.0 {
                self.max_abs_diff / peak
            } else if self.max_abs_diff == 0.0 {
                0.0
            } else {
                f64::INFINITY
            },
            rms_diff: (self.sum_sq / self.samples.max(1) as f64).sqrt(),
            reference_peak: self.ref_peak.0,
            reference_peak_t_s: self.ref_peak.1,
            candidate_peak: self.cand_peak.0,
            candidate_peak_t_s: self.cand_peak.1,
        }
    }
}

/// The components of the neck's force: each judged relative to the largest
/// reference peak of the four (see
/// [`ChannelComparison::max_abs_diff_rel_to_peak`]), by `run`, `check` and
/// `compare` alike.
pub const NECK_FORCE: [Channel; 4] = [
    Channel::NeckFx,
    Channel::NeckFy,
    Channel::NeckAxial,
    Channel::NeckShear,
];

impl ChannelComparison {
    /// The difference relative to `peak` instead of the channel's own
    /// (a component judged against the force it belongs to); no change for
    /// a zero peak.
    pub fn judge_against_peak(&mut self, peak: f64) {
        if peak > 0.0 {
            self.max_abs_diff_rel_to_peak = self.max_abs_diff / peak;
        }
    }
}

/// Accumulates a [`ChannelComparison`] for every channel of two histories.
#[derive(Clone, Debug)]
pub struct ComparisonAccumulator {
    channels: [SeriesComparison; Channel::ALL.len()],
}

impl Default for ComparisonAccumulator {
    fn default() -> Self {
        Self::new()
    }
}

impl ComparisonAccumulator {
    /// An accumulator with nothing pushed yet, one series per channel.
    pub fn new() -> Self {
        ComparisonAccumulator {
            channels: [SeriesComparison::default(); Channel::ALL.len()],
        }
    }

    /// Adds one pair of samples taken at the same time.
    pub fn push(&mut self, reference: &Sample, candidate: &Sample) {
        debug_assert_eq!(reference.t_s, candidate.t_s, "samples at the same time");
        let (r, c) = (reference.values(), candidate.values());
        for (i, series) in self.channels.iter_mut().enumerate() {
            series.push(reference.t_s, r[i], c[i]);
        }
    }

    /// The comparison of every channel, in [`Channel::ALL`] order.
    pub fn result(&self) -> Vec<ChannelComparison> {
        let mut out: Vec<ChannelComparison> = Channel::ALL
            .iter()
            .zip(&self.channels)
            .map(|(channel, series)| series.result(channel.name(), channel.unit()))
            .collect();
        let force_peak = Channel::ALL
            .iter()
            .zip(&out)
            .filter(|(c, _)| NECK_FORCE.contains(c))
            .map(|(_, r)| r.reference_peak.abs())
            .fold(0.0, f64::max);
        for (c, r) in Channel::ALL.iter().zip(&mut out) {
            if NECK_FORCE.contains(c) {
                r.judge_against_peak(force_peak);
            }
        }
        out
    }
}

/// Whether the ISO/TS 18571 rating applies to a channel, by its column
/// name: the one rule of `check` and `compare`. Not to the energy
/// (`energy_j`), a conserved quantity whose reference slope is zero, so its
/// slope score would only measure the candidate's drift, which the
/// tolerance judges already; to every other channel, ours or not.
pub fn iso18571_applies(channel: &str) -> bool {
    Channel::from_name(channel).is_none_or(Channel::iso18571_rated)
}

/// The ISO/TS 18571 rating of every rated channel of two histories on one
/// output grid, over the times both have (`None` for unrated channels), or
/// why the rating is not attempted (a span beyond
/// [`iso18571::MAX_RATED_SAMPLES`]).
pub fn rate_histories_checked(
    reference: &[Sample],
    candidate: &[Sample],
) -> Result<Vec<Option<iso18571::Rating>>, iso18571::RatingError> {
    let n = reference.len().min(candidate.len());
    let times: Vec<f64> = reference[..n].iter().map(|s| s.t_s).collect();
    if let (Some(&t0), Some(&t1)) = (times.first(), times.last()) {
        iso18571::check_span(t0, t1)?;
    }
    Channel::ALL
        .iter()
        .map(|&channel| {
            if !iso18571_applies(channel.name()) {
                return Ok(None);
            }
            let r: Vec<f64> = reference[..n].iter().map(|s| s.value(channel)).collect();
            let c: Vec<f64> = candidate[..n].iter().map(|s| s.value(channel)).collect();
            iso18571::rate_sampled(&times, &r, &c)
        })
        .collect()
}

/// The ISO/TS 18571 ratings of a run's two histories over the first
/// [`iso18571::MAX_RATED_SAMPLES`] 10 kHz samples (3 s) they share, and the
/// span rated: a longer run is rated over its first 3 s (a crash event
/// lasts well under 0.3 s), never refused, and says so.
pub fn rate_histories_windowed(
    reference: &[Sample],
    candidate: &[Sample],
) -> (Vec<Option<iso18571::Rating>>, Option<[f64; 2]>) {
    let n = reference.len().min(candidate.len());
    let Some(t0) = reference.first().map(|s| s.t_s) else {
        return (vec![None; Channel::ALL.len()], None);
    };
    // the last sample within the rated span (times in decimal: a hair of
    // slack so that t0 + 3 s itself is in)
    let span = (iso18571::MAX_RATED_SAMPLES - 1) as f64 / 1e4;
    let k = reference[..n].partition_point(|s| s.t_s - t0 <= span * (1.0 + 1e-12));
    let ratings = rate_histories_checked(&reference[..k], &candidate[..k])
        .expect("a span within MAX_RATED_SAMPLES is rated");
    let rated = (k < n).then(|| [t0, reference[k - 1].t_s]);
    (ratings, rated)
}

/// [`rate_histories_checked`], with `None` for every channel when the
/// rating is not attempted. Prefer the checked form, which says why.
pub fn rate_histories(reference: &[Sample], candidate: &[Sample]) -> Vec<Option<iso18571::Rating>> {
    rate_histories_checked(reference, candidate).unwrap_or_else(|_| vec![None; Channel::ALL.len()])
}

/// How the two solvers' first contacts differ (candidate − reference).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ContactComparison {
    /// Both solvers hit the same panel first.
    pub same_panel: bool,
    /// The difference in the first contact's time \[s\].
    pub t_s_diff: f64,
    /// The difference in the first contact's closing speed \[m/s\].
    pub closing_speed_diff_m_per_s: f64,
    /// `closing_speed_diff_m_per_s` / |reference closing speed|.
    pub closing_speed_diff_rel: f64,
}

impl ContactComparison {
    /// Compares the candidate's first head–panel contact with the reference's:
    /// the same panel or not, and the differences in time \[s\] and closing
    /// speed \[m/s\] (candidate − reference).
    pub fn new(reference: &ContactEvent, candidate: &ContactEvent) -> ContactComparison {
        let dv = candidate.closing_speed_m_per_s - reference.closing_speed_m_per_s;
        ContactComparison {
            same_panel: reference.panel == candidate.panel,
            t_s_diff: candidate.t_s - reference.t_s,
            closing_speed_diff_m_per_s: dv,
            closing_speed_diff_rel: dv / reference.closing_speed_m_per_s.abs(),
        }
    }
}

/// How the two solvers' impact figures differ (candidate − reference;
/// relative to the reference where it says so).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct InjuryComparison {
    /// The HIC15 difference relative to the reference's HIC15.
    pub hic15_diff_rel: f64,
    /// The HIC36 difference relative to the reference's HIC36.
    pub hic36_diff_rel: f64,
    /// The peak head acceleration difference relative to the reference's peak.
    pub peak_head_g_diff_rel: f64,
    /// The 3 ms clip difference relative to the reference's.
    pub a3ms_g_diff_rel: f64,
    /// The peak contact force difference relative to the reference's.
    pub peak_contact_force_diff_rel: f64,
    /// The difference in the contact's duration \[s\].
    pub contact_duration_diff_s: f64,
}

fn rel(candidate: f64, reference: f64) -> f64 {
    if reference == 0.0 {
        if candidate == 0.0 { 0.0 } else { f64::INFINITY }
    } else {
        (candidate - reference) / reference.abs()
    }
}

impl InjuryComparison {
    /// Compares the candidate's head-injury figures with the reference's, as
    /// relative differences (candidate − reference) / reference.
    pub fn new(reference: &InjuryFigures, candidate: &InjuryFigures) -> InjuryComparison {
        let (r, c) = (&reference.head, &candidate.head);
        InjuryComparison {
            hic15_diff_rel: rel(c.hic15, r.hic15),
            hic36_diff_rel: rel(c.hic36, r.hic36),
            peak_head_g_diff_rel: rel(c.peak_g, r.peak_g),
            a3ms_g_diff_rel: rel(c.a3ms_g, r.a3ms_g),
            peak_contact_force_diff_rel: rel(
                candidate.peak_contact_force_n,
                reference.peak_contact_force_n,
            ),
            contact_duration_diff_s: candidate.contact_duration_s - reference.contact_duration_s,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Accelerations, State};

    fn sample(t: f64, x1: f64) -> Sample {
        Sample {
            t_s: t,
            state: State {
                x1_m: x1,
                ..State::default()
            },
            accelerations: Accelerations::default(),
            v_cg3_rel_m_per_s: 0.0,
            energy_j: 0.0,
            head_accel_m_per_s2: [0.0; 2],
            penetration_m: 0.0,
            contact_force_n: 0.0,
            chest_accel_m_per_s2: [0.0; 2],
            neck_force_n: [0.0; 2],
            neck_axial_shear_n: [0.0; 2],
            neck_moment_n_m: 0.0,
            head_excursion_x_m: 0.0,
            pulse_work_j: 0.0,
            damped_j: 0.0,
        }
    }

    #[test]
    fn figures_follow_by_hand() {
        let mut acc = ComparisonAccumulator::new();
        // reference 0, 2, −4; candidate 0, 1, −4.5: differences 0, 1, 0.5
        for (t, r, c) in [(0.0, 0.0, 0.0), (0.1, 2.0, 1.0), (0.2, -4.0, -4.5)] {
            acc.push(&sample(t, r), &sample(t, c));
        }
        let x1 = &acc.result()[0];
        assert_eq!(x1.channel, "x1_m");
        assert_eq!(x1.max_abs_diff, 1.0);
        assert_eq!(x1.t_max_abs_diff_s, 0.1);
        assert_eq!(
            (x1.reference_at_max_diff, x1.candidate_at_max_diff),
            (2.0, 1.0)
        );
        assert_eq!(x1.max_abs_diff_rel_to_peak, 0.25);
        assert!((x1.rms_diff - (1.25f64 / 3.0).sqrt()).abs() < 1e-15);
        assert_eq!((x1.reference_peak, x1.reference_peak_t_s), (-4.0, 0.2));
        assert_eq!((x1.candidate_peak, x1.candidate_peak_t_s), (-4.5, 0.2));
        // a channel zero in both has no relative error
        assert_eq!(acc.result()[1].max_abs_diff_rel_to_peak, 0.0);
    }

    #[test]
    fn regress_a_zero_reference_against_a_non_zero_candidate_is_infinitely_off() {
        let mut s = SeriesComparison::default();
        for (t, c) in [(0.0, 0.0), (0.1, 1e-9), (0.2, -2e-9)] {
            s.push(t, 0.0, c);
        }
        let r = s.result("a", "");
        assert_eq!(r.max_abs_diff, 2e-9);
        assert_eq!(r.max_abs_diff_rel_to_peak, f64::INFINITY);
    }

    #[test]
    fn regress_check_and_compare_rate_the_same_channels() {
        // the rule check's histories use is the rule compare's names use
        for channel in Channel::ALL {
            assert_eq!(
                iso18571_applies(channel.name()),
                channel != Channel::Energy,
                "{channel:?}"
            );
        }
        assert!(iso18571_applies("anything_else"));
        let h: Vec<Sample> = (0..20).map(|k| sample(k as f64 * 1e-4, k as f64)).collect();
        let rated = rate_histories_checked(&h, &h).unwrap();
        for (channel, r) in Channel::ALL.iter().zip(&rated) {
            assert_eq!(r.is_some(), iso18571_applies(channel.name()), "{channel:?}");
        }
    }

    #[test]
    fn regress_long_histories_are_not_rated_rather_than_exhausting_memory() {
        let h = vec![sample(0.0, 1.0), sample(20.0, 1.0)];
        assert!(rate_histories_checked(&h, &h).is_err());
        assert!(rate_histories(&h, &h).iter().all(Option::is_none));
    }
}
