//! `peers`: issue 24's speed targets, ratios to scipy measured in one run.
//!
//! The peer is `tests/benches/peers/scipy_paper.py`, a persistent Python
//! child written from the paper's equations (not from this crate's code):
//! scipy's `solve_ivp(method="DOP853", rtol=1e-10, atol=1e-10)` of the paper
//! case over its output grid (0–0.1 s at 10 kHz, as `t_eval`). It answers
//! commands on stdin, so the interpreter's start-up is never timed.
//!
//! Before any timing the peer must solve the problem occupant solves: its
//! parameters are those of the built-in scenario (`scenarios/paper.toml`),
//! its grid is the scenario's output grid, and its θ2, θ3 agree with
//! occupant's DOP853 (default tolerances) at every output time to
//! [`AGREE_RAD`]; else the bench says so and exits 1.
//!
//! Then, in R rounds (`OCCUPANT_PEERS_ROUNDS`, 15 by default) interleaved
//! with the peer, each the best (min) over rounds of a batch of at least
//! [`BATCH`]: `simulate::solve` of paper and paper_impact with RK4 and
//! DOP853, the sweep's runs (`run_rows`: validated once and run, a grid of
//! [`RUNS`] car speeds) on 1 and 2 jobs, and the engine's paper solve (every [`ENGINE_EVERY`]th
//! round). The table (markdown) goes to stdout and `target/peers.md`. A target
//! not met is a measurement, not a failure.
//!
//! Without python3, numpy or scipy it prints how to get them and exits 0.
//! `OCCUPANT_PEER_PYTHON` names the interpreter (default `python3`). Run
//! without `--bench` (as `cargo test --benches` does) it checks the peer's
//! agreement only, times nothing.

use occupant::Model;
use occupant::history::{HistorySink, Sample};
use occupant::io::OutputError;
use occupant::scenario::{AnalyticMethod, Scenario, VehicleMotion};
use occupant::simulate::solve;
use occupant::solver::{self, SolverKind};
use occupant::sweep::{Shard, Sweep, runner::run_rows};
use std::fmt::Write as _;
use std::hint::black_box;
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, ChildStdout, Command, ExitCode, Stdio};
use std::time::{Duration, Instant};

/// θ2 and θ3 of the peer and of occupant's DOP853 agree to this at every
/// output time \[rad\]: both are converged far below it (occupant's DOP853
/// at its defaults is within 5e-11 rad of a converged reference; scipy at
/// rtol = atol = 1e-10 keeps the paper's energy to ~1e-12), so a larger
/// difference means another problem, not another method.
const AGREE_RAD: f64 = 1e-8;
/// The output times of the two agree to this \[s\] (the same grid).
const SAME_TIME_S: f64 = 1e-12;
/// Rounds by default (`OCCUPANT_PEERS_ROUNDS`).
const DEFAULT_ROUNDS: usize = 15;
/// A timed batch lasts at least this long, so the clock's resolution and
/// one call's noise are small beside it.
const BATCH: Duration = Duration::from_millis(20);
/// Runs of each timed sweep, as `tests/benches/sweep.rs`.
const RUNS: usize = 200;
/// The engine's paper solve is timed every this many rounds (it is slow).
const ENGINE_EVERY: usize = 5;
/// The peer's script, from the package root.
const PEER_SCRIPT: &str = "tests/benches/peers/scipy_paper.py";

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The persistent Python child.
struct Peer {
    child: Child,
    stdin: ChildStdin,
    stdout: BufReader<ChildStdout>,
}

/// Why the peer did not start: no interpreter, or numpy / scipy missing
/// (the bench then says how to get them).
struct Missing(String);

impl Peer {
    /// Starts the peer and reads its parameters (the `params` answer).
    fn start(python: &str) -> Result<(Peer, serde_json::Value), Missing> {
        let mut child = Command::new(python)
            .arg(root().join(PEER_SCRIPT))
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .map_err(|e| Missing(format!("cannot start `{python}`: {e}")))?;
        let stdin = child.stdin.take().expect("piped");
        let stdout = BufReader::new(child.stdout.take().expect("piped"));
        let mut peer = Peer {
            child,
            stdin,
            stdout,
        };
        let line = peer.ask("params");
        if let Some(what) = line.strip_prefix("missing ") {
            return Err(Missing(format!("`{python}` lacks the module {what}")));
        }
        let params = line
            .strip_prefix("params ")
            .unwrap_or_else(|| panic!("the peer answered `params` with {line:?}"));
        let params = serde_json::from_str(params).expect("the peer's parameters are JSON");
        Ok((peer, params))
    }

