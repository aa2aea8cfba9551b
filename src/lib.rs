//! `occupant`: the planar three-body model of an unbelted car occupant in a
//! frontal impact (the paper in `shared/seeds`), solved two independent ways
//! (RK4 on its Lagrange equations, and the Rapier physics engine) and
//! compared.
//!
//! The core, lowest layer first: [`history`] (typed channels, samples,
//! streaming sinks) → [`injury`] (CFC, HIC) → [`io`] (the
//! file gate, whole writes, folders, locks) → [`scenario`] (validated
//! input) → [`model`] (the one model description both solvers are built
//! from) → [`solver`] (analytic and engine, with [`model::contact`]
//! detected and resolved the same way in both) → [`compare`] (differences,
//! ISO/TS 18571, verdicts, the outcomes of judged cases) → [`simulate`]
//! (one run of a scenario in memory: the solvers in lockstep, their
//! results and comparison, the verdict) → [`sweep`] (a design of
//! experiments over one scenario, on one machine or in shards). [`error`]
//! shows an error on one line.
//!
//! With the `cli` feature (default): `report` (CSV, JSON, figures, CI
//! reports), `commands` (one module per command: what it writes and
//! prints) and `cli` (the command line). Without it the core builds with
//! neither clap, indicatif nor plotters:
//! `occupant = { version = "0.1", default-features = false }`.

#[cfg(feature = "cli")]
pub mod cli;
#[cfg(feature = "cli")]
pub mod commands;
pub mod compare;
pub mod error;
pub mod history;
pub mod injury;
pub mod io;
pub mod model;
#[cfg(feature = "cli")]
pub mod report;
pub mod scenario;
pub mod simulate;
pub mod solver;
pub mod sweep;

pub use model::Model;
pub use scenario::Scenario;
