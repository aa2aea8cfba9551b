//! Injury criteria and the channel filters they are computed on.

pub mod cfc;
pub mod hic;

use crate::history::{Sample, grid_10khz, resample};
use cfc::Cfc;
use hic::{G, HeadFigures};
use serde::Serialize;

/// FMVSS 208 head limits.
pub const HIC15_LIMIT: f64 = 700.0;
/// The FMVSS 208 limit on HIC36.
pub const HIC36_LIMIT: f64 = 1000.0;

/// The head-impact figures of one solver's run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct InjuryFigures {
    /// HIC15, HIC36 (exact over all sub-windows), the cumulative 3 ms
    /// acceleration and the peak, on the resultant of the head-centre
    /// acceleration's axes, each resampled to 10 kHz and CFC 1000-filtered
    /// first.
    #[serde(flatten)]
    pub head: HeadFigures,
    /// How `a3ms_g` is defined (the cumulative 3 ms clip), in words.
    pub a3ms_definition: &'static str,
    /// The FMVSS 208 limit HIC15 is judged against.
    pub hic15_limit: f64,
    /// The FMVSS 208 limit HIC36 is judged against.
    pub hic36_limit: f64,
    /// Both HICs within the FMVSS 208 limits.
    pub within_fmvss208: bool,
    /// HIC15's window overlaps a contact interval: the figure is the
    /// panel's. `false` where the window lies outside every contact (before
    /// it: the head's whip on its neck spring, not the panel).
    pub hic15_during_contact: bool,
    /// HIC36's window overlaps a contact interval (as for HIC15).
    pub hic36_during_contact: bool,
    /// The largest magnitude of the total contact force on the head \[N\].
    pub peak_contact_force_n: f64,
    /// The head's largest penetration into a panel \[m\].
    pub max_penetration_m: f64,
    /// Total time in contact under the law \[s\].
    pub contact_duration_s: f64,
    /// (onset, release) of every contact; release `null` if still touching.
    pub contacts_s: Vec<(f64, Option<f64>)>,
    /// The contact with each panel, in the scenario's order: every panel
    /// the head penetrates pushes with its own law, so the figures above
    /// are of the total force and the largest penetration.
    pub panels: Vec<PanelFigures>,
    /// Substeps the solver took where a step was longer than the contact's
    /// stability limit (its stiffness, damping and friction's slip damping):
    /// RK4's and the engine's (both runs of a Richardson pair) split such a
    /// step into substeps the contact's force is stable over; 0 when every
    /// step was short enough, and for DOP853, which chooses its own steps.
    pub contact_substeps: u64,
}

/// (onset, release) of every contact; release `None` while touching.
pub type Contacts = Vec<(f64, Option<f64>)>;

/// Whether the window \[`w1`, `w2`\] (a HIC's) shares time with a contact
/// interval; a contact still on at the end lasts to `t_end`. An empty
/// window (a HIC of 0) overlaps nothing.
pub fn window_overlaps_contact(
    w1: f64,
    w2: f64,
    contacts: &[(f64, Option<f64>)],
    t_end: f64,
) -> bool {
    w2 > w1
        && contacts
            .iter()
            .any(|&(on, off)| on < w2 && off.unwrap_or(t_end) > w1)
}

/// One panel's contact figures.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PanelFigures {
    /// The panel's name (`[[panel]] name`).
    pub name: String,
    /// The largest magnitude of this panel's force on the head \[N\].
    pub peak_contact_force_n: f64,
    /// The head's largest penetration into this panel \[m\].
    pub max_penetration_m: f64,
    /// Total time in contact with this panel \[s\].
    pub contact_duration_s: f64,
    /// (onset, release) of every contact with it.
    pub contacts_s: Vec<(f64, Option<f64>)>,
}

/// Collects what the injury figures need while the samples stream by: the
/// head acceleration's axes (two numbers a sample) and the contact peaks.
#[derive(Clone, Debug, Default)]
pub struct InjuryAccumulator {
    times: Vec<f64>,
    ax_g: Vec<f64>,
    ay_g: Vec<f64>,
    peak_force_n: f64,
    max_penetration_m: f64,
    /// Per panel (with two or more): (peak force, largest penetration).
    panel_peaks: Vec<(f64, f64)>,
}

impl InjuryAccumulator {
    /// Takes the next sample, in time order: its time, the head acceleration's
    /// axes (in g) and the contact force and penetration.
    pub fn push(&mut self, s: &Sample) {
        self.times.push(s.t_s);
        self.ax_g.push(s.head_accel_m_per_s2[0] / G);
        self.ay_g.push(s.head_accel_m_per_s2[1] / G);
        self.peak_force_n = self.peak_force_n.max(s.contact_force_n);
        self.max_penetration_m = self.max_penetration_m.max(s.penetration_m);
    }

    /// Each panel's contact at the sample just pushed (with two or more
    /// panels; with one, the sample's own figures are the panel's).
    /// `panels`: per panel, (penetration \[m\], force magnitude \[N\]).
    pub fn push_panels(&mut self, panels: &[(f64, f64)]) {
        self.panel_peaks.resize(panels.len(), (0.0, 0.0));
        for (peak, c) in self.panel_peaks.iter_mut().zip(panels) {
            peak.0 = peak.0.max(c.1);
            peak.1 = peak.1.max(c.0);
        }
    }

