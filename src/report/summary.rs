//! `summary.json`: one serde record per run, unit-suffixed keys.

use crate::compare::ChannelComparison;
use crate::history::KeyFigures;
use crate::scenario::Scenario;
use serde::Serialize;
use std::path::Path;

/// The figures of one solver and the settings it ran at.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SolverSummary {
    pub dt_s: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub substeps: Option<u32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub richardson: Option<bool>,
    #[serde(flatten)]
    pub figures: KeyFigures,
}

impl SolverSummary {
    pub fn analytic(scenario: &Scenario, figures: KeyFigures) -> SolverSummary {
        SolverSummary {
            dt_s: scenario.analytic.dt_s,
            substeps: None,
            richardson: None,
            figures,
        }
    }

    pub fn engine(scenario: &Scenario, figures: KeyFigures) -> SolverSummary {
        SolverSummary {
            dt_s: scenario.engine.dt_s,
            substeps: Some(scenario.engine.substeps),
            richardson: Some(scenario.engine.richardson),
            figures,
        }
    }
}

/// Analytic (reference) against engine (candidate), channel by channel.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ComparisonSummary {
    pub reference: &'static str,
    pub candidate: &'static str,
    pub channels: Vec<ChannelComparison>,
}

/// Everything `summary.json` holds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunSummary {
    pub scenario: String,
    pub description: Option<String>,
    pub source: String,
    pub tool: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub analytic: Option<SolverSummary>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub engine: Option<SolverSummary>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub comparison: Option<ComparisonSummary>,
}

impl RunSummary {
    pub fn new(
        scenario: &Scenario,
        source: &Path,
        analytic: Option<SolverSummary>,
        engine: Option<SolverSummary>,
        comparison: Option<Vec<ChannelComparison>>,
    ) -> RunSummary {
        RunSummary {
            scenario: scenario.name.clone(),
            description: scenario.description.clone(),
            source: source.display().to_string(),
            tool: format!("occupant {}", env!("CARGO_PKG_VERSION")),
            analytic,
            engine,
            comparison: comparison.map(|channels| ComparisonSummary {
                reference: "analytic",
                candidate: "engine",
                channels,
            }),
        }
    }

    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("summary serializes");
        s.push('\n');
        s
    }
}
