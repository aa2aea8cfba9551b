//! The physics a run must not break, judged on every sample of every
//! solver: no channel may be non-finite, and the occupant, a passive system
//! (springs, a contact law that only ever stores or dissipates, gravity),
//! may not gain energy. T + V can only fall, by the contact damper's, the
//! unloading branch's and friction's work, or stay within the integrator's
//! error; a solver whose energy rises above its lowest value so far by more
//! than the bound below has failed, and the run stops with an error that
//! names the solver, when the rise started and the step to change.
//!
//! Under a crash pulse body 1's motion is prescribed and does work on the
//! occupant (through the hip and the panel): the same rule then applies to
//! the balance T + V − W, W the work of the prescribed motion so far, which
//! each solver integrates along its own trajectory (RK4 as a seventh state,
//! the engine step by step).
//!
//! The dampers (`front_damping_n_s_per_m`, `hip_damping_n_m_s_per_rad`,
//! `neck_damping_n_m_s_per_rad`) dissipate D = ∫ (c01·v1² + c12·ω2² +
//! c23·(ω3 − ω2)²) dt ≥ 0, which each solver integrates too (the analytic
//! one as an eighth state, at its own order; the engine from its joints'
//! rates at each step's ends): the balance judged is E + D − W, which
//! neither rises nor, where nothing else dissipates, falls. D is a quadrature
//! of a power ≥ 0 (the engine's extrapolated with its Richardson pair); a D
//! that is not finite is an error (`damped_j`).
//!
//! The guard tells a broken result (energy created: an instability, a force
//! applied wrongly) from an inaccurate one, which the comparison's
//! tolerances judge. Its bound is the solver's own error scale, relative to
//! the energy scale S = T + |V| at t = 0 (each potential term counted by its
//! size, so a zero total does not make it vanish):
//! - analytic (RK4, fourth order, contact events located): 1e-6·S plus
//!   0.1 % of E_c, the largest elastic energy the contact law has held so
//!   far. The largest rise measured on the repository's scenarios is
//!   1e-10·S (through the stiff panel's impact); across a sweep of
//!   `paper_impact` (panel moved 5 cm closer, a 5.5 kg head) RK4 at 1e-4 s
//!   gained 0.16 J through the impact, 1.3e-6·S but 1.7e-4 of its 979 J
//!   E_c, and converged at 5e-5 s: an impact's error scales with the energy
//!   it exchanges, not with the car's.
//! - engine (first order in its step dt): 10 s⁻¹·dt·S + 1 % of E_c, where
//!   E_c is the largest elastic energy the contact law has held so far. The
//!   first term covers the springs (the paper run loses 22 J at 1e-5 s and
//!   never gains); the second the explicit contact force, whose energy
//!   error over an impact is of the order of ω_c·dt·E_c (ω_c the contact's
//!   frequency): a result that created more than 1 % of the energy the
//!   impact exchanged is not an impact result. Measured at the default step
//!   on the repository's scenarios: largest rise 2.1 J (stiff panel)
//!   against a bound of 12 J; a 1e9 N/m panel creates 136 J at 1e-5 s
//!   (refused), 29 J at 2.5e-6 s, and shrinks with the step.
//!
//! Once the engine stops its Richardson extrapolation (its pair parted, see
//! [`RICHARDSON_SPREAD_RAD`]) and goes on with its run at dt/2 alone, that
//! run is judged as one run at dt/2 from t = 0: the engine bound at dt/2,
//! the springs' allowance at its substep, against its own lowest and
//! highest energy (`Guarded::judge_alone`).
//!
//! An explicit contact step beyond its stability limit is refused before the
//! run (`limits`).

use super::{RichardsonStop, SolveError, Solver, SolverKind, StepAdvice};
use crate::history::Sample;
use crate::model::Model;
use crate::model::contact::ContactEvent;

