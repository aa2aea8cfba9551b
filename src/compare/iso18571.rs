//! The ISO/TS 18571 objective rating of a comparison curve C against a
//! reference T, written from the description in
//! `shared/notes/crash-conventions.md` (the TU Graz reference implementation
//! of ISO/TS 18571:2014, ed. 2 2024).
//!
//! Both curves are sampled on one uniform grid (10 kHz in the standard: see
//! [`resample`]) over the same interval. The rating combines four scores in
//! \[0, 1\]: R = 0.4·Z + 0.2·E_P + 0.2·E_M + 0.2·E_S, where
//! - **Z, corridor**: per sample, 1 inside an inner corridor of ±5 % of
//!   max|T|, 0 outside an outer one of ±50 %, a quadratic fall in between;
//!   the mean over the samples.
//! - **E_P, phase**: C is shifted against T by up to 20 % of the samples
//!   each way, to the shift of highest Pearson correlation of the
//!   overlapping parts (the smallest shift wins ties); 1 at no shift,
//!   falling linearly to 0 at 20 %. The shifted, truncated pair is used by
//!   the two scores below.
//! - **E_M, magnitude**: the relative L1 difference of the pair after dynamic
//!   time warping (squared local cost, unit steps, a Sakoe–Chiba band of
//!   10 %), 1 at no difference, 0 at 50 %.
//! - **E_S, slope**: the relative L1 difference of the smoothed derivatives
//!   (central differences, a 9-point moving average), 1 at no difference,
//!   0 at 200 %.
//!
//! **Why it is written here**: we know of no Rust crate that implements
//! ISO/TS 18571 (its reference implementation is not a Rust library). The
//! rating is small and every parameter above is the standard's, so it is
//! written from the standard and checked against its published example
//! (sin 20t against 1.3·sin 20t rates 0.713) and closed cases (identical
//! curves rate 1; a pure shift scores through the phase term only).

pub use crate::history::{grid_10khz, resample, resample_all};
use serde::Serialize;

/// Inner and outer corridor half-widths, as fractions of max|T|.
const CORRIDOR_INNER: f64 = 0.05;
const CORRIDOR_OUTER: f64 = 0.5;
const CORRIDOR_EXPONENT: i32 = 2;
/// Largest phase shift, as a fraction of the samples.
const PHASE_MAX: f64 = 0.2;
const PHASE_EXPONENT: i32 = 1;
/// Sakoe–Chiba band of the warping, as a fraction of the samples.
const WARP_BAND: f64 = 0.1;
const MAGNITUDE_MAX: f64 = 0.5;
const MAGNITUDE_EXPONENT: i32 = 1;
const SLOPE_MAX: f64 = 2.0;
/// Weights of Z, E_P, E_M and E_S in R.
const WEIGHTS: [f64; 4] = [0.4, 0.2, 0.2, 0.2];

/// The rating's grade.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Grade {
    /// Rating above 0.94.
    Excellent,
    /// Rating above 0.8, up to 0.94.
    Good,
    /// Rating above 0.58, up to 0.8.
    Fair,
    /// Rating 0.58 or below.
    Poor,
}

impl Grade {
    /// excellent > 0.94, good > 0.80, fair > 0.58, else poor.
    pub fn of(r: f64) -> Grade {
        if r > 0.94 {
            Grade::Excellent
        } else if r > 0.80 {
            Grade::Good
        } else if r > 0.58 {
            Grade::Fair
        } else {
            Grade::Poor
        }
    }

    /// The grade's name as written in the reports: `excellent`, `good`, `fair`
    /// or `poor`.
    pub fn name(self) -> &'static str {
        match self {
            Grade::Excellent => "excellent",
            Grade::Good => "good",
            Grade::Fair => "fair",
            Grade::Poor => "poor",
        }
    }
}

/// One channel's rating.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Rating {
    /// The corridor rating Z, in \[0, 1\].
    pub corridor: f64,
    /// The phase rating E_P, in \[0, 1\].
    pub phase: f64,
    /// The magnitude rating E_M, in \[0, 1\].
    pub magnitude: f64,
    /// The slope rating E_S, in \[0, 1\].
    pub slope: f64,
    /// The overall rating R = 0.4·Z + 0.2·E_P + 0.2·E_M + 0.2·E_S, in \[0, 1\].
    pub overall: f64,
    /// The overall rating's grade.
    pub grade: Grade,
    /// The phase shift kept, in samples (C later than T when positive).
    pub shift_samples: i64,
}

