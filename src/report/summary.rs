//! `summary.json`: one serde record per run, unit-suffixed keys.

use crate::compare::Comparison;
use crate::compare::{ChannelComparison, ContactComparison, InjuryComparison};
use crate::history::KeyFigures;
use crate::injury::InjuryFigures;
pub use crate::io::sha256_hex;
use crate::model::contact::ContactEvent;
use crate::scenario::{AnalyticMethod, Scenario};
use crate::solver::SolverResult;
use serde::Serialize;
use std::path::Path;

/// The figures of one solver and the settings it ran at.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SolverSummary {
    /// The analytic solver's method (`rk4` or `dop853`); absent for the
    /// engine.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub method: Option<&'static str>,
    /// The fixed step; absent for DOP853, which chose its own.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dt_s: Option<f64>,
    /// DOP853's tolerances; absent for fixed-step methods.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rtol: Option<f64>,
    /// DOP853's absolute tolerance; absent for fixed-step methods.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub atol: Option<f64>,
    /// The engine's substeps per step (`engine.substeps`); absent for the
    /// analytic solver.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub substeps: Option<u32>,
    /// Whether the engine combined runs at dt and dt/2 (`engine.richardson`);
    /// absent for the analytic solver.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub richardson: Option<bool>,
    /// With `richardson`: the time from which the engine no longer
    /// extrapolated (its runs at dt and dt/2 had parted) and its results
    /// are the run at dt/2 alone; `null` when the extrapolation held
    /// throughout. Absent without Richardson and for the analytic solver.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub richardson_until_s: Option<Option<f64>>,
    /// The warning the run gives when the extrapolation stopped (in the
    /// run's `warnings`, not here).
    #[serde(skip)]
    pub richardson_warning: Option<String>,
    /// The solver's key figures.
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
    /// The summary of the analytic solver's run under `scenario`: its method,
    /// step or tolerances, and its result.
    pub fn analytic(scenario: &Scenario, result: SolverResult) -> SolverSummary {
        let a = &scenario.analytic;
        let dop853 = a.method() == AnalyticMethod::Dop853;
        SolverSummary {
            method: Some(a.method().name()),
            dt_s: (!dop853).then_some(a.dt_s),
            rtol: dop853.then_some(a.rtol),
            atol: dop853.then_some(a.atol),
            substeps: None,
            richardson: None,
            richardson_until_s: None,
            richardson_warning: None,
            figures: result.figures,
            contact: result.contact,
            injury: result.injury,
        }
    }

    /// The summary of the engine's run under `scenario`: its step and its result.
    pub fn engine(scenario: &Scenario, result: SolverResult) -> SolverSummary {
        SolverSummary {
            method: None,
            dt_s: Some(scenario.engine.dt_s),
            rtol: None,
            atol: None,
            substeps: Some(scenario.engine.substeps),
            richardson: Some(scenario.engine.richardson),
            richardson_until_s: scenario
                .engine
                .richardson
                .then(|| result.richardson_stop.map(|s| s.t_s)),
            richardson_warning: result.richardson_stop.as_ref().map(richardson_warning),
            figures: result.figures,
            contact: result.contact,
            injury: result.injury,
        }
    }
}

/// The run's time span and what happens at a contact.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SimulationSummary {
    /// The run's end \[s\] (`simulation.t_end_s`).
    pub t_end_s: f64,
    /// The interval of the histories' samples \[s\] (`simulation.output_interval_s`).
    pub output_interval_s: f64,
    /// The panels' names, in scenario order.
    pub panels: Vec<String>,
    /// Whether the runs end at the first contact (`simulation.stop_at_contact`).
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
/// What `after_contact` says under a `[contact]` law when only the analytic
/// solver ran.
pub const RESOLVED_ANALYTIC: &str =
    "resolved by the [contact] law: the head is pushed back by the panel (analytic solver)";
/// What `after_contact` says under a `[contact]` law when only the engine ran.
pub const RESOLVED_ENGINE: &str =
    "resolved by the [contact] law: the head is pushed back by the panel (engine)";
