//! `summary.json`: one serde record per run, unit-suffixed keys.

use crate::history::KeyFigures;
use crate::scenario::Scenario;
use serde::Serialize;
use std::path::Path;

/// The figures of one solver and the step it ran at.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SolverSummary {
    pub dt_s: f64,
    #[serde(flatten)]
    pub figures: KeyFigures,
}

/// Everything `summary.json` holds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunSummary {
    pub scenario: String,
    pub description: Option<String>,
    pub source: String,
    pub tool: String,
    pub analytic: SolverSummary,
}

impl RunSummary {
    pub fn new(scenario: &Scenario, source: &Path, analytic: SolverSummary) -> RunSummary {
        RunSummary {
            scenario: scenario.name.clone(),
            description: scenario.description.clone(),
            source: source.display().to_string(),
            tool: format!("occupant {}", env!("CARGO_PKG_VERSION")),
            analytic,
        }
    }

    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("summary serializes");
        s.push('\n');
        s
    }
}
