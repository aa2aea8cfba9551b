//! Interpolation between two samples of a channel whose time derivative is
//! also sampled (x1 with v1, θ with ω, …): the cubic Hermite segment is
//! fourth-order accurate, as accurate as the RK4 samples themselves.

/// The cubic through (t0, y0) and (t1, y1) with slopes d0 and d1.
#[derive(Clone, Copy, Debug)]
pub struct Hermite {
    /// The segment's start time \[s\].
    pub t0: f64,
    /// The segment's end time \[s\].
    pub t1: f64,
    /// The value at `t0`.
    pub y0: f64,
    /// The value at `t1`.
    pub y1: f64,
    /// The slope (time derivative) at `t0`.
    pub d0: f64,
    /// The slope (time derivative) at `t1`.
    pub d1: f64,
}

impl Hermite {
    fn h(&self) -> f64 {
        self.t1 - self.t0
    }

    /// Value at t.
    pub fn value(&self, t: f64) -> f64 {
        let h = self.h();
        let s = (t - self.t0) / h;
        let (s2, s3) = (s * s, s * s * s);
        (2.0 * s3 - 3.0 * s2 + 1.0) * self.y0
            + (s3 - 2.0 * s2 + s) * h * self.d0
            + (-2.0 * s3 + 3.0 * s2) * self.y1
            + (s3 - s2) * h * self.d1
    }

    /// Time derivative at t.
    pub fn slope(&self, t: f64) -> f64 {
        let h = self.h();
        let s = (t - self.t0) / h;
        let s2 = s * s;
        ((6.0 * s2 - 6.0 * s) * self.y0
            + (3.0 * s2 - 4.0 * s + 1.0) * h * self.d0
            + (-6.0 * s2 + 6.0 * s) * self.y1
            + (3.0 * s2 - 2.0 * s) * h * self.d1)
            / h
    }

