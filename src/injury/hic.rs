//! Head injury figures of a resultant head acceleration in g, sampled
//! uniformly: HIC over all sub-windows up to a maximum length (exact, not
//! just windows of the full length), the cumulative 3 ms figure, and the peak.
//!
//! **Why it is written here**: HIC is a short search over a prefix sum of the
//! acceleration, and we know of no Rust crate that computes it; the exact
//! search over all sub-windows (not just full-length ones) is where tools
//! differ, so it is ours to state and test, against closed-form pulses (a
//! square pulse's HIC is a^2.5·T; a half-sine's window is Chou and
//! Nyquist's 0.164·T to 0.836·T).

use serde::Serialize;

pub use crate::history::G;

/// A HIC value and its window.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Hic {
    /// The HIC.
    pub value: f64,
    /// The window's start \[s\].
    pub t1_s: f64,
    /// The window's end \[s\].
    pub t2_s: f64,
}

/// HIC = max over t1 < t2, t2 − t1 ≤ `max_window_s`, of
/// (t2 − t1)·\[(1/(t2 − t1))·∫ a dt\]^2.5, with the integral by the trapezoid
/// rule over the samples and every window between two samples (the exact
/// method: O(n·w) for w samples per window). Windows whose mean is not
/// positive count as 0 (a resultant never is; a signed channel may be).
pub fn hic(t0_s: f64, dt_s: f64, a_g: &[f64], max_window_s: f64) -> Hic {
    let [h] = hics(t0_s, dt_s, a_g, [max_window_s]);
    h
}