    /// Sends one command, returns the answer's first line.
    fn ask(&mut self, command: &str) -> String {
        writeln!(self.stdin, "{command}").expect("the peer reads its stdin");
        self.stdin.flush().expect("the peer reads its stdin");
        self.line()
    }

    fn line(&mut self) -> String {
        let mut line = String::new();
        let n = self.stdout.read_line(&mut line).expect("the peer's stdout");
        // the peer refuses to run (its self-check failed): its traceback is
        // on stderr above
        assert!(n > 0, "the peer exited (see its message above)");
        line.trim_end().to_owned()
    }

    /// (t, θ2, θ3) of the peer's solution at each output time.
    fn history(&mut self) -> Vec<[f64; 3]> {
        let head = self.ask("history");
        let n: usize = head
            .strip_prefix("history ")
            .and_then(|n| n.parse().ok())
            .unwrap_or_else(|| panic!("the peer answered `history` with {head:?}"));
        (0..n).map(|_| numbers(&self.line())).collect()
    }

    /// One timed batch of the peer's solves: its time per solve \[s\], the
    /// batch's length, and the solve's final state (x1, θ2, θ3, ẋ1, θ̇2, θ̇3).
    fn time(&mut self) -> (f64, usize, [f64; 6]) {
        let line = self.ask("time 1");
        let words: Vec<&str> = line.split_whitespace().collect();
        assert!(
            words.len() == 9 && words[0] == "time",
            "the peer answered `time` with {line:?}"
        );
        let state: Vec<f64> = words[3..].iter().map(|w| w.parse().unwrap()).collect();
        (
            words[1].parse().unwrap(),
            words[2].parse().unwrap(),
            state.try_into().unwrap(),
        )
    }
}

impl Drop for Peer {
    fn drop(&mut self) {
        let _ = writeln!(self.stdin, "quit");
        let _ = self.stdin.flush();
        let _ = self.child.wait();
    }
}

fn numbers<const N: usize>(line: &str) -> [f64; N] {
    let v: Vec<f64> = line
        .split_whitespace()
        .map(|w| {
            w.parse()
                .unwrap_or_else(|_| panic!("not a number in {line:?}"))
        })
        .collect();
    v.try_into()
        .unwrap_or_else(|_| panic!("not {N} numbers: {line:?}"))
}

/// The peer's parameters against the scenario's: the same problem, or the
/// names of the values that differ.
fn same_problem(params: &serde_json::Value, s: &Scenario) -> Result<(), String> {
    let VehicleMotion::FrontStructure {
        mass_kg,
        front_stiffness_n_per_m,
    } = s.vehicle.motion
    else {
        return Err("the scenario's car follows a pulse, the paper's does not".into());
    };
    let o = &s.occupant;
    let expected = [
        ("m1", mass_kg),
        ("m2", o.torso_mass_kg),
        ("m3", o.head_mass_kg),
        ("l2", o.torso_length_m),
        ("l3", o.head_length_m),
        ("k01", front_stiffness_n_per_m),
        ("k12", o.hip_stiffness_n_m_per_rad),
        ("k23", o.neck_stiffness_n_m_per_rad),
        ("g", s.gravity_m_per_s2),
        ("v0", s.vehicle.speed_m_per_s),
        ("t_end", s.simulation.t_end_s),
        ("interval", s.simulation.output_interval_s),
    ];
    let mut differ = Vec::new();
    for (key, ours) in expected {
        let theirs = params[key].as_f64();
        if theirs != Some(ours) {
            differ.push(format!("{key}: scenario {ours}, peer {theirs:?}"));
        }
    }
    // what the peer's problem leaves out: no dampers, the paper's initial state
    let i = &s.initial;
    for (key, ours) in [
        ("front damping", s.vehicle.front_damping_n_s_per_m),
        ("hip damping", o.hip_damping_n_m_s_per_rad),
        ("neck damping", o.neck_damping_n_m_s_per_rad),
        ("x1(0)", i.x1_m),
        ("theta2(0)", i.theta2_rad),
        ("theta3(0)", i.theta3_rad),
        ("omega2(0)", i.omega2_rad_per_s),
        ("omega3(0)", i.omega3_rad_per_s),
    ] {
        if ours != 0.0 {
            differ.push(format!("{key}: scenario {ours}, peer 0"));
        }
    }
    if s.contact.is_some() {
        differ.push("the scenario has a contact law, the peer none".into());
    }
    if differ.is_empty() {
        Ok(())
    } else {
        Err(differ.join("; "))
    }
}