/// Rates `candidate` against `reference`, sampled on the same uniform grid.
///
/// # Panics
/// When the lengths differ, or there are fewer than 10 samples or more than
/// [`MAX_RATED_SAMPLES`]: callers resample first ([`rate_sampled`] checks).
pub fn rate(reference: &[f64], candidate: &[f64]) -> Rating {
    assert_eq!(reference.len(), candidate.len(), "curves on one grid");
    assert!(reference.len() >= 10, "at least 10 samples");
    assert!(
        reference.len() <= MAX_RATED_SAMPLES,
        "at most MAX_RATED_SAMPLES samples"
    );
    let corridor = corridor_score(reference, candidate);
    let (shift, phase) = phase_score(reference, candidate);
    let (t, c) = shifted(reference, candidate, shift);
    let magnitude = magnitude_score(t, c);
    let slope = slope_score(t, c);
    let overall =
        WEIGHTS[0] * corridor + WEIGHTS[1] * phase + WEIGHTS[2] * magnitude + WEIGHTS[3] * slope;
    Rating {
        corridor,
        phase,
        magnitude,
        slope,
        overall,
        grade: Grade::of(overall),
        shift_samples: shift,
    }
}

/// Z: the mean corridor score of the unshifted pair.
pub fn corridor_score(t: &[f64], c: &[f64]) -> f64 {
    let peak = t.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let (inner, outer) = (CORRIDOR_INNER * peak, CORRIDOR_OUTER * peak);
    let score = |d: f64| {
        if d < inner || (d == 0.0 && inner == 0.0) {
            1.0
        } else if d > outer || outer == inner {
            0.0
        } else {
            ((outer - d) / (outer - inner)).powi(CORRIDOR_EXPONENT)
        }
    };
    t.iter()
        .zip(c)
        .map(|(t, c)| score((c - t).abs()))
        .sum::<f64>()
        / t.len() as f64
}

/// The pair with C shifted by `shift` samples and both truncated to their
/// overlap: a positive shift pairs T[i] with C\[i + shift\].
fn shifted<'a>(t: &'a [f64], c: &'a [f64], shift: i64) -> (&'a [f64], &'a [f64]) {
    let n = t.len();
    let s = shift.unsigned_abs() as usize;
    if shift >= 0 {
        (&t[..n - s], &c[s..])
    } else {
        (&t[s..], &c[..n - s])
    }
}

fn pearson(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        let (dx, dy) = (a - mx, b - my);
        sxy += dx * dy;
        sxx += dx * dx;
        syy += dy * dy;
    }
    if sxx == 0.0 || syy == 0.0 {
        // a constant curve correlates with nothing but its equal
        return if x == y { 1.0 } else { 0.0 };
    }
    sxy / (sxx * syy).sqrt()
}

/// Correlations within this of each other are a tie (rounding of the sums
/// of about 1e-16 a sample, far below any difference of the signals).
const CORRELATION_TIE: f64 = 1e-12;

/// (shift, E_P): the shift of highest correlation and its phase score.
pub fn phase_score(t: &[f64], c: &[f64]) -> (i64, f64) {
    let n = t.len();
    let max_shift = (PHASE_MAX * n as f64).floor() as i64;
    let mut best = (0i64, pearson(t, c));
    for s in 1..=max_shift {
        for shift in [s, -s] {
            let (a, b) = shifted(t, c, shift);
            let rho = pearson(a, b);
            // better by more than rounding only: the smallest shift wins
            // ties, and a correlation of 1 computed over fewer samples is
            // one (a ramp against itself correlates at every shift, and the
            // last bit decided: it rated 0.80 against itself)
            if rho > best.1 + CORRELATION_TIE {
                best = (shift, rho);
            }
        }
    }
    let limit = PHASE_MAX * n as f64;
    let s = best.0.unsigned_abs() as f64;
    let score = if s >= limit {
        0.0
    } else {
        ((limit - s) / limit).powi(PHASE_EXPONENT)
    };
    (best.0, score)
}

