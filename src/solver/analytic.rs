//! The analytic solver: the paper's equations of motion integrated by the
//! fixed-step RK4 of [`ode`](super::ode).

use super::ode::{AtEvent, OdeFailure, OdeSystem, Rk4};
use super::{SolveError, Solver, SolverKind};
use crate::contact::{ContactEvent, head_gap};
use crate::history::Sample;
use crate::model::{Accelerations, Dynamics, Model, State};

/// The model's equations as a first-order system in y = (q, q̇).
struct Equations(Dynamics);

impl OdeSystem<6> for Equations {
    #[inline]
    fn derivative(&self, _t: f64, y: &[f64; 6]) -> [f64; 6] {
        let a = self.0.accelerations(&State::from_array(y));
        [
            y[3],
            y[4],
            y[5],
            a.a1_m_per_s2,
            a.eps2_rad_per_s2,
            a.eps3_rad_per_s2,
        ]
    }
}

/// RK4 on A(q)·q̈ = F(q, q̇); accelerations in the samples come from the
/// equations of motion at the sampled state.
///
/// With panels, the head's gap is watched at every RK4 step and its first
/// zero crossing refined along the integrator's own trajectory (see
/// [`Rk4::advance_watching`]) to 1e-12 s.
pub struct AnalyticSolver<'m> {
    model: &'m Model,
    equations: Equations,
    dt_s: f64,
    rk4: Rk4<6>,
    stop_at_contact: bool,
    contact: Option<ContactEvent>,
    stopped: bool,
}

impl<'m> AnalyticSolver<'m> {
    pub fn new(model: &'m Model, dt_s: f64) -> Self {
        AnalyticSolver {
            model,
            equations: Equations(model.dynamics()),
            dt_s,
            rk4: Rk4::new(0.0, model.initial.to_array(), dt_s),
            stop_at_contact: false,
            contact: None,
            stopped: false,
        }
    }

    /// End the run at the first contact instead of running on through it.
    pub fn stop_at_contact(mut self, stop: bool) -> Self {
        self.stop_at_contact = stop;
        self
    }

    pub fn state(&self) -> State {
        State::from_array(self.rk4.y())
    }
}

impl Solver for AnalyticSolver<'_> {
    fn kind(&self) -> SolverKind {
        SolverKind::Analytic
    }

    fn contact(&self) -> Option<&ContactEvent> {
        self.contact.as_ref()
    }

    fn advance_to(&mut self, t_s: f64) -> Result<Option<Sample>, SolveError> {
        if self.stopped {
            return Ok(None);
        }
        let failed = |OdeFailure::NonFinite { t }| SolveError::NonFinite {
            solver: SolverKind::Analytic,
            t_s: t,
            dt_s: self.dt_s,
        };
        let watched = self
            .model
            .contact
            .as_ref()
            .filter(|_| self.contact.is_none());
        if let Some(geometry) = watched {
            let model = self.model;
            let gap =
                |_t: f64, y: &[f64; 6]| head_gap(model, geometry, &State::from_array(y)).distance_m;
            let at_event = if self.stop_at_contact {
                AtEvent::Stop
            } else {
                AtEvent::Continue
            };
            let hit = self
                .rk4
                .advance_watching(&self.equations, t_s, Some(gap), at_event)
                .map_err(failed)?;
            if let Some(hit) = hit {
                let state = State::from_array(&hit.y);
                self.contact = Some(ContactEvent::at(model, geometry, hit.t, &state));
                if self.stop_at_contact {
                    self.stopped = true;
                    return Ok(None);
                }
            }
        } else {
            self.rk4.advance_to(&self.equations, t_s).map_err(failed)?;
        }
        // y' = (q̇, q̈): the sample's accelerations are the equations' own,
        // and the next step reuses them as its first stage.
        let dydt = self.rk4.derivative(&self.equations);
        let accelerations = Accelerations {
            a1_m_per_s2: dydt[3],
            eps2_rad_per_s2: dydt[4],
            eps3_rad_per_s2: dydt[5],
        };
        Ok(Some(Sample::new(
            self.model,
            self.rk4.t(),
            self.state(),
            accelerations,
        )))
    }
}
