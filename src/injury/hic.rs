//! Head injury figures of a resultant head acceleration in g, sampled
//! uniformly: HIC over all sub-windows up to a maximum length (exact, not
//! just windows of the full length), the cumulative 3 ms figure, and the peak.

use serde::Serialize;

/// Standard gravity, for accelerations in g.
pub const G: f64 = 9.80665;

/// A HIC value and its window.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Hic {
    pub value: f64,
    pub t1_s: f64,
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
    let mut best = [(0.0f64, 0usize, 0usize); M];
    // An exact pruning: a window's mean is at most the largest sample in
    // it, so HIC² from row i is at most (Δ·A_i^2.5)² = Δ²·A_i⁵, with A_i the
    // largest sample within Δ after i. Rows around the peak go first, so
    // the best found is large early and most other rows are skipped.
    let peak_at = (0..n)
        .max_by(|&a, &b| a_g[a].total_cmp(&a_g[b]))
        .unwrap_or(0);
    let reach = sliding_max(a_g, w);
    let first = peak_at.saturating_sub(w)..(peak_at + 1).min(n);
    let rest = (0..first.start).chain(first.end..n);
    for i in first.clone().chain(rest) {
        let bound_a = reach[i].max(0.0);
        let base = v[i];
        let value = |(vj, c): (&f64, &f64)| {
            let x = (vj - base).max(0.0);
            let x2 = x * x;
            x2 * x2 * x * c
        };
        for (m, &width) in widths.iter().enumerate() {
            let span = width as f64 * dt_s;
            let a2 = bound_a * bound_a;
            if span * span * a2 * a2 * bound_a <= best[m].0 {
                continue;
            }
            let end = n.min(i + width + 1);
            let (ends, inv) = (&v[i + 1..end], &inv_d3[1..end - i]);
            // a branch-free pass for the row's maximum, then its position
            // only when it beats the best so far
            let row_max = ends.iter().zip(inv).map(value).fold(0.0f64, f64::max);
            if row_max > best[m].0 {
                let k = ends
                    .iter()
                    .zip(inv)
                    .position(|p| value(p) == row_max)
                    .expect("the maximum is attained");
                best[m] = (row_max, i, i + 1 + k);
            }
        }
    }
    best.map(|(sq, i, j)| Hic {
        value: sq.sqrt(),
        t1_s: t0_s + i as f64 * dt_s,
        t2_s: t0_s + j as f64 * dt_s,
    })
}

/// For each i, the largest of a\[i..=i + w\] (a monotone deque, O(n)).
fn sliding_max(a: &[f64], w: usize) -> Vec<f64> {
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
    let mut sorted = a_g.to_vec();
    sorted.sort_by(|a, b| b.total_cmp(a));
    sorted[k - 1]
}

/// The largest value.
pub fn peak(a_g: &[f64]) -> f64 {
    a_g.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}

/// Every figure `occupant hic` reports.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct HeadFigures {
    pub hic15: f64,
    pub hic15_t1_s: f64,
    pub hic15_t2_s: f64,
    pub hic36: f64,
    pub hic36_t1_s: f64,
    pub hic36_t2_s: f64,
    /// Cumulative definition.
    pub a3ms_g: f64,
    pub peak_g: f64,
}

impl HeadFigures {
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
    fn regress_a_tiny_sample_period_allocates_only_the_data() {
        // 1e-12 s once asked for 3.6e10 window lengths (288 GB); 1e-300 s
        // overflowed the index arithmetic
        // (the tools refuse such rates; the computation must still return)
        let h = hic(0.0, 1e-12, &[50.0; 400], 0.036);
        close(h.value, 399e-12 * 50f64.powf(2.5), "a 399 ps square pulse");
        let h = hic(0.0, 1e-300, &[50.0; 400], 0.036);
        assert!(h.t2_s >= h.t1_s, "{h:?}");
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
