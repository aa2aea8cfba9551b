//! The solvers: each advances the one [`Model`](crate::model::Model) to the
//! output times and hands back [`Sample`]s. They never print or write files.

pub mod analytic;
pub mod dop853;
pub mod engine;
pub mod guard;
pub mod limits;
pub mod ode;

pub use analytic::AnalyticSolver;
pub use engine::EngineSolver;

use crate::history::{HistorySink, OutputGrid, Sample};
use crate::io::OutputError;
use crate::model::contact::ContactEvent;

/// One solver, as named in outputs, errors and file names.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SolverKind {
    /// The paper's equations of motion, by RK4 or DOP853.
    Analytic,
    /// The Rapier multibody.
    Engine,
}

impl SolverKind {
    /// `analytic` or `engine`.
    pub const fn name(self) -> &'static str {
        match self {
            SolverKind::Analytic => "analytic",
            SolverKind::Engine => "engine",
        }
    }

    /// The scenario key that sets this solver's step.
    pub const fn step_key(self) -> &'static str {
        match self {
            SolverKind::Analytic => "analytic.dt_s",
            SolverKind::Engine => "engine.dt_s",
        }
    }
}

/// Which solvers a run uses: the one selection of `run --solver`, a sweep
/// file's `solvers` and the library's [`simulate`](crate::simulate::simulate).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
pub enum Solvers {
    /// the paper's equations of motion, by RK4 or DOP853 (`[analytic] method`)
    Analytic,
    /// Rapier multibody (rigid bodies, prismatic and revolute joints with springs)
    Engine,
    /// both, side by side, with the comparison
    Both,
}

impl Solvers {
    /// The solvers that run, analytic first.
    pub fn kinds(self) -> &'static [SolverKind] {
        match self {
            Solvers::Analytic => &[SolverKind::Analytic],
            Solvers::Engine => &[SolverKind::Engine],
            Solvers::Both => &[SolverKind::Analytic, SolverKind::Engine],
        }
    }

    /// The selection of one solver.
    pub fn only(kind: SolverKind) -> Solvers {
        match kind {
            SolverKind::Analytic => Solvers::Analytic,
            SolverKind::Engine => Solvers::Engine,
        }
    }

    /// The selection by its name in files and on the command line.
    pub fn named(name: &str) -> Option<Solvers> {
        [Solvers::Analytic, Solvers::Engine, Solvers::Both]
            .into_iter()
            .find(|s| s.name() == name)
    }

    /// `analytic`, `engine` or `both`.
    pub fn name(self) -> &'static str {
        match self {
            Solvers::Analytic => "analytic",
            Solvers::Engine => "engine",
            Solvers::Both => "both",
        }
    }

    /// The analytic solver runs.
    pub fn analytic(self) -> bool {
        self != Solvers::Engine
    }

    /// The engine runs.
    pub fn engine(self) -> bool {
        self != Solvers::Analytic
    }
}

/// What one solver produced.
#[derive(Clone, Debug, PartialEq)]
pub struct SolverResult {
    /// The key figures of its history.
    pub figures: crate::history::KeyFigures,
    /// The head's first contact with a panel, if any.
    pub contact: Option<ContactEvent>,
    /// Under a `[contact]` law: HIC and the impact's figures.
    pub injury: Option<crate::injury::InjuryFigures>,
    /// The engine with Richardson extrapolation: where it stopped
    /// extrapolating (its pair parted) and went on with the run at dt/2
    /// alone; `None` when it held throughout (and for one run).
    pub richardson_stop: Option<RichardsonStop>,
}

/// What a failed integration should change: a fixed step, or DOP853's
/// tolerances (which choose its steps).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StepAdvice {
    /// The step `dt_s`, set by the scenario key `key`.
    Fixed {
        /// The scenario key that sets the step (e.g. `analytic.dt_s`).
        key: &'static str,
        /// The step \[s\].
        dt_s: f64,
    },
    /// DOP853's `analytic.rtol` and `analytic.atol`.
    Tolerances {
        /// `analytic.rtol`, the relative tolerance.
        rtol: f64,
        /// `analytic.atol`, the absolute tolerance.
        atol: f64,
    },
    /// The engine after its Richardson extrapolation stopped at `since_s`
    /// (its pair had parted, see [`RichardsonStop`]): from there on its
    /// results are the run at `dt_s`/2 alone, judged by one run's bound at
    /// that step. `dt_s` is the scenario's `engine.dt_s`.
    FineRunAlone {
        /// `engine.dt_s` \[s\].
        dt_s: f64,
        /// When the extrapolation stopped \[s\].
        since_s: f64,
    },
}

