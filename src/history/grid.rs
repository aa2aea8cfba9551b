//! The output grid: the times at which histories are sampled.

/// Output times t_k = k·Δ for k = 0, 1, … up to `t_end`, plus `t_end` itself
/// when Δ does not divide it. A `t_end` that is a whole number of intervals up
/// to round-off (1e-9 of an interval) ends the grid exactly, with no sliver row.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OutputGrid {
    t_end_s: f64,
    interval_s: f64,
    /// Number of whole intervals.
    whole: u64,
    /// Whether `t_end` is an extra row after the last whole interval.
    partial_end: bool,
    /// The sampling rate 1/Δ when it is a whole number of hertz (1e-4 s →
    /// 10 kHz): times are then k/rate, the doubles nearest the decimal
    /// times (0.0735, not 0.07350000000000001 as 735·1e-4 gives).
    rate_hz: Option<f64>,
}

/// Relative slack, in intervals, under which t_end counts as on the grid.
const ON_GRID: f64 = 1e-9;

impl OutputGrid {
    /// The output times 0, interval, 2·interval, … up to `t_end_s` \[s\]; the last
    /// interval is shorter when `t_end_s` is not a whole multiple of `interval_s`.
    pub fn new(t_end_s: f64, interval_s: f64) -> OutputGrid {
        let ratio = t_end_s / interval_s;
        let nearest = ratio.round();
        let (whole, partial_end) = if (ratio - nearest).abs() <= ON_GRID * nearest.max(1.0) {
            (nearest as u64, false)
        } else {
            (ratio.floor() as u64, true)
        };
        let rate = 1.0 / interval_s;
        let rate_hz =
            (rate >= 1.0 && (rate - rate.round()).abs() <= ON_GRID * rate).then(|| rate.round());
        OutputGrid {
            t_end_s,
            interval_s,
            whole,
            partial_end,
            rate_hz,
        }
    }

    /// This grid with every interval split into `parts`: its times include
    /// every time of this grid (index k here is index k·parts there, and
    /// t_end is the last of both).
    pub fn refined(&self, parts: u64) -> OutputGrid {
        if parts <= 1 {
            return *self;
        }
        OutputGrid::new(self.t_end_s, self.interval_s / parts as f64)
    }

    /// The output interval \[s\] (scenario key `output_interval_s`).
    pub fn interval_s(&self) -> f64 {
        self.interval_s
    }

    /// Number of output times, t = 0 included.
    pub fn len(&self) -> usize {
        (self.whole + 1 + u64::from(self.partial_end)) as usize
    }

    /// Always false: the grid holds t = 0 at least.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The k-th output time; the last one is exactly `t_end`.
    pub fn time(&self, k: usize) -> f64 {
        if k + 1 == self.len() {
            self.t_end_s
        } else if let Some(rate) = self.rate_hz {
            k as f64 / rate
        } else {
            k as f64 * self.interval_s
        }
    }

    /// The output times in order, t = 0 first and `t_end` last \[s\].
    pub fn times(&self) -> impl Iterator<Item = f64> + '_ {
        (0..self.len()).map(|k| self.time(k))
    }

    /// The last output time, the end of the run \[s\].
    pub fn t_end_s(&self) -> f64 {
        self.t_end_s
    }
}

/// The standard's 10 kHz grid over \[t0, t1\], the last point at t1 or before.
pub fn grid_10khz(t0: f64, t1: f64) -> Vec<f64> {
    let n = ((t1 - t0) * 1e4 + 1e-9).floor() as usize;
    (0..=n).map(|k| t0 + k as f64 / 1e4).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_that_divides_ends_exactly_on_t_end() {
        let g = OutputGrid::new(0.1, 1e-4);
        assert_eq!(g.len(), 1001);
        assert_eq!(g.time(0), 0.0);
        assert_eq!(g.time(500), 0.05);
        assert_eq!(g.time(735), 0.0735, "the double nearest the decimal time");
        assert_eq!(g.time(1000), 0.1);
    }

    #[test]
    fn intervals_that_are_not_a_whole_rate_use_multiples() {
        let g = OutputGrid::new(1.0, 0.3);
        assert_eq!(
            g.times().collect::<Vec<_>>(),
            vec![0.0, 0.3, 0.6, 3.0 * 0.3, 1.0]
        );
    }

    #[test]
    fn grid_that_does_not_divide_adds_t_end() {
        let g = OutputGrid::new(0.105, 0.01);
        let t: Vec<f64> = g.times().collect();
        assert_eq!(t.len(), 12);
        assert_eq!(t[10], 0.1);
        assert_eq!(t[3], 0.03);
        assert_eq!(t[11], 0.105);
    }

    #[test]
    fn a_refined_grid_holds_every_time_of_the_grid() {
        for (t_end, dt, parts) in [(0.1, 1e-2, 100), (0.105, 0.01, 7), (0.06117, 1e-3, 10)] {
            let g = OutputGrid::new(t_end, dt);
            let f = g.refined(parts);
            let last = f.len() - 1;
            let kept: Vec<f64> = (0..f.len())
                .filter(|i| i % parts as usize == 0 || *i == last)
                .map(|i| f.time(i))
                .collect();
            let coarse: Vec<f64> = g.times().collect();
            assert_eq!(kept.len(), coarse.len(), "{t_end} {dt} {parts}");
            for (a, b) in kept.iter().zip(&coarse) {
                assert!((a - b).abs() <= 1e-15 * t_end, "{a} vs {b}");
            }
        }
    }

    #[test]
    fn single_interval() {
        let g = OutputGrid::new(0.1, 0.1);
        assert_eq!(g.times().collect::<Vec<_>>(), vec![0.0, 0.1]);
    }
}
