//! How much of the reference's time span a comparison covers: one rule for
//! `compare` (two files) and `check` (two solvers' histories).
//!
//! The rule: the candidate must reach each end of the reference to within
//! one reference sample interval (the first interval at the start, the
//! last at the end). So two histories on one grid that end one output row
//! apart (a `stop_at_contact` run where one solver sees the contact a row
//! earlier) are complete; a candidate that stops halfway is not. A partial
//! span fails, unless it is allowed (`--allow-partial`, `[tolerance]
//! allow_partial = true`), and then it is a note.

use serde::Serialize;

/// The spans of a comparison, judged.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Coverage {
    /// The reference's first and last time \[s\].
    pub reference_s: [f64; 2],
    /// The candidate's first and last time \[s\].
    pub candidate_s: [f64; 2],
    /// The first and last reference time inside the candidate's span: what
    /// is compared \[s\].
    pub compared_s: [f64; 2],
    /// The candidate reaches each end of the reference to within one
    /// reference sample interval.
    pub complete: bool,
    /// A partial span was allowed.
    pub allow_partial: bool,
    /// Complete, or partial and allowed.
    pub pass: bool,
    /// Why a partial span fails, or the note on an allowed one; `null` when
    /// complete.
    pub message: Option<String>,
    /// The reference rows compared (indices into the reference's times).
    #[serde(skip)]
    pub rows: std::ops::Range<usize>,
}

/// Spans that cannot be compared at all.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CoverageError {
    /// A history has fewer than two times.
    #[error("a history needs at least 2 times, the {which} has {count}")]
    TooFewTimes { which: &'static str, count: usize },
    /// The two histories' spans share fewer than two reference times.
    #[error(
        "the candidate's span {}–{} s holds fewer than 2 of the reference's times ({}–{} s): nothing to compare",
        candidate_s[0], candidate_s[1], reference_s[0], reference_s[1]
    )]
    NoOverlap {
        reference_s: [f64; 2],
        candidate_s: [f64; 2],
    },
}

/// Relative slack on "one sample interval", for times written in decimal.
const INTERVAL_SLACK: f64 = 1e-9;

impl Coverage {
    /// Judges the span of `candidate` times against the `reference` times
    /// (both increasing).
    pub fn judge(
        reference: &[f64],
        candidate: &[f64],
        allow_partial: bool,
    ) -> Result<Coverage, CoverageError> {
        let n = reference.len();
        if n < 2 {
            return Err(CoverageError::TooFewTimes {
                which: "reference",
                count: n,
            });
        }
        if candidate.len() < 2 {
            return Err(CoverageError::TooFewTimes {
                which: "candidate",
                count: candidate.len(),
            });
        }
        let reference_s = [reference[0], reference[n - 1]];
        let candidate_s = [candidate[0], candidate[candidate.len() - 1]];
        let first = reference.partition_point(|&t| t < candidate_s[0]);
        let end = reference.partition_point(|&t| t <= candidate_s[1]);
        if end < first + 2 {
            return Err(CoverageError::NoOverlap {
                reference_s,
                candidate_s,
            });
        }
        let compared_s = [reference[first], reference[end - 1]];
        let (h0, h1) = (
            reference[1] - reference[0],
            reference[n - 1] - reference[n - 2],
        );
        let starts = candidate_s[0] <= reference_s[0] + h0 * (1.0 + INTERVAL_SLACK);
        let ends = candidate_s[1] >= reference_s[1] - h1 * (1.0 + INTERVAL_SLACK);
        let complete = starts && ends;
        let message = (!complete).then(|| {
            let spans = format!(
                "the candidate spans {}–{} s, the reference {}–{} s: compared over {}–{} s only",
                candidate_s[0],
                candidate_s[1],
                reference_s[0],
                reference_s[1],
                compared_s[0],
                compared_s[1]
            );
            if allow_partial {
                format!("coverage (partial span allowed): {spans}")
            } else {
                format!(
                    "coverage: {spans}; the candidate must reach each end of the reference to within one reference sample interval ({h0:.3e} s at the start, {h1:.3e} s at the end). --allow-partial (compare) or [tolerance] allow_partial = true (check) accepts a partial span"
                )
            }
        });
        Ok(Coverage {
            reference_s,
            candidate_s,
            compared_s,
            complete,
            allow_partial,
            pass: complete || allow_partial,
            message,
            rows: first..end,
        })
    }