/// How far apart the angles of the engine's Richardson pair (the runs at dt
/// and dt/2) may be for their combination 2·y(dt/2) − y(dt) to be a
/// motion: their difference is the fine run's first-order error, which the
/// combination removes, leaving a second order of about spread²/(1 rad)
/// (the 1 rad scale of the equations' trigonometric terms). At 0.1 rad that
/// residual is a tenth of the spread: the combination is still ten times
/// closer to the motion than the fine run, and beyond it the gain is gone
/// within a few hundredths of a second. Measured on the paper's scenario
/// run on to 2 s (dt = 1e-4 s; the double pendulum amplifies any difference,
/// by e about every 0.1 s), against the analytic solver, largest errors
/// of θ2, θ3 so far: when the spread first passed 0.05 rad (0.769 s) the
/// combination was off by 5.9e-4 rad and the fine run by 5.1e-2; at 0.1 rad
/// (1.155 s) 1.2e-2 and 0.10; at 1.25 s (0.29 rad) 7.8e-2 and 0.30; at
/// 1.30 s (0.40 rad) 0.12 and 0.40, and the combination's energy had risen
/// past its bound (1.29 s). Past this spread the engine stops extrapolating
/// and goes on with the fine run alone ([`super::engine::EngineSolver`]).
/// On the repository's scenarios at their default steps the pair stays
/// within 2.6e-3 rad (stiff_panel; the others within 8e-4).
pub const RICHARDSON_SPREAD_RAD: f64 = 0.1;

/// The analytic solver's energy bound, relative to S.
pub const ANALYTIC_ENERGY_RISE_REL: f64 = 1e-6;
/// The engine's energy bound per second of step, relative to S \[1/s\].
pub const ENGINE_ENERGY_RISE_REL_PER_S: f64 = 10.0;
/// The share of the contact's largest elastic energy the engine's explicit
/// contact force may add.
pub const ENGINE_CONTACT_ENERGY_SHARE: f64 = 0.01;
/// The share RK4 may add through an impact.
pub const ANALYTIC_CONTACT_ENERGY_SHARE: f64 = 1e-3;

/// A solver whose samples are checked as they come.
pub struct Guarded<'m> {
    inner: Box<dyn Solver + 'm>,
    model: &'m Model,
    step: StepAdvice,
    /// The bound without the contact's term \[J\].
    base_bound_j: f64,
    /// The contact's term of the bound so far \[J\].
    contact_bound_j: f64,
    /// The lowest energy so far, and when.
    lowest: Option<(f64, f64)>,
    /// The highest energy so far, and when.
    highest: Option<(f64, f64)>,
    /// Whether a loss is judged too: nothing in the model dissipates.
    conservative: bool,
    /// The loss the solver's error may add per second, beyond the bound
    /// \[J/s\] (the engine's implicit springs; see [`engine_loss_rate_j_per_s`]).
    loss_rate_j_per_s: f64,
    scale_j: f64,
    /// Whether the engine has stopped extrapolating and is judged as its
    /// fine run alone ([`Guarded::judge_alone`]).
    alone: bool,
}

/// Rapier's joint springs are implicit: a mode of frequency ω loses its
/// energy like exp(−ω²·h·t) at the substep h (measured: the paper's front
/// spring, ω²h = 0.0185 s⁻¹ at h = 2.5e-5 s, loses 0.0185·S per second).
/// The engine's loss bound allows this rate, twice over, for the stiffest
/// mode ω_max: 2·ω_max²·h·S per second, on top of its rise bound.
pub const ENGINE_LOSS_RATE_MARGIN: f64 = 2.0;

/// The engine's allowance for its springs' loss \[J/s\]: see
/// [`ENGINE_LOSS_RATE_MARGIN`]; `h` the coarse run's substep.
pub fn engine_loss_rate_j_per_s(omega_max_rad_per_s: f64, h_s: f64, scale_j: f64) -> f64 {
    ENGINE_LOSS_RATE_MARGIN * omega_max_rad_per_s * omega_max_rad_per_s * h_s * scale_j
}

