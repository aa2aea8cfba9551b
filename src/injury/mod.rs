//! Injury criteria and the channel filters they are computed on.

pub mod body;
pub mod cfc;
pub mod hic;

use crate::history::{Sample, grid_10khz, resample_all};
use cfc::Cfc;
use hic::{G, HeadFigures};
use serde::Serialize;

pub use body::{Criterion, HIC15_LIMIT, HIC36_LIMIT, Nij};

/// The injury figures of one solver's run: the head's, the chest's, the
/// neck's, the head's excursion, each criterion against its FMVSS 208 limit,
/// and the head's contact with the panels.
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
    /// Every criterion of [`fmvss208`](Self::fmvss208) within its limit.
    pub within_fmvss208: bool,
    /// HIC15's window overlaps a contact interval: the figure is the
    /// panel's. `false` where the window lies outside every contact (before
    /// it: the head's whip on its neck spring, not the panel).
    pub hic15_during_contact: bool,
    /// HIC36's window overlaps a contact interval (as for HIC15).
    pub hic36_during_contact: bool,
    /// The chest's (the torso CG's) cumulative 3 ms acceleration \[g\]: each
    /// axis resampled to 10 kHz and CFC 180-filtered, then the resultant.
    pub chest_a3ms_g: f64,
    /// The peak of that filtered resultant \[g\].
    pub chest_peak_g: f64,
    /// The neck's largest axial tension \[N\] (CFC 600; 0 when never in
    /// tension).
    pub neck_tension_max_n: f64,
    /// The neck's largest axial compression, as a magnitude \[N\] (CFC 600;
    /// 0 when never compressed).
    pub neck_compression_max_n: f64,
    /// The neck's largest flexion moment \[N·m\] (CFC 600; 0 when never
    /// flexed).
    pub neck_moment_flexion_max_n_m: f64,
    /// The neck's largest extension moment, as a magnitude \[N·m\] (CFC 600).
    pub neck_moment_extension_max_n_m: f64,
    /// Nij: the largest over the run of the axial force and the moment
    /// (CFC 600) each over the FMVSS 208 intercept of its sign.
    pub nij: f64,
    /// When Nij is largest \[s\].
    pub nij_t_s: f64,
    /// Nij's mode there: `NTF`, `NTE`, `NCF` or `NCE`.
    pub nij_mode: &'static str,
    /// The intercepts Nij is normalized by (the mid-size male's).
    pub nij_intercepts: body::NijIntercepts,
    /// The head CG's largest forward displacement relative to the car \[m\],
    /// at the samples.
    pub head_excursion_max_m: f64,
    /// Each criterion against its FMVSS 208 limit: HIC15, HIC36, chest
    /// a3ms, neck tension, neck compression, Nij. The model occupant's
    /// figures against the standard's limits; nothing here is the solvers'
    /// agreement.
    pub fmvss208: Vec<Criterion>,
    /// The criteria of [`fmvss208`](Self::fmvss208) beyond their limits,
    /// separated by `;`, or `none` (runs.csv's `fmvss208_exceeded`; not
    /// serialized: the table says it).
    #[serde(skip)]
    pub fmvss208_exceeded: String,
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

/// The most samples [`InjuryAccumulator::with_capacity`] allocates for
/// before the first push (a second of samples at 10 kHz, 8 columns of
/// 80 KB).
pub const PRESIZED_SAMPLES: usize = 10_001;

/// Collects what the injury figures need while the samples stream by: the
/// head's and the chest's acceleration axes, the neck's axial force and
/// moment (a few numbers a sample), the excursion's peak and the contact
/// peaks.
#[derive(Clone, Debug, Default)]
pub struct InjuryAccumulator {
    times: Vec<f64>,
    ax_g: Vec<f64>,
    ay_g: Vec<f64>,
    chest_ax_g: Vec<f64>,
    chest_ay_g: Vec<f64>,
    neck_axial_n: Vec<f64>,
    neck_shear_n: Vec<f64>,
    neck_moment_n_m: Vec<f64>,
    max_excursion_m: f64,
    peak_force_n: f64,
    max_penetration_m: f64,
    /// Per panel (with two or more): (peak force, largest penetration).
    panel_peaks: Vec<(f64, f64)>,
}

