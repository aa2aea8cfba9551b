//! The analytic solver: the paper's equations of motion integrated by the
//! fixed-step RK4 of [`ode`](super::ode) or the adaptive DOP853 of
//! [`dop853`](super::dop853), through their one [`Integrator`] seam: the
//! physics below is written once for both.
//!
//! **Steps.** RK4 lands its steps on every output time; DOP853 steps past
//! them and gives the state there by its dense output, so output times
//! never change its trajectory. Both end a step on every kink of a crash
//! pulse, so no step straddles one.
//!
//! **Contact.** With panels, the head's gap is watched at every step (and,
//! for DOP853, at every output time and along its dense output at most
//! [`EVENT_SCAN_S`] apart, so no dip RK4's steps would see is missed), and
//! its first zero crossing refined along the integrator's own trajectory
//! (see [`Rk4::advance_watching`]) to 1e-12 s. With a `[contact]` law the
//! impact is resolved by locating every switch of the law as an event and
//! restarting the steps there: onset (gap = 0), the turn from loading to
//! unloading (δ̇ = 0), reloading, and release (δ = 0). Between switches the
//! force is smooth, so RK4 keeps its fourth order through the impact
//! (measured in `tests/impact_validation.rs`), and DOP853 starts a fresh
//! step (no stage carried over) at each switch.

use super::dop853::{Dop853, Dop853Settings};
use super::ode::{AtEvent, Integrator, OdeFailure, OdeSystem, Rk4};
use super::{SolveError, Solver, SolverKind, StepAdvice};
use crate::history::Sample;
use crate::model::contact::law::{Branch, ContactLaw, penetration, response_touching};
use crate::model::contact::{ContactEvent, ContactGeometry, Feature};
use crate::model::{Accelerations, Dynamics, Model, State};

/// DOP853 watches the contact's event function along its dense output at
/// least this often \[s\]: RK4's default step, so the adaptive steps miss no
/// dip into a panel that RK4 would see.
pub const EVENT_SCAN_S: f64 = crate::scenario::DEFAULT_ANALYTIC_DT_S;
/// DOP853's shortest step \[s\]; needing one below it means the tolerances
/// cannot be met. Far below any time scale of the model, because the steps
/// must pass a jump of the contact force that is no event: where the head
/// overlaps a panel's corner, the deepest-penetration normal can switch from
/// one face to the other at once, and DOP853 steps over it at about 1e-13 s
/// (a `paper_impact` sweep case: head 6 kg, 15 m/s, panel 5 cm closer).
/// At t ≈ 0.1 s, 1e-15 s is still some 70 units of f64's last place.
pub const MIN_STEP_S: f64 = 1e-15;
/// DOP853's most steps per run, kept and rejected (a few seconds on one
/// core; the paper's run takes about 30).
pub const MAX_DOP853_STEPS: u64 = 10_000_000;

/// Time scale that turns δ̇ into a length, so "δ reaches 0" and "δ̇
/// reaches 0" can share one event function \[s\].
const RATE_SCALE_S: f64 = 1e-3;

pub use crate::model::contact::law::Mode;

/// The law's mode and, while touching, the panel and its feature nearest
/// the head's centre: a change of either is an event.
type Piece = (Mode, Option<(usize, Feature)>);

/// The model's equations as a first-order system in y = (q, q̇), with the
/// contact force of the current mode.
struct Equations<'m> {
    dynamics: Dynamics,
    model: &'m Model,
    contact: Option<(&'m ContactGeometry, &'m ContactLaw)>,
    mode: Mode,
    /// Body 1's motion is prescribed.
    pulse: bool,
    /// The last kink of the pulse passed (0 before the first): a1 is taken
    /// on the stretch that begins there, so a step from a jump of a1 sees
    /// the side it steps into.
    segment_start: f64,
}

impl Equations<'_> {
    fn accelerations(&self, t: f64, s: &State) -> Accelerations {
        let q = match (self.mode, self.contact) {
            (Mode::Touching(branch), Some((geometry, law))) => {
                // by the mode, whatever the sign of δ just after the onset
                let p = penetration(self.model, geometry, s);
                response_touching(self.model, geometry, law, s, branch, p).generalized
            }
            _ => [0.0; 3],
        };
        self.dynamics
            .accelerations_in_segment(t, self.segment_start, s, q)
    }
}

/// The integrated state: (q, q̇) and, under a pulse, the work W the
/// prescribed motion has done on the occupant (Ẇ = λ·v1; 0 otherwise).
const N: usize = 7;

fn state_of(y: &[f64; N]) -> State {
    State::from_array(&[y[0], y[1], y[2], y[3], y[4], y[5]])
}