impl<'m> Guarded<'m> {
    /// `step`: the solver's step (the engine's bound grows with it), or
    /// DOP853's tolerances; what an error tells the user to change.
    pub fn new(inner: Box<dyn Solver + 'm>, model: &'m Model, step: StepAdvice) -> Guarded<'m> {
        let scale_j = model.energy_scale_j(&model.initial);
        let rel = match (inner.kind(), step) {
            (SolverKind::Engine, StepAdvice::Fixed { dt_s, .. }) => {
                ENGINE_ENERGY_RISE_REL_PER_S * dt_s
            }
            _ => ANALYTIC_ENERGY_RISE_REL,
        };
        Guarded {
            inner,
            model,
            step,
            // an absolute floor for a system at rest at zero potential
            base_bound_j: rel * scale_j + 1e-12,
            contact_bound_j: 0.0,
            lowest: None,
            highest: None,
            conservative: false,
            loss_rate_j_per_s: 0.0,
            scale_j,
            alone: false,
        }
    }

    /// Judges a loss too, for a model where nothing dissipates (no contact
    /// law, or an elastic one without friction): beyond the rise bound, by
    /// more than `loss_rate_j_per_s`·t, is an error. (Under a pulse the
    /// balance T + V − W is judged, as for a rise.)
    pub fn judging_loss(mut self, loss_rate_j_per_s: f64) -> Self {
        self.conservative = self.model.contact_law.is_none_or(|law| {
            law.damping_n_s_per_m == 0.0 && law.unloading == 1.0 && law.friction == 0.0
        });
        self.loss_rate_j_per_s = loss_rate_j_per_s;
        self
    }

    /// The contact's term of the bound at a sample's penetration.
    fn contact_term_j(&self, penetration_m: f64) -> f64 {
        let share = match self.inner.kind() {
            SolverKind::Analytic => ANALYTIC_CONTACT_ENERGY_SHARE,
            SolverKind::Engine => ENGINE_CONTACT_ENERGY_SHARE,
        };
        self.model
            .contact_law
            .map_or(0.0, |law| share * law.potential_j(penetration_m))
    }

    /// What an energy error tells the user to change: the step, and once
    /// the engine goes on with the fine run of its Richardson pair alone,
    /// that it does.
    fn advice(&self) -> StepAdvice {
        match (self.step, self.inner.richardson_stop()) {
            (StepAdvice::Fixed { .. }, Some(stop)) => StepAdvice::FineRunAlone {
                dt_s: stop.dt_s,
                since_s: stop.t_s,
            },
            (step, _) => step,
        }
    }

    /// The engine stopped extrapolating and goes on with the run at dt/2
    /// alone: from here that run is judged as one run at its step, from
    /// t = 0: the rise bound at its step (10 s⁻¹·(dt/2)·S), the springs'
    /// loss allowance at its substep (half the pair's), and the lowest and
    /// highest balance and the largest penetration of its own samples, not
    /// the extrapolation's.
    fn judge_alone(&mut self, stop: &RichardsonStop) {
        self.base_bound_j = ENGINE_ENERGY_RISE_REL_PER_S * stop.fine_dt_s * self.scale_j + 1e-12;
        self.loss_rate_j_per_s *= stop.fine_dt_s / stop.dt_s;
        self.contact_bound_j = self.contact_term_j(stop.fine.max_penetration_m);
        self.lowest = Some(stop.fine.lowest);
        self.highest = self.conservative.then_some(stop.fine.highest);
        self.alone = true;
    }

    fn judge(&mut self, sample: &Sample) -> Result<(), SolveError> {
        let solver = self.inner.kind();
        if let Some(channel) = sample.first_non_finite() {
            return Err(SolveError::NonFiniteChannel {
                solver,
                t_s: sample.t_s,
                channel: channel.name(),
                step: self.step,
            });
        }
        self.contact_bound_j = self
            .contact_bound_j
            .max(self.contact_term_j(sample.penetration_m));
        let bound_j = self.base_bound_j + self.contact_bound_j;
        // Under a pulse the prescribed motion feeds the occupant, and the
        // dampers take energy out: what may not rise (nor, in a model where
        // nothing else dissipates, fall) is the balance E + D − W, the
        // energy plus what the dampers dissipated less that work.
        if !sample.damped_j.is_finite() {
            return Err(SolveError::NonFiniteChannel {
                solver,
                t_s: sample.t_s,
                channel: "damped_j",
                step: self.step,
            });
        }
        let e = sample.energy_balance_j();
        if self.conservative {
            match self.highest {
                Some((high, since)) if high - e > bound_j + self.loss_rate_j_per_s * sample.t_s => {
                    return Err(SolveError::EnergyLoss {
                        solver,
                        since_s: since,
                        t_s: sample.t_s,
                        loss_j: high - e,
                        bound_j: bound_j + self.loss_rate_j_per_s * sample.t_s,
                        scale_j: self.scale_j,
                        step: self.advice(),
                    });
                }
                Some((high, _)) if e <= high => {}
                _ => self.highest = Some((e, sample.t_s)),
            }
        }
        match self.lowest {
            Some((low, since)) if e - low > bound_j => Err(SolveError::EnergyRise {
                solver,
                since_s: since,
                t_s: sample.t_s,
                rise_j: e - low,
                bound_j,
                scale_j: self.scale_j,
                step: self.advice(),
            }),
            Some((low, _)) if e >= low => Ok(()),
            _ => {
                self.lowest = Some((e, sample.t_s));
                Ok(())
            }
        }
    }
}

