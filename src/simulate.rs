//! One run of a scenario in memory: the model built, the selected solvers
//! advanced in lockstep on the output grid, each one's history streamed to
//! a CSV (when given a folder) or kept, their figures and comparison
//! accumulated, and the engine judged against the analytic solver. The
//! core of `occupant run`, `check` and `sweep`, and what a library user
//! calls ([`solve`], [`simulate`]); the commands write the rest
//! (`commands::run`).

use crate::compare::verdict::CaseVerdict;
use crate::compare::{
    Comparison, ComparisonAccumulator, ContactComparison, InjuryComparison, Results,
};
use crate::history::{FigureAccumulator, OutputGrid, Sample, State};
use crate::injury::InjuryAccumulator;
use crate::io::{CsvHistory, PanelCsv};
use crate::model::Model;
use crate::scenario::Scenario;
use crate::solver::{EngineSolver, RunError, Solver, SolverKind, SolverResult, Solvers};
use std::path::{Path, PathBuf};

/// Why the engine cannot be judged against the analytic solver: a run
/// without both solvers, or histories that do not cover each other.
#[derive(Debug, thiserror::Error)]
#[error("{}: {message}", .path.display())]
pub struct JudgeError {
    /// The scenario's source.
    pub path: PathBuf,
    /// The rule broken.
    pub message: String,
}

/// The history file of a solver.
pub fn history_file(kind: SolverKind) -> String {
    format!("{}.csv", kind.name())
}

/// A solver's per-panel contact history, written beside its history when
/// the scenario has two or more panels under a `[contact]` law.
pub fn panel_history_file(kind: SolverKind) -> String {
    format!("{}_panels.csv", kind.name())
}

/// Whether [`simulate`] keeps every sample in memory (for ratings and
/// plots) or only streams them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Keep {
    /// The figures only: every sample streams by.
    Figures,
    /// Every written sample of each solver, and the head accelerations.
    Histories,
}

/// What [`simulate`] produced.
pub struct Simulated {
    /// Each solver's result, and their comparison when both ran.
    pub results: Results,
    /// The history files, still under their temporary names.
    pub csvs: Vec<CsvHistory>,
    /// The per-panel contact histories (two or more panels under a law).
    pub panel_csvs: Vec<PanelCsv>,
    /// Per selected solver, in [`Solvers::kinds`] order; empty unless kept.
    pub histories: Vec<Vec<Sample>>,
    /// Per selected solver, the head acceleration of every sample (the
    /// output grid refined to 10 kHz under a contact law), from which the
    /// CFC 1000 channels are computed as the HIC is; empty unless kept.
    pub heads: Vec<InjuryAccumulator>,
    /// Per selected solver, in [`Solvers::kinds`] order: the states of its
    /// written samples, thinned to a bounded number ([`StateTrace`]), from
    /// which `poses.svg` is drawn without a second run; empty traces when
    /// nothing is written nor kept.
    pub traces: Vec<StateTrace>,
}

/// How many states a [`StateTrace`] keeps at most (besides the last): a
/// history of up to this many written samples is kept whole.
pub const TRACE_CAPACITY: usize = 4096;

/// The states of a run's written samples, in memory at bounded size: every
/// `stride`-th sample (the stride a power of two, doubled, and every other
/// state dropped, each time the states kept would exceed
/// [`TRACE_CAPACITY`]), and the last one. Any time of the run is then
/// within `stride` samples of a kept state, each the run's own state,
/// bit for bit.
#[derive(Clone, Debug)]
pub struct StateTrace {
    kept: Vec<(f64, State)>,
    stride: u64,
    pushed: u64,
    last: Option<(f64, State)>,
}

impl Default for StateTrace {
    fn default() -> Self {
        StateTrace {
            kept: Vec::new(),
            stride: 1,
            pushed: 0,
            last: None,
        }
    }
}

impl StateTrace {
    /// Records the state of the next written sample.
    pub fn push(&mut self, t_s: f64, state: State) {
        if self.pushed.is_multiple_of(self.stride) {
            if self.kept.len() == TRACE_CAPACITY {
                // keep samples 0, 2·stride, 4·stride, …
                let mut i = 0;
                self.kept.retain(|_| {
                    i += 1;
                    i % 2 == 1
                });
                self.stride *= 2;
            }
            if self.pushed.is_multiple_of(self.stride) {
                self.kept.push((t_s, state));
            }
        }
        self.pushed += 1;
        self.last = Some((t_s, state));
    }