impl InjuryAccumulator {
    /// An accumulator for about `samples` samples, its columns allocated
    /// once (at most [`PRESIZED_SAMPLES`]; beyond, they grow as pushed), not
    /// by doubling as they fill: a sweep run's growth chains were most of
    /// its allocations.
    pub fn with_capacity(samples: usize) -> InjuryAccumulator {
        let column = || Vec::with_capacity(samples.min(PRESIZED_SAMPLES));
        InjuryAccumulator {
            times: column(),
            ax_g: column(),
            ay_g: column(),
            chest_ax_g: column(),
            chest_ay_g: column(),
            neck_axial_n: column(),
            neck_shear_n: column(),
            neck_moment_n_m: column(),
            ..InjuryAccumulator::default()
        }
    }

    /// Takes the next sample, in time order: its time, the head's and the
    /// chest's acceleration axes (in g), the neck's loads, the excursion,
    /// and the contact force and penetration.
    pub fn push(&mut self, s: &Sample) {
        self.times.push(s.t_s);
        self.ax_g.push(s.head_accel_m_per_s2[0] / G);
        self.ay_g.push(s.head_accel_m_per_s2[1] / G);
        self.chest_ax_g.push(s.chest_accel_m_per_s2[0] / G);
        self.chest_ay_g.push(s.chest_accel_m_per_s2[1] / G);
        let [axial, shear] = s.neck_axial_shear_n;
        self.neck_axial_n.push(axial);
        self.neck_shear_n.push(shear);
        self.neck_moment_n_m.push(s.neck_moment_n_m);
        if self.times.len() == 1 || s.head_excursion_x_m > self.max_excursion_m {
            self.max_excursion_m = s.head_excursion_x_m;
        }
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
        let loads = self.filtered_body();
        let chest = loads.chest_resultant_g();
        let chest_a3ms_g = hic::a3ms_cumulative(1e-4, &chest);
        let nij = body::nij(
            &loads.neck_axial_n,
            &loads.neck_moment_n_m,
            &body::NIJ_INTERCEPTS_MID_MALE,
        );
        let largest = |v: &[f64], sign: f64| v.iter().fold(0.0f64, |m, x| m.max(sign * x));
        let neck_tension_max_n = largest(&loads.neck_axial_n, 1.0);
        let neck_compression_max_n = largest(&loads.neck_axial_n, -1.0);
        let fmvss208 = vec![
            Criterion::new(body::CRITERIA[0], head.hic15, HIC15_LIMIT, ""),
            Criterion::new(body::CRITERIA[1], head.hic36, HIC36_LIMIT, ""),
            Criterion::new(
                body::CRITERIA[2],
                chest_a3ms_g,
                body::CHEST_A3MS_LIMIT_G,
                "g",
            ),
            Criterion::new(
                body::CRITERIA[3],
                neck_tension_max_n,
                body::NECK_TENSION_LIMIT_N,
                "N",
            ),
            Criterion::new(
                body::CRITERIA[4],
                neck_compression_max_n,
                body::NECK_COMPRESSION_LIMIT_N,
                "N",
            ),
            Criterion::new(body::CRITERIA[5], nij.value, body::NIJ_LIMIT, ""),
        ];
        // folded from +0 (an empty f64 sum is −0, printed "-0.000")
        let contact_duration_s = duration(&contacts);
        let during = |w1: f64, w2: f64| window_overlaps_contact(w1, w2, &contacts, t1);
        let exceeded: Vec<&str> = fmvss208
            .iter()
            .filter(|c| !c.within_limit)
            .map(|c| c.criterion)
            .collect();
        Some(InjuryFigures {
            within_fmvss208: exceeded.is_empty(),
            fmvss208_exceeded: if exceeded.is_empty() {
                "none".to_owned()
            } else {
                exceeded.join(";")
            },
            hic15_during_contact: during(head.hic15_t1_s, head.hic15_t2_s),
            hic36_during_contact: during(head.hic36_t1_s, head.hic36_t2_s),
            head,
            a3ms_definition: "cumulative: the highest level exceeded for a total of 3 ms (FMVSS 208, Euro NCAP)",
            hic15_limit: HIC15_LIMIT,
            hic36_limit: HIC36_LIMIT,
            chest_a3ms_g,
            chest_peak_g: hic::peak(&chest).max(0.0),
            neck_tension_max_n,
            neck_compression_max_n,
            neck_moment_flexion_max_n_m: largest(&loads.neck_moment_n_m, 1.0),
            neck_moment_extension_max_n_m: largest(&loads.neck_moment_n_m, -1.0),
            nij: nij.value,
            nij_t_s: loads.times.get(nij.index).copied().unwrap_or(t0),
            nij_mode: nij.mode,
            nij_intercepts: body::NIJ_INTERCEPTS_MID_MALE,
            head_excursion_max_m: self.max_excursion_m,
            fmvss208,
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

    /// The 10 kHz grid the figures are computed on, `None` for a run
    /// shorter than 1 ms.
    fn grid(&self) -> Option<Vec<f64>> {
        let (Some(&t0), Some(&t1)) = (self.times.first(), self.times.last()) else {
            return None;
        };
        let grid = grid_10khz(t0, t1);
        (grid.len() >= 10).then_some(grid)
    }

    /// Channels resampled to the 10 kHz grid and filtered (side by side:
    /// [`cfc::Coefficients::filter_many`]).
    fn filter<const N: usize>(
        &self,
        cfc: Cfc,
        grid: &[f64],
        channels: [&[f64]; N],
    ) -> [Vec<f64>; N] {
        let resampled = resample_all(&self.times, channels, grid);
        cfc::Coefficients::new(cfc, 1e-4).filter_many(resampled.each_ref().map(Vec::as_slice))
    }

    /// The axes resampled to 10 kHz and CFC 1000-filtered, from which
    /// [`filtered_resultant`](Self::filtered_resultant) is computed (and
    /// the ISO-MME export's `…ACXA`, `…ACZA`, `…ACRA`); empty for a run
    /// shorter than 1 ms.
    pub fn filtered_axes(&self) -> FilteredHead {
        let Some(grid) = self.grid() else {
            return FilteredHead::default();
        };
        let [ax_g, ay_g] = self.filter(Cfc::Cfc1000, &grid, [&self.ax_g, &self.ay_g]);
        FilteredHead {
            ax_g,
            ay_g,
            times: grid,
        }
    }

    /// The chest's axes (CFC 180) and the neck's loads (CFC 600) on the
    /// 10 kHz grid, as the criteria read them (and the ISO-MME export's
    /// `…C` and `…B` channels); empty for a run shorter than 1 ms.
    pub fn filtered_body(&self) -> FilteredBody {
        let Some(grid) = self.grid() else {
            return FilteredBody::default();
        };
        let [chest_ax_g, chest_ay_g] =
            self.filter(Cfc::Cfc180, &grid, [&self.chest_ax_g, &self.chest_ay_g]);
        let [neck_axial_n, neck_shear_n, neck_moment_n_m] = self.filter(
            Cfc::Cfc600,
            &grid,
            [
                &self.neck_axial_n,
                &self.neck_shear_n,
                &self.neck_moment_n_m,
            ],
        );
        FilteredBody {
            chest_ax_g,
            chest_ay_g,
            neck_axial_n,
            neck_shear_n,
            neck_moment_n_m,
            times: grid,
        }
    }
}

/// The chest's and the neck's channels on the 10 kHz grid, filtered as the
/// criteria ask: the chest's axes CFC 180 (in g, model axes), the neck's
/// axial and shear force and moment CFC 600.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FilteredBody {
    /// The 10 kHz grid's times \[s\].
    pub times: Vec<f64>,
    /// The chest's acceleration along x \[g\], CFC 180.
    pub chest_ax_g: Vec<f64>,
    /// The chest's acceleration along y \[g\], CFC 180.
    pub chest_ay_g: Vec<f64>,
    /// The neck's axial force, tension positive \[N\], CFC 600.
    pub neck_axial_n: Vec<f64>,
    /// The neck's shear force \[N\], CFC 600.
    pub neck_shear_n: Vec<f64>,
    /// The neck's moment, flexion positive \[N·m\], CFC 600.
    pub neck_moment_n_m: Vec<f64>,
}

impl FilteredBody {
    /// The resultant of the filtered chest axes \[g\], per sample.
    pub fn chest_resultant_g(&self) -> Vec<f64> {
        self.chest_ax_g
            .iter()
            .zip(&self.chest_ay_g)
            .map(|(x, y)| x.hypot(*y))
            .collect()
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