    /// A root of the cubic in \[t0, t1\] when y0 and y1 bracket zero, to
    /// `tol_s` in time (bisection: the bracket always holds).
    pub fn root(&self, tol_s: f64) -> Option<f64> {
        if self.y0 == 0.0 {
            return Some(self.t0);
        }
        if self.y0.signum() == self.y1.signum() && self.y1 != 0.0 {
            return None;
        }
        let (mut lo, mut hi) = (self.t0, self.t1);
        let sign_lo = self.y0.signum();
        while hi - lo > tol_s {
            let mid = 0.5 * (lo + hi);
            if self.value(mid).signum() == sign_lo {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(0.5 * (lo + hi))
    }

    /// The largest value of the cubic on \[t0, t1\] and where it is.
    pub fn max(&self) -> (f64, f64) {
        let mut best = if self.y1 > self.y0 {
            (self.t1, self.y1)
        } else {
            (self.t0, self.y0)
        };
        // Stationary points: roots of the quadratic slope a·s² + b·s + c.
        let h = self.h();
        let a = 6.0 * self.y0 + 3.0 * h * self.d0 - 6.0 * self.y1 + 3.0 * h * self.d1;
        let b = -6.0 * self.y0 - 4.0 * h * self.d0 + 6.0 * self.y1 - 2.0 * h * self.d1;
        let c = h * self.d0;
        let mut roots = Vec::with_capacity(2);
        if a.abs() < 1e-300 {
            if b != 0.0 {
                roots.push(-c / b);
            }
        } else {
            let disc = b * b - 4.0 * a * c;
            if disc >= 0.0 {
                let q = -0.5 * (b + b.signum() * disc.sqrt());
                roots.push(q / a);
                if q != 0.0 {
                    roots.push(c / q);
                }
            }
        }
        for s in roots.into_iter().filter(|s| (0.0..=1.0).contains(s)) {
            let t = self.t0 + s * h;
            let y = self.value(t);
            if y > best.1 {
                best = (t, y);
            }
        }
        best
    }
}

/// The vertex of the parabola through three equally spaced samples around a
/// discrete maximum (for channels sampled without their derivative).
pub fn parabolic_peak(t: [f64; 3], y: [f64; 3]) -> (f64, f64) {
    let h = 0.5 * (t[2] - t[0]);
    let denom = y[0] - 2.0 * y[1] + y[2];
    if denom >= 0.0 || h <= 0.0 {
        return (t[1], y[1]);
    }
    let offset = (0.5 * (y[0] - y[2]) / denom).clamp(-1.0, 1.0);
    let peak = y[1] - 0.25 * (y[0] - y[2]) * offset;
    (t[1] + offset * h, peak)
}

/// Linear interpolation of (times, values) onto `grid` (both increasing);
/// grid points outside the data take the end values.
///
/// When `grid` is the data's own times (strictly increasing), as the
/// injury figures' 10 kHz grid is for a run written at 10 kHz, no point is
/// searched for: each is the general path's own arithmetic at its sample,
/// `v[j − 1] + 1·(v[j] − v[j − 1])` (s = (t − t0)/(t1 − t0) is exactly 1
/// there), so the result is the same to the bit at about a tenth of the
/// cost.
pub fn resample(times: &[f64], values: &[f64], grid: &[f64]) -> Vec<f64> {
    let [out] = resample_all(times, [values], grid);
    out
}

/// [`resample`] of several channels on the same times, whether `grid` is
/// the data's own times judged once for all of them.
pub fn resample_all<const N: usize>(
    times: &[f64],
    channels: [&[f64]; N],
    grid: &[f64],
) -> [Vec<f64>; N] {
    let own = is_own_grid(times, grid);
    channels.map(|values| {
        // a channel of another length than its times takes the search, as
        // it did before the fast path (whatever that does with it)
        if !own || values.len() != times.len() {
            return resample_searching(times, values, grid);
        }
        let mut out = Vec::with_capacity(values.len());
        out.push(values[0]);
        let inner = values.len() - 1;
        out.extend(
            values[..inner - 1]
                .iter()
                .zip(&values[1..inner])
                .map(|(a, b)| a + (b - a)),
        );
        out.push(values[inner]);
        out
    })
}

/// Whether `grid` is `times` itself, at least three strictly increasing
/// times a finite step apart (so the general path's segment for each inner
/// point is the one ending on it, and its s is (t1 − t0)/(t1 − t0) = 1).
fn is_own_grid(times: &[f64], grid: &[f64]) -> bool {
    times.len() >= 3
        && times == grid
        && times
            .windows(2)
            .all(|w| w[0] < w[1] && (w[1] - w[0]).is_finite())
}

/// [`resample`]'s general path: each grid point's segment found by a
/// forward search.
fn resample_searching(times: &[f64], values: &[f64], grid: &[f64]) -> Vec<f64> {
    let mut k = 0;
    grid.iter()
        .map(|&t| {
            while k + 2 < times.len() && times[k + 1] < t {
                k += 1;
            }
            if t <= times[0] {
                values[0]
            } else if t >= times[times.len() - 1] {
                values[values.len() - 1]
            } else {
                let (t0, t1) = (times[k], times[k + 1]);
                let s = (t - t0) / (t1 - t0);
                values[k] + s * (values[k + 1] - values[k])
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fast path on a grid that is the data's own times gives the
    /// general path's bits: on values where a + (b − a) is not b (large
    /// and small magnitudes side by side), on NaN and infinities, and on
    /// times that are not a whole rate.
    #[test]
    fn val_resampling_onto_the_own_times_is_the_searchs_bit_for_bit() {
        let times: Vec<f64> = (0..=1000).map(|k| k as f64 / 1e4).collect();
        let mut values: Vec<f64> = (0..=1000)
            .map(|k| {
                let x = k as f64;
                (x * 0.37).sin() * 10f64.powi((k % 40) - 20) + if k % 7 == 0 { 1e16 } else { 0.0 }
            })
            .collect();
        values[500] = f64::NAN;
        values[600] = f64::INFINITY;
        values[601] = -0.0;
        let fast = resample(&times, &values, &times);
        let slow = resample_searching(&times, &values, &times);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&fast), bits(&slow));
        // a + (b − a) differs from b somewhere here, so the check above
        // would see a fast path that returned the samples themselves
        assert!(
            fast.iter()
                .zip(&values)
                .any(|(f, v)| f.to_bits() != v.to_bits()),
            "the values do not exercise the rounding"
        );
        // an uneven grid of its own times takes the fast path too
        let uneven = [0.0, 0.1, 0.25, 0.7, 1.3];
        let v = [1.0, 1e17, 3.0, -2.5e-300, 7.0];
        assert!(is_own_grid(&uneven, &uneven));
        assert_eq!(
            bits(&resample(&uneven, &v, &uneven)),
            bits(&resample_searching(&uneven, &v, &uneven))
        );
        // a channel one shorter than its times: what the search gives
        let short = &values[..1000];
        assert_eq!(
            bits(&resample(&times, short, &times)),
            bits(&resample_searching(&times, short, &times))
        );
        // repeated or decreasing times, other grids and short ones search
        assert!(!is_own_grid(&[0.0, 0.1, 0.1, 0.2], &[0.0, 0.1, 0.1, 0.2]));
        assert!(!is_own_grid(&[0.0, 0.2, 0.1], &[0.0, 0.2, 0.1]));
        assert!(!is_own_grid(&times, &times[1..]));
        assert!(!is_own_grid(&[0.0, 1.0], &[0.0, 1.0]));
        assert!(!is_own_grid(&[0.0, f64::NAN, 1.0], &[0.0, f64::NAN, 1.0]));
        // a step that overflows (s would be ∞/∞ there) searches too
        let wide = [-1.5e308, 1e308, 1.5e308, f64::MAX];
        assert!(!is_own_grid(&wide, &wide));
        let w = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(
            bits(&resample(&wide, &w, &wide)),
            bits(&resample_searching(&wide, &w, &wide))
        );
    }

    #[test]
    fn resampling_is_linear_and_holds_the_ends() {
        let t = [0.0, 1.0, 3.0];
        let v = [0.0, 2.0, 6.0];
        assert_eq!(
            resample(&t, &v, &[-1.0, 0.5, 2.0, 3.0, 4.0]),
            vec![0.0, 1.0, 4.0, 6.0, 6.0]
        );
        assert_eq!(crate::history::grid_10khz(0.0, 0.001).len(), 11);
    }

    #[test]
    fn val_reproduces_a_cubic_exactly() {
        // y = t³ − t, y' = 3t² − 1 on [0.2, 0.9]
        let f = |t: f64| t * t * t - t;
        let d = |t: f64| 3.0 * t * t - 1.0;
        let seg = Hermite {
            t0: 0.2,
            t1: 0.9,
            y0: f(0.2),
            y1: f(0.9),
            d0: d(0.2),
            d1: d(0.9),
        };
        for t in [0.2, 0.35, 0.5, 0.77, 0.9] {
            assert!((seg.value(t) - f(t)).abs() < 1e-14, "value at {t}");
            assert!((seg.slope(t) - d(t)).abs() < 1e-13, "slope at {t}");
        }
        // the cubic's minimum is at 1/√3: the max of −y there
        let neg = Hermite {
            y0: -seg.y0,
            y1: -seg.y1,
            d0: -seg.d0,
            d1: -seg.d1,
            ..seg
        };
        let (t, y) = neg.max();
        let t_exact = 1.0 / 3f64.sqrt();
        assert!((t - t_exact).abs() < 1e-12, "argmax {t}");
        assert!((y + f(t_exact)).abs() < 1e-14);
        // root at t = 1 lies outside; within [0.9, 1.2] it is found
        let f2 = Hermite {
            t0: 0.9,
            t1: 1.2,
            y0: f(0.9),
            y1: f(1.2),
            d0: d(0.9),
            d1: d(1.2),
        };
        assert!((f2.root(1e-12).unwrap() - 1.0).abs() < 1e-11);
        assert!(seg.root(1e-12).is_none());
    }

    #[test]
    fn val_parabola_vertex() {
        let f = |t: f64| 3.0 - (t - 0.13) * (t - 0.13);
        let (t, y) = parabolic_peak([0.0, 0.1, 0.2], [f(0.0), f(0.1), f(0.2)]);
        assert!((t - 0.13).abs() < 1e-12 && (y - 3.0).abs() < 1e-12);
    }
}