    /// The samples recorded so far.
    pub fn len(&self) -> u64 {
        self.pushed
    }

    /// Whether nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.pushed == 0
    }

    /// The states kept, in time order: every `stride`-th sample and the
    /// last (once).
    pub fn states(&self) -> impl Iterator<Item = &(f64, State)> {
        let last = self
            .last
            .as_ref()
            .filter(|l| self.kept.last().is_none_or(|k| k.0 != l.0));
        self.kept.iter().chain(last)
    }

    /// The kept state nearest in time to `t_s` among those at or before
    /// `up_to_s` (the earlier of two as near); `None` when none is.
    pub fn nearest(&self, t_s: f64, up_to_s: f64) -> Option<&(f64, State)> {
        self.states()
            .take_while(|(t, _)| *t <= up_to_s)
            .min_by(|a, b| (a.0 - t_s).abs().total_cmp(&(b.0 - t_s).abs()))
    }
}

/// The engine judged against the analytic solver by the scenario's
/// `[tolerance]`, from both histories (kept by [`Keep::Histories`]): every
/// channel's differences and rating, the coverage, the contact and the
/// impact. The one judgement of `check` and of `run`'s printed verdict.
pub fn judge(
    scenario: &Scenario,
    source: &Path,
    results: &Results,
    analytic: &[Sample],
    engine: &[Sample],
) -> Result<CaseVerdict, JudgeError> {
    let input = |message: String| JudgeError {
        path: source.to_owned(),
        message,
    };
    let criteria = &scenario.tolerance;
    let comparison = results
        .comparison
        .clone()
        .ok_or_else(|| input("a verdict needs both solvers".to_owned()))?;
    // A run longer than the rating's 3 s is rated over its first 3 s, and
    // the verdict says so; it never fails the run.
    let (ratings, rated) = crate::compare::rate_histories_windowed(analytic, engine);
    let channels = comparison
        .channels
        .into_iter()
        .zip(ratings)
        .map(|(c, r)| criteria.judge(c, r))
        .collect();
    // the engine's history must cover the analytic one's (a stop at
    // contact may end them one row apart)
    let times = |h: &[Sample]| h.iter().map(|s| s.t_s).collect::<Vec<f64>>();
    let coverage =
        crate::compare::Coverage::judge(&times(analytic), &times(engine), criteria.allow_partial)
            .map_err(|e| input(e.to_string()))?;
    let contact_of = |r: &Option<SolverResult>| r.as_ref().and_then(|r| r.contact.clone());
    let (ca, ce) = (contact_of(&results.analytic), contact_of(&results.engine));
    let contact =
        (!scenario.panels.is_empty()).then(|| criteria.judge_contact(ca.as_ref(), ce.as_ref()));
    let injury_of = |r: &Option<SolverResult>| r.as_ref().and_then(|r| r.injury.clone());
    let injury = match (injury_of(&results.analytic), injury_of(&results.engine)) {
        (Some(a), Some(e)) => Some(criteria.judge_injury(&a, &e)),
        _ => None,
    };
    Ok(CaseVerdict::new(
        &scenario.name,
        &source.display().to_string(),
        (SolverKind::Analytic.name(), SolverKind::Engine.name()),
        channels,
        contact,
    )
    .with_injury(injury)
    .with_coverage(coverage)
    .with_rated_span(rated, scenario.simulation.t_end_s))
}

/// A solver of the run, its samples judged by the energy and finiteness
/// guard (`solver::guard`).
fn make_solver<'m>(
    kind: SolverKind,
    model: &'m Model,
    scenario: &Scenario,
    grid: OutputGrid,
) -> Box<dyn Solver + 'm> {
    let (solver, step): (Box<dyn Solver + 'm>, _) = match kind {
        SolverKind::Analytic => (
            crate::solver::analytic::solver(
                model,
                &scenario.analytic,
                scenario.simulation.stop_at_contact,
            ),
            crate::solver::analytic::step_advice(&scenario.analytic),
        ),
        SolverKind::Engine => (
            Box::new(EngineSolver::new(
                model,
                &scenario.engine,
                grid,
                scenario.simulation.stop_at_contact,
            )),
            crate::solver::StepAdvice::fixed(SolverKind::Engine, scenario.engine.dt_s),
        ),
    };
    let loss_rate_j_per_s = match kind {
        SolverKind::Analytic => 0.0,
        SolverKind::Engine => crate::solver::guard::engine_loss_rate_j_per_s(
            crate::solver::limits::highest_spring_frequency(model).0,
            scenario.engine.dt_s / f64::from(scenario.engine.substeps),
            model.energy_scale_j(&model.initial),
        ),
    };
    Box::new(
        crate::solver::guard::Guarded::new(solver, model, step).judging_loss(loss_rate_j_per_s),
    )
}