/// E_M: the relative L1 difference of the dynamically time-warped pair.
pub fn magnitude_score(t: &[f64], c: &[f64]) -> f64 {
    let (diff, norm) = warped_l1(t, c);
    let eps = if norm == 0.0 {
        if diff == 0.0 { 0.0 } else { f64::INFINITY }
    } else {
        diff / norm
    };
    if eps == 0.0 {
        1.0
    } else if eps > MAGNITUDE_MAX {
        0.0
    } else {
        ((MAGNITUDE_MAX - eps) / MAGNITUDE_MAX).powi(MAGNITUDE_EXPONENT)
    }
}

/// Dynamic time warping of C against T within a Sakoe–Chiba band
/// |i − j| < ⌈0.1·n⌉, local cost (C_i − T_j)², steps (i−1, j), (i, j−1),
/// (i−1, j−1) of unit weight; returns (‖Cw − Tw‖₁, ‖Tw‖₁) along the optimal
/// path from (0, 0) to (n−1, n−1).
///
/// Memory: two rows of the band's cumulative costs (f64) and the band's
/// traceback at 2 bits a cell, n·(2·⌈0.1·n⌉ − 1)/4 bytes: 45 MB at
/// [`MAX_RATED_SAMPLES`]. Each cell records the predecessor the traceback
/// takes: the cheapest, the diagonal winning ties, then (i−1, j), then
/// (i, j−1).
fn warped_l1(t: &[f64], c: &[f64]) -> (f64, f64) {
    const DIAGONAL: u8 = 1;
    const UP: u8 = 2; // from (i − 1, j)
    const LEFT: u8 = 3; // from (i, j − 1)
    let n = t.len();
    let band = ((WARP_BAND * n as f64).ceil() as usize).max(1);
    // Row i holds columns j in (i − band, i + band), stored at j + band − 1 − i.
    let width = 2 * band - 1;
    let slot = |i: usize, j: usize| j + band - 1 - i;
    let inside = |i: usize, j: usize| i.abs_diff(j) < band;
    let mut steps = vec![0u8; (n * width).div_ceil(4)];
    let set = |steps: &mut [u8], i: usize, j: usize, step: u8| {
        let cell = i * width + slot(i, j);
        steps[cell / 4] |= step << (2 * (cell % 4));
    };
    let get = |steps: &[u8], i: usize, j: usize| {
        let cell = i * width + slot(i, j);
        (steps[cell / 4] >> (2 * (cell % 4))) & 3
    };
    let mut prev = vec![f64::INFINITY; width];
    let mut cur = vec![f64::INFINITY; width];
    for i in 0..n {
        cur.fill(f64::INFINITY);
        let lo = i.saturating_sub(band - 1);
        let hi = (i + band - 1).min(n - 1);
        for j in lo..=hi {
            let local = (c[i] - t[j]) * (c[i] - t[j]);
            if i == 0 && j == 0 {
                cur[slot(0, 0)] = local;
                continue;
            }
            // the predecessors in the traceback's order of preference; a
            // later one wins only when strictly cheaper
            let mut best: Option<(f64, u8)> = None;
            let mut consider = |cost: f64, step: u8| match best {
                Some((b, _)) if b <= cost => {}
                _ => best = Some((cost, step)),
            };
            if i > 0 && j > 0 {
                // row i − 1 stores (i − 1, j − 1) at slot(i, j)
                consider(prev[slot(i, j)], DIAGONAL);
            }
            if i > 0 && inside(i - 1, j) {
                // and (i − 1, j) one further
                consider(prev[slot(i, j) + 1], UP);
            }
            if j > 0 && inside(i, j - 1) {
                consider(cur[slot(i, j) - 1], LEFT);
            }
            let (prior, step) = best.expect("a cell other than the origin has a predecessor");
            cur[slot(i, j)] = prior + local;
            set(&mut steps, i, j, step);
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    // Back along the recorded steps.
    let (mut i, mut j) = (n - 1, n - 1);
    let (mut diff, mut norm) = (0.0, 0.0);
    loop {
        diff += (c[i] - t[j]).abs();
        norm += t[j].abs();
        match get(&steps, i, j) {
            DIAGONAL => (i, j) = (i - 1, j - 1),
            UP => i -= 1,
            LEFT => j -= 1,
            _ => break, // the origin
        }
    }
    (diff, norm)
}

/// Derivative by central differences (one-sided at the ends), smoothed by a
/// centred 9-point moving average; the first and last four samples average
/// the first (last) 1, 3, 5 and 7 derivative samples. The sample period is
/// taken as 1e-4 s; it cancels in E_S.
fn smoothed_slope(y: &[f64]) -> Vec<f64> {
    const DT: f64 = 1e-4;
    let n = y.len();
    let d: Vec<f64> = (0..n)
        .map(|i| match i {
            0 => (y[1] - y[0]) / DT,
            _ if i == n - 1 => (y[n - 1] - y[n - 2]) / DT,
            _ => (y[i + 1] - y[i - 1]) / (2.0 * DT),
        })
        .collect();
    let mean = |a: usize, b: usize| d[a..b].iter().sum::<f64>() / (b - a) as f64;
    (0..n)
        .map(|i| {
            if i < 4 {
                mean(0, 2 * i + 1)
            } else if i + 4 >= n {
                let k = n - 1 - i;
                mean(n - (2 * k + 1), n)
            } else {
                mean(i - 4, i + 5)
            }
        })
        .collect()
}

/// E_S: the relative L1 difference of the smoothed derivatives.
pub fn slope_score(t: &[f64], c: &[f64]) -> f64 {
    let (dt, dc) = (smoothed_slope(t), smoothed_slope(c));
    let diff: f64 = dt.iter().zip(&dc).map(|(a, b)| (a - b).abs()).sum();
    let norm: f64 = dt.iter().map(|a| a.abs()).sum();
    let eps = if norm == 0.0 {
        if diff == 0.0 { 0.0 } else { f64::INFINITY }
    } else {
        diff / norm
    };
    ((SLOPE_MAX - eps) / SLOPE_MAX).clamp(0.0, 1.0)
}

/// The most samples rated (3 s at the standard's 10 kHz), so that memory
/// stays bounded: the time warping keeps a band of 20 % of the samples for
/// every sample (45 MB of traceback here, growing with the square of the
/// duration) and the phase search tries 40 % of the samples as shifts. A
/// crash event lasts well under 0.3 s.
pub const MAX_RATED_SAMPLES: usize = 30_001;

/// A rating that is not attempted.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RatingError {
    /// The span is too long to rate at 10 kHz within bounded memory.
    #[error(
        "the ISO/TS 18571 rating resamples to 10 kHz: {span_s} s gives {samples} samples, more than the {max} ({max_s} s) it rates within bounded memory; compare a shorter span",
        max = MAX_RATED_SAMPLES,
        max_s = (MAX_RATED_SAMPLES - 1) as f64 / 1e4
    )]
    TooLong { span_s: f64, samples: f64 },
}

