//! The analytic solver: the paper's equations of motion integrated by the
//! fixed-step RK4 of [`ode`](super::ode).

use super::ode::{OdeFailure, OdeSystem, rk4_advance};
use super::{SolveError, Solver, SolverKind};
use crate::history::Sample;
use crate::model::{Model, State};

/// The model's equations as a first-order system in y = (q, q̇).
struct Equations<'a>(&'a Model);

impl OdeSystem<6> for Equations<'_> {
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
    dt_s: f64,
    t_s: f64,
    y: [f64; 6],
}

impl<'m> AnalyticSolver<'m> {
    pub fn new(model: &'m Model, dt_s: f64) -> Self {
        AnalyticSolver {
            model,
            dt_s,
            t_s: 0.0,
            y: model.initial.to_array(),
        }
    }

    pub fn state(&self) -> State {
        State::from_array(&self.y)
    }
}

impl Solver for AnalyticSolver<'_> {
    fn kind(&self) -> SolverKind {
        SolverKind::Analytic
    }

    fn advance_to(&mut self, t_s: f64) -> Result<Sample, SolveError> {
        self.y = rk4_advance(&Equations(self.model), self.t_s, &self.y, t_s, self.dt_s).map_err(
            |OdeFailure::NonFinite { t }| SolveError::NonFinite {
                solver: SolverKind::Analytic,
                t_s: t,
                dt_s: self.dt_s,
            },
        )?;
        self.t_s = self.t_s.max(t_s);
        let state = self.state();
        Ok(Sample::new(
            self.model,
            self.t_s,
            state,
            self.model.accelerations(&state),
        ))
    }
}