/// Keeps (t, θ2, θ3) of every sample.
#[derive(Default)]
struct Angles(Vec<[f64; 3]>);
impl HistorySink for Angles {
    fn record(&mut self, sample: &Sample) -> Result<(), OutputError> {
        let s = &sample.state;
        self.0.push([sample.t_s, s.theta2_rad, s.theta3_rad]);
        Ok(())
    }
}

fn with_method(scenario: &Scenario, method: AnalyticMethod) -> Scenario {
    let mut s = scenario.clone();
    s.analytic.method = method;
    s
}

/// How the peer's solution compares with occupant's DOP853.
struct Agreement {
    /// Output times compared.
    samples: usize,
    /// max |Δθ2|, max |Δθ3| over the grid \[rad\].
    max: [f64; 2],
    /// |Δθ2|, |Δθ3| at t_end \[rad\].
    end: [f64; 2],
    /// θ2, θ3 of occupant at t_end \[rad\].
    ours_end: [f64; 2],
}

fn agreement(peer: &[[f64; 3]], ours: &[[f64; 3]]) -> Result<Agreement, String> {
    if peer.len() != ours.len() {
        return Err(format!(
            "the peer has {} output times, occupant {}",
            peer.len(),
            ours.len()
        ));
    }
    let mut max = [0.0f64; 2];
    for (p, o) in peer.iter().zip(ours) {
        if (p[0] - o[0]).abs() > SAME_TIME_S {
            return Err(format!(
                "output time {} (peer) vs {} (occupant)",
                p[0], o[0]
            ));
        }
        let d = [(p[1] - o[1]).abs(), (p[2] - o[2]).abs()];
        // f64::max would pass over a NaN
        if !d.iter().all(|d| d.is_finite()) {
            return Err(format!(
                "θ2, θ3 at t = {}: peer {:?}, occupant {:?}",
                p[0], p, o
            ));
        }
        max[0] = max[0].max(d[0]);
        max[1] = max[1].max(d[1]);
    }
    let (p, o) = (peer.last().unwrap(), ours.last().unwrap());
    Ok(Agreement {
        samples: peer.len(),
        max,
        end: [(p[1] - o[1]).abs(), (p[2] - o[2]).abs()],
        ours_end: [o[1], o[2]],
    })
}

/// The best (min) time per call of batches of `f`, the batch's length
/// chosen on the first measurement so that it lasts at least [`BATCH`].
struct Timer {
    calls: u32,
    best_s: f64,
}

impl Timer {
    fn new() -> Timer {
        Timer {
            calls: 0,
            best_s: f64::INFINITY,
        }
    }

    fn measure<R>(&mut self, mut f: impl FnMut() -> R) {
        if self.calls == 0 {
            let start = Instant::now();
            black_box(f());
            let one = start.elapsed().max(Duration::from_nanos(1));
            self.calls = (BATCH.as_secs_f64() / one.as_secs_f64()).ceil().max(1.0) as u32;
        }
        let start = Instant::now();
        for _ in 0..self.calls {
            black_box(f());
        }
        let per_call = start.elapsed().as_secs_f64() / self.calls as f64;
        self.best_s = self.best_s.min(per_call);
    }
}

/// A grid of [`RUNS`] car speeds over a repository scenario (as
/// `tests/benches/sweep.rs`).
fn sweep_over(dir: &Path, scenario: &str) -> Sweep {
    let base = root().join("scenarios").join(scenario);
    let text = format!(
        "name = \"peers\"\nbase = {:?}\n[[parameter]]\nkey = \"vehicle.speed_m_per_s\"\nfrom = 13.0\nto = 17.0\nsteps = {RUNS}\n",
        base.display().to_string()
    );
    let file = dir.join(format!("{scenario}.sweep.toml"));
    std::fs::write(&file, text).unwrap();
    Sweep::load(&file).unwrap()
}

