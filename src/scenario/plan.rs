//! The run plan: how a scenario is solved, resolved once from the scenario
//! and the same for every command (`run`, `check`, `sweep`, `compare`).
//! `summary.json` (`plan`) and a sweep's `summary.json` record it.

use super::{AnalyticMethod, Scenario};
use serde::{Deserialize, Serialize};

/// The analytic solver's method and its steps or tolerances.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AnalyticPlan {
    /// `"rk4"` or `"dop853"`.
    pub method: String,
    /// RK4's fixed step; `null` under DOP853.
    pub dt_s: Option<f64>,
    /// DOP853's tolerances; `null` under RK4.
    pub rtol: Option<f64>,
    /// DOP853's absolute tolerance; `null` under RK4.
    pub atol: Option<f64>,
}

/// The engine's step, substeps and extrapolation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EnginePlan {
    /// The engine's step \[s\] (`engine.dt_s`).
    pub dt_s: f64,
    /// Solver substeps per engine step (`engine.substeps`).
    pub substeps: u32,
    /// Whether runs at dt and dt/2 are combined by Richardson extrapolation
    /// (`engine.richardson`).
    pub richardson: bool,
}

/// Everything that decides how a scenario is solved and sampled.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunPlan {
    /// How the analytic solver integrates.
    pub analytic: AnalyticPlan,
    /// How the engine steps.
    pub engine: EnginePlan,
    /// The run's end \[s\] (`simulation.t_end_s`).
    pub t_end_s: f64,
    /// The interval the histories are written at.
    pub output_interval_s: f64,
    /// The interval the solvers sample at, which the injury figures (HIC,
    /// 3 ms, peak head acceleration) are computed from.
    pub sample_interval_s: f64,
}

impl Scenario {
    /// The scenario's run plan.
    pub fn plan(&self) -> RunPlan {
        let a = &self.analytic;
        let rk4 = a.method == AnalyticMethod::Rk4;
        RunPlan {
            analytic: AnalyticPlan {
                method: a.method.name().to_owned(),
                dt_s: rk4.then_some(a.dt_s),
                rtol: (!rk4).then_some(a.rtol),
                atol: (!rk4).then_some(a.atol),
            },
            engine: EnginePlan {
                dt_s: self.engine.dt_s,
                substeps: self.engine.substeps,
                richardson: self.engine.richardson,
            },
            t_end_s: self.simulation.t_end_s,
            output_interval_s: self.simulation.output_interval_s,
            sample_interval_s: self
                .simulation
                .sampling_grid(self.contact.is_some())
                .interval_s(),
        }
    }
}