/// Runs the selected solvers side by side over the output grid. With a
/// `folder`, each solver's history streams to `<folder>/<solver>.csv`
/// (under a temporary name until [`finish`](Self)); without, nothing is
/// written (benchmarks, tests, sweeps).
pub fn simulate(
    scenario: &Scenario,
    solvers: Solvers,
    folder: Option<&Path>,
    keep: Keep,
) -> Result<Simulated, RunError> {
    simulate_reporting(scenario, solvers, folder, keep, &|_| {})
}

/// How often [`simulate_reporting`] reports its progress, in samples.
const PROGRESS_EVERY: usize = 512;

/// [`simulate`], calling `progress` with the share of the run done (0 to
/// 1) every few hundred samples: what a long run shows its user.
pub fn simulate_reporting(
    scenario: &Scenario,
    solvers: Solvers,
    folder: Option<&Path>,
    keep: Keep,
    progress: &dyn Fn(f64),
) -> Result<Simulated, RunError> {
    let model = Model::from_scenario(scenario);
    let kinds = solvers.kinds();
    crate::solver::limits::check(scenario, &model, kinds)?;
    // Under a contact law the solvers sample at 10 kHz or finer whatever
    // the output interval, so the injury figures do not depend on it; only
    // every `parts`-th sample (and t_end) is written and compared.
    let parts = scenario
        .simulation
        .samples_per_output(model.contact_law.is_some()) as usize;
    let grid = scenario.simulation.grid().refined(parts as u64);
    let last = grid.len() - 1;
    // every `stride`-th sample is on the 10 kHz grid the injury figures
    // are computed on: only those (and t_end) feed them
    let stride = scenario
        .simulation
        .injury_stride(model.contact_law.is_some()) as usize;
    let mut solvers: Vec<Box<dyn Solver + '_>> = kinds
        .iter()
        .map(|k| make_solver(*k, &model, scenario, grid))
        .collect();
    let mut figures: Vec<FigureAccumulator> =
        kinds.iter().map(|_| FigureAccumulator::new()).collect();
    let mut csvs = match folder {
        Some(dir) => kinds
            .iter()
            .map(|k| CsvHistory::create(&dir.join(history_file(*k))))
            .collect::<Result<Vec<_>, _>>()?,
        None => Vec::new(),
    };
    // every panel pushes: with two or more, each one's contact is written
    let panel_law = match (&model.contact, &model.contact_law) {
        (Some(geometry), Some(law)) if geometry.panels.len() > 1 => Some((geometry, law)),
        _ => None,
    };
    let mut panel_csvs = match (folder, panel_law) {
        (Some(dir), Some((geometry, _))) => kinds
            .iter()
            .map(|k| {
                PanelCsv::create(
                    &dir.join(panel_history_file(*k)),
                    geometry.panels.iter().map(|p| p.name.as_str()),
                )
            })
            .collect::<Result<Vec<_>, _>>()?,
        _ => Vec::new(),
    };
    let mut comparison = (kinds.len() == 2).then(ComparisonAccumulator::new);
    let mut samples: Vec<Option<Sample>> = vec![None; kinds.len()];
    let mut histories: Vec<Vec<Sample>> = vec![Vec::new(); kinds.len()];
    // the injury figures of every run, with a contact law or without
    let injury_samples = (grid.len() - 1) / stride + 2;
    // (each its own: a clone would not keep the capacity)
    let mut injuries: Vec<InjuryAccumulator> = kinds
        .iter()
        .map(|_| InjuryAccumulator::with_capacity(injury_samples))
        .collect();
    // the states poses.svg is drawn from: only for a run whose outputs are
    // written or kept (a sweep's runs and benchmarks draw nothing)
    let tracing = folder.is_some() || keep == Keep::Histories;
    let mut traces: Vec<StateTrace> = vec![StateTrace::default(); kinds.len()];
    for (k, t) in grid.times().enumerate() {
        if k % PROGRESS_EVERY == 0 {
            progress(k as f64 / grid.len() as f64);
        }
        let written = k % parts == 0 || k == last;
        for (i, solver) in solvers.iter_mut().enumerate() {
            // A solver that stopped at a contact stays stopped.
            if t > 0.0 && samples[i].is_none() {
                continue;
            }
            samples[i] = solver.advance_to(t)?;
            if let Some(sample) = &samples[i] {
                figures[i].push(sample);
                // per panel: (penetration, force magnitude)
                let panels: Option<Vec<(f64, f64)>> = panel_law.map(|(geometry, law)| {
                    crate::model::contact::law::panel_contacts(&model, geometry, law, &sample.state)
                        .iter()
                        .map(|c| (c.delta_m, c.force_n[0].hypot(c.force_n[1])))
                        .collect()
                });
                if k % stride == 0 || k == last {
                    injuries[i].push(sample);
                    if let Some(panels) = &panels {
                        injuries[i].push_panels(panels);
                    }
                }
                if !written {
                    continue;
                }
                if tracing {
                    traces[i].push(sample.t_s, sample.state);
                }
                if keep == Keep::Histories {
                    histories[i].push(*sample);
                }
                if let Some(csv) = csvs.get_mut(i) {
                    crate::history::HistorySink::record(csv, sample)?;
                }
                if let (Some(csv), Some(panels)) = (panel_csvs.get_mut(i), &panels) {
                    csv.record(sample.t_s, panels)?;
                }
            }
        }
        match (&mut comparison, samples.as_slice()) {
            (Some(c), [Some(a), Some(e)]) if written => c.push(a, e),
            _ if samples.iter().all(Option::is_none) => break,
            _ => {}
        }
    }
    if model.contact_law.is_some() {
        for (kind, solver) in kinds.iter().zip(&solvers) {
            crate::solver::check_contacts_resolved(
                *kind,
                &solver.contact_intervals(),
                crate::scenario::INJURY_SAMPLE_INTERVAL_S,
            )?;
        }
    }
    let result_of = |kind: SolverKind| {
        let i = kinds.iter().position(|k| *k == kind)?;
        Some(SolverResult {
            figures: figures[i].figures()?,
            contact: solvers[i].contact().cloned(),
            injury: {
                let names = model.contact.iter().flat_map(|g| &g.panels);
                let panels = names
                    .map(|p| p.name.clone())
                    .zip(solvers[i].panel_contact_intervals())
                    .collect();
                injuries[i].figures(
                    solvers[i].contact_intervals(),
                    panels,
                    solvers[i].contact_substeps(),
                )
            },
            richardson_stop: solvers[i].richardson_stop().copied(),
        })
    };
    let analytic = result_of(SolverKind::Analytic);
    let engine = result_of(SolverKind::Engine);
    let comparison = comparison.map(|c| comparison_of(&c, &analytic, &engine));
    let heads = if keep == Keep::Histories {
        injuries
    } else {
        Vec::new()
    };
    let results = Results {
        analytic,
        engine,
        comparison,
    };
    Ok(Simulated {
        results,
        csvs,
        panel_csvs,
        histories,
        heads,
        traces,
    })
}