fn sweep_rows(sweep: &Sweep, jobs: usize) -> Vec<u8> {
    let mut rows = Vec::new();
    let failed = run_rows(sweep, Shard::WHOLE, jobs, &mut rows).unwrap();
    assert_eq!(failed, 0, "every run of the sweep succeeds");
    rows
}

/// The cases timed, in the order of a round.
#[derive(Clone, Copy, PartialEq)]
enum Case {
    PaperRk4,
    PaperDop853,
    ImpactRk4,
    ImpactDop853,
    SweepPaper1,
    SweepPaper2,
    SweepImpact1,
    SweepImpact2,
    EnginePaper,
}

const CASES: [Case; 9] = [
    Case::PaperRk4,
    Case::PaperDop853,
    Case::ImpactRk4,
    Case::ImpactDop853,
    Case::SweepPaper1,
    Case::SweepPaper2,
    Case::SweepImpact1,
    Case::SweepImpact2,
    Case::EnginePaper,
];

/// One row of the table: what is compared with what, and the target.
enum Target {
    /// The reference (scipy) at least `x` times the occupant time.
    FasterThanPeer(f64),
    /// Occupant's time at most `x` times another case's.
    AtMostTimes(Case, f64),
    /// Occupant's time at least `x` times faster than another case's.
    SpeedupOver(Case, f64),
    /// No target: the ratio to scipy for the record.
    Record,
}

fn row(case: Case) -> (&'static str, Target) {
    match case {
        Case::PaperRk4 => (
            "`analytic_paper` RK4 (dt 1e-4 s)",
            Target::FasterThanPeer(100.0),
        ),
        Case::PaperDop853 => (
            "`analytic_paper` DOP853 (rtol 1e-11, atol 1e-13)",
            Target::FasterThanPeer(100.0),
        ),
        Case::ImpactRk4 => (
            "`paper_impact` RK4 vs paper RK4",
            Target::AtMostTimes(Case::PaperRk4, 2.0),
        ),
        Case::ImpactDop853 => (
            "`paper_impact` DOP853 vs paper DOP853",
            Target::AtMostTimes(Case::PaperDop853, 2.0),
        ),
        Case::SweepPaper1 => (
            "`occupant sweep` paper, 1 job, per run",
            Target::FasterThanPeer(100.0),
        ),
        Case::SweepPaper2 => (
            "`occupant sweep` paper, 2 jobs vs 1 job, per run",
            Target::SpeedupOver(Case::SweepPaper1, 1.8),
        ),
        Case::SweepImpact1 => (
            "`occupant sweep` paper_impact (HIC), 1 job, per run",
            Target::FasterThanPeer(100.0),
        ),
        Case::SweepImpact2 => (
            "`occupant sweep` paper_impact (HIC), 2 jobs vs 1 job, per run",
            Target::SpeedupOver(Case::SweepImpact1, 1.8),
        ),
        Case::EnginePaper => ("`run --solver engine` paper (record)", Target::Record),
    }
}

fn seconds(s: f64) -> String {
    if s >= 1.0 {
        format!("{s:.2} s")
    } else if s >= 1e-3 {
        format!("{:.3} ms", s * 1e3)
    } else {
        format!("{:.1} µs", s * 1e6)
    }
}

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|l| l.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "unknown".into())
}

fn how_to_get_python(why: &str) -> ExitCode {
    println!("peers: no scipy peer ({why}); nothing timed.");
    println!("Get one, then run the bench again:");
    println!("  python3 -m venv /tmp/peers && /tmp/peers/bin/pip install scipy numpy");
    println!("  OCCUPANT_PEER_PYTHON=/tmp/peers/bin/python cargo bench --bench peers");
    ExitCode::SUCCESS
}

