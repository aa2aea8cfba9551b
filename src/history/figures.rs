//! Key figures of one solver's run, accumulated while the samples stream by
//! (no history is held in memory). Peaks between samples are refined by the
//! cubic Hermite through the channel and its sampled derivative, or by a
//! parabola where no derivative is sampled (v_cg3_rel).

use super::OutputError;
use super::interp::{Hermite, parabolic_peak};
use super::{HistorySink, Sample};
use serde::Serialize;

/// The figures the CLI prints and `summary.json` holds per solver.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct KeyFigures {
    /// The largest x1, body 1's displacement (the crush) \[m\].
    pub max_x1_m: f64,
    /// When x1 is largest \[s\].
    pub t_max_x1_s: f64,
    /// First time v1 changes sign (the car stops); `null` when it never does.
    pub t_v1_zero_s: Option<f64>,
    /// θ2 at the run's last sample \[rad\].
    pub theta2_end_rad: f64,
    /// θ3 at the run's last sample \[rad\].
    pub theta3_end_rad: f64,
    /// The largest speed of CG3 relative to body 1 (paper eq. 25) \[m/s\].
    pub max_v_cg3_rel_m_per_s: f64,
    /// When that speed is largest \[s\].
    pub t_max_v_cg3_rel_s: f64,
    /// E(0), the total energy T + V at the first sample \[J\].
    pub energy_initial_j: f64,
    /// E(t_end), the total energy at the last sample \[J\].
    pub energy_end_j: f64,
    /// E(t_end) − E(0).
    pub energy_change_j: f64,
    /// max over the run of |E(t) + D(t) − W(t) − E(0)| / |E(0)|, D what
    /// the dampers dissipated and W the work of a prescribed pulse (each 0
    /// without).
    pub energy_drift_rel: f64,
    /// D(t_end), the energy the dampers dissipated over the run; absent
    /// (not serialized) when they dissipated none (no damper set).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub energy_damped_j: Option<f64>,
    /// The time of the last sample \[s\].
    pub t_end_s: f64,
    /// The number of samples (rows of the history).
    pub rows: u64,
}

/// What the figures keep of a sample: a channel, with its time and its
/// sampled derivative (0 where none is sampled). A few numbers, not the
/// whole sample: the accumulator copies one at every push.
#[derive(Clone, Copy, Debug, Default)]
struct Knot {
    t: f64,
    y: f64,
    d: f64,
}

fn segment(a: &Knot, b: &Knot) -> Hermite {
    Hermite {
        t0: a.t,
        t1: b.t,
        y0: a.y,
        y1: b.y,
        d0: a.d,
        d1: b.d,
    }
}

/// A running maximum that keeps its neighbours for refinement.
#[derive(Default)]
struct Peak {
    before: Option<Knot>,
    best: Option<Knot>,
    after: Option<Knot>,
}

impl Peak {
    fn offer(&mut self, previous: Option<Knot>, k: Knot) {
        match &self.best {
            Some(b) if k.y <= b.y => {
                if self.after.is_none() {
                    self.after = Some(k);
                }
            }
            _ => {
                self.before = previous;
                self.best = Some(k);
                self.after = None;
            }
        }
    }
}

/// What the accumulator keeps of the latest sample.
#[derive(Clone, Copy, Debug)]
struct Latest {
    x1: Knot,
    v1: Knot,
    v_cg3: Knot,
    theta2_rad: f64,
    theta3_rad: f64,
    energy_j: f64,
}

impl Latest {
    fn of(s: &Sample) -> Latest {
        let knot = |y, d| Knot { t: s.t_s, y, d };
        Latest {
            x1: knot(s.state.x1_m, s.state.v1_m_per_s),
            v1: knot(s.state.v1_m_per_s, s.accelerations.a1_m_per_s2),
            v_cg3: knot(s.v_cg3_rel_m_per_s, 0.0),
            theta2_rad: s.state.theta2_rad,
            theta3_rad: s.state.theta3_rad,
            energy_j: s.energy_j,
        }
    }
}