impl OdeSystem<N> for Equations<'_> {
    #[inline]
    fn derivative(&self, t: f64, y: &[f64; N]) -> [f64; N] {
        let s = state_of(y);
        let a = self.accelerations(t, &s);
        let work_rate = if self.pulse {
            self.dynamics.prescribed_force_n(&s, &a) * s.v1_m_per_s
        } else {
            0.0
        };
        [
            y[3],
            y[4],
            y[5],
            a.a1_m_per_s2,
            a.eps2_rad_per_s2,
            a.eps3_rad_per_s2,
            work_rate,
        ]
    }
}

/// RK4 or DOP853 on A(q)·q̈ = F(q, q̇) + Q_contact; accelerations in the
/// samples come from the equations of motion at the sampled state.
pub struct AnalyticSolver<'m, I: Integrator<N> = Rk4<N>> {
    model: &'m Model,
    equations: Equations<'m>,
    /// RK4's step, for messages.
    dt_s: f64,
    /// DOP853's (rtol, atol), for messages.
    tolerances: (f64, f64),
    integrator: I,
    /// The pulse's kinks still ahead: the steps land on them.
    kinks: Vec<f64>,
    stop_at_contact: bool,
    contact: Option<ContactEvent>,
    /// (onset, release) of every contact under the law; release `None`
    /// while touching.
    intervals: Vec<(f64, Option<f64>)>,
    stopped: bool,
    /// The event function's value where the last watched advance ended
    /// (time, mode, value): the next advance starts there, and the gap
    /// query (a GJK distance) is not repeated for it.
    event_memo: std::cell::Cell<Option<(f64, Piece, f64)>>,
    /// While touching under a law: the panel and its feature nearest the
    /// head's centre.
    feature: Option<(usize, Feature)>,
}

/// The initial state, work integral 0.
fn initial(model: &Model) -> [f64; N] {
    let y = model.initial.to_array();
    [y[0], y[1], y[2], y[3], y[4], y[5], 0.0]
}

/// What an error of the analytic solver of `settings` tells the user to
/// change: RK4's step or DOP853's tolerances.
pub fn step_advice(settings: &crate::scenario::AnalyticSettings) -> StepAdvice {
    match settings.method() {
        crate::scenario::AnalyticMethod::Rk4 => {
            StepAdvice::fixed(SolverKind::Analytic, settings.dt_s)
        }
        crate::scenario::AnalyticMethod::Dop853 => StepAdvice::Tolerances {
            rtol: settings.rtol,
            atol: settings.atol,
        },
    }
}

/// The analytic solver of `settings`' method (which the command has
/// resolved: an unset method runs RK4).
pub fn solver<'m>(
    model: &'m Model,
    settings: &crate::scenario::AnalyticSettings,
    stop_at_contact: bool,
) -> Box<dyn Solver + 'm> {
    match settings.method() {
        crate::scenario::AnalyticMethod::Rk4 => {
            Box::new(AnalyticSolver::new(model, settings.dt_s).stop_at_contact(stop_at_contact))
        }
        crate::scenario::AnalyticMethod::Dop853 => Box::new(
            AnalyticSolver::dop853(model, settings.rtol, settings.atol)
                .stop_at_contact(stop_at_contact),
        ),
    }
}

impl<'m> AnalyticSolver<'m, Rk4<N>> {
    /// RK4 at the fixed step `dt_s`.
    pub fn new(model: &'m Model, dt_s: f64) -> Self {
        Self::with(model, Rk4::new(0.0, initial(model), dt_s), dt_s, (0.0, 0.0))
    }
}

impl<'m> AnalyticSolver<'m, Dop853<N>> {
    /// DOP853 at the tolerances `rtol`, `atol` (each state in its own unit).
    pub fn dop853(model: &'m Model, rtol: f64, atol: f64) -> Self {
        let settings = Dop853Settings {
            rtol,
            atol,
            max_step: f64::INFINITY,
            min_step: MIN_STEP_S,
            max_steps: MAX_DOP853_STEPS,
            event_scan: EVENT_SCAN_S,
        };
        Self::with(
            model,
            Dop853::new(0.0, initial(model), settings),
            0.0,
            (rtol, atol),
        )
    }

    /// Steps taken so far: (kept, rejected).
    pub fn step_counts(&self) -> (u64, u64) {
        self.integrator.step_counts()
    }
}