/// What `after_contact` says when the runs stop at the contact.
pub const STOPS_AT_CONTACT: &str =
    "each solver's histories end at its last output time before its first contact";

/// Analytic (reference) against engine (candidate), channel by channel.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ComparisonSummary {
    /// The reference solver's name (`analytic`).
    pub reference: &'static str,
    /// The candidate solver's name (`engine`).
    pub candidate: &'static str,
    /// Each channel's comparison, in channel order.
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
    /// The shape's name (`[pulse] shape`).
    pub shape: &'static str,
    /// The largest deceleration over t ≥ 0.
    pub peak_deceleration_m_per_s2: f64,
    /// From t = 0 to the pulse's end (a table's last sample).
    pub duration_s: f64,
    /// The speed the pulse takes off the car, v1(0) − v1(end): positive for
    /// a deceleration.
    pub delta_v_m_per_s: f64,
}

/// How far a pulse's ΔV may differ from the car's initial speed, as a share
/// of that speed, before a run warns: a barrier or sled pulse brings the car
/// to rest (or just past it), so a larger gap is a pulse and a speed that do
/// not belong together (a wrong `speed_m_per_s`, unit or table).
pub const DELTA_V_WARN_REL: f64 = 0.02;

/// The warning of a pulse whose ΔV is more than [`DELTA_V_WARN_REL`] of the
/// car's initial speed `v0` away from it, if it is.
pub fn delta_v_warning(delta_v_m_per_s: f64, v0_m_per_s: f64) -> Option<String> {
    let gap = delta_v_m_per_s - v0_m_per_s;
    (gap.abs() > DELTA_V_WARN_REL * v0_m_per_s.abs()).then(|| {
        format!(
            "the pulse's ΔV is {delta_v_m_per_s:.3} m/s and `vehicle.speed_m_per_s` is {v0_m_per_s} m/s: {:.1} % apart, more than {} %, so the car ends the pulse at v1 = {:.3} m/s, not at rest; check the speed, the pulse's unit and its table",
            100.0 * gap.abs() / v0_m_per_s.abs(),
            100.0 * DELTA_V_WARN_REL,
            v0_m_per_s - delta_v_m_per_s
        )
    })
}

/// The warning of an engine run whose Richardson extrapolation stopped.
pub fn richardson_warning(stop: &crate::solver::RichardsonStop) -> String {
    format!(
        "the engine's Richardson extrapolation stopped at t = {} s: its runs at engine.dt_s = {} s and at {} s had come {:.3} rad apart in θ2 or θ3 (more than {} rad), past which their combination 2·y(dt/2) − y(dt) no longer removes the fine run's error (what it leaves grows as the spread squared) and soon follows no motion; from then on the engine's results are the run at {} s alone (first order, its energy judged by one run's bound at that step), and its angles jump there by up to {:.3} rad, from the extrapolation's to that run's (summary.json: engine.richardson_until_s)",
        stop.t_s,
        stop.dt_s,
        stop.fine_dt_s,
        stop.spread_rad,
        crate::solver::guard::RICHARDSON_SPREAD_RAD,
        stop.fine_dt_s,
        stop.spread_rad,
    )
}