/// [`hic`] for several maximum windows in one pass over the windows.
pub fn hics<const M: usize>(
    t0_s: f64,
    dt_s: f64,
    a_g: &[f64],
    max_windows_s: [f64; M],
) -> [Hic; M] {
    let n = a_g.len();
    let mut v = Vec::with_capacity(n);
    let mut acc = 0.0;
    v.push(0.0);
    for k in 1..n {
        acc += 0.5 * (a_g[k - 1] + a_g[k]) * dt_s;
        v.push(acc);
    }
    // A window never holds more than the n − 1 intervals there are: so the
    // tables below stay within the data's size whatever dt is (a period
    // of 1e-12 s once asked for 288 GB here).
    let widths = max_windows_s
        .map(|w| (((w / dt_s) * (1.0 + 1e-12)).floor() as usize).min(n.saturating_sub(1)));
    let w = widths.iter().copied().max().unwrap_or(0);
    // HIC² = (ΔV)⁵ / d³ grows with HIC: maximize it with products only
    // (1/d³ tabulated per window length), then take one root at the end.
    let inv_d3: Vec<f64> = (0..=w).map(|k| 1.0 / (k as f64 * dt_s).powi(3)).collect();
    let mut best = [(0.0f64, 0usize, 0usize, 0usize); M];
    // Exact pruning. A window of length d from row i has ΔV ≤ d·A_i (A_i
    // the largest sample within the width after i) and ΔV ≤ D_i (the
    // largest rise of v within it), so HIC² = ΔV⁵/d³ ≤ min(d·A_i, D_i)⁵/d³,
    // whose largest value over d is D_i²·A_i³ (at d = D_i/A_i). A row whose
    // bound does not beat the best so far is skipped; in a row, only the
    // lengths where the bound still beats it are scanned: d²·A_i⁵ > best
    // and D_i⁵/d³ > best. The row of the highest bound goes first, so the
    // best found is large early and most rows and lengths are skipped. (A
    // margin of 1e-6 on every bound covers the round-off of ΔV.) The result
    // is the full search's, window for window: of equal windows, the one
    // first in its order (`rank`) is kept. Within a row's lengths, the ends
    // go by blocks of BLOCK samples: a block whose largest v bounds every
    // value in it (x⁵/d³ grows with x and falls with d, and rounded
    // products of non-negative numbers keep that order) at or below the
    // best so far is passed over.
    let peak_at = (0..n)
        .max_by(|&a, &b| a_g[a].total_cmp(&a_g[b]))
        .unwrap_or(0);
    // per width: the largest sample in a[i..=i + width], and the largest
    // v in v[i + 1..=i + width]
    let reach: [(Vec<f64>, Vec<f64>); M] = widths.map(|width| {
        (
            sliding_max(a_g, width),
            if width == 0 || n < 2 {
                Vec::new()
            } else {
                sliding_max(&v[1..], width - 1)
            },
        )
    });
    const MARGIN: f64 = 1e-6;
    // the largest v of each block of BLOCK samples
    let block_max: Vec<f64> = v
        .chunks(BLOCK)
        .map(|c| c.iter().copied().fold(f64::NEG_INFINITY, f64::max))
        .collect();
    // The full search's order (the rows within a window before the peak,
    // then the others): of equal windows it reports the first in it.
    let first = peak_at.saturating_sub(w)..(peak_at + 1).min(n);
    let rank = |i: usize| {
        if first.contains(&i) {
            i - first.start
        } else if i < first.start {
            first.len() + i
        } else {
            i
        }
    };
    for (m, &width) in widths.iter().enumerate() {
        if width == 0 || n < 2 {
            continue;
        }
        let (reach_a, reach_v) = &reach[m];
        let bounds: Vec<f64> = (0..n - 1)
            .map(|i| {
                let a = reach_a[i].max(0.0);
                let rise = (reach_v[i] - v[i]).max(0.0);
                rise * rise * a * a * a * (1.0 + MARGIN)
            })
            .collect();
        // the row of the highest bound first, so the best found is near the
        // answer early and most rows are skipped; then the rest in order
        let seed = (0..n - 1)
            .max_by(|&x, &y| bounds[x].total_cmp(&bounds[y]))
            .unwrap_or(0);
        for i in std::iter::once(seed).chain(0..n - 1) {
            let b = best[m].0;
            // (a NaN bound is never skipped)
            if bounds[i] <= b {
                continue;
            }
            let base = v[i];
            let value = |(vj, c): (&f64, &f64)| {
                let x = (vj - base).max(0.0);
                let x2 = x * x;
                x2 * x2 * x * c
            };
            let a = reach_a[i].max(0.0);
            let rise = (reach_v[i] - base).max(0.0);
            let longest = n.min(i + width + 1) - i - 1;
            // the window lengths (in samples) whose bound beats the best
            let (mut lo, mut hi) = (1, longest);
            if b > 0.0 {
                let a5 = a * a * a * a * a;
                let d_lo = (b / a5).sqrt() / dt_s * (1.0 - MARGIN);
                if d_lo.is_finite() && d_lo >= 1.0 {
                    lo = (d_lo.floor() as usize).min(longest);
                }
                let r5 = rise * rise * rise * rise * rise;
                let d_hi = (r5 / b).cbrt() / dt_s * (1.0 + MARGIN);
                if d_hi.is_finite() && d_hi >= 0.0 {
                    hi = (d_hi.ceil() as usize).clamp(lo, longest);
                }
            }
            // a branch-free pass over each block that can beat the best,
            // for the row's maximum; its position is found once, in the
            // best row, at the end
            let mut row_max = 0.0f64;
            let mut j = i + lo;
            while j <= i + hi {
                let block = j / BLOCK;
                let end = ((block + 1) * BLOCK - 1).min(i + hi);
                let x = (block_max[block] - base).max(0.0);
                let x2 = x * x;
                let bound = x2 * x2 * x * inv_d3[j - i] * (1.0 + MARGIN);
                // (a NaN bound is never passed over)
                let passed = bound <= b.max(row_max);
                if !passed {
                    let (ends, inv) = (&v[j..=end], &inv_d3[j - i..=end - i]);
                    row_max = ends.iter().zip(inv).map(value).fold(row_max, f64::max);
                }
                j = end + 1;
            }
            if row_max > b || (row_max == b && b > 0.0 && rank(i) < rank(best[m].1)) {
                best[m] = (row_max, i, lo, hi);
            }
        }
    }
    let best = best.map(|(sq, i, lo, hi)| {
        if sq <= 0.0 {
            return (sq, 0, 0);
        }
        let base = v[i];
        let k = v[i + lo..=i + hi]
            .iter()
            .zip(&inv_d3[lo..=hi])
            .position(|(vj, c)| {
                let x = (vj - base).max(0.0);
                let x2 = x * x;
                x2 * x2 * x * c == sq
            })
            .expect("the maximum is attained");
        (sq, i, i + lo + k)
    });
    best.map(|(sq, i, j)| Hic {
        value: sq.sqrt(),
        t1_s: t0_s + i as f64 * dt_s,
        t2_s: t0_s + j as f64 * dt_s,
    })
}