/// Accumulates [`KeyFigures`] from a stream of samples.
#[derive(Default)]
pub struct FigureAccumulator {
    /// v1 and E at the first sample.
    first: Option<(f64, f64)>,
    last: Option<Latest>,
    rows: u64,
    x1: Peak,
    v_cg3: Peak,
    t_v1_zero_s: Option<f64>,
    max_energy_dev_j: f64,
    /// D at the latest sample.
    damped_j: f64,
}

/// Time resolution of refined crossings.
const ROOT_TOL_S: f64 = 1e-12;

impl FigureAccumulator {
    /// An accumulator with no sample pushed yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Takes the next sample, in time order.
    pub fn push(&mut self, s: &Sample) {
        let (v0, e0) = *self.first.get_or_insert((s.state.v1_m_per_s, s.energy_j));
        let latest = Latest::of(s);
        if let Some(prev) = &self.last
            && self.t_v1_zero_s.is_none()
        {
            let (a, b) = (prev.v1.y, latest.v1.y);
            if v0 != 0.0 && a.signum() == v0.signum() && (b == 0.0 || b.signum() != v0.signum()) {
                self.t_v1_zero_s = segment(&prev.v1, &latest.v1).root(ROOT_TOL_S);
            }
        }
        let previous = self.last;
        self.x1.offer(previous.map(|p| p.x1), latest.x1);
        self.v_cg3.offer(previous.map(|p| p.v_cg3), latest.v_cg3);
        self.max_energy_dev_j = self
            .max_energy_dev_j
            // the departure from the balance E + D − W: the dampers'
            // dissipation and, under a pulse, the prescribed motion's work
            // (each 0 when absent)
            .max((s.energy_balance_j() - e0).abs());
        self.damped_j = s.damped_j;
        self.last = Some(latest);
        self.rows += 1;
    }

    /// The figures; `None` before any sample.
    pub fn figures(&self) -> Option<KeyFigures> {
        let ((_, e0), last) = (self.first?, self.last?);
        let (t_max_x1_s, max_x1_m) = refine_hermite(&self.x1);
        let (t_max_v_cg3_rel_s, max_v_cg3_rel_m_per_s) = refine_parabola(&self.v_cg3);
        Some(KeyFigures {
            max_x1_m,
            t_max_x1_s,
            t_v1_zero_s: self.t_v1_zero_s,
            theta2_end_rad: last.theta2_rad,
            theta3_end_rad: last.theta3_rad,
            max_v_cg3_rel_m_per_s,
            t_max_v_cg3_rel_s,
            energy_initial_j: e0,
            energy_end_j: last.energy_j,
            energy_change_j: last.energy_j - e0,
            energy_drift_rel: if e0 != 0.0 {
                self.max_energy_dev_j / e0.abs()
            } else {
                self.max_energy_dev_j
            },
            energy_damped_j: (self.damped_j != 0.0).then_some(self.damped_j),
            t_end_s: last.x1.t,
            rows: self.rows,
        })
    }
}

fn refine_hermite(peak: &Peak) -> (f64, f64) {
    let best = peak.best.expect("a peak exists once a sample was pushed");
    let mut result = (best.t, best.y);
    for seg in [
        peak.before.map(|b| segment(&b, &best)),
        peak.after.map(|a| segment(&best, &a)),
    ]
    .into_iter()
    .flatten()
    {
        let (t, y) = seg.max();
        if y > result.1 {
            result = (t, y);
        }
    }
    result
}

fn refine_parabola(peak: &Peak) -> (f64, f64) {
    let best = peak.best.expect("a peak exists once a sample was pushed");
    match (peak.before, peak.after) {
        (Some(b), Some(a)) => parabolic_peak([b.t, best.t, a.t], [b.y, best.y, a.y]),
        _ => (best.t, best.y),
    }
}

impl HistorySink for FigureAccumulator {
    fn record(&mut self, sample: &Sample) -> Result<(), OutputError> {
        self.push(sample);
        Ok(())
    }
}
