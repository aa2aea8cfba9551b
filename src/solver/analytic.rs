//! The analytic solver: the paper's equations of motion integrated by the
//! fixed-step RK4 of [`ode`](super::ode).

use super::ode::{OdeFailure, OdeSystem, Rk4};
use super::{SolveError, Solver, SolverKind};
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
pub struct AnalyticSolver<'m> {
    model: &'m Model,
    equations: Equations,
    dt_s: f64,
    rk4: Rk4<6>,
}

impl<'m> AnalyticSolver<'m> {
    pub fn new(model: &'m Model, dt_s: f64) -> Self {
        AnalyticSolver {
            model,
            equations: Equations(model.dynamics()),
            dt_s,
            rk4: Rk4::new(0.0, model.initial.to_array(), dt_s),
        }
    }

    pub fn state(&self) -> State {
        State::from_array(self.rk4.y())
    }
}

impl Solver for AnalyticSolver<'_> {
    fn kind(&self) -> SolverKind {
        SolverKind::Analytic
    }

    fn advance_to(&mut self, t_s: f64) -> Result<Sample, SolveError> {
        self.rk4
            .advance_to(&self.equations, t_s)
            .map_err(|OdeFailure::NonFinite { t }| SolveError::NonFinite {
                solver: SolverKind::Analytic,
                t_s: t,
                dt_s: self.dt_s,
            })?;
        // y' = (q̇, q̈): the sample's accelerations are the equations' own,
        // and the next step reuses them as its first stage.
        let dydt = self.rk4.derivative(&self.equations);
        let accelerations = Accelerations {
            a1_m_per_s2: dydt[3],
            eps2_rad_per_s2: dydt[4],
            eps3_rad_per_s2: dydt[5],
        };
        Ok(Sample::new(
            self.model,
            self.rk4.t(),
            self.state(),
            accelerations,
        ))
    }
}