impl<'m, I: Integrator<N>> AnalyticSolver<'m, I> {
    fn with(model: &'m Model, integrator: I, dt_s: f64, tolerances: (f64, f64)) -> Self {
        AnalyticSolver {
            model,
            equations: Equations {
                dynamics: model.dynamics(),
                model,
                contact: model.contact.as_ref().zip(model.contact_law.as_ref()),
                mode: Mode::Free,
                pulse: model.base.pulse().is_some(),
                segment_start: 0.0,
            },
            dt_s,
            tolerances,
            integrator,
            kinks: model
                .base
                .pulse()
                .map(|p| p.kinks().into_iter().rev().collect())
                .unwrap_or_default(),
            stop_at_contact: false,
            contact: None,
            intervals: Vec::new(),
            stopped: false,
            event_memo: std::cell::Cell::new(None),
            feature: None,
        }
    }

    /// End the run at the first contact instead of running on through it.
    pub fn stop_at_contact(mut self, stop: bool) -> Self {
        self.stop_at_contact = stop;
        self
    }

    pub fn state(&self) -> State {
        state_of(self.integrator.y())
    }

    /// The contact law's current mode.
    pub fn mode(&self) -> Mode {
        self.equations.mode
    }

    /// The event function of the current mode: its crossing into ≤ 0 ends
    /// the mode.
    fn event_value(model: &Model, geometry: &ContactGeometry, piece: Piece, y: &[f64; N]) -> f64 {
        let s = state_of(y);
        let law = match piece.0 {
            Mode::Free => return geometry.clearance_m(model.head_center_rel_m(&s)),
            Mode::Touching(Branch::Loading) => penetration(model, geometry, &s).2 * RATE_SCALE_S,
            Mode::Touching(Branch::Unloading) => {
                // the signed depth −gap, not the clamped δ: past the release
                // it turns negative, so the root is a real crossing
                let (gap, _, rate) = penetration(model, geometry, &s);
                (-gap.distance_m).min(-rate * RATE_SCALE_S)
            }
        };
        law.min(Self::feature_margin(model, geometry, piece.1, &s).0)
    }

    /// How far the head's centre is inside its feature's region, and the
    /// feature beyond (∞ with no feature).
    fn feature_margin(
        model: &Model,
        geometry: &ContactGeometry,
        feature: Option<(usize, Feature)>,
        s: &State,
    ) -> (f64, Option<(usize, Feature)>) {
        feature.map_or((f64::INFINITY, None), |(panel, f)| {
            let (margin, beyond) =
                geometry.panels[panel].feature_margin(f, model.head_center_rel_m(s));
            (margin, Some((panel, beyond)))
        })
    }

    /// What follows an event of the current mode at state `y`: the law's
    /// next mode, or the next feature of the panel.
    fn next_piece(&self, geometry: &ContactGeometry, y: &[f64; N]) -> Piece {
        let (mode, feature) = (self.equations.mode, self.feature);
        let s = state_of(y);
        let (margin, beyond) = Self::feature_margin(self.model, geometry, feature, &s);
        let law = Self::event_value(self.model, geometry, (mode, None), y);
        if margin < law {
            return (mode, beyond); // the head passed to the next feature
        }
        // from unloading: released when δ reached 0 before δ̇ turned
        let released = mode == Mode::Touching(Branch::Unloading) && {
            let (gap, _, rate) = penetration(self.model, geometry, &s);
            -gap.distance_m <= -rate * RATE_SCALE_S
        };
        let next = mode.after_event(released);
        let feature = match (mode, next) {
            (_, Mode::Free) => None,
            (Mode::Free, _) => Some(geometry.nearest_feature(self.model.head_center_rel_m(&s))),
            _ => feature,
        };
        (next, feature)
    }

