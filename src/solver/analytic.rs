//! The analytic solver: the paper's equations of motion integrated by the
//! fixed-step RK4 of [`ode`](super::ode).
//!
//! **Contact.** With panels, the head's gap is watched at every RK4 step and
//! its first zero crossing refined along the integrator's own trajectory
//! (see [`Rk4::advance_watching`]) to 1e-12 s. With a `[contact]` law the
//! impact is resolved by locating every switch of the law as an event and
//! restarting the steps there: onset (gap = 0), the turn from loading to
//! unloading (δ̇ = 0), reloading, and release (δ = 0). Between switches the
//! force is smooth, so RK4 keeps its fourth order through the impact
//! (measured in `tests/impact_validation.rs`).

use super::ode::{AtEvent, OdeFailure, OdeSystem, Rk4};
use super::{SolveError, Solver, SolverKind};
use crate::history::Sample;
use crate::model::contact::law::{Branch, ContactLaw, penetration, response};
use crate::model::contact::{ContactEvent, ContactGeometry};
use crate::model::{Accelerations, Dynamics, Model, State};

/// Time scale that turns δ̇ into a length, so "δ reaches 0" and "δ̇
/// reaches 0" can share one event function \[s\].
const RATE_SCALE_S: f64 = 1e-3;

/// Whether the head is free or on a branch of the contact law.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    Free,
    Touching(Branch),
}

/// The model's equations as a first-order system in y = (q, q̇), with the
/// contact force of the current mode.
struct Equations<'m> {
    dynamics: Dynamics,
    model: &'m Model,
    contact: Option<(&'m ContactGeometry, &'m ContactLaw)>,
    mode: Mode,
    /// Body 1's motion is prescribed.
    pulse: bool,
}

impl Equations<'_> {
    fn accelerations(&self, t: f64, s: &State) -> Accelerations {
        let q = match (self.mode, self.contact) {
            (Mode::Touching(branch), Some((geometry, law))) => {
                response(self.model, geometry, law, s, branch).map_or([0.0; 3], |r| r.generalized)
            }
            _ => [0.0; 3],
        };
        self.dynamics.accelerations_at(t, s, q)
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

/// RK4 on A(q)·q̈ = F(q, q̇) + Q_contact; accelerations in the samples come
/// from the equations of motion at the sampled state.
pub struct AnalyticSolver<'m> {
    model: &'m Model,
    equations: Equations<'m>,
    dt_s: f64,
    rk4: Rk4<N>,
    /// The pulse's kinks still ahead: the steps land on them.
    kinks: Vec<f64>,
    stop_at_contact: bool,
    contact: Option<ContactEvent>,
    /// (onset, release) of every contact under the law; release `None`
    /// while touching.
    intervals: Vec<(f64, Option<f64>)>,
    stopped: bool,
}

impl<'m> AnalyticSolver<'m> {
    pub fn new(model: &'m Model, dt_s: f64) -> Self {
        AnalyticSolver {
            model,
            equations: Equations {
                dynamics: model.dynamics(),
                model,
                contact: model.contact.as_ref().zip(model.contact_law.as_ref()),
                mode: Mode::Free,
                pulse: model.base.pulse().is_some(),
            },
            dt_s,
            rk4: {
                let y = model.initial.to_array();
                Rk4::new(0.0, [y[0], y[1], y[2], y[3], y[4], y[5], 0.0], dt_s)
            },
            kinks: model
                .base
                .pulse()
                .map(|p| p.kinks().into_iter().rev().collect())
                .unwrap_or_default(),
            stop_at_contact: false,
            contact: None,
            intervals: Vec::new(),
            stopped: false,
        }
    }

    /// End the run at the first contact instead of running on through it.
    pub fn stop_at_contact(mut self, stop: bool) -> Self {
        self.stop_at_contact = stop;
        self
    }

    pub fn state(&self) -> State {
        state_of(self.rk4.y())
    }