impl Solver for Guarded<'_> {
    fn kind(&self) -> SolverKind {
        self.inner.kind()
    }

    fn advance_to(&mut self, t_s: f64) -> Result<Option<Sample>, SolveError> {
        let sample = self.inner.advance_to(t_s)?;
        if !self.alone
            && let Some(stop) = self.inner.richardson_stop().copied()
        {
            self.judge_alone(&stop);
        }
        if let Some(s) = &sample {
            self.judge(s)?;
        }
        Ok(sample)
    }

    fn contact(&self) -> Option<&ContactEvent> {
        self.inner.contact()
    }

    fn contact_intervals(&self) -> Vec<(f64, Option<f64>)> {
        self.inner.contact_intervals()
    }

    fn panel_contact_intervals(&self) -> Vec<Vec<(f64, Option<f64>)>> {
        self.inner.panel_contact_intervals()
    }

    fn contact_substeps(&self) -> u64 {
        self.inner.contact_substeps()
    }

    fn richardson_stop(&self) -> Option<&RichardsonStop> {
        self.inner.richardson_stop()
    }
}

/// The loss bound in words, for messages.
pub fn loss_bound_text(kind: SolverKind) -> &'static str {
    match kind {
        SolverKind::Analytic => "1e-6 × S, plus 0.1 % of the contact's largest elastic energy",
        SolverKind::Engine => {
            "10 s⁻¹ × dt × S, plus 1 % of the contact's largest elastic energy, plus 2·ω²·h·S per second for its implicit springs (ω the stiffest mode, h = engine.dt_s / engine.substeps)"
        }
    }
}