    fn failed(&self) -> impl Fn(OdeFailure) -> SolveError + '_ {
        |failure| {
            let (rtol, atol) = self.tolerances;
            match failure {
                OdeFailure::NonFinite { t } => SolveError::NonFinite {
                    solver: SolverKind::Analytic,
                    t_s: t,
                    step: if self.tolerances == (0.0, 0.0) {
                        StepAdvice::fixed(SolverKind::Analytic, self.dt_s)
                    } else {
                        StepAdvice::Tolerances { rtol, atol }
                    },
                },
                OdeFailure::StepTooSmall { t, h } => SolveError::Tolerances {
                    t_s: t,
                    cause: format!(
                        "it needed a step of {h:.3e} s, below its smallest ({MIN_STEP_S:e} s)"
                    ),
                    rtol,
                    atol,
                },
                OdeFailure::TooManySteps { t, steps } => SolveError::Tolerances {
                    t_s: t,
                    cause: format!("it had taken {steps} steps, the most a run may take"),
                    rtol,
                    atol,
                },
            }
        }
    }

    /// Advances to `t_s`, landing on every kink of the pulse on the way
    /// (so no step straddles one and RK4 keeps its order); `false` when the
    /// run stopped at the first contact.
    fn integrate_to(&mut self, t_s: f64) -> Result<bool, SolveError> {
        while let Some(&kink) = self.kinks.last() {
            if kink > t_s {
                break;
            }
            self.kinks.pop();
            if kink > self.integrator.t() && !self.integrate_smoothly_to(kink, kink)? {
                return Ok(false);
            }
            // past the kink: a jump of a1 there is two pieces, and the
            // steps from it take the new one (its derivative afresh)
            self.equations.segment_start = kink;
            self.integrator.forget_derivative();
        }
        let horizon = self.kinks.last().copied().unwrap_or(f64::INFINITY);
        self.integrate_smoothly_to(t_s, horizon)
    }

    /// Advances to `t_s` through every contact event on the way, no step
    /// passing `horizon` (the next kink); `false` when the run stopped at
    /// the first contact.
    fn integrate_smoothly_to(&mut self, t_s: f64, horizon: f64) -> Result<bool, SolveError> {
        let model = self.model;
        let Some(geometry) = model.contact.as_ref() else {
            self.integrator
                .advance_within(&self.equations, t_s, horizon)
                .map_err(self.failed())?;
            return Ok(true);
        };
        let law = model.contact_law.is_some();
        while self.integrator.t() < t_s {
            let watching = law || self.contact.is_none();
            if !watching {
                self.integrator
                    .advance_within(&self.equations, t_s, horizon)
                    .map_err(self.failed())?;
                break;
            }
            let mode = self.equations.mode;
            let piece = (mode, self.feature);
            let (t_start, memo) = (self.integrator.t(), &self.event_memo);
            let event = |t: f64, y: &[f64; N]| match memo.get() {
                // the same point as where the last advance ended, same piece
                Some((tm, p, g)) if t == t_start && tm == t && p == piece => g,
                _ => {
                    let g = Self::event_value(model, geometry, piece, y);
                    if t == t_s {
                        memo.set(Some((t, piece, g)));
                    }
                    g
                }
            };
            // Without a law, watching must not change the trajectory: go on
            // through the contact on the usual steps.
            let at_event = if law || self.stop_at_contact {
                AtEvent::Stop
            } else {
                AtEvent::Continue
            };
            let hit = self
                .integrator
                .advance_watching(&self.equations, t_s, horizon, Some(event), at_event)
                .map_err(self.failed())?;
            let Some(hit) = hit else {
                break;
            };
            if mode == Mode::Free && self.contact.is_none() {
                let state = state_of(&hit.y);
                self.contact = Some(ContactEvent::at(model, geometry, hit.t, &state));
                if self.stop_at_contact {
                    self.stopped = true;
                    return Ok(false);
                }
            }
            if law {
                let (next, feature) = self.next_piece(geometry, &hit.y);
                self.feature = feature;
                match (mode, next) {
                    (Mode::Free, _) => self.intervals.push((hit.t, None)),
                    (_, Mode::Free) => {
                        if let Some(last) = self.intervals.last_mut() {
                            last.1 = Some(hit.t);
                        }
                    }
                    _ => {}
                }
                self.equations.mode = next;
            }
        }
        Ok(true)
    }
}

impl<I: Integrator<N>> Solver for AnalyticSolver<'_, I> {
    fn kind(&self) -> SolverKind {
        SolverKind::Analytic
    }

    fn contact(&self) -> Option<&ContactEvent> {
        self.contact.as_ref()
    }

    fn contact_intervals(&self) -> Vec<(f64, Option<f64>)> {
        self.intervals.clone()
    }

    fn advance_to(&mut self, t_s: f64) -> Result<Option<Sample>, SolveError> {
        if self.stopped || !self.integrate_to(t_s)? {
            return Ok(None);
        }
        // y' = (q̇, q̈): the sample's accelerations are the equations' own,
        // and the next step reuses them as its first stage.
        let dydt = self.integrator.derivative(&self.equations);
        let accelerations = Accelerations {
            a1_m_per_s2: dydt[3],
            eps2_rad_per_s2: dydt[4],
            eps3_rad_per_s2: dydt[5],
        };
        let t = self.integrator.t();
        let mut state = self.state();
        if let Some(pulse) = self.model.base.pulse() {
            // the prescribed motion itself, exactly (the integrator
            // carries it to its own order alongside the angles)
            state.x1_m = pulse.x1_m(t);
            state.v1_m_per_s = pulse.v1_m_per_s(t);
        }
        Ok(Some(
            Sample::new(self.model, t, state, accelerations)
                .with_pulse_work(self.integrator.y()[6]),
        ))
    }
}