impl StepAdvice {
    /// The fixed step of a solver kind's own key.
    pub fn fixed(kind: SolverKind, dt_s: f64) -> StepAdvice {
        StepAdvice::Fixed {
            key: kind.step_key(),
            dt_s,
        }
    }
}

impl std::fmt::Display for StepAdvice {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StepAdvice::Fixed { key, dt_s } => write!(
                f,
                "the step {dt_s} s is too large for this scenario: try a smaller `{key}`"
            ),
            StepAdvice::Tolerances { rtol, atol } => write!(
                f,
                "DOP853's tolerances (rtol {rtol:e}, atol {atol:e}) are too loose for this scenario: try smaller `analytic.rtol` and `analytic.atol`"
            ),
            StepAdvice::FineRunAlone { dt_s, since_s } => write!(
                f,
                "from t = {since_s} s the engine no longer extrapolated (its Richardson pair, the runs at engine.dt_s = {dt_s} s and at half of it, had parted there) and went on with the run at {} s alone, which is judged as one run at that step from t = 0 (dt in the bound is that step): that run's step is too large for this scenario: try a smaller `engine.dt_s` (which makes that run's step smaller too)",
                0.5 * dt_s
            ),
        }
    }
}

/// A solver failure.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SolveError {
    /// The state became NaN or infinite.
    #[error(
        "{} solver: the state became non-finite at t = {t_s} s; {step}",
        .solver.name()
    )]
    NonFinite {
        solver: SolverKind,
        t_s: f64,
        step: StepAdvice,
    },
    /// A derived channel became NaN or infinite.
    #[error(
        "{} solver: channel `{channel}` became non-finite at t = {t_s} s; {step}",
        .solver.name()
    )]
    NonFiniteChannel {
        solver: SolverKind,
        t_s: f64,
        channel: &'static str,
        step: StepAdvice,
    },
    /// A passive system gained energy beyond the solver's error bound
    /// (see [`guard`]).
    #[error(
        "{} solver: the energy rose by {rise_j:.4e} J from t = {since_s} s to t = {t_s} s, more than the {bound_j:.3e} J its integration error may add ({}, S = {scale_j:.6e} J the energy scale at t = 0): a passive occupant cannot gain energy, so the result is wrong; {step}",
        .solver.name(),
        guard::bound_text(*.solver)
    )]
    EnergyRise {
        solver: SolverKind,
        since_s: f64,
        t_s: f64,
        rise_j: f64,
        bound_j: f64,
        scale_j: f64,
        step: StepAdvice,
    },
    /// A conservative system (no damper, no dissipative contact law, no
    /// friction) lost energy beyond the solver's error bound (see
    /// [`guard`]).
    #[error(
        "{} solver: the energy fell by {loss_j:.4e} J from t = {since_s} s to t = {t_s} s, more than the {bound_j:.3e} J its integration error may take ({}, S = {scale_j:.6e} J the energy scale at t = 0): nothing in this scenario dissipates energy (no damper, no dissipative contact law, no friction), so the result is wrong; {step}",
        .solver.name(),
        guard::loss_bound_text(*.solver)
    )]
    EnergyLoss {
        solver: SolverKind,
        since_s: f64,
        t_s: f64,
        loss_j: f64,
        bound_j: f64,
        scale_j: f64,
        step: StepAdvice,
    },
    /// The analytic solver's DOP853 could not meet its tolerances (see
    /// [`dop853`]): it needed a step below its smallest, or more steps than
    /// it may take.
    #[error(
        "analytic solver (dop853): at t = {t_s} s {cause}, at analytic.rtol = {rtol:e} and analytic.atol = {atol:e}: the tolerances cannot be met here; loosen `analytic.rtol` (or `analytic.atol`), or check the scenario for a force far stiffer than the rest, or use method = \"rk4\" with a small `analytic.dt_s`"
    )]
    Tolerances {
        t_s: f64,
        cause: String,
        rtol: f64,
        atol: f64,
    },
    /// The contact law needs substeps shorter than the solver splits a step
    /// into: no step the user can set helps.
    #[error(
        "{} solver: at t = {t_s} s the [contact] law needs steps of {substep_s:.3e} s to stay stable (its stiffness, damping and friction's slip damping on the head's least effective mass), shorter than the {most} substeps it splits `{}` = {dt_s} s into: soften `contact.stiffness_n_per_m` (or lower `contact.friction`, `contact.damping_n_s_per_m`, `contact.exponent`)",
        .solver.name(), .solver.step_key()
    )]
    ContactTooStiff {
        solver: SolverKind,
        t_s: f64,
        substep_s: f64,
        most: u64,
        dt_s: f64,
    },
    /// The engine's Richardson pair parted, and the run at dt/2 it would go
    /// on with alone does not represent the stiffest spring over the rest
    /// of the run (the rule [`limits`] applies to one run before it).
    #[error(
        "engine solver: at t = {t_s} s the runs of the Richardson pair (engine.dt_s = {dt_s} s and half of it) had come {spread_rad:.3} rad apart in θ2 or θ3 (more than {} rad), so the engine would go on with the run at dt/2 alone; but the stiffest spring mode ({keys}, ω = {omega:.4e} rad/s) would lose {:.1} % of its energy in that run over the remaining {:.4} s (ω²·h·t = {x:.3e} at its substep h = engine.dt_s / 2 / engine.substeps), more than the {} % one run may: that run does not represent this spring over the rest of the run; lower `engine.dt_s` to {max_dt_s:.3e} s or less (or raise `engine.substeps`), at which the run at dt/2 represents it over the whole run wherever the pair parts, or end the run by t = {max_t_end_s:.4} s (`simulation.t_end_s`)",
        guard::RICHARDSON_SPREAD_RAD,
        100.0 * limits::engine_spring_loss(*.x, false),
        .t_end_s - .t_s,
        100.0 * limits::ENGINE_MAX_SPRING_LOSS
    )]
    RichardsonFineRunSpring {
        t_s: f64,
        dt_s: f64,
        spread_rad: f64,
        keys: &'static str,
        omega: f64,
        t_end_s: f64,
        x: f64,
        max_dt_s: f64,
        max_t_end_s: f64,
    },
    /// The two runs of a Richardson pair saw different contacts.
    #[error(
        "engine solver: by t = {t_s} s the run at engine.dt_s = {dt_s} s had {coarse} contact onsets and releases and the run at dt/2 had {fine}: a contact one run sees and the other misses (a graze) cannot be extrapolated; lower `engine.dt_s` or set `engine.richardson = false`"
    )]
    RichardsonMismatch {
        t_s: f64,
        dt_s: f64,
        coarse: usize,
        fine: usize,
    },
}

