//! `summary.json`: one serde record per run, unit-suffixed keys.

use crate::compare::{ChannelComparison, ContactComparison, InjuryComparison};
use crate::history::KeyFigures;
use crate::injury::InjuryFigures;
use crate::model::contact::ContactEvent;
use crate::results::{Comparison, SolverResult};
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
    /// The head's first contact with a panel; `null` when it never reaches
    /// one (or the scenario has none).
    pub contact: Option<ContactEvent>,
    /// Under a `[contact]` law: HIC15, HIC36 with windows, 3 ms, peaks,
    /// contact duration, against the FMVSS 208 limits.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub injury: Option<InjuryFigures>,
}

impl SolverSummary {
    pub fn analytic(scenario: &Scenario, result: SolverResult) -> SolverSummary {
        SolverSummary {
            dt_s: scenario.analytic.dt_s,
            substeps: None,
            richardson: None,
            figures: result.figures,
            contact: result.contact,
            injury: result.injury,
        }
    }

    pub fn engine(scenario: &Scenario, result: SolverResult) -> SolverSummary {
        SolverSummary {
            dt_s: scenario.engine.dt_s,
            substeps: Some(scenario.engine.substeps),
            richardson: Some(scenario.engine.richardson),
            figures: result.figures,
            contact: result.contact,
            injury: result.injury,
        }
    }
}

/// The run's time span and what happens at a contact.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SimulationSummary {
    pub t_end_s: f64,
    pub output_interval_s: f64,
    pub panels: Vec<String>,
    pub stop_at_contact: bool,
    /// In words, for readers of the summary.
    pub after_contact: &'static str,
}

/// What `after_contact` says when the runs go on through the panel.
pub const RUNS_THROUGH: &str = "not modelled: no contact force; the histories run on as if the head passed through the panel, as the paper's curves do";
/// What `after_contact` says under a `[contact]` law, by the solvers that
/// ran.
pub const RESOLVED: &str =
    "resolved by the [contact] law: the head is pushed back by the panel, in both solvers";
pub const RESOLVED_ANALYTIC: &str =
    "resolved by the [contact] law: the head is pushed back by the panel (analytic solver)";
pub const RESOLVED_ENGINE: &str =
    "resolved by the [contact] law: the head is pushed back by the panel (engine)";
/// What `after_contact` says when the runs stop at the contact.
pub const STOPS_AT_CONTACT: &str =
    "each solver's histories end at its last output time before its first contact";

/// Analytic (reference) against engine (candidate), channel by channel.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ComparisonSummary {
    pub reference: &'static str,
    pub candidate: &'static str,
    pub channels: Vec<ChannelComparison>,
    /// The difference of the contacts, when both solvers saw one.
    pub contact: Option<ContactComparison>,
    /// The difference of the impact figures, under a `[contact]` law.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub injury: Option<InjuryComparison>,
}

/// A crash pulse driving body 1 (`[pulse]`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PulseSummary {
    pub shape: &'static str,
    /// The largest deceleration over t ≥ 0.
    pub peak_deceleration_m_per_s2: f64,
    /// From t = 0 to the pulse's end (a table's last sample).
    pub duration_s: f64,
    /// The speed the pulse takes off the car, v1(0) − v1(end): positive for
    /// a deceleration.
    pub delta_v_m_per_s: f64,
}

impl PulseSummary {
    pub fn of(pulse: &crate::model::Pulse) -> PulseSummary {
        PulseSummary {
            shape: pulse.shape.name(),
            peak_deceleration_m_per_s2: pulse.peak_deceleration_m_per_s2(),
            duration_s: pulse.end_s(),
            delta_v_m_per_s: pulse.delta_v_m_per_s(),
        }
    }
}

/// Everything `summary.json` holds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunSummary {
    pub scenario: String,
    pub description: Option<String>,
    pub source: String,
    pub tool: String,
    pub simulation: SimulationSummary,
    /// Under a `[pulse]`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pulse: Option<PulseSummary>,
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
        comparison: Option<Comparison>,
    ) -> RunSummary {
        RunSummary {
            scenario: scenario.name.clone(),
            description: scenario.description.clone(),
            source: source.display().to_string(),
            tool: format!("occupant {}", env!("CARGO_PKG_VERSION")),
            simulation: SimulationSummary {
                t_end_s: scenario.simulation.t_end_s,
                output_interval_s: scenario.simulation.output_interval_s,
                panels: scenario.panels.iter().map(|p| p.name.clone()).collect(),
                stop_at_contact: scenario.simulation.stop_at_contact,
                after_contact: if scenario.simulation.stop_at_contact {
                    STOPS_AT_CONTACT
                } else if scenario.contact.is_some() {
                    match (&analytic, &engine) {
                        (Some(_), None) => RESOLVED_ANALYTIC,
                        (None, Some(_)) => RESOLVED_ENGINE,
                        _ => RESOLVED,
                    }
                } else {
                    RUNS_THROUGH
                },
            },
            pulse: crate::model::Model::from_scenario(scenario)
                .base
                .pulse()
                .map(PulseSummary::of),
            analytic,
            engine,
            comparison: comparison.map(|c| ComparisonSummary {
                reference: "analytic",
                candidate: "engine",
                channels: c.channels,
                contact: c.contact,
                injury: c.injury,
            }),
        }
    }

    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("summary serializes");
        s.push('\n');
        s
    }
}