    /// The contact law's current mode.
    pub fn mode(&self) -> Mode {
        self.equations.mode
    }

    /// The event function of the current mode: its crossing into ≤ 0 ends
    /// the mode.
    fn event_value(model: &Model, geometry: &ContactGeometry, mode: Mode, y: &[f64; N]) -> f64 {
        let s = state_of(y);
        match mode {
            Mode::Free => geometry.clearance_m(model.head_center_rel_m(&s)),
            Mode::Touching(Branch::Loading) => penetration(model, geometry, &s).2,
            Mode::Touching(Branch::Unloading) => {
                // the signed depth −gap, not the clamped δ: past the release
                // it turns negative, so the root is a real crossing
                let (gap, _, rate) = penetration(model, geometry, &s);
                (-gap.distance_m).min(-rate * RATE_SCALE_S)
            }
        }
    }

    /// What follows an event of the current mode at state `y`.
    fn next_mode(&self, geometry: &ContactGeometry, y: &[f64; N]) -> Mode {
        match self.equations.mode {
            Mode::Free => Mode::Touching(Branch::Loading),
            Mode::Touching(Branch::Loading) => Mode::Touching(Branch::Unloading),
            Mode::Touching(Branch::Unloading) => {
                let (gap, _, rate) = penetration(self.model, geometry, &state_of(y));
                if -gap.distance_m <= -rate * RATE_SCALE_S {
                    Mode::Free // δ reached 0 first: released
                } else {
                    Mode::Touching(Branch::Loading) // δ̇ turned: reloading
                }
            }
        }
    }

    fn failed(&self) -> impl Fn(OdeFailure) -> SolveError + '_ {
        |OdeFailure::NonFinite { t }| SolveError::NonFinite {
            solver: SolverKind::Analytic,
            t_s: t,
            dt_s: self.dt_s,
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
            if kink > self.rk4.t() && !self.integrate_smoothly_to(kink)? {
                return Ok(false);
            }
        }
        self.integrate_smoothly_to(t_s)
    }

    /// Advances to `t_s` through every contact event on the way; `false`
    /// when the run stopped at the first contact.
    fn integrate_smoothly_to(&mut self, t_s: f64) -> Result<bool, SolveError> {
        let model = self.model;
        let Some(geometry) = model.contact.as_ref() else {
            self.rk4
                .advance_to(&self.equations, t_s)
                .map_err(self.failed())?;
            return Ok(true);
        };
        let law = model.contact_law.is_some();
        while self.rk4.t() < t_s {
            let watching = law || self.contact.is_none();
            if !watching {
                self.rk4
                    .advance_to(&self.equations, t_s)
                    .map_err(self.failed())?;
                break;
            }
            let mode = self.equations.mode;
            let event = |_t: f64, y: &[f64; N]| Self::event_value(model, geometry, mode, y);
            // Without a law, watching must not change the trajectory: go on
            // through the contact on the usual steps.
            let at_event = if law || self.stop_at_contact {
                AtEvent::Stop
            } else {
                AtEvent::Continue
            };
            let hit = self
                .rk4
                .advance_watching(&self.equations, t_s, Some(event), at_event)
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
                let next = self.next_mode(geometry, &hit.y);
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

impl Solver for AnalyticSolver<'_> {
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
        let dydt = self.rk4.derivative(&self.equations);
        let accelerations = Accelerations {
            a1_m_per_s2: dydt[3],
            eps2_rad_per_s2: dydt[4],
            eps3_rad_per_s2: dydt[5],
        };
        let t = self.rk4.t();
        let mut state = self.state();
        if let Some(pulse) = self.model.base.pulse() {
            // the prescribed motion itself, exactly (RK4 integrates it to
            // fourth order alongside the angles)
            state.x1_m = pulse.x1_m(t);
            state.v1_m_per_s = pulse.v1_m_per_s(t);
        }
        Ok(Some(
            Sample::new(self.model, t, state, accelerations).with_pulse_work(self.rk4.y()[6]),
        ))
    }
}