    /// The failure message, when the span fails.
    pub fn failure(&self) -> Option<&str> {
        self.message.as_deref().filter(|_| !self.pass)
    }

    /// The note, when a partial span was allowed.
    pub fn note(&self) -> Option<&str> {
        self.message.as_deref().filter(|_| self.pass)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `n` times at `rate_hz` (k / rate: the decimal times a CSV holds).
    fn grid(n: usize, rate_hz: f64) -> Vec<f64> {
        (0..n).map(|k| k as f64 / rate_hz).collect()
    }

    #[test]
    fn the_same_times_are_complete() {
        let t = grid(1001, 1e4);
        let c = Coverage::judge(&t, &t, false).unwrap();
        assert!(c.complete && c.pass && c.message.is_none(), "{c:?}");
        assert_eq!(c.reference_s, [0.0, 0.1]);
        assert_eq!(c.compared_s, [0.0, 0.1]);
        assert_eq!(c.rows, 0..1001);
    }

    #[test]
    fn regress_stop_at_contact_histories_one_row_apart_are_complete() {
        // a stop_at_contact run: the engine sees the contact one output row
        // before the analytic solver (or after it), on the same grid
        let analytic = grid(612, 1e4);
        let engine = grid(611, 1e4);
        for (r, c) in [(&analytic, &engine), (&engine, &analytic)] {
            let cov = Coverage::judge(r, c, false).unwrap();
            assert!(cov.complete && cov.pass, "{cov:?}");
        }
        // two rows apart is not
        let engine = grid(610, 1e4);
        let cov = Coverage::judge(&analytic, &engine, false).unwrap();
        assert!(!cov.complete && !cov.pass, "{cov:?}");
    }

    #[test]
    fn regress_a_candidate_covering_half_the_reference_fails() {
        let reference = grid(201, 1e4);
        let candidate = grid(101, 1e4);
        let c = Coverage::judge(&reference, &candidate, false).unwrap();
        assert!(!c.pass);
        assert_eq!(c.reference_s, [0.0, 0.02]);
        assert_eq!(c.compared_s, [0.0, 0.01]);
        assert_eq!(c.rows, 0..101);
        let failure = c.failure().unwrap();
        assert!(
            failure.contains("compared over 0–0.01 s only") && failure.contains("--allow-partial"),
            "{failure}"
        );
        // allowed: a note, and a pass
        let c = Coverage::judge(&reference, &candidate, true).unwrap();
        assert!(c.pass && !c.complete && c.failure().is_none());
        assert!(c.note().unwrap().contains("partial span allowed"));
        // a late start counts too
        let late: Vec<f64> = grid(201, 1e4).into_iter().skip(5).collect();
        assert!(!Coverage::judge(&reference, &late, false).unwrap().pass);
    }

    #[test]
    fn a_coarser_candidate_over_the_same_span_is_complete() {
        let reference = grid(1501, 1e4);
        let candidate = grid(301, 2e3);
        assert!(
            Coverage::judge(&reference, &candidate, false)
                .unwrap()
                .complete
        );
    }

    #[test]
    fn spans_that_do_not_overlap_are_an_error() {
        let reference = grid(10, 1.0);
        let candidate: Vec<f64> = grid(10, 1.0).iter().map(|t| t + 100.0).collect();
        assert!(matches!(
            Coverage::judge(&reference, &candidate, true),
            Err(CoverageError::NoOverlap { .. })
        ));
        assert!(Coverage::judge(&reference[..1], &candidate, true).is_err());
    }
}