/// The number of points of the 10 kHz grid over \[t0, t1\], as a float (it
/// may be beyond any allocation).
fn grid_points(t0: f64, t1: f64) -> f64 {
    ((t1 - t0) * 1e4 + 1e-9).floor() + 1.0
}

/// Checks a span can be rated: at most [`MAX_RATED_SAMPLES`] on the 10 kHz
/// grid.
pub fn check_span(t0: f64, t1: f64) -> Result<(), RatingError> {
    let samples = grid_points(t0, t1);
    // also refuses a span that is not finite
    let fits = samples <= MAX_RATED_SAMPLES as f64;
    if fits {
        Ok(())
    } else {
        Err(RatingError::TooLong {
            span_s: t1 - t0,
            samples,
        })
    }
}

/// Rates two series sampled at the same `times` after resampling both onto
/// the standard's 10 kHz grid over those times; `Ok(None)` when that grid
/// has fewer than 10 points (a run shorter than 1 ms); an error, before
/// anything is allocated, beyond [`MAX_RATED_SAMPLES`].
pub fn rate_sampled(
    times: &[f64],
    reference: &[f64],
    candidate: &[f64],
) -> Result<Option<Rating>, RatingError> {
    let (Some(&first), Some(&last)) = (times.first(), times.last()) else {
        return Ok(None);
    };
    check_span(first, last)?;
    let grid = grid_10khz(first, last);
    if grid.len() < 10 {
        return Ok(None);
    }
    let [reference, candidate] = resample_all(times, [reference, candidate], &grid);
    Ok(Some(rate(&reference, &candidate)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sine(scale: f64, shift_s: f64) -> Vec<f64> {
        (0..1501)
            .map(|k| scale * (20.0 * (k as f64 * 1e-4 - shift_s)).sin())
            .collect()
    }

    #[test]
    fn val_published_example() {
        // sin(20t) against 1.3·sin(20t), 0–150 ms at 10 kHz → R = 0.713.
        let r = rate(&sine(1.0, 0.0), &sine(1.3, 0.0));
        assert!((r.overall - 0.713).abs() <= 0.002, "{r:?}");
        assert!((r.corridor - 0.4782).abs() < 5e-4, "Z {r:?}");
        assert_eq!(r.phase, 1.0);
        assert!((r.magnitude - 0.7606).abs() < 5e-4, "E_M {r:?}");
        assert!((r.slope - 0.85).abs() < 1e-9, "E_S {r:?}");
        assert_eq!(r.grade, Grade::Fair);
    }

    #[test]
    fn identical_curves_score_one() {
        let t = sine(1.0, 0.0);
        let r = rate(&t, &t);
        for (name, v) in [
            ("corridor", r.corridor),
            ("phase", r.phase),
            ("magnitude", r.magnitude),
            ("slope", r.slope),
            ("overall", r.overall),
        ] {
            assert_eq!(v, 1.0, "{name}");
        }
        assert_eq!(r.grade, Grade::Excellent);
    }

    #[test]
    fn a_pure_time_shift_scores_through_the_phase_term() {
        // C is T delayed by 10 ms = 100 samples of 1501: the phase score is
        // (0.2·1501 − 100)/(0.2·1501); on the shifted pair the curves agree.
        let (t, c) = (sine(1.0, 0.0), sine(1.0, 0.01));
        let r = rate(&t, &c);
        assert_eq!(r.shift_samples, 100);
        let limit = 0.2 * 1501.0;
        assert!((r.phase - (limit - 100.0) / limit).abs() < 1e-12, "{r:?}");
        assert!(r.magnitude > 0.999 && r.slope > 0.999, "{r:?}");
        assert!(
            r.corridor < 0.9,
            "the unshifted corridor sees the shift: {r:?}"
        );
    }

    #[test]
    fn corridor_by_hand() {
        // T = 1 everywhere: inner ±0.05, outer ±0.5.
        let t = vec![1.0; 4];
        // d = 0 → 1; d = 0.6 → 0; d = 0.275 (midway) → 0.5² = 0.25; d = 0.04 → 1
        let c = vec![1.0, 1.6, 1.275, 0.96];
        let z = corridor_score(&t, &c);
        assert!((z - (1.0 + 0.0 + 0.25 + 1.0) / 4.0).abs() < 1e-12, "{z}");
    }

    #[test]
    fn magnitude_by_hand() {
        // Equal shapes scaled by 1.2 on a constant: no warping can help, so
        // ε = 0.2 and E_M = (0.5 − 0.2)/0.5 = 0.6.
        let t = vec![2.0; 20];
        let c = vec![2.4; 20];
        assert!((magnitude_score(&t, &c) - 0.6).abs() < 1e-12);
        // more than 50 % off: 0
        assert_eq!(magnitude_score(&t, &[3.5; 20]), 0.0);
    }

    #[test]
    fn slope_by_hand() {
        // Ramps of slopes 1 and 1.5: ε = 0.5, E_S = (2 − 0.5)/2 = 0.75.
        let t: Vec<f64> = (0..50).map(|k| k as f64).collect();
        let c: Vec<f64> = (0..50).map(|k| 1.5 * k as f64 + 3.0).collect();
        assert!((slope_score(&t, &c) - 0.75).abs() < 1e-12);
        // opposite slopes of triple size: ε = 4 → clipped to 0
        let c: Vec<f64> = (0..50).map(|k| -3.0 * k as f64).collect();
        assert_eq!(slope_score(&t, &c), 0.0);
    }

    #[test]
    fn phase_by_hand() {
        let t = sine(1.0, 0.0);
        let (shift, score) = phase_score(&t, &t);
        assert_eq!((shift, score), (0, 1.0));
        // an early candidate shifts the other way
        let (shift, _) = phase_score(&t, &sine(1.0, -0.005));
        assert_eq!(shift, -50);
    }

    /// The warping as first written: the band's whole cost matrix kept, the
    /// traceback read from it (the diagonal winning ties).
    fn warped_l1_full_matrix(t: &[f64], c: &[f64]) -> (f64, f64) {
        let n = t.len();
        let band = ((WARP_BAND * n as f64).ceil() as usize).max(1);
        let width = 2 * band - 1;
        let mut cost = vec![f64::INFINITY; n * width];
        let at = |i: usize, j: usize| i * width + (j + band - 1 - i);
        let inside = |i: usize, j: usize| i.abs_diff(j) < band;
        for i in 0..n {
            for j in i.saturating_sub(band - 1)..=(i + band - 1).min(n - 1) {
                let local = (c[i] - t[j]) * (c[i] - t[j]);
                let prior = if i == 0 && j == 0 {
                    0.0
                } else {
                    let mut m = f64::INFINITY;
                    if i > 0 && inside(i - 1, j) {
                        m = m.min(cost[at(i - 1, j)]);
                    }
                    if j > 0 && inside(i, j - 1) {
                        m = m.min(cost[at(i, j - 1)]);
                    }
                    if i > 0 && j > 0 {
                        m = m.min(cost[at(i - 1, j - 1)]);
                    }
                    m
                };
                cost[at(i, j)] = prior + local;
            }
        }
        let (mut i, mut j) = (n - 1, n - 1);
        let (mut diff, mut norm) = (0.0, 0.0);
        loop {
            diff += (c[i] - t[j]).abs();
            norm += t[j].abs();
            if i == 0 && j == 0 {
                break;
            }
            let candidates = [
                (i > 0 && j > 0).then(|| (i - 1, j - 1)),
                (i > 0 && inside(i - 1, j)).then(|| (i - 1, j)),
                (j > 0 && inside(i, j - 1)).then(|| (i, j - 1)),
            ];
            (i, j) = candidates
                .into_iter()
                .flatten()
                .fold(None::<(usize, usize)>, |best, p| match best {
                    Some(b) if cost[at(b.0, b.1)] <= cost[at(p.0, p.1)] => Some(b),
                    _ => Some(p),
                })
                .unwrap();
        }
        (diff, norm)
    }

    #[test]
    fn regress_the_compact_warping_takes_the_full_matrix_path() {
        // bit for bit, on curves with warps, plateaus (ties) and noise
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut noise = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for n in [10, 11, 37, 200, 1001] {
            let t: Vec<f64> = (0..n).map(|k| (k as f64 * 0.05).sin()).collect();
            let warped: Vec<f64> = (0..n)
                .map(|k| 1.2 * (k as f64 * 0.05 + 0.3 * (k as f64 * 0.01).sin()).sin())
                .collect();
            let plateau: Vec<f64> = (0..n).map(|k| ((k / 7) % 3) as f64).collect();
            let noisy: Vec<f64> = t.iter().map(|v| v + 0.1 * noise()).collect();
            for (a, b) in [(&t, &warped), (&t, &plateau), (&plateau, &t), (&t, &noisy)] {
                assert_eq!(warped_l1(a, b), warped_l1_full_matrix(a, b), "n = {n}");
            }
        }
    }

    #[test]
    fn regress_a_long_span_is_refused_before_allocating() {
        // 20 s at 100 Hz: 200 001 samples at 10 kHz (it once asked for 64 GB)
        let times: Vec<f64> = (0..2001).map(|k| k as f64 * 0.01).collect();
        let values: Vec<f64> = times.iter().map(|t| t.sin()).collect();
        let e = rate_sampled(&times, &values, &values).unwrap_err();
        assert_eq!(
            e,
            RatingError::TooLong {
                span_s: 20.0,
                samples: 200_001.0
            }
        );
        let text = e.to_string();
        assert!(
            text.contains("200001 samples, more than the 30001 (3 s)"),
            "{text}"
        );
        // a span that is not finite is refused too
        assert!(check_span(0.0, f64::MAX).is_err());
        // the largest span rated: 3 s
        assert!(check_span(0.0, 3.0).is_ok());
        assert!(check_span(0.0, 3.0001).is_err());
    }
}