/// The bound in words, for messages.
pub fn bound_text(kind: SolverKind) -> &'static str {
    match kind {
        SolverKind::Analytic => "1e-6 × S, plus 0.1 % of the contact's largest elastic energy",
        SolverKind::Engine => "10 s⁻¹ × dt × S, plus 1 % of the contact's largest elastic energy",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Accelerations;

    /// A solver that replays given energies (and a NaN acceleration where
    /// asked), to drive the guard.
    struct Replay {
        model: Model,
        energies: Vec<f64>,
        /// The dampers' dissipation at each sample (0 when empty).
        damped: Vec<f64>,
        nan_at: Option<usize>,
        k: usize,
    }

    impl Solver for Replay {
        fn kind(&self) -> SolverKind {
            SolverKind::Analytic
        }
        fn advance_to(&mut self, t_s: f64) -> Result<Option<Sample>, SolveError> {
            let mut s = Sample::new(
                &self.model,
                t_s,
                self.model.initial,
                Accelerations::default(),
            );
            s.energy_j = self.energies[self.k];
            s.damped_j = self.damped.get(self.k).copied().unwrap_or(0.0);
            if self.nan_at == Some(self.k) {
                s.accelerations.eps3_rad_per_s2 = f64::NAN;
            }
            self.k += 1;
            Ok(Some(s))
        }
        fn contact(&self) -> Option<&ContactEvent> {
            None
        }
    }

    fn guarded(model: &Model, energies: Vec<f64>, nan_at: Option<usize>) -> Guarded<'_> {
        let replay = Replay {
            model: model.clone(),
            energies,
            damped: Vec::new(),
            nan_at,
            k: 0,
        };
        Guarded::new(
            Box::new(replay),
            model,
            StepAdvice::fixed(SolverKind::Analytic, 1e-4),
        )
    }

    fn run(g: &mut Guarded<'_>, n: usize) -> Result<(), SolveError> {
        (0..n).try_for_each(|k| g.advance_to(k as f64 * 1e-3).map(|_| ()))
    }

    #[test]
    fn energy_that_falls_or_wiggles_within_the_bound_passes() {
        let model = Model::from_scenario(&crate::Scenario::built_in());
        let s = model.energy_scale_j(&model.initial);
        let e0 = model.energy_j(&model.initial);
        let tiny = 0.5 * ANALYTIC_ENERGY_RISE_REL * s;
        let mut g = guarded(
            &model,
            vec![e0, e0 - 10.0, e0 - 10.0 + tiny, e0 - 20.0],
            None,
        );
        assert!(run(&mut g, 4).is_ok());
    }

    #[test]
    fn an_error_of_dop853_names_its_tolerances_not_a_step() {
        let err = SolveError::EnergyRise {
            solver: SolverKind::Analytic,
            since_s: 0.01,
            t_s: 0.02,
            rise_j: 1.0,
            bound_j: 0.1,
            scale_j: 1e5,
            step: StepAdvice::Tolerances {
                rtol: 1e-11,
                atol: 1e-13,
            },
        };
        let text = err.to_string();
        assert!(
            text.contains("try smaller `analytic.rtol` and `analytic.atol`")
                && !text.contains("dt_s"),
            "{text}"
        );
    }

    #[test]
    fn a_rise_above_the_lowest_energy_names_the_solver_and_when_it_started() {
        let model = Model::from_scenario(&crate::Scenario::built_in());
        let e0 = model.energy_j(&model.initial);
        // falls by 100 J (a damper), then gains 1 J: below E0, still a rise
        let mut g = guarded(&model, vec![e0, e0 - 100.0, e0 - 99.0], None);
        let err = run(&mut g, 3).unwrap_err();
        match &err {
            SolveError::EnergyRise {
                solver,
                since_s,
                t_s,
                rise_j,
                ..
            } => {
                assert_eq!(*solver, SolverKind::Analytic);
                assert_eq!((*since_s, *t_s), (1e-3, 2e-3));
                assert!((rise_j - 1.0).abs() < 1e-9);
            }
            other => panic!("{other:?}"),
        }
        let text = err.to_string();
        assert!(text.contains("analytic solver: the energy rose by 1.0000e0 J from t = 0.001 s"));
        assert!(text.contains("try a smaller `analytic.dt_s`"), "{text}");
    }

    /// Pins: the guard judged energy gained, never energy lost, so a model
    /// with nothing to dissipate could lose 96 % of its energy with exit 0.
    #[test]
    fn regress_engine_energy_loss_judged_at_run_time() {
        let model = Model::from_scenario(&crate::Scenario::built_in());
        let s = model.energy_scale_j(&model.initial);
        let e0 = model.energy_j(&model.initial);
        let within = 0.5 * ANALYTIC_ENERGY_RISE_REL * s;
        let beyond = 2.0 * ANALYTIC_ENERGY_RISE_REL * s;
        // within the bound: passes; beyond it: an error naming the loss
        let mut g = guarded(&model, vec![e0, e0 - within, e0 - within], None).judging_loss(0.0);
        assert!(run(&mut g, 3).is_ok());
        let mut g = guarded(&model, vec![e0, e0 - within, e0 - beyond], None).judging_loss(0.0);
        let text = run(&mut g, 3).unwrap_err().to_string();
        assert!(
            text.contains("analytic solver: the energy fell by")
                && text.contains("nothing in this scenario dissipates energy"),
            "{text}"
        );
        // the allowance per second is added, growing with time
        let rate = beyond / 1e-3;
        let mut g = guarded(&model, vec![e0, e0 - within, e0 - beyond], None).judging_loss(rate);
        assert!(run(&mut g, 3).is_ok(), "2 ms at {rate} J/s allows it");
        // a damped contact law dissipates: a loss is not judged
        let mut scenario = crate::Scenario::parse(
            include_str!("../../scenarios/paper_impact.toml"),
            std::path::Path::new("paper_impact.toml"),
        )
        .unwrap();
        scenario.contact.as_mut().unwrap().damping_n_s_per_m = 200.0;
        let damped = Model::from_scenario(&scenario);
        let e0 = damped.energy_j(&damped.initial);
        let mut g = guarded(&damped, vec![e0, e0 - 1e3, e0 - 2e3], None).judging_loss(0.0);
        assert!(run(&mut g, 3).is_ok(), "the damper's loss is physics");
    }

    /// An engine with Richardson that replays given energies and stops
    /// extrapolating at sample `stop_at`, its fine run's record then being
    /// `fine`.
    struct Parting {
        model: Model,
        energies: Vec<f64>,
        stop_at: usize,
        fine: super::super::EnergyRecord,
        stop: Option<RichardsonStop>,
        k: usize,
    }

    impl Solver for Parting {
        fn kind(&self) -> SolverKind {
            SolverKind::Engine
        }
        fn advance_to(&mut self, t_s: f64) -> Result<Option<Sample>, SolveError> {
            let mut s = Sample::new(
                &self.model,
                t_s,
                self.model.initial,
                Accelerations::default(),
            );
            s.energy_j = self.energies[self.k];
            if self.k == self.stop_at {
                self.stop = Some(RichardsonStop {
                    t_s,
                    spread_rad: 0.11,
                    dt_s: 1e-4,
                    fine_dt_s: 5e-5,
                    fine: self.fine.push(t_s, s.energy_j, 0.0),
                });
            }
            self.k += 1;
            Ok(Some(s))
        }
        fn contact(&self) -> Option<&ContactEvent> {
            None
        }
        fn richardson_stop(&self) -> Option<&RichardsonStop> {
            self.stop.as_ref()
        }
    }

    /// Pins the guard's half of `regress_paper_2s_engine_richardson`: once
    /// the engine goes on with the fine run of its Richardson pair alone,
    /// that run is judged as one run at its step (dt/2) from t = 0: by its
    /// own lowest energy, not the extrapolation's, and by the bound at dt/2,
    /// with advice that says so.
    #[test]
    fn regress_paper_2s_engine_richardson_fine_run_judged_alone() {
        let model = Model::from_scenario(&crate::Scenario::built_in());
        let s = model.energy_scale_j(&model.initial);
        let e0 = model.energy_j(&model.initial);
        let pair_bound = ENGINE_ENERGY_RISE_REL_PER_S * 1e-4 * s;
        let fine_bound = ENGINE_ENERGY_RISE_REL_PER_S * 5e-5 * s;
        let guarded = |energies: Vec<f64>, fine_low: f64| {
            let parting = Parting {
                model: model.clone(),
                energies,
                stop_at: 2,
                fine: super::super::EnergyRecord::new(0.0, e0, 0.0).push(1e-3, fine_low, 0.0),
                stop: None,
                k: 0,
            };
            Guarded::new(
                Box::new(parting),
                &model,
                StepAdvice::fixed(SolverKind::Engine, 1e-4),
            )
        };
        // the fine run's energy after the stop, 0.75 of the pair's bound
        // above the extrapolation's lowest: within the pair's bound, beyond
        // the fine run's, so refused
        let late = e0 - 1.0 + 0.75 * pair_bound;
        let mut g = guarded(vec![e0, e0 - 1.0, e0 - 1.0, late], e0 - 1.0);
        let text = run(&mut g, 4).unwrap_err().to_string();
        assert!(
            text.contains("engine solver: the energy rose")
                && text.contains("from t = 0.002 s the engine no longer extrapolated")
                && text.contains("run at 0.00005 s alone"),
            "{text}"
        );
        // within the fine run's bound of its own lowest: passes
        let ok = e0 - 1.0 + 0.5 * fine_bound;
        let mut g = guarded(vec![e0, e0 - 1.0, e0 - 1.0, ok], e0 - 1.0);
        assert!(run(&mut g, 4).is_ok());
        // the fine run had dipped lower before the stop than the
        // extrapolation showed: the rise counts from its own lowest
        let mut g = guarded(vec![e0, e0 - 1.0, e0 - 1.0, ok], e0 - 1.0 - fine_bound);
        assert!(run(&mut g, 4).is_err(), "judged from the fine run's lowest");
    }

    /// Pins issue 23's guard: what the dampers dissipated is counted, so a
    /// damped model's loss is judged on E + D (which must neither fall nor
    /// rise), and a gain of E + D is an error however much was dissipated.
    #[test]
    fn regress_guard_counts_damped_energy() {
        let mut scenario = crate::Scenario::built_in();
        scenario.occupant.neck_damping_n_m_s_per_rad = 1.0;
        let model = Model::from_scenario(&scenario);
        let s = model.energy_scale_j(&model.initial);
        let e0 = model.energy_j(&model.initial);
        let tiny = 0.5 * ANALYTIC_ENERGY_RISE_REL * s;
        let replay = |energies: Vec<f64>, damped: Vec<f64>| {
            let replay = Replay {
                model: model.clone(),
                energies,
                damped,
                nan_at: None,
                k: 0,
            };
            Guarded::new(
                Box::new(replay),
                &model,
                StepAdvice::fixed(SolverKind::Analytic, 1e-4),
            )
            .judging_loss(0.0)
        };
        // 100 J dissipated and 100 J gone from E: the balance holds
        let mut g = replay(
            vec![e0, e0 - 50.0, e0 - 100.0 + tiny],
            vec![0.0, 50.0, 100.0],
        );
        assert!(run(&mut g, 3).is_ok());
        // E fell by more than the dampers took: a loss nothing explains
        let mut g = replay(vec![e0, e0 - 50.0, e0 - 100.0], vec![0.0, 50.0, 60.0]);
        let text = run(&mut g, 3).unwrap_err().to_string();
        assert!(text.contains("the energy fell by"), "{text}");
        // E + D rose: energy created, whatever was dissipated
        let mut g = replay(vec![e0, e0 - 50.0, e0 - 50.0], vec![0.0, 50.0, 51.0]);
        let text = run(&mut g, 3).unwrap_err().to_string();
        assert!(text.contains("the energy rose by"), "{text}");
        // a dissipation that is not a number is an error naming it
        let mut g = replay(vec![e0, e0], vec![0.0, f64::NAN]);
        let text = run(&mut g, 2).unwrap_err().to_string();
        assert!(text.contains("`damped_j`"), "{text}");
    }

    #[test]
    fn a_non_finite_channel_is_an_error_naming_it() {
        let model = Model::from_scenario(&crate::Scenario::built_in());
        let e0 = model.energy_j(&model.initial);
        let mut g = guarded(&model, vec![e0; 3], Some(1));
        let text = run(&mut g, 3).unwrap_err().to_string();
        assert!(
            text.contains("channel `eps3_rad_per_s2` became non-finite at t = 0.001 s"),
            "{text}"
        );
    }

    #[test]
    fn the_energy_scale_counts_each_term_by_its_size() {
        // at rest, upright, no gravity: only the springs' deflection counts
        let mut scenario = crate::Scenario::built_in();
        scenario.vehicle.speed_m_per_s = 0.0;
        scenario.gravity_m_per_s2 = 0.0;
        scenario.initial.theta2_rad = 0.1;
        let model = Model::from_scenario(&scenario);
        let s = model.energy_scale_j(&model.initial);
        let expected = 0.5 * 380.0 * 0.01 + 0.5 * 200.0 * 0.01;
        assert!((s - expected).abs() < 1e-12, "{s} vs {expected}");
    }
}