fn main() -> ExitCode {
    let timing = std::env::args().any(|a| a == "--bench");
    let python = std::env::var("OCCUPANT_PEER_PYTHON").unwrap_or_else(|_| "python3".into());
    let (mut peer, params) = match Peer::start(&python) {
        Ok(started) => started,
        Err(Missing(why)) => return how_to_get_python(&why),
    };

    // the same problem: parameters, grid, and the solution
    let paper = Scenario::built_in();
    if let Err(differ) = same_problem(&params, &paper) {
        eprintln!("peers: the peer solves another problem than the built-in scenario: {differ}");
        return ExitCode::FAILURE;
    }
    let dop853 = with_method(&paper, AnalyticMethod::Dop853);
    let model = Model::from_scenario(&dop853);
    let mut ours = Angles::default();
    let mut solver = solver::analytic::solver(&model, &dop853.analytic, false);
    solver::run(solver.as_mut(), &dop853.simulation.grid(), &mut [&mut ours]).unwrap();
    let peer_history = peer.history();
    let agree = match agreement(&peer_history, &ours.0) {
        Ok(a) => a,
        Err(e) => {
            eprintln!("peers: the peer solves another problem: {e}");
            return ExitCode::FAILURE;
        }
    };
    let worst = agree.max[0].max(agree.max[1]);
    // RK4 at its default step, for the record (not judged: a fixed step of
    // 1e-4 s is not meant to reach scipy's 1e-10)
    let rk4 = with_method(&paper, AnalyticMethod::Rk4);
    let mut rk4_angles = Angles::default();
    let mut solver = solver::analytic::solver(&model, &rk4.analytic, false);
    solver::run(
        solver.as_mut(),
        &rk4.simulation.grid(),
        &mut [&mut rk4_angles],
    )
    .unwrap();
    let rk4_agree = agreement(&peer_history, &rk4_angles.0).expect("RK4 runs on the same grid");
    let accuracy = format!(
        "θ2, θ3 of scipy (DOP853, rtol {}, atol {}, {} evaluations) against occupant's DOP853 \
         (rtol {:e}, atol {:e}) at all {} output times 0–{} s: max |Δθ2| = {:.1e} rad, \
         max |Δθ3| = {:.1e} rad; at t_end (θ2 = {:.6} rad, θ3 = {:.6} rad): {:.1e}, {:.1e} rad \
         (bound {AGREE_RAD:e} rad). The peer's right-hand side (eqs. 22–23) agrees with its \
         Newton–Euler form to {:.1e}; its energy (eqs. 6–7) drifts by {:.1e} (relative) over the run. \
         For the record, occupant's RK4 (dt {:e} s) against scipy: max |Δθ2| = {:.1e} rad, \
         max |Δθ3| = {:.1e} rad.",
        params["rtol"],
        params["atol"],
        params["nfev"],
        dop853.analytic.rtol,
        dop853.analytic.atol,
        agree.samples,
        paper.simulation.t_end_s,
        agree.max[0],
        agree.max[1],
        agree.ours_end[0],
        agree.ours_end[1],
        agree.end[0],
        agree.end[1],
        params["self_check"].as_f64().unwrap_or(f64::NAN),
        params["energy_drift_rel"].as_f64().unwrap_or(f64::NAN),
        rk4.analytic.dt_s,
        rk4_agree.max[0],
        rk4_agree.max[1],
    );
    println!("{accuracy}");
    if worst > AGREE_RAD {
        eprintln!("peers: the peer solves another problem (θ differs by {worst:e} rad)");
        return ExitCode::FAILURE;
    }
    if !timing {
        println!("peers: agreement checked; run `cargo bench --bench peers` to time");
        return ExitCode::SUCCESS;
    }

    let rounds = std::env::var("OCCUPANT_PEERS_ROUNDS")
        .ok()
        .map(|r| {
            r.parse::<usize>()
                .ok()
                .filter(|&r| r > 0)
                .expect("OCCUPANT_PEERS_ROUNDS is a whole number of rounds, at least 1")
        })
        .unwrap_or(DEFAULT_ROUNDS);
    let load_before = load_average();
    let path = root().join("scenarios/paper_impact.toml");
    let impact = Scenario::load(&path).unwrap();
    let scenarios = [
        rk4.clone(),
        dop853.clone(),
        with_method(&impact, AnalyticMethod::Rk4),
        with_method(&impact, AnalyticMethod::Dop853),
    ];
    let dir = tempfile::tempdir().unwrap();
    let sweep_paper = sweep_over(dir.path(), "paper.toml");
    let sweep_impact = sweep_over(dir.path(), "paper_impact.toml");
    let mut timers: Vec<Timer> = CASES.iter().map(|_| Timer::new()).collect();
    let mut peer_best = f64::INFINITY;
    let mut peer_batch = 0;
    let final_theta = [
        peer_history.last().unwrap()[1],
        peer_history.last().unwrap()[2],
    ];
    for round in 0..rounds {
        for (case, timer) in CASES.iter().zip(&mut timers) {
            match case {
                Case::PaperRk4 | Case::PaperDop853 | Case::ImpactRk4 | Case::ImpactDop853 => {
                    let s = &scenarios[*case as usize];
                    timer.measure(|| solve(black_box(s), SolverKind::Analytic).unwrap());
                }
                // per run: the batch's time over RUNS below
                Case::SweepPaper1 => timer.measure(|| sweep_rows(&sweep_paper, 1)),
                Case::SweepPaper2 => timer.measure(|| sweep_rows(&sweep_paper, 2)),
                Case::SweepImpact1 => timer.measure(|| sweep_rows(&sweep_impact, 1)),
                Case::SweepImpact2 => timer.measure(|| sweep_rows(&sweep_impact, 2)),
                Case::EnginePaper => {
                    if round % ENGINE_EVERY == 0 {
                        timer.measure(|| solve(black_box(&paper), SolverKind::Engine).unwrap());
                    }
                }
            }
        }
        let (t, batch, state) = peer.time();
        // the timed solve is the checked one
        assert_eq!(
            [state[1], state[2]],
            final_theta,
            "the peer's timed solve ends where its checked one does"
        );
        peer_best = peer_best.min(t);
        peer_batch = batch;
        eprintln!("peers: round {}/{rounds} done", round + 1);
    }
    let load_after = load_average();
    let time_of = |case: Case| {
        let t = timers[case as usize].best_s;
        match case {
            Case::SweepPaper1 | Case::SweepPaper2 | Case::SweepImpact1 | Case::SweepImpact2 => {
                t / RUNS as f64
            }
            _ => t,
        }
    };

    let mut table = String::new();
    writeln!(
        table,
        "| case | occupant | reference | ratio | target | |\n|---|---|---|---|---|---|"
    )
    .unwrap();
    for case in CASES {
        let (name, target) = row(case);
        let ours = time_of(case);
        let (reference, ratio, wanted, met) = match target {
            Target::FasterThanPeer(x) => (
                format!("scipy {}", seconds(peer_best)),
                peer_best / ours,
                format!("≥ {x}x faster"),
                Some(peer_best / ours >= x),
            ),
            Target::AtMostTimes(other, x) => (
                format!("occupant {}", seconds(time_of(other))),
                ours / time_of(other),
                format!("≤ {x}x the time"),
                Some(ours / time_of(other) <= x),
            ),
            Target::SpeedupOver(other, x) => (
                format!("1 job {}", seconds(time_of(other))),
                time_of(other) / ours,
                format!("≥ {x}x faster"),
                Some(time_of(other) / ours >= x),
            ),
            Target::Record => (
                format!("scipy {}", seconds(peer_best)),
                peer_best / ours,
                "— (record)".to_owned(),
                None,
            ),
        };
        let verdict = match met {
            Some(true) => "met",
            Some(false) => "NOT MET",
            None => "",
        };
        writeln!(
            table,
            "| {name} | {} | {reference} | {ratio:.2}x | {wanted} | {verdict} |",
            seconds(ours)
        )
        .unwrap();
    }
    let notes = format!(
        "Best of {rounds} rounds (engine: of {} rounds), each a batch of ≥ {} ms; scipy {} \
         (numpy {}, Python {}), batches of {peer_batch} solves; sweeps: {RUNS} runs each. Load \
         average (1, 5, 15 min) before: {load_before}; after: {load_after}.\n\n{accuracy}\n",
        rounds.div_ceil(ENGINE_EVERY),
        BATCH.as_millis(),
        params["scipy"].as_str().unwrap_or("?"),
        params["numpy"].as_str().unwrap_or("?"),
        params["python"].as_str().unwrap_or("?"),
    );
    println!("\n{table}\n{notes}");
    let target_dir = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join("target"));
    let out = target_dir.join("peers.md");
    std::fs::write(
        &out,
        format!("# peers: occupant against scipy\n\n{table}\n{notes}"),
    )
    .unwrap_or_else(|e| panic!("cannot write {}: {e}", out.display()));
    println!("written to {}", out.display());
    ExitCode::SUCCESS
}