/// The comparison of two solvers' results, from the channels' accumulated
/// differences.
fn comparison_of(
    channels: &ComparisonAccumulator,
    analytic: &Option<SolverResult>,
    engine: &Option<SolverResult>,
) -> Comparison {
    Comparison {
        channels: channels.result(),
        contact: match (analytic, engine) {
            (Some(a), Some(e)) => a
                .contact
                .as_ref()
                .zip(e.contact.as_ref())
                .map(|(a, e)| ContactComparison::new(a, e)),
            _ => None,
        },
        injury: match (analytic, engine) {
            (Some(a), Some(e)) => a
                .injury
                .as_ref()
                .zip(e.injury.as_ref())
                .map(|(a, e)| InjuryComparison::new(a, e)),
            _ => None,
        },
    }
}

/// The [`Results`] of both solvers from two separate runs' results and
/// kept histories ([`Keep::Histories`]), as [`simulate`] builds them when
/// both run side by side: what [`judge`] needs. A study of the engine's
/// settings runs the analytic reference once and pairs it with each.
pub fn pair(analytic: (SolverResult, &[Sample]), engine: (SolverResult, &[Sample])) -> Results {
    // both histories are prefixes of the one output grid (a run that
    // stopped at a contact ends early), as the side-by-side run compares
    let mut channels = ComparisonAccumulator::new();
    for (a, e) in analytic.1.iter().zip(engine.1) {
        channels.push(a, e);
    }
    let (analytic, engine) = (Some(analytic.0), Some(engine.0));
    let comparison = Some(comparison_of(&channels, &analytic, &engine));
    Results {
        analytic,
        engine,
        comparison,
    }
}