/// The ends of a row are bounded by blocks of this many samples.
const BLOCK: usize = 16;

/// For each i, the largest of a\[i..=i + w\] (van Herk and Gil–Werman: in
/// blocks of w + 1 samples, the largest from each block's start and to its
/// end; a window is the end of one block and the start of the next; O(n),
/// three comparisons a sample). For finite samples.
fn sliding_max(a: &[f64], w: usize) -> Vec<f64> {
    let n = a.len();
    // the windows that end before the data: [i, i + w], i + w < n
    let full = n.saturating_sub(w);
    let mut out = Vec::with_capacity(n);
    if full > 0 {
        let len = w + 1;
        // from: the largest of a[block start..=j]; to: of a[j..=block end]
        let mut from = Vec::with_capacity(n);
        for x in a.chunks(len) {
            let mut m = f64::NEG_INFINITY;
            from.extend(x.iter().map(|x| {
                m = m.max(*x);
                m
            }));
        }
        let mut to = a.to_vec();
        for t in to.chunks_mut(len) {
            let mut m = f64::NEG_INFINITY;
            for t in t.iter_mut().rev() {
                m = m.max(*t);
                *t = m;
            }
        }
        // i's window is the end of its block and the start of the next (or,
        // from a block's start, that block)
        out.extend(to[..full].iter().zip(&from[w..]).map(|(t, f)| t.max(*f)));
    }
    // the windows cut by the data's end: the largest from i on
    let mut m = f64::NEG_INFINITY;
    let mut tail: Vec<f64> = a[full..]
        .iter()
        .rev()
        .map(|x| {
            m = m.max(*x);
            m
        })
        .collect();
    tail.reverse();
    out.extend(tail);
    out
}

/// For each i, the largest of a\[i..=i + w\] (a monotone deque, O(n)).
#[cfg(test)]
fn sliding_max_deque(a: &[f64], w: usize) -> Vec<f64> {
    let n = a.len();
    let mut out = vec![f64::NEG_INFINITY; n];
    let mut deque: std::collections::VecDeque<usize> = std::collections::VecDeque::new();
    // walk from the end: the window of i is [i, i + w]
    for i in (0..n).rev() {
        while deque.back().is_some_and(|&j| a[j] <= a[i]) {
            deque.pop_back();
        }
        deque.push_back(i);
        while deque.front().is_some_and(|&j| j > i + w) {
            deque.pop_front();
        }
        out[i] = a[*deque.front().expect("holds i")];
    }
    out
}

/// The cumulative 3 ms acceleration (FMVSS 208, Euro NCAP): the highest
/// level the signal exceeds for a total of at least 3 ms, not necessarily
/// continuously; the (3 ms / dt)-th largest sample (with each sample standing
/// for dt of time).
pub fn a3ms_cumulative(dt_s: f64, a_g: &[f64]) -> f64 {
    let k = ((3e-3 / dt_s) * (1.0 - 1e-12)).ceil() as usize;
    if k == 0 || a_g.len() < k {
        return 0.0;
    }
    kth_largest(a_g, k)
}

/// The key of `x` whose integer order is `total_cmp`'s (the standard
/// library's own transformation), and back: the same map undoes itself.
fn total_key(x: f64) -> i64 {
    let bits = x.to_bits() as i64;
    bits ^ (((bits >> 63) as u64) >> 1) as i64
}

fn from_total_key(key: i64) -> f64 {
    f64::from_bits((key ^ (((key >> 63) as u64) >> 1) as i64) as u64)
}

/// The k-th largest of `a` by `total_cmp` (1 ≤ k ≤ a.len()), by a
/// selection (not a whole sort) on the integer keys of that order: the
/// same element, bit for bit, as a selection by `total_cmp` itself (under
/// a total order the k-th largest is one bit pattern), for a fraction of
/// its comparisons' cost.
fn kth_largest(a: &[f64], k: usize) -> f64 {
    let mut keys: Vec<i64> = a.iter().map(|&x| total_key(x)).collect();
    let n = keys.len();
    from_total_key(*keys.select_nth_unstable(n - k).1)
}

/// The largest value.
pub fn peak(a_g: &[f64]) -> f64 {
    a_g.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}