impl PulseSummary {
    /// The summary of a `[pulse]`: its shape, peak deceleration \[m/s²\], duration
    /// \[s\] and Δv \[m/s\].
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
    /// The scenario's `name`.
    pub scenario: String,
    /// The scenario's `description`, if given.
    pub description: Option<String>,
    /// The scenario file as given on the command line.
    pub source: String,
    /// The scenario file: its absolute path and the SHA-256 of its bytes
    /// (for the built-in scenario, `null` path and the built-in text's hash).
    pub scenario_file: ScenarioFile,
    /// The tool and its version, e.g. `occupant 0.1.0`.
    pub tool: String,
    /// The tool's version (Cargo's), as in `occupant --version`.
    pub version: &'static str,
    /// The validated scenario as the solvers saw it: every key, defaults
    /// filled in, SI units in the names.
    pub resolved: serde_json::Value,
    /// How the scenario was solved: the same plan for `run`, `check`,
    /// `sweep` and `compare`.
    pub plan: crate::scenario::RunPlan,
    /// The time span, the panels and what happens at a contact.
    pub simulation: SimulationSummary,
    /// Under a `[pulse]`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pulse: Option<PulseSummary>,
    /// What the run could compute but a user should look at (a pulse whose
    /// ΔV is not the car's initial speed); also printed to stderr.
    pub warnings: Vec<String>,
    /// The analytic solver's run, when it ran.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub analytic: Option<SolverSummary>,
    /// The engine's run, when it ran.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub engine: Option<SolverSummary>,
    /// The engine against the analytic solver, when both ran.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub comparison: Option<ComparisonSummary>,
}

impl RunSummary {
    /// The summary of one run of `scenario` read from `source`, with the solvers
    /// that ran and their comparison.
    pub fn new(
        scenario: &Scenario,
        source: &Path,
        analytic: Option<SolverSummary>,
        engine: Option<SolverSummary>,
        comparison: Option<Comparison>,
    ) -> RunSummary {
        let pulse = crate::model::Model::from_scenario(scenario)
            .base
            .pulse()
            .map(PulseSummary::of);
        let warnings = pulse
            .as_ref()
            .and_then(|p| delta_v_warning(p.delta_v_m_per_s, scenario.vehicle.speed_m_per_s))
            .into_iter()
            .chain(engine.as_ref().and_then(|e| e.richardson_warning.clone()))
            .collect();
        RunSummary {
            scenario: scenario.name.clone(),
            description: scenario.description.clone(),
            source: source.display().to_string(),
            scenario_file: ScenarioFile::of(source),
            tool: format!("occupant {}", env!("CARGO_PKG_VERSION")),
            version: env!("CARGO_PKG_VERSION"),
            resolved: resolved(scenario),
            plan: scenario.plan(),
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
            pulse,
            warnings,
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

    /// The summary as pretty-printed JSON (`summary.json`), newline-terminated.
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("summary serializes");
        s.push('\n');
        s
    }
}

/// Where a result came from: the scenario file, resolved, and its hash.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ScenarioFile {
    /// Absolute (canonical) path; `null` for the built-in scenario.
    pub path: Option<String>,
    /// SHA-256 of the file's bytes, lower-case hex; `null` when the file
    /// can no longer be read.
    pub sha256: Option<String>,
}

impl ScenarioFile {
    /// [`ScenarioFile::of`] when `source` is the built-in scenario or a
    /// file that can be read, else `None`.
    pub fn existing(source: &Path) -> Option<ScenarioFile> {
        Some(ScenarioFile::of(source)).filter(|f| f.sha256.is_some())
    }

    /// The scenario file as the summary names it: its path and the SHA-256 of
    /// its bytes (the built-in paper scenario has no path).
    pub fn of(source: &Path) -> ScenarioFile {
        if source == Path::new(crate::scenario::BUILT_IN_NAME) {
            return ScenarioFile {
                path: None,
                sha256: Some(sha256_hex(crate::scenario::BUILT_IN_PAPER.as_bytes())),
            };
        }
        ScenarioFile {
            path: Some(
                std::fs::canonicalize(source)
                    .unwrap_or_else(|_| source.to_owned())
                    .display()
                    .to_string(),
            ),
            sha256: crate::io::read_capped(source, crate::scenario::limits::MAX_SCENARIO_BYTES)
                .ok()
                .map(|b| sha256_hex(&b)),
        }
    }
}

/// The validated scenario as the solvers saw it (`resolved` in
/// `summary.json`): see [`crate::scenario::Resolved`].
pub fn resolved(s: &Scenario) -> serde_json::Value {
    serde_json::to_value(crate::scenario::Resolved::of(s)).expect("a resolved scenario serializes")
}