/// A time-stepping solver of the occupant model.
pub trait Solver {
    /// Which solver this is.
    fn kind(&self) -> SolverKind;

    /// Advances to `t_s` (not earlier than the last time asked for) and
    /// returns the sample there; `None` once the run has stopped at a
    /// contact before `t_s` (with `stop_at_contact`). The first call may ask
    /// for t = 0.
    fn advance_to(&mut self, t_s: f64) -> Result<Option<Sample>, SolveError>;

    /// The head's first contact with a panel, once it has happened.
    fn contact(&self) -> Option<&ContactEvent>;

    /// Under a `[contact]` law: (onset, release) of every contact so far,
    /// release `None` while still touching.
    fn contact_intervals(&self) -> Vec<(f64, Option<f64>)> {
        Vec::new()
    }

    /// Under a `[contact]` law: per panel, in panel order, (onset, release)
    /// of every contact with it so far.
    fn panel_contact_intervals(&self) -> Vec<Vec<(f64, Option<f64>)>> {
        Vec::new()
    }

    /// The steps the solver split into substeps so far to keep the contact
    /// force stable while it acts: how many substeps those took (0 when
    /// every step was short enough, and for DOP853, which chooses its own).
    fn contact_substeps(&self) -> u64 {
        0
    }

    /// For a solver that combined two runs by Richardson extrapolation and
    /// stopped combining them (they had parted): when, and the record of
    /// the run it went on with (`None` while it combines them, and for one
    /// run).
    fn richardson_stop(&self) -> Option<&RichardsonStop> {
        None
    }
}

/// The energy balance (T + V − W under a pulse) of one run, over its
/// samples so far: what the guard judges.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnergyRecord {
    /// The lowest balance and when \[J, s\].
    pub lowest: (f64, f64),
    /// The highest balance and when \[J, s\].
    pub highest: (f64, f64),
    /// The largest penetration of a panel \[m\].
    pub max_penetration_m: f64,
}

impl EnergyRecord {
    /// A record of one sample: balance `balance_j` \[J\] and penetration
    /// `penetration_m` \[m\] at `t_s` \[s\].
    pub fn new(t_s: f64, balance_j: f64, penetration_m: f64) -> EnergyRecord {
        EnergyRecord {
            lowest: (balance_j, t_s),
            highest: (balance_j, t_s),
            max_penetration_m: penetration_m,
        }
    }