/// The results of one solver, nothing written.
pub fn solve(scenario: &Scenario, kind: SolverKind) -> Result<SolverResult, RunError> {
    let results = simulate(scenario, Solvers::only(kind), None, Keep::Figures)?.results;
    Ok(match kind {
        SolverKind::Analytic => results.analytic,
        SolverKind::Engine => results.engine,
    }
    .expect("the selected solver ran"))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A state told apart by its index.
    fn state(k: u64) -> State {
        State {
            x1_m: k as f64,
            theta2_rad: 0.5 * k as f64,
            ..State::default()
        }
    }

    /// A trace of `n` samples at t = k·1e-4 s.
    fn trace(n: u64) -> StateTrace {
        let mut trace = StateTrace::default();
        for k in 0..n {
            trace.push(k as f64 * 1e-4, state(k));
        }
        trace
    }

    #[test]
    fn a_short_trace_keeps_every_state_and_finds_the_nearest() {
        let n = TRACE_CAPACITY as u64;
        let trace = trace(n);
        let kept: Vec<_> = trace.states().collect();
        assert_eq!(kept.len() as u64, n, "every state of a full trace");
        for (k, (t, s)) in kept.iter().enumerate() {
            assert_eq!((*t, *s), (k as f64 * 1e-4, state(k as u64)));
        }
        // the nearest by brute force over every pushed time
        for t in [0.0, 0.01234, 0.05, 0.1, 0.40951, 1.0] {
            let up_to = 0.3;
            let expected = (0..n)
                .map(|k| k as f64 * 1e-4)
                .filter(|tk| *tk <= up_to)
                .min_by(|a, b| (a - t).abs().total_cmp(&(b - t).abs()))
                .unwrap();
            assert_eq!(trace.nearest(t, up_to).unwrap().0, expected, "t = {t}");
        }
        assert!(trace.nearest(0.0, -1.0).is_none(), "nothing at or before");
    }

    #[test]
    fn a_long_trace_keeps_every_strideth_state_and_the_last() {
        for n in [
            TRACE_CAPACITY as u64 + 1,
            3 * TRACE_CAPACITY as u64 + 7,
            9 * TRACE_CAPACITY as u64,
        ] {
            let trace = trace(n);
            assert_eq!(trace.len(), n);
            // the smallest power of two whose multiples below n fit
            let stride = (0..)
                .map(|p| 1u64 << p)
                .find(|s| n.div_ceil(*s) <= TRACE_CAPACITY as u64)
                .unwrap();
            let kept: Vec<_> = trace.states().collect();
            let mut expected: Vec<u64> = (0..n).step_by(stride as usize).collect();
            if *expected.last().unwrap() != n - 1 {
                expected.push(n - 1);
            }
            assert_eq!(kept.len(), expected.len(), "n = {n}");
            for ((t, s), k) in kept.iter().zip(&expected) {
                assert_eq!((*t, *s), (*k as f64 * 1e-4, state(*k)), "n = {n}");
            }
            // any time is within half a stride of a kept one
            for k in (0..n).step_by(97) {
                let t = k as f64 * 1e-4;
                let (found, _) = trace.nearest(t, f64::INFINITY).unwrap();
                assert!(
                    (found - t).abs() <= 0.5 * stride as f64 * 1e-4 + 1e-12,
                    "n = {n}, t = {t}: {found}"
                );
            }
        }
    }
}
