//! Key figures of one solver's run, accumulated while the samples stream by
//! (no history is held in memory). Peaks between samples are refined by the
//! cubic Hermite through the channel and its sampled derivative, or by a
//! parabola where no derivative is sampled (v_cg3_rel).

use super::interp::{Hermite, parabolic_peak};
use super::{HistorySink, Sample};
use crate::output::OutputError;
use serde::Serialize;

/// The figures the CLI prints and `summary.json` holds per solver.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct KeyFigures {
    pub max_x1_m: f64,
    pub t_max_x1_s: f64,
    /// First time v1 changes sign (the car stops); `null` when it never does.
    pub t_v1_zero_s: Option<f64>,
    pub theta2_end_rad: f64,
    pub theta3_end_rad: f64,
    pub max_v_cg3_rel_m_per_s: f64,
    pub t_max_v_cg3_rel_s: f64,
    pub energy_initial_j: f64,
    pub energy_end_j: f64,
    /// E(t_end) − E(0).
    pub energy_change_j: f64,
    /// max over the run of |E(t) − W(t) − E(0)| / |E(0)|, W the work of a
    /// prescribed pulse (0 without one).
    pub energy_drift_rel: f64,
    pub t_end_s: f64,
    pub rows: u64,
}

/// A running maximum that keeps its neighbours for refinement.
#[derive(Default)]
struct Peak {
    before: Option<Sample>,
    best: Option<Sample>,
    after: Option<Sample>,
}

impl Peak {
    fn offer(&mut self, previous: Option<&Sample>, s: &Sample, value: impl Fn(&Sample) -> f64) {
        match &self.best {
            Some(b) if value(s) <= value(b) => {
                if self.after.is_none() {
                    self.after = Some(*s);
                }
            }
            _ => {
                self.before = previous.copied();
                self.best = Some(*s);
                self.after = None;
            }
        }
    }
}

/// Accumulates [`KeyFigures`] from a stream of samples.
#[derive(Default)]
pub struct FigureAccumulator {
    first: Option<Sample>,
    last: Option<Sample>,
    rows: u64,
    x1: Peak,
    v_cg3: Peak,
    t_v1_zero_s: Option<f64>,
    max_energy_dev_j: f64,
}

/// Time resolution of refined crossings.
const ROOT_TOL_S: f64 = 1e-12;

fn x1_segment(a: &Sample, b: &Sample) -> Hermite {
    Hermite {
        t0: a.t_s,
        t1: b.t_s,
        y0: a.state.x1_m,
        y1: b.state.x1_m,
        d0: a.state.v1_m_per_s,
        d1: b.state.v1_m_per_s,
    }
}

fn v1_segment(a: &Sample, b: &Sample) -> Hermite {
    Hermite {
        t0: a.t_s,
        t1: b.t_s,
        y0: a.state.v1_m_per_s,
        y1: b.state.v1_m_per_s,
        d0: a.accelerations.a1_m_per_s2,
        d1: b.accelerations.a1_m_per_s2,
    }
}

impl FigureAccumulator {
    pub fn new() -> Self {
        Self::default()
    }

    pub fn push(&mut self, s: &Sample) {
        let first = *self.first.get_or_insert(*s);
        if let Some(prev) = &self.last
            && self.t_v1_zero_s.is_none()
        {
            let v0 = first.state.v1_m_per_s;
            let (a, b) = (prev.state.v1_m_per_s, s.state.v1_m_per_s);
            if v0 != 0.0 && a.signum() == v0.signum() && (b == 0.0 || b.signum() != v0.signum()) {
                self.t_v1_zero_s = v1_segment(prev, s).root(ROOT_TOL_S);
            }
        }
        let previous = self.last;
        self.x1.offer(previous.as_ref(), s, |s| s.state.x1_m);
        self.v_cg3
            .offer(previous.as_ref(), s, |s| s.v_cg3_rel_m_per_s);
        self.max_energy_dev_j = self
            .max_energy_dev_j
            // under a pulse, the departure from the balance with the work
            // the prescribed motion did (0 otherwise)
            .max((s.energy_j - s.pulse_work_j - first.energy_j).abs());
        self.last = Some(*s);
        self.rows += 1;
    }

    /// The figures; `None` before any sample.
    pub fn figures(&self) -> Option<KeyFigures> {
        let (first, last) = (self.first?, self.last?);
        let (t_max_x1_s, max_x1_m) = refine_hermite(&self.x1, x1_segment);
        let (t_max_v_cg3_rel_s, max_v_cg3_rel_m_per_s) = refine_parabola(&self.v_cg3);
        let e0 = first.energy_j;
        Some(KeyFigures {
            max_x1_m,
            t_max_x1_s,
            t_v1_zero_s: self.t_v1_zero_s,
            theta2_end_rad: last.state.theta2_rad,
            theta3_end_rad: last.state.theta3_rad,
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
            t_end_s: last.t_s,
            rows: self.rows,
        })
    }
}

fn refine_hermite(peak: &Peak, segment: fn(&Sample, &Sample) -> Hermite) -> (f64, f64) {
    let best = peak.best.expect("a peak exists once a sample was pushed");
    let mut result = (best.t_s, segment(&best, &best).y0);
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
        (Some(b), Some(a)) => parabolic_peak(
            [b.t_s, best.t_s, a.t_s],
            [
                b.v_cg3_rel_m_per_s,
                best.v_cg3_rel_m_per_s,
                a.v_cg3_rel_m_per_s,
            ],
        ),
        _ => (best.t_s, best.v_cg3_rel_m_per_s),
    }
}

impl HistorySink for FigureAccumulator {
    fn record(&mut self, sample: &Sample) -> Result<(), OutputError> {
        self.push(sample);
        Ok(())
    }
}