    /// The record with one more sample.
    pub fn push(self, t_s: f64, balance_j: f64, penetration_m: f64) -> EnergyRecord {
        EnergyRecord {
            lowest: if balance_j < self.lowest.0 {
                (balance_j, t_s)
            } else {
                self.lowest
            },
            highest: if balance_j > self.highest.0 {
                (balance_j, t_s)
            } else {
                self.highest
            },
            max_penetration_m: self.max_penetration_m.max(penetration_m),
        }
    }
}

/// Where the engine's Richardson extrapolation stopped: the first sample
/// at which its runs at dt and dt/2 were more than
/// [`guard::RICHARDSON_SPREAD_RAD`] apart in θ2 or θ3, so their combination
/// 2·y(dt/2) − y(dt) no longer follows one motion. From that sample on the
/// engine's samples are the run at dt/2 alone.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RichardsonStop {
    /// The sample time from which the samples are the fine run's \[s\].
    pub t_s: f64,
    /// The runs' largest difference in θ2, θ3 there \[rad\]: the angles'
    /// jump there, from where the extrapolation would have put them to the
    /// fine run's.
    pub spread_rad: f64,
    /// The scenario's step `engine.dt_s` (the coarse run's) \[s\].
    pub dt_s: f64,
    /// The step of the run the engine goes on with (dt/2) \[s\].
    pub fine_dt_s: f64,
    /// That run's own energy record from t = 0, the sample at `t_s`
    /// included: the guard judges it from there on as one run.
    pub fine: EnergyRecord,
}

/// The fewest 10 kHz samples a contact must span for its HIC to count.
pub const MIN_CONTACT_SAMPLES: f64 = 5.0;

/// Under a contact law: every finished contact must span
/// [`MIN_CONTACT_SAMPLES`] samples at `sample_interval_s`.
pub fn check_contacts_resolved(
    solver: SolverKind,
    contacts: &[(f64, Option<f64>)],
    sample_interval_s: f64,
) -> Result<(), RunError> {
    for (onset, release) in contacts {
        if let Some(release) = release {
            let samples = (release - onset) / sample_interval_s;
            if samples < MIN_CONTACT_SAMPLES {
                return Err(RunError::ShortContact {
                    solver,
                    onset_s: *onset,
                    duration_s: release - onset,
                    samples,
                });
            }
        }
    }
    Ok(())
}

/// Why a run stopped.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The scenario asks for more than the solvers can do (see [`limits`]).
    #[error(transparent)]
    Limits(#[from] crate::scenario::ScenarioError),
    /// The solver failed.
    #[error(transparent)]
    Solve(#[from] SolveError),
    /// An impact too short for the 10 kHz the HIC is computed at.
    #[error(
        "{} solver: the head's contact from t = {onset_s} s lasted {:.4} ms, {samples:.1} samples at the 10 kHz the HIC is computed at; an impact shorter than {MIN_CONTACT_SAMPLES} samples is not resolved, and its HIC would be wrong: soften `contact.stiffness_n_per_m`, or remove [contact] to study the kinematics alone",
        .solver.name(), .duration_s * 1e3
    )]
    ShortContact {
        solver: SolverKind,
        onset_s: f64,
        duration_s: f64,
        samples: f64,
    },
    /// A sink could not write its output.
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// Runs a solver over the output grid, feeding every sample to every sink.
pub fn run(
    solver: &mut dyn Solver,
    grid: &OutputGrid,
    sinks: &mut [&mut dyn HistorySink],
) -> Result<(), RunError> {
    for t in grid.times() {
        let Some(sample) = solver.advance_to(t)? else {
            break;
        };
        for sink in sinks.iter_mut() {
            sink.record(&sample)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The one selection enum: each value names the solvers it runs, by the
    /// names a sweep file's `solvers` and `run --solver` take (one enum for both).
    #[test]
    fn one_solver_selection_names_its_kinds() {
        for s in [Solvers::Analytic, Solvers::Engine, Solvers::Both] {
            assert_eq!(Solvers::named(s.name()), Some(s));
            let kinds = s.kinds();
            assert_eq!(kinds.contains(&SolverKind::Analytic), s.analytic(), "{s:?}");
            assert_eq!(kinds.contains(&SolverKind::Engine), s.engine(), "{s:?}");
        }
        for kind in [SolverKind::Analytic, SolverKind::Engine] {
            assert_eq!(Solvers::only(kind).kinds(), &[kind]);
        }
        assert_eq!(Solvers::named("neither"), None);
    }
}