/// Every figure `occupant hic` reports.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct HeadFigures {
    /// HIC15: the largest HIC over windows up to 15 ms.
    pub hic15: f64,
    /// HIC15's window start \[s\].
    pub hic15_t1_s: f64,
    /// HIC15's window end \[s\].
    pub hic15_t2_s: f64,
    /// HIC36: the largest HIC over windows up to 36 ms.
    pub hic36: f64,
    /// HIC36's window start \[s\].
    pub hic36_t1_s: f64,
    /// HIC36's window end \[s\].
    pub hic36_t2_s: f64,
    /// Cumulative definition.
    pub a3ms_g: f64,
    /// The peak resultant head acceleration \[g\].
    pub peak_g: f64,
}

impl HeadFigures {
    /// The head figures of the resultant head acceleration `a_g` \[g\] sampled
    /// every `dt_s` from `t0_s` \[s\]: HIC15, HIC36 with their windows, the 3 ms
    /// clip and the peak.
    pub fn of(t0_s: f64, dt_s: f64, a_g: &[f64]) -> HeadFigures {
        let [h15, h36] = hics(t0_s, dt_s, a_g, [0.015, 0.036]);
        HeadFigures {
            hic15: h15.value,
            hic15_t1_s: h15.t1_s,
            hic15_t2_s: h15.t2_s,
            hic36: h36.value,
            hic36_t1_s: h36.t1_s,
            hic36_t2_s: h36.t2_s,
            a3ms_g: a3ms_cumulative(dt_s, a_g),
            peak_g: peak(a_g),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The search as it was before the block bounds (rows pruned, every
    /// length of a row scanned), kept as the oracle of the search now.
    fn hics_rows<const M: usize>(
        t0_s: f64,
        dt_s: f64,
        a_g: &[f64],
        max_windows_s: [f64; M],
    ) -> [Hic; M] {
        let n = a_g.len();
        let mut v = Vec::with_capacity(n);
        let mut acc = 0.0;
        v.push(0.0);
        for k in 1..n {
            acc += 0.5 * (a_g[k - 1] + a_g[k]) * dt_s;
            v.push(acc);
        }
        // A window never holds more than the n − 1 intervals there are: so the
        // tables below stay within the data's size whatever dt is (a period
        // of 1e-12 s once asked for 288 GB here).
        let widths = max_windows_s
            .map(|w| (((w / dt_s) * (1.0 + 1e-12)).floor() as usize).min(n.saturating_sub(1)));
        let w = widths.iter().copied().max().unwrap_or(0);
        // HIC² = (ΔV)⁵ / d³ grows with HIC: maximize it with products only
        // (1/d³ tabulated per window length), then take one root at the end.
        let inv_d3: Vec<f64> = (0..=w).map(|k| 1.0 / (k as f64 * dt_s).powi(3)).collect();
        let mut best = [(0.0f64, 0usize, 0usize, 0usize); M];
        // Exact pruning. A window of length d from row i has ΔV ≤ d·A_i (A_i
        // the largest sample within the width after i) and ΔV ≤ D_i (the
        // largest rise of v within it), so HIC² = ΔV⁵/d³ ≤ min(d·A_i, D_i)⁵/d³,
        // whose largest value over d is D_i²·A_i³ (at d = D_i/A_i). A row whose
        // bound does not beat the best so far is skipped; in a row, only the
        // lengths where the bound still beats it are scanned: d²·A_i⁵ > best
        // and D_i⁵/d³ > best. The row of the highest bound goes first, so the
        // best found is large early and most rows and lengths are skipped. (A
        // margin of 1e-6 on every bound covers the round-off of ΔV.) The result
        // is the full search's, window for window: of equal windows, the one
        // first in its order (`rank`) is kept.
        let peak_at = (0..n)
            .max_by(|&a, &b| a_g[a].total_cmp(&a_g[b]))
            .unwrap_or(0);
        // per width: the largest sample in a[i..=i + width], and the largest
        // v in v[i + 1..=i + width]
        let reach: [(Vec<f64>, Vec<f64>); M] = widths.map(|width| {
            (
                sliding_max_deque(a_g, width),
                if width == 0 || n < 2 {
                    Vec::new()
                } else {
                    sliding_max_deque(&v[1..], width - 1)
                },
            )
        });
        const MARGIN: f64 = 1e-6;
        // The full search's order (the rows within a window before the peak,
        // then the others): of equal windows it reports the first in it.
        let first = peak_at.saturating_sub(w)..(peak_at + 1).min(n);
        let rank = |i: usize| {
            if first.contains(&i) {
                i - first.start
            } else if i < first.start {
                first.len() + i
            } else {
                i
            }
        };
        for (m, &width) in widths.iter().enumerate() {
            if width == 0 || n < 2 {
                continue;
            }
            let (reach_a, reach_v) = &reach[m];
            let bounds: Vec<f64> = (0..n - 1)
                .map(|i| {
                    let a = reach_a[i].max(0.0);
                    let rise = (reach_v[i] - v[i]).max(0.0);
                    rise * rise * a * a * a * (1.0 + MARGIN)
                })
                .collect();
            // the row of the highest bound first, so the best found is near the
            // answer early and most rows are skipped; then the rest in order
            let seed = (0..n - 1)
                .max_by(|&x, &y| bounds[x].total_cmp(&bounds[y]))
                .unwrap_or(0);
            for i in std::iter::once(seed).chain(0..n - 1) {
                let b = best[m].0;
                // (a NaN bound is never skipped)
                if bounds[i] <= b {
                    continue;
                }
                let base = v[i];
                let value = |(vj, c): (&f64, &f64)| {
                    let x = (vj - base).max(0.0);
                    let x2 = x * x;
                    x2 * x2 * x * c
                };
                let a = reach_a[i].max(0.0);
                let rise = (reach_v[i] - base).max(0.0);
                let longest = n.min(i + width + 1) - i - 1;
                // the window lengths (in samples) whose bound beats the best
                let (mut lo, mut hi) = (1, longest);
                if b > 0.0 {
                    let a5 = a * a * a * a * a;
                    let d_lo = (b / a5).sqrt() / dt_s * (1.0 - MARGIN);
                    if d_lo.is_finite() && d_lo >= 1.0 {
                        lo = (d_lo.floor() as usize).min(longest);
                    }
                    let r5 = rise * rise * rise * rise * rise;
                    let d_hi = (r5 / b).cbrt() / dt_s * (1.0 + MARGIN);
                    if d_hi.is_finite() && d_hi >= 0.0 {
                        hi = (d_hi.ceil() as usize).clamp(lo, longest);
                    }
                }
                let (ends, inv) = (&v[i + lo..=i + hi], &inv_d3[lo..=hi]);
                // a branch-free pass for the row's maximum; its position is
                // found once, in the best row, at the end
                let row_max = ends.iter().zip(inv).map(value).fold(0.0f64, f64::max);
                if row_max > b || (row_max == b && b > 0.0 && rank(i) < rank(best[m].1)) {
                    best[m] = (row_max, i, lo, hi);
                }
            }
        }
        let best = best.map(|(sq, i, lo, hi)| {
            if sq <= 0.0 {
                return (sq, 0, 0);
            }
            let base = v[i];
            let k = v[i + lo..=i + hi]
                .iter()
                .zip(&inv_d3[lo..=hi])
                .position(|(vj, c)| {
                    let x = (vj - base).max(0.0);
                    let x2 = x * x;
                    x2 * x2 * x * c == sq
                })
                .expect("the maximum is attained");
            (sq, i, i + lo + k)
        });
        best.map(|(sq, i, j)| Hic {
            value: sq.sqrt(),
            t1_s: t0_s + i as f64 * dt_s,
            t2_s: t0_s + j as f64 * dt_s,
        })
    }

    /// Within 0.5 % at 10 kHz (the bound).
    const REL_TOL: f64 = 5e-3;
    const DT: f64 = 1e-4;

    fn half_sine(peak_g: f64, duration_s: f64, pad_s: f64) -> Vec<f64> {
        let n = ((duration_s + 2.0 * pad_s) / DT).round() as usize + 1;
        (0..n)
            .map(|k| {
                let t = k as f64 * DT - pad_s;
                if (0.0..=duration_s).contains(&t) {
                    peak_g * (std::f64::consts::PI * t / duration_s).sin()
                } else {
                    0.0
                }
            })
            .collect()
    }

    #[track_caller]
    fn close(got: f64, want: f64, what: &str) {
        assert!(
            (got / want - 1.0).abs() < REL_TOL,
            "{what}: {got} vs {want}"
        );
    }

    #[test]
    fn val_half_sine_100_g_10_ms_padded() {
        let a = half_sine(100.0, 0.010, 0.050);
        let h = hic(0.0, DT, &a, 0.036);
        close(h.value, 414.6, "HIC36");
        // the window 0.164·T → 0.836·T (Chou & Nyquist), within a sample
        assert!(
            (h.t1_s - (0.050 + 0.00164)).abs() <= 1.5 * DT,
            "t1 {}",
            h.t1_s
        );
        assert!(
            (h.t2_s - (0.050 + 0.00836)).abs() <= 1.5 * DT,
            "t2 {}",
            h.t2_s
        );
    }

    #[test]
    fn val_half_sine_80_g_30_ms() {
        let a = half_sine(80.0, 0.030, 0.020);
        close(hic(0.0, DT, &a, 0.015).value, 660.4, "HIC15");
        close(hic(0.0, DT, &a, 0.036).value, 712.1, "HIC36");
    }

    #[test]
    fn val_square_pulse_gives_a_to_the_2_5_times_t() {
        let (amp, dur) = (60.0, 0.010);
        let mut a = vec![0.0; 200];
        a.extend(vec![amp; (dur / DT) as usize + 1]);
        a.extend(vec![0.0; 200]);
        close(
            hic(0.0, DT, &a, 0.036).value,
            amp.powf(2.5) * dur,
            "square HIC36",
        );
        // a window shorter than the pulse: A^2.5 · window
        close(
            hic(0.0, DT, &a, 0.005).value,
            amp.powf(2.5) * 0.005,
            "square, 5 ms window",
        );
    }

    #[test]
    fn pruning_finds_the_same_hic_as_the_full_search() {
        // two pulses, the later one higher: the pruned search must not stop
        // at the first
        let mut a = half_sine(60.0, 0.012, 0.010);
        a.extend(half_sine(90.0, 0.008, 0.010));
        let pruned = hic(0.0, DT, &a, 0.036);
        // the full search, written out plainly
        let mut v = vec![0.0];
        for k in 1..a.len() {
            v.push(v[k - 1] + 0.5 * (a[k - 1] + a[k]) * DT);
        }
        let mut full: f64 = 0.0;
        for i in 0..a.len() {
            for j in i + 1..a.len().min(i + 361) {
                let d = (j - i) as f64 * DT;
                let mean = (v[j] - v[i]) / d;
                if mean > 0.0 {
                    full = full.max(d * mean.powf(2.5));
                }
            }
        }
        assert!(
            (pruned.value / full - 1.0).abs() < 1e-12,
            "{} vs {full}",
            pruned.value
        );
        assert_eq!(
            sliding_max(&[1.0, 3.0, 2.0, 0.0, 5.0], 1),
            vec![3.0, 3.0, 2.0, 5.0, 5.0]
        );
    }

    #[test]
    fn pruned_rows_and_lengths_find_the_full_searchs_window() {
        // noisy pulses of every shape (a plain search over every window is
        // the reference): the pruning is exact, so the same value and window
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut noise = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for case in 0..40 {
            let n = 200 + 37 * case;
            let (width, centre) = (20.0 + 7.0 * case as f64, n as f64 * noise());
            let a: Vec<f64> = (0..n)
                .map(|k| {
                    let x = (k as f64 - centre) / width;
                    100.0 * (-x * x).exp() + 30.0 * noise() + if case % 3 == 0 { -5.0 } else { 0.0 }
                })
                .collect();
            for window_s in [0.015, 0.036] {
                let got = hic(0.0, DT, &a, window_s);
                let mut v = vec![0.0];
                for k in 1..n {
                    v.push(v[k - 1] + 0.5 * (a[k - 1] + a[k]) * DT);
                }
                let most = ((window_s / DT) * (1.0 + 1e-12)).floor() as usize;
                let mut full = (0.0f64, 0, 0);
                for i in 0..n {
                    for j in i + 1..n.min(i + most + 1) {
                        let d = (j - i) as f64 * DT;
                        let x = (v[j] - v[i]).max(0.0);
                        let sq = x.powi(5) / d.powi(3);
                        if sq > full.0 {
                            full = (sq, i, j);
                        }
                    }
                }
                assert!(
                    (got.value / full.0.sqrt() - 1.0).abs() < 1e-12,
                    "case {case}, {window_s} s: {} vs {}",
                    got.value,
                    full.0.sqrt()
                );
                assert_eq!(
                    (got.t1_s, got.t2_s),
                    (full.1 as f64 * DT, full.2 as f64 * DT),
                    "case {case}, {window_s} s: the window"
                );
            }
        }
    }

    /// Signals a search could go wrong on: noise, flat, spikes, plateaus
    /// and ties, negative stretches, steps of one sample, and long ones.
    fn hostile_signals() -> Vec<(String, Vec<f64>)> {
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut noise = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut out: Vec<(String, Vec<f64>)> = Vec::new();
        for n in [0, 1, 2, 3, 17, 150, 151, 361, 1001] {
            out.push((format!("flat 50 g, {n}"), vec![50.0; n]));
            out.push((format!("zero, {n}"), vec![0.0; n]));
        }
        out.push(("negative".into(), vec![-20.0; 500]));
        for case in 0..30 {
            let n = 50 + 97 * case;
            let noisy: Vec<f64> = (0..n).map(|_| 200.0 * noise() - 20.0).collect();
            out.push((format!("noise {case}"), noisy));
            // isolated spikes over a floor
            let mut spikes = vec![1.0; n];
            for _ in 0..1 + case % 5 {
                let k = (noise() * n as f64) as usize % n;
                spikes[k] = 1000.0 * noise();
            }
            out.push((format!("spikes {case}"), spikes));
            // plateaus of random levels and lengths: many equal windows
            let mut plateaus = Vec::new();
            while plateaus.len() < n {
                let (level, len) = (
                    (noise() * 8.0).floor() * 10.0,
                    1 + (noise() * 60.0) as usize,
                );
                plateaus.extend(std::iter::repeat_n(level, len));
            }
            plateaus.truncate(n);
            out.push((format!("plateaus {case}"), plateaus));
            // a pulse that turns negative, then a later, lower one
            let pulse: Vec<f64> = (0..n)
                .map(|k| {
                    let x = k as f64 / n as f64;
                    150.0 * (std::f64::consts::TAU * 3.0 * x).sin() * (-x).exp()
                })
                .collect();
            out.push((format!("waves {case}"), pulse));
        }
        // two identical pulses: equal windows far apart
        let mut twins = vec![0.0; 300];
        twins.extend((0..100).map(|k| 80.0 * (std::f64::consts::PI * k as f64 / 99.0).sin()));
        twins.extend(vec![0.0; 300]);
        twins.extend((0..100).map(|k| 80.0 * (std::f64::consts::PI * k as f64 / 99.0).sin()));
        twins.extend(vec![0.0; 300]);
        out.push(("twins".into(), twins));
        // long: 10 s at 10 kHz, a pulse late in it
        let long: Vec<f64> = (0..100_001)
            .map(|k| {
                let t = k as f64 * DT;
                let x = (t - 7.3) / 0.004;
                20.0 * noise() + 120.0 * (-x * x).exp()
            })
            .collect();
        out.push(("long".into(), long));
        out
    }

    #[test]
    fn val_block_bounds_give_the_row_searchs_figures_bit_for_bit() {
        for (name, a) in hostile_signals() {
            for dt in [DT, 1e-3, 1e-5] {
                let got = hics(0.0, dt, &a, [0.015, 0.036]);
                let want = hics_rows(0.0, dt, &a, [0.015, 0.036]);
                for (g, w) in got.iter().zip(&want) {
                    assert_eq!(
                        (g.value.to_bits(), g.t1_s.to_bits(), g.t2_s.to_bits()),
                        (w.value.to_bits(), w.t1_s.to_bits(), w.t2_s.to_bits()),
                        "{name}, dt {dt}: {g:?} vs {w:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn val_block_bounds_find_the_plain_searchs_window() {
        // every window by the defining formula (no pruning at all), on the
        // signals short enough for it
        for (name, a) in hostile_signals()
            .into_iter()
            .filter(|(_, a)| a.len() <= 3000)
        {
            let n = a.len();
            let mut v = vec![0.0];
            for k in 1..n {
                v.push(v[k - 1] + 0.5 * (a[k - 1] + a[k]) * DT);
            }
            for window_s in [0.015, 0.036] {
                let got = hic(0.0, DT, &a, window_s);
                let most = ((window_s / DT) * (1.0 + 1e-12)).floor() as usize;
                let mut full = 0.0f64;
                for i in 0..n {
                    for j in i + 1..n.min(i + most + 1) {
                        let d = (j - i) as f64 * DT;
                        let x = (v[j] - v[i]).max(0.0);
                        full = full.max(x.powf(2.5) / d.powf(1.5));
                    }
                }
                assert!(
                    (got.value - full).abs() <= 1e-12 * full,
                    "{name}, {window_s} s: {} vs {full}",
                    got.value
                );
                if full > 0.0 {
                    // the window reported attains the HIC
                    let (i, j) = (
                        (got.t1_s / DT).round() as usize,
                        (got.t2_s / DT).round() as usize,
                    );
                    let d = (j - i) as f64 * DT;
                    let at = (v[j] - v[i]).max(0.0).powf(2.5) / d.powf(1.5);
                    assert!(j - i <= most && (at - full).abs() <= 1e-12 * full, "{name}");
                }
            }
        }
    }

    #[test]
    fn val_the_blocked_sliding_max_is_the_deques() {
        for (name, a) in hostile_signals()
            .into_iter()
            .filter(|(_, a)| a.len() <= 3000)
        {
            for w in [0, 1, 2, 15, 16, 150, 360, a.len(), a.len() + 5] {
                assert_eq!(
                    sliding_max(&a, w),
                    sliding_max_deque(&a, w),
                    "{name}, w = {w}"
                );
            }
        }
    }

    #[test]
    fn regress_a_tiny_sample_period_allocates_only_the_data() {
        // 1e-12 s once asked for 3.6e10 window lengths (288 GB); 1e-300 s
        // overflowed the index arithmetic
        // (the tools refuse such rates; the computation must still return)
        let h = hic(0.0, 1e-12, &[50.0; 400], 0.036);
        close(h.value, 399e-12 * 50f64.powf(2.5), "a 399 ps square pulse");
        let h = hic(0.0, 1e-300, &[50.0; 400], 0.036);
        assert!(h.t2_s >= h.t1_s, "{h:?}");
    }

    /// The selection on integer keys gives the selection by `total_cmp`'s
    /// k-th largest, bit for bit, on the hostile signals, ramps, ties,
    /// signed zeros, infinities and NaN of either sign, for every k of the
    /// short signals and a spread of k on the long ones.
    #[test]
    fn val_the_selection_on_keys_is_total_cmps_bit_for_bit() {
        let by_total_cmp = |a: &[f64], k: usize| {
            let mut v = a.to_vec();
            *v.select_nth_unstable_by(k - 1, |x, y| y.total_cmp(x)).1
        };
        let mut signals = hostile_signals();
        let ramp: Vec<f64> = (0..500).map(|k| k as f64 * 0.25 - 40.0).collect();
        signals.push(("rising".into(), ramp.clone()));
        signals.push(("falling".into(), ramp.iter().rev().copied().collect()));
        signals.push((
            "ties, zeros, infinities, NaN".into(),
            (0..300)
                .map(|k| match k % 7 {
                    0 => 0.0,
                    1 => -0.0,
                    2 => 7.5,
                    3 => f64::NAN,
                    4 => -f64::NAN,
                    5 => f64::NEG_INFINITY,
                    _ => f64::INFINITY,
                })
                .collect(),
        ));
        let mut checked = 0;
        for (name, a) in &signals {
            let n = a.len();
            let ks: Vec<usize> = if n <= 300 {
                (1..=n).collect()
            } else {
                (1..=64).chain([n / 3, n / 2, n - 1, n]).collect()
            };
            for k in ks {
                assert_eq!(
                    kth_largest(a, k).to_bits(),
                    by_total_cmp(a, k).to_bits(),
                    "{name}, k = {k}"
                );
                checked += 1;
            }
        }
        assert!(checked > 500, "{checked}");
        for x in [
            0.0,
            -0.0,
            1.5,
            -1.5,
            f64::MAX,
            f64::MIN,
            f64::NAN,
            -f64::NAN,
            5e-324,
        ] {
            assert_eq!(from_total_key(total_key(x)).to_bits(), x.to_bits());
        }
    }

    #[test]
    fn cumulative_3ms_by_hand() {
        // 2 ms at 80 g and 2 ms at 60 g, apart: exceeded for 3 ms at 60 g
        let mut a = vec![0.0; 100];
        a.extend(vec![80.0; 20]);
        a.extend(vec![0.0; 100]);
        a.extend(vec![60.0; 20]);
        a.extend(vec![0.0; 100]);
        assert_eq!(a3ms_cumulative(DT, &a), 60.0);
        assert_eq!(peak(&a), 80.0);
    }
}