    /// The figures, given the run's contact intervals (with any panel, and
    /// per panel with its name), and the substeps the contact took; `None`
    /// for a run shorter than 1 ms.
    pub fn figures(
        &self,
        contacts: Vec<(f64, Option<f64>)>,
        panels: Vec<(String, Contacts)>,
        contact_substeps: u64,
    ) -> Option<InjuryFigures> {
        let t1 = *self.times.last()?;
        let duration = |c: &[(f64, Option<f64>)]| {
            c.iter()
                .map(|(on, off)| off.unwrap_or(t1) - on)
                .fold(0.0, |a, d| a + d)
        };
        let single = panels.len() == 1;
        let panels = panels
            .into_iter()
            .enumerate()
            .map(|(i, (name, contacts_s))| {
                let (peak, depth) = if single {
                    (self.peak_force_n, self.max_penetration_m)
                } else {
                    self.panel_peaks.get(i).copied().unwrap_or((0.0, 0.0))
                };
                PanelFigures {
                    name,
                    peak_contact_force_n: peak,
                    max_penetration_m: depth,
                    contact_duration_s: duration(&contacts_s),
                    contacts_s,
                }
            })
            .collect();
        let filtered = self.filtered_resultant();
        let t0 = filtered.first()?.0;
        let resultant: Vec<f64> = filtered.iter().map(|p| p.1).collect();
        let head = HeadFigures::of(t0, 1e-4, &resultant);
        // folded from +0 (an empty f64 sum is −0, printed "-0.000")
        let contact_duration_s = duration(&contacts);
        let during = |w1: f64, w2: f64| window_overlaps_contact(w1, w2, &contacts, t1);
        Some(InjuryFigures {
            within_fmvss208: head.hic15 <= HIC15_LIMIT && head.hic36 <= HIC36_LIMIT,
            hic15_during_contact: during(head.hic15_t1_s, head.hic15_t2_s),
            hic36_during_contact: during(head.hic36_t1_s, head.hic36_t2_s),
            head,
            a3ms_definition: "cumulative: the highest level exceeded for a total of 3 ms (FMVSS 208, Euro NCAP)",
            hic15_limit: HIC15_LIMIT,
            hic36_limit: HIC36_LIMIT,
            peak_contact_force_n: self.peak_force_n,
            max_penetration_m: self.max_penetration_m,
            contact_duration_s,
            contacts_s: contacts,
            panels,
            contact_substeps,
        })
    }

    /// The resultant of the axes resampled to 10 kHz and CFC 1000-filtered,
    /// as (t, a \[g\]); empty for a run shorter than 1 ms.
    pub fn filtered_resultant(&self) -> Vec<(f64, f64)> {
        let f = self.filtered_axes();
        f.times
            .into_iter()
            .zip(f.ax_g.iter().zip(&f.ay_g).map(|(x, y)| x.hypot(*y)))
            .collect()
    }

    /// The axes resampled to 10 kHz and CFC 1000-filtered, from which
    /// [`filtered_resultant`](Self::filtered_resultant) is computed (and
    /// the ISO-MME export's `…ACXA`, `…ACZA`, `…ACRA`); empty for a run
    /// shorter than 1 ms.
    pub fn filtered_axes(&self) -> FilteredHead {
        let (Some(&t0), Some(&t1)) = (self.times.first(), self.times.last()) else {
            return FilteredHead::default();
        };
        let grid = grid_10khz(t0, t1);
        if grid.len() < 10 {
            return FilteredHead::default();
        }
        let axis = |a: &[f64]| cfc::filter(Cfc::Cfc1000, 1e-4, &resample(&self.times, a, &grid));
        FilteredHead {
            ax_g: axis(&self.ax_g),
            ay_g: axis(&self.ay_g),
            times: grid,
        }
    }
}

/// The head-centre acceleration's axes on the 10 kHz grid, CFC
/// 1000-filtered, in g (model axes: x forward, y up).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FilteredHead {
    /// The 10 kHz grid's times \[s\].
    pub times: Vec<f64>,
    /// The filtered acceleration along x \[g\].
    pub ax_g: Vec<f64>,
    /// The filtered acceleration along y \[g\].
    pub ay_g: Vec<f64>,
}

impl FilteredHead {
    /// The resultant \[g\], per sample.
    pub fn resultant_g(&self) -> Vec<f64> {
        self.ax_g
            .iter()
            .zip(&self.ay_g)
            .map(|(x, y)| x.hypot(*y))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::window_overlaps_contact;

    /// The overlap of a HIC window with the contact intervals, against
    /// cases worked by hand.
    #[test]
    fn regress_a_hic_window_is_during_contact_only_where_it_shares_time_with_one() {
        let c = [(0.060, Some(0.070)), (0.090, None)];
        // inside, straddling the onset, straddling the release
        assert!(window_overlaps_contact(0.062, 0.068, &c, 0.1));
        assert!(window_overlaps_contact(0.050, 0.061, &c, 0.1));
        assert!(window_overlaps_contact(0.069, 0.080, &c, 0.1));
        // before, between, touching an end only
        assert!(!window_overlaps_contact(0.040, 0.055, &c, 0.1));
        assert!(!window_overlaps_contact(0.071, 0.089, &c, 0.1));
        assert!(!window_overlaps_contact(0.050, 0.060, &c, 0.1));
        // a contact still on at the end lasts to the end
        assert!(window_overlaps_contact(0.095, 0.099, &c, 0.1));
        // no contact, and an empty window (a HIC of 0)
        assert!(!window_overlaps_contact(0.062, 0.068, &[], 0.1));
        assert!(!window_overlaps_contact(0.065, 0.065, &c, 0.1));
    }
}
